#include "core/gestures/note_pulse.h"

#include <algorithm>
#include <numbers>

namespace cadenza::gestures {

namespace {
// How the rock is shared along the spine, bottom to top.
constexpr float spine_share = 0.4f, chest_share = 0.35f, upper_chest_share = 0.25f;
} // namespace

void NotePulse::step(const MusicState &music, const PulseParameters &parameters, double dt, BodyOffsets &out) {
	using features::Channel;
	since_turn_ += dt;
	const features::Frame &frame = music.frame();
	if (frame[Channel::Onset] > 0.0f && since_turn_ >= shortest_stroke_seconds) {
		side_ = -side_;
		// The stroke's size is set by the note, not followed between notes: a level that dips
		// between them would turn the body where there is no note. The note's own level counts as
		// well, so the first note after a rest, before the smoothed level has risen, moves the body
		// at once.
		const double level = std::max(music.level(), music.instant_level());
		target_ = side_ * (0.5 + 0.5 * frame[Channel::OnsetStrength]) * level;
		// A stroke takes about as long as the notes are apart, so the body is still moving when
		// the next one comes and turns on it rather than stopping between.
		stroke_seconds_ += 0.3 * (std::min(since_turn_, longest_stroke_seconds) - stroke_seconds_);
		lean_.set_response(stroke_seconds_);
		since_turn_ = 0.0;
	}
	if (!music.playing()) {
		target_ = 0.0; // the music has stopped: back to the character's own pose
	}
	// Half a stroke each way: the rock spans the depth, centred on the character's own pose.
	const double lean = lean_.step(0.5 * target_ * parameters.depth_degrees, dt);
	const auto radians = static_cast<float>(lean * std::numbers::pi / 180.0);
	out[Joint::Spine] += pitch_forward(spine_share * radians);
	out[Joint::Chest] += pitch_forward(chest_share * radians);
	out[Joint::UpperChest] += pitch_forward(upper_chest_share * radians);
}

} // namespace cadenza::gestures
