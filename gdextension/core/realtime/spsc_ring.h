// A fixed-capacity queue between exactly one producer thread and one consumer thread, without
// locks or allocation after construction: what real-time code hands data to other threads with.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>

namespace cadenza::realtime {

template <typename T, size_t Capacity> class SpscRing {
	static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity is a power of two");

public:
	// Producer: false (and nothing queued) when full.
	bool push(const T &item) {
		const size_t tail = tail_.load(std::memory_order_relaxed);
		if (tail - head_.load(std::memory_order_acquire) == Capacity) {
			return false;
		}
		items_[tail & (Capacity - 1)] = item;
		tail_.store(tail + 1, std::memory_order_release);
		return true;
	}
	// Consumer: false when empty.
	bool pop(T &item) {
		const size_t head = head_.load(std::memory_order_relaxed);
		if (head == tail_.load(std::memory_order_acquire)) {
			return false;
		}
		item = items_[head & (Capacity - 1)];
		head_.store(head + 1, std::memory_order_release);
		return true;
	}
	// Either side, a snapshot.
	size_t size() const { return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire); }

private:
	std::array<T, Capacity> items_{};
	alignas(64) std::atomic<size_t> head_{0};
	alignas(64) std::atomic<size_t> tail_{0};
};

} // namespace cadenza::realtime
