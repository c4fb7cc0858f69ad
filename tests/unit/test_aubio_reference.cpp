// The feature engine's units beside aubio's own objects on the same real audio: the first 40 s of
// the demo's Träumerei (godot_project/demo/music/traumerei.wav, which tools/cadenza build renders),
// through the engine's input stage to its analysis rate (22.05 kHz), hop by hop. Where a unit's
// comments say it gives aubio's values to the bit, the test asserts exactly that; where it
// computes differently (the pitch tracker's FFTs), the measured difference is the bound. The
// offline analysis's batches (eight transforms at a time) are checked here too.
#include "core/features/analysis_window.h"
#include "core/features/input_stage.h"
#include "core/features/mfcc.h"
#include "core/features/onset_tracker.h"
#include "core/features/pitch_yinfast.h"
#include "core/features/real_fft.h"
#include "core/features/spectral_shape.h"
#include "core/features/tempo_tracker.h"
#include "core/features/wav_source.h"

#define AUBIO_UNSTABLE 1
#include <aubio/aubio.h>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace cadenza::features;

namespace {

constexpr const char *music_path = "godot_project/demo/music/traumerei.wav";
constexpr double excerpt_seconds = 40.0;

struct Music {
	double rate = 0.0; // the analysis rate
	std::vector<float> samples;
};

// The excerpt at the analysis rate, as the engine's input stage makes it.
const Music &music() {
	static const Music made = [] {
		Music m;
		auto wav = WavSource::open(music_path);
		REQUIRE_MESSAGE(wav, music_path << " is missing: tools/cadenza build renders it");
		InputStage input(wav->sample_rate(), 4096);
		m.rate = input.rate();
		std::vector<float> block(4096);
		for (auto left = static_cast<int64_t>(excerpt_seconds * static_cast<double>(wav->sample_rate())); left > 0;) {
			const int64_t got = wav->read(block.data(), std::min<int64_t>(left, 4096));
			if (got == 0) {
				break;
			}
			left -= got;
			const int made_samples = input.process(block.data(), got, 1, block.data());
			m.samples.insert(m.samples.end(), block.begin(), block.begin() + made_samples);
		}
		return m;
	}();
	return made;
}

template <typename T, void (*Delete)(T *)> struct Deleter {
	void operator()(T *p) const { Delete(p); }
};
template <typename T, void (*Delete)(T *)> using Owned = std::unique_ptr<T, Deleter<T, Delete>>;

bool same_bits(float a, float b) {
	return std::memcmp(&a, &b, sizeof a) == 0;
}

bool same_bits(const float *a, const float *b, int n) {
	return std::memcmp(a, b, sizeof(float) * static_cast<size_t>(n)) == 0;
}

// The hops of the excerpt, each as a view aubio takes, and aubio's phase vocoder's spectrum of it.
struct Hops {
	explicit Hops(int hop) : hop_(hop), window_(2 * hop) {
		pvoc_.reset(new_aubio_pvoc(static_cast<uint_t>(window_), static_cast<uint_t>(hop)));
		grain_.reset(new_cvec(static_cast<uint_t>(window_)));
		REQUIRE((pvoc_ && grain_));
	}
	int count() const { return static_cast<int>(music().samples.size()) / hop_; }
	fvec_t hop(int i) const {
		return {static_cast<uint_t>(hop_), const_cast<float *>(music().samples.data()) + static_cast<size_t>(i) * hop_};
	}
	// aubio_pvoc_do of hop i: call once per hop, in order.
	const cvec_t *aubio_spectrum(int i) {
		const fvec_t h = hop(i);
		aubio_pvoc_do(pvoc_.get(), &h, grain_.get());
		return grain_.get();
	}

private:
	int hop_, window_;
	Owned<aubio_pvoc_t, del_aubio_pvoc> pvoc_;
	Owned<cvec_t, del_cvec> grain_;
};

} // namespace

TEST_CASE("the analysis window's spectrum is aubio's phase vocoder's, to the bit, hop by hop") {
	AnalysisWindow window(music().rate);
	Hops hops(window.hop());
	int same = 0;
	const int n = hops.count();
	for (int i = 0; i < n; ++i) {
		const fvec_t h = hops.hop(i);
		window.add(h.data, window.hop());
		window.next_hop();
		const float *ours = window.magnitudes();
		const cvec_t *theirs = hops.aubio_spectrum(i);
		same += same_bits(ours, theirs->norm, window.bins());
	}
	CHECK(n > 3000);
	CHECK(same == n);
}

