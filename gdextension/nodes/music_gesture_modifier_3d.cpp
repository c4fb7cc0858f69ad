#include "nodes/music_gesture_modifier_3d.h"

#include "binding/errors.h"
#include "core/model/onnxruntime_library.h"
#include "core/util/shared_registry.h"
#include "nodes/feature_dictionary.h"
#include "nodes/frame_cost.h"
#include "nodes/heard_clock.h"
#include "nodes/midi_sequence.h"
#include "nodes/player_clock.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <utility>

namespace cadenza {

namespace {

// Godot's Linux builds load libasound in the ALSA and PulseAudio audio drivers only: opening the
// MIDI inputs under any other (the Dummy driver of --headless) calls into it unloaded and crashes.
bool midi_driver_loaded() {
	if (gd::OS::singleton().get_name().utf8() != "Linux") {
		return true;
	}
	const std::string audio = gd::AudioServer::singleton().get_driver_name().utf8();
	return audio == "ALSA" || audio == "PulseAudio";
}

// Every modifier with midi_input hears every MIDI input, so they are opened once per process (a
// second open restarts the driver's input thread, which ALSA reports as an error).
void open_midi_inputs_once() {
	static bool opened = false; // main thread only
	if (opened) {
		return;
	}
	opened = true;
	if (midi_driver_loaded()) { // else the configuration warning says why no input is connected
		gd::OS::singleton().open_midi_inputs();
	}
}

// The stream a player plays, for the configuration warnings.
gd::Ref<gd::AudioStream> stream_of(const gd::Node &node) {
	if (auto player = object_cast<gd::AudioStreamPlayer>(node)) {
		return player.get_stream();
	}
	if (auto player3d = object_cast<gd::AudioStreamPlayer3D>(node)) {
		return player3d.get_stream();
	}
	return {};
}

std::atomic<int64_t> source_lookups{0};

// The signals' names, interned as the class registers them: an emit looks nothing up.
struct SignalNames {
	const gd::StringName *beat = nullptr, *onset = nullptr, *phrase_started = nullptr, *skeleton_bound = nullptr;
} signal_names;

} // namespace

void MusicGestureModifier3D::bind_members(gd::ClassBinder<MusicGestureModifier3D> &b) {
	using Self = MusicGestureModifier3D;
	b.method("set_model", &Self::set_model, {"model"});
	b.method("get_model", &Self::get_model);
	b.method("set_source", &Self::set_source, {"source"});
	b.method("get_source", &Self::get_source);
	b.method("set_bus", &Self::set_bus, {"bus"});
	b.method("get_bus", &Self::get_bus);
	b.method("set_midi_input", &Self::set_midi_input, {"enabled"});
	b.method("is_midi_input_enabled", &Self::is_midi_input_enabled);
	b.method("set_profile", &Self::set_profile, {"profile"});
	b.method("get_profile", &Self::get_profile);
	b.method("set_expressiveness", &Self::set_expressiveness, {"expressiveness"});
	b.method("get_expressiveness", &Self::get_expressiveness);
	b.method("set_bone_map", &Self::set_bone_map, {"bone_map"});
	b.method("get_bone_map", &Self::get_bone_map);
	b.method("get_missing_bones", &Self::get_missing_bones);
	b.method("set_editor_preview", &Self::set_editor_preview, {"enabled"});
	b.method("is_editor_preview_enabled", &Self::is_editor_preview_enabled);
	b.method("get_features", &Self::get_features);
	b.method("get_gesture_weights", &Self::get_gesture_weights);
	b.method("reset", &Self::reset);
	b.method("get_frame_counters", &Self::get_frame_counters);
	b.method("get_late_predictions", &Self::get_late_predictions);
	b.method("bake_animation", &Self::bake_animation, {"music", "fps"}, {gd::Variant(int64_t{30})});
	b.method("start_bake", &Self::start_bake, {"music", "fps"}, {gd::Variant(int64_t{30})});
	// Also a plain method, so scripts and tests can read the warnings the editor shows.
	b.method("_get_configuration_warnings", &Self::_get_configuration_warnings);

	b.group("Source");
	b.property({"source", gd::PROPERTY_HINT_NODE_PATH_VALID_TYPES, "AudioStreamPlayer,AudioStreamPlayer3D"},
			"set_source", "get_source");
	b.property({"bus"}, "set_bus", "get_bus");
	b.property({"midi_input"}, "set_midi_input", "is_midi_input_enabled");
	b.group("Model");
	b.property({"model", gd::PROPERTY_HINT_RESOURCE_TYPE}, "set_model", "get_model");
	// Not in the inspector: one character's scale is Godot's own `influence`, the look is the
	// profile's, so a slider reaches the motion through at most two multipliers. Scenes and
	// scripts that set it keep working.
	b.property({"expressiveness", gd::PROPERTY_HINT_RANGE, "0,2,0.01", gd::PROPERTY_USAGE_STORAGE},
			"set_expressiveness", "get_expressiveness");
	// Every gesture's slider lives in the profile, so characters can share and swap them as resources.
	b.group("Gestures");
	b.property({"profile", gd::PROPERTY_HINT_RESOURCE_TYPE}, "set_profile", "get_profile");
	b.group("Body");
	b.property({"bone_map", gd::PROPERTY_HINT_RESOURCE_TYPE}, "set_bone_map", "get_bone_map");
	b.group("Debug");
	b.property({"editor_preview"}, "set_editor_preview", "is_editor_preview_enabled");
	// Shown live in the inspector (which refreshes its values while the scene runs), never stored.
	constexpr uint32_t shown = gd::PROPERTY_USAGE_EDITOR | gd::PROPERTY_USAGE_READ_ONLY;
	b.property({"features", gd::PROPERTY_HINT_NONE, "", shown}, "", "get_features");
	b.property({"gesture_weights", gd::PROPERTY_HINT_NONE, "", shown}, "", "get_gesture_weights");

	b.signal("beat", {gd::arg<int64_t>("index"), gd::arg<double>("strength")});
	b.signal("onset", {gd::arg<double>("strength")});
	b.signal("phrase_started", {});
	b.signal(
			"skeleton_bound", {gd::arg<int64_t>("mapped_bone_count"), gd::arg<gd::PackedStringArray>("missing_bones")});
	signal_names = {&gd::detail::intern("beat"), &gd::detail::intern("onset"), &gd::detail::intern("phrase_started"),
			&gd::detail::intern("skeleton_bound")};

	b.override_virtual<&Self::_get_configuration_warnings>(gd::Node::Virtuals::_get_configuration_warnings);
	b.override_virtual<&Self::_input>(gd::Node::Virtuals::_input);
	b.override_virtual<&Self::_skeleton_changed>(gd::SkeletonModifier3D::Virtuals::_skeleton_changed);
	b.override_virtual<&Self::_process_modification_with_delta>(
			gd::SkeletonModifier3D::Virtuals::_process_modification_with_delta);
}

performance::PerformanceStepper MusicGestureModifier3D::sharing_stepper() {
	// The modifiers' performances are all stepped on the main thread, which CrowdShares needs.
	static performance::CrowdShares shares;
	performance::PerformanceStepper stepper(frame_rate);
	stepper.share_with(&shares);
	return stepper;
}

void MusicGestureModifier3D::set_model(const gd::Ref<GestureModelResource> &model) {
	model_ = model;
	load_model();
	update_configuration_warnings();
}

gd::Ref<GestureModelResource> MusicGestureModifier3D::get_model() const {
	return model_;
}

bool MusicGestureModifier3D::_set(const gd::StringName &name, const gd::Variant &value) {
	static const gd::StringName model_property("model");
	const GDExtensionVariantType type = value.get_type();
	if (!(name == model_property) ||
			(type != GDEXTENSION_VARIANT_TYPE_STRING && type != GDEXTENSION_VARIANT_TYPE_STRING_NAME)) {
		return false;
	}
	const auto path = value.as<gd::String>();
	if (path.length() == 0) {
		set_model({});
		return true;
	}
	std::string error;
	gd::Ref<GestureModelResource> model = GestureModelResource::read(path, &error);
	if (model.is_null()) {
		model_ = {};
		load_model();
		refuse_model(error);
		update_configuration_warnings();
		return true;
	}
	model->take_over_path(path); // saved again, the scene refers to the file rather than embedding it
	set_model(model);
	return true;
}

std::unique_ptr<model::GestureModel> MusicGestureModifier3D::read_model(std::string *error) const {
	const std::string name = model_->get_path().utf8();
	const std::string &bytes = model_->bytes();
	if (bytes.empty()) {
		*error = "the GestureModel holds no model: load one from an .onnx file";
		return nullptr;
	}
	auto model = model::GestureModel::load_memory(bytes.data(), bytes.size(), error);
	if (!model) {
		*error = "'" + name + "' " + *error;
		return nullptr;
	}
	if (model->info().frame_rate != frame_rate) {
		*error = "'" + name + "' steps at " + std::to_string(model->info().frame_rate) +
				 " frames/s; the feature engine runs at " + std::to_string(frame_rate);
		return nullptr;
	}
	return model;
}

void MusicGestureModifier3D::refuse_model(const std::string &problem) {
	model_problem_ = problem;
	// Without onnxruntime no model loads: said once, not for every character (each one's
	// configuration warning still says it).
	static bool said_without_runtime = false; // main thread only
	if (model::onnxruntime(nullptr) || !std::exchange(said_without_runtime, true)) {
		GD_ERROR("MusicGestureModifier3D: the model is not used, procedural gestures carry on: " + problem);
	}
}

void MusicGestureModifier3D::load_model() {
	stepper_.set_model(std::unique_ptr<model::ModelWorker>());
	model_problem_.clear();
	if (model_.is_null()) {
		return;
	}
	std::string error;
	auto model = read_model(&error);
	if (!model) {
		refuse_model(error);
		return;
	}
	if (writing_movie()) {
		stepper_.set_model(std::move(model)); // in step, as a bake: no prediction comes late
		return;
	}
	stepper_.set_model(std::make_unique<model::ModelWorker>(std::move(model)));
}

void MusicGestureModifier3D::set_source(const gd::NodePath &source) {
	const bool had_source = !source_.is_empty();
	source_ = source;
	source_stale_ = true;
	if (had_source != !source_.is_empty()) {
		notify_property_list_changed(); // bus shows or hides
	}
	update_configuration_warnings();
}

gd::NodePath MusicGestureModifier3D::get_source() const {
	return source_;
}

void MusicGestureModifier3D::set_bus(const gd::StringName &bus) {
	bus_ = bus;
	has_bus_ = !bus.utf8().empty();
	live_problem_.clear();
	update_configuration_warnings();
}

gd::StringName MusicGestureModifier3D::get_bus() const {
	return bus_;
}

void MusicGestureModifier3D::set_midi_input(bool enabled) {
	if (enabled == static_cast<bool>(midi_)) {
		return;
	}
	midi::SymbolicConfig config;
	config.frame_rate = static_cast<int>(frame_rate);
	midi_ = enabled ? std::make_unique<midi::SymbolicAnalyzer>(config) : nullptr;
	if (enabled && is_inside_tree() && !gd::Engine::singleton().is_editor_hint()) {
		open_midi_inputs_once();
	}
	set_process_input(enabled);
	update_configuration_warnings();
}

bool MusicGestureModifier3D::is_midi_input_enabled() const {
	return static_cast<bool>(midi_);
}

void MusicGestureModifier3D::_input(const gd::Ref<gd::InputEvent> &event) {
	const FrameCostMeter meter;
	const auto message = object_cast<gd::InputEventMIDI>(*event);
	if (!midi_ || !message) {
		return;
	}
	// InputEventMIDI has no time stamp, and Godot hands over the input that came in since the last
	// frame at the start of the next: pushed without a time, the event is stamped with the analyser's
	// latest frame and applied on the next frame this modifier steps, in this very process frame.
	const int status = static_cast<int>((message.get_message() << 4) | (message.get_channel() & 15));
	const bool control = message.get_message() == gd::MIDI_MESSAGE_CONTROL_CHANGE;
	const auto data1 = static_cast<int>(control ? message.get_controller_number() : message.get_pitch());
	const auto data2 = static_cast<int>(control ? message.get_controller_value() : message.get_velocity());
	if (const auto live =
					midi::Event::channel_message(std::numeric_limits<double>::quiet_NaN(), status, data1, data2)) {
		midi_->push(*live);
	}
}

void MusicGestureModifier3D::set_profile(const gd::Ref<GestureProfile> &profile) {
	profile_ = profile;
	profile_stale_ = true;
}

gd::Ref<GestureProfile> MusicGestureModifier3D::get_profile() const {
	return profile_;
}

void MusicGestureModifier3D::set_expressiveness(double value) {
	expressiveness_ = std::clamp(value, 0.0, 2.0);
	profile_stale_ = true;
}

double MusicGestureModifier3D::get_expressiveness() const {
	return expressiveness_;
}

void MusicGestureModifier3D::set_bone_map(const gd::Ref<gd::BoneMap> &bone_map) {
	bone_map_ = bone_map;
	retarget_.unbind();
	update_configuration_warnings();
}

gd::Ref<gd::BoneMap> MusicGestureModifier3D::get_bone_map() const {
	return bone_map_;
}

gd::PackedStringArray MusicGestureModifier3D::get_missing_bones() const {
	gd::PackedStringArray missing;
	// The parent, not get_skeleton(): that is only set once the modifier has processed.
	const auto skeleton = object_cast<gd::Skeleton3D>(get_parent());
	for (const body::JointInfo &joint : body::joints()) {
		if (!skeleton || skeleton.find_bone(SkeletonRetarget::bone_name(joint, bone_map_)) < 0) {
			missing.push_back(gd::String(joint.name));
		}
	}
	return missing;
}

gd::Dictionary MusicGestureModifier3D::get_features() const {
	return feature_dictionary(stepper_.last_frame());
}

gd::Dictionary MusicGestureModifier3D::get_gesture_weights() const {
	gd::Dictionary weights;
	const gestures::GestureProfile &profile = stepper_.engine().gliding_profile();
	for (const gestures::ProfileField &field : gestures::profile_fields()) {
		if ((field.section == "mix" && field.name != "response_seconds") || field.name == "weight") {
			weights.set(gd::Variant(gd::String(GestureProfile::property_name(field))),
					gd::Variant(double{field.read(profile)}));
		}
	}
	return weights;
}

void MusicGestureModifier3D::set_editor_preview(bool enabled) {
	editor_preview_ = enabled;
}

bool MusicGestureModifier3D::is_editor_preview_enabled() const {
	return editor_preview_;
}

void MusicGestureModifier3D::reset() {
	stepper_.restart();
	retarget_.unbind();
	beats_ = 0;
}

gestures::GestureProfile MusicGestureModifier3D::effective_profile() const {
	gestures::GestureProfile values = profile_.is_valid() ? profile_->values() : gestures::GestureProfile{};
	values.mix.expressiveness *= static_cast<float>(expressiveness_);
	return values;
}

gd::Node MusicGestureModifier3D::source_player() const {
	if (source_.is_empty()) {
		return gd::Node();
	}
	source_lookups.fetch_add(1, std::memory_order_relaxed);
	return get_node_or_null(source_);
}

void MusicGestureModifier3D::_notification(int what) {
	if (what == gd::Node::NOTIFICATION_READY && midi_ && !gd::Engine::singleton().is_editor_hint()) {
		open_midi_inputs_once();
		set_process_input(true);
	}
	if (what == gd::Node::NOTIFICATION_PARENTED || what == gd::Node::NOTIFICATION_UNPARENTED) {
		retarget_.unbind();
		update_configuration_warnings();
	}
	if (what == gd::Node::NOTIFICATION_ENTER_TREE || what == gd::Node::NOTIFICATION_EXIT_TREE) {
		source_stale_ = true; // the source path may lead elsewhere from here
	}
}

gd::PackedStringArray MusicGestureModifier3D::_get_configuration_warnings() const {
	gd::PackedStringArray warnings;
	if (!object_cast<gd::Skeleton3D>(get_parent())) {
		warnings.push_back("MusicGestureModifier3D only works as a child of a Skeleton3D.");
		return warnings;
	}
	const gd::PackedStringArray missing = get_missing_bones();
	if (!missing.is_empty()) {
		std::string names;
		for (int64_t i = 0; i < missing.size(); ++i) {
			names += (i ? ", " : "") + missing[i].utf8();
		}
		warnings.push_back(gd::String("The skeleton has no bones for " + names +
									  " (SkeletonProfileHumanoid names, or the names bone_map gives them); gestures on "
									  "them are skipped."));
	}
	if (!live_problem_.empty()) {
		warnings.push_back(gd::String("Live audio is not listened to: " + live_problem_ + "."));
	}
	if (!model_problem_.empty()) {
		warnings.push_back(gd::String("The model is not used (" + model_problem_ + "); procedural gestures carry on."));
	}
	if (source_.is_empty()) {
		if (!midi_ && !has_bus_) {
			warnings.push_back("No source: set one to an AudioStreamPlayer or AudioStreamPlayer3D, or name a bus to "
							   "listen to. Without music the character only breathes.");
		}
		if (has_bus_ && live_problem_.empty() && gd::AudioServer::singleton().get_bus_index(bus_) < 0) {
			warnings.push_back(gd::String("There is no audio bus '" + bus_.utf8() + "'."));
		}
	} else {
		if (has_bus_) {
			warnings.push_back("bus is not listened to while a source is set (the source's own bus is, for live "
							   "streams).");
		}
		const gd::Node node = source_player();
		if (!node) {
			warnings.push_back(gd::String("source '" + source_.to_string().utf8() + "' finds no node."));
		} else if (!object_cast<gd::AudioStreamPlayer>(node) && !object_cast<gd::AudioStreamPlayer3D>(node)) {
			warnings.push_back("source must be an AudioStreamPlayer or AudioStreamPlayer3D.");
		} else {
			const gd::Ref<gd::AudioStream> stream = stream_of(node);
			if (stream.is_null()) {
				warnings.push_back("The source player has no stream: give it a music file (or an AudioStreamMicrophone "
								   "to follow live sound). Until it plays, the character only breathes.");
			}
			const bool microphone = stream.is_valid() && stream->is_class("AudioStreamMicrophone");
			if (microphone && !gd::ProjectSettings::singleton().get_setting("audio/driver/enable_input").as<bool>()) {
				warnings.push_back("The source plays a microphone, but audio input is off: turn on Project Settings > "
								   "Audio > Driver > Enable Input.");
			}
		}
	}
	// Said when MIDI is all the character listens to. Only a running game opens the MIDI inputs (an
	// editor holding a Windows MIDI device would keep the game from opening it), and only once they
	// are open are the connected ones known.
	const bool only_midi = midi_ && source_.is_empty() && !has_bus_;
	if (only_midi && !gd::Engine::singleton().is_editor_hint()) {
		open_midi_inputs_once();
	}
	if (only_midi && !gd::Engine::singleton().is_editor_hint() &&
			gd::OS::singleton().get_connected_midi_inputs().is_empty()) {
		const std::string why = midi_driver_loaded()
										? "plug the instrument in (USB, or a MIDI interface) before the game starts; "
										  "Godot lists the inputs it finds when it opens them. Until then the "
										  "character only breathes."
										: "MIDI instruments are not opened under the " +
												  gd::AudioServer::singleton().get_driver_name().utf8() +
												  " audio driver (Godot's MIDI input on Linux needs the ALSA or "
												  "PulseAudio driver). Notes sent through Input still reach the "
												  "character.";
		warnings.push_back(gd::String("midi_input is on, but no MIDI input is connected: " + why));
	}
	return warnings;
}

void MusicGestureModifier3D::_skeleton_changed(gd::Skeleton3D, gd::Skeleton3D) {
	retarget_.unbind();
	update_configuration_warnings();
}

void MusicGestureModifier3D::_validate_property(gd::PropertyInfo &property) const {
	if (property.name == "bus" && !source_.is_empty()) {
		property.usage &= ~gd::PROPERTY_USAGE_EDITOR;
	}
}

void MusicGestureModifier3D::bind_skeleton(const gd::Skeleton3D &skeleton) {
	retarget_.bind(skeleton, bone_map_);
	emit_signal(*signal_names.skeleton_bound, int64_t{retarget_.mapped_count()}, get_missing_bones());
}

// The music's events, as the modifier's signals.
struct MusicGestureModifier3D::Signals final : performance::EventListener {
	explicit Signals(MusicGestureModifier3D *modifier) : modifier(modifier) {}
	void heard(const gestures::GestureEvents &events) override { modifier->emit_events(events); }
	MusicGestureModifier3D *modifier;
};

// Live notes, made into frames as they are stepped.
struct MusicGestureModifier3D::LiveNotes final : performance::FrameMaker {
	explicit LiveNotes(midi::SymbolicAnalyzer *analyzer) : analyzer(analyzer) {}
	features::Frame next_frame() override { return analyzer->next_frame(); }
	midi::SymbolicAnalyzer *analyzer;
};

void MusicGestureModifier3D::check_model() {
	if (model_problem_.empty() && stepper_.has_model()) {
		std::string failure = stepper_.model_failure();
		if (!failure.empty()) {
			model_problem_ = std::move(failure); // once: the model now predicts its rest pose
			GD_ERROR("MusicGestureModifier3D: the model failed, procedural gestures carry on: " + model_problem_);
			update_configuration_warnings();
		}
	}
}

void MusicGestureModifier3D::emit_events(const gestures::GestureEvents &events) {
	if (events.beat) {
		emit_signal(*signal_names.beat, ++beats_, double{events.beat_strength});
	}
	if (events.onset) {
		emit_signal(*signal_names.onset, double{events.onset_strength});
	}
	if (events.phrase_started) {
		emit_signal(*signal_names.phrase_started);
	}
}

const LiveAnalysis *MusicGestureModifier3D::listen_live(const gd::StringName *bus) {
	// The editor's preview leaves the buses alone: an effect added there could be saved into the
	// project's bus layout.
	if (!bus || gd::Engine::singleton().is_editor_hint()) {
		live_.reset();
		return nullptr;
	}
	// A bus renamed (or removed) while listened to: the analysis hears another bus or none; the
	// bus of this name is looked for anew, and its absence said.
	if (live_ && live_->bus() == *bus && live_->on_its_bus()) {
		return live_.get();
	}
	live_.reset();
	const bool failed_before = !live_problem_.empty() && failed_bus_ == *bus;
	if (failed_before && gd::AudioServer::singleton().get_bus_index(*bus) < 0) {
		return nullptr; // said once; tried again once the bus exists
	}
	std::string problem;
	live_ = LiveAnalysis::shared(*bus, frame_rate, &problem);
	if (!live_) {
		if (!failed_before || problem != live_problem_) {
			GD_ERROR("MusicGestureModifier3D: cannot listen to bus '" + bus->utf8() + "': " + problem);
			live_problem_ = problem;
			failed_bus_ = *bus;
			update_configuration_warnings();
		}
		return nullptr;
	}
	if (!live_problem_.empty()) {
		live_problem_.clear();
		update_configuration_warnings();
	}
	return live_.get();
}

void MusicGestureModifier3D::follow_profile() {
	const uint64_t revision = profile_.is_valid() ? profile_->revision() : 0;
	if (profile_stale_ || revision != profile_revision_) {
		stepper_.set_profile(effective_profile());
		profile_revision_ = revision;
		profile_stale_ = false;
	}
}

PlayerClock *MusicGestureModifier3D::source_clock() {
	// Looked up when the source is set, when the modifier enters or leaves the tree, when the player
	// found comes back into the tree (it may be elsewhere now) or is freed; while it finds none,
	// again every source_retry_frames (a player added later).
	if (player_clock_) {
		const bool present = player_clock_->present();
		if (present && !source_stale_) {
			return player_clock_.get();
		}
		if (!present && player_clock_->alive()) {
			source_stale_ = true;
			return nullptr;
		}
	}
	const int64_t frame = gd::Engine::singleton().get_process_frames();
	if (!source_stale_ && !player_clock_ && frame - source_looked_up_ < source_retry_frames) {
		return nullptr;
	}
	source_stale_ = false;
	source_looked_up_ = frame;
	player_clock_.reset();
	const gd::Node node = source_player();
	if (node && (object_cast<gd::AudioStreamPlayer>(node) || object_cast<gd::AudioStreamPlayer3D>(node))) {
		player_clock_ = PlayerClock::shared(node);
	}
	return player_clock_.get();
}

gd::Dictionary MusicGestureModifier3D::get_frame_counters() {
	gd::Dictionary counts;
	const auto count = [&counts](const char *name, const gd::Variant &value) {
		counts.set(gd::Variant(gd::String(name)), value);
	};
	count("scene", gd::Variant(source_lookups.load(std::memory_order_relaxed)));
	count("registry", gd::Variant(util::shared_registry_lookups()));
	count("player_queries", gd::Variant(PlayerClock::queries()));
	const FrameCost cost = frame_cost_totals();
	count("costs_counted", gd::Variant(frame_cost_counted()));
	count("allocations", gd::Variant(cost.allocations));
	count("locks", gd::Variant(cost.locks));
	return counts;
}

void MusicGestureModifier3D::_process_modification_with_delta(double delta) {
	const FrameCostMeter meter;
	gd::Skeleton3D skeleton = get_skeleton();
	if (!skeleton || (!editor_preview_ && gd::Engine::singleton().is_editor_hint())) {
		return;
	}
	if (!retarget_.bound_to(skeleton)) {
		bind_skeleton(skeleton);
	}
	follow_profile();

	PlayerClock *clock = source_clock();
	const PlayerState &player = clock ? clock->now() : PlayerState::none();
	const gd::StringName *live_bus =
			player.plays_live() ? &player.bus : (source_.is_empty() && has_bus_ ? &bus_ : nullptr);
	Signals signals(this);
	int64_t stepped = 0; // frames of music with a position
	if (player.plays_stream()) {
		live_.reset();
		if (!analysis_ || analysis_->stream() != player.stream.ptr()) { // a new stream: a registry look-up
			analysis_ = StreamAnalysis::shared(
					player.stream, frame_rate, static_cast<double>(gd::AudioServer::singleton().get_mix_rate()));
			if (writing_movie()) {
				analysis_->wait(); // every frame there before the first is drawn
			}
		}
		stepper_.set_length(analysis_->length_seconds());
		stepped = stepper_.advance_to(player.heard_seconds, *analysis_, &signals);
	} else if (const LiveAnalysis *live = listen_live(live_bus)) {
		stepper_.set_length(0.0);
		stepped = stepper_.advance_to(live->heard_seconds(), *live, &signals);
	} else {
		stepper_.set_length(0.0);
		LiveNotes notes(midi_.get());
		stepper_.advance_by(delta, midi_ ? &notes : nullptr, &signals);
	}
	// The live notes' clock runs on while other music drives the gestures, so a note played now is
	// timed right when MIDI takes over (its frames are not used meanwhile).
	for (int64_t k = 0; midi_ && k < stepped; ++k) {
		midi_->next_frame();
	}
	check_model();
	retarget_.apply(skeleton, stepper_.pose());
}

gd::Ref<GestureBake> MusicGestureModifier3D::start_bake(const gd::Ref<gd::RefCounted> &music, int64_t fps) {
	return make_bake(music, fps, "start_bake");
}

gd::Ref<gd::Animation> MusicGestureModifier3D::bake_animation(const gd::Ref<gd::RefCounted> &music, int64_t fps) {
	gd::Ref<GestureBake> bake = make_bake(music, fps, "bake_animation");
	if (bake.is_null()) {
		return {};
	}
	bake->finish();
	return bake->get_animation();
}

gd::Ref<GestureBake> MusicGestureModifier3D::make_bake(
		const gd::Ref<gd::RefCounted> &music, int64_t fps, const char *method) const {
	const std::string context = std::string("MusicGestureModifier3D.") + method + ": ";
	const auto skeleton = object_cast<gd::Skeleton3D>(get_parent());
	if (!skeleton) {
		GD_ERROR(context + "the modifier must be a child of a Skeleton3D");
		return {};
	}
	const auto *sequence = music.is_valid() ? gd::instance_of<MidiSequence>(music.ptr()) : nullptr;
	const gd::Ref<gd::AudioStream> stream(music.is_valid() ? object_cast<gd::AudioStream>(*music) : gd::AudioStream());
	if (sequence ? sequence->get_event_count() == 0 : stream.is_null() || !(stream->get_length() > 0.0)) {
		GD_ERROR(context + (sequence ? "the MIDI sequence is empty"
									 : "the stream is missing or has no length (and is no MidiSequence)"));
		return {};
	}
	if (fps < 1 || fps > 1000) {
		GD_ERROR(context + "fps must be 1 to 1000, not " + std::to_string(fps));
		return {};
	}
	// The model as it was loaded, not the file as it is now: a file rewritten, cut short or deleted
	// since changes nothing until `model` is set again.
	std::unique_ptr<model::GestureModel> bake_model;
	if (const std::string *bytes = stepper_.model_bytes(); bytes && model_problem_.empty()) {
		std::string model_error;
		bake_model = model::GestureModel::load_memory(bytes->data(), bytes->size(), &model_error);
	}
	GestureBake::Setup setup{
			skeleton, bone_map_, effective_profile(), std::move(bake_model), stream, {}, 0.0, fps, frame_rate};
	if (sequence) {
		setup.frames = sequence->frames(frame_rate, false); // beats from the notes, as when played live
		setup.length_seconds = sequence->get_duration();
	}
	auto bake = gd::create_ref<GestureBake>();
	bake->start(std::move(setup));
	return bake;
}

} // namespace cadenza
