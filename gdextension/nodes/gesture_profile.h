// GestureProfile: every procedural gesture parameter as a Resource, so designers keep, share and
// swap them as .tres files. Its properties are the core profile's field table (one indexed property
// per field, grouped by gesture), so names and ranges are the same everywhere.
#pragma once

#include "binding/class_db.h"
#include "core/gestures/gesture_profile.h"

namespace cadenza {

class GestureProfile : public gd::Extension<GestureProfile, gd::Resource> {
public:
	static constexpr const char *class_name = "GestureProfile";
	static void bind_members(gd::ClassBinder<GestureProfile> &b);

	void set_parameter(int64_t index, double value);
	double get_parameter(int64_t index) const;
	// A new profile holding a shipped preset; null (with an error) for an unknown name.
	static gd::Ref<GestureProfile> preset(const gd::String &name);
	static gd::PackedStringArray get_preset_names();
	// The property a profile field is exposed as: "section_name" (head_bob_weight).
	static std::string property_name(const gestures::ProfileField &field);
	gd::String to_text() const;
	// Replaces every value from a profile text; on a broken text keeps the values and says why.
	gd::Error load_text(const gd::String &text);

	const gestures::GestureProfile &values() const { return values_; }
	void set_values(const gestures::GestureProfile &values);

private:
	gestures::GestureProfile values_;
};

} // namespace cadenza
