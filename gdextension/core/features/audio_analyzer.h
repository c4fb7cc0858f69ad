// The feature engine: PCM in, feature frames (feature_schema.h) out, on the frame clock of
// frame_clock.h. The Godot node (a stream analysed ahead of its playback, a bus or capture live),
// its bake and cadenza-cli (the training data) all use it, so a model never sees features
// computed another way. It assembles one unit per algorithm, each owning its state:
//   input_stage.h      downmix, sanitising, the rate halvings to the analysis rate
//   analysis_window.h  the hop in progress and the window's magnitude spectrum
//   pitch_yinfast.h    pitch (aubio's yinfast), from each hop's samples
//   onset_tracker.h    onsets (aubio_onset), from each hop's spectrum (spectral_shape.h's hfc)
//   tempo_tracker.h    beats and tempo (aubio_tempo), from each hop's spectral flux
//   mfcc.h, spectral_shape.h  each frame's MFCC, centroid and flux
// and turns their results into frames (compute_frame()); analyse_offline() runs the same units on
// two threads (offline_pipeline.cpp).
//
// Real time: every buffer and aubio object is made by create(); push() and flush() never allocate,
// lock or do I/O. Chunking does not matter: the same audio pushed whole or in any pieces gives the
// same frames, bit for bit.
//
// Analysis rate: audio from 40 kHz up is low-passed and halved (halfband.h) until its rate is below
// 40 kHz (44.1 kHz is analysed at 22.05, 48, 96 and 192 kHz at 24 kHz; analysis_rate()), which
// keeps 0..8.4 kHz, all the MFCC use, and makes every FFT half as long or less. Hop and window
// lengths in time do not depend on the rate.
//
// Timing: frame k uses the audio before time k / frame_rate. Its short-time windows end there, so
// they describe the sound about half a window earlier (window_seconds() / 2), plus the halving
// filters' delay where the rate is halved (decimation_delay_seconds(): 0.5 ms at 44.1/48 kHz, at
// most 0.84 ms); pitch, onsets and beats come from the last complete hop, up to one hop (11.6 ms)
// older. With centred MFCC deltas a frame also waits for the two frames after it
// (lookahead_frames()). Beat flags come on time (aubio predicts them); onset flags come 40-50 ms
// after the onset (aubio's peak picking).
#pragma once

#include "core/features/analysis_window.h"
#include "core/features/beat_clock.h"
#include "core/features/feature_schema.h"
#include "core/features/frame_clock.h"
#include "core/features/input_stage.h"
#include "core/features/mfcc.h"
#include "core/features/onset_tracker.h"
#include "core/features/pitch_yinfast.h"
#include "core/features/spectral_shape.h"
#include "core/features/tempo_tracker.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace cadenza::features {

enum class DeltaMode {
	Causal,	 // slope over the last five frames: no look-ahead, describes two frames ago
	Centred, // the thesis's centred slope over frames k-2..k+2: two frames of look-ahead
};

struct AudioAnalyzerSettings {
	int64_t sample_rate = 44100; // 8 kHz to 192 kHz
	int64_t frame_rate = 100;	 // frames per second, 1 to 1000
	DeltaMode delta = DeltaMode::Causal;
};

class AudioAnalyzer {
public:
	// Null, with a message in `error`, for settings out of range.
	static std::unique_ptr<AudioAnalyzer> create(const AudioAnalyzerSettings &settings, std::string *error);
	AudioAnalyzer(const AudioAnalyzer &) = delete;
	AudioAnalyzer &operator=(const AudioAnalyzer &) = delete;

	// Feeds `count` sample frames of interleaved PCM with `channels` channels (downmixed to mono;
	// NaN and infinite samples count as silence, see sanitized_samples(), and samples beyond 16
	// times full scale as 16), calling
	// on_frame(const Frame &) for each frame they complete.
	template <typename OnFrame> void push(const float *interleaved, int64_t count, int channels, OnFrame &&on_frame) {
		while (count > 0 || frame_due()) {
			const int64_t used = consume(interleaved, count, channels);
			interleaved += used * channels;
			count -= used;
			while (const Frame *frame = pop_frame()) {
				on_frame(*frame);
			}
		}
	}

	// Emits the frames still held for look-ahead at the end of a stream, with the last frame's
	// values standing in for the frames after it. Audio pushed afterwards goes on as a new stretch.
	template <typename OnFrame> void flush(OnFrame &&on_frame) {
		flushing_ = true;
		while (const Frame *frame = pop_frame()) {
			on_frame(*frame);
		}
		flushing_ = false;
	}

	// Supplies up to `capacity` (offline_block) sample frames of interleaved PCM into
	// `interleaved`; returns how many, 0 at the end of the stream.
	using Reader = std::function<int64_t(float *interleaved, int64_t capacity)>;
	static constexpr int offline_block = 4096;

