// The tempo tracker: aubio_tempo "default" (spectral flux, peak picking at threshold 0.3, beats
// tracked on ~5.8 s of it every quarter of that) on a detection function it is given, around
// aubio's own peak picker and beat tracker, so its beats, tempo and confidence are aubio_tempo's
// to the bit on the same spectra (tests/unit/test_aubio_reference.cpp) but for one setting:
// aubio tests for silence (-90 dB) on the hop after a beat, so a click track over digital silence
// loses most beats; the feature engine gates beats on its own envelope instead and keeps only
// aubio's test at a threshold that digital silence alone (-inf dB) fails.
//
// Real time: everything is made by the constructor; nothing else allocates or locks.
#pragma once

#include <cstdint>
#include <vector>

struct _aubio_peakpicker_t;
struct _aubio_beattracking_t;

namespace cadenza::features {

class TempoTracker {
public:
	// aubio_tempo_set_silence's value that only digital silence fails.
	static constexpr float silence_db = -1000.0f;

	TempoTracker(int hop, int sample_rate);
	~TempoTracker();
	TempoTracker(const TempoTracker &) = delete;
	TempoTracker &operator=(const TempoTracker &) = delete;
	bool valid() const { return peaks_ && beats_; }

	// One hop: `flux` its detection function (aubio's "specflux"), `hop_samples` its audio (for
	// the silence test). True when the hop holds a beat.
	bool step(float flux, const float *hop_samples);

	// Where the latest beat step() reported fell, in samples; -1 before the first.
	int64_t last_beat_sample() const { return last_beat_sample_; }
	float bpm() const; // aubio_tempo_get_bpm, 0 for none
	// aubio_tempo_get_confidence, bounded to 0..1 (aubio's passes 1 at times).
	float confidence() const { return confidence_; }
	// For the frames: a beat since the last take_frame().
	bool beat_since_frame() const { return beat_since_frame_; }
	void take_frame() { beat_since_frame_ = false; }

private:
	_aubio_peakpicker_t *peaks_ = nullptr;
	_aubio_beattracking_t *beats_ = nullptr;
	int hop_;
	unsigned window_, step_; // the detection function's window and how often it is tracked, hops
	std::vector<float> frames_, candidates_;
	int block_ = 0;
	unsigned total_ = 0, last_ = 0;	   // aubio_tempo's sample counts, 32 bits as aubio's
	float value_ = 0.0f, peak_ = 0.0f; // the peak picker's input and output
	float confidence_ = 0.0f;		   // of the beat tracker's last run (none before the first)
	int64_t last_beat_sample_ = -1;
	bool beat_since_frame_ = false;
};

} // namespace cadenza::features
