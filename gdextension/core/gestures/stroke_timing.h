// When the note pulse's strokes turn and how long each lasts. StrokeGrouping groups the notes into
// strokes: notes soon after a turn ride on its stroke, and an even run keeps its grouping, counting
// the notes an onset detector did not hear from the run's own spacing. StrokeLength predicts each
// stroke's length from the latest strokes, by tempo or by a rhythm that repeats.
#pragma once

#include <array>
#include <cstddef>
#include <optional>

namespace cadenza::gestures {

// A stroke lasts at least the shortest (notes sooner ride on it) and is counted at most the longest.
inline constexpr double shortest_stroke_seconds = 0.25, longest_stroke_seconds = 1.5;
// How late a live note may be stamped: a display frame at 30 fps, and a little more.
inline constexpr double frame_jitter_seconds = 0.04;
// The spacing of notes and strokes before any were heard.
inline constexpr double first_spacing_seconds = 0.5;
// How far each new spacing moves a smoothed one towards itself.
inline constexpr double spacing_smoothing = 0.3;

class StrokeGrouping {
public:
	// Moves on `dt` seconds to a frame with a note or without; when the body turns on it, the span
	// of the stroke that ends (the time since the last turn, or its notes' for a turn late for a note
	// not heard), at most longest_stroke_seconds.
	std::optional<double> advance(bool note, double dt);

	// Once strokes span n evenly spaced notes, the stroke turns on the n-th note while those n notes
	// last at least `keep_group_seconds`, and before it only after `regroup_seconds`.
	static constexpr double keep_group_seconds = 0.19, regroup_seconds = 0.35;
	// An even run's group is the fewest of its notes that last keep_group_seconds: a group shrinks
	// once one note fewer would last `shrink_group_seconds` at the run's spacing. So the group
	// follows the spacing alone, not which of the run's first notes a detector missed (running
	// sixteenths at 132 BPM last long enough two or three a stroke); the margin is under three notes
	// against two (x1.5), so only spacings within it may keep either.
	static constexpr double shrink_group_seconds = 1.1 * keep_group_seconds;
	// Notes are evenly spaced while the longest gap between them is at most this many times the
	// shortest, each gap taken a display frame's jitter towards the other.
	static constexpr double even_run_ratio = 1.8;
	// Notes not heard are counted while fewer than this share of the gaps are long ones (an onset
	// detector misses about a fifth of a fast run's notes; a run slowing to half its speed makes every
	// gap long), judged over about 1 / long_gap_memory gaps.
	static constexpr double rhythm_gap_share = 0.6, long_gap_memory = 0.1;
	// A gap is one note's up to this many of the run's spacings and half a display frame's jitter: a
	// live run's single gaps, stamped on 30 fps frames, come up to half again as long (167 ms for
	// 110 ms sixteenths), and a note not heard makes one twice as long.
	static constexpr double single_gap_spacings = 1.5, single_gap_jitter_seconds = 0.5 * frame_jitter_seconds;

private:
	// Counts a note of the run; true when it came past the group's turn, after notes not heard.
	bool count_note();
	// How many of an even run's notes a gap since the latest note stands for (1 outside a run, and
	// for a pause as long as a stroke can be).
	int note_slots(double gap) const;
	// The notes a gap stands for, once long gaps that come most of the time are taken as the rhythm.
	int counted_slots(double gap);
	// How long after the latest turn a note may turn the body, by where it falls in the group.
	double turn_after() const;
	// Whether the stroke's notes so far are an even run, which has a grouping to keep.
	bool even_run() const;
	// The group an even run keeps after a stroke of `notes` of its notes.
	int settled_group(int notes) const;
	// Ends the stroke on this note; returns its span.
	double end_stroke(bool past_turn);

	double since_turn_ = shortest_stroke_seconds;					   // seconds since the latest turn
	double since_note_ = shortest_stroke_seconds;					   // seconds since the latest note
	int notes_since_turn_ = 0;										   // notes riding on the stroke, and the one now
	double shortest_gap_ = longest_stroke_seconds, longest_gap_ = 0.0; // between this stroke's notes
	int group_ = 1;													   // notes the latest stroke spanned
	// Between a run's notes, heard or not (each gap over the notes it stands for), smoothed.
	double note_spacing_ = first_spacing_seconds;
	// The latest turn was on the note after a group's last, not heard (two running are the rhythm).
	bool late_turn_ = false;
	double long_gap_share_ = 0.0; // of the run's recent gaps, those of two or more notes, smoothed
};

class StrokeLength {
public:
	// Takes the span of the stroke just ended; returns the next stroke's.
	double next(double spacing);
	// The strokes' recent spacing, smoothed.
	double recent() const { return recent_; }

	// A rhythm repeating every 1 to this many strokes is looked for; its period sets the stroke's
	// length once its guesses have been off less than 1 / `rhythm_trust` of the tempo's, less a
	// display frame's jitter.
	static constexpr size_t rhythm_strokes = 7;
	static constexpr double rhythm_trust = 3.0;

private:
	// How far each guess of `spacing` was off: by tempo, and by each period of rhythm.
	void score_guesses(double spacing);
	void remember(double spacing);
	// The guess of the next spacing whose guesses have been best.
	double best_guess() const;

	static constexpr std::array<double, rhythm_strokes> first_spacings() {
		std::array<double, rhythm_strokes> spacings{};
		spacings.fill(first_spacing_seconds);
		return spacings;
	}

	double recent_ = first_spacing_seconds;
	// The spacings of the latest strokes, latest first; the guess of the next by tempo; how far that
	// guess (first) and each period's have been off of late (smoothed).
	std::array<double, rhythm_strokes> spacings_ = first_spacings();
	std::array<double, rhythm_strokes + 1> misses_{};
	double tempo_guess_ = first_spacing_seconds;
};

} // namespace cadenza::gestures
