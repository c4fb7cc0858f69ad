#include "core/features/spectral_shape.h"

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
	float weighted = 0.0f, rises = 0.0f;
	float *previous = previous_.data();
	const size_t bins = previous_.size();
	for (size_t k = 0; k < bins; ++k) {
		const float x = spectrum[k];
		weighted += static_cast<float>(k + 1) * std::log(1.0f * x + 1.0f);
		const float rise = x - previous[k];
		rises += rise > 0.0f ? rise : 0.0f;
		previous[k] = x;
	}
	hfc = weighted;
	flux = rises;
}

} // namespace cadenza::features
