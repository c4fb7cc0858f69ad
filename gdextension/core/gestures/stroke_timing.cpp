#include "core/gestures/stroke_timing.h"

#include <algorithm>
#include <cmath>

namespace cadenza::gestures {

std::optional<double> StrokeGrouping::advance(bool note, double dt) {
	since_turn_ += dt;
	since_note_ += dt;
	// A chord's tones stamped a display frame apart are one note of the run.
	const bool past_turn = note && since_note_ > frame_jitter_seconds && count_note();
	since_note_ = note ? 0.0 : since_note_;
	if (note && since_turn_ >= turn_after()) {
		return end_stroke(past_turn);
	}
	return std::nullopt;
}

bool StrokeGrouping::count_note() {
	// The notes not heard count, up to the group's turn: past it, the turn is late, not the group longer.
	const int slots = counted_slots(since_note_);
	const bool past_turn = slots > 1 && notes_since_turn_ + slots > group_;
	notes_since_turn_ = std::max(notes_since_turn_ + 1, std::min(notes_since_turn_ + slots, group_));
	const double slot_gap = std::min(since_note_ / slots, longest_stroke_seconds);
	shortest_gap_ = std::min(shortest_gap_, slot_gap);
	longest_gap_ = std::max(longest_gap_, slot_gap);
	note_spacing_ += spacing_smoothing * (slot_gap - note_spacing_);
	return past_turn;
}

int StrokeGrouping::note_slots(double gap) const {
	// A gap of a stroke or more is a pause, not notes.
	if (group_ <= 1 || gap >= longest_stroke_seconds ||
			gap < single_gap_spacings * note_spacing_ + single_gap_jitter_seconds) {
		return 1;
	}
	return static_cast<int>(std::lround(gap / note_spacing_));
}

int StrokeGrouping::counted_slots(double gap) {
	// A detector misses notes here and there; long gaps that come most of the time (a run slowing
	// to half its speed) are the rhythm, and count as one note each.
	const int gap_slots = note_slots(gap);
	long_gap_share_ += long_gap_memory * ((gap_slots > 1 ? 1.0 : 0.0) - long_gap_share_);
	return long_gap_share_ < rhythm_gap_share ? gap_slots : 1;
}

double StrokeGrouping::turn_after() const {
	return notes_since_turn_ < group_	 ? regroup_seconds
		   : notes_since_turn_ == group_ ? keep_group_seconds
										 : shortest_stroke_seconds;
}

bool StrokeGrouping::even_run() const {
	// Only an even run has a grouping to keep: dotted rhythms turn by time alone. A live note is
	// stamped up to a display frame late, so each gap of a run played evenly may be a frame's jitter
	// longer or shorter than it was played (110 ms sixteenths come 60 to 170 ms apart at 30 fps).
	return since_turn_ < longest_stroke_seconds &&
		   longest_gap_ - frame_jitter_seconds <= even_run_ratio * (shortest_gap_ + frame_jitter_seconds);
}

int StrokeGrouping::settled_group(int notes) const {
	int group = notes;
	while (group > 1 && (group - 1) * note_spacing_ >= shrink_group_seconds) {
		--group;
	}
	return group;
}

double StrokeGrouping::end_stroke(bool past_turn) {
	const bool even = even_run();
	// A turn late for a note not heard says nothing of the tempo: the stroke spanned a group's notes.
	// Late turns running are the rhythm (a dotted one in the run's time): they span what they took.
	const bool missed = past_turn && !late_turn_;
	late_turn_ = past_turn;
	const double span = missed ? notes_since_turn_ * note_spacing_ : since_turn_;
	group_ = even ? settled_group(notes_since_turn_) : 1;
	notes_since_turn_ = 0;
	shortest_gap_ = longest_stroke_seconds;
	longest_gap_ = 0.0;
	since_turn_ = 0.0;
	return std::min(span, longest_stroke_seconds);
}

double StrokeLength::next(double spacing) {
	score_guesses(spacing);
	remember(spacing);
	return best_guess();
}

void StrokeLength::score_guesses(double spacing) {
	// By tempo, and by the rhythm repeating after `period` strokes (the spacing `period` strokes back).
	misses_[0] += spacing_smoothing * (std::abs(spacing - tempo_guess_) - misses_[0]);
	for (size_t period = 1; period <= rhythm_strokes; ++period) {
		misses_[period] += spacing_smoothing * (std::abs(spacing - spacings_[period - 1]) - misses_[period]);
	}
}

void StrokeLength::remember(double spacing) {
	std::copy_backward(spacings_.begin(), spacings_.end() - 1, spacings_.end());
	spacings_[0] = spacing;
	recent_ += spacing_smoothing * (spacing - recent_);
	// A note sooner than the smoothed spacing by more than a display frame's jitter says the playing
	// got faster: the next stroke is as short at once.
	tempo_guess_ = spacing < recent_ - frame_jitter_seconds ? spacing : recent_;
}

double StrokeLength::best_guess() const {
	// A rhythm of long and short gaps (dotted notes, 3+3+2) repeats: the period whose guesses have been
	// far better than the tempo's sets the stroke, to the spacing that period back from the next.
	const auto best = std::min_element(misses_.begin() + 1, misses_.end());
	const auto period = static_cast<size_t>(best - misses_.begin());
	return rhythm_trust * *best + frame_jitter_seconds < misses_[0] ? spacings_[period - 1] : tempo_guess_;
}

} // namespace cadenza::gestures
