#include "core/gestures/loudness_reference.h"

#include <algorithm>
#include <cmath>

namespace cadenza::gestures {

void LoudnessReference::forget(double dt) {
	growth_ *= std::exp(std::max(0.0, dt) / memory_seconds);
	if (growth_ > renormalise_above) {
		renormalise();
	}
}

void LoudnessReference::renormalise() {
	for (float &count : counts_) {
		count = static_cast<float>(count / growth_);
	}
	total_ /= growth_;
	growth_ = 1.0;
}

void LoudnessReference::add(double db, double weight) {
	if (!(db >= lowest_db) || !(weight > 0.0)) {
		return;
	}
	const int bin = std::min(bin_count - 1, static_cast<int>((db - lowest_db) * bins_per_db));
	counts_[static_cast<size_t>(bin)] += static_cast<float>(weight * growth_);
	total_ += weight * growth_;
}

double LoudnessReference::percentile(double p) const {
	// The sum of the faded bins, not total_: float rounding must not leave the walk short of p.
	double sum = 0.0;
	for (const float count : counts_) {
		sum += count;
	}
	if (sum <= 0.0) {
		return lowest_db;
	}
	const double wanted = std::clamp(p, 0.0, 1.0) * sum;
	double below = 0.0;
	for (int i = 0; i < bin_count; ++i) {
		const double count = counts_[static_cast<size_t>(i)];
		if (count > 0.0 && below + count >= wanted) {
			// Linear within the bin, so the reference moves smoothly rather than in bin steps.
			const double within = std::clamp((wanted - below) / count, 0.0, 1.0);
			return lowest_db + (i + within) / bins_per_db;
		}
		below += count;
	}
	return highest_db;
}

} // namespace cadenza::gestures
