// LoudnessReference's percentiles, walked through its blocks of bins, against the same weighted
// percentile taken the slow way: every counted level sorted, faded by its age.
#include "core/gestures/loudness_reference.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

using cadenza::gestures::LoudnessReference;

namespace {

constexpr double bin_db = 0.5; // LoudnessReference's bins: 2 a dB

// The weighted percentile of (level, weight) pairs, each level spread evenly over its bin, as the
// reference interpolates within a bin.
double sorted_percentile(std::vector<std::pair<double, double>> counted, double p) {
	double sum = 0.0;
	for (auto &[db, weight] : counted) {
		db = LoudnessReference::lowest_db + std::floor((db - LoudnessReference::lowest_db) / bin_db) * bin_db;
		sum += weight;
	}
	std::sort(counted.begin(), counted.end());
	const double wanted = p * sum;
	double below = 0.0;
	for (size_t i = 0; i < counted.size();) {
		double in_bin = 0.0;
		size_t j = i;
		for (; j < counted.size() && counted[j].first == counted[i].first; ++j) {
			in_bin += counted[j].second;
		}
		if (below + in_bin >= wanted) {
			return counted[i].first + std::clamp((wanted - below) / in_bin, 0.0, 1.0) * bin_db;
		}
		below += in_bin;
		i = j;
	}
	return counted.back().first + bin_db; // rounding left the sum short: the top of the highest bin
}

} // namespace

TEST_CASE("the reference's percentiles are the faded levels' own, sorted") {
	std::mt19937 random(11);
	std::uniform_real_distribution<double> level(-95.0, 5.0), chance(0.0, 1.0);
	LoudnessReference reference;
	std::vector<std::pair<double, double>> counted; // level, weight now
	constexpr double dt = 0.01;
	const double fade = std::exp(-dt / LoudnessReference::memory_seconds);
	for (int frame = 0; frame < 6000; ++frame) {
		reference.forget(dt);
		for (auto &entry : counted) {
			entry.second *= fade;
		}
		if (chance(random) < 0.7) {														 // some frames add nothing
			const double db = frame < 3000 ? level(random) : level(random) * 0.3 - 20.0; // the music changes
			reference.add(db, dt);
			counted.emplace_back(db, dt);
		}
		if (frame % 250 == 0) {
			for (const double p : {0.0, 0.1, 0.5, 0.9, 1.0}) {
				CHECK(reference.percentile(p) == doctest::Approx(sorted_percentile(counted, p)).epsilon(1e-9));
			}
		}
	}
}

TEST_CASE("an empty reference, and levels under the lowest, give the lowest level") {
	LoudnessReference reference;
	CHECK(reference.percentile(0.5) == LoudnessReference::lowest_db);
	reference.add(-120.0, 1.0);
	reference.add(std::nan(""), 1.0);
	CHECK(reference.percentile(0.9) == LoudnessReference::lowest_db);
	reference.add(-30.0, 1.0); // one level: every percentile is within its bin
	CHECK(reference.percentile(0.0) == doctest::Approx(-30.0));
	CHECK(reference.percentile(1.0) == doctest::Approx(-29.5));
}
