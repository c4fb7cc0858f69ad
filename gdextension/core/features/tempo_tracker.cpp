#include "core/features/tempo_tracker.h"

#include "core/features/aubio_values.h"

#define AUBIO_UNSTABLE 1 // for the peak picker and beat tracker aubio_tempo is made of
#include <aubio/aubio.h>

#include <algorithm>
#include <bit>

namespace cadenza::features {

TempoTracker::TempoTracker(int hop, int sample_rate) :
		peaks_(new_aubio_peakpicker()),
		hop_(hop),
		window_(std::max<unsigned>(4, std::bit_ceil(static_cast<unsigned>(
											  5.8 * static_cast<unsigned>(sample_rate) / static_cast<unsigned>(hop))))),
		step_(window_ / 4),
		frames_(window_, 0.0f),
		candidates_(step_, 0.0f) {
	if (peaks_) {
		aubio_peakpicker_set_threshold(peaks_, 0.3f);
	}
	beats_ = new_aubio_beattracking(window_, static_cast<uint_t>(hop), static_cast<uint_t>(sample_rate));
}

TempoTracker::~TempoTracker() {
	if (beats_) {
		del_aubio_beattracking(beats_);
	}
	if (peaks_) {
		del_aubio_peakpicker(peaks_);
	}
}

// aubio_tempo_do after its phase vocoder: the peak-picked detection function fills a window that
// the beat tracker reads every quarter window; a beat is due when the hop reaches a predicted one.
bool TempoTracker::step(float flux, const float *hop_samples) {
	const auto hop = static_cast<unsigned>(hop_);
	value_ = flux;
	smpl_t *frames = frames_.data();
	if (block_ == static_cast<int>(step_) - 1) {
		const fvec_t window{window_, frames};
		fvec_t candidates{step_, candidates_.data()};
		aubio_beattracking_do(beats_, &window, &candidates);
		// aubio_beattracking_get_confidence sums the tracker's autocorrelation each time it is asked
		// (every frame), but only aubio_beattracking_do changes it.
		confidence_ = std::clamp(finite_or(aubio_beattracking_get_confidence(beats_), 0.0f), 0.0f, 1.0f);
		std::copy(frames + step_, frames + window_, frames);
		std::fill(frames + window_ - step_, frames + window_, 0.0f);
		block_ = -1;
	}
	++block_;
	fvec_t value{1, &value_};
	fvec_t peak{1, &peak_};
	aubio_peakpicker_do(peaks_, &value, &peak);
	frames[window_ - step_ + static_cast<unsigned>(block_)] = aubio_peakpicker_get_thresholded_input(peaks_)->data[0];
	smpl_t beat = 0.0f;
	const smpl_t *candidates = candidates_.data();
	for (unsigned i = 1; i < candidates[0]; ++i) {
		if (block_ == static_cast<int>(std::floor(candidates[i]))) {
			beat = candidates[i] - std::floor(candidates[i]);
			const fvec_t samples{hop, const_cast<smpl_t *>(hop_samples)};
			if (aubio_silence_detection(&samples, silence_db)) {
				beat = 0.0f;
			}
			last_ = total_ + aubio_round(beat * hop);
		}
	}
	total_ += hop;
	if (beat == 0.0f) {
		return false;
	}
	last_beat_sample_ = static_cast<int64_t>(last_);
	beat_since_frame_ = true;
	return true;
}

float TempoTracker::bpm() const {
	return std::max(0.0f, finite_or(aubio_beattracking_get_bpm(beats_), 0.0f));
}

} // namespace cadenza::features
