// The feature engine's comparisons that cadenza-cli cannot make, on one thread, for
// training/benchmark_features.py:
//
//   build/template_release/benchmark-features aubio IN.wav
//   build/template_release/benchmark-features live IN.wav
//
// `aubio`: aubio's own objects on the audio the engine analyses: the engine's input stage to its
// analysis rate, then per hop aubio_onset "default", aubio_tempo "default" and aubio_pitch
// "yinfast" (each with its own phase vocoder, as aubio's objects work), and per 10 ms frame an
// aubio_pvoc with aubio_mfcc, aubio_specdesc "centroid" and "specflux": the analyses the engine's
// units reproduce (gdextension/core/features/).
// `live`: the engine as a live stream runs it, AudioAnalyzer::push() a buffer of 512 sample
// frames at a time (no look-ahead: each FFT alone), where the CLI's analyse_offline() transforms
// four windows at a time.
//
// Prints the audio's length and this thread's CPU seconds for it (reading the WAV included, as
// in the CLI's figure); asserts nothing.
#include "core/features/analysis_window.h"
#include "core/features/audio_analyzer.h"
#include "core/features/input_stage.h"
#include "core/features/mfcc.h"
#include "core/features/wav_source.h"

#define AUBIO_UNSTABLE 1
#include <aubio/aubio.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

using namespace cadenza::features;

namespace {

constexpr int block = 4096;
constexpr double frame_rate = 100.0;
constexpr int live_buffer = 512; // sample frames an audio callback hands over, typically

double thread_cpu_seconds() {
	timespec now{};
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
	return static_cast<double>(now.tv_sec) + static_cast<double>(now.tv_nsec) / 1e9;
}

// aubio's objects for the hops and the frames, fed analysis-rate samples in any pieces.
class AubioObjects {
public:
	AubioObjects(int hop, int frame_hop, int rate) :
			hop_(hop),
			frame_hop_(frame_hop),
			onset_(new_aubio_onset("default", 2 * hop, hop, rate)),
			tempo_(new_aubio_tempo("default", 2 * hop, hop, rate)),
			pitch_(new_aubio_pitch("yinfast", 4 * hop, hop, rate)),
			pvoc_(new_aubio_pvoc(2 * hop, frame_hop)),
			mfcc_(new_aubio_mfcc(2 * hop, Mfcc::bands, mfcc_count, rate)),
			centroid_(new_aubio_specdesc("centroid", 2 * hop)),
			flux_(new_aubio_specdesc("specflux", 2 * hop)),
			grain_(new_cvec(2 * hop)),
			out_(new_fvec(1)),
			coefficients_(new_fvec(mfcc_count)),
			hop_samples_(static_cast<size_t>(hop)),
			frame_samples_(static_cast<size_t>(frame_hop)) {
		aubio_pitch_set_unit(pitch_, "midi");
	}
	~AubioObjects() {
		del_fvec(coefficients_);
		del_fvec(out_);
		del_cvec(grain_);
		del_aubio_specdesc(flux_);
		del_aubio_specdesc(centroid_);
		del_aubio_mfcc(mfcc_);
		del_aubio_pvoc(pvoc_);
		del_aubio_pitch(pitch_);
		del_aubio_tempo(tempo_);
		del_aubio_onset(onset_);
	}
	AubioObjects(const AubioObjects &) = delete;
	AubioObjects &operator=(const AubioObjects &) = delete;
	bool valid() const { return onset_ && tempo_ && pitch_ && pvoc_ && mfcc_ && centroid_ && flux_; }

