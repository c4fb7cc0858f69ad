#include "core/gestures/head_bob.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace cadenza::gestures {

namespace {
// The nod down takes a fifth of a beat and the way back up a third, never less than a human nod's
// 80 and 120 ms, so fast tempi give shallower, not violent, nods; the head then rests until the next.
constexpr double down_stroke_beats = 0.2, up_stroke_beats = 0.35;
constexpr double shortest_down_stroke_seconds = 0.08, shortest_up_stroke_seconds = 0.12;
constexpr double longest_nod_beats = 0.9;
constexpr float head_share = 0.6f; // the rest bends the neck

// 0 to 1 with zero speed at both ends and the most speed halfway.
double ease(double s) {
	return s - std::sin(2.0 * std::numbers::pi * s) / (2.0 * std::numbers::pi);
}
} // namespace

void HeadBob::step(const MusicState &music, const HeadBobParameters &parameters, double dt, BodyOffsets &out) {
	using features::Channel;
	const features::BeatClock &clock = music.clock();
	if (music.frame()[Channel::Beat] > 0.0f) {
		accent_ = music.beat_accent();
	}
	const double accent = 1.0 - parameters.accent_weight + parameters.accent_weight * accent_;
	const double target = clock.rate() > 0.0 ? parameters.depth_degrees * accent * music.level() : 0.0;
	const double depth = depth_.step(target, dt) * std::numbers::pi / 180.0;
	// A quick nod down into the beat and back, then rest. The down-stroke ends lead_seconds before
	// the beat: the head is lowest, and still, on it, which is where a watcher sees the beat land.
	// Lead and stroke length in beats follow the tempo slowly, so a tempo jump cannot whip the nod.
	const double rate = tempo_.step(clock.rate(), dt);
	double down = std::max(down_stroke_beats, shortest_down_stroke_seconds * rate);
	double up = std::max(up_stroke_beats, shortest_up_stroke_seconds * rate);
	const double squeeze = std::min(1.0, longest_nod_beats / (down + up));
	down *= squeeze;
	up *= squeeze;
	const double ahead = clock.beats() + rate * parameters.lead_seconds + down;
	const double nod = std::floor(ahead), u = ahead - nod;
	if (nod != nod_) { // a new nod begins, where the shape is 0
		nod_ = nod;
		nodding_ = !music.resting();
	}
	const double shape = !nodding_		 ? 0.0
						 : u < down		 ? ease(u / down)
						 : u < down + up ? 1.0 - ease((u - down) / up)
										 : 0.0;
	const auto pitch = static_cast<float>(depth * shape);
	out[Joint::Head] += pitch_forward(head_share * pitch);
	out[Joint::Neck] += pitch_forward((1.0f - head_share) * pitch);
}

} // namespace cadenza::gestures
