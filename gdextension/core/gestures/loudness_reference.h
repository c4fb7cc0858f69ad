// A slow, causal reference of how loud a performance has recently been: a histogram of levels in dB
// that forgets with a time constant of `memory_seconds`, so its percentiles describe the last tens
// of seconds. MusicState uses two: one of the envelope, one of the onset strengths (a MIDI note's
// velocity), and lifts a quiet performance so its own loud passages read as loud
// (DynamicsParameters::relative).
//
// Real-time: fixed size; add(), forget() and percentile() never allocate, lock or do I/O. The bins
// are kept in blocks with each block's sum, so a percentile walks the block sums and one block's
// bins: a few cache lines, where every performer of a crowd asks for three each feature frame from
// memory the other performers have pushed out of the caches.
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
	// nothing is counted. Fading every count alike moves no percentile, so between adds the last one
	// asked is answered again without a walk (the onsets' reference is asked every frame, added to
	// only on onsets).
	double percentile(double p) const;
	// The counted weight: seconds (or onsets) heard, faded by the memory.
	double weight() const { return total_ / growth_; }
	void reset() { *this = LoudnessReference{}; }

private:
	static constexpr int bins_per_db = 2;
	static constexpr int bin_count = static_cast<int>((highest_db - lowest_db) * bins_per_db);
	static constexpr int block_bins = 16; // two cache lines of counts
	static constexpr int block_count = (bin_count + block_bins - 1) / block_bins;
	// Counts are kept times growth_ (exp(time / memory_seconds) since the last renormalise()):
	// percentiles are ratios, so the common factor cancels.
	static constexpr double renormalise_above = 1e20; // every ~23 minutes, far from float's range
	void renormalise();
	double walk(double p) const; // percentile()'s answer, from the counts
	// The top of the highest bin that holds any count: where a walk short of the sum ends (rounding
	// can leave a block's sum a hair above its bins').
	double top_of_counts() const;

	std::array<double, block_count> blocks_{}; // the sum of each block's bins
	alignas(64) std::array<double, bin_count> bins_{};
	double total_ = 0.0;
	double growth_ = 1.0;
	double forget_dt_ = -1.0, forget_factor_ = 1.0;	   // forget()'s fade for the step it was last given
	mutable double asked_ = -1.0, answer_ = lowest_db; // the last percentile asked, until counts change
};

} // namespace cadenza::gestures
