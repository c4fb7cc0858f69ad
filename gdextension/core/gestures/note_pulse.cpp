#include "core/gestures/note_pulse.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cadenza::gestures {

namespace {
// How the rock is shared along the spine, bottom to top.
constexpr float spine_share = 0.4f, chest_share = 0.35f, upper_chest_share = 0.25f;
} // namespace

NotePulse::State NotePulse::at(double elapsed) const {
	if (elapsed >= duration_) {
		return {to_, 0.0};
	}
	// Cubic Hermite from (position, velocity) at the turn to (to_, 0): velocity is continuous
	// through every turn, and a stroke that starts at rest is symmetric about its middle.
	const double s = elapsed / duration_, s2 = s * s, s3 = s2 * s;
	const double start_slope = from_.velocity * duration_;
	const double position = (2.0 * s3 - 3.0 * s2 + 1.0) * from_.position + (s3 - 2.0 * s2 + s) * start_slope +
							(3.0 * s2 - 2.0 * s3) * to_;
	const double slope = (6.0 * s2 - 6.0 * s) * from_.position + (3.0 * s2 - 4.0 * s + 1.0) * start_slope +
						 (6.0 * s - 6.0 * s2) * to_;
	return {position, slope / duration_};
}

void NotePulse::start_stroke(double to, double seconds) {
	from_ = at(elapsed_);
	to_ = to;
	duration_ = seconds;
	elapsed_ = 0.0;
}

double NotePulse::next_stroke_seconds(double spacing) {
	// How far each guess of this spacing was off: by tempo, and by the rhythm repeating after
	// `period` strokes (the spacing `period` strokes back).
	misses_[0] += 0.3 * (std::abs(spacing - tempo_guess_) - misses_[0]);
	for (size_t period = 1; period <= rhythm_strokes; ++period) {
		misses_[period] += 0.3 * (std::abs(spacing - spacings_[period - 1]) - misses_[period]);
	}
	std::copy_backward(spacings_.begin(), spacings_.end() - 1, spacings_.end());
	spacings_[0] = spacing;
	stroke_seconds_ += 0.3 * (spacing - stroke_seconds_);
	// A note sooner than the smoothed spacing by more than a display frame's jitter says the playing
	// got faster: the next stroke is as short at once.
	tempo_guess_ = spacing < stroke_seconds_ - frame_jitter_seconds ? spacing : stroke_seconds_;
	// A rhythm of long and short gaps (dotted notes, 3+3+2) repeats: the period whose guesses have been
	// far better than the tempo's sets the stroke, to the spacing that period back from the next.
	const auto best = std::min_element(misses_.begin() + 1, misses_.end());
	const auto period = static_cast<size_t>(best - misses_.begin());
	return rhythm_trust * *best + frame_jitter_seconds < misses_[0] ? spacings_[period - 1] : tempo_guess_;
}

int NotePulse::note_slots(double gap) const {
	// From one and a half spacings and half a display frame's jitter on: a live run's single gaps,
	// stamped on 30 fps frames, come up to half again as long (167 ms for 110 ms sixteenths), and a
	// note not heard makes one twice as long. A gap of a stroke or more is a pause, not notes.
	if (group_ <= 1 || gap >= longest_stroke_seconds || gap < 1.5 * note_spacing_ + 0.5 * frame_jitter_seconds) {
		return 1;
	}
	return static_cast<int>(std::lround(gap / note_spacing_));
}

void NotePulse::step(const MusicState &music, const PulseParameters &parameters, double dt, BodyOffsets &out) {
	using features::Channel;
	since_turn_ += dt;
	since_note_ += dt;
	const features::Frame &frame = music.frame();
	const bool note = frame[Channel::Onset] > 0.0f;
	// A chord's tones stamped a display frame apart are one note of the run.
	bool past_turn = false; // this note came past the group's turn, after notes not heard
	if (note && since_note_ > frame_jitter_seconds) {
		// The notes not heard count, up to the group's turn: past it, the turn is late, not the group longer.
		// A detector misses notes here and there; long gaps that come most of the time (a run slowing
		// to half its speed) are the rhythm, and count as one note each.
		const int gap_slots = note_slots(since_note_);
		long_gap_share_ += long_gap_memory * ((gap_slots > 1 ? 1.0 : 0.0) - long_gap_share_);
		const int slots = long_gap_share_ < rhythm_gap_share ? gap_slots : 1;
		past_turn = slots > 1 && notes_since_turn_ + slots > group_;
		notes_since_turn_ = std::max(notes_since_turn_ + 1, std::min(notes_since_turn_ + slots, group_));
		const double slot_gap = std::min(since_note_ / slots, longest_stroke_seconds);
		shortest_gap_ = std::min(shortest_gap_, slot_gap);
		longest_gap_ = std::max(longest_gap_, slot_gap);
		note_spacing_ += 0.3 * (slot_gap - note_spacing_);
	}
	since_note_ = note ? 0.0 : since_note_;
	const double turn_after = notes_since_turn_ < group_	? regroup_seconds
							  : notes_since_turn_ == group_ ? keep_group_seconds
															: shortest_stroke_seconds;
	if (note && since_turn_ >= turn_after) {
		// Only an even run has a grouping to keep: dotted rhythms turn by time alone. A live note is
		// stamped up to a display frame late, so each gap of a run played evenly may be a frame's jitter
		// longer or shorter than it was played (110 ms sixteenths come 60 to 170 ms apart at 30 fps).
		const bool even =
				since_turn_ < longest_stroke_seconds &&
				longest_gap_ - frame_jitter_seconds <= even_run_ratio * (shortest_gap_ + frame_jitter_seconds);
		// A turn late for a note not heard says nothing of the tempo: the stroke spanned a group's notes.
		// Late turns running are the rhythm (a dotted one in the run's time): they span what they took.
		const bool missed = past_turn && !late_turn_;
		late_turn_ = past_turn;
		const double stroke_span = missed ? notes_since_turn_ * note_spacing_ : since_turn_;
		group_ = even ? notes_since_turn_ : 1;
		notes_since_turn_ = 0;
		shortest_gap_ = longest_stroke_seconds;
		longest_gap_ = 0.0;
		side_ = -side_;
		// A stroke lasts about as long as the notes are apart, so the body arrives as the next comes.
		const double stroke = next_stroke_seconds(std::min(stroke_span, longest_stroke_seconds));
		since_turn_ = 0.0;
		// The stroke's size is set by the note, not followed between notes: a level that dips
		// between them would turn the body where there is no note. The note's own level counts as
		// well, so the first note after a rest, before the smoothed level has risen, moves the body
		// at once.
		const double level = std::max(music.level(), music.instant_level());
		const double strength = frame[Channel::OnsetStrength];
		start_stroke(side_ * (softest_stroke + (1.0 - softest_stroke) * strength) * level, stroke);
	}
	if (!music.playing() && to_ != 0.0) {
		start_stroke(0.0, stroke_seconds_); // the music has stopped: back to the character's own pose
	}
	elapsed_ += dt;
	// Half a stroke each way: the rock spans the depth, centred on the character's own pose.
	const double lean = 0.5 * at(elapsed_).position * parameters.depth_degrees;
	const auto radians = static_cast<float>(lean * std::numbers::pi / 180.0);
	out[Joint::Spine] += pitch_forward(spine_share * radians);
	out[Joint::Chest] += pitch_forward(chest_share * radians);
	out[Joint::UpperChest] += pitch_forward(upper_chest_share * radians);
}

} // namespace cadenza::gestures
