// What the worker of a live capture (LiveAnalysis: an AudioEffectCapture on a bus) does, one pass
// at a time: the captured audio into the feature engine, and the audio the capture had to drop
// (the worker stalled, the machine was busy) analysed as silence, so the frames' clock stays the
// mix's clock.
//
// Each pass does a bounded amount of work, at most one chunk of captured audio and one chunk of
// silence, however much was dropped: the worker checks whether it is asked to stop between passes,
// and the main thread joins it when the last listener goes (a player stopped, a character freed).
// Catching up on a backlog of dropped audio in one go would block that join for as long as the
// backlog takes to analyse; where the analysis runs slower than the mix (a slow or loaded machine,
// the sanitizers) the backlog grows while it is analysed, and the join would never return.
//
// No Godot here: the capture is anything with
//     int64_t available();                           frames ready to read
//     int64_t read(float *interleaved, int64_t n);   reads n of them as stereo, returns how many
//     int64_t discarded();                           frames dropped so far, a running total
#pragma once

#include "core/features/audio_analyzer.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace cadenza::features {

class CaptureDrain {
public:
	static constexpr int64_t chunk_frames = 4096; // the most read, or made up as silence, in a pass

	CaptureDrain() : interleaved_(2 * chunk_frames), silence_(2 * chunk_frames, 0.0f) {}

	// One pass. True when there is more to do at once (a full chunk read, or dropped audio still to
	// make up), false when the capture is drained and the worker may sleep until the next mix.
	template <typename Capture, typename OnFrame>
	bool pass(Capture &capture, AudioAnalyzer &analyzer, OnFrame &&on_frame) {
		const int64_t available = std::min(capture.available(), chunk_frames);
		const int64_t got = available > 0 ? capture.read(interleaved_.data(), available) : 0;
		if (got > 0) {
			analyzer.push(interleaved_.data(), got, 2, on_frame);
		}
		const int64_t dropped = capture.discarded() - discarded_seen_;
		const int64_t silent = std::min(dropped, chunk_frames);
		if (silent > 0) {
			analyzer.push(silence_.data(), silent, 2, on_frame);
			discarded_seen_ += silent;
		}
		return got == chunk_frames || dropped > silent;
	}

	// Dropped frames not made up yet.
	template <typename Capture> int64_t backlog(Capture &capture) const {
		return capture.discarded() - discarded_seen_;
	}

private:
	std::vector<float> interleaved_, silence_; // sized once
	int64_t discarded_seen_ = 0;
};

} // namespace cadenza::features
