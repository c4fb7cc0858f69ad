// GestureProfile: every procedural gesture parameter as a Resource, so designers keep, share and
// swap them as .tres files. Its properties are the core profile's field table (one indexed property
// per field, grouped by gesture), so names and ranges are the same everywhere.
//
// The inspector shows the designer's controls first (the Style group: energy, rhythm versus melody,
// calm versus restless) and every detailed field under Details, folded. The two macros are shown
// but not saved as themselves: moving one writes the fields it drives, and what is saved is those
// fields and, as style_*, where the macro stood; loading sets them back without moving anything.
// Old names (mix_expressiveness, mix_procedural) still set what they set, for files saved before.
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
	// The whole-number fields (sway_period_beats, phrase_seed), as int properties.
	void set_integer_parameter(int64_t index, int64_t value);
	int64_t get_integer_parameter(int64_t index) const;
	// The macros: moving one writes the fields it drives.
	void set_rhythm_versus_melody(double value);
	double get_rhythm_versus_melody() const;
	void set_calm_versus_restless(double value);
	double get_calm_versus_restless() const;
	// The old mix_procedural: folded into the gesture weights before they are next read, so a file
	// saved with it loads as it played whatever the order of its lines.
	void set_procedural_share(double value);
	double get_procedural_share() const;

	// A new profile holding a shipped preset; null (with an error) for an unknown name.
	static gd::Ref<GestureProfile> preset(const gd::String &name);
	static gd::PackedStringArray get_preset_names();
	// The property a profile field is exposed as: "section_name" (head_bob_weight).
	static std::string property_name(const gestures::ProfileField &field);
	gd::String to_text() const;
	// Replaces every value from a profile text; on a broken text keeps the values and says why.
	gd::Error load_text(const gd::String &text);

	const gestures::GestureProfile &values() const;
	void set_values(const gestures::GestureProfile &values);
	// Counts the changes: a character takes the values again only when it has moved on.
	uint64_t revision() const { return revision_; }

private:
	void fold_procedural() const;
	void changed(); // a new revision, and the resource's `changed` signal

	// Mutable so that reading folds a pending mix_procedural in (see set_procedural_share).
	mutable gestures::GestureProfile values_;
	mutable float pending_procedural_ = 1.0f;
	uint64_t revision_ = 0;
};

} // namespace cadenza
