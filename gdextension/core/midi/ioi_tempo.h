// The tempo of live playing from the intervals between its onsets (IOIs): each onset is paired with
// the few before it, and each candidate tempo scores the intervals it explains as whole numbers of
// its beats, recent ones weighing more, under a broad prior that settles the choice between a tempo
// and its half or double. The best is refined to the mean beat of the intervals it explains; its
// confidence is the share of the intervals' weight it explains (a run of sixteenths states its beat).
// Fixed size, no allocation: it runs on the live path, redone on each onset.
#pragma once

#include <cstddef>
#include <span>

namespace cadenza::midi {

inline constexpr double seconds_per_minute = 60.0;
// The onsets a tempo is read from at most: 3 s of sixteenths at 150 BPM; bounds the cost per onset.
inline constexpr size_t max_tempo_onsets = 32;

struct IoiTempoConfig {
	double min_bpm = 40.0, max_bpm = 240.0;
	double window_seconds = 8.0;  // onsets older than this (before the newest) are forgotten
	double timing_sigma = 0.04;	  // relative
	double recency_seconds = 2.0; // an interval's weight falls by e for every this much it is older
	// A log-normal prior over the tempo, this many octaves wide: a steady pulse faster than about
	// 190 BPM is heard as its half, a slower one as itself.
	double prior_centre_bpm = 108.0;
	double prior_octaves = 1.0;
	double anchor_confidence = 0.3; // beats start once the tempo is this confident
};

struct TempoEstimate {
	double bpm = 0.0;		 // 0: no estimate yet
	double confidence = 0.0; // 0..1
};

// Onset times ascending, in seconds; the latest max_tempo_onsets count. Needs at least 3 onsets;
// otherwise no estimate.
TempoEstimate estimate_tempo(std::span<const double> onset_times, const IoiTempoConfig &config = {});

} // namespace cadenza::midi
