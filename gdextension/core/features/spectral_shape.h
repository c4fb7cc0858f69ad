// Descriptors of successive magnitude spectra, each summed in aubio's order so that it is aubio's
// to the bit (tests/unit/test_aubio_reference.cpp), two of them in one pass: the chains of
// additions overlap. One SpectralShape follows one series of spectra (the frames', or the hops')
// and keeps the magnitudes of the spectrum before, for the flux.
//
// Real time: everything is made by the constructor; nothing else allocates or locks.
#pragma once

#include "core/features/lanes.h"

#include <vector>

namespace cadenza::features {

class SpectralShape {
public:
	explicit SpectralShape(int bins) :
			previous_(static_cast<size_t>(bins), 0.0f), logs_(static_cast<size_t>(bins), 0.0f) {}

	// A frame's: aubio_specdesc "centroid" (cvec_centroid: the magnitude-weighted mean bin, 0 for
	// silence) and "specflux" (the summed rises of the magnitudes since the previous spectrum's).
	void centroid_and_flux(const float *spectrum, float &centroid_bin, float &flux);
	// A hop's two detection functions: aubio_onset's "hfc" of log(1 + magnitude) (cvec_logmag,
	// then the magnitudes weighted by bin number from 1) and aubio_tempo's "specflux".
	void hfc_and_flux(const float *spectrum, float &hfc, float &flux);

	// The same for the first `count` lanes of a batch of successive spectra (bins() vectors, lane
	// i of vector k bin k of spectrum i: AnalysisWindow::spectra_ahead()), into count values
	// each: lane by lane the scalar call's sums on its spectrum, each flux against the lane before
	// (the first against the spectrum before the batch), all lanes' chains in flight.
	void centroid_and_flux(const lanes::Batch *spectra, int count, float *centroid_bin, float *flux);
	void hfc_and_flux(const lanes::Batch *spectra, int count, float *hfc, float *flux);

private:
	// The batch's rises of magnitude, where positive, added to `rises`: each lane's against the lane
	// before, the first's against previous_. keep_last() then keeps lane count - 1's magnitudes.
	void add_rises(const lanes::Batch *spectra, lanes::Batch *rises) const;
	void keep_last(const lanes::Batch *spectra, int count);

	std::vector<float> previous_;
	std::vector<float> logs_; // hfc_and_flux()'s log(1 + magnitude), computed four at a time
};

} // namespace cadenza::features
