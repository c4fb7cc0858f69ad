#include "core/features/audio_analyzer.h"

#include "core/features/aubio_log.h"
#include "core/features/halfband.h"
#include "core/features/lanes.h"
#include "core/features/real_fft.h"

// For the peak picker and beat tracker that aubio_onset and aubio_tempo are made of.
#define AUBIO_UNSTABLE 1
#include <aubio/aubio.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <complex>
#include <cstdint>
#include <thread>
#include <utility>
#include <vector>

namespace cadenza::features {

namespace {

constexpr int mel_bands = 40;
constexpr float max_amplitude = 16.0f;					  // samples beyond +-16 full scale count as +-16
constexpr int input_block = AudioAnalyzer::offline_block; // input samples taken at a time, at most
constexpr float mfcc_max_hz = 8000.0f;
constexpr float voiced_confidence = 0.8f; // YIN confidence above which a pitch is trusted
constexpr float voiced_rms = 0.003f;	  // about -50 dBFS: quieter than this is not a note
constexpr double envelope_attack_s = 0.05, envelope_release_s = 0.5;
constexpr double note_density_window_s = 2.0;
constexpr float beat_gate_rms = 0.001f;		// -60 dBFS: beats in a quieter envelope are not music
constexpr float onset_peak_decay = 0.9995f; // per hop: the accent scale forgets in ~20 s
constexpr smpl_t onset_silence_db = -70.0f; // aubio_onset's default
// aubio tests for silence on the hop after a beat, so a click track over digital silence loses
// most beats; Cadenza gates beats on its own envelope instead (beat_gate_rms) and keeps only
// aubio's test at a threshold that digital silence alone (-inf dB) fails.
constexpr smpl_t tempo_silence_db = -1000.0f;

// Halvings of the input rate before analysis: audio from 40 kHz up is analysed at 20..40 kHz.
int halvings_for(int64_t sample_rate) {
	int halvings = 0;
	while ((sample_rate >> halvings) >= 40000) {
		++halvings;
	}
	return halvings;
}

// The analysis hop: the power of two nearest to 11.6 ms (256 samples at 22.05 kHz), so every
// sample rate gets the time resolution aubio's trackers are tuned for.
uint_t hop_for(double analysis_rate) {
	return static_cast<uint_t>(std::exp2(std::round(std::log2(analysis_rate / 86.1328))));
}

// aubio's trackers can answer NaN or infinity on pathological input (a lone spike, long silence
// after a blast); such an answer carries no information, so it reads as `fallback`.
float finite_or(float x, float fallback) {
	return std::isfinite(x) ? x : fallback;
}

// to_analysis_rate() for mono, four samples at a time (lanes.h): each sample bounded to
// +-max_amplitude, NaN and infinity as 0 and counted in `sanitized`, plus 0 as in the plain loop's
// sum, to the bit. Returns how many samples it did, a multiple of four.
int64_t bounded_mono(const float *in, int64_t count, float *out, int64_t &sanitized) {
	using namespace lanes;
	const Floats zero = {}, low = zero - max_amplitude, high = zero + max_amplitude;
	Mask not_finite = {};
	int64_t i = 0;
	for (; i + width <= count; i += width) {
		const Floats x = load(in + i);
		const Mask finite = (bits(x) & 0x7f800000) != 0x7f800000; // exponent not all ones
		not_finite -= ~finite;
		const Floats bounded = select(x < low, low, select(x > high, high, x));
		store(out + i, 0.0f + select(finite, bounded, zero));
	}
	sanitized += not_finite[0] + not_finite[1] + not_finite[2] + not_finite[3];
	return i;
}

// aubio's "centroid" descriptor (cvec_centroid: the magnitude-weighted mean bin, 0 for silence) and
// its "specflux" of one spectrum in one pass, each summed in aubio's order, so the same to the bit:
// the three chains of additions overlap.
void centroid_and_flux(const cvec_t *spectrum, std::vector<smpl_t> &previous, smpl_t &centroid, smpl_t &flux) {
	smpl_t sum = 0.0f, weighted = 0.0f, rises = 0.0f;
	for (uint_t k = 0; k < spectrum->length; ++k) {
		const smpl_t x = spectrum->norm[k];
		sum += x;
		weighted += static_cast<smpl_t>(k) * x;
		const smpl_t rise = x - previous[k];
		rises += rise > 0.0f ? rise : 0.0f;
		previous[k] = x;
	}
	centroid = sum == 0.0f ? 0.0f : weighted / sum;
	flux = rises;
}

// The hop's two detection functions in one pass over its spectrum, each summed in aubio's order, so
// the same to the bit: aubio_onset's "hfc" of log(1 + magnitude) (cvec_logmag, then the magnitudes
// weighted by bin number from 1) and aubio_tempo's "specflux" (the summed rises of the magnitudes
// since the previous hop's, which it keeps). The flux's additions overlap the logarithms.
void hop_novelty(const cvec_t *spectrum, std::vector<smpl_t> &previous, smpl_t &hfc, smpl_t &flux) {
	smpl_t weighted = 0.0f, rises = 0.0f;
	for (uint_t k = 0; k < spectrum->length; ++k) {
		const smpl_t x = spectrum->norm[k];
		weighted += static_cast<smpl_t>(k + 1) * std::log(1.0f * x + 1.0f);
		const smpl_t rise = x - previous[k];
		rises += rise > 0.0f ? rise : 0.0f;
		previous[k] = x;
	}
	hfc = weighted;
	flux = rises;
}

// aubio's ROUND, whose rounding the ported onset and tempo logic must keep.
uint_t aubio_round(double x) {
	return static_cast<uint_t>(std::floor(static_cast<float>(x + 0.5)));
}

// aubio's "yinfast" pitch tracker over the last four hops, with two FFTs a hop where aubio's takes
// three. YIN's difference function needs r(tau), the correlation of the window's first half with the
// whole window: the spectrum of the window is that of its first half plus (-1)^k times that of its
// second half, each zero-padded, and the second half's is the first half's two hops later, so one
// FFT of the newest half a hop is enough. The rest (cumulative mean normalisation, threshold 0.15,
// first dip or global minimum, parabolic interpolation, -50 dB silence, confidence) is aubio's.
class FastYin {
public:
	FastYin(uint_t hop, uint_t sample_rate) :
			hop_(hop), size_(4 * hop), half_(2 * hop), rate_(sample_rate), fft_(static_cast<int>(4 * hop)) {
		window_.assign(size_, 0.0f);
		for (auto &h : halves_) {
			h.assign(static_cast<size_t>(fft_.bins()), {});
		}
		running_.assign(half_, 0.0f);
		yin_ = new_fvec(half_);
	}
	~FastYin() {
		if (yin_) {
			del_fvec(yin_);
		}
	}
	FastYin(const FastYin &) = delete;
	FastYin &operator=(const FastYin &) = delete;

