#include "core/midi/ioi_beat_tracker.h"

#include <algorithm>
#include <cmath>

namespace cadenza::midi {

namespace {

// A tempo estimate this much (relative) off the one before is a new reading of the tempo, not a drift.
constexpr double tempo_jump = 0.12;
// The beats stop after this many periods without an onset, and never sooner than `shortest_silence_seconds`.
constexpr double silence_periods = 4.0, shortest_silence_seconds = 2.0;

} // namespace

double OnsetWindow::add(double time, float strength, double window_seconds) {
	if (count_ > 0) {
		time = std::max(time, latest_); // out-of-order times are taken as "now"
	}
	if (count_ == max_tempo_onsets) {
		forget(1);
	}
	times_[count_] = time;
	strengths_[count_++] = std::clamp(strength, 0.0f, 1.0f);
	size_t stale = 0;
	while (stale < count_ && times_[stale] < time - window_seconds) {
		++stale;
	}
	forget(stale);
	latest_ = time;
	return time;
}

void OnsetWindow::chord_tone(float strength) {
	if (count_ > 0) {
		strengths_[count_ - 1] = std::max(strengths_[count_ - 1], std::clamp(strength, 0.0f, 1.0f));
	}
}

void OnsetWindow::forget(size_t oldest) {
	const auto from = static_cast<ptrdiff_t>(oldest), to = static_cast<ptrdiff_t>(count_);
	std::copy(times_.begin() + from, times_.begin() + to, times_.begin());
	std::copy(strengths_.begin() + from, strengths_.begin() + to, strengths_.begin());
	count_ -= oldest;
}

void IoiBeatTracker::update_tempo() {
	const TempoEstimate estimate = estimate_tempo(onsets_.times(), config_);
	if (estimate.bpm > 0.0) {
		estimate_ = estimate;
	} else {
		estimate_.confidence = 0.0;
	}
}

void IoiBeatTracker::add_onset(double time, float strength) {
	time = onsets_.add(time, strength, config_.window_seconds);
	const double previous_bpm = estimate_.bpm;
	update_tempo();
	if (estimate_.bpm <= 0.0) {
		return;
	}
	// A new reading of the tempo (a run's first notes grouped in threes, then in fours), not a
	// drift: its grid starts again from the onset that fits it best.
	const bool new_reading = grid_.beating() && std::fabs(estimate_.bpm / previous_bpm - 1.0) > tempo_jump;
	if (new_reading) {
		grid_.stop();
	}
	if (grid_.beating()) {
		grid_.correct(time, period());
	} else if (estimate_.confidence >= config_.anchor_confidence) {
		grid_.start(time, beat_anchor(onsets_.times(), onsets_.strengths(), period()), period(), new_reading);
	}
}

bool IoiBeatTracker::advance(double time, double half_frame) {
	if (!grid_.beating()) {
		return false;
	}
	if (time - onsets_.latest() > std::max(silence_periods * period(), shortest_silence_seconds)) {
		grid_.stop();
		return false;
	}
	return grid_.advance(time, half_frame, period());
}

} // namespace cadenza::midi
