// Tempo and beats of live playing from the notes alone, when no tempo map says where the beats are:
// the latest onsets, the tempo read from them on each (ioi_tempo.h), and the beats placed and
// corrected from that tempo (beat_grid.h). A tempo that jumps by more than 12 % (a run's first notes
// heard in threes, then in fours) is a new reading, not a drift: the grid is placed again. After 4
// beat periods (at least 2 s) with no onset the beats stop, the tempo kept at confidence 0, until
// playing resumes. Fixed size, no allocation: it runs on the live path.
#pragma once

#include "core/midi/beat_grid.h"
#include "core/midi/ioi_tempo.h"

#include <array>
#include <cstddef>
#include <span>

namespace cadenza::midi {

// The latest onsets and their strengths, oldest first: at most max_tempo_onsets, none older than a
// window before the newest.
class OnsetWindow {
public:
	// An onset at `time` (one earlier than the latest is taken as the latest's time) and its strength
	// 0..1; forgets those more than `window_seconds` before it. Returns its time.
	double add(double time, float strength, double window_seconds);
	// Another tone of the latest onset's chord: the onset is as strong as its strongest tone.
	void chord_tone(float strength);
	std::span<const double> times() const { return {times_.data(), count_}; }
	std::span<const float> strengths() const { return {strengths_.data(), count_}; }
	double latest() const { return latest_; } // 0 before any onset

private:
	void forget(size_t oldest); // drops the oldest onsets

	std::array<double, max_tempo_onsets> times_{};
	std::array<float, max_tempo_onsets> strengths_{};
	size_t count_ = 0;
	double latest_ = 0.0;
};

class IoiBeatTracker {
public:
	explicit IoiBeatTracker(const IoiTempoConfig &config = {}) : config_(config) {}

	// An onset (one per chord: callers merge near-simultaneous notes), times ascending, and its
	// strength 0..1 (velocity / 127).
	void add_onset(double time, float strength);
	// Another tone of the latest onset's chord: the onset is as strong as its strongest tone.
	void chord_tone(float strength) { onsets_.chord_tone(strength); }
	// Moves to the frame at `time`; true when a beat is flagged on it (the frame within
	// `half_frame` of the beat, or the first frame after an anchoring onset).
	bool advance(double time, double half_frame);

	double bpm() const { return estimate_.bpm; }
	double confidence() const { return grid_.beating() ? estimate_.confidence : 0.0; }
	bool beating() const { return grid_.beating(); }
	double latest_beat() const { return grid_.latest_beat(); } // valid once a beat was flagged
	// 0 at a beat rising to 1 at the next; 0 while not beating.
	double phase(double time) const { return grid_.phase(time); }

private:
	// The tempo of the window's onsets; one they no longer give keeps its bpm at confidence 0.
	void update_tempo();
	double period() const { return seconds_per_minute / estimate_.bpm; }

	IoiTempoConfig config_;
	OnsetWindow onsets_;
	TempoEstimate estimate_;
	BeatGrid grid_;
};

} // namespace cadenza::midi