	bool complete() const { return fft_.valid() && yin_; }

	// Takes the newest hop; the pitch (MIDI note, 0 for none) and its confidence.
	void push(const fvec_t *hop_samples, float &midi, float &confidence) {
		smpl_t *x = window_.data();
		std::copy(x + hop_, x + size_, x);
		std::copy_n(hop_samples->data, hop_, x + size_ - hop_);

		// The spectrum of the newest half, zero-padded; the one two hops ago is the window's first half.
		float *padded = fft_.samples();
		std::copy_n(x + half_, half_, padded);
		std::fill(padded + half_, padded + size_, 0.0f);
		fft_.forward();
		newest_ = (newest_ + 1) % 3;
		std::copy_n(fft_.spectrum(), fft_.bins(), halves_[newest_].data());
		correlate(halves_[(newest_ + 1) % 3].data(), halves_[newest_].data());

		// The difference function d(tau) = sum(x[j]^2, j < W) + sum(x[j]^2, tau <= j < tau + W) - 2 r(tau)
		// for each lag tau < W, and its running sum from tau = 1 for dip(), in one pass: the two
		// sums' chains of additions then overlap.
		smpl_t head = 0.0f;
		for (uint_t j = 0; j < half_; ++j) {
			head += x[j] * x[j];
		}
		smpl_t *yin = yin_->data, *running = running_.data();
		const smpl_t *correlation = fft_.samples(); // r(tau)
		constexpr smpl_t scale = 2.0f;
		smpl_t moving = head, sum = 0.0f;
		yin[0] = (head + moving) - scale * correlation[0];
		for (uint_t tau = 1; tau < half_; ++tau) {
			moving = moving - x[tau - 1] * x[tau - 1] + x[tau + half_ - 1] * x[tau + half_ - 1];
			yin[tau] = (head + moving) - scale * correlation[tau];
			sum += yin[tau];
			running[tau] = sum;
		}

		const smpl_t period = dip(yin);
		const smpl_t hz = period > 0.0f ? static_cast<smpl_t>(rate_) / period : 0.0f;
		midi = aubio_silence_detection(hop_samples, pitch_silence_db) ? 0.0f : aubio_freqtomidi(hz);
		confidence = 1.0f - yin[peak_];
	}

private:
	static constexpr smpl_t tolerance = 0.15f;
	static constexpr smpl_t pitch_silence_db = -50.0f;

	// r(tau) into fft_.samples(): the inverse FFT of conj(F1) (F1 + (-1)^k F2).
	void correlate(const std::complex<float> *f1, const std::complex<float> *f2) {
		std::complex<float> *p = fft_.spectrum();
		auto term = [&](int k, float sign) {
			const float ar = f1[k].real(), ai = f1[k].imag();
			const float xr = ar + sign * f2[k].real(), xi = ai + sign * f2[k].imag();
			p[k] = {ar * xr + ai * xi, ar * xi - ai * xr};
		};
		const int bins = fft_.bins(); // odd: the last bin, the Nyquist, is even
		for (int k = 0; k + 1 < bins; k += 2) {
			term(k, 1.0f);
			term(k + 1, -1.0f);
		}
		term(bins - 1, 1.0f);
		fft_.inverse();
	}

	// The cumulative mean normalised difference, in place, from the running sums of the difference;
	// the period at its first dip under the tolerance, else at its minimum, refined by a parabola (0
	// for none). aubio normalises as it searches; normalising first gives the same values and the
	// same dip.
	smpl_t dip(smpl_t *yin) {
		const smpl_t *running = running_.data();
		yin[0] = 1.0f;
		// A zero sum gives 1: four lags at a time (lanes.h), the zero sums dividing 1 instead.
		using namespace lanes;
		const Floats one = Floats{} + 1.0f;
		int tau = 1;
		for (; tau + width <= static_cast<int>(half_); tau += width) {
			const Floats r = load(running + tau), lags = Floats{0.0f, 1.0f, 2.0f, 3.0f} + static_cast<float>(tau);
			const Mask nonzero = r != 0.0f;
			store(yin + tau, select(nonzero, load(yin + tau) * (lags / select(nonzero, r, one)), one));
		}
		for (; tau < static_cast<int>(half_); ++tau) {
			yin[tau] = running[tau] != 0.0f ? yin[tau] * (static_cast<smpl_t>(tau) / running[tau]) : 1.0f;
		}
		for (uint_t period = 2; period + 3 < half_; ++period) {
			if (yin[period] < tolerance && yin[period] < yin[period + 1]) {
				peak_ = period;
				return fvec_quadratic_peak_pos(yin_, peak_);
			}
		}
		peak_ = fvec_min_elem(yin_);
		return fvec_quadratic_peak_pos(yin_, peak_);
	}

