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
		magnitudes_(static_cast<size_t>(hop_ + 1), 0.0f),
		ahead_before_(static_cast<size_t>(2 * hop_), 0.0f),
		raw_(static_cast<size_t>(lanes::batch_width) * static_cast<size_t>(2 * hop_), 0.0f),
		batch_magnitudes_(static_cast<size_t>(hop_ + 1), lanes::Batch{}) {}

void AnalysisWindow::add(const float *x, int n) {
	std::copy_n(x, n, hop_samples_.data() + hop_fill_);
	hop_fill_ += n;
	const int size = window();
	for (int left = n; left > 0;) {
		// Up to the ring's end, into both copies.
		const int chunk = std::min(left, size - ring_pos_);
		std::copy_n(x, chunk, ring_.data() + ring_pos_);
		std::copy_n(x, chunk, ring_.data() + ring_pos_ + size);
		ring_pos_ = ring_pos_ + chunk == size ? 0 : ring_pos_ + chunk;
		x += chunk;
		left -= chunk;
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
	magnitudes_of(x, magnitudes_.data());
	return magnitudes_.data();
}

// aubio_fft_get_norm's sqrt(re^2 + im^2) of a spectrum in RealFft's layout; the first and last
// bins are real.
void AnalysisWindow::magnitudes_of(const float *x, float *out) const {
	out[0] = std::sqrt(x[0] * x[0]);
	for (int k = 1; k < hop_; ++k) {
		out[k] = std::sqrt(x[2 * k] * x[2 * k] + x[2 * k + 1] * x[2 * k + 1]);
	}
	out[hop_] = std::sqrt(x[1] * x[1]);
}

void AnalysisWindow::look_ahead(const float *x, int count) {
	(void)count; // the caller's promise: no window asked for ends past analysed() + count
	ahead_samples_ = x;
	ahead_base_ = analysed_;
	std::copy_n(ring_.data() + ring_pos_, window(), ahead_before_.data());
}

void AnalysisWindow::end_look_ahead() {
	ahead_samples_ = nullptr;
}

const lanes::Batch *AnalysisWindow::spectra_ahead(const int64_t *ends, int n, double *energies) {
	constexpr int batch_lanes = lanes::batch_width;
	const int size = window();
	// Each lane's window as it is, contiguous: inside the block, where it lies; across its start,
	// copied from what was before the block and the block. A lane past the n transforms zeros.
	const float *raw[batch_lanes];
	for (int lane = 0; lane < batch_lanes; ++lane) {
		float *copy = raw_.data() + static_cast<size_t>(lane) * static_cast<size_t>(size);
		raw[lane] = copy;
		if (lane >= n) {
			std::fill_n(copy, size, 0.0f);
			continue;
		}
		const int64_t start = ends[lane] - size;
		const int before = static_cast<int>(std::clamp<int64_t>(ahead_base_ - start, 0, size));
		if (before == 0) {
			raw[lane] = ahead_samples_ + (start - ahead_base_);
			continue;
		}
		std::copy_n(ahead_before_.data() + (size - before), before, copy);
		std::copy_n(ahead_samples_ + (start + before - ahead_base_), size - before, copy + before);
	}
	lanes::Batch *batch = fft_.batch();
	lanes::interleave(raw, size, batch);
	// energy()'s sums of the windows where asked, each in its order, all chains in flight; then
	// the Hann window, lane by lane the same product as magnitudes()'s.
	if (energies) {
		using Doubles = double __attribute__((vector_size(batch_lanes * sizeof(double))));
		Doubles energy{};
		for (int i = 0; i < size; ++i) {
			const Doubles x = __builtin_convertvector(batch[i], Doubles);
			energy += x * x;
		}
		for (int lane = 0; lane < n; ++lane) {
			energies[lane] = energy[lane];
		}
	}
	for (int i = 0; i < size; ++i) {
		batch[i] = batch[i] * hann_[static_cast<size_t>(i)];
	}
	fft_.forward_batch();
	// magnitudes_of() in every lane at once: the same sqrt(re^2 + im^2).
	lanes::Batch *magnitudes = batch_magnitudes_.data();
	magnitudes[0] = batch[0] * batch[0];
	for (int k = 1; k < hop_; ++k) {
		magnitudes[k] = batch[2 * k] * batch[2 * k] + batch[2 * k + 1] * batch[2 * k + 1];
	}
	magnitudes[hop_] = batch[1] * batch[1];
	for (int k = 0; k <= hop_; ++k) {
		lanes::sqrt_in_place(magnitudes[k]);
	}
	return magnitudes;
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
