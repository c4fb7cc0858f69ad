// Streaming music analysis with aubio: PCM in, feature frames (feature_schema.h) out, on the frame
// clock of frame_clock.h. It is the one feature engine: the training data tools (cadenza-cli) use
// it, and so will the Godot node's live audio path, so a model never sees features computed
// another way.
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

#include "core/features/beat_clock.h"
#include "core/features/feature_schema.h"
#include "core/features/frame_clock.h"

#include <functional>
#include <memory>
#include <string>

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
	~AudioAnalyzer();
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

	// Continues the stream at another sample rate (an output device changed, say): the frames held
	// for look-ahead are emitted as by flush(), the partial frame in progress is dropped, and frame
	// indices and times go on from where they were. Allocates: not for the audio thread. False,
	// with a message, for a rate out of range; the analyser then goes on at the old rate.
	template <typename OnFrame> bool change_sample_rate(int64_t sample_rate, OnFrame &&on_frame, std::string *error) {
		if (!prepare_sample_rate(sample_rate, error)) {
			return false;
		}
		flush(on_frame);
		switch_sample_rate();
		return true;
	}

	// Supplies up to `capacity` (offline_block) sample frames of interleaved PCM into
	// `interleaved`; returns how many, 0 at the end of the stream.
	using Reader = std::function<int64_t(float *interleaved, int64_t capacity)>;
	static constexpr int offline_block = 4096;

	// Offline: the frames of the rest of the stream that `read` supplies, then flush()'s, split
	// over two threads. A second thread calls `read`, downmixes, halves the rate and tracks the
	// pitch; the calling thread does the rest and calls on_frame. The frames are those of push()
	// and flush(), bit for bit. Starts a thread and allocates: not for the audio thread.
	void analyse_offline(int channels, const Reader &read, const std::function<void(const Frame &)> &on_frame);

	const AudioAnalyzerSettings &settings() const { return settings_; }
	ChannelSet provided_channels() const;
	int lookahead_frames() const { return settings_.delta == DeltaMode::Centred ? 2 : 0; }
	double window_seconds() const;
	// The rate the audio is analysed at: the input's, halved (by halfband.h) until below 40 kHz.
	double analysis_rate() const;
	// How much later than the input the analysed audio is, from the halving filters.
	double decimation_delay_seconds() const;
	// How long after an onset sounds its Onset flag comes: aubio's peak-picking delay (4.3 hops,
	// 50 ms; the flag shows on the frame after, up to a frame more). OnsetRealigner puts flags back.
	double onset_delay_seconds() const;
	// Samples that were NaN or infinite and were replaced by silence.
	int64_t sanitized_samples() const { return sanitized_samples_; }

private:
	struct Aubio;

	AudioAnalyzer(const AudioAnalyzerSettings &settings, std::unique_ptr<Aubio> aubio);
	static std::unique_ptr<Aubio> make_aubio(int64_t sample_rate, std::string *error);
	bool prepare_sample_rate(int64_t sample_rate, std::string *error);
	void switch_sample_rate();
	// Where frame k's audio ends, counted in samples of the current sample rate.
	int64_t frame_end(int64_t frame) const { return clock_.end_sample(frame - origin_frame_); }
	bool frame_due() const { return frame_end(next_frame_) <= samples_; }
	// Takes samples up to the next hop or frame boundary; returns how many sample frames it used.
	int64_t consume(const float *interleaved, int64_t count, int channels);
	// Downmixes `count` (<= the input block) sample frames and halves their rate into `out`;
	// returns how many samples at the analysis rate it wrote.
	int to_analysis_rate(const float *interleaved, int64_t count, int channels, float *out);
	const Frame *pop_frame();
	// The hop just completed, with its pitch as the pitch tracker found it.
	void analyse_hop(float midi, float confidence);
	// The onset and tempo trackers' steps, on the hop's detection functions.
	void onset_hop(Aubio &a, float hfc);
	void tempo_hop(Aubio &a, float flux);
	void compute_frame();
	void finish_frame(Frame &frame);

	AudioAnalyzerSettings settings_;
	FrameClock clock_;
	std::unique_ptr<Aubio> aubio_;
	std::unique_ptr<Aubio> prepared_; // for change_sample_rate(), between its two steps
	int64_t prepared_rate_ = 0;

	int64_t samples_ = 0;	   // mono samples consumed at the current (input) sample rate
	int64_t origin_frame_ = 0; // the frame the current sample rate's clock counts from
	int64_t next_frame_ = 0;   // index of the next frame to compute
	int64_t sanitized_samples_ = 0;
	int hop_fill_ = 0; // analysis-rate samples in the current hop buffer

	// Results of the hop-rate analysers since the previous frame.
	int64_t last_beat_sample_ = -1;
	BeatClock beat_clock_; // the grid the frames' beats are reported on
	bool beat_since_frame_ = false;
	bool onset_since_frame_ = false;
	float onset_strength_since_frame_ = 0.0f;
	float onset_strength_peak_ = 1e-6f; // running maximum, to scale beat accents to 0..1
	float beat_accent_ = 0.0f;
	// The novelty of the last hops: the peak picker flags an onset a few hops after its peak, so
	// its strength is looked up here rather than read off the hop that flags it.
	static constexpr int novelty_history = 16;
	float novelty_[novelty_history] = {};
	int novelty_next_ = 0;
	float last_onset_strength_ = 0.0f; // of the latest onset, 0..1
	int64_t last_onset_sample_ = -1;
	float pitch_ = 0.0f, pitch_confidence_ = 0.0f;
	float held_pitch_ = 0.0f; // last voiced pitch, what Pitch shows while unvoiced
	float envelope_ = 0.0f;

	// Onset times of the last seconds, for note density (fixed capacity, oldest overwritten; -1
	// is empty). aubio counts samples in 32 bits: a stream longer than 2^32 samples (27 h at
	// 44.1 kHz) wraps beat phase and note density.
	static constexpr int onset_history = 128;
	int64_t onset_samples_[onset_history];
	int onset_next_ = 0;

	// Frames computed but not emitted: the look-ahead of centred deltas, newest last.
	static constexpr int pending_capacity = 5;
	Frame history_[pending_capacity]; // the last five computed frames, ring
	int64_t computed_ = 0;			  // frames computed so far
	int64_t emitted_ = 0;			  // frames handed out so far
	bool flushing_ = false;			  // emit held frames without waiting for their look-ahead
	Frame out_;
};

} // namespace cadenza::features
