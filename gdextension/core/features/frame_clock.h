// The frame clock shared by every feature source. Frame k stands for time k / frame_rate and is
// computed from the samples before that instant: the first ceil(k * sample_rate / frame_rate),
// computed from k each time, never accumulated, so frame times never drift whatever the ratio of the
// rates (22050 Hz at 60 frames/s is 367.5 samples a frame). Frame 0, at time 0, has heard nothing.
#pragma once

#include <cstdint>

namespace cadenza::features {

class FrameClock {
public:
	FrameClock(int64_t sample_rate, int64_t frame_rate) : sample_rate_(sample_rate), frame_rate_(frame_rate) {}

	int64_t sample_rate() const { return sample_rate_; }
	int64_t frame_rate() const { return frame_rate_; }
	// The samples before this one make up frame k's audio; exact for any rates.
	int64_t end_sample(int64_t frame) const { return (frame * sample_rate_ + frame_rate_ - 1) / frame_rate_; }
	double time(int64_t frame) const { return static_cast<double>(frame) / static_cast<double>(frame_rate_); }

private:
	int64_t sample_rate_;
	int64_t frame_rate_;
};

} // namespace cadenza::features
