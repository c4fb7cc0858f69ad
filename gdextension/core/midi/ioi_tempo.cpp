#include "core/midi/ioi_tempo.h"

#include <algorithm>
#include <cmath>

namespace cadenza::midi {

namespace {

constexpr int max_beats_per_interval = 4;
constexpr int neighbours = 4; // each onset pairs with this many before it
// How far an onset near a beat pulls the beat to itself: most of the way, so a player who slows
// down is followed within a beat, with a little left to smooth out one note's timing.
constexpr double phase_gain = 0.8;
// An onset this soon before a beat (of its period) is taken as the beat's note at once.
constexpr double rush_window = 0.1;
// A tempo estimate this much (relative) off the one before is a new reading of the tempo, not a drift.
constexpr double tempo_jump = 0.12;

// How well `period` explains an interval: the beats it spans and the Gaussian weight of its
// relative timing error, divided by the beats (0 when it spans none, or too many).
struct Fit {
	int beats;
	double error;
};

Fit fit(double interval, double period) {
	const int beats = static_cast<int>(std::lround(interval / period));
	return {beats, beats >= 1 ? (interval / beats - period) / period : 1.0};
}

// How well `period` explains an interval shorter than it as an even division of the beat (halves,
// thirds or quarters: the eighths, triplets and sixteenths a beat is played in): the Gaussian weight
// of its relative timing error against the nearest such division, 0 when it is none of them.
double subdivision_fit(double interval, double period, double sigma) {
	double best = 0.0;
	for (int divisions = 2; divisions <= max_beats_per_interval; ++divisions) {
		const double step = period / divisions;
		const long steps = std::lround(interval / step);
		if (steps >= 1 && steps < divisions) {
			const double error = (interval - static_cast<double>(steps) * step) / (static_cast<double>(steps) * step);
			if (std::fabs(error) < 3.0 * sigma) {
				best = std::max(best, std::exp(-0.5 * (error / sigma) * (error / sigma)));
			}
		}
	}
	return best;
}

} // namespace

TempoEstimate estimate_tempo(std::span<const double> onset_times, const IoiTempoConfig &config) {
	const size_t count = std::min(onset_times.size(), IoiBeatTracker::max_onsets);
	if (count < 3) {
		return {};
	}
	onset_times = onset_times.last(count);
	const double longest = max_beats_per_interval * 60.0 / config.min_bpm;
	// Recent intervals count more, so the estimate follows a player who speeds up or slows down.
	struct Interval {
		double length, weight;
	};
	std::array<Interval, IoiBeatTracker::max_onsets * neighbours> intervals;
	size_t interval_count = 0;
	const double newest = onset_times[count - 1];
	for (size_t i = 1; i < count; ++i) {
		const double recency = std::exp(-(newest - onset_times[i]) / config.recency_seconds);
		for (size_t j = i; j-- > 0 && j + neighbours >= i;) {
			const double interval = onset_times[i] - onset_times[j];
			if (interval > 0.0 && interval <= longest) {
				intervals[interval_count++] = {interval, recency};
			}
		}
	}
	const double sigma = config.timing_sigma;
	auto score = [&](double period) {
		double total = 0.0;
		for (size_t i = 0; i < interval_count; ++i) {
			const Fit f = fit(intervals[i].length, period);
			if (f.beats >= 1 && f.beats <= max_beats_per_interval && std::fabs(f.error) < 3.0 * sigma) {
				total += intervals[i].weight * std::exp(-0.5 * (f.error / sigma) * (f.error / sigma)) / f.beats;
			}
		}
		return total;
	};

	double best_bpm = 0.0, best_score = 0.0;
	for (double bpm = config.min_bpm; bpm <= config.max_bpm; bpm += 1.0) {
		const double octaves = std::log2(bpm / config.prior_centre_bpm) / config.prior_octaves;
		const double weighted = score(60.0 / bpm) * std::exp(-0.5 * octaves * octaves);
		if (weighted > best_score) {
			best_score = weighted;
			best_bpm = bpm;
		}
	}
	if (best_score <= 0.0) {
		return {};
	}

	// Refine: the weighted mean beat length of the intervals the best period explains.
	double period = 60.0 / best_bpm, sum_weights = 0.0, sum_periods = 0.0;
	for (size_t i = 0; i < interval_count; ++i) {
		const Fit f = fit(intervals[i].length, period);
		if (f.beats >= 1 && f.beats <= max_beats_per_interval && std::fabs(f.error) < 2.0 * sigma) {
			sum_weights += intervals[i].weight / f.beats;
			sum_periods += intervals[i].weight * intervals[i].length / (f.beats * f.beats);
		}
	}
	if (sum_weights > 0.0) {
		period = sum_periods / sum_weights;
	}

	// Intervals within a beat count as explained where they divide it evenly: a run of sixteenths
	// states its beat as surely as quarter notes do.
	double possible = 0.0, within_beats = 0.0;
	for (size_t i = 0; i < interval_count; ++i) {
		const Fit f = fit(intervals[i].length, period);
		if (f.beats <= max_beats_per_interval) {
			possible += intervals[i].weight / std::max(1, f.beats);
		}
		if (intervals[i].length < period * (1.0 - 3.0 * sigma)) {
			within_beats += intervals[i].weight * subdivision_fit(intervals[i].length, period, sigma);
		}
	}
	const double explained = possible > 0.0 ? std::min(1.0, (score(period) + within_beats) / possible) : 0.0;
	const double evidence = std::min(1.0, static_cast<double>(count - 1) / 6.0);
	return {60.0 / period, explained * evidence};
}

void IoiBeatTracker::add_onset(double time, float strength) {
	if (onset_count_ > 0) {
		time = std::max(time, last_onset_); // out-of-order times are taken as "now"
	}
	if (onset_count_ == max_onsets) {
		forget(1);
	}
	onsets_[onset_count_] = time;
	strengths_[onset_count_++] = std::clamp(strength, 0.0f, 1.0f);
	size_t stale = 0;
	while (stale < onset_count_ && onsets_[stale] < time - config_.window_seconds) {
		++stale;
	}
	forget(stale);
	last_onset_ = time;

	const TempoEstimate estimate = estimate_tempo(std::span(onsets_.data(), onset_count_), config_);
	if (estimate.bpm > 0.0) {
		estimate_ = estimate;
	} else {
		estimate_.confidence = 0.0;
	}
	if (estimate_.bpm <= 0.0) {
		return;
	}
	const double period = 60.0 / estimate_.bpm;
	const bool new_reading = beating_ && std::fabs(estimate_.bpm / tracked_bpm_ - 1.0) > tempo_jump;
	if (new_reading) {
		// A new reading of the tempo (a run's first notes grouped in threes, then in fours), not a
		// drift: its grid starts again from the onset that fits it best.
		beating_ = beat_due_now_ = false;
	}
	tracked_bpm_ = estimate_.bpm;
	if (!beating_) {
		if (estimate_.confidence >= config_.anchor_confidence) {
			beating_ = true;
			const double anchor = beat_anchor(period);
			const double beats_since = std::round((time - anchor) / period);
			early_offset_ = no_onset;
			early_pending_ = false;
			nearest_offset_ = 0.0; // the grid's latest beat needs no correction
			const bool on_the_beat = std::fabs(time - (anchor + beats_since * period)) <= rush_window * period;
			if (on_the_beat && !(new_reading && time - latest_beat_ < 0.5 * period)) {
				beat_due_now_ = true; // flagged on the next frame
				next_beat_ = time;
			} else {
				// The grid's latest beat: before this onset, or this onset when a beat was flagged just now.
				latest_beat_ = latest_grid_ =
						on_the_beat ? time : anchor + std::floor((time - anchor) / period) * period;
				next_beat_ = latest_beat_ + period;
			}
		}
		return;
	}
	if (beat_due_now_) {
		return; // anchored on an onset this very frame
	}
	// The onset nearest a beat, within a quarter period, is its note and corrects it.
	const double tolerance = 0.25 * period;
	const double from_next = time - (latest_beat_ + period), from_latest = time - latest_grid_;
	if (std::fabs(from_next) <= tolerance) {
		early_offset_ = std::fabs(from_next) < std::fabs(early_offset_) ? from_next : early_offset_;
	} else if (std::fabs(from_latest) <= tolerance && std::fabs(from_latest) < std::fabs(nearest_offset_)) {
		nearest_offset_ = from_latest; // after the beat, and nearer it than any onset before it
		early_pending_ = false;
		latest_beat_ = latest_grid_ + phase_gain * from_latest;
	}
	next_beat_ = coming_beat(period);
}

void IoiBeatTracker::chord_tone(float strength) {
	if (onset_count_ > 0) {
		strengths_[onset_count_ - 1] = std::max(strengths_[onset_count_ - 1], std::clamp(strength, 0.0f, 1.0f));
	}
}

bool IoiBeatTracker::taken_at_once(double offset, double period) {
	return std::isfinite(offset) && offset >= -rush_window * period;
}

double IoiBeatTracker::coming_beat(double period) const {
	return latest_beat_ + period + (taken_at_once(early_offset_, period) ? phase_gain * early_offset_ : 0.0);
}

void IoiBeatTracker::flag_beat(double period) {
	latest_grid_ = latest_beat_ + period;
	nearest_offset_ = early_offset_;
	const bool at_once = taken_at_once(early_offset_, period);
	latest_beat_ = latest_grid_ + (at_once ? phase_gain * early_offset_ : 0.0);
	early_pending_ = std::isfinite(early_offset_) && !at_once;
	early_offset_ = no_onset;
	next_beat_ = coming_beat(period);
}

void IoiBeatTracker::forget(size_t oldest) {
	const auto from = static_cast<ptrdiff_t>(oldest), to = static_cast<ptrdiff_t>(onset_count_);
	std::copy(onsets_.begin() + from, onsets_.begin() + to, onsets_.begin());
	std::copy(strengths_.begin() + from, strengths_.begin() + to, strengths_.begin());
	onset_count_ -= oldest;
}

double IoiBeatTracker::beat_anchor(double period) const {
	// Each grid through one of the last two periods' onsets scores the onsets near it by the interval
	// that follows them (capped at a period) and by their strength: beat notes begin the longer
	// intervals and are played louder (a run of even sixteenths says its beat by its accents alone).
	// Equal scores (a steady pulse) keep the newest onset.
	constexpr double grid_sigma_beats = 0.1;
	constexpr double unaccented = 0.5; // an onset's weight at strength 0; at full strength, three times that
	const double newest = onsets_[onset_count_ - 1];
	double anchor = newest, best_score = -1.0;
	for (size_t c = onset_count_; c-- > 0 && onsets_[c] >= newest - 2.0 * period;) {
		double score = 0.0;
		for (size_t i = 0; i + 1 < onset_count_; ++i) {
			const double beats = (onsets_[i] - onsets_[c]) / period;
			const double off_grid = (beats - std::round(beats)) / grid_sigma_beats;
			score += std::min(onsets_[i + 1] - onsets_[i], period) * (unaccented + strengths_[i]) *
					 std::exp(-0.5 * off_grid * off_grid);
		}
		if (score > best_score * (1.0 + 1e-9) + 1e-12) {
			best_score = score;
			anchor = onsets_[c];
		}
	}
	return anchor;
}

bool IoiBeatTracker::advance(double time, double half_frame) {
	if (!beating_) {
		return false;
	}
	const double period = 60.0 / estimate_.bpm;
	if (time - last_onset_ > std::max(4.0 * period, 2.0)) {
		beating_ = beat_due_now_ = false;
		return false;
	}
	if (beat_due_now_) {
		beat_due_now_ = false;
		latest_beat_ = latest_grid_ = next_beat_;
		next_beat_ = latest_beat_ + period;
		return true;
	}
	if (early_pending_ && time >= latest_grid_ - nearest_offset_) {
		// No onset came after the beat as near as the one well before it: that one was its note.
		early_pending_ = false;
		latest_beat_ = latest_grid_ + phase_gain * nearest_offset_;
		next_beat_ = coming_beat(period);
	}
	if (next_beat_ >= time + half_frame) {
		return false;
	}
	while (next_beat_ < time + half_frame) { // one flag even if a long frame skipped beats
		flag_beat(period);
	}
	return true;
}

double IoiBeatTracker::phase(double time) const {
	if (!beating_ || beat_due_now_ || next_beat_ <= latest_beat_) {
		return 0.0;
	}
	return std::clamp((time - latest_beat_) / (next_beat_ - latest_beat_), 0.0, std::nextafter(1.0, 0.0));
}

} // namespace cadenza::midi
