#include "core/features/real_fft.h"

// aubio's Ooura FFT (spectral/ooura_fft8g.c), which aubio's own header does not declare:
// `isgn` 1 forward, -1 backward (unnormalised), `a` in place, `ip` and `w` its tables.
extern "C" void aubio_ooura_rdft(int n, int isgn, float *a, int *ip, float *w);
// Its four-lane copy, built with aubio (SConstruct): `a` holds n groups of four floats, group j
// element j of each transform; the tables must have been made by aubio_ooura_rdft.
extern "C" void aubio_ooura_rdft_lanes(int n, int isgn, float *a, int *ip, float *w);

namespace cadenza::features {

RealFft::RealFft(int size) : size_(size) {
	if (size < 4 || (size & (size - 1)) != 0) {
		return; // Ooura's FFT takes powers of two only
	}
	data_.assign(static_cast<size_t>(size), 0.0f);
	// The sizes aubio_fft gives them; ip_[0] = 0 asks the first call to fill the tables.
	ip_.assign(static_cast<size_t>(bins()), 0);
	w_.assign(static_cast<size_t>(bins()), 0.0f);
	batch_.assign(static_cast<size_t>(size), lanes::Floats{});
	// Ooura's FFT fills its tables on its first call: here, not on the audio thread.
	forward();
	inverse();
}

void RealFft::forward() {
	aubio_ooura_rdft(size_, 1, data_.data(), ip_.data(), w_.data());
}

void RealFft::inverse() {
	aubio_ooura_rdft(size_, -1, data_.data(), ip_.data(), w_.data());
	// aubio_fft_rdo_complex's normalisation, the same multiplication.
	const float scale = static_cast<float>(2.0 / size_);
	for (float &x : data_) {
		x *= scale;
	}
}

void RealFft::forward_batch() {
	aubio_ooura_rdft_lanes(size_, 1, reinterpret_cast<float *>(batch_.data()), ip_.data(), w_.data());
}

void RealFft::inverse_batch() {
	aubio_ooura_rdft_lanes(size_, -1, reinterpret_cast<float *>(batch_.data()), ip_.data(), w_.data());
	const float scale = static_cast<float>(2.0 / size_);
	for (lanes::Floats &x : batch_) {
		x *= scale;
	}
}

} // namespace cadenza::features
