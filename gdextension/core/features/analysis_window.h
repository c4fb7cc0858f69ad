// The analysis-rate audio the hop and frame analysers read: the hop in progress, and the last
// window (two hops) of samples with its Hann-windowed magnitude spectrum: aubio's phase vocoder's
// (aubio_pvoc, "hanningz") for the same samples, to the bit (its half-window shift before the FFT
// changes no magnitude; tests/unit/test_aubio_reference.cpp). One spectrum a hop serves onsets and
// tempo, one a frame the MFCC and spectral shape, where aubio_onset, aubio_tempo and a frame's
// aubio_pvoc would each compute their own.
//
// Offline, the block about to be added is known (look_ahead()): spectra_ahead() transforms the
// windows that will end at given places in it eight at a time (RealFft's batches), with the same
// values to the bit, and leaves them interleaved for the units that take a batch (spectral_shape.h,
// mfcc.h), each lane's sums in the order of one spectrum's.
//
// The hop is the power of two nearest to 11.6 ms (256 samples at 22.05 kHz), so every sample rate
// gets the time resolution aubio's trackers are tuned for.
//
// Real time: everything is made by the constructor; nothing else allocates or locks.
#pragma once

#include "core/features/real_fft.h"

#include <cstdint>
#include <vector>

namespace cadenza::features {

class AnalysisWindow {
public:
	explicit AnalysisWindow(double analysis_rate);
	// False when aubio could not make its FFT or window.
	bool valid() const { return fft_.valid() && !hann_.empty(); }

	int hop() const { return hop_; }
	int window() const { return 2 * hop_; }
	int bins() const { return hop_ + 1; }

	// Appends `n` samples (at most the rest of the hop) to the hop and the window.
	void add(const float *x, int n);
	int hop_fill() const { return hop_fill_; } // samples in the hop so far
	bool hop_complete() const { return hop_fill_ == hop_; }
	const float *hop_samples() const { return hop_samples_.data(); }
	void next_hop() { hop_fill_ = 0; }
	int64_t analysed() const { return analysed_; } // samples added so far

	// The magnitude spectrum of the Hann-windowed last window() samples, bins() values, valid until
	// the next add(). Computed once for each window.
	const float *magnitudes();
	// The energy of the last window() samples.
	double energy() const;

	// Offline: the next add()s will bring the `count` samples `x`, which must stay until
	// end_look_ahead(); that must come before anything else is added.
	void look_ahead(const float *x, int count);
	void end_look_ahead();
	// Offline, after look_ahead(): the magnitude spectra of the `n` (up to lanes::batch_width)
	// windows that end at `ends` (analysed() values, none before analysed() or past the announced
	// samples), as magnitudes() would give each: bins() vectors, lane i of vector k bin k of window
	// i's, valid until the next call; their energy()s into `energies` unless it is null.
	const lanes::Batch *spectra_ahead(const int64_t *ends, int n, double *energies);

private:
	int hop_;
	int hop_fill_ = 0;
	int64_t analysed_ = 0;
	std::vector<float> hop_samples_;
	std::vector<float> hann_;
	// The last window() samples, written twice so that they lie in order at ring_[ring_pos_..].
	std::vector<float> ring_;
	int ring_pos_ = 0;
	RealFft fft_;
	std::vector<float> magnitudes_;
	int64_t magnitudes_at_ = -1; // analysed() when magnitudes_ were computed, -1 for never
	void magnitudes_of(const float *spectrum, float *out) const;

	// What look_ahead() announced: the block, the window() samples before it.
	const float *ahead_samples_ = nullptr;
	int64_t ahead_base_ = 0; // analysed() at look_ahead()
	std::vector<float> ahead_before_;
	std::vector<float> raw_;					 // spectra_ahead()'s windows that straddle the block's start
	std::vector<lanes::Batch> batch_magnitudes_; // spectra_ahead()'s spectra, interleaved
};

} // namespace cadenza::features
