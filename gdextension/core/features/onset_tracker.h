// The onset tracker: aubio_onset "default" (high-frequency content of log(1 + magnitude), peak
// picking at threshold 0.058, 50 ms between onsets, silence at silence_db (below aubio's -70 dB), onset times moved
// back by 4.3 hops) on a magnitude spectrum it is given, around aubio's own peak picker, so its onsets are
// aubio_onset's to the bit on the same spectra (tests/unit/test_aubio_reference.cpp); and what
// the frames report of them: each onset's strength scaled to 0..1 by a slowly forgetting peak,
// the flags and strengths since the last frame, and the onsets of the last seconds.
//
// Real time: everything is made by the constructor; nothing else allocates or locks.
#pragma once

#include <cstdint>

struct _aubio_peakpicker_t;

namespace cadenza::features {

class OnsetTracker {
public:
	OnsetTracker(int hop, int sample_rate);
	~OnsetTracker();
	OnsetTracker(const OnsetTracker &) = delete;
	OnsetTracker &operator=(const OnsetTracker &) = delete;
	bool valid() const { return peaks_ != nullptr; }

	// Hops quieter than this hold no onset. aubio_onset's default is -70 dB; the soft notes of a
	// quiet input (a render at -50 dBFS turned down 25 dB, a microphone at modest gain) fall under
	// it, and the motion must not depend on the level. Noise above it is left to the peak picker.
	static constexpr float silence_db = -90.0f;

	// One hop: `hfc` its detection function (aubio's "hfc" of the log magnitudes), `hop_samples`
	// its audio (for the silence test). True when an onset is flagged.
	bool step(float hfc, const float *hop_samples);

	// aubio_onset_get_last: where the latest onset begins, in samples; -1 before the first.
	int64_t last_onset_sample() const { return last_onset_sample_; }
	// How many samples after an onset begins its flag comes: aubio_onset_get_delay.
	double delay_samples() const { return delay_; }
	// The detection function's value of the last hop, aubio_onset_get_descriptor.
	float descriptor() const { return value_; }

	// For the frames: an onset since the last take_frame(); the strongest novelty since then,
	// 0..1; how many onsets began in the `window` samples up to `now`.
	bool onset_since_frame() const { return onset_since_frame_; }
	float strength_since_frame() const;
	int onsets_within(int64_t now, int64_t window) const;
	// A beat's accent: the strength of the onset it falls on, if one is within 70 ms of
	// `beat_sample`, else of the novelty since the last frame.
	float accent_at(int64_t beat_sample, double sample_rate) const;
	void take_frame();

private:
	_aubio_peakpicker_t *peaks_ = nullptr;
	int hop_;
	// aubio_onset's state; aubio counts samples in 32 bits: a stream longer than 2^32 samples
	// (27 h at 44.1 kHz) wraps onset times and note density.
	unsigned minioi_, delay_, total_ = 0, last_ = 0;
	float value_ = 0.0f, peak_ = 0.0f; // the peak picker's input and output

	float strength_peak_ = 1e-6f; // running maximum, to scale strengths to 0..1
	// The novelty of the last hops: the peak picker flags an onset a few hops after its peak, so
	// its strength is looked up here rather than read off the hop that flags it.
	static constexpr int novelty_history = 16;
	float novelty_[novelty_history] = {};
	int novelty_next_ = 0;
	float last_onset_strength_ = 0.0f; // of the latest onset, 0..1
	int64_t last_onset_sample_ = -1;
	bool onset_since_frame_ = false;
	float strength_since_frame_ = 0.0f;
	// Onset times of the last seconds, for note density (fixed capacity, oldest overwritten; -1
	// is empty).
	static constexpr int onset_history = 128;
	int64_t onset_samples_[onset_history];
	int onset_next_ = 0;
};

} // namespace cadenza::features
