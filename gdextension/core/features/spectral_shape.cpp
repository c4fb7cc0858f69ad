#include "core/features/spectral_shape.h"

#include "core/features/log_lanes.h"

#include <cmath>

namespace cadenza::features {

void SpectralShape::centroid_and_flux(const float *spectrum, float &centroid_bin, float &flux) {
	float sum = 0.0f, weighted = 0.0f, rises = 0.0f;
	float *previous = previous_.data();
	const size_t bins = previous_.size();
	for (size_t k = 0; k < bins; ++k) {
		const float x = spectrum[k];
		sum += x;
		weighted += static_cast<float>(k) * x;
		const float rise = x - previous[k];
		rises += rise > 0.0f ? rise : 0.0f;
		previous[k] = x;
	}
	centroid_bin = sum == 0.0f ? 0.0f : weighted / sum;
	flux = rises;
}

void SpectralShape::hfc_and_flux(const float *spectrum, float &hfc, float &flux) {
	// The logarithms first, four at a time (log_lanes.h); the sums then in aubio's order.
	using namespace lanes;
	float *logs = logs_.data();
	const size_t bins = previous_.size();
	size_t k = 0;
	for (; k + width <= bins; k += width) {
		store(logs + k, log_from_one(1.0f * load(spectrum + k) + 1.0f));
	}
	for (; k < bins; ++k) {
		logs[k] = std::log(1.0f * spectrum[k] + 1.0f);
	}
	float weighted = 0.0f, rises = 0.0f;
	float *previous = previous_.data();
	for (k = 0; k < bins; ++k) {
		const float x = spectrum[k];
		weighted += static_cast<float>(k + 1) * logs[k];
		const float rise = x - previous[k];
		rises += rise > 0.0f ? rise : 0.0f;
		previous[k] = x;
	}
	hfc = weighted;
	flux = rises;
}

} // namespace cadenza::features