	uint_t hop_, size_, half_, rate_;
	RealFft fft_;
	std::vector<smpl_t> window_;
	std::vector<std::complex<float>> halves_[3]; // spectra of the last three newest halves, ring
	uint_t newest_ = 0;
	std::vector<smpl_t> running_; // running sums of the difference function
	fvec_t *yin_ = nullptr;
	uint_t peak_ = 0;
};

} // namespace

// The aubio objects and buffers, all made at creation.
//
// Onsets and tempo read one magnitude spectrum per hop, what aubio_onset and aubio_tempo would
// each compute with their own phase vocoder (and its unused phases); their per-hop logic is
// redone below around aubio's peak pickers and beat tracker, so the results are those of
// aubio_onset "default" and aubio_tempo "default" on the same spectra.
struct AudioAnalyzer::Aubio {
	HalfbandDecimator decimator;
	std::vector<float> block; // the input in progress, downmixed, then at the analysis rate
	double rate;			  // the analysis rate, Hz
	uint_t hop, window, bins;
	// YIN over four hops (46 ms at 44.1 kHz) holds two periods of anything above 43 Hz: cello and
	// left hand. yinfast rather than yinfft, which in aubio 0.4.9 reports no confidence.
	FastYin yin;
	int64_t analysed = 0; // samples at the analysis rate so far
	fvec_t *hop_buffer, *hann;
	// The last `window` samples, written twice so that they lie in order at ring[ring_pos..].
	fvec_t *ring;
	uint_t ring_pos = 0;
	RealFft fft;
	cvec_t *spectrum;

	// Frames: MFCC through a mel filter bank applied sparsely (each triangle touches a few bins,
	// aubio multiplies the whole 40 x bins matrix), then aubio's log10 and DCT as aubio_mfcc_do.
	aubio_filterbank_t *mel;
	std::vector<uint_t> band_first;	 // first bin of each band, then its weights in mel_weights
	std::vector<uint_t> band_offset; // mel_bands + 1 offsets into mel_weights
	std::vector<smpl_t> mel_weights;
	fvec_t *bands;
	aubio_dct_t *dct;
	// aubio's DCT as a matrix (mfcc_count x mel_bands), read off aubio_dct_do once: only the first
	// mfcc_count of its mel_bands coefficients are kept.
	std::vector<smpl_t> dct_matrix;
	fvec_t *cepstrum;
	std::vector<smpl_t> frame_flux; // the previous frame's magnitudes

	// Hops: the spectrum onsets and tempo share, and each one's detection function state.
	cvec_t *hop_spectrum;
	std::vector<smpl_t> tempo_flux; // the previous hop's magnitudes
	aubio_peakpicker_t *onset_peaks, *tempo_peaks;
	fvec_t *onset_value, *tempo_value, *peak;
	uint_t onset_minioi, onset_delay;
	uint_t onset_total = 0, onset_last = 0;
	aubio_beattracking_t *beats;
	fvec_t *tempo_frames, *tempo_candidates;
	uint_t tempo_window, tempo_step;
	sint_t tempo_block = 0;
	uint_t tempo_total = 0, tempo_last = 0;

	Aubio(int64_t sample_rate) :
			decimator(halvings_for(sample_rate), input_block),
			rate(static_cast<double>(sample_rate) / static_cast<double>(1 << decimator.stages())),
			hop(hop_for(rate)),
			window(2 * hop),
			bins(hop + 1),
			yin(hop, static_cast<uint_t>(std::lround(rate))),
			fft(static_cast<int>(window)) {
		const auto sr = static_cast<uint_t>(std::lround(rate));
		block.assign(input_block, 0.0f);
		hop_buffer = new_fvec(hop);
		ring = new_fvec(2 * window);
		hann = new_aubio_window(const_cast<char_t *>("hanningz"), window);
		spectrum = new_cvec(window);

		mel = new_aubio_filterbank(mel_bands, window);
		bands = new_fvec(mel_bands);
		dct = new_aubio_dct(mel_bands);
		cepstrum = new_fvec(mel_bands);
		if (dct && cepstrum) {
			fvec_t *unit = new_fvec(mel_bands);
			dct_matrix.assign(static_cast<size_t>(mfcc_count) * mel_bands, 0.0f);
			for (uint_t b = 0; b < mel_bands; ++b) {
				fvec_zeros(unit);
				unit->data[b] = 1.0f;
				aubio_dct_do(dct, unit, cepstrum);
				for (int k = 0; k < mfcc_count; ++k) {
					dct_matrix[static_cast<size_t>(k) * mel_bands + b] = cepstrum->data[k];
				}
			}
			del_fvec(unit);
		}
		if (mel) {
			// Bands fixed in Hz, so input at any rate from 16 kHz up gives comparable coefficients.
			aubio_filterbank_set_mel_coeffs(
					mel, static_cast<smpl_t>(sr), 0.0f, std::min(mfcc_max_hz, 0.5f * static_cast<float>(sr) - 1.0f));
			sparse_bands(aubio_filterbank_get_coeffs(mel));
		}
		frame_flux.assign(bins, 0.0f);

		hop_spectrum = new_cvec(window);
		// aubio_onset "default": high-frequency content of log(1 + magnitude), threshold 0.058,
		// 50 ms between onsets, -70 dB silence, onset times moved back by 4.3 hops.
		onset_peaks = new_aubio_peakpicker();
		if (onset_peaks) {
			aubio_peakpicker_set_threshold(onset_peaks, 0.058f);
		}
		onset_minioi = aubio_round(0.05f * static_cast<smpl_t>(sr));
		onset_delay = static_cast<uint_t>(4.3 * hop);
		// aubio_tempo "default": spectral flux, threshold 0.3, beats tracked on ~5.8 s of it.
		tempo_flux.assign(bins, 0.0f);
		tempo_peaks = new_aubio_peakpicker();
		if (tempo_peaks) {
			aubio_peakpicker_set_threshold(tempo_peaks, 0.3f);
		}
		tempo_window = std::max<uint_t>(4, std::bit_ceil(static_cast<uint_t>(5.8 * sr / hop)));
		tempo_step = tempo_window / 4;
		tempo_frames = new_fvec(tempo_window);
		tempo_candidates = new_fvec(tempo_step);
		beats = new_aubio_beattracking(tempo_window, hop, sr);
		onset_value = new_fvec(1);
		tempo_value = new_fvec(1);
		peak = new_fvec(1);
	}

