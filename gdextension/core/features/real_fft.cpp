#include "core/features/real_fft.h"

#include <aubio/aubio.h>

namespace cadenza::features {

RealFft::RealFft(int size) : size_(size) {
	if (size < 2 || (size & (size - 1)) != 0) {
		return; // Ooura's FFT takes powers of two only
	}
	samples_.assign(static_cast<size_t>(size), 0.0f);
	packed_.assign(static_cast<size_t>(size), 0.0f);
	spectrum_.assign(static_cast<size_t>(bins()), {});
	fft_ = new_aubio_fft(static_cast<uint_t>(size));
	if (fft_) {
		// Ooura's FFT fills its tables on its first call: here, not on the audio thread.
		forward();
		inverse();
	}
}

RealFft::~RealFft() {
	if (fft_) {
		del_aubio_fft(fft_);
	}
}

void RealFft::forward() {
	const fvec_t in{static_cast<uint_t>(size_), samples_.data()};
	fvec_t packed{static_cast<uint_t>(size_), packed_.data()};
	aubio_fft_do_complex(fft_, &in, &packed);
	const int half = size_ / 2;
	spectrum_[0] = {packed_[0], 0.0f};
	for (int k = 1; k < half; ++k) {
		spectrum_[k] = {packed_[k], packed_[size_ - k]};
	}
	spectrum_[half] = {packed_[half], 0.0f};
}

void RealFft::inverse() {
	const int half = size_ / 2;
	packed_[0] = spectrum_[0].real();
	for (int k = 1; k < half; ++k) {
		packed_[k] = spectrum_[k].real();
		packed_[size_ - k] = spectrum_[k].imag();
	}
	packed_[half] = spectrum_[half].real();
	const fvec_t packed{static_cast<uint_t>(size_), packed_.data()};
	fvec_t out{static_cast<uint_t>(size_), samples_.data()};
	aubio_fft_rdo_complex(fft_, &packed, &out);
}

} // namespace cadenza::features
