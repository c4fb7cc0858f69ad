// Every parameter of the procedural gestures, in one structure: what the Godot layer exposes as a
// Resource and what presets and profile files hold. `profile_fields()` lists each parameter once,
// with its range, so the text format, presets and the editor all agree on names and limits.
//
// On top of them are the designer's controls, named for what a viewer sees: energy (how much the
// whole body moves: mix.expressiveness), rhythm versus melody and calm versus restless. The last two
// are macros: set_rhythm_versus_melody() and set_calm_versus_restless() write the detailed fields
// they drive (macro_fields() lists them) and keep where they were set; a detailed field changed
// afterwards changes only itself. tests/unit/test_designer_layer.cpp measures what each does to the
// motion.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace cadenza::gestures {

// Where the two macros were last set (see set_rhythm_versus_melody, set_calm_versus_restless). The
// engine reads the fields they wrote, never these.
struct StyleParameters {
	float rhythm_versus_melody = 0.5f; // 0: keeps the beat; 1: follows the melody and phrasing
	float calm_versus_restless = 0.5f; // 0: slow, long-held postures; 1: quick, often changing
};

// How the gestures are mixed: the learned model's share, a global factor (the designer's energy),
// per-region masks, and how quickly changes of these (a slider dragged) are followed. A gesture's
// size is its depth times its weight and the expressiveness; only the region masks and the
// performance arc, both 1 unless set, also scale it.
struct MixParameters {
	float learned = 0.3f; // the shipped model is not timed to the notes: it must not drown the gestures that are
	// Profile text version 1's share of the procedural gestures, no longer a factor of its own: a
	// value other than 1 is folded into the gesture weights (clamp_profile), which then hold it.
	float procedural = 1.0f;
	float expressiveness = 1.0f;
	float head = 1.0f, torso = 1.0f, left_arm = 1.0f, right_arm = 1.0f;
	float response_seconds = 0.25f;
};

// How loud is loud: the music's envelope in dBFS is mapped to a level of 0 at `quiet_db` and 1 at
// `loud_db`, which scales every gesture's magnitude. With `relative` 1 the envelope is first shifted
// so that the performance's own recent loud passages read as `loud_db` (a quiet one lifted, a loud
// one lowered) and a soft player's strongest velocities lifted to a forte's, so the same music
// moves alike at any level and its dynamics show; 0 maps the dBFS and velocities as they are.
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
	StyleParameters style;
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
	bool legacy = false; // read from old texts, never written (mix.procedural)
};

std::span<const ProfileField> profile_fields();
const ProfileField *find_profile_field(std::string_view key); // "section.name"

// Brings every value into its field's range (and onto its step), so no setter can break the gestures,
// and folds a legacy mix.procedural into the gesture weights.
void clamp_profile(GestureProfile &profile);

// Moves rhythm_versus_melody to `value` (0 to 1) and writes the gesture weights it drives: the beat's
// gestures (head bob, pulse, sway, shrug) and the melody's (pitch follow, lift, phrase postures) in
// opposite directions, so that the whole body's motion stays about as large. At 0.5 every weight is 1.
void set_rhythm_versus_melody(GestureProfile &profile, float value);
// Moves calm_versus_restless to `value` (0 to 1) and writes the timings it drives: how soon and how
// fast the body reacts (lift, phrase postures, shrugs), how often a posture changes, the sway's
// period and the breathing rate. At 0.5 every timing is the default; at 0 they are 2.5 times slower
// (the lift's and the breathing's about 1.6 times), at 1 as much quicker.
void set_calm_versus_restless(GestureProfile &profile, float value);
// The fields each macro writes, as "section.name" keys.
std::span<const std::string_view> macro_fields(std::string_view macro); // "rhythm_versus_melody", ...

// The text format: a version line, then one "section.name = value" per line; '#' starts a comment.
// Version 2 (written) adds the style section and drops mix.procedural; version 1 texts still read.
std::string profile_to_text(const GestureProfile &profile);
// A text's style values are applied first, as their macros do; then every detailed field it names
// is set as written, and fields it leaves out keep what the macros gave them (the defaults, when it
// names no style). On error returns nothing and says which line and why.
std::optional<GestureProfile> profile_from_text(std::string_view text, std::string *error);

// Presets modelled on the expressive intentions the thesis's dataset was recorded with, plus one for
// strongly rhythmic music: "still", "normal", "exaggerated", "rhythmic".
std::span<const std::string_view> preset_names();
// "still, normal, exaggerated, rhythmic": the names for messages.
std::string preset_list();
std::optional<GestureProfile> preset(std::string_view name);

} // namespace cadenza::gestures