	void add(const float *x, int n) {
		for (int i = 0; i < n; ++i) {
			hop_samples_[static_cast<size_t>(hop_fill_++)] = x[i];
			frame_samples_[static_cast<size_t>(frame_fill_++)] = x[i];
			if (hop_fill_ == hop_) {
				analyse_hop();
				hop_fill_ = 0;
			}
			if (frame_fill_ == frame_hop_) {
				analyse_frame();
				frame_fill_ = 0;
			}
		}
	}
	double checksum() const { return checksum_; } // so that nothing is optimised away

private:
	void analyse_hop() {
		fvec_t samples{static_cast<uint_t>(hop_), hop_samples_.data()};
		aubio_onset_do(onset_, &samples, out_);
		checksum_ += out_->data[0];
		aubio_tempo_do(tempo_, &samples, out_);
		checksum_ += out_->data[0];
		aubio_pitch_do(pitch_, &samples, out_);
		checksum_ += out_->data[0];
	}
	void analyse_frame() {
		fvec_t samples{static_cast<uint_t>(frame_hop_), frame_samples_.data()};
		aubio_pvoc_do(pvoc_, &samples, grain_);
		aubio_mfcc_do(mfcc_, grain_, coefficients_);
		checksum_ += coefficients_->data[0];
		aubio_specdesc_do(centroid_, grain_, out_);
		checksum_ += out_->data[0];
		aubio_specdesc_do(flux_, grain_, out_);
		checksum_ += out_->data[0];
	}

	int hop_, frame_hop_, hop_fill_ = 0, frame_fill_ = 0;
	aubio_onset_t *onset_;
	aubio_tempo_t *tempo_;
	aubio_pitch_t *pitch_;
	aubio_pvoc_t *pvoc_;
	aubio_mfcc_t *mfcc_;
	aubio_specdesc_t *centroid_, *flux_;
	cvec_t *grain_;
	fvec_t *out_, *coefficients_;
	std::vector<float> hop_samples_, frame_samples_;
	double checksum_ = 0.0;
};

} // namespace

// aubio's objects on the whole file; returns its checksum.
double run_aubio(WavSource &wav) {
	InputStage input(wav.sample_rate(), block);
	const AnalysisWindow window(input.rate()); // for the engine's hop at this rate
	const int rate = static_cast<int>(std::lround(input.rate()));
	AubioObjects aubio(window.hop(), static_cast<int>(std::lround(input.rate() / frame_rate)), rate);
	if (!aubio.valid()) {
		std::fprintf(stderr, "benchmark-features: aubio could not make its objects for %d Hz\n", rate);
		std::exit(1);
	}
	std::vector<float> samples(block);
	for (int64_t got; (got = wav.read(samples.data(), block)) > 0;) {
		aubio.add(samples.data(), input.process(samples.data(), got, 1, samples.data()));
	}
	return aubio.checksum();
}

// The engine's push() on the whole file, a live buffer at a time; returns a checksum of its frames.
double run_live(WavSource &wav) {
	std::string error;
	auto analyzer =
			AudioAnalyzer::create({wav.sample_rate(), static_cast<int64_t>(frame_rate), DeltaMode::Causal}, &error);
	if (!analyzer) {
		std::fprintf(stderr, "benchmark-features: %s\n", error.c_str());
		std::exit(1);
	}
	std::vector<float> samples(live_buffer);
	double checksum = 0.0;
	for (int64_t got; (got = wav.read(samples.data(), live_buffer)) > 0;) {
		analyzer->push(samples.data(), got, 1, [&](const Frame &frame) { checksum += frame[Channel::Rms]; });
	}
	return checksum;
}

int main(int argc, char **argv) {
	const bool aubio = argc == 3 && std::strcmp(argv[1], "aubio") == 0;
	if (argc != 3 || (!aubio && std::strcmp(argv[1], "live") != 0)) {
		std::fprintf(stderr, "usage: benchmark-features aubio|live IN.wav\n");
		return 2;
	}
	const double start = thread_cpu_seconds();
	auto wav = WavSource::open(argv[2]);
	if (!wav) {
		std::fprintf(stderr, "benchmark-features: cannot read '%s' as a WAV file\n", argv[2]);
		return 1;
	}
	const int64_t frames = wav->declared_frames();
	const double checksum = aubio ? run_aubio(*wav) : run_live(*wav);
	const double cpu = thread_cpu_seconds() - start;
	std::printf("audio_seconds %.3f\ncpu_seconds %.3f\nchecksum %g\n",
			static_cast<double>(frames) / static_cast<double>(wav->sample_rate()), cpu, checksum);
	return 0;
}