	~Aubio() {
		auto del = [](auto *p, auto deleter) {
			if (p) {
				deleter(p);
			}
		};
		del(peak, del_fvec);
		del(tempo_value, del_fvec);
		del(onset_value, del_fvec);
		del(beats, del_aubio_beattracking);
		del(tempo_candidates, del_fvec);
		del(tempo_frames, del_fvec);
		del(tempo_peaks, del_aubio_peakpicker);
		del(onset_peaks, del_aubio_peakpicker);
		del(hop_spectrum, del_cvec);
		del(cepstrum, del_fvec);
		del(dct, del_aubio_dct);
		del(bands, del_fvec);
		del(mel, del_aubio_filterbank);
		del(spectrum, del_cvec);
		del(hann, del_fvec);
		del(ring, del_fvec);
		del(hop_buffer, del_fvec);
	}

	// Appends `n` samples at the analysis rate to the hop and the window.
	void add(const float *x, int n, int &hop_fill) {
		std::copy_n(x, n, hop_buffer->data + hop_fill);
		hop_fill += n;
		for (int i = 0; i < n; ++i) {
			ring->data[ring_pos] = ring->data[ring_pos + window] = x[i];
			ring_pos = ring_pos + 1 == window ? 0 : ring_pos + 1;
		}
		analysed += n;
	}

	bool complete() const {
		return hop_buffer && ring && hann && fft.valid() && spectrum && mel && bands && dct && cepstrum &&
			   hop_spectrum && onset_peaks && tempo_peaks && tempo_frames && tempo_candidates && beats && onset_value &&
			   tempo_value && peak && yin.complete();
	}

	// Keeps each band's nonzero weights. Summed from the lowest bin up, as aubio's dense product
	// does, the bands come out the same to the bit.
	void sparse_bands(const fmat_t *coeffs) {
		band_offset.push_back(0);
		for (uint_t b = 0; b < mel_bands; ++b) {
			const smpl_t *row = coeffs->data[b];
			uint_t first = 0, end = 0;
			for (uint_t k = 0; k < coeffs->length; ++k) {
				if (row[k] != 0.0f) {
					first = end == 0 ? k : first;
					end = k + 1;
				}
			}
			band_first.push_back(first);
			mel_weights.insert(mel_weights.end(), row + first, row + std::max(first, end));
			band_offset.push_back(static_cast<uint_t>(mel_weights.size()));
		}
	}

	// The MFCC of `spectrum`, as aubio_mfcc_do computes them.
	void cepstra() {
		for (uint_t b = 0; b < mel_bands; ++b) {
			const smpl_t *norm = spectrum->norm + band_first[b];
			smpl_t sum = 0.0f;
			for (uint_t i = band_offset[b]; i < band_offset[b + 1]; ++i) {
				sum += *norm++ * mel_weights[i];
			}
			bands->data[b] = sum;
		}
		fvec_log10(bands);
		for (int k = 0; k < mfcc_count; ++k) {
			const smpl_t *row = dct_matrix.data() + static_cast<size_t>(k) * mel_bands;
			smpl_t sum = 0.0f;
			for (uint_t b = 0; b < mel_bands; ++b) {
				sum += row[b] * bands->data[b];
			}
			cepstrum->data[k] = sum;
		}
	}

	// The magnitude spectrum of the Hann-windowed last `window` samples into `out`.
	void magnitudes(cvec_t *out) {
		const smpl_t *last = ring->data + ring_pos;
		float *windowed = fft.samples();
		for (uint_t i = 0; i < window; ++i) {
			windowed[i] = last[i] * hann->data[i];
		}
		fft.forward();
		const std::complex<float> *x = fft.spectrum();
		for (uint_t k = 0; k < bins; ++k) {
			out->norm[k] = std::sqrt(x[k].real() * x[k].real() + x[k].imag() * x[k].imag());
		}
	}

