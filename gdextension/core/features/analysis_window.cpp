#include "core/features/analysis_window.h"

#include <aubio/aubio.h>

#include <algorithm>
#include <cmath>
#include <complex>

namespace cadenza::features {

namespace {

int hop_for(double analysis_rate) {
	return static_cast<int>(std::exp2(std::round(std::log2(analysis_rate / 86.1328))));
}

std::vector<float> hann(int size) {
	fvec_t *made = new_aubio_window(const_cast<char_t *>("hanningz"), static_cast<uint_t>(size));
	if (!made) {
		return {};
	}
	std::vector<float> window(made->data, made->data + size);
	del_fvec(made);
	return window;
}

} // namespace

AnalysisWindow::AnalysisWindow(double analysis_rate) :
		hop_(hop_for(analysis_rate)),
		hop_samples_(static_cast<size_t>(hop_), 0.0f),
		hann_(hann(2 * hop_)),
		ring_(static_cast<size_t>(4 * hop_), 0.0f),
		fft_(2 * hop_) {}

void AnalysisWindow::add(const float *x, int n) {
	std::copy_n(x, n, hop_samples_.data() + hop_fill_);
	hop_fill_ += n;
	const int size = window();
	for (int i = 0; i < n; ++i) {
		ring_[static_cast<size_t>(ring_pos_)] = ring_[static_cast<size_t>(ring_pos_ + size)] = x[i];
		ring_pos_ = ring_pos_ + 1 == size ? 0 : ring_pos_ + 1;
	}
	analysed_ += n;
}

void AnalysisWindow::magnitudes(float *out) {
	const float *last = ring_.data() + ring_pos_;
	float *windowed = fft_.samples();
	const int size = window();
	for (int i = 0; i < size; ++i) {
		windowed[i] = last[i] * hann_[static_cast<size_t>(i)];
	}
	fft_.forward();
	const std::complex<float> *x = fft_.spectrum();
	for (int k = 0; k < bins(); ++k) {
		out[k] = std::sqrt(x[k].real() * x[k].real() + x[k].imag() * x[k].imag());
	}
}

double AnalysisWindow::energy() const {
	double sum = 0.0;
	const float *last = ring_.data() + ring_pos_;
	const int size = window();
	for (int i = 0; i < size; ++i) {
		sum += static_cast<double>(last[i]) * last[i];
	}
	return sum;
}

} // namespace cadenza::features
