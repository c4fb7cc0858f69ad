// A slow, causal reference of how loud a performance has recently been: a histogram of levels in dB
// that forgets with a time constant of `memory_seconds`, so its percentiles describe the last tens
// of seconds. MusicState uses two: one of the envelope, one of the onset strengths (a MIDI note's
// velocity), and lifts a quiet performance so its own loud passages read as loud
// (DynamicsParameters::relative).
//
// Real-time: fixed size; add(), forget() and percentile() never allocate, lock or do I/O. The bins
// are kept as a Fenwick tree, so a percentile is a walk of log2(bins) nodes rather than of every
// bin: every performer asks for three each feature frame.
#pragma once

#include <array>

namespace cadenza::gestures {

class LoudnessReference {
public:
	// Levels below this are not heard (digital silence, dither) and are not counted.
	static constexpr double lowest_db = -100.0;
	static constexpr double highest_db = 10.0;
	static constexpr double memory_seconds = 30.0;

	// Every count fades by exp(-dt / memory_seconds): call once a frame, whether or not it adds.
	// O(1): rather than fading every bin, new counts are weighted up by the fade so far.
	void forget(double dt);
	// Counts `weight` (a frame's seconds, or 1 for an onset) at `db`; below lowest_db counts nothing.
	void add(double db, double weight);
	// The level in dB under which the fraction `p` (0..1) of the counted weight lies; lowest_db when
	// nothing is counted.
	double percentile(double p) const;
	// The counted weight: seconds (or onsets) heard, faded by the memory.
	double weight() const { return total_ / growth_; }
	void reset() { *this = LoudnessReference{}; }

private:
	static constexpr int bins_per_db = 2;
	static constexpr int bin_count = static_cast<int>((highest_db - lowest_db) * bins_per_db);
	// Counts are kept times growth_ (exp(time / memory_seconds) since the last renormalise()):
	// percentiles are ratios, so the common factor cancels.
	static constexpr double renormalise_above = 1e20; // every ~23 minutes, far from float's range
	void renormalise();
	double count(int bin) const; // of one bin, from the tree
	// A bin's count, taken from its node by subtraction, may keep a rounding error this size of the
	// whole: under it, the bin is empty.
	static constexpr double empty_fraction = 1e-12;

	// Fenwick node k (1-based) holds the counts of bins (k - lowbit(k), k]; bin i is node i + 1.
	std::array<double, bin_count + 1> tree_{};
	double total_ = 0.0;
	double growth_ = 1.0;
	double forget_dt_ = -1.0, forget_factor_ = 1.0; // forget()'s fade for the step it was last given
};

} // namespace cadenza::gestures