	// The energy of the last `window` samples (frames only: the hops do not need it).
	double energy() const {
		double sum = 0.0;
		const smpl_t *last = ring->data + ring_pos;
		for (uint_t i = 0; i < window; ++i) {
			sum += static_cast<double>(last[i]) * last[i];
		}
		return sum;
	}
};

std::unique_ptr<AudioAnalyzer::Aubio> AudioAnalyzer::make_aubio(int64_t sample_rate, std::string *error) {
	if (sample_rate < 8000 || sample_rate > 192000) {
		*error = "sample rate " + std::to_string(sample_rate) + " Hz is outside 8000..192000 Hz";
		return nullptr;
	}
	route_aubio_log();
	auto aubio = std::make_unique<Aubio>(sample_rate);
	if (!aubio->complete()) {
		*error = "aubio could not create its analysers for " + std::to_string(sample_rate) + " Hz";
		return nullptr;
	}
	return aubio;
}

std::unique_ptr<AudioAnalyzer> AudioAnalyzer::create(const AudioAnalyzerSettings &settings, std::string *error) {
	if (settings.frame_rate < 1 || settings.frame_rate > 1000) {
		*error = "frame rate " + std::to_string(settings.frame_rate) + " is outside 1..1000 frames/s";
		return nullptr;
	}
	std::unique_ptr<Aubio> aubio = make_aubio(settings.sample_rate, error);
	if (!aubio) {
		return nullptr;
	}
	return std::unique_ptr<AudioAnalyzer>(new AudioAnalyzer(settings, std::move(aubio)));
}

AudioAnalyzer::AudioAnalyzer(const AudioAnalyzerSettings &settings, std::unique_ptr<Aubio> aubio) :
		settings_(settings), clock_(settings.sample_rate, settings.frame_rate), aubio_(std::move(aubio)) {
	std::fill(std::begin(onset_samples_), std::end(onset_samples_), -1);
}

bool AudioAnalyzer::prepare_sample_rate(int64_t sample_rate, std::string *error) {
	prepared_ = make_aubio(sample_rate, error);
	prepared_rate_ = sample_rate;
	return prepared_ != nullptr;
}

void AudioAnalyzer::switch_sample_rate() {
	aubio_ = std::move(prepared_);
	settings_.sample_rate = prepared_rate_;
	clock_ = FrameClock(prepared_rate_, settings_.frame_rate);
	// The next frame comes one frame period into the new audio.
	origin_frame_ = next_frame_ - 1;
	samples_ = 0;
	hop_fill_ = 0;
	last_beat_sample_ = -1;
	beat_clock_.reset();
	std::fill(std::begin(novelty_), std::end(novelty_), 0.0f);
	novelty_next_ = 0;
	last_onset_strength_ = 0.0f;
	last_onset_sample_ = -1;
	beat_since_frame_ = onset_since_frame_ = false;
	onset_strength_since_frame_ = 0.0f;
	std::fill(std::begin(onset_samples_), std::end(onset_samples_), -1);
	// What the old stream's trackers said does not describe the new audio.
	pitch_ = pitch_confidence_ = beat_accent_ = 0.0f;
}

AudioAnalyzer::~AudioAnalyzer() = default;

ChannelSet AudioAnalyzer::provided_channels() const {
	ChannelSet all;
	return all.set();
}

double AudioAnalyzer::window_seconds() const {
	return static_cast<double>(aubio_->window) / aubio_->rate;
}

double AudioAnalyzer::analysis_rate() const {
	return aubio_->rate;
}

double AudioAnalyzer::decimation_delay_seconds() const {
	return aubio_->decimator.delay_samples() / static_cast<double>(settings_.sample_rate);
}

double AudioAnalyzer::onset_delay_seconds() const {
	return static_cast<double>(aubio_->onset_delay) / aubio_->rate;
}

int64_t AudioAnalyzer::consume(const float *interleaved, int64_t count, int channels) {
	// A frame whose audio is all in comes first: it must not see the samples after its instant.
	if (frame_due()) {
		compute_frame();
		return 0;
	}
	Aubio &a = *aubio_;
	// Up to the frame's instant or the input sample that completes the hop, whichever comes first.
	const int64_t to_hop =
			static_cast<int64_t>(a.hop - hop_fill_) * (int64_t{1} << a.decimator.stages()) - a.decimator.pending();
	const int64_t n = std::min({count, frame_end(next_frame_) - samples_, to_hop, int64_t{input_block}});
	float *analysed = a.block.data();
	a.add(analysed, to_analysis_rate(interleaved, n, channels, analysed), hop_fill_);
	samples_ += n;
	if (hop_fill_ == static_cast<int>(a.hop)) {
		float midi = 0.0f, confidence = 0.0f;
		a.yin.push(a.hop_buffer, midi, confidence);
		analyse_hop(midi, confidence);
		hop_fill_ = 0;
	}
	return n;
}

int AudioAnalyzer::to_analysis_rate(const float *interleaved, int64_t count, int channels, float *out) {
	const float scale = 1.0f / static_cast<float>(channels);
	int64_t i = channels == 1 ? bounded_mono(interleaved, count, out, sanitized_samples_) : 0;
	for (; i < count; ++i) {
		float sum = 0.0f;
		for (int c = 0; c < channels; ++c) {
			const float x = interleaved[i * channels + c];
			if (std::isfinite(x)) {
				// Far past clipping is not music; bounding it keeps every spectrum finite.
				sum += std::clamp(x, -max_amplitude, max_amplitude);
			} else {
				++sanitized_samples_;
			}
		}
		out[i] = sum * scale;
	}
	return aubio_->decimator.process(out, static_cast<int>(count), out);
}

void AudioAnalyzer::analyse_hop(float midi, float confidence) {
	Aubio &a = *aubio_;
	a.magnitudes(a.hop_spectrum);
	smpl_t hfc = 0.0f, flux = 0.0f;
	hop_novelty(a.hop_spectrum, a.tempo_flux, hfc, flux);
	onset_hop(a, hfc);
	tempo_hop(a, flux);
	pitch_ = finite_or(midi, 0.0f);
	pitch_confidence_ = std::clamp(finite_or(confidence, 0.0f), 0.0f, 1.0f);
}

// aubio_onset_do on the shared spectrum: a peak of the detection function is an onset unless the
// hop is silent or it comes within minioi of the last one; onset times are moved back by the delay.
void AudioAnalyzer::onset_hop(Aubio &a, float hfc) {
	a.onset_value->data[0] = hfc;
	aubio_peakpicker_do(a.onset_peaks, a.onset_value, a.peak);
	bool onset = false;
	if (a.peak->data[0] > 0.0f) {
		const uint_t at = a.onset_total + aubio_round(a.peak->data[0] * a.hop);
		if (!aubio_silence_detection(a.hop_buffer, onset_silence_db) && a.onset_last + a.onset_minioi < at &&
				!(a.onset_last > 0 && a.onset_delay > at)) {
			a.onset_last = std::max(a.onset_delay, at);
			onset = true;
		}
	} else if (a.onset_total <= a.onset_delay && !aubio_silence_detection(a.hop_buffer, onset_silence_db) &&
			   (a.onset_total == 0 || a.onset_last + a.onset_minioi < a.onset_total)) {
		// Sound in the first hops, before an onset could be picked, is an onset where it begins.
		onset = true;
		a.onset_last = a.onset_total + a.onset_delay;
	}
	a.onset_total += a.hop;

	const float strength = std::max(0.0f, finite_or(a.onset_value->data[0], 0.0f));
	onset_strength_peak_ = std::max(strength, onset_strength_peak_ * onset_peak_decay);
	novelty_[novelty_next_] = strength;
	novelty_next_ = (novelty_next_ + 1) % novelty_history;
	onset_strength_since_frame_ = std::max(onset_strength_since_frame_, strength);
	if (onset) {
		onset_since_frame_ = true;
		onset_samples_[onset_next_] = static_cast<int64_t>(a.onset_last - a.onset_delay);
		onset_next_ = (onset_next_ + 1) % onset_history;
		// The onset's strength: the novelty's peak over the hops since it began.
		const int hops = std::clamp(static_cast<int>(a.onset_delay / a.hop) + 2, 1, novelty_history);
		float peak = 0.0f;
		for (int i = 1; i <= hops; ++i) {
			peak = std::max(peak, novelty_[(novelty_next_ - i + novelty_history) % novelty_history]);
		}
		last_onset_strength_ = std::clamp(peak / onset_strength_peak_, 0.0f, 1.0f);
		last_onset_sample_ = static_cast<int64_t>(a.onset_last - a.onset_delay);
		onset_strength_since_frame_ = std::max(onset_strength_since_frame_, peak);
	}
}

// aubio_tempo_do on the shared spectrum: the peak-picked detection function fills a window that
// the beat tracker reads every quarter window; a beat is due when the hop reaches a predicted one.
void AudioAnalyzer::tempo_hop(Aubio &a, float flux) {
	a.tempo_value->data[0] = flux;
	if (a.tempo_block == static_cast<sint_t>(a.tempo_step) - 1) {
		aubio_beattracking_do(a.beats, a.tempo_frames, a.tempo_candidates);
		smpl_t *frames = a.tempo_frames->data;
		std::copy(frames + a.tempo_step, frames + a.tempo_window, frames);
		std::fill(frames + a.tempo_window - a.tempo_step, frames + a.tempo_window, 0.0f);
		a.tempo_block = -1;
	}
	++a.tempo_block;
	aubio_peakpicker_do(a.tempo_peaks, a.tempo_value, a.peak);
	a.tempo_frames->data[a.tempo_window - a.tempo_step + a.tempo_block] =
			aubio_peakpicker_get_thresholded_input(a.tempo_peaks)->data[0];
	smpl_t beat = 0.0f;
	const smpl_t *candidates = a.tempo_candidates->data;
	for (uint_t i = 1; i < candidates[0]; ++i) {
		if (a.tempo_block == static_cast<sint_t>(std::floor(candidates[i]))) {
			beat = candidates[i] - std::floor(candidates[i]);
			if (aubio_silence_detection(a.hop_buffer, tempo_silence_db)) {
				beat = 0.0f;
			}
			a.tempo_last = a.tempo_total + aubio_round(beat * a.hop);
		}
	}
	a.tempo_total += a.hop;
	if (beat != 0.0f) {
		beat_since_frame_ = true;
		last_beat_sample_ = static_cast<int64_t>(a.tempo_last);
		// A beat's accent is the strength of the onset it falls on, if one is within 70 ms of it,
		// else of the novelty at the beat itself.
		const bool on_onset = last_onset_sample_ >= 0 &&
							  std::abs(static_cast<double>(last_beat_sample_ - last_onset_sample_)) <= 0.07 * a.rate;
		beat_accent_ = std::clamp(
				on_onset ? last_onset_strength_ : onset_strength_since_frame_ / onset_strength_peak_, 0.0f, 1.0f);
	}
}

void AudioAnalyzer::compute_frame() {
	Aubio &a = *aubio_;
	Frame &f = history_[computed_ % pending_capacity];
	f = Frame{};
	f.index = next_frame_;
	f.time = clock_.time(next_frame_);
	const double sr = a.rate;
	const double fps = static_cast<double>(settings_.frame_rate);

	// The window ending at this frame's instant.
	a.magnitudes(a.spectrum);
	const double energy = a.energy();
	a.cepstra();
	for (int i = 0; i < mfcc_count; ++i) {
		f[mfcc(i)] = finite_or(a.cepstrum->data[i], 0.0f);
	}
	smpl_t centroid = 0.0f, flux = 0.0f;
	centroid_and_flux(a.spectrum, a.frame_flux, centroid, flux);
	f[Channel::SpectralCentroid] = finite_or(static_cast<float>(centroid * sr / a.window), 0.0f);
	f[Channel::SpectralFlux] = finite_or(flux, 0.0f);

	const auto rms = static_cast<float>(std::sqrt(energy / a.window));
	f[Channel::Rms] = rms;
	f[Channel::Loudness] = std::max(-100.0f, 20.0f * std::log10(std::max(rms, 1e-5f)));
	const double tau = rms > envelope_ ? envelope_attack_s : envelope_release_s;
	const auto keep = static_cast<float>(std::exp(-1.0 / (tau * fps)));
	envelope_ = keep * envelope_ + (1.0f - keep) * rms;
	f[Channel::Envelope] = envelope_;

	const bool voiced = pitch_confidence_ >= voiced_confidence && rms >= voiced_rms && pitch_ > 0.0f;
	if (voiced) {
		f[Channel::PitchChange] = held_pitch_ > 0.0f ? pitch_ - held_pitch_ : 0.0f;
		held_pitch_ = pitch_;
	}
	f[Channel::Pitch] = held_pitch_;
	f[Channel::PitchConfidence] = pitch_confidence_;
	f[Channel::Voiced] = voiced ? 1.0f : 0.0f;

	const int64_t now = a.analysed;
	const float bpm = std::max(0.0f, finite_or(aubio_beattracking_get_bpm(a.beats), 0.0f));
	// aubio places beats on its hop grid and re-phases them every 1.5 s, so they jitter and drift by
	// 10-30 ms against the music; the frames report the steady grid fitted to them (beat_clock.h).
	const bool heard = beat_since_frame_ && envelope_ >= beat_gate_rms && last_beat_sample_ >= 0;
	const double beats_before = beat_clock_.beats();
	beat_clock_.update(1.0 / fps, bpm,
			heard ? std::optional<double>(static_cast<double>(now - last_beat_sample_) / sr) : std::nullopt);
	const bool on_grid = beat_clock_.rate() > 0.0 && std::floor(beat_clock_.beats()) > std::floor(beats_before);
	f[Channel::Beat] = on_grid && envelope_ >= beat_gate_rms ? 1.0f : 0.0f;
	f[Channel::Tempo] = bpm;
	f[Channel::TempoConfidence] = std::clamp(finite_or(aubio_beattracking_get_confidence(a.beats), 0.0f), 0.0f, 1.0f);
	f[Channel::BeatAccent] = beat_accent_;
	if (beat_clock_.rate() > 0.0) {
		f[Channel::BeatPhase] = static_cast<float>(beat_clock_.phase());
	}

	f[Channel::Onset] = onset_since_frame_ ? 1.0f : 0.0f;
	f[Channel::OnsetStrength] = std::clamp(onset_strength_since_frame_ / onset_strength_peak_, 0.0f, 1.0f);
	int recent = 0;
	const auto window = static_cast<int64_t>(note_density_window_s * sr);
	for (const int64_t onset : onset_samples_) {
		recent += onset >= 0 && onset > now - window && onset <= now;
	}
	f[Channel::NoteDensity] = static_cast<float>(recent / note_density_window_s);

	beat_since_frame_ = onset_since_frame_ = false;
	onset_strength_since_frame_ = 0.0f;
	++next_frame_;
	++computed_;
}

const Frame *AudioAnalyzer::pop_frame() {
	const int64_t ready = flushing_ ? computed_ : computed_ - lookahead_frames();
	if (emitted_ >= ready) {
		return nullptr;
	}
	const int64_t j = emitted_++;
	out_ = history_[j % pending_capacity];
	finish_frame(out_);
	return &out_;
}

// Fills the MFCC deltas of `frame`: the least-squares slope over five frames, centred on it or, in
// causal mode, on the frame two before it. Frames before the start or after the end repeat the
// first or last one.
void AudioAnalyzer::finish_frame(Frame &frame) {
	const int64_t centre = settings_.delta == DeltaMode::Centred ? frame.index : frame.index - 2;
	auto coefficient = [&](int64_t k, int i) {
		k = std::clamp<int64_t>(k, 0, computed_ - 1);
		return history_[k % pending_capacity][mfcc(i)];
	};
	for (int i = 0; i < mfcc_count; ++i) {
		frame[mfcc_delta(i)] = (coefficient(centre + 1, i) - coefficient(centre - 1, i) +
									   2.0f * (coefficient(centre + 2, i) - coefficient(centre - 2, i))) /
							   10.0f;
	}
}

namespace {

// An input block at the analysis rate, with the pitch of every hop completed in it, on its way
// from analyse_offline()'s reading thread to its analysing one.
struct AnalysedBlock {
	std::vector<float> samples; // `count` of them used
	int count = 0;
	int64_t input_end = 0;						  // input sample frames read up to the block's end
	std::vector<std::pair<float, float>> pitches; // (MIDI note, confidence) of each hop, oldest first
	bool last = false;							  // the stream ends with it
};

// One writer, one reader, no lock: each side waits (std::atomic::wait) only on a full or empty ring.
class BlockRing {
public:
	BlockRing(int blocks, int samples, int hops) : blocks_(static_cast<size_t>(blocks)) {
		for (AnalysedBlock &block : blocks_) {
			block.samples.resize(static_cast<size_t>(samples));
			block.pitches.reserve(static_cast<size_t>(hops));
		}
	}

