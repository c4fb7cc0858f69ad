#include "nodes/gesture_profile.h"

#include "binding/errors.h"

#include <cctype>
#include <string>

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

std::string range_hint(const gestures::ProfileField &field) {
	const float step = field.step > 0.0f ? field.step : 0.001f;
	std::string hint = std::to_string(field.minimum) + "," + std::to_string(field.maximum) + "," + std::to_string(step);
	if (!field.unit.empty()) {
		hint += ",suffix:" + std::string(field.unit);
	}
	return hint;
}

} // namespace

void GestureProfile::bind_members(gd::ClassBinder<GestureProfile> &b) {
	using Self = GestureProfile;
	b.method("set_parameter", &Self::set_parameter, {"index", "value"});
	b.method("get_parameter", &Self::get_parameter, {"index"});
	b.method("preset", &Self::preset, {"name"});
	b.method("get_preset_names", &Self::get_preset_names);
	b.method("to_text", &Self::to_text);
	b.method("load_text", &Self::load_text, {"text"});
	// Mix and Dynamics are groups of their own; every gesture is a subgroup of Gestures.
	std::string_view section;
	int64_t index = 0;
	for (const gestures::ProfileField &field : gestures::profile_fields()) {
		if (field.section != section) {
			const bool gesture = field.section != "mix" && field.section != "dynamics";
			if (gesture && (section == "mix" || section == "dynamics")) {
				b.group("Gestures");
			}
			section = field.section;
			const std::string prefix = std::string(section) + "_";
			if (gesture) {
				b.subgroup(title(section).c_str(), prefix.c_str());
			} else {
				b.group(title(section).c_str(), prefix.c_str());
			}
		}
		b.indexed_property({property_name(field).c_str(), gd::PROPERTY_HINT_RANGE, range_hint(field)}, "set_parameter",
				"get_parameter", index++);
	}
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
	fields[static_cast<size_t>(index)].value(values_) = static_cast<float>(value);
	gestures::clamp_profile(values_);
	emit_changed();
}

double GestureProfile::get_parameter(int64_t index) const {
	const auto fields = gestures::profile_fields();
	if (index < 0 || index >= static_cast<int64_t>(fields.size())) {
		GD_ERROR("GestureProfile: no parameter " + std::to_string(index));
		return 0.0;
	}
	return fields[static_cast<size_t>(index)].read(values_);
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
	return gd::String(gestures::profile_to_text(values_));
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
	gestures::clamp_profile(values_);
	emit_changed();
}

} // namespace cadenza
