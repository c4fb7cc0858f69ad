// The pitch tracker: aubio's "yinfast" (aubio_pitch "yinfast", MIDI output, tolerance 0.15, silence
// at silence_db) over the last four hops, with two FFTs a hop where aubio's takes three. YIN's
// difference function needs r(tau), the correlation of the window's first half with the whole
// window: the spectrum of the window is that of its first half plus (-1)^k times that of its
// second half, each zero-padded, and the second half's is the first half's two hops later, so one
// FFT of the newest half a hop is enough. The rest (cumulative mean normalisation, first dip under
// the tolerance or global minimum, parabolic interpolation, silence, confidence) is aubio's.
//
// The FFTs round differently from aubio's, so the pitch and confidence are aubio's to float
// rounding, not to the bit: on the demo's Träumerei 43 % of the hops are identical and the rest
// within 1.6e-5 semitones and 3e-7 of confidence (tests/unit/test_aubio_reference.cpp).
//
// Four hops (46 ms at 44.1 kHz) hold two periods of anything above 43 Hz: cello and left hand.
// yinfast rather than yinfft, which in aubio 0.4.9 reports no confidence.
//
// Real time: everything is made by the constructor; push() neither allocates nor locks.
#pragma once

#include "core/features/real_fft.h"

#include <cstdint>
#include <vector>

namespace cadenza::features {

class PitchYinFast {
public:
	struct Pitch {
		float midi = 0.0f; // MIDI note number, 0 for none (silence, or no period found)
		float confidence = 0.0f;
	};

	// Hops quieter than this have no pitch: aubio's default is -50 dB, which a quiet input's melody
	// (a -50 dBFS render turned down 25 dB) falls under.
	static constexpr float silence_db = -80.0f;

	PitchYinFast(int hop, int sample_rate);
	// False when aubio could not make its FFT.
	bool valid() const { return fft_.valid(); }
	int hop() const { return hop_; }

	// Takes the newest hop (hop() samples).
	Pitch push(const float *hop_samples);
	// Takes `count` consecutive hops (count * hop() samples) into `out`, as `count` calls of push()
	// would, to the bit; eight at a time through RealFft's batches (for the offline analysis).
	void push_hops(const float *hops, int count, Pitch *out);

	static constexpr int max_group = lanes::batch_width; // hops that share one batch of transforms
	// Fewer hops than this are tracked one by one: a batch costs about two single transforms.
	static constexpr int min_batched = 3;

private:
	// The pitch of the window `x` (size_ samples, the newest hop last), hop number `hop`; of the
	// `count` (up to max_group) windows from `x` (hops hops_..) into `out`, transformed in one batch.
	Pitch track_one(const float *x, int64_t hop);
	void track_batch(const float *x, int count, Pitch *out);
	// The kept spectrum of the newest half of window `hop` (the newest hop's number; RealFft's layout).
	float *spectrum_of(int64_t hop) { return spectra_[(hop + spectra_kept) % spectra_kept].data(); }
	// r(tau) of window `hop` into `out` (RealFft's layout), before its inverse FFT.
	void correlate(int64_t hop, float *out);
	// The same for the max_group windows from hop `first` on, in fft_.batch() in place.
	void correlate_batch(int64_t first);
	// YIN's difference function of the window `x` (size_ samples, the newest hop last) from its
	// r(tau) `correlation`, into lane 0 of yin_ and running_; difference_batch() of a batch's first
	// `count` windows into their lanes.
	void difference(const float *x, const float *correlation);
	void difference_batch(const float *x, int count);
	// The pitch of a window from its difference function in `lane` and its newest hop's energy.
	Pitch pitch_of(int lane);
	float dip(float *yin, const float *running);
	int normalise(float *yin, const float *running, int from, int to) const;
	int last_minimum(const float *yin) const;
	float hop_energy(const float *hop) const;
	bool silent(float energy) const;

	int hop_, size_, half_, rate_;
	RealFft fft_;
	// The last three hops, then the hops taken in (up to max_group): each window contiguous.
	std::vector<float> history_;
	// The spectra of the last newest halves, by hop number: the one two hops before a window's is
	// its first half's.
	static constexpr int spectra_kept = 16; // >= max_group + 2, a power of two
	std::vector<float> spectra_[spectra_kept];
	int64_t hops_ = 0; // hops taken so far
	// For each of max_group lanes, half_ values: running sums of the difference function, and the
	// function itself, then its normalisation.
	std::vector<float> running_, yin_;
	std::vector<lanes::Batch> yin_batch_, running_batch_; // the same for a batch, interleaved
	std::vector<lanes::Batch> spectra_batch_;			  // the kept spectra a batch reads, interleaved
	std::vector<lanes::Batch> windows_batch_;			  // a batch's windows, interleaved
	float hop_energy_[max_group] = {};					  // of each lane's newest hop
	int peak_ = 0;
};

} // namespace cadenza::features