	// The writer's next block; null once the reader has given up.
	AnalysedBlock *to_fill() {
		const int64_t written = written_.load(std::memory_order_relaxed);
		for (int64_t taken = taken_.load(std::memory_order_acquire); written - taken == size();
				taken = taken_.load(std::memory_order_acquire)) {
			taken_.wait(taken, std::memory_order_acquire);
		}
		return abandoned_.load(std::memory_order_acquire) ? nullptr : &blocks_[static_cast<size_t>(written % size())];
	}
	void filled() {
		written_.fetch_add(1, std::memory_order_release);
		written_.notify_one();
	}

	const AnalysedBlock &to_take() {
		const int64_t taken = taken_.load(std::memory_order_relaxed);
		for (int64_t written = written_.load(std::memory_order_acquire); written == taken;
				written = written_.load(std::memory_order_acquire)) {
			written_.wait(written, std::memory_order_acquire);
		}
		return blocks_[static_cast<size_t>(taken % size())];
	}
	void taken() {
		taken_.fetch_add(1, std::memory_order_release);
		taken_.notify_one();
	}
	// The reader stops early (on_frame threw): the writer's wait for room ends, with no block.
	void abandon() {
		abandoned_.store(true, std::memory_order_release);
		taken_.fetch_add(size(), std::memory_order_release);
		taken_.notify_one();
	}

private:
	int64_t size() const { return static_cast<int64_t>(blocks_.size()); }

