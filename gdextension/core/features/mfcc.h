// MFCC of a magnitude spectrum: aubio_mfcc with 40 mel bands (aubio_mfcc_set_mel_coeffs, 0 Hz to
// 8 kHz or just under half the rate, fixed in Hz so input at any rate from 16 kHz up gives
// comparable coefficients), log10 and aubio's DCT, the first mfcc_count coefficients kept. The
// same as aubio_mfcc_do to the bit (tests/unit/test_aubio_reference.cpp), with less work: the mel
// bands are applied sparsely (each triangle touches a few bins, aubio multiplies the whole
// 40 x bins matrix) and only the kept coefficients of the DCT are computed.
//
// Real time: everything is made by the constructor; compute() neither allocates nor locks.
#pragma once

#include "core/features/feature_schema.h"
#include "core/features/lanes.h"

#include <vector>

namespace cadenza::features {

class Mfcc {
public:
	static constexpr int bands = 40;
	static constexpr float max_hz = 8000.0f;

	// For spectra of `window` samples at `sample_rate`.
	Mfcc(int window, int sample_rate);
	bool valid() const { return !dct_matrix_.empty() && !band_offset_.empty(); }

	// The coefficients of the `window` / 2 + 1 magnitudes `spectrum` into `out` (mfcc_count).
	void compute(const float *spectrum, float *out);
	// The same for the first `count` lanes of a batch of spectra (bins() vectors, lane i of vector
	// k bin k of spectrum i: AnalysisWindow::spectra_ahead()), spectrum i's into out + i *
	// mfcc_count: lane by lane compute()'s sums in compute()'s order.
	void compute(const lanes::Batch *spectra, int count, float *out);

private:
	void sparse_bands(const float *const *rows, int bins);
	void log10_of_energies();
	float dct_weight(int coefficient, int band) const {
		return dct_matrix_[static_cast<size_t>(coefficient / lanes::width) * bands + static_cast<size_t>(band)]
						  [coefficient % lanes::width];
	}

	std::vector<unsigned> band_first_;	// first bin of each band, then its weights in weights_
	std::vector<unsigned> band_offset_; // bands + 1 offsets into weights_
	std::vector<float> weights_;
	std::vector<float> energies_; // the bands' energies, then their log10
	// aubio's DCT as a matrix, read off aubio_dct_do once: only the first mfcc_count of its bands
	// coefficients are kept. Stored by band, four coefficients a vector (lanes.h): element
	// [g * bands + b] holds row 4g..4g+3's weights of band b, so four rows sum at once, each in
	// aubio's order of bands.
	static constexpr int dct_groups = mfcc_count / lanes::width;
	std::vector<lanes::Floats> dct_matrix_;
};

} // namespace cadenza::features