TEST_CASE("the analysis window's spectra transformed eight at a time (offline) are aubio's, to the bit") {
	// Blocks of 2048 samples (the CLI's at 44.1 and 48 kHz), each hop's window asked for ahead as
	// analyse_offline() does, in batches of 8, 5 and 3 (partial batches too); the hops then end
	// inside blocks and on their edges. Each energy is the one energy() gives once the hop is in.
	AnalysisWindow window(music().rate);
	Hops hops(window.hop());
	const int hop = window.hop(), n = hops.count(), block = 2048, per_block = block / hop;
	std::vector<int64_t> ends;
	std::vector<float> ours(static_cast<size_t>(per_block) * static_cast<size_t>(window.bins()));
	std::vector<double> energies(static_cast<size_t>(per_block));
	int same = 0, same_energy = 0, compared = 0, round = 0;
	for (int first = 0; first + per_block <= n; first += per_block, ++round) {
		const float *x = music().samples.data() + static_cast<size_t>(first) * static_cast<size_t>(hop);
		ends.clear();
		for (int i = 1; i <= per_block; ++i) {
			ends.push_back(window.analysed() + static_cast<int64_t>(i) * hop);
		}
		window.look_ahead(x, block);
		const int split = round % 2 == 0 ? per_block : 5;
		for (int from = 0; from < per_block; from = std::min(per_block, from + split)) {
			const int count = std::min(split, per_block - from);
			const lanes::Batch *spectra = window.spectra_ahead(ends.data() + from, count, energies.data() + from);
			for (int lane = 0; lane < count; ++lane) {
				for (int k = 0; k < window.bins(); ++k) {
					ours[static_cast<size_t>((from + lane) * window.bins() + k)] = spectra[k][lane];
				}
			}
		}
		for (int i = 0; i < per_block; ++i) {
			window.add(x + static_cast<size_t>(i) * static_cast<size_t>(hop), hop);
			window.next_hop();
			same += same_bits(ours.data() + static_cast<size_t>(i * window.bins()),
					hops.aubio_spectrum(first + i)->norm, window.bins());
			same_energy += same_bits(energies[static_cast<size_t>(i)], window.energy());
			++compared;
		}
		window.end_look_ahead();
	}
	CHECK(compared > 3000);
	CHECK(same == compared);
	CHECK(same_energy == compared);
}

TEST_CASE("Ooura's FFT eight transforms at a time is Ooura's one at a time, to the bit, in each copy") {
	constexpr int batch_lanes = lanes::batch_width;
	std::mt19937 random(4);
	std::uniform_real_distribution<float> value(-1.0f, 1.0f);
	for (const BatchCode code : {BatchCode::Fastest, BatchCode::Portable}) {
		for (const int size : {256, 512, 1024, 2048}) {
			RealFft one(size), batched(size, code);
			REQUIRE((one.valid() && batched.valid()));
			std::vector<float> signals(static_cast<size_t>(batch_lanes * size));
			for (float &x : signals) {
				x = value(random);
			}
			for (int j = 0; j < size; ++j) {
				for (int t = 0; t < batch_lanes; ++t) {
					batched.batch()[j][t] = signals[static_cast<size_t>(t * size + j)];
				}
			}
			batched.forward_batch();
			int forward_same = 0, inverse_same = 0;
			std::vector<std::vector<float>> spectra(batch_lanes);
			for (int t = 0; t < batch_lanes; ++t) {
				std::copy_n(signals.data() + static_cast<size_t>(t) * static_cast<size_t>(size), size, one.data());
				one.forward();
				spectra[static_cast<size_t>(t)].assign(one.data(), one.data() + size);
				bool same_lane = true;
				for (int j = 0; j < size; ++j) {
					same_lane = same_lane && same_bits(batched.batch()[j][t], one.data()[j]);
				}
				forward_same += same_lane;
			}
			batched.inverse_batch();
			for (int t = 0; t < batch_lanes; ++t) {
				std::copy(spectra[static_cast<size_t>(t)].begin(), spectra[static_cast<size_t>(t)].end(), one.data());
				one.inverse();
				bool same_lane = true;
				for (int j = 0; j < size; ++j) {
					same_lane = same_lane && same_bits(batched.batch()[j][t], one.data()[j]);
				}
				inverse_same += same_lane;
			}
			const bool avx2 = batched.batches_use_avx2();
			CHECK_MESSAGE(forward_same == batch_lanes, "size " << size << (avx2 ? ", AVX2" : ", portable"));
			CHECK_MESSAGE(inverse_same == batch_lanes, "size " << size << (avx2 ? ", AVX2" : ", portable"));
		}
	}
	// The portable copy is what a processor without AVX2 runs; this machine's runs the other one.
	CHECK_FALSE(RealFft(512, BatchCode::Portable).batches_use_avx2());
#if defined(__x86_64__)
	const std::string fastest = RealFft(512).batches_use_avx2() ? "AVX2" : "portable";
	MESSAGE("the fastest batches on this machine: " << fastest);
#endif
}

