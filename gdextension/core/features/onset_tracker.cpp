#include "core/features/onset_tracker.h"

#include "core/features/aubio_values.h"

#define AUBIO_UNSTABLE 1 // for the peak picker aubio_onset is made of
#include <aubio/aubio.h>

#include <algorithm>
#include <iterator>

namespace cadenza::features {

namespace {

constexpr float strength_peak_decay = 0.9995f; // per hop: the strength scale forgets in ~20 s

} // namespace

OnsetTracker::OnsetTracker(int hop, int sample_rate) :
		peaks_(new_aubio_peakpicker()),
		hop_(hop),
		minioi_(aubio_round(0.05f * static_cast<smpl_t>(sample_rate))),
		delay_(static_cast<unsigned>(4.3 * hop)) {
	if (peaks_) {
		aubio_peakpicker_set_threshold(peaks_, 0.058f);
	}
	std::fill(std::begin(onset_samples_), std::end(onset_samples_), -1);
}

OnsetTracker::~OnsetTracker() {
	if (peaks_) {
		del_aubio_peakpicker(peaks_);
	}
}

// aubio_onset_do after its phase vocoder: a peak of the detection function is an onset unless the
// hop is silent or it comes within minioi of the last one; onset times are moved back by the delay.
bool OnsetTracker::step(float hfc, const float *hop_samples) {
	const auto hop = static_cast<unsigned>(hop_);
	const fvec_t samples{hop, const_cast<smpl_t *>(hop_samples)};
	value_ = hfc;
	fvec_t value{1, &value_};
	fvec_t peak{1, &peak_};
	aubio_peakpicker_do(peaks_, &value, &peak);
	bool onset = false;
	if (peak_ > 0.0f) {
		const unsigned at = total_ + aubio_round(peak_ * hop);
		if (!aubio_silence_detection(&samples, silence_db) && last_ + minioi_ < at && !(last_ > 0 && delay_ > at)) {
			last_ = std::max(delay_, at);
			onset = true;
		}
	} else if (total_ <= delay_ && !aubio_silence_detection(&samples, silence_db) &&
			   (total_ == 0 || last_ + minioi_ < total_)) {
		// Sound in the first hops, before an onset could be picked, is an onset where it begins.
		onset = true;
		last_ = total_ + delay_;
	}
	total_ += hop;

	const float strength = std::max(0.0f, finite_or(value_, 0.0f));
	strength_peak_ = std::max(strength, strength_peak_ * strength_peak_decay);
	novelty_[novelty_next_] = strength;
	novelty_next_ = (novelty_next_ + 1) % novelty_history;
	strength_since_frame_ = std::max(strength_since_frame_, strength);
	if (onset) {
		onset_since_frame_ = true;
		last_onset_sample_ = static_cast<int64_t>(last_ - delay_);
		onset_samples_[onset_next_] = last_onset_sample_;
		onset_next_ = (onset_next_ + 1) % onset_history;
		// The onset's strength: the novelty's peak over the hops since it began.
		const int hops = std::clamp(static_cast<int>(delay_ / hop) + 2, 1, novelty_history);
		float novelty_peak = 0.0f;
		for (int i = 1; i <= hops; ++i) {
			novelty_peak = std::max(novelty_peak, novelty_[(novelty_next_ - i + novelty_history) % novelty_history]);
		}
		last_onset_strength_ = std::clamp(novelty_peak / strength_peak_, 0.0f, 1.0f);
		strength_since_frame_ = std::max(strength_since_frame_, novelty_peak);
	}
	return onset;
}

float OnsetTracker::strength_since_frame() const {
	return std::clamp(strength_since_frame_ / strength_peak_, 0.0f, 1.0f);
}

int OnsetTracker::onsets_within(int64_t now, int64_t window) const {
	int recent = 0;
	for (const int64_t onset : onset_samples_) {
		recent += onset >= 0 && onset > now - window && onset <= now;
	}
	return recent;
}

float OnsetTracker::accent_at(int64_t beat_sample, double sample_rate) const {
	const bool on_onset = last_onset_sample_ >= 0 &&
						  std::abs(static_cast<double>(beat_sample - last_onset_sample_)) <= 0.07 * sample_rate;
	return std::clamp(on_onset ? last_onset_strength_ : strength_since_frame_ / strength_peak_, 0.0f, 1.0f);
}

void OnsetTracker::take_frame() {
	onset_since_frame_ = false;
	strength_since_frame_ = 0.0f;
}

} // namespace cadenza::features
