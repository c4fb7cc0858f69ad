#include "core/midi/beat_grid.h"

#include "core/math/gaussian.h"

#include <algorithm>
#include <cmath>

namespace cadenza::midi {

namespace {

// How far an onset near a beat pulls the beat to itself: most of the way, so a player who slows
// down is followed within a beat, with a little left to smooth out one note's timing.
constexpr double phase_gain = 0.8;
// An onset this soon before a beat (of its period) is taken as the beat's note at once.
constexpr double rush_window = 0.1;
// The onset nearest a beat within this much of a period is its note.
constexpr double correction_window = 0.25;
// After a new reading of the tempo, a beat is not flagged again this soon (of a period) after the last.
constexpr double reflag_after = 0.5;
// The anchor is looked for among the onsets of this many periods back.
constexpr double anchor_periods = 2.0;
// How far off a grid an onset may fall (of a beat) and still count for it, as a Gaussian's sigma.
constexpr double grid_sigma_beats = 0.1;
// An onset's weight for an anchor at strength 0; at full strength, three times that.
constexpr double unaccented = 0.5;
// A grid must beat the best so far by this much (relative, then absolute) to take its place, so that
// equal scores (a steady pulse) keep the newest onset.
constexpr double better_share = 1e-9, better_score = 1e-12;

} // namespace

double beat_anchor(std::span<const double> times, std::span<const float> strengths, double period) {
	// Each grid through an onset scores the onsets near it by the interval that follows them (capped
	// at a period) and by their strength: beat notes begin the longer intervals and are played louder
	// (a run of even sixteenths says its beat by its accents alone).
	const size_t count = times.size();
	const double newest = times[count - 1];
	double anchor = newest, best_score = -1.0;
	for (size_t c = count; c-- > 0 && times[c] >= newest - anchor_periods * period;) {
		double score = 0.0;
		for (size_t i = 0; i + 1 < count; ++i) {
			const double beats = (times[i] - times[c]) / period;
			const double off_grid = (beats - std::round(beats)) / grid_sigma_beats;
			score += std::min(times[i + 1] - times[i], period) * (unaccented + strengths[i]) * gaussian(off_grid);
		}
		if (score > best_score * (1.0 + better_share) + better_score) {
			best_score = score;
			anchor = times[c];
		}
	}
	return anchor;
}

void BeatGrid::start(double time, double anchor, double period, bool new_reading) {
	beating_ = true;
	const double beats_since = std::round((time - anchor) / period);
	early_offset_ = no_onset;
	early_pending_ = false;
	nearest_offset_ = 0.0; // the grid's latest beat needs no correction
	const bool on_the_beat = std::fabs(time - (anchor + beats_since * period)) <= rush_window * period;
	if (on_the_beat && !(new_reading && time - latest_beat_ < reflag_after * period)) {
		beat_due_now_ = true; // flagged on the next frame
		next_beat_ = time;
	} else {
		// The grid's latest beat: before this onset, or this onset when a beat was flagged just now.
		latest_beat_ = latest_grid_ = on_the_beat ? time : anchor + std::floor((time - anchor) / period) * period;
		next_beat_ = latest_beat_ + period;
	}
}

void BeatGrid::correct(double time, double period) {
	if (beat_due_now_) {
		return; // anchored on an onset this very frame
	}
	const double tolerance = correction_window * period;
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

bool BeatGrid::advance(double time, double half_frame, double period) {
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

double BeatGrid::phase(double time) const {
	if (!beating_ || beat_due_now_ || next_beat_ <= latest_beat_) {
		return 0.0;
	}
	return std::clamp((time - latest_beat_) / (next_beat_ - latest_beat_), 0.0, std::nextafter(1.0, 0.0));
}

bool BeatGrid::taken_at_once(double offset, double period) {
	return std::isfinite(offset) && offset >= -rush_window * period;
}

double BeatGrid::coming_beat(double period) const {
	return latest_beat_ + period + (taken_at_once(early_offset_, period) ? phase_gain * early_offset_ : 0.0);
}

void BeatGrid::flag_beat(double period) {
	latest_grid_ = latest_beat_ + period;
	nearest_offset_ = early_offset_;
	const bool at_once = taken_at_once(early_offset_, period);
	latest_beat_ = latest_grid_ + (at_once ? phase_gain * early_offset_ : 0.0);
	early_pending_ = std::isfinite(early_offset_) && !at_once;
	early_offset_ = no_onset;
	next_beat_ = coming_beat(period);
}

} // namespace cadenza::midi
