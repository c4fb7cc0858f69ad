#include "core/performance/shared_hearing.h"

#include <utility>

namespace cadenza::performance {

void SharedHearing::restart(int64_t first) {
	music_.reset();
	next_ = first;
}

const gestures::HeardFrame *SharedHearing::at(int64_t index, const features::Frame &frame, double dt) {
	if (index < 0) {
		return nullptr; // frames have no negative index; a hearing kept for one would be another's
	}
	gestures::HeardFrame &slot = kept_[static_cast<size_t>(index % kept_frames)];
	if (index == next_) {
		slot = music_.hear(frame, dt);
		++next_;
		return &slot;
	}
	return index < next_ && index >= next_ - kept_frames ? &slot : nullptr;
}

SharedHearings::Share::Share(Share &&other) noexcept :
		owner_(std::exchange(other.owner_, nullptr)), slot_(std::exchange(other.slot_, -1)) {}

SharedHearings::Share &SharedHearings::Share::operator=(Share &&other) noexcept {
	if (this != &other) {
		leave();
		owner_ = std::exchange(other.owner_, nullptr);
		slot_ = std::exchange(other.slot_, -1);
	}
	return *this;
}

const gestures::HeardFrame *SharedHearings::Share::at(int64_t index, const features::Frame &frame, double dt) {
	return owner_ ? owner_->slots_[static_cast<size_t>(slot_)].hearing.at(index, frame, dt) : nullptr;
}

void SharedHearings::Share::leave() {
	if (owner_) {
		--owner_->slots_[static_cast<size_t>(slot_)].listeners;
		owner_ = nullptr;
		slot_ = -1;
	}
}

SharedHearings::Share SharedHearings::join(uint64_t music, int64_t first) {
	int free = -1;
	for (int k = 0; k < capacity; ++k) {
		Slot &slot = slots_[static_cast<size_t>(k)];
		if (slot.listeners > 0 && slot.music == music && slot.first == first) {
			++slot.listeners;
			return {this, k};
		}
		free = free < 0 && slot.listeners == 0 ? k : free;
	}
	if (free < 0) {
		return {};
	}
	Slot &slot = slots_[static_cast<size_t>(free)];
	slot.music = music;
	slot.first = first;
	slot.listeners = 1;
	slot.hearing.restart(first);
	return {this, free};
}

int SharedHearings::in_use() const {
	int used = 0;
	for (const Slot &slot : slots_) {
		used += slot.listeners > 0;
	}
	return used;
}

} // namespace cadenza::performance