TEST_CASE("the MFCC, centroid, flux and hop novelty of a spectrum are aubio's, to the bit") {
	const int sr = static_cast<int>(std::lround(music().rate));
	AnalysisWindow window(music().rate);
	Hops hops(window.hop());
	const auto w = static_cast<uint_t>(window.window());
	Owned<aubio_mfcc_t, del_aubio_mfcc> their_mfcc(new_aubio_mfcc(w, Mfcc::bands, mfcc_count, static_cast<uint_t>(sr)));
	REQUIRE(their_mfcc);
	aubio_mfcc_set_mel_coeffs(their_mfcc.get(), 0.0f, std::min(Mfcc::max_hz, 0.5f * static_cast<float>(sr) - 1.0f));
	Owned<aubio_specdesc_t, del_aubio_specdesc> their_centroid(new_aubio_specdesc("centroid", w)),
			their_flux(new_aubio_specdesc("specflux", w)), their_hfc(new_aubio_specdesc("hfc", w));
	Owned<fvec_t, del_fvec> coefficients(new_fvec(mfcc_count)), value(new_fvec(1));
	Owned<cvec_t, del_cvec> logmag(new_cvec(w));
	Mfcc mfcc(window.window(), sr);
	SpectralShape shape(window.bins());
	SpectralShape novelty(window.bins());
	REQUIRE(mfcc.valid());
	int mfcc_same = 0, centroid_same = 0, flux_same = 0, hfc_same = 0, novelty_flux_same = 0;
	// The same units taking the spectra a batch at a time (as the offline analysis does), in
	// batches of 8, 3 and 1: lane by lane the same values, each flux against the spectrum before.
	Mfcc batch_mfcc(window.window(), sr);
	SpectralShape batch_shape(window.bins()), batch_novelty(window.bins());
	std::vector<lanes::Batch> batch(static_cast<size_t>(window.bins()));
	Hops batch_hops(window.hop()); // aubio's spectra again, each taken once, in order
	Owned<cvec_t, del_cvec> kept[lanes::batch_width];
	for (auto &spectrum : kept) {
		spectrum.reset(new_cvec(w));
	}
	int batch_mfcc_same = 0, batch_shape_same = 0, batch_novelty_same = 0, batched = 0;
	const int batch_sizes[] = {lanes::batch_width, 3, 1};
	const int n = hops.count();
	for (int first = 0, round = 0; first < n; ++round) {
		const int count = std::min(batch_sizes[round % 3], n - first);
		for (int lane = 0; lane < count; ++lane) {
			cvec_copy(batch_hops.aubio_spectrum(first + lane), kept[lane].get());
			for (int k = 0; k < window.bins(); ++k) {
				batch[static_cast<size_t>(k)][lane] = kept[lane]->norm[k];
			}
		}
		float cepstra[lanes::batch_width * mfcc_count], centroids[lanes::batch_width], fluxes[lanes::batch_width];
		float hfcs[lanes::batch_width], novelty_fluxes[lanes::batch_width];
		batch_mfcc.compute(batch.data(), count, cepstra);
		batch_shape.centroid_and_flux(batch.data(), count, centroids, fluxes);
		batch_novelty.hfc_and_flux(batch.data(), count, hfcs, novelty_fluxes);
		for (int lane = 0; lane < count; ++lane) {
			const cvec_t *spectrum = kept[lane].get();
			aubio_mfcc_do(their_mfcc.get(), spectrum, coefficients.get());
			batch_mfcc_same += same_bits(cepstra + lane * mfcc_count, coefficients->data, mfcc_count);
			aubio_specdesc_do(their_centroid.get(), spectrum, value.get());
			const float centroid = value->data[0];
			aubio_specdesc_do(their_flux.get(), spectrum, value.get());
			const float flux = value->data[0];
			batch_shape_same += same_bits(centroids[lane], centroid) && same_bits(fluxes[lane], flux);
			cvec_copy(spectrum, logmag.get());
			cvec_logmag(logmag.get(), 1.0f);
			aubio_specdesc_do(their_hfc.get(), logmag.get(), value.get());
			batch_novelty_same += same_bits(hfcs[lane], value->data[0]) && same_bits(novelty_fluxes[lane], flux);
			++batched;
		}
		first += count;
	}
	CHECK(batched == n);
	CHECK(batch_mfcc_same == n);
	CHECK(batch_shape_same == n);
	CHECK(batch_novelty_same == n);
	// aubio's specflux keeps the spectrum before: the scalar pass below starts it afresh.
	their_flux.reset(new_aubio_specdesc("specflux", w));
	for (int i = 0; i < n; ++i) {
		const cvec_t *spectrum = hops.aubio_spectrum(i);
		float ours[mfcc_count];
		mfcc.compute(spectrum->norm, ours);
		aubio_mfcc_do(their_mfcc.get(), spectrum, coefficients.get());
		mfcc_same += same_bits(ours, coefficients->data, mfcc_count);

		float centroid = 0.0f, flux = 0.0f;
		shape.centroid_and_flux(spectrum->norm, centroid, flux);
		aubio_specdesc_do(their_centroid.get(), spectrum, value.get());
		centroid_same += same_bits(centroid, value->data[0]);
		aubio_specdesc_do(their_flux.get(), spectrum, value.get());
		flux_same += same_bits(flux, value->data[0]);

		float hfc = 0.0f, novelty_flux = 0.0f;
		novelty.hfc_and_flux(spectrum->norm, hfc, novelty_flux);
		novelty_flux_same += same_bits(novelty_flux, flux);
		cvec_copy(spectrum, logmag.get());
		cvec_logmag(logmag.get(), 1.0f); // aubio_onset "default" compresses before its hfc
		aubio_specdesc_do(their_hfc.get(), logmag.get(), value.get());
		hfc_same += same_bits(hfc, value->data[0]);
	}
	CHECK(mfcc_same == n);
	CHECK(centroid_same == n);
	CHECK(flux_same == n);
	CHECK(novelty_flux_same == n);
	CHECK(hfc_same == n);
}

