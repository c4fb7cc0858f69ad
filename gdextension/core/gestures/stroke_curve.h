// The curve of one note-pulse stroke: a cubic from the body's position and velocity at the turn to
// rest at the stroke's far end, so the body slows into each note as much as it speeds out of it (a
// spring would leave at once and creep in, and the stillness would show before the note, not on it).
#pragma once

namespace cadenza::gestures {

class StrokeCurve {
public:
	// A new stroke from where the body is now to rest at `to`, `seconds` from now.
	void start(double to, double seconds);
	void advance(double dt) { elapsed_ += dt; }
	double position() const { return at(elapsed_).position; }
	// Where the stroke under way comes to rest.
	double target() const { return to_; }

private:
	struct State {
		double position = 0.0, velocity = 0.0; // per second
	};
	State at(double elapsed) const;

	// From `from_` at the latest turn to rest at `to_`, `duration_` long; at rest before any.
	State from_;
	double to_ = 0.0, duration_ = 0.0, elapsed_ = 0.0;
};

} // namespace cadenza::gestures
