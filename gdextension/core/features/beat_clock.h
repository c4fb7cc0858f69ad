// A beat count that runs smoothly between beats and keeps to the grid of the beats it hears.
//
// Beat trackers report beats with jitter: aubio places them on its hop grid, re-phases them every
// 1.5 s and reads tempo 1-2 % fast, so its beats drift and jump by 10-30 ms against the music.
// The clock fits a grid (a line through the recent beats' times against their beat numbers) and
// bends its speed, never its value, toward that grid. The audio analysis reports its beats through
// one, and gestures follow the frames' beats through another, so a nod can anticipate the next beat
// without jumps whatever the source.
#pragma once

#include <array>
#include <optional>

namespace cadenza::features {

class BeatClock {
public:
	// Advances by `dt` seconds (the first call starts the clock at time 0). `tempo_bpm` is the
	// source's tempo estimate, 0 when unknown; `beat_seconds_ago` says a beat was heard, and when.
	void update(double dt, double tempo_bpm, std::optional<double> beat_seconds_ago);

	// Beats counted since the first one heard, continuous; its fraction is the phase (0 on a beat).
	double beats() const { return beats_; }
	double phase() const;
	// Beats per second it runs at now; 0 until a beat has been heard at a known tempo.
	double rate() const { return rate_; }

private:
	void hear_beat(double when, double tempo_period);
	void fit_grid();

	static constexpr int history = 8;
	struct HeardBeat {
		double time;
		int number; // on the grid, counted from the first beat in the history
	};
	std::array<HeardBeat, history> heard_{};
	int heard_count_ = 0;

	bool started_ = false;
	double time_ = 0.0;
	double beats_ = 0.0;
	double rate_ = 0.0;
	double period_ = 0.0; // of the fitted grid, seconds
	double anchor_ = 0.0; // a time on the grid where a beat falls
};

} // namespace cadenza::features
