// The beats of live playing once its tempo is known: placed on a grid one period apart through an
// anchoring onset, flagged on the frame nearest each, and each pulled towards its own note. The onset
// nearest a beat, within a quarter period, pulls it most of the way to itself (phase correction);
// nearest, not first: the sixteenth before a run's beat is a quarter period early too, so an onset
// before a beat moves it at once only when it is within a tenth of a period (a player rushing), and
// otherwise when the beat comes, if no nearer onset came.
#pragma once

#include <limits>
#include <span>

namespace cadenza::midi {

// The onset the beats start from, of `times` (ascending) and their `strengths`: the one, of the last
// two periods', on whose grid the onsets that begin the longer intervals, and the louder ones, fall
// (the beat notes of swung or dotted rhythms, not their short off-beats; the accents of an even run).
double beat_anchor(std::span<const double> times, std::span<const float> strengths, double period);

class BeatGrid {
public:
	bool beating() const { return beating_; }
	double latest_beat() const { return latest_beat_; } // valid once a beat was flagged
	// Starts the beats on the grid one `period` apart through the onset at `anchor`, at an onset at
	// `time`; after a new reading of the tempo, a beat flagged less than half a period ago is not
	// flagged again.
	void start(double time, double anchor, double period, bool new_reading);
	void stop() { beating_ = beat_due_now_ = false; }
	// An onset at `time` while beating: the nearest to a beat, within a quarter period, corrects it.
	void correct(double time, double period);
	// Moves to the frame at `time`; true when a beat is flagged on it (the frame within `half_frame`
	// of the beat, or the first frame after an anchoring onset).
	bool advance(double time, double half_frame, double period);
	// 0 at a beat rising to 1 at the next; 0 while not beating.
	double phase(double time) const;

private:
	// Flags the coming beat: the grid's, moved towards its nearest onset so far if that was soon before it.
	void flag_beat(double period);
	// Whether an onset `offset` s from a beat moves it at once: from a tenth of a period before it on.
	static bool taken_at_once(double offset, double period);
	// When the coming beat is due: a period after the latest, moved by an onset taken at once.
	double coming_beat(double period) const;

	bool beating_ = false;
	bool beat_due_now_ = false; // an anchoring onset: flag the beat on the next frame
	double latest_beat_ = 0.0, next_beat_ = 0.0;
	// Where the grid had the latest beat, and how far from it its nearest onset was (early_pending_:
	// one well before it, applied once no nearer one can come); how far from the coming beat its
	// nearest onset so far is (no_onset: none yet).
	static constexpr double no_onset = std::numeric_limits<double>::infinity();
	double latest_grid_ = 0.0, nearest_offset_ = no_onset, early_offset_ = no_onset;
	bool early_pending_ = false;
};

} // namespace cadenza::midi