TEST_CASE("pitch: the two-FFT yinfast beside aubio_pitch \"yinfast\"") {
	const int sr = static_cast<int>(std::lround(music().rate));
	AnalysisWindow window(music().rate);
	const int hop = window.hop();
	Hops hops(hop);
	Owned<aubio_pitch_t, del_aubio_pitch> theirs(new_aubio_pitch(
			"yinfast", static_cast<uint_t>(4 * hop), static_cast<uint_t>(hop), static_cast<uint_t>(sr)));
	REQUIRE(theirs);
	aubio_pitch_set_unit(theirs.get(), "midi");
	aubio_pitch_set_silence(theirs.get(), PitchYinFast::silence_db);
	Owned<fvec_t, del_fvec> out(new_fvec(1));
	PitchYinFast ours(hop, sr);
	REQUIRE(ours.valid());
	// Where both call a hop voiced (confidence 0.8, as the frames do), the largest difference in
	// pitch, and over every hop the largest in confidence and whether one finds a pitch the other
	// does not. Measured on the 3445 hops: 1473 identical to the bit, the rest within 1.53e-5
	// semitones (0.0015 cents) and 2.98e-7 of confidence, never a pitch where the other has none.
	int same = 0, voiced = 0, one_sided = 0, n = hops.count();
	float largest_midi = 0.0f, largest_confidence = 0.0f;
	for (int i = 0; i < n; ++i) {
		const fvec_t h = hops.hop(i);
		const PitchYinFast::Pitch p = ours.push(h.data);
		aubio_pitch_do(theirs.get(), &h, out.get());
		const float midi = out->data[0], confidence = aubio_pitch_get_confidence(theirs.get());
		same += same_bits(p.midi, midi) && same_bits(p.confidence, confidence);
		one_sided += (p.midi == 0.0f) != (midi == 0.0f);
		largest_confidence = std::max(largest_confidence, std::fabs(p.confidence - confidence));
		if (confidence >= 0.8f && p.confidence >= 0.8f) {
			++voiced;
			largest_midi = std::max(largest_midi, std::fabs(p.midi - midi));
		}
	}
	MESSAGE("yinfast beside aubio's: " << same << " of " << n << " hops identical, " << voiced
									   << " voiced, largest difference " << largest_midi << " semitones, "
									   << largest_confidence << " confidence");
	CHECK(voiced > n / 2);
	CHECK(one_sided == 0);
	CHECK(largest_midi <= 5e-5f);
	CHECK(largest_confidence <= 1e-6f);
}

