#include "core/features/analysis_window.h"

#include <aubio/aubio.h>

#include <algorithm>
#include <cmath>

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
		fft_(2 * hop_),
		magnitudes_(static_cast<size_t>(hop_ + 1), 0.0f) {}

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

const float *AnalysisWindow::magnitudes() {
	if (magnitudes_at_ == analysed_) {
		return magnitudes_.data();
	}
	magnitudes_at_ = analysed_;
	const float *last = ring_.data() + ring_pos_;
	float *x = fft_.data();
	const int size = window();
	for (int i = 0; i < size; ++i) {
		x[i] = last[i] * hann_[static_cast<size_t>(i)];
	}
	fft_.forward();
	// aubio_fft_get_norm's sqrt(re^2 + im^2) in RealFft's layout; the first and last bins are real.
	float *out = magnitudes_.data();
	out[0] = std::sqrt(x[0] * x[0]);
	for (int k = 1; k < hop_; ++k) {
		out[k] = std::sqrt(x[2 * k] * x[2 * k] + x[2 * k + 1] * x[2 * k + 1]);
	}
	out[hop_] = std::sqrt(x[1] * x[1]);
	return out;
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
