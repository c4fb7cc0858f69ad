#include "core/features/mfcc.h"

#include "core/features/log_lanes.h"

#include <aubio/aubio.h>

#include <algorithm>

namespace cadenza::features {

namespace {

// aubio_priv.h's VERY_SMALL_NUMBER, the least energy whose log10 the MFCC takes (SAFE_LOG10).
constexpr double very_small_number = 2.e-42;

} // namespace

Mfcc::Mfcc(int window, int sample_rate) : energies_(bands, 0.0f) {
	aubio_filterbank_t *mel = new_aubio_filterbank(bands, static_cast<uint_t>(window));
	aubio_dct_t *dct = new_aubio_dct(bands);
	fvec_t *unit = new_fvec(bands), *cepstrum = new_fvec(bands);
	if (mel && dct && unit && cepstrum) {
		aubio_filterbank_set_mel_coeffs(mel, static_cast<smpl_t>(sample_rate), 0.0f,
				std::min(max_hz, 0.5f * static_cast<float>(sample_rate) - 1.0f));
		const fmat_t *coeffs = aubio_filterbank_get_coeffs(mel);
		sparse_bands(coeffs->data, static_cast<int>(coeffs->length));
		static_assert(mfcc_count % lanes::width == 0);
		dct_matrix_.assign(static_cast<size_t>(dct_groups) * bands, lanes::Floats{});
		for (uint_t b = 0; b < bands; ++b) {
			fvec_zeros(unit);
			unit->data[b] = 1.0f;
			aubio_dct_do(dct, unit, cepstrum);
			for (int k = 0; k < mfcc_count; ++k) {
				dct_matrix_[static_cast<size_t>(k / lanes::width) * bands + b][k % lanes::width] = cepstrum->data[k];
			}
		}
	}
	if (cepstrum) {
		del_fvec(cepstrum);
	}
	if (unit) {
		del_fvec(unit);
	}
	if (dct) {
		del_aubio_dct(dct);
	}
	if (mel) {
		del_aubio_filterbank(mel);
	}
}

// Keeps each band's nonzero weights. Summed from the lowest bin up, as aubio's dense product does,
// the bands come out the same to the bit.
void Mfcc::sparse_bands(const float *const *rows, int bins) {
	band_offset_.push_back(0);
	for (int b = 0; b < bands; ++b) {
		const float *row = rows[b];
		unsigned first = 0, end = 0;
		for (int k = 0; k < bins; ++k) {
			if (row[k] != 0.0f) {
				first = end == 0 ? static_cast<unsigned>(k) : first;
				end = static_cast<unsigned>(k) + 1;
			}
		}
		band_first_.push_back(first);
		weights_.insert(weights_.end(), row + first, row + std::max(first, end));
		band_offset_.push_back(static_cast<unsigned>(weights_.size()));
	}
}

// fvec_log10 in place, to the bit: aubio's SAFE_LOG10, log10f of the energy raised to at least
// VERY_SMALL_NUMBER (compared in double, as aubio's macro does), four bands at a time.
void Mfcc::log10_of_energies() {
	static_assert(bands % lanes::width == 0);
	float *e = energies_.data();
	for (int b = 0; b < bands; ++b) {
		e[b] = static_cast<double>(e[b]) < very_small_number ? static_cast<float>(very_small_number) : e[b];
	}
	for (int b = 0; b < bands; b += lanes::width) {
		lanes::store(e + b, lanes::log10_positive(lanes::load(e + b)));
	}
}

void Mfcc::compute(const lanes::Batch *spectra, int count, float *out) {
	using namespace lanes;
	using Doubles = double __attribute__((vector_size(batch_width * sizeof(double))));
	Batch energies[bands];
	for (int b = 0; b < bands; ++b) {
		const Batch *norm = spectra + band_first_[static_cast<size_t>(b)];
		Batch sum{};
		for (unsigned i = band_offset_[static_cast<size_t>(b)]; i < band_offset_[static_cast<size_t>(b) + 1]; ++i) {
			sum += *norm++ * weights_[i];
		}
		// log10_of_energies() lane by lane: raised to at least aubio's smallest, compared in double.
		const BatchMask tiny =
				__builtin_convertvector(__builtin_convertvector(sum, Doubles) < very_small_number, BatchMask);
		const Batch floor = Batch{} + static_cast<float>(very_small_number);
		sum = __builtin_bit_cast(
				Batch, (tiny & __builtin_bit_cast(BatchMask, floor)) | (~tiny & __builtin_bit_cast(BatchMask, sum)));
		Floats low, high;
		split(sum, low, high);
		join(log10_positive(low), log10_positive(high), energies[b]);
	}
	for (int k = 0; k < mfcc_count; ++k) {
		Batch sum{};
		for (int b = 0; b < bands; ++b) {
			sum += dct_weight(k, b) * energies[b];
		}
		for (int i = 0; i < count; ++i) {
			out[i * mfcc_count + k] = sum[i];
		}
	}
}

void Mfcc::compute(const float *spectrum, float *out) {
	for (int b = 0; b < bands; ++b) {
		const float *norm = spectrum + band_first_[static_cast<size_t>(b)];
		float sum = 0.0f;
		for (unsigned i = band_offset_[static_cast<size_t>(b)]; i < band_offset_[static_cast<size_t>(b) + 1]; ++i) {
			sum += *norm++ * weights_[i];
		}
		energies_[static_cast<size_t>(b)] = sum;
	}
	log10_of_energies();
	// All the kept rows at once: each lane's chain of additions is aubio's row sum, band by band.
	lanes::Floats sums[dct_groups] = {};
	for (int b = 0; b < bands; ++b) {
		const float energy = energies_[static_cast<size_t>(b)];
		for (int g = 0; g < dct_groups; ++g) {
			sums[g] += dct_matrix_[static_cast<size_t>(g) * bands + b] * energy;
		}
	}
	for (int g = 0; g < dct_groups; ++g) {
		lanes::store(out + g * lanes::width, sums[g]);
	}
}

} // namespace cadenza::features
