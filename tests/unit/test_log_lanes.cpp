// lanes::log_from_one and lanes::log10_positive (log_lanes.h) beside the C library's logf and
// log10f, which aubio's cvec_logmag and fvec_log10 call: the onset tracker's hfc and the MFCC are
// aubio's to the bit only while they agree on every input.
#include "core/features/log_lanes.h"

#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

using namespace cadenza::features;

namespace {

// How many of the floats with bit patterns first, first + stride, ... below end (four at a time)
// have a log_from_one (log10_positive with `ten`) that differs from std::log (std::log10) in any bit.
int64_t differing(uint32_t first, uint32_t end, uint32_t stride, bool ten = false) {
	int64_t differ = 0;
	for (uint64_t b = first; b < end; b += 4 * uint64_t{stride}) {
		float x[lanes::width], ours[lanes::width];
		for (int i = 0; i < lanes::width; ++i) {
			x[i] = std::bit_cast<float>(static_cast<uint32_t>(std::min<uint64_t>(b + i * uint64_t{stride}, end - 1)));
		}
		lanes::store(ours, ten ? lanes::log10_positive(lanes::load(x)) : lanes::log_from_one(lanes::load(x)));
		for (int i = 0; i < lanes::width; ++i) {
			differ += std::bit_cast<uint32_t>(ours[i]) !=
					  std::bit_cast<uint32_t>(ten ? std::log10(x[i]) : std::log(x[i]));
		}
	}
	return differ;
}

} // namespace

TEST_CASE("log_from_one is logf to the bit on every float in [1, 2)") {
	CHECK(differing(std::bit_cast<uint32_t>(1.0f), std::bit_cast<uint32_t>(2.0f), 1) == 0);
}

TEST_CASE("log_from_one is logf to the bit from 2 to the largest float, and passes infinity and NaN") {
	CHECK(differing(std::bit_cast<uint32_t>(2.0f), std::bit_cast<uint32_t>(std::numeric_limits<float>::max()) + 1,
				  251) == 0);
	const float infinity = std::numeric_limits<float>::infinity();
	float special[lanes::width] = {
			infinity, std::numeric_limits<float>::quiet_NaN(), 1.0f, std::numeric_limits<float>::max()};
	float ours[lanes::width];
	lanes::store(ours, lanes::log_from_one(lanes::load(special)));
	CHECK(ours[0] == infinity);
	CHECK(std::isnan(ours[1]));
	CHECK(ours[2] == 0.0f);
	CHECK(ours[3] == std::log(special[3]));
}

TEST_CASE("log10_positive is log10f to the bit on every float in [1, 2) and from the smallest subnormal up") {
	CHECK(differing(std::bit_cast<uint32_t>(1.0f), std::bit_cast<uint32_t>(2.0f), 1, true) == 0);
	// Every subnormal (the MFCC's silent bands are raised to one), then a sweep to the largest float.
	CHECK(differing(1, std::bit_cast<uint32_t>(std::numeric_limits<float>::min()), 1, true) == 0);
	CHECK(differing(std::bit_cast<uint32_t>(std::numeric_limits<float>::min()),
				  std::bit_cast<uint32_t>(std::numeric_limits<float>::max()) + 1, 251, true) == 0);
	const float infinity = std::numeric_limits<float>::infinity();
	float special[lanes::width] = {infinity, std::numeric_limits<float>::quiet_NaN(), 1.0f, 10.0f};
	float ours[lanes::width];
	lanes::store(ours, lanes::log10_positive(lanes::load(special)));
	CHECK(ours[0] == infinity);
	CHECK(std::isnan(ours[1]));
	CHECK(ours[2] == 0.0f);
	CHECK(ours[3] == std::log10(10.0f));
}
