#include "core/gestures/note_pulse.h"

#include <algorithm>
#include <numbers>

namespace cadenza::gestures {

namespace {
// How the rock is shared along the spine, bottom to top.
constexpr float spine_share = 0.4f, chest_share = 0.35f, upper_chest_share = 0.25f;
// A stroke's reach each way, of the depth: the rock spans the depth, centred on the character's own pose.
constexpr double reach_of_depth = 0.5;
} // namespace

double NotePulse::stroke_size(const MusicState &music) {
	// Set by the note, not followed between notes: a level that dips between them would turn the
	// body where there is no note. The note's own level counts as well, so the first note after a
	// rest, before the smoothed level has risen, moves the body at once.
	const double level = std::max(music.level(), music.instant_level());
	const double strength = music.onset_strength();
	return (softest_stroke + (1.0 - softest_stroke) * strength) * level;
}

void NotePulse::step(const MusicState &music, const PulseParameters &parameters, double dt, BodyOffsets &out) {
	const bool note = music.frame()[features::Channel::Onset] > 0.0f;
	if (const std::optional<double> span = grouping_.advance(note, dt)) {
		side_ = -side_;
		// A stroke lasts about as long as the notes are apart, so the body arrives as the next comes.
		curve_.start(side_ * stroke_size(music), length_.next(*span));
	}
	if (!music.playing() && curve_.target() != 0.0) {
		curve_.start(0.0, length_.recent()); // the music has stopped: back to the character's own pose
	}
	curve_.advance(dt);
	const double lean = reach_of_depth * curve_.position() * parameters.depth_degrees;
	const auto radians = static_cast<float>(lean * std::numbers::pi / 180.0);
	out[Joint::Spine] += pitch_forward(spine_share * radians);
	out[Joint::Chest] += pitch_forward(chest_share * radians);
	out[Joint::UpperChest] += pitch_forward(upper_chest_share * radians);
}

} // namespace cadenza::gestures
