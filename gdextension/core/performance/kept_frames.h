// What a crowd's performances share of each frame, made in frame order by the first to reach it and
// kept for the latest `Kept` frames for the others (shared_hearing.h, shared_learning.h). Made once:
// nothing here allocates.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

namespace cadenza::performance {

template <class T, int64_t Kept> class KeptFrames {
public:
	static constexpr int64_t kept_frames = Kept;

	// Made anew from frame `first`; until a frame is made, the oldest is T{}.
	void restart(int64_t first) {
		first_ = next_ = std::max<int64_t>(first, 0);
		items_[slot(first_)] = {};
	}
	// The next frame to make.
	int64_t next() const { return next_; }
	// Frame `index` as it was made; null when it is not made yet or no longer kept.
	const T *kept(int64_t index) const {
		return index < next_ && index >= oldest_index() ? &items_[slot(index)] : nullptr;
	}
	// Whether frame `index` is kept, or the next to make.
	bool reaches(int64_t index) const { return index <= next_ && index >= oldest_index(); }
	// Where the next frame is made; it is kept from this call on.
	T &make_next() { return items_[slot(next_++)]; }
	// The oldest frame kept.
	const T &oldest() const { return items_[slot(oldest_index())]; }

private:
	int64_t oldest_index() const { return std::max(first_, next_ - Kept); }
	static size_t slot(int64_t index) { return static_cast<size_t>(index % Kept); }

	int64_t first_ = 0, next_ = 0; // the first frame made, and the next to make (frames have no negative index)
	std::array<T, Kept> items_{};
};

} // namespace cadenza::performance
