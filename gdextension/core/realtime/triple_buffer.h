// The newest value from one writer thread for one reader thread, without locks, allocation or
// data races: each side owns a buffer, and finished writes are swapped through a third by one
// atomic exchange. Values the reader did not take are overwritten, as a display wants.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace cadenza::realtime {

template <typename T> class TripleBuffer {
public:
	// Writer: the buffer to fill, then publish().
	T &back() { return buffers_[back_]; }
	void publish() { back_ = middle_.exchange(back_ | fresh, std::memory_order_acq_rel) & index_mask; }

	// Reader: takes the newest published value into front() if there is one since the last take.
	bool take() {
		if (!(middle_.load(std::memory_order_relaxed) & fresh)) {
			return false;
		}
		front_ = middle_.exchange(front_, std::memory_order_acq_rel) & index_mask;
		return true;
	}
	const T &front() const { return buffers_[front_]; }

private:
	static constexpr uint8_t fresh = 4, index_mask = 3;
	std::array<T, 3> buffers_{};
	uint8_t back_ = 0, front_ = 1;
	std::atomic<uint8_t> middle_{2};
};

} // namespace cadenza::realtime
