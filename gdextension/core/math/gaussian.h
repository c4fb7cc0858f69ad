// The unnormalised Gaussian, exp(-z^2 / 2): a weight of 1 at z = 0, for scores of how far a value
// falls from where it is expected, z in standard deviations.
#pragma once

#include <cmath>

namespace cadenza {

inline double gaussian(double z) {
	return std::exp(-0.5 * z * z);
}

} // namespace cadenza
