// A reader of Standard MIDI Files, formats 0 and 1, with metrical or SMPTE division.
//
// It resolves every channel event to seconds through the file's tempo map (tempo and time signature
// events from any track), merges the tracks in time order, keeps running status, skips sysex and
// unknown chunks, and turns note-on with velocity 0 into note-off.
//
// Files are untrusted: no length in them is believed before it is checked against the bytes that are
// really there, nothing is read past the buffer, and what is allocated is bounded by the input's
// size and the caps below. A bad file gives an error that names the byte offset: of the field,
// event or quantity that is wrong, or, when the data stops early, of the first missing byte.
#pragma once

#include "core/midi/midi_event.h"
#include "core/midi/tempo_map.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace cadenza::midi {

inline constexpr size_t max_smf_bytes = 16u << 20; // the largest real files are a few MB
inline constexpr size_t max_smf_events = 2u << 20;
inline constexpr double max_smf_seconds = 6.0 * 3600.0; // bounds what analysing a file allocates

struct MidiFile {
	int format = 0; // 0 or 1
	int track_count = 0;
	int ticks_per_quarter = 0;		 // 0 with SMPTE division
	int smpte_frames_per_second = 0; // 24, 25, 29 (29.97) or 30; 0 with metrical division
	int smpte_ticks_per_frame = 0;
	std::vector<Event> events; // channel events by time; equal times keep track, then file, order
	TempoMap tempo_map;
	double duration = 0.0;		 // seconds to the last end-of-track
	int ignored_meta_events = 0; // malformed tempo or time signature events, skipped
};

struct SmfError {
	size_t offset = 0;
	std::string message;

	std::string describe() const; // "byte 22 (0x16): ..."
};

struct SmfResult {
	std::optional<MidiFile> file;
	SmfError error; // when !file

	bool ok() const { return file.has_value(); }
};

SmfResult parse_smf(std::span<const uint8_t> bytes);
// Reads the whole file (up to max_smf_bytes) and parses it; I/O errors are reported at offset 0.
SmfResult read_smf_file(const std::string &path);

} // namespace cadenza::midi
