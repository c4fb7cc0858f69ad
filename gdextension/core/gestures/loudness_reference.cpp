#include "core/gestures/loudness_reference.h"

#include <algorithm>
#include <cmath>

namespace cadenza::gestures {

void LoudnessReference::forget(double dt) {
	if (dt != forget_dt_) { // computed once for the fixed feature step
		forget_dt_ = dt;
		forget_factor_ = std::exp(std::max(0.0, dt) / memory_seconds);
	}
	growth_ *= forget_factor_;
	if (growth_ > renormalise_above) {
		renormalise();
	}
}

void LoudnessReference::renormalise() {
	// Scaling every count scales every sum alike; the block sums are summed again, exactly.
	for (int block = 0; block < block_count; ++block) {
		double sum = 0.0;
		for (int bin = block * block_bins; bin < std::min(bin_count, (block + 1) * block_bins); ++bin) {
			bins_[static_cast<size_t>(bin)] /= growth_;
			sum += bins_[static_cast<size_t>(bin)];
		}
		blocks_[static_cast<size_t>(block)] = sum;
	}
	total_ /= growth_;
	growth_ = 1.0;
	asked_ = -1.0; // the scaled counts round a little differently
}

void LoudnessReference::add(double db, double weight) {
	if (!(db >= lowest_db) || !(weight > 0.0)) {
		return;
	}
	const int bin = std::min(bin_count - 1, static_cast<int>((db - lowest_db) * bins_per_db));
	const double counted = weight * growth_;
	bins_[static_cast<size_t>(bin)] += counted;
	blocks_[static_cast<size_t>(bin / block_bins)] += counted;
	total_ += counted;
	asked_ = -1.0;
}

double LoudnessReference::percentile(double p) const {
	if (p != asked_) {
		answer_ = walk(p);
		asked_ = p;
	}
	return answer_;
}

double LoudnessReference::top_of_counts() const {
	for (int bin = bin_count - 1; bin >= 0; --bin) {
		if (bins_[static_cast<size_t>(bin)] > 0.0) {
			return lowest_db + (bin + 1.0) / bins_per_db;
		}
	}
	return lowest_db;
}

double LoudnessReference::walk(double p) const {
	// The sum the walk adds up, not total_: rounding must not leave the walk short of p.
	double sum = 0.0;
	for (const double block : blocks_) {
		sum += block;
	}
	if (sum <= 0.0) {
		return lowest_db;
	}
	const double wanted = std::clamp(p, 0.0, 1.0) * sum;
	// The first bin whose counts up to and including it reach `wanted` (and, for p = 0, hold any):
	// first its block, by the blocks' sums, then the bin.
	const auto reaches = [wanted](double reached) { return wanted > 0.0 ? reached >= wanted : reached > 0.0; };
	int block = 0;
	double below = 0.0;
	for (; block < block_count && !reaches(below + blocks_[static_cast<size_t>(block)]); ++block) {
		below += blocks_[static_cast<size_t>(block)];
	}
	for (int bin = block * block_bins; bin < bin_count; ++bin) {
		const double count = bins_[static_cast<size_t>(bin)];
		if (reaches(below + count)) {
			// Linear within the bin, so the reference moves smoothly rather than in bin steps.
			const double within = count > 0.0 ? std::clamp((wanted - below) / count, 0.0, 1.0) : 0.0;
			return lowest_db + (bin + within) / bins_per_db;
		}
		below += count;
	}
	return top_of_counts(); // rounding left the walk short of the sum (p near 1)
}

} // namespace cadenza::gestures
