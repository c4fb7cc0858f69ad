// Real FFTs of one size through FFTW's r2c/c2r interface, whose codelets use the CPU's vector
// units (aubio 0.4.9 plans FFTW's r2r half-complex transforms, which do not). Planned once with
// FFTW_ESTIMATE, so making one costs no measuring; forward() and inverse() neither allocate nor lock.
#pragma once

#include <complex>
#include <mutex>

namespace cadenza::features {

// FFTW's planner is not thread-safe: whatever makes or destroys a plan holds this, RealFft and the
// aubio objects that plan with FFTW (analysers on several threads plan at the same time).
std::mutex &fftw_planner_mutex();

class RealFft {
public:
	// Allocates and plans (FFTW's planner is not thread-safe: a mutex guards it); not for the audio
	// thread. valid() is false if FFTW could not.
	explicit RealFft(int size);
	~RealFft();
	RealFft(const RealFft &) = delete;
	RealFft &operator=(const RealFft &) = delete;

	bool valid() const { return forward_ != nullptr && inverse_ != nullptr; }
	int size() const { return size_; }
	int bins() const { return size_ / 2 + 1; }
	float *samples() { return samples_; }				  // size() values, forward()'s input, inverse()'s output
	std::complex<float> *spectrum() { return spectrum_; } // bins() values
	// samples() to spectrum(), unnormalised; samples() keeps its values.
	void forward();
	// spectrum() to samples(), unnormalised (size() times the signal); spectrum() is overwritten.
	void inverse();

private:
	int size_;
	float *samples_ = nullptr;
	std::complex<float> *spectrum_ = nullptr;
	void *forward_ = nullptr, *inverse_ = nullptr; // fftwf_plan
};

} // namespace cadenza::features
