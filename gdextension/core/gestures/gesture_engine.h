// The procedural gesture engine: every primitive, driven by the feature frames, mixed into one set
// of body offsets.
//
// It steps once per feature frame, at the feature rate, whatever the display's frame rate; a
// renderer asks for the offsets at its own time and gets them interpolated between the last two
// steps. So the same music gives the same motion at 30, 60 or 144 fps, one feature frame behind
// the features (10 ms at 100 frames/s).
//
// The mix: each primitive's offsets times its weight, plus a learned model's offsets (set_learned)
// times mix.learned; the sum times the region's mask and the global expressiveness (the designer's
// energy) and the performance arc; plus breathing, which only its own depth scales. The
// primitives see every profile value glide to a new setting through critical damping (over
// mix.response_seconds), so dragging a slider never makes the body jump; each primitive keeps its
// own output continuous in position and velocity when the features jump. A soft limit keeps every
// joint within `joint_limit` whatever the music and the settings.
//
// Bounds, per rotation component at 100 frames/s, for any features and any settings in range
// (tests/unit/test_gesture_engine.cpp checks them on random streams): acceleration at most
// `max_acceleration`, jerk at most `max_jerk` (the test prints the worst it finds, about half of
// each). The fastest gestures set them: a nod at full depth, weight and expressiveness at 400 BPM,
// whose down-stroke is never shorter than 80 ms.
#pragma once

#include "core/features/feature_schema.h"
#include "core/gestures/accent_shrug.h"
#include "core/gestures/body_offsets.h"
#include "core/gestures/breathing.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/head_bob.h"
#include "core/gestures/learned_motion.h"
#include "core/gestures/music_state.h"
#include "core/gestures/note_pulse.h"
#include "core/gestures/performance_arc.h"
#include "core/gestures/phrase_shift.h"
#include "core/gestures/pitch_follow.h"
#include "core/gestures/sustain_lift.h"
#include "core/gestures/torso_sway.h"

#include <array>
#include <vector>

namespace cadenza::gestures {

// The largest rotation the engine gives a joint, radians; the root moves at most
// `root_position_limit` metres.
float joint_limit(Joint joint);
inline constexpr float root_position_limit = 0.05f;
inline constexpr double max_acceleration = 1500.0; // rad/s^2
inline constexpr double max_jerk = 2.5e5;		   // rad/s^3

// What happened in the music on the latest step, for gameplay hooks.
struct GestureEvents {
	bool beat = false;
	float beat_strength = 0.0f;
	bool onset = false;
	float onset_strength = 0.0f;
	bool phrase_started = false;
};

class GestureEngine {
public:
	explicit GestureEngine(double frame_rate = 100.0, const GestureProfile &profile = {});

	// Takes a new profile (clamped to the fields' ranges); the gestures glide to it.
	void set_profile(const GestureProfile &profile);
	const GestureProfile &profile() const { return target_; }
	// The values the gestures use now, on their way to profile().
	const GestureProfile &gliding_profile() const { return profile_; }
	// The length of the performance when it is known (offline, baking), for the arc's end; 0: live.
	void set_performance_length(double seconds) { performance_length_ = seconds; }
	// Back to the state before any music, keeping the profile.
	void reset();

	// A learned model's offsets for the coming steps (a model's pose as offsets from its rest pose;
	// see body/pose_rotations.h); zero until set. The mix takes their motion (LearnedMotion).
	void set_learned(const BodyOffsets &learned);
	// The learned motion goes on from `step`, made by others of a crowd until now.
	void resume_learned(const LearnedStep &step);
	// Advances one feature frame, 1 / frame_rate seconds, hearing it alone; or, with `heard`, taking
	// what a HeardMusic shared with other performers heard of it; with `learned`, the learned motion
	// a crowd of the same model stream made of it (either valid through the call).
	void step(const features::Frame &frame, const HeardFrame *heard = nullptr, const LearnedStep *learned = nullptr);

	double frame_rate() const { return frame_rate_; }
	// The music's time at the latest step: the first frame's time plus a frame for every step since.
	double time() const { return music_.time(); }
	const BodyOffsets &offsets() const { return current_; }
	// Offsets at `seconds`, linearly between the last two steps (held outside them).
	BodyOffsets offsets_at(double seconds) const;
	const GestureEvents &events() const { return events_; }

private:
	void glide(double dt);
	// Every glide at rest on its target, profile_ the target.
	void settle_glides();
	// The weighted gestures, learned motion included, masked by region and scaled: current_.
	void mix(const BodyOffsets &gestures, double arc);
	// A glide this near its target, and this slow, is there: far under a float's resolution.
	static constexpr double glide_settled = 1e-9;

	// What every step reads and writes comes first, in the order it does: a crowd's characters are
	// stepped one after another, each from memory the others have pushed out of the caches, so the
	// fewer cache lines a step touches the faster a crowd runs. The model's and the glides' state,
	// untouched without a model or a profile change, come last.
	double frame_rate_;
	bool learned_heard_ = false; // learned_.heard(), where a step without the model need not look
	bool gliding_ = false;		 // some value of profile_ is on its way to target_
	bool stepped_ = false;		 // since reset()
	double performance_length_ = 0.0;
	double previous_time_ = 0.0;
	GestureProfile profile_; // what the gestures use now: every value gliding toward target_
	MusicState music_;
	HeadBob head_bob_;
	NotePulse pulse_;
	TorsoSway sway_;
	SustainLift lift_;
	PitchFollow pitch_follow_;
	PhraseShift phrase_;
	AccentShrug shrug_;
	Breathing breathing_;
	PerformanceArc arc_;
	DampedSpring arc_scale_;
	BodyOffsets previous_, current_;
	GestureEvents events_;

	LearnedMotion learned_;
	GestureProfile target_;			   // as set
	std::vector<DampedSpring> glides_; // one per profile field
};

} // namespace cadenza::gestures