	std::vector<AnalysedBlock> blocks_;
	std::atomic<int64_t> written_{0}, taken_{0};
	std::atomic<bool> abandoned_{false};
};

} // namespace

// The reading thread does what consume() does before the hop's analysis (the input stage) and
// the pitch tracker, which needs nothing but the hop's samples; the calling thread takes the
// samples through the same hop and frame boundaries as push() and gets each hop's pitch from
// the block that completed it. Both count analysis-rate samples from the same origin, so hops
// fall at the same samples on both sides.
void AudioAnalyzer::analyse_offline(
		int channels, const Reader &read, const std::function<void(const Frame &)> &on_frame) {
	Aubio &a = *aubio_;
	const int stages = a.decimator.stages();
	const int hop = static_cast<int>(a.hop);
	BlockRing ring(16, input_block, input_block / hop + 1);
	std::thread reader([&, hop_fill = hop_fill_, input_end = samples_]() mutable {
		std::vector<float> input(static_cast<size_t>(input_block) * static_cast<size_t>(channels));
		const std::unique_ptr<fvec_t, void (*)(fvec_t *)> pitch_hop(new_fvec(a.hop), &del_fvec);
		std::copy_n(a.hop_buffer->data, hop_fill, pitch_hop->data);
		for (bool last = false; !last;) {
			AnalysedBlock *block = ring.to_fill();
			if (!block) {
				return;
			}
			const int64_t got = std::max<int64_t>(0, read(input.data(), input_block));
			last = got == 0;
			block->count = to_analysis_rate(input.data(), got, channels, block->samples.data());
			input_end += got;
			block->input_end = input_end;
			block->last = last;
			block->pitches.clear();
			for (int i = 0; i < block->count;) {
				const int n = std::min(block->count - i, hop - hop_fill);
				std::copy_n(block->samples.data() + i, n, pitch_hop->data + hop_fill);
				hop_fill += n;
				i += n;
				if (hop_fill == hop) {
					float midi = 0.0f, confidence = 0.0f;
					a.yin.push(pitch_hop.get(), midi, confidence);
					block->pitches.emplace_back(midi, confidence);
					hop_fill = 0;
				}
			}
			ring.filled();
		}
	});
	// Frame k is due once the input holds its audio; its analysis-rate samples then end at
	// frame_end(k) >> stages, with every hop completed up to there analysed, as in push().
	auto frame_at = [&](int64_t input_end) {
		const int64_t end = frame_end(next_frame_);
		return end <= input_end && end >> stages == a.analysed;
	};
	try {
		for (bool last = false; !last;) {
			const AnalysedBlock &block = ring.to_take();
			last = block.last;
			const float *x = block.samples.data();
			size_t pitch = 0;
			for (int left = block.count;;) {
				while (frame_at(block.input_end)) {
					compute_frame();
					while (const Frame *frame = pop_frame()) {
						on_frame(*frame);
					}
				}
				if (left == 0) {
					break;
				}
				const int n = static_cast<int>(
						std::min<int64_t>({left, hop - hop_fill_, (frame_end(next_frame_) >> stages) - a.analysed}));
				a.add(x, n, hop_fill_);
				x += n;
				left -= n;
				if (hop_fill_ == hop) {
					analyse_hop(block.pitches[pitch].first, block.pitches[pitch].second);
					++pitch;
					hop_fill_ = 0;
				}
			}
			samples_ = block.input_end;
			ring.taken();
		}
	} catch (...) {
		ring.abandon();
		reader.join();
		throw;
	}
	reader.join();
	flush(on_frame);
}

} // namespace cadenza::features
