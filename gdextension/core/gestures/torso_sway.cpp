#include "core/gestures/torso_sway.h"

#include <cmath>
#include <numbers>

namespace cadenza::gestures {

namespace {
// How the sway is shared along the spine, bottom to top, and how much of it the head undoes.
constexpr float spine_share = 0.4f, chest_share = 0.35f, upper_chest_share = 0.25f;
constexpr float head_counter = 0.5f;
// How quickly the sway's position is pulled onto the bar (2- and 4-beat sways start on a beat
// count that is a multiple of the period), as a share of its speed.
constexpr double bar_pull = 0.1;
} // namespace

void TorsoSway::step(const MusicState &music, const SwayParameters &parameters, double dt, BodyOffsets &out) {
	const features::BeatClock &clock = music.clock();
	const bool on_beats = parameters.period_beats > 0.0f && clock.rate() > 0.0;
	double speed = 1.0 / parameters.free_period_seconds;
	if (on_beats) {
		speed = clock.rate() / parameters.period_beats;
		const double error = clock.beats() / parameters.period_beats - cycles_;
		speed *= 1.0 + bar_pull * (error - std::round(error));
	}
	const bool playing = !music.resting();
	if (!playing && !held_) {
		held_ = true;
		stop_at_ = std::ceil(2.0 * cycles_) / 2.0; // the turns are at every half cycle
	}
	// Rocking on: at once when the music comes back before the stop or when the sway is free; else
	// when the clock passes the stop's own turn of the bar (a whole number of cycles from it), so the
	// rock sets off on a beat and on the side of the bar the clock says. The previous step's beats
	// count only if they were on the same clock: a tempo lost or a new period is no turn passed.
	const bool passed_turn = on_beats && previous_period_ == parameters.period_beats &&
							 std::floor(clock.beats() / parameters.period_beats - stop_at_) !=
									 std::floor(previous_beats_ / parameters.period_beats - stop_at_);
	if (playing && held_ && (cycles_ < stop_at_ || !on_beats || passed_turn)) {
		held_ = false;
	}
	previous_beats_ = clock.beats();
	previous_period_ = on_beats ? parameters.period_beats : 0.0f;
	cycles_ = held_ ? std::min(stop_at_, cycles_ + speed * dt) : cycles_ + speed * dt;
	const double amplitude =
			amplitude_.step(parameters.amplitude_degrees * music.level(), dt) * std::numbers::pi / 180.0;
	// Fully over to one side on a beat, where the sway stops to turn back: its still points, the
	// moments that read as the body's beats, fall on the music's beats, and it passes the middle,
	// fastest, between them.
	const auto lean = static_cast<float>(amplitude * std::cos(2.0 * std::numbers::pi * cycles_));
	const float tilt = (1.0f - parameters.twist) * lean, turn = parameters.twist * lean;
	out[Joint::Spine] += tilt_right(spine_share * tilt) + turn_left(spine_share * turn);
	out[Joint::Chest] += tilt_right(chest_share * tilt) + turn_left(chest_share * turn);
	out[Joint::UpperChest] += tilt_right(upper_chest_share * tilt) + turn_left(upper_chest_share * turn);
	out[Joint::Head] += tilt_right(-head_counter * tilt);
}

} // namespace cadenza::gestures
