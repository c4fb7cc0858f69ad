#include "nodes/gesture_profile.h"

#include "binding/errors.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <string_view>
#include <utility>

namespace cadenza {

namespace {

// "head_bob" -> "Head Bob", as the inspector titles groups.
std::string title(std::string_view section) {
	std::string out;
	bool start = true;
	for (const char c : section) {
		if (c == '_') {
			out += ' ';
			start = true;
		} else {
			out += start ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
			start = false;
		}
	}
	return out;
}

// Whether the field's name already says its unit ("depth_degrees" and "°"): then the inspector
// shows no suffix, which would only say it twice.
bool name_says_unit(const gestures::ProfileField &field) {
	constexpr std::pair<std::string_view, std::string_view> words[] = {{"°", "degrees"}, {"s", "seconds"},
			{"cm", "centimetres"}, {"dB", "db"}, {"/min", "per_minute"}, {"beats", "beats"}};
	for (const auto &[unit, word] : words) {
		if (field.unit == unit) {
			return field.name.find(word) != std::string_view::npos;
		}
	}
	return false;
}

std::string range_hint(const gestures::ProfileField &field) {
	const float step = field.step > 0.0f ? field.step : 0.001f;
	std::string hint = std::to_string(field.minimum) + "," + std::to_string(field.maximum) + "," + std::to_string(step);
	if (field.step == 1.0f) {
		hint = std::to_string(static_cast<int64_t>(field.minimum)) + "," +
			   std::to_string(static_cast<int64_t>(field.maximum)) + ",1,hide_slider";
	}
	if (!field.unit.empty() && !name_says_unit(field)) {
		hint += ",suffix:" + std::string(field.unit);
	}
	return hint;
}

int64_t index_of(std::string_view key) {
	const auto fields = gestures::profile_fields();
	const gestures::ProfileField *field = gestures::find_profile_field(key);
	return field ? field - fields.data() : -1;
}

} // namespace

void GestureProfile::bind_members(gd::ClassBinder<GestureProfile> &b) {
	using Self = GestureProfile;
	b.method("set_parameter", &Self::set_parameter, {"index", "value"});
	b.method("get_parameter", &Self::get_parameter, {"index"});
	b.method("set_integer_parameter", &Self::set_integer_parameter, {"index", "value"});
	b.method("get_integer_parameter", &Self::get_integer_parameter, {"index"});
	b.method("set_rhythm_versus_melody", &Self::set_rhythm_versus_melody, {"value"});
	b.method("get_rhythm_versus_melody", &Self::get_rhythm_versus_melody);
	b.method("set_calm_versus_restless", &Self::set_calm_versus_restless, {"value"});
	b.method("get_calm_versus_restless", &Self::get_calm_versus_restless);
	b.method("set_procedural_share", &Self::set_procedural_share, {"value"});
	b.method("get_procedural_share", &Self::get_procedural_share);
	b.method("preset", &Self::preset, {"name"});
	b.method("get_preset_names", &Self::get_preset_names);
	b.method("to_text", &Self::to_text);
	b.method("load_text", &Self::load_text, {"text"});

	// The designer's controls first, named for what a viewer sees. The macros are shown, not saved:
	// what they wrote is, with where they stood (style_*, below).
	constexpr uint32_t shown = gd::PROPERTY_USAGE_EDITOR, saved = gd::PROPERTY_USAGE_STORAGE;
	const int64_t expressiveness = index_of("mix.expressiveness");
	b.group("Style");
	b.indexed_property({"energy", gd::PROPERTY_HINT_RANGE,
							   range_hint(gestures::profile_fields()[static_cast<size_t>(expressiveness)])},
			"set_parameter", "get_parameter", expressiveness);
	b.property({"rhythm_versus_melody", gd::PROPERTY_HINT_RANGE, "0.000000,1.000000,0.001000", shown},
			"set_rhythm_versus_melody", "get_rhythm_versus_melody");
	b.property({"calm_versus_restless", gd::PROPERTY_HINT_RANGE, "0.000000,1.000000,0.001000", shown},
			"set_calm_versus_restless", "get_calm_versus_restless");

	// Every detailed field, a subgroup per section, in the field table's order.
	b.group("Details");
	std::string_view section;
	int64_t index = -1;
	for (const gestures::ProfileField &field : gestures::profile_fields()) {
		++index;
		if (field.legacy || field.section == "style" || index == expressiveness) {
			continue;
		}
		if (field.section != section) {
			section = field.section;
			const std::string prefix = std::string(section) + "_";
			b.subgroup(title(section).c_str(), prefix.c_str());
		}
		const std::string name = property_name(field);
		if (field.section == "sway" && field.name == "period_beats") {
			b.indexed_property({name.c_str(), gd::PROPERTY_HINT_ENUM, "Free:0,1 Beat:1,2 Beats:2,4 Beats:4"},
					"set_integer_parameter", "get_integer_parameter", index);
		} else if (field.step == 1.0f) {
			b.indexed_property({name.c_str(), gd::PROPERTY_HINT_RANGE, range_hint(field)}, "set_integer_parameter",
					"get_integer_parameter", index);
		} else {
			b.indexed_property({name.c_str(), gd::PROPERTY_HINT_RANGE, range_hint(field)}, "set_parameter",
					"get_parameter", index);
		}
	}
	for (const std::string_view macro : {"style.rhythm_versus_melody", "style.calm_versus_restless"}) {
		const int64_t at = index_of(macro);
		b.indexed_property({property_name(gestures::profile_fields()[static_cast<size_t>(at)]).c_str(),
								   gd::PROPERTY_HINT_RANGE, "0,1,0.001", saved},
				"set_parameter", "get_parameter", at);
	}
	// Names of before: settable, so files saved with them load; neither shown nor saved.
	b.indexed_property({"mix_expressiveness", gd::PROPERTY_HINT_NONE, "", gd::PROPERTY_USAGE_NONE}, "set_parameter",
			"get_parameter", expressiveness);
	b.property({"mix_procedural", gd::PROPERTY_HINT_NONE, "", gd::PROPERTY_USAGE_NONE}, "set_procedural_share",
			"get_procedural_share");
}

std::string GestureProfile::property_name(const gestures::ProfileField &field) {
	return std::string(field.section) + "_" + std::string(field.name);
}

void GestureProfile::set_parameter(int64_t index, double value) {
	const auto fields = gestures::profile_fields();
	if (index < 0 || index >= static_cast<int64_t>(fields.size())) {
		GD_ERROR("GestureProfile: no parameter " + std::to_string(index));
		return;
	}
	// No fold here: a file's weights after its mix_procedural line are scaled by it, as they played.
	fields[static_cast<size_t>(index)].value(values_) = static_cast<float>(value);
	gestures::clamp_profile(values_);
	changed();
}

double GestureProfile::get_parameter(int64_t index) const {
	const auto fields = gestures::profile_fields();
	if (index < 0 || index >= static_cast<int64_t>(fields.size())) {
		GD_ERROR("GestureProfile: no parameter " + std::to_string(index));
		return 0.0;
	}
	return fields[static_cast<size_t>(index)].read(values());
}

void GestureProfile::set_integer_parameter(int64_t index, int64_t value) {
	set_parameter(index, static_cast<double>(value));
}

int64_t GestureProfile::get_integer_parameter(int64_t index) const {
	return static_cast<int64_t>(std::lround(get_parameter(index)));
}

void GestureProfile::set_rhythm_versus_melody(double value) {
	fold_procedural();
	gestures::set_rhythm_versus_melody(values_, static_cast<float>(value));
	changed();
}

double GestureProfile::get_rhythm_versus_melody() const {
	return values_.style.rhythm_versus_melody;
}

void GestureProfile::set_calm_versus_restless(double value) {
	fold_procedural();
	gestures::set_calm_versus_restless(values_, static_cast<float>(value));
	changed();
}

double GestureProfile::get_calm_versus_restless() const {
	return values_.style.calm_versus_restless;
}

void GestureProfile::set_procedural_share(double value) {
	pending_procedural_ = std::isfinite(value) ? std::clamp(static_cast<float>(value), 0.0f, 2.0f) : 1.0f;
	changed();
}

double GestureProfile::get_procedural_share() const {
	fold_procedural();
	return 1.0; // whatever was set is in the weights now
}

void GestureProfile::changed() {
	++revision_;
	emit_changed();
}

void GestureProfile::fold_procedural() const {
	if (pending_procedural_ != 1.0f) {
		values_.mix.procedural = pending_procedural_;
		pending_procedural_ = 1.0f;
		gestures::clamp_profile(values_);
	}
}

const gestures::GestureProfile &GestureProfile::values() const {
	fold_procedural();
	return values_;
}

gd::Ref<GestureProfile> GestureProfile::preset(const gd::String &name) {
	const auto values = gestures::preset(name.utf8());
	if (!values) {
		GD_ERROR("GestureProfile: no preset '" + name.utf8() + "' (" + gestures::preset_list() + ")");
		return {};
	}
	auto profile = gd::create_ref<GestureProfile>();
	profile->set_values(*values);
	return profile;
}

gd::PackedStringArray GestureProfile::get_preset_names() {
	gd::PackedStringArray names;
	for (const std::string_view name : gestures::preset_names()) {
		names.push_back(gd::String(name));
	}
	return names;
}

gd::String GestureProfile::to_text() const {
	return gd::String(gestures::profile_to_text(values()));
}

gd::Error GestureProfile::load_text(const gd::String &text) {
	std::string error;
	const auto values = gestures::profile_from_text(text.utf8(), &error);
	if (!values) {
		GD_ERROR("GestureProfile: " + error);
		return gd::ERR_PARSE_ERROR;
	}
	set_values(*values);
	return gd::OK;
}

void GestureProfile::set_values(const gestures::GestureProfile &values) {
	values_ = values;
	pending_procedural_ = 1.0f;
	gestures::clamp_profile(values_);
	changed();
}

} // namespace cadenza
