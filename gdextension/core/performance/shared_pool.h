// A fixed pool of things a crowd's performances share (a hearing of their music, the learned
// motion of their model stream), each kept for the performances of one key, made once: joining,
// leaving and reading never allocate, lock or do I/O. Not thread-safe: the node's performances are
// all stepped on the main thread.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace cadenza::performance {

// What the performances sharing one thing have in common: the music (a frame source's serial),
// what else makes them alike (the model's bytes for a learned motion; null: nothing), and the first
// frame they start from.
struct ShareKey {
	uint64_t music = 0;
	const void *kind = nullptr;
	int64_t first = 0;
	bool operator==(const ShareKey &) const = default;
};

// `Shared` has `restart(int64_t first)`, which starts it anew for another key, and
// `reaches(int64_t index)`: whether a performance that starts on frame `index` can take it up.
template <class Shared, int Capacity> class SharedPool {
public:
	static constexpr int capacity = Capacity;

	// A performance's part in a shared thing; it leaves it when destroyed or reassigned.
	class Share {
	public:
		Share() = default;
		Share(Share &&other) noexcept :
				owner_(std::exchange(other.owner_, nullptr)), slot_(std::exchange(other.slot_, -1)) {}
		Share &operator=(Share &&other) noexcept {
			if (this != &other) {
				leave();
				owner_ = std::exchange(other.owner_, nullptr);
				slot_ = std::exchange(other.slot_, -1);
			}
			return *this;
		}
		Share(const Share &) = delete;
		Share &operator=(const Share &) = delete;
		~Share() { leave(); }

		explicit operator bool() const { return owner_ != nullptr; }
		// The thing shared; null when none was joined.
		Shared *get() const { return owner_ ? &owner_->slots_[static_cast<size_t>(slot_)].shared : nullptr; }
		void leave() {
			if (owner_) {
				--owner_->slots_[static_cast<size_t>(slot_)].listeners;
				owner_ = nullptr;
				slot_ = -1;
			}
		}

	private:
		friend class SharedPool;
		Share(SharedPool *owner, int slot) : owner_(owner), slot_(slot) {}
		SharedPool *owner_ = nullptr;
		int slot_ = -1;
	};

	SharedPool() : slots_(capacity) {} // every one made here, once

	// The thing shared by the performances of `key` that still reaches its first frame (music
	// that loops, or a second player of it, starts again on a frame the first pass has left
	// behind: that is another performance); empty when every one is taken by others.
	Share join(const ShareKey &key) {
		int free = -1;
		for (int k = 0; k < capacity; ++k) {
			Slot &slot = slots_[static_cast<size_t>(k)];
			if (slot.listeners > 0 && slot.key == key && slot.shared.reaches(key.first)) {
				++slot.listeners;
				return {this, k};
			}
			free = free < 0 && slot.listeners == 0 ? k : free;
		}
		if (free < 0) {
			return {};
		}
		Slot &slot = slots_[static_cast<size_t>(free)];
		slot.key = key;
		slot.listeners = 1;
		slot.shared.restart(key.first);
		return {this, free};
	}
	// How many have performances now. Not for the per-frame path.
	int in_use() const {
		int used = 0;
		for (const Slot &slot : slots_) {
			used += slot.listeners > 0;
		}
		return used;
	}

private:
	struct Slot {
		ShareKey key;
		int listeners = 0;
		Shared shared;
	};
	std::vector<Slot> slots_;
};

} // namespace cadenza::performance
