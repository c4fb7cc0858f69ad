// One hearing of the music for every performance of the same frames from the same first frame: a
// crowd listening to one player hears its music once a frame, not once a performer (HeardMusic is
// most of what a gesture step costs a crowd, its loudness references most of the memory a step
// touches). Each performance still makes of it what its own dynamics say (MusicState), so each
// moves exactly as it would alone.
//
// The performances step one after another, each through the frames up to the position it is given:
// the first to reach a frame hears it, and the hearings of the latest `kept_frames` frames are kept
// for the others: a performance's start steps through its whole warm-up at once (2 s of frames), so
// they are kept for longer than that. A performance further behind (its character not stepped for
// over half a second while the others were) is told so, and hears on by itself; so does one that
// finds every hearing taken (`capacity` different first frames at once).
#pragma once

#include "core/gestures/heard_music.h"
#include "core/performance/kept_frames.h"
#include "core/performance/shared_pool.h"

#include <cstdint>

namespace cadenza::performance {

class SharedHearing {
public:
	static constexpr int64_t kept_frames = 256; // 2.56 s at the node's 100 frames a second

	// Heard anew from frame `first`.
	void restart(int64_t first);
	// The hearing of frame `index` (`frame`, `dt` after the one before): heard now if it is the
	// next, else as it was kept. Null when it is no longer kept, or not yet reached by the frames
	// before it. Valid until `kept_frames` more frames are heard.
	const gestures::HeardFrame *at(int64_t index, const features::Frame &frame, double dt);
	// Whether frame `index` is kept, or the next to hear.
	bool reaches(int64_t index) const { return heard_.reaches(index); }

private:
	gestures::HeardMusic music_;
	KeptFrames<gestures::HeardFrame, kept_frames> heard_;
};

using SharedHearings = SharedPool<SharedHearing, 8>; // about 120 kB each

} // namespace cadenza::performance
