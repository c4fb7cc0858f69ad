// Tempo and beats of live playing, from the intervals between onsets (IOIs), when no tempo map says
// where the beats are.
//
// Tempo: every onset is paired with the up to 4 before it (of the last 32, within 8 s), giving
// intervals that are whole numbers of beats on a steady pulse; an interval's weight falls by e for
// every 2 s of its age, so the estimate follows a player who speeds up or slows down. Each
// candidate beat period from 40 to 240 BPM (1 BPM steps) scores the intervals it explains: an
// interval of m beats (m = 1..4, rounded) counts 1/m times a Gaussian of its relative timing error
// (sigma 4%), so a period explaining the intervals directly beats its own halves, which explain
// them too at twice the m. A broad prior (log-normal, one octave wide, centred on 108 BPM) settles
// the remaining factor-of-two choice: a steady pulse faster than about 190 BPM is heard as its
// half (eighths at 100 BPM as 100), a slower one as itself (quarters at 180 BPM as 180). The best
// candidate is then refined to the weighted mean of interval / m over the intervals it explains,
// so a steady pulse gives its tempo exactly. Confidence is the share of the intervals' weight the
// period explains (an interval within a beat where it divides the beat into halves, thirds or
// quarters, so a run of sixteenths states its beat), times how much evidence there is (full from 7
// onsets on).
//
// Beats: once the tempo is confident enough, the beats are placed on the grid (one period apart)
// through the recent onset on whose grid the onsets that begin the longer intervals, and the louder
// ones, fall (the beat notes of swung or dotted rhythms, not their short off-beats; the accented
// notes of an even run). Beats are then predicted one period apart and flagged on the frame nearest
// each. The onset nearest a beat, within a quarter period, pulls that beat 80 % of the way to itself
// (phase correction); onsets between beats leave it. Nearest, not first: the sixteenth before a run's
// beat is a quarter period early too, so an onset before a beat moves it at once only when it is
// within a tenth of a period (a player rushing), and otherwise when the beat comes, if no nearer
// onset came. A tempo that jumps by more than 12 % (a run's first notes heard in threes, then in
// fours) is a new reading, not a drift: the grid is placed again.
// After 4 beat periods (at least 2 s) with no onset the beats stop, with the tempo kept and its
// confidence 0, until playing resumes.
//
// Fixed size, no allocation: it runs on the live path. The estimate is redone on each onset, at
// most 124 intervals against 201 candidates (about 0.15 ms at -O2 on the project's machine).
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <span>

namespace cadenza::midi {

struct IoiTempoConfig {
	double min_bpm = 40.0, max_bpm = 240.0;
	double window_seconds = 8.0;  // onsets older than this (before the newest) are forgotten
	double timing_sigma = 0.04;	  // relative
	double recency_seconds = 2.0; // an interval's weight falls by e for every this much it is older
	double prior_centre_bpm = 108.0;
	double prior_octaves = 1.0;
	double anchor_confidence = 0.3; // beats start once the tempo is this confident
};

struct TempoEstimate {
	double bpm = 0.0;		 // 0: no estimate yet
	double confidence = 0.0; // 0..1
};

// Onset times ascending, in seconds. Needs at least 3 onsets; otherwise no estimate.
TempoEstimate estimate_tempo(std::span<const double> onset_times, const IoiTempoConfig &config = {});

class IoiBeatTracker {
public:
	static constexpr size_t max_onsets = 32; // 3 s of sixteenths at 150 BPM; bounds the cost per onset

	explicit IoiBeatTracker(const IoiTempoConfig &config = {}) : config_(config) {}

	// An onset (one per chord: callers merge near-simultaneous notes), times ascending, and its
	// strength 0..1 (velocity / 127).
	void add_onset(double time, float strength);
	// Another tone of the latest onset's chord: the onset is as strong as its strongest tone.
	void chord_tone(float strength);
	// Moves to the frame at `time`; true when a beat is flagged on it (the frame within
	// `half_frame` of the beat, or the first frame after an anchoring onset).
	bool advance(double time, double half_frame);

	double bpm() const { return estimate_.bpm; }
	double confidence() const { return beating_ ? estimate_.confidence : 0.0; }
	bool beating() const { return beating_; }
	double latest_beat() const { return latest_beat_; } // valid once a beat was flagged
	// 0 at a beat rising to 1 at the next; 0 while not beating.
	double phase(double time) const;

private:
	// The onset the beats start from: the one whose grid best fits the longer intervals' onsets.
	double beat_anchor(double period) const;
	void forget(size_t oldest); // drops the oldest onsets
	// Flags the coming beat: the grid's, moved towards its nearest onset so far if that was soon before it.
	void flag_beat(double period);
	// Whether an onset `offset` s from a beat moves it at once: from a tenth of a period before it on.
	static bool taken_at_once(double offset, double period);
	// When the coming beat is due: a period after the latest, moved by an onset taken at once.
	double coming_beat(double period) const;

	IoiTempoConfig config_;
	std::array<double, max_onsets> onsets_{};
	std::array<float, max_onsets> strengths_{};
	size_t onset_count_ = 0;
	TempoEstimate estimate_;
	bool beating_ = false;
	bool beat_due_now_ = false; // an anchoring onset: flag the beat on the next frame
	double latest_beat_ = 0.0, next_beat_ = 0.0;
	double tracked_bpm_ = 0.0; // the tempo at the latest onset
	// Phase correction: where the grid had the latest beat, and how far from it its nearest onset was
	// (early_pending_: one well before it, applied once no nearer one can come); how far from the coming
	// beat its nearest onset so far is (no_onset: none yet).
	static constexpr double no_onset = std::numeric_limits<double>::infinity();
	double latest_grid_ = 0.0, nearest_offset_ = no_onset, early_offset_ = no_onset;
	bool early_pending_ = false;
	double last_onset_ = 0.0;
};

} // namespace cadenza::midi
