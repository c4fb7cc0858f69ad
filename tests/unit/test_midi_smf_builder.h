// Byte-exact Standard MIDI Files for the MIDI tests, written out field by field so each test shows
// exactly what the reader gets.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <vector>

namespace midi_test {

using Bytes = std::vector<uint8_t>;

inline Bytes cat(std::initializer_list<Bytes> parts) {
	Bytes all;
	for (const Bytes &part : parts) {
		all.insert(all.end(), part.begin(), part.end());
	}
	return all;
}

inline Bytes u32(uint32_t value) {
	return {uint8_t(value >> 24), uint8_t(value >> 16), uint8_t(value >> 8), uint8_t(value)};
}

inline Bytes u16(uint16_t value) {
	return {uint8_t(value >> 8), uint8_t(value)};
}

// A variable-length quantity, most significant 7 bits first.
inline Bytes varlen(uint32_t value) {
	Bytes reversed{uint8_t(value & 0x7F)};
	while (value >>= 7) {
		reversed.push_back(uint8_t(0x80 | (value & 0x7F)));
	}
	return Bytes(reversed.rbegin(), reversed.rend());
}

// The 14-byte MThd chunk.
inline Bytes header(uint16_t format, uint16_t tracks, uint16_t division) {
	return cat({{'M', 'T', 'h', 'd'}, u32(6), u16(format), u16(tracks), u16(division)});
}

// An MTrk chunk around `body` (which should end with end_of_track()).
inline Bytes track(const Bytes &body) {
	return cat({{'M', 'T', 'r', 'k'}, u32(static_cast<uint32_t>(body.size())), body});
}

inline Bytes end_of_track(uint32_t delta = 0) {
	return cat({varlen(delta), {0xFF, 0x2F, 0x00}});
}

inline Bytes tempo(uint32_t delta, uint32_t microseconds_per_quarter) {
	const uint32_t t = microseconds_per_quarter;
	return cat({varlen(delta), {0xFF, 0x51, 0x03, uint8_t(t >> 16), uint8_t(t >> 8), uint8_t(t)}});
}

inline Bytes time_signature(uint32_t delta, uint8_t numerator, uint8_t log2_denominator) {
	return cat({varlen(delta), {0xFF, 0x58, 0x04, numerator, log2_denominator, 24, 8}});
}

// An event: delta time, then the raw bytes (status optional, for running status).
inline Bytes event(uint32_t delta, std::initializer_list<uint8_t> bytes) {
	return cat({varlen(delta), Bytes(bytes)});
}

} // namespace midi_test