TEST_CASE("onsets and beats: the trackers on the analysis window beside aubio_onset and aubio_tempo") {
	const int sr = static_cast<int>(std::lround(music().rate));
	AnalysisWindow window(music().rate);
	const int hop = window.hop();
	const auto w = static_cast<uint_t>(window.window());
	Hops hops(hop);
	Owned<aubio_onset_t, del_aubio_onset> their_onsets(
			new_aubio_onset("default", w, static_cast<uint_t>(hop), static_cast<uint_t>(sr)));
	Owned<aubio_tempo_t, del_aubio_tempo> their_tempo(
			new_aubio_tempo("default", w, static_cast<uint_t>(hop), static_cast<uint_t>(sr)));
	REQUIRE((their_onsets && their_tempo));
	aubio_tempo_set_silence(their_tempo.get(), TempoTracker::silence_db);
	aubio_onset_set_silence(their_onsets.get(), OnsetTracker::silence_db);
	Owned<fvec_t, del_fvec> out(new_fvec(1));
	OnsetTracker onsets(hop, sr);
	TempoTracker tempo(hop, sr);
	SpectralShape novelty(window.bins());
	int onset_flags = 0, onset_same = 0, descriptor_same = 0, beat_flags = 0, beat_same = 0, bpm_same = 0,
		confidence_same = 0, n = hops.count();
	for (int i = 0; i < n; ++i) {
		const fvec_t h = hops.hop(i);
		window.add(h.data, hop);
		window.next_hop();
		float hfc = 0.0f, flux = 0.0f;
		novelty.hfc_and_flux(window.magnitudes(), hfc, flux);
		const bool onset = onsets.step(hfc, h.data);
		const bool beat = tempo.step(flux, h.data);

		aubio_onset_do(their_onsets.get(), &h, out.get());
		const bool their_onset = out->data[0] > 0.0f;
		aubio_tempo_do(their_tempo.get(), &h, out.get());
		const bool their_beat = out->data[0] > 0.0f;
		onset_flags += their_onset;
		onset_same += onset == their_onset &&
					  (!onset || onsets.last_onset_sample() == aubio_onset_get_last(their_onsets.get()));
		descriptor_same += same_bits(onsets.descriptor(), aubio_onset_get_descriptor(their_onsets.get()));
		beat_flags += their_beat;
		beat_same +=
				beat == their_beat && (!beat || tempo.last_beat_sample() == aubio_tempo_get_last(their_tempo.get()));
		bpm_same += same_bits(tempo.bpm(), aubio_tempo_get_bpm(their_tempo.get()));
		// aubio's confidence exceeds 1 now and then (1.14 here); the tracker's is bounded to 0..1.
		confidence_same +=
				same_bits(tempo.confidence(), std::clamp(aubio_tempo_get_confidence(their_tempo.get()), 0.0f, 1.0f));
	}
	// Measured: 77 onsets and 90 beats in the 3445 hops, every one on the same hop and sample.
	CHECK(onset_flags > 50);
	CHECK(beat_flags > 50);
	CHECK(onset_same == n);
	CHECK(descriptor_same == n);
	CHECK(beat_same == n);
	CHECK(bpm_same == n);
	CHECK(confidence_same == n);
}

TEST_CASE("aubio_autocorr, built eight lags at a time (SConstruct's aubio_fixes), is aubio's loop to the bit") {
	// aubio 0.4.9's own loop, as published.
	auto published = [](const std::vector<float> &data, std::vector<float> &acf) {
		const auto length = static_cast<unsigned>(data.size());
		for (unsigned i = 0; i < length; i++) {
			float tmp = 0.0f;
			for (unsigned j = i; j < length; j++) {
				tmp += data[j - i] * data[j];
			}
			acf[i] = tmp / static_cast<float>(length - i);
		}
	};
	std::mt19937 random(27);
	std::uniform_real_distribution<float> value(-1.0f, 1.0f);
	// The beat tracker's length, and lengths that leave 1..7 lags past the last eight.
	for (const unsigned length : {1024u, 1u, 7u, 9u, 63u, 100u, 517u}) {
		Owned<fvec_t, del_fvec> input(new_fvec(length)), output(new_fvec(length));
		std::vector<float> data(length), theirs(length);
		for (float &x : data) {
			x = value(random);
		}
		std::copy(data.begin(), data.end(), input->data);
		aubio_autocorr(input.get(), output.get());
		published(data, theirs);
		CHECK_MESSAGE(same_bits(output->data, theirs.data(), static_cast<int>(length)), "length " << length);
	}
}
