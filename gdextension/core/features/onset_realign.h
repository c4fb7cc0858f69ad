// Onset flags put back on the frame where the onset was heard.
//
// The audio analyser flags an onset some frames after it sounds: aubio's peak picking needs the
// hops after the peak (AudioAnalyzer::onset_delay_seconds()). Where the frames after a frame are
// known before that frame is used (a stream analysed ahead of its playback, a file baked whole),
// the flag can go back to where the onset was heard, so a gesture that turns on a note turns as
// the note sounds rather than 50 ms after. Live audio cannot: its frames are used as they are made.
//
// OnsetRealigner holds the last `lag` frames: each frame pushed in hands out the frame `lag` before
// it, with the onsets flagged on the frames after it, up to `lag` of them, moved onto it (Onset 1,
// OnsetStrength the larger of its own and the flagging frame's; the flagging frame keeps its
// strength, the spectral novelty, and loses its flag). An onset flagged within the first `lag`
// frames goes to frame 0. flush() hands out the frames still held, at the end of the stream.
//
// Real-time: fixed-size, never allocates.
#pragma once

#include "core/features/feature_schema.h"

#include <algorithm>
#include <array>
#include <cstddef>

namespace cadenza::features {

class OnsetRealigner {
public:
	static constexpr int max_lag = 63;

	explicit OnsetRealigner(int lag_frames) : lag_(static_cast<size_t>(std::clamp(lag_frames, 0, max_lag))) {}

	int lag() const { return static_cast<int>(lag_); }

	// Takes the next frame; calls out(const Frame &) with the frame `lag` before it, if there is one.
	template <typename Out> void push(const Frame &frame, Out &&out) {
		Frame &in = at(held_);
		in = frame;
		++held_;
		if (in[Channel::Onset] > 0.0f) {
			// The frame `lag` before this one, or the first of the stream when there are fewer.
			Frame &heard = at(held_ > lag_ ? held_ - 1 - lag_ : 0);
			if (&heard != &in) {
				heard[Channel::Onset] = 1.0f;
				heard[Channel::OnsetStrength] = std::max(heard[Channel::OnsetStrength], in[Channel::OnsetStrength]);
				in[Channel::Onset] = 0.0f;
			}
		}
		if (held_ > lag_) {
			out(static_cast<const Frame &>(at(0)));
			start_ = (start_ + 1) % capacity;
			--held_;
		}
	}

	// Hands out every frame still held, in order.
	template <typename Out> void flush(Out &&out) {
		for (; held_ > 0; --held_) {
			out(static_cast<const Frame &>(at(0)));
			start_ = (start_ + 1) % capacity;
		}
	}

private:
	static constexpr size_t capacity = max_lag + 1;
	Frame &at(size_t i) { return ring_[(start_ + i) % capacity]; }

	size_t lag_;
	std::array<Frame, capacity> ring_{};
	size_t start_ = 0, held_ = 0; // the oldest frame held, and how many
};

} // namespace cadenza::features
