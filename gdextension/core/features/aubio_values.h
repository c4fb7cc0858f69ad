// Two rules for numbers that cross between aubio and the feature engine.
#pragma once

#include <cmath>

namespace cadenza::features {

// aubio's ROUND, whose rounding the ports of aubio_onset_do and aubio_tempo_do must keep.
inline unsigned aubio_round(double x) {
	return static_cast<unsigned>(std::floor(static_cast<float>(x + 0.5)));
}

// aubio's trackers can answer NaN or infinity on pathological input (a lone spike, long silence
// after a blast); such an answer carries no information, so it reads as `fallback`.
inline float finite_or(float x, float fallback) {
	return std::isfinite(x) ? x : fallback;
}

} // namespace cadenza::features
