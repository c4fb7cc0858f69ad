// Real FFTs of one size (a power of two) through aubio's FFT, which is Ooura's in this build, the
// same on every platform. Ooura's routine is called directly, in place and in its own packed
// layout: aubio_fft_do_complex and aubio_fft_rdo_complex wrap the same call in two copies and a
// reordering each, which cost as much as a third of the transform at the engine's sizes. The values
// are aubio's to the bit: the same routine on the same numbers, the layout only moves them (and
// negates the imaginary parts, which is exact).
//
// Eight transforms at a time (forward_batch(), inverse_batch()), for analyses that have several
// windows in hand: the same routines made at build time with their data in vectors of eight lanes
// (SConstruct's ooura_lanes_text), so each lane's values are forward()'s or inverse()'s on it, to
// the bit. On x86-64 a second copy built for AVX2 runs where the processor and the system have it
// (half the time of the portable copy's SSE); elsewhere the portable copy, about four lanes for
// the cost of one transform. No fused multiply-adds in either, so both give the same bits.
//
// Its tables are made in the constructor, so no transform allocates or locks, and no state is
// shared between instances or threads.
#pragma once

#include "core/features/lanes.h"

#include <vector>

namespace cadenza::features {

// Which copy of the batched transforms to run: the fastest this processor runs, or the portable
// one (to compare them).
enum class BatchCode { Fastest, Portable };

class RealFft {
public:
	// Allocates; not for the audio thread. valid() is false for a size that is no power of two.
	explicit RealFft(int size, BatchCode code = BatchCode::Fastest);

	bool valid() const { return !data_.empty(); }
	int size() const { return size_; }
	int bins() const { return size_ / 2 + 1; }

	// size() values, transformed in place. As a spectrum (Ooura's layout), for 0 < k < size() / 2:
	// data()[2k] is Re X[k] and data()[2k + 1] is -Im X[k] (X with FFTW's sign convention); data()[0]
	// is X[0] and data()[1] is X[size() / 2], both real.
	float *data() { return data_.data(); }
	const float *data() const { return data_.data(); }
	// The signal in data() to its spectrum, unnormalised.
	void forward();
	// The spectrum in data() to its signal, normalised (the signal itself).
	void inverse();

	// Eight transforms, lane by lane: batch()[j][t] is data()[j] of transform t (size() values).
	lanes::Batch *batch() { return batch_.data(); }
	const lanes::Batch *batch() const { return batch_.data(); }
	void forward_batch();
	void inverse_batch();
	// Whether the batches run the copy built for AVX2.
	bool batches_use_avx2() const { return batch_transform_ != portable_batch_transform(); }

private:
	using BatchTransform = void (*)(int n, int isgn, float *a, int *ip, float *w);
	static BatchTransform portable_batch_transform();

	int size_;
	std::vector<float> data_;
	// Ooura's work area and its tables of twiddle factors, filled by the first transform.
	std::vector<int> ip_;
	std::vector<float> w_;
	std::vector<lanes::Batch> batch_;
	BatchTransform batch_transform_;
};

} // namespace cadenza::features
