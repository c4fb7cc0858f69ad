// Note pulse: the upper body rocks forward and back with the notes, one stroke per note: each note
// sends it the other way, so it turns, and is still for an instant, on the note. A player's body
// keeps time with what is played, not with a beat the music may not state: the turn is where a
// watcher sees the note land, and it needs no tempo. Notes closer than `shortest_stroke_seconds`
// to the last turn ride on its stroke, so fast runs give a steady rock rather than a tremor; the
// stroke's size follows the note's strength and the level.
//
// An even run keeps its grouping: once strokes span n evenly spaced notes, the stroke turns on the n-th note while
// those n notes last at least `keep_group_seconds`, and before it only after `regroup_seconds`.
// A stroke per group of notes then lasts as long as the group, so the rock quickens as the playing
// does; without it a run slowing from 9 to 7 notes a second would fall from three notes a stroke to
// two and rock faster. The run's time goes on through notes that were not heard (an onset detector
// misses soft ones: a fifth of a fast run's on recorded piano): a gap of two or more of the notes'
// spacings counts as that many notes, so the stroke still turns on the group's last note, or, when that
// was the one not heard, on the note after it, and the stroke after that is as long as a group again.
//
// A stroke lasts as long as the next notes are expected to be apart: the notes' recent spacing, or, for
// a rhythm that repeats (dotted notes, 3+3+2), the spacing one period of strokes back, where that has
// guessed far better. A stroke that is cut short by its note turns late; one whose note is late rests
// before it: either way the still point misses the note.
//
// A stroke eases out of the turn and into the next as fast as it left (a cubic from the body's
// state at the note to rest at the far end, over the notes' recent spacing), so the body slows
// into each note as much as it speeds out of it: a spring would leave at once and creep in, and a
// watcher would see the stillness before the note rather than on it.
#pragma once

#include "core/gestures/body_offsets.h"
#include "core/gestures/gesture_profile.h"
#include "core/gestures/music_state.h"

#include <array>
#include <cstddef>

namespace cadenza::gestures {

class NotePulse {
public:
	// Writes the rock into `out`: Spine, Chest and UpperChest pitch, positive forward.
	void step(const MusicState &music, const PulseParameters &parameters, double dt, BodyOffsets &out);
	void reset() { *this = NotePulse{}; }

	static constexpr double shortest_stroke_seconds = 0.25, longest_stroke_seconds = 1.5;
	// A note's stroke is this share of a full one at strength 0, growing with the note's strength
	// to 1: loud notes move the body more than soft ones, whatever their number, and a soft one
	// still turns it visibly.
	static constexpr double softest_stroke = 0.3;
	static constexpr double keep_group_seconds = 0.19, regroup_seconds = 0.35;
	// Notes are evenly spaced while the longest gap between them is at most this many times the shortest,
	// each gap taken a display frame's jitter towards the other.
	static constexpr double even_run_ratio = 1.8;
	// Notes not heard are counted while fewer than this share of the gaps are long ones (an onset
	// detector misses about a fifth of a fast run's notes; a run slowing to half its speed makes every
	// gap long), judged over about 1 / long_gap_memory gaps.
	static constexpr double rhythm_gap_share = 0.6, long_gap_memory = 0.1;
	// How late a live note may be stamped: a display frame at 30 fps, and a little more.
	static constexpr double frame_jitter_seconds = 0.04;
	// A rhythm repeating every 1 to this many strokes is looked for; its period sets the stroke's length once
	// its guesses have been off less than 1 / `rhythm_trust` of the tempo's, less a display frame's jitter.
	static constexpr size_t rhythm_strokes = 7;
	static constexpr double rhythm_trust = 3.0;

private:
	// Where the body is and how fast it moves, -1..1 of half the depth (per second).
	struct State {
		double position = 0.0, velocity = 0.0;
	};
	State at(double elapsed) const;
	void start_stroke(double to, double seconds);
	// Takes the span of the stroke just ended (the time since the last turn, or its notes' for a turn
	// late for a note not heard); returns the next stroke's.
	double next_stroke_seconds(double spacing);
	// How many of an even run's notes a gap since the latest note stands for (1 outside a run, and for a
	// pause as long as a stroke can be).
	int note_slots(double gap) const;

	double side_ = 1.0;												   // which way the next note sends the body
	double since_turn_ = shortest_stroke_seconds;					   // seconds since the latest turn
	double since_note_ = shortest_stroke_seconds;					   // seconds since the latest note
	int notes_since_turn_ = 0;										   // notes riding on the stroke, and the one now
	double shortest_gap_ = longest_stroke_seconds, longest_gap_ = 0.0; // between this stroke's notes
	int group_ = 1;													   // notes the latest stroke spanned
	double note_spacing_ = 0.5; // between a run's notes, heard or not (each gap over the notes it stands for), smoothed
	bool late_turn_ =
			false; // the latest turn was on the note after a group's last, not heard (two running are the rhythm)
	double long_gap_share_ = 0.0; // of the run's recent gaps, those of two or more notes, smoothed
	double stroke_seconds_ = 0.5; // the strokes' recent spacing, smoothed
	// The spacings of the latest strokes, latest first; the guess of the next by tempo; how far that guess
	// (first) and each period's have been off of late (smoothed).
	std::array<double, rhythm_strokes> spacings_{0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
	std::array<double, rhythm_strokes + 1> misses_{};
	double tempo_guess_ = 0.5;
	// The stroke under way: from `from_` at the latest turn to rest at `to_`, `duration_` long.
	State from_;
	double to_ = 0.0, duration_ = 0.5, elapsed_ = 0.0;
};

} // namespace cadenza::gestures
