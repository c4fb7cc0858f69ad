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
//
// Real-time: the hearings are made with SharedHearings; joining, leaving and at() never allocate,
// lock or do I/O. Not thread-safe: the node's performances are all stepped on the main thread.
#pragma once

#include "core/gestures/heard_music.h"

#include <array>
#include <cstdint>
#include <vector>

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

private:
	gestures::HeardMusic music_;
	int64_t next_ = 0; // the next frame to hear
	std::array<gestures::HeardFrame, kept_frames> kept_{};
};

class SharedHearings {
public:
	static constexpr int capacity = 8; // about 120 kB each

	// A performance's part in a shared hearing; it leaves the hearing when destroyed or reassigned.
	class Share {
	public:
		Share() = default;
		Share(Share &&other) noexcept;
		Share &operator=(Share &&other) noexcept;
		Share(const Share &) = delete;
		Share &operator=(const Share &) = delete;
		~Share() { leave(); }

		explicit operator bool() const { return owner_ != nullptr; }
		// SharedHearing::at() of the hearing joined.
		const gestures::HeardFrame *at(int64_t index, const features::Frame &frame, double dt);
		void leave();

	private:
		friend class SharedHearings;
		Share(SharedHearings *owner, int slot) : owner_(owner), slot_(slot) {}
		SharedHearings *owner_ = nullptr;
		int slot_ = -1;
	};

	SharedHearings() : slots_(capacity) {} // every hearing made here, once
	// The hearing of the performances of `music` (a frame source's serial) from frame `first`;
	// empty when every hearing is taken by other music or first frames.
	Share join(uint64_t music, int64_t first);
	// How many hearings have performances now. Not for the per-frame path.
	int in_use() const;

private:
	struct Slot {
		uint64_t music = 0;
		int64_t first = 0;
		int listeners = 0;
		SharedHearing hearing;
	};
	std::vector<Slot> slots_;
};

} // namespace cadenza::performance
