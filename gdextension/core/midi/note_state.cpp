#include "core/midi/note_state.h"

namespace cadenza::midi {

void NoteState::apply(const Event &event) {
	ChannelState &state = channels_[index(event.channel)];
	const int note = event.number & 127;
	switch (event.type) {
		case EventType::NoteOn:
			set(state.held, note);
			reset(state.sustained, note); // a re-struck note is held again
			state.velocity[static_cast<size_t>(note)] = event.value;
			state.onset_time[static_cast<size_t>(note)] = event.time;
			break;
		case EventType::NoteOff:
			if (test(state.held, note)) {
				reset(state.held, note);
				if (state.pedal) {
					set(state.sustained, note);
				}
			}
			break;
		case EventType::ControlChange:
			switch (event.number) {
				case sustain_controller:
					state.pedal = event.value >= 64;
					if (!state.pedal) {
						state.sustained = {};
					}
					break;
				case all_sound_off_controller:
					state.held = state.sustained = {};
					break;
				case reset_controllers_controller:
					state.pedal = false;
					state.sustained = {};
					break;
				case all_notes_off_controller:
					if (state.pedal) {
						state.sustained[0] |= state.held[0];
						state.sustained[1] |= state.held[1];
					}
					state.held = {};
					break;
				default:
					break;
			}
			break;
		default:
			break;
	}
}

void NoteState::release_started_before(double time) {
	for (ChannelState &state : channels_) {
		for (size_t word = 0; word < 2; ++word) {
			for (uint64_t bits = state.held[word] | state.sustained[word]; bits != 0; bits &= bits - 1) {
				const int bit = std::countr_zero(bits);
				if (state.onset_time[word * 64 + static_cast<size_t>(bit)] < time) {
					state.held[word] &= ~(uint64_t(1) << bit);
					state.sustained[word] &= ~(uint64_t(1) << bit);
				}
			}
		}
	}
}

bool NoteState::any_sounding(uint16_t channel_mask) const {
	for (int channel = 0; channel < channel_count; ++channel) {
		const ChannelState &state = channels_[static_cast<size_t>(channel)];
		if ((channel_mask >> channel & 1) &&
				(state.held[0] | state.held[1] | state.sustained[0] | state.sustained[1]) != 0) {
			return true;
		}
	}
	return false;
}

int NoteState::sounding_count(uint16_t channel_mask) const {
	int count = 0;
	for (int channel = 0; channel < channel_count; ++channel) {
		const ChannelState &state = channels_[static_cast<size_t>(channel)];
		if (channel_mask >> channel & 1) {
			for (int word = 0; word < 2; ++word) {
				count += std::popcount(state.held[word] | state.sustained[word]);
			}
		}
	}
	return count;
}

int NoteState::melody_note(uint16_t channel_mask) const {
	Bits held{}, sustained{};
	for (int channel = 0; channel < channel_count; ++channel) {
		if (channel_mask >> channel & 1) {
			const ChannelState &state = channels_[static_cast<size_t>(channel)];
			for (size_t word = 0; word < 2; ++word) {
				held[word] |= state.held[word];
				sustained[word] |= state.sustained[word];
			}
		}
	}
	const int key = highest(held);
	return key >= 0 ? key : highest(sustained);
}

} // namespace cadenza::midi
