#include "nodes/midi_sequence.h"

#include "binding/errors.h"
#include "core/midi/symbolic_analyzer.h"
#include "nodes/feature_dictionary.h"

#include <span>
#include <string>

namespace cadenza {

namespace {

constexpr int64_t max_frame_rate = 1000;

} // namespace

void MidiSequence::bind_members(gd::ClassBinder<MidiSequence> &b) {
	using Self = MidiSequence;
	b.method("load", &Self::load, {"path"});
	b.method("get_event_count", &Self::get_event_count);
	b.method("get_duration", &Self::get_duration);
	b.method("get_event_time", &Self::get_event_time, {"index"});
	b.method("get_event", &Self::get_event, {"index"});
	b.method("analyze", &Self::analyze, {"frame_rate", "use_tempo_map"},
			{gd::Variant(int64_t{100}), gd::Variant(false)});
}

gd::Error MidiSequence::load(const gd::String &path) {
	file_ = {};
	const std::string name = path.utf8();
	// Checked first, so a missing file gets this message rather than FileAccess's.
	if (!gd::FileAccess::file_exists(path)) {
		GD_ERROR("MidiSequence.load: no file '" + name + "'");
		return gd::ERR_FILE_NOT_FOUND;
	}
	// Through FileAccess, so res:// and user:// paths work, in exported games too.
	const gd::PackedByteArray bytes = gd::FileAccess::get_file_as_bytes(path);
	midi::SmfResult smf = midi::parse_smf(std::span(bytes.data(), static_cast<size_t>(bytes.size())));
	if (!smf.ok()) {
		GD_ERROR("MidiSequence.load: '" + name + "' is not a readable MIDI file: " + smf.error.describe());
		return gd::ERR_PARSE_ERROR;
	}
	file_ = std::move(*smf.file);
	return gd::OK;
}

int64_t MidiSequence::get_event_count() const {
	return static_cast<int64_t>(file_.events.size());
}

double MidiSequence::get_duration() const {
	return file_.duration;
}

bool MidiSequence::check_index(int64_t index, const char *method) const {
	if (index < 0 || index >= get_event_count()) {
		GD_ERROR(std::string("MidiSequence.") + method + ": index " + std::to_string(index) + " is outside 0.." +
				 std::to_string(get_event_count() - 1));
		return false;
	}
	return true;
}

double MidiSequence::get_event_time(int64_t index) const {
	return check_index(index, "get_event_time") ? file_.events[static_cast<size_t>(index)].time : 0.0;
}

gd::Ref<gd::InputEventMIDI> MidiSequence::get_event(int64_t index) const {
	if (!check_index(index, "get_event")) {
		return {};
	}
	const midi::Event &event = file_.events[static_cast<size_t>(index)];
	auto message = gd::create_ref<gd::InputEventMIDI>();
	message->set_channel(event.channel);
	// Fields as Godot's own MIDI driver fills them for each message.
	switch (event.type) {
		case midi::EventType::NoteOff:
		case midi::EventType::NoteOn:
			message->set_message(
					event.type == midi::EventType::NoteOn ? gd::MIDI_MESSAGE_NOTE_ON : gd::MIDI_MESSAGE_NOTE_OFF);
			message->set_pitch(event.number);
			message->set_velocity(event.value);
			break;
		case midi::EventType::PolyPressure:
			message->set_message(gd::MIDI_MESSAGE_AFTERTOUCH);
			message->set_pitch(event.number);
			message->set_pressure(event.value);
			break;
		case midi::EventType::ControlChange:
			message->set_message(gd::MIDI_MESSAGE_CONTROL_CHANGE);
			message->set_controller_number(event.number);
			message->set_controller_value(event.value);
			break;
		case midi::EventType::ProgramChange:
			message->set_message(gd::MIDI_MESSAGE_PROGRAM_CHANGE);
			message->set_instrument(event.number);
			break;
		case midi::EventType::ChannelPressure:
			message->set_message(gd::MIDI_MESSAGE_CHANNEL_PRESSURE);
			message->set_pressure(event.value);
			break;
		case midi::EventType::PitchBend:
			message->set_message(gd::MIDI_MESSAGE_PITCH_BEND);
			message->set_pitch(event.bend + 8192);
			break;
	}
	return message;
}

gd::Array MidiSequence::analyze(int64_t frame_rate, bool use_tempo_map) const {
	gd::Array frames;
	if (get_event_count() == 0) {
		return frames;
	}
	if (frame_rate < 1 || frame_rate > max_frame_rate) {
		GD_ERROR("MidiSequence.analyze: frame_rate must be 1 to 1000, not " + std::to_string(frame_rate));
		return frames;
	}
	for (const features::Frame &frame : this->frames(frame_rate, use_tempo_map)) {
		frames.append(gd::Variant(feature_dictionary(frame)));
	}
	return frames;
}

std::vector<features::Frame> MidiSequence::frames(int64_t frame_rate, bool use_tempo_map) const {
	midi::SymbolicConfig config;
	config.frame_rate = static_cast<int>(frame_rate);
	config.beats_from_onsets = !use_tempo_map;
	return midi::analyze_file(file_, config);
}

} // namespace cadenza
