// Real FFTs of one size (a power of two) through aubio's FFT, which is Ooura's in this build, the
// same on every platform. Its tables are made in the constructor, so forward() and inverse()
// neither allocate nor lock, and no state is shared between instances or threads.
#pragma once

#include <complex>
#include <vector>

struct _aubio_fft_t;

namespace cadenza::features {

class RealFft {
public:
	// Allocates; not for the audio thread. valid() is false if aubio could not (a size that is no
	// power of two, or no memory).
	explicit RealFft(int size);
	~RealFft();
	RealFft(const RealFft &) = delete;
	RealFft &operator=(const RealFft &) = delete;

	bool valid() const { return fft_ != nullptr; }
	int size() const { return size_; }
	int bins() const { return size_ / 2 + 1; }
	float *samples() { return samples_.data(); }				 // size() values, forward()'s input, inverse()'s output
	std::complex<float> *spectrum() { return spectrum_.data(); } // bins() values
	// samples() to spectrum(), unnormalised (FFTW's sign convention); samples() keeps its values.
	void forward();
	// spectrum() to samples(), normalised (the signal itself); spectrum() keeps its values.
	void inverse();

private:
	int size_;
	_aubio_fft_t *fft_ = nullptr;
	std::vector<float> samples_;
	std::vector<float> packed_; // aubio's layout: r0, r1, ..., r(n/2), i(n/2-1), ..., i1
	std::vector<std::complex<float>> spectrum_;
};

} // namespace cadenza::features