	// Offline: the frames of the rest of the stream that `read` supplies, then flush()'s, split
	// over two threads. A second thread calls `read`, runs the input stage and tracks the pitch;
	// the calling thread does the rest and calls on_frame. The frames are those of push() and
	// flush(), bit for bit. Starts a thread and allocates: not for the audio thread.
	void analyse_offline(int channels, const Reader &read, const std::function<void(const Frame &)> &on_frame);

	const AudioAnalyzerSettings &settings() const { return settings_; }
	ChannelSet provided_channels() const;
	int lookahead_frames() const { return settings_.delta == DeltaMode::Centred ? 2 : 0; }
	double window_seconds() const { return window_.window() / input_.rate(); }
	// The analysis hop, in samples at analysis_rate(); the window is two hops.
	int hop_samples() const { return window_.hop(); }
	// How often the input's rate is halved (halfband.h) to the analysis rate.
	int halvings() const { return input_.halvings(); }
	// The rate the audio is analysed at: the input's, halved (by halfband.h) until below 40 kHz.
	double analysis_rate() const { return input_.rate(); }
	// How much later than the input the analysed audio is, from the halving filters.
	double decimation_delay_seconds() const {
		return input_.delay_samples() / static_cast<double>(settings_.sample_rate);
	}
	// How long after an onset sounds its Onset flag comes: aubio's peak-picking delay (4.3 hops,
	// 50 ms; the flag shows on the frame after, up to a frame more). OnsetRealigner puts flags back.
	double onset_delay_seconds() const { return onsets_.delay_samples() / input_.rate(); }
	// Samples that were NaN or infinite and were replaced by silence.
	int64_t sanitized_samples() const { return input_.sanitized_samples(); }

private:
	explicit AudioAnalyzer(const AudioAnalyzerSettings &settings);
	bool valid() const;
	// Where frame k's audio ends, counted in input samples.
	int64_t frame_end(int64_t frame) const { return clock_.end_sample(frame); }
	bool frame_due() const { return frame_end(next_frame_) <= samples_; }
	// Takes samples up to the next hop or frame boundary; returns how many sample frames it used.
	int64_t consume(const float *interleaved, int64_t count, int channels);
	const Frame *pop_frame();
	// What a hop's analysis takes of the window's spectrum, and what a frame's does: made from
	// magnitudes() as the audio comes (live), or for a block's hops and frames a batch at a time
	// (offline), the same to the bit.
	struct HopSpectrum {
		float hfc = 0.0f, flux = 0.0f;
	};
	struct FrameSpectrum {
		float cepstrum[mfcc_count] = {};
		float centroid_bin = 0.0f, flux = 0.0f;
		double energy = 0.0;
	};
	HopSpectrum hop_spectrum();
	FrameSpectrum frame_spectrum();
	// Offline: the analysis-rate positions where the hops and the frames completed while the next
	// `count` samples are added end, the input then reaching `input_end` sample frames, rising.
	void spectra_due(
			int count, int64_t input_end, std::vector<int64_t> &hop_ends, std::vector<int64_t> &frame_ends) const;
	// Offline, after the window's look_ahead(): the spectra of the `n` hops or frames whose windows
	// end at `ends`, in order.
	void hop_spectra_ahead(const int64_t *ends, int n, HopSpectrum *out);
	void frame_spectra_ahead(const int64_t *ends, int n, FrameSpectrum *out);
	// The hop just completed, with its pitch as the pitch tracker found it.
	void analyse_hop(PitchYinFast::Pitch pitch, const HopSpectrum &spectrum);
	void compute_frame(const FrameSpectrum &spectrum);
	void finish_frame(Frame &frame);

	AudioAnalyzerSettings settings_;
	FrameClock clock_;

	// The units, in the order the audio goes through them.
	InputStage input_;
	AnalysisWindow window_;
	PitchYinFast pitch_tracker_;
	SpectralShape hop_shape_; // the hops', for onsets and tempo
	OnsetTracker onsets_;
	TempoTracker tempo_;
	Mfcc mfcc_;
	SpectralShape frame_shape_;
	std::vector<float> block_; // the input in progress at the analysis rate

	int64_t samples_ = 0;	 // mono samples consumed at the input sample rate
	int64_t next_frame_ = 0; // index of the next frame to compute

	// What the frames make of the hops since the previous frame.
	BeatClock beat_clock_; // the grid the frames' beats are reported on
	float beat_accent_ = 0.0f;
	float pitch_ = 0.0f, pitch_confidence_ = 0.0f;
	float held_pitch_ = 0.0f; // last voiced pitch, what Pitch shows while unvoiced
	float envelope_ = 0.0f;

	// Frames computed but not emitted: the look-ahead of centred deltas, newest last.
	static constexpr int pending_capacity = 5;
	Frame history_[pending_capacity]; // the last five computed frames, ring
	int64_t computed_ = 0;			  // frames computed so far
	int64_t emitted_ = 0;			  // frames handed out so far
	bool flushing_ = false;			  // emit held frames without waiting for their look-ahead
	Frame out_;
};

} // namespace cadenza::features
