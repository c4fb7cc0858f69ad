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

namespace {
// The largest power of two not above the tree's size: where a walk down the tree starts.
constexpr int top_node(int size) {
	int node = 1;
	while (node * 2 <= size) {
		node *= 2;
	}
	return node;
}
} // namespace

void LoudnessReference::renormalise() {
	// Every node is a sum of counts, so scaling them all scales every sum alike.
	for (double &node : tree_) {
		node /= growth_;
	}
	total_ /= growth_;
	growth_ = 1.0;
}

void LoudnessReference::add(double db, double weight) {
	if (!(db >= lowest_db) || !(weight > 0.0)) {
		return;
	}
	const int bin = std::min(bin_count - 1, static_cast<int>((db - lowest_db) * bins_per_db));
	const double counted = weight * growth_;
	for (int node = bin + 1; node <= bin_count; node += node & -node) {
		tree_[static_cast<size_t>(node)] += counted;
	}
	total_ += counted;
}

double LoudnessReference::count(int bin) const {
	// Node bin + 1 sums the bins from its parent's end up to the bin; less the nodes of those
	// before it, the bin alone is left.
	const int node = bin + 1, parent_end = node - (node & -node);
	double count = tree_[static_cast<size_t>(node)];
	for (int other = node - 1; other > parent_end; other -= other & -other) {
		count -= tree_[static_cast<size_t>(other)];
	}
	return count;
}

double LoudnessReference::percentile(double p) const {
	// The sum the walk adds up, not total_: rounding must not leave the walk short of p.
	double sum = 0.0;
	for (int node = bin_count; node > 0; node -= node & -node) {
		sum += tree_[static_cast<size_t>(node)];
	}
	if (sum <= 0.0) {
		return lowest_db;
	}
	const double wanted = std::clamp(p, 0.0, 1.0) * sum;
	// The first bin whose counts up to and including it reach `wanted` (and, for p = 0, hold any):
	// the walk finds the last bin before it, and the counts below it.
	int before = 0;
	double below = 0.0;
	for (int step = top_node(bin_count); step > 0; step /= 2) {
		const int node = before + step;
		if (node <= bin_count) {
			const double reached = below + tree_[static_cast<size_t>(node)];
			if (wanted > 0.0 ? reached < wanted : reached <= 0.0) {
				before = node;
				below = reached;
			}
		}
	}
	if (before >= bin_count) {
		// Rounding left the walk short of the sum (p near 1): the top of the highest counted bin.
		for (int bin = bin_count - 1; bin >= 0; --bin) {
			if (count(bin) > empty_fraction * sum) {
				return lowest_db + (bin + 1.0) / bins_per_db;
			}
		}
		return highest_db;
	}
	const double count = this->count(before);
	// Linear within the bin, so the reference moves smoothly rather than in bin steps.
	const double within = count > 0.0 ? std::clamp((wanted - below) / count, 0.0, 1.0) : 0.0;
	return lowest_db + (before + within) / bins_per_db;
}

} // namespace cadenza::gestures
