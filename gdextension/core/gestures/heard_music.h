// What is heard of the music at each step, before any profile makes something of it: the frame with
// its values brought into their meaning, the music's time, the beat clock, and the references of
// how loud the performance has recently been (LoudnessReference). It depends only on the frames
// since the performance started, so every performer that hears the same music from the same frame
// hears the same: a crowd's performers share one HeardMusic (performance/shared_hearing.h), and
// each one's MusicState makes of it what its own dynamics say.
//
// Real-time: fixed size; hear() never allocates, locks or does I/O.
#pragma once

#include "core/features/beat_clock.h"
#include "core/features/feature_schema.h"
#include "core/gestures/loudness_reference.h"

namespace cadenza::gestures {

// One step's hearing.
struct HeardFrame {
	// The frame, non-finite values as 0 and units clamped to their range; its onset strength and beat
	// accent as the analysis gave them, before a performer's dynamics lift them.
	features::Frame frame{};
	double time = 0.0; // the first frame's time, then counted up by the steps
	features::BeatClock clock;
	// The envelope's reference: the seconds it has counted (faded) before this frame and with it, its
	// loud and quiet percentiles.
	double envelope_seconds_before = 0.0, envelope_seconds = 0.0;
	double loud_db = LoudnessReference::lowest_db, quiet_db = LoudnessReference::lowest_db;
	// The onset strengths' reference: the onsets it has counted (faded), and the lift that brings its
	// loud percentile to a forte's strength.
	double strength_onsets = 0.0, strength_lift_db = 0.0;
};

class HeardMusic {
public:
	static constexpr double loud_percentile = 0.9, quiet_percentile = 0.1;
	// Onset strengths (a MIDI note's velocity / 127; the audio analysis already scales its own to the
	// recent peak): the 90th percentile of recent onsets is lifted to a forte's velocity, at most 4
	// times.
	static constexpr double forte_strength_db = -2.076; // 20 log10(100 / 127): velocity 100
	static constexpr double max_strength_lift_db = 12.0;

	// Hears the next frame, `dt` seconds after the one before; returns what was heard.
	const HeardFrame &hear(const features::Frame &frame, double dt);
	// The latest frame's hearing (a silent one before any).
	const HeardFrame &latest() const { return heard_; }
	void reset() { *this = HeardMusic{}; }

private:
	HeardFrame heard_;
	bool started_ = false;
	LoudnessReference envelope_reference_, strength_reference_;
};

double db_of(double amplitude);

} // namespace cadenza::gestures
