// Descriptors of successive magnitude spectra, each summed in aubio's order so that it is aubio's
// to the bit (tests/unit/test_aubio_reference.cpp), two of them in one pass: the chains of
// additions overlap. One SpectralShape follows one series of spectra (the frames', or the hops')
// and keeps the magnitudes of the spectrum before, for the flux.
//
// Real time: everything is made by the constructor; nothing else allocates or locks.
#pragma once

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

private:
	std::vector<float> previous_;
	std::vector<float> logs_; // hfc_and_flux()'s log(1 + magnitude), computed four at a time
};

} // namespace cadenza::features
