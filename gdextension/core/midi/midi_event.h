// MIDI channel events as the rest of Cadenza sees them: from a Standard MIDI File or a live
// instrument, with the time in seconds already resolved. Note-on with velocity 0 is turned into a
// note-off where events are made, so nothing downstream has to remember that rule.
#pragma once

#include <cstdint>
#include <optional>

namespace cadenza::midi {

enum class EventType : uint8_t {
	NoteOff,		 // number: note, value: release velocity
	NoteOn,			 // number: note, value: velocity 1..127
	PolyPressure,	 // number: note, value: pressure
	ControlChange,	 // number: controller (64 = sustain pedal), value: 0..127
	ProgramChange,	 // number: program
	ChannelPressure, // value: pressure
	PitchBend,		 // bend: -8192..8191
};

inline constexpr uint8_t sustain_controller = 64; // pedal down when value >= 64
inline constexpr uint8_t all_sound_off_controller = 120;
inline constexpr uint8_t reset_controllers_controller = 121;
inline constexpr uint8_t all_notes_off_controller = 123;
inline constexpr uint8_t percussion_channel = 9; // General MIDI's drum channel ("channel 10")

struct Event {
	double time = 0.0; // seconds from the start of the file or stream
	EventType type = EventType::NoteOn;
	uint8_t channel = 0; // 0..15
	uint8_t number = 0;	 // note, controller or program, 0..127
	uint8_t value = 0;	 // velocity, controller value or pressure, 0..127
	int16_t bend = 0;	 // pitch bend only

	friend bool operator==(const Event &, const Event &) = default;

	static Event note_on(double time, int channel, int note, int velocity) {
		return *channel_message(time, 0x90 | (channel & 15), note, velocity);
	}
	static Event note_off(double time, int channel, int note, int velocity = 0) {
		return *channel_message(time, 0x80 | (channel & 15), note, velocity);
	}
	static Event control(double time, int channel, int controller, int value) {
		return *channel_message(time, 0xB0 | (channel & 15), controller, value);
	}

	// The event of a raw channel message (status 0x80..0xEF and its data bytes, as a live input or a
	// file gives them); nullopt for anything else or for a data byte above 127. Godot's
	// InputEventMIDI maps onto it as status = (message << 4) | channel.
	static std::optional<Event> channel_message(double time, int status, int data1, int data2 = 0) {
		if (status < 0x80 || status > 0xEF || data1 < 0 || data1 > 127 || data2 < 0 || data2 > 127) {
			return std::nullopt;
		}
		Event event;
		event.time = time;
		event.channel = static_cast<uint8_t>(status & 15);
		event.number = static_cast<uint8_t>(data1);
		event.value = static_cast<uint8_t>(data2);
		switch (status >> 4) {
			case 0x8:
				event.type = EventType::NoteOff;
				break;
			case 0x9:
				event.type = data2 == 0 ? EventType::NoteOff : EventType::NoteOn;
				break;
			case 0xA:
				event.type = EventType::PolyPressure;
				break;
			case 0xB:
				event.type = EventType::ControlChange;
				break;
			case 0xC:
				event.type = EventType::ProgramChange;
				event.value = 0;
				break;
			case 0xD:
				event.type = EventType::ChannelPressure;
				event.value = static_cast<uint8_t>(data1);
				event.number = 0;
				break;
			default: // 0xE: 14-bit bend, least significant 7 bits first
				event.type = EventType::PitchBend;
				event.bend = static_cast<int16_t>((data1 | (data2 << 7)) - 8192);
				event.number = event.value = 0;
				break;
		}
		return event;
	}
};

// Data bytes that follow a channel status byte (0x80..0xEF).
constexpr int data_bytes(int status) {
	const int kind = status >> 4;
	return kind == 0xC || kind == 0xD ? 1 : 2;
}

} // namespace cadenza::midi
