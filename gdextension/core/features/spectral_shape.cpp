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

void SpectralShape::centroid_and_flux(const lanes::Batch *spectra, int count, float *centroid_bin, float *flux) {
	using lanes::Batch;
	Batch sum{}, weighted{}, rises{};
	const size_t bins = previous_.size();
	for (size_t k = 0; k < bins; ++k) {
		const Batch &x = spectra[k];
		sum += x;
		weighted += static_cast<float>(k) * x;
	}
	add_rises(spectra, &rises);
	keep_last(spectra, count);
	for (int i = 0; i < count; ++i) {
		centroid_bin[i] = sum[i] == 0.0f ? 0.0f : weighted[i] / sum[i];
		flux[i] = rises[i];
	}
}

void SpectralShape::hfc_and_flux(const lanes::Batch *spectra, int count, float *hfc, float *flux) {
	using namespace lanes;
	Batch weighted{}, rises{};
	const size_t bins = previous_.size();
	for (size_t k = 0; k < bins; ++k) {
		Floats low, high;
		split(spectra[k], low, high);
		Batch logs;
		join(log_from_one(1.0f * low + 1.0f), log_from_one(1.0f * high + 1.0f), logs);
		weighted += static_cast<float>(k + 1) * logs;
	}
	add_rises(spectra, &rises);
	keep_last(spectra, count);
	for (int i = 0; i < count; ++i) {
		hfc[i] = weighted[i];
		flux[i] = rises[i];
	}
}

void SpectralShape::add_rises(const lanes::Batch *spectra, lanes::Batch *rises) const {
	using namespace lanes;
	const float *previous = previous_.data();
	const size_t bins = previous_.size();
	for (size_t k = 0; k < bins; ++k) {
		Batch before;
		shift_in(spectra[k], previous[k], before);
		const Batch rise = spectra[k] - before;
		// rise > 0 ? rise : 0, the scalar loop's: +0 where the mask is clear.
		const BatchMask positive = rise > 0.0f;
		*rises += __builtin_bit_cast(Batch, positive & __builtin_bit_cast(BatchMask, rise));
	}
}

void SpectralShape::keep_last(const lanes::Batch *spectra, int count) {
	float *previous = previous_.data();
	const size_t bins = previous_.size();
	for (size_t k = 0; k < bins; ++k) {
		previous[k] = spectra[k][count - 1];
	}
}

} // namespace cadenza::features
