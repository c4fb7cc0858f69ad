// A ring of preallocated blocks between exactly one writer thread and one reader thread, without
// locks: each side fills or reads a block in place, and waits (std::atomic::wait) only while the
// ring is full or empty. Waiting blocks the thread, so this is for worker threads (the offline
// analysis' two, core/features/offline_pipeline.cpp), never for the audio thread: that one hands
// data on through SpscRing (spsc_ring.h), which never waits.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace cadenza::realtime {

template <typename Block> class BlockRing {
public:
	// The blocks, made ready (sized) by the caller: the ring only hands them back and forth.
	explicit BlockRing(std::vector<Block> blocks) : blocks_(std::move(blocks)) {}

	// Writer: the next block to fill, waiting for room; null once the reader has given up. A full
	// ring waits until half of it is free: a writer faster than its reader then wakes once for
	// several blocks, not for each (each wake costs both threads more than the block's hand-over).
	Block *to_fill() {
		const int64_t written = written_.load(std::memory_order_relaxed);
		int64_t taken = taken_.load(std::memory_order_acquire);
		if (written - taken == size()) {
			for (; written - taken > size() / 2; taken = taken_.load(std::memory_order_acquire)) {
				taken_.wait(taken, std::memory_order_acquire);
			}
		}
		return abandoned_.load(std::memory_order_acquire) ? nullptr : &blocks_[static_cast<size_t>(written % size())];
	}
	// Writer: the block to_fill() gave is ready for the reader.
	void filled() {
		written_.fetch_add(1, std::memory_order_release);
		written_.notify_one();
	}

	// Reader: the oldest filled block, waiting for one.
	const Block &to_take() {
		const int64_t taken = taken_.load(std::memory_order_relaxed);
		for (int64_t written = written_.load(std::memory_order_acquire); written == taken;
				written = written_.load(std::memory_order_acquire)) {
			written_.wait(written, std::memory_order_acquire);
		}
		return blocks_[static_cast<size_t>(taken % size())];
	}
	// Reader: done with the block to_take() gave; the writer may fill it again.
	void taken() {
		taken_.fetch_add(1, std::memory_order_release);
		taken_.notify_one();
	}
	// Reader: stops early (an exception, say); the writer's wait for room ends, with no block.
	void abandon() {
		abandoned_.store(true, std::memory_order_release);
		taken_.fetch_add(size(), std::memory_order_release);
		taken_.notify_one();
	}

private:
	int64_t size() const { return static_cast<int64_t>(blocks_.size()); }

	std::vector<Block> blocks_;
	std::atomic<int64_t> written_{0}, taken_{0};
	std::atomic<bool> abandoned_{false};
};

} // namespace cadenza::realtime
