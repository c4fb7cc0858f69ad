// What a MIDI performance is sounding right now: held keys with their velocity and onset time, and
// the sustain pedal, per channel. Fixed size (no allocation, ever), so it can follow a live
// instrument on the main thread at any event rate.
#pragma once

#include "core/midi/midi_event.h"

#include <array>
#include <bit>
#include <cstdint>

namespace cadenza::midi {

inline constexpr int channel_count = 16;
inline constexpr int note_count = 128;
inline constexpr uint16_t all_channels = 0xFFFF;

class NoteState {
public:
	// Note on/off, sustain pedal (CC64), all sound off (CC120), reset controllers (CC121, lifts the
	// pedal) and all notes off (CC123, releases keys; the pedal keeps them sounding). Others are ignored.
	void apply(const Event &event);
	void clear() { *this = NoteState(); }
	// Releases every note (held or sustained) struck before `time`: their note-offs were lost.
	void release_started_before(double time);

	bool key_down(int channel, int note) const { return test(channels_[index(channel)].held, note); }
	// Held, or released while the pedal is down.
	bool sounding(int channel, int note) const {
		const ChannelState &state = channels_[index(channel)];
		return test(state.held, note) || test(state.sustained, note);
	}
	bool pedal_down(int channel) const { return channels_[index(channel)].pedal; }
	int velocity(int channel, int note) const { return channels_[index(channel)].velocity[note & 127]; }
	double onset_time(int channel, int note) const { return channels_[index(channel)].onset_time[note & 127]; }
	bool any_sounding(uint16_t channel_mask = all_channels) const;
	int sounding_count(uint16_t channel_mask = all_channels) const;

	// The melody: the highest held key on the channels in the mask or, when no key is held, the
	// highest note the pedal sustains (so a legato line under the pedal is followed, not the high
	// note left ringing); -1 when nothing sounds.
	int melody_note(uint16_t channel_mask = all_channels) const;

	// Calls f(channel, note, velocity, onset_time) for every sounding note.
	template <typename F> void for_each_sounding(F &&f) const {
		for (int channel = 0; channel < channel_count; ++channel) {
			const ChannelState &state = channels_[static_cast<size_t>(channel)];
			for (int word = 0; word < 2; ++word) {
				for (uint64_t bits = state.held[word] | state.sustained[word]; bits != 0; bits &= bits - 1) {
					const int note = word * 64 + std::countr_zero(bits);
					f(channel, note, static_cast<int>(state.velocity[static_cast<size_t>(note)]),
							state.onset_time[static_cast<size_t>(note)]);
				}
			}
		}
	}

private:
	using Bits = std::array<uint64_t, 2>;
	struct ChannelState {
		Bits held{}, sustained{};
		bool pedal = false;
		std::array<uint8_t, note_count> velocity{};
		std::array<double, note_count> onset_time{};
	};

	static size_t index(int channel) { return static_cast<size_t>(channel & 15); }
	static bool test(const Bits &bits, int note) { return (bits[(note >> 6) & 1] >> (note & 63)) & 1; }
	static void set(Bits &bits, int note) { bits[(note >> 6) & 1] |= uint64_t(1) << (note & 63); }
	static void reset(Bits &bits, int note) { bits[(note >> 6) & 1] &= ~(uint64_t(1) << (note & 63)); }
	static int highest(const Bits &bits) {
		return bits[1] ? 127 - std::countl_zero(bits[1]) : bits[0] ? 63 - std::countl_zero(bits[0]) : -1;
	}

	std::array<ChannelState, channel_count> channels_{};
};

// A fixed-capacity first-in first-out queue of events, for the live input: the engine's input
// callback pushes, the frame update pops, both on the main thread, so it needs no lock and never
// allocates. When full, further events are dropped and counted (a burst of over `Capacity` events
// between two frames is not music).
template <size_t Capacity = 1024> class EventQueue {
public:
	bool push(const Event &event) {
		if (size_ == Capacity) {
			++dropped_;
			return false;
		}
		events_[(head_ + size_) % Capacity] = event;
		++size_;
		return true;
	}
	const Event *front() const { return size_ ? &events_[head_] : nullptr; }
	void pop() {
		if (size_) {
			head_ = (head_ + 1) % Capacity;
			--size_;
		}
	}
	size_t size() const { return size_; }
	bool empty() const { return size_ == 0; }
	static constexpr size_t capacity() { return Capacity; }
	uint64_t dropped() const { return dropped_; }

private:
	std::array<Event, Capacity> events_{};
	size_t head_ = 0, size_ = 0;
	uint64_t dropped_ = 0;
};

} // namespace cadenza::midi
