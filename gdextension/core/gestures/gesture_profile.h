// Every parameter of the procedural gestures, in one structure: what the Godot layer exposes as a
// Resource and what presets and profile files hold. `profile_fields()` lists each parameter once,
// with its range, so the text format, presets and the editor all agree on names and limits.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace cadenza::gestures {

// How the gestures are mixed: the learned model's and the procedural gestures' shares, a global
// factor, per-region masks, and how quickly changes of these (a slider dragged) are followed.
struct MixParameters {
	float learned = 0.3f; // the shipped model is not timed to the notes: it must not drown the gestures that are
	float procedural = 1.0f;
	float expressiveness = 1.0f;
	float head = 1.0f, torso = 1.0f, left_arm = 1.0f, right_arm = 1.0f;
	float response_seconds = 0.25f;
};

// How loud is loud: the music's envelope in dBFS is mapped to a level of 0 at `quiet_db` and 1 at
// `loud_db`, which scales every gesture's magnitude. With `relative` 1 a quiet performance is first
// lifted so that its own recent loud passages reach `loud_db` (and its softest notes' velocities a
// forte's), so it moves as the same music played loud; 0 maps the dBFS and velocities as they are.
struct DynamicsParameters {
	float quiet_db = -50.0f;
	float loud_db = -12.0f;
	float relative = 1.0f; // 0 absolute .. 1 relative to the performance's own range (music_state.h)
};

// A nod into every beat, fastest `lead_seconds` before it, as players do; depth follows the
// beat's accent and the level.
struct HeadBobParameters {
	float weight = 1.0f;
	float depth_degrees = 6.0f;
	float lead_seconds = 0.015f;
	float accent_weight = 0.5f; // 0: every beat alike; 1: depth proportional to the accent
};

// The upper body rocks forward and back with the notes, turning on each (gestures/note_pulse.h).
struct PulseParameters {
	float weight = 1.0f;
	float depth_degrees = 10.0f; // from the forward end of the rock to the back
};

// Side-to-side torso sway over `period_beats` beats (0: free, every `free_period_seconds`),
// amplitude scaled by the smoothed level.
struct SwayParameters {
	float weight = 1.0f;
	float amplitude_degrees = 1.0f;
	float period_beats = 2.0f; // 0, 1, 2 or 4
	float free_period_seconds = 4.0f;
	float twist = 0.3f; // share of the sway that turns the torso rather than tilting it
};

// Rising and leaning back on a sustained loud note, as clarinettists lift their instrument.
struct LiftParameters {
	float weight = 1.0f;
	float lean_degrees = 5.0f;
	float rise_centimetres = 1.0f;
	float hold_seconds = 0.4f; // how long a note must ring, with no new onset, to count as sustained
	float threshold = 0.6f;	   // level above which it counts as loud
	float response_seconds = 0.8f;
};

// Head and shoulders follow the melody up and down, relative to the notes just before.
struct PitchFollowParameters {
	float weight = 1.0f;
	float head_degrees_per_octave = 3.0f;
	float shoulder_degrees_per_octave = 1.5f;
	float memory_seconds = 2.0f; // how far back "the notes before" reach
};

// A new posture at the start of a phrase: after `silence_seconds` of quiet, or at an onset
// stronger than `onset_strength`.
struct PhraseParameters {
	float weight = 1.0f;
	float amplitude_degrees = 3.0f;
	float silence_seconds = 0.8f;
	float onset_strength = 0.95f;
	float settle_seconds = 1.2f;
	float seed = 1.0f; // which postures, reproducibly
};

// Both shoulders lift on accented beats and strong onsets and sink back over `release_seconds`.
struct ShrugParameters {
	float weight = 1.0f;
	float lift_degrees = 1.2f;
	float threshold = 0.6f; // accent or onset strength that starts a shrug
	float release_seconds = 0.35f;
};

// The idle that keeps the character alive in silence and with every gesture off. Independent of
// the mix: only `depth_degrees` 0 stops it.
struct BreathingParameters {
	float depth_degrees = 2.0f;
	float breaths_per_minute = 14.0f;
};

// Gestures grow over the first `ramp_in_seconds` of a performance and, when its length is known,
// shrink over the last `ramp_out_seconds`, from `start_scale`. Off at weight 0.
struct ArcParameters {
	float weight = 0.0f;
	float ramp_in_seconds = 10.0f;
	float ramp_out_seconds = 10.0f;
	float start_scale = 0.4f;
};

struct GestureProfile {
	MixParameters mix;
	DynamicsParameters dynamics;
	HeadBobParameters head_bob;
	PulseParameters pulse;
	SwayParameters sway;
	LiftParameters lift;
	PitchFollowParameters pitch_follow;
	PhraseParameters phrase;
	ShrugParameters shrug;
	BreathingParameters breathing;
	ArcParameters arc;

	friend bool operator==(const GestureProfile &, const GestureProfile &);
};

struct ProfileField {
	std::string_view section, name; // written "section.name" in profile files
	float minimum, maximum, step;	// step 0: continuous
	std::string_view unit;
	float &(*value)(GestureProfile &);
	float (*read)(const GestureProfile &);
};

std::span<const ProfileField> profile_fields();
const ProfileField *find_profile_field(std::string_view key); // "section.name"

// Brings every value into its field's range (and onto its step), so no setter can break the gestures.
void clamp_profile(GestureProfile &profile);

// The text format: a version line, then one "section.name = value" per line; '#' starts a comment.
std::string profile_to_text(const GestureProfile &profile);
// Fields a text leaves out keep their defaults. On error returns nothing and says which line and why.
std::optional<GestureProfile> profile_from_text(std::string_view text, std::string *error);

// Presets modelled on the expressive intentions the thesis's dataset was recorded with, plus one for
// strongly rhythmic music: "still", "normal", "exaggerated", "rhythmic".
std::span<const std::string_view> preset_names();
// "still, normal, exaggerated, rhythmic": the names for messages.
std::string preset_list();
std::optional<GestureProfile> preset(std::string_view name);

} // namespace cadenza::gestures
