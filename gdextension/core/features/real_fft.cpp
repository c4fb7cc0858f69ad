#include "core/features/real_fft.h"

#include <fftw3.h>

#include <mutex>

namespace cadenza::features {

std::mutex &fftw_planner_mutex() {
	static std::mutex mutex;
	return mutex;
}

RealFft::RealFft(int size) : size_(size) {
	samples_ = static_cast<float *>(fftwf_malloc(sizeof(float) * static_cast<size_t>(size)));
	spectrum_ = static_cast<std::complex<float> *>(fftwf_malloc(sizeof(fftwf_complex) * static_cast<size_t>(bins())));
	if (!samples_ || !spectrum_) {
		return;
	}
	auto *spectrum = reinterpret_cast<fftwf_complex *>(spectrum_);
	const std::lock_guard<std::mutex> lock(fftw_planner_mutex());
	// FFTW_PRESERVE_INPUT keeps samples() for callers that read them after forward().
	forward_ = fftwf_plan_dft_r2c_1d(size, samples_, spectrum, FFTW_ESTIMATE | FFTW_PRESERVE_INPUT);
	inverse_ = fftwf_plan_dft_c2r_1d(size, spectrum, samples_, FFTW_ESTIMATE);
}

RealFft::~RealFft() {
	const std::lock_guard<std::mutex> lock(fftw_planner_mutex());
	if (forward_) {
		fftwf_destroy_plan(static_cast<fftwf_plan>(forward_));
	}
	if (inverse_) {
		fftwf_destroy_plan(static_cast<fftwf_plan>(inverse_));
	}
	fftwf_free(samples_);
	fftwf_free(spectrum_);
}

void RealFft::forward() {
	fftwf_execute(static_cast<fftwf_plan>(forward_));
}

void RealFft::inverse() {
	fftwf_execute(static_cast<fftwf_plan>(inverse_));
}

} // namespace cadenza::features
