// The Standard MIDI File reader on byte-exact files: what it reads, and how it refuses bad ones.
#include "core/midi/smf_reader.h"

#include "test_midi_smf_builder.h"

#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <string>

using namespace cadenza::midi;
using namespace midi_test;

namespace {

MidiFile parsed(const Bytes &bytes) {
	SmfResult result = parse_smf(bytes);
	INFO(result.error.describe());
	REQUIRE(result.ok());
	return *result.file;
}

// The reader must refuse `bytes`, naming `offset` and saying something containing `words`.
void check_refused(const Bytes &bytes, size_t offset, const std::string &words) {
	const SmfResult result = parse_smf(bytes);
	REQUIRE_FALSE(result.ok());
	INFO(result.error.describe());
	CHECK(result.error.offset == offset);
	CHECK(result.error.message.find(words) != std::string::npos);
	CHECK(result.error.describe().find("byte " + std::to_string(offset)) == 0);
}

} // namespace

TEST_CASE("a type 0 file: note on, running status, velocity-0 note on as note off, default 120 BPM") {
	// 96 ticks a quarter note at the default 500000 us per quarter: 96 ticks = 0.5 s.
	const Bytes file =
			cat({header(0, 1, 96), track(cat({event(0, {0x90, 60, 100}), event(96, {60, 0}), event(48, {64, 90}),
										   event(48, {0x80, 64, 33}), end_of_track(96)}))});
	const MidiFile midi = parsed(file);
	CHECK(midi.format == 0);
	CHECK(midi.track_count == 1);
	CHECK(midi.ticks_per_quarter == 96);
	REQUIRE(midi.events.size() == 4);
	CHECK(midi.events[0] == Event::note_on(0.0, 0, 60, 100));
	CHECK(midi.events[1] == Event::note_off(0.5, 0, 60, 0));
	CHECK(midi.events[2] == Event::note_on(0.75, 0, 64, 90));
	CHECK(midi.events[3] == Event::note_off(1.0, 0, 64, 33));
	CHECK(midi.duration == doctest::Approx(1.5));
	CHECK(midi.tempo_map.beats_per_minute_at(0.2) == doctest::Approx(120.0));
}

TEST_CASE("a type 1 file: tempo track, a tempo change mid-file, tracks merged in time order") {
	// Track 0 holds the tempo map: 120 BPM, then 60 BPM from tick 192 (two quarters, 1.0 s).
	// Track 1 plays a note every quarter; track 2 one note at tick 240 (1.0 s + 48 ticks at 60 BPM).
	const Bytes tempo_track = track(cat({tempo(0, 500000), tempo(192, 1000000), end_of_track()}));
	Bytes notes;
	for (int i = 0; i < 5; ++i) {
		notes = cat({notes, event(i == 0 ? 0 : 96, {uint8_t(0x92), uint8_t(60 + i), 80})});
	}
	const Bytes melody = track(cat({notes, end_of_track(96)}));
	const Bytes bass = track(cat({event(240, {0x93, 36, 70}), end_of_track()}));
	const MidiFile midi = parsed(cat({header(1, 3, 96), tempo_track, melody, bass}));

	CHECK(midi.format == 1);
	CHECK(midi.track_count == 3);
	REQUIRE(midi.events.size() == 6);
	const double expected[] = {0.0, 0.5, 1.0, 1.5, 2.0, 3.0};
	const int notes_in_order[] = {60, 61, 62, 36, 63, 64};
	for (size_t i = 0; i < 6; ++i) {
		CAPTURE(i);
		CHECK(midi.events[i].time == doctest::Approx(expected[i]));
		CHECK(midi.events[i].number == notes_in_order[i]);
		CHECK(midi.events[i].type == EventType::NoteOn);
	}
	CHECK(midi.events[3].channel == 3);
	CHECK(midi.events[0].channel == 2);
	CHECK(midi.duration == doctest::Approx(4.0)); // track 1 ends at tick 480
	REQUIRE(midi.tempo_map.tempo_changes().size() == 2);
	CHECK(midi.tempo_map.tempo_changes()[1].tick == 192);
	CHECK(midi.tempo_map.tempo_changes()[1].seconds == doctest::Approx(1.0));
	CHECK(midi.tempo_map.beats_per_minute_at(0.9) == doctest::Approx(120.0));
	CHECK(midi.tempo_map.beats_per_minute_at(1.1) == doctest::Approx(60.0));
}

TEST_CASE("tempo events in any track are honoured, and equal times keep track order") {
	const Bytes first = track(cat({event(96, {0x90, 60, 1}), end_of_track()}));
	const Bytes second = track(cat({tempo(48, 250000), event(48, {0x91, 61, 2}), end_of_track()}));
	const MidiFile midi = parsed(cat({header(1, 2, 96), first, second}));
	REQUIRE(midi.events.size() == 2);
	// 48 ticks at 120 BPM (0.25 s) and 48 at 240 BPM (0.125 s), for both tracks.
	CHECK(midi.events[0].time == doctest::Approx(0.375));
	CHECK(midi.events[1].time == doctest::Approx(0.375));
	CHECK(midi.events[0].number == 60);
	CHECK(midi.events[1].number == 61);
}

TEST_CASE("running status for every channel message kind, and data decoding") {
	const Bytes body = cat({
			event(0, {0xB0, 64, 127}),	  // sustain down
			event(0, {64, 0}),			  // running: sustain up
			event(0, {0xC5, 7}),		  // program change, one data byte
			event(0, {9}),				  // running program change
			event(0, {0xE1, 0x00, 0x40}), // pitch bend centre
			event(0, {0x7F, 0x7F}),		  // running: top
			event(0, {0x00, 0x00}),		  // running: bottom
			event(0, {0xD2, 99}),		  // channel pressure
			event(0, {0xA3, 60, 45}),	  // poly pressure
			end_of_track(),
	});
	const MidiFile midi = parsed(cat({header(0, 1, 480), track(body)}));
	REQUIRE(midi.events.size() == 9);
	CHECK(midi.events[0] == Event::control(0, 0, 64, 127));
	CHECK(midi.events[1] == Event::control(0, 0, 64, 0));
	CHECK(midi.events[2].type == EventType::ProgramChange);
	CHECK(midi.events[2].channel == 5);
	CHECK(midi.events[2].number == 7);
	CHECK(midi.events[3].number == 9);
	CHECK(midi.events[4].type == EventType::PitchBend);
	CHECK(midi.events[4].bend == 0);
	CHECK(midi.events[5].bend == 8191);
	CHECK(midi.events[6].bend == -8192);
	CHECK(midi.events[7].type == EventType::ChannelPressure);
	CHECK(midi.events[7].value == 99);
	CHECK(midi.events[8].type == EventType::PolyPressure);
	CHECK(midi.events[8].number == 60);
	CHECK(midi.events[8].value == 45);
}

TEST_CASE("sysex, escapes, other meta events and unknown chunks are skipped") {
	const Bytes body = cat({
			event(0, {0x90, 60, 100}),
			event(0, {0xF0, 0x05, 0x7E, 0x7F, 0x09, 0x01, 0xF7}), // GM on
			event(0, {0xF7, 0x02, 0xF3, 0x01}),					  // escape: raw bytes, even status bytes, skipped
			event(0, {0xFF, 0x03, 0x04, 'L', 'e', 'a', 'd'}),	  // track name
			event(0, {0xFF, 0x7F, 0x00}),						  // empty sequencer-specific
			event(96, {60, 0}),									  // running status survives sysex and meta
			end_of_track(),
			Bytes{0x00, 0x90, 0x40}, // after the end of track: ignored
	});
	const Bytes alien = cat({{'X', 'Y', 'Z', 'W'}, u32(3), {1, 2, 3}});
	const MidiFile midi = parsed(cat({header(0, 1, 96), alien, track(body)}));
	REQUIRE(midi.events.size() == 2);
	CHECK(midi.events[1] == Event::note_off(0.5, 0, 60));
}

TEST_CASE("a header longer than 6 bytes has its extra bytes skipped") {
	const Bytes long_header = cat({{'M', 'T', 'h', 'd'}, u32(8), u16(0), u16(1), u16(96), {0xAA, 0xBB}});
	const MidiFile midi = parsed(cat({long_header, track(cat({event(96, {0x90, 1, 1}), end_of_track()}))}));
	REQUIRE(midi.events.size() == 1);
	CHECK(midi.events[0].time == doctest::Approx(0.5));
}

TEST_CASE("SMPTE division: ticks are fractions of a second, tempo events move no notes") {
	// -25 frames a second, 40 ticks a frame: 1000 ticks a second.
	const uint16_t division = uint16_t((uint8_t(-25) << 8) | 40);
	const Bytes body = cat({tempo(0, 250000), event(500, {0x90, 60, 100}), event(1500, {60, 0}), end_of_track()});
	const MidiFile midi = parsed(cat({header(0, 1, division), track(body)}));
	CHECK(midi.ticks_per_quarter == 0);
	CHECK(midi.smpte_frames_per_second == 25);
	CHECK(midi.smpte_ticks_per_frame == 40);
	REQUIRE(midi.events.size() == 2);
	CHECK(midi.events[0].time == doctest::Approx(0.5));
	CHECK(midi.events[1].time == doctest::Approx(2.0));
	// The tempo still sets the beat: a quarter note every 0.25 s.
	CHECK(midi.tempo_map.beats_per_minute_at(1.0) == doctest::Approx(240.0));
	CHECK(midi.tempo_map.seconds_at_beat(4) == doctest::Approx(1.0));
}

TEST_CASE("29.97 drop-frame SMPTE division") {
	const uint16_t division = uint16_t((uint8_t(-29) << 8) | 100);
	const MidiFile midi =
			parsed(cat({header(0, 1, division), track(cat({event(2997, {0x90, 1, 1}), end_of_track()}))}));
	CHECK(midi.events[0].time == doctest::Approx(2997.0 / (30000.0 / 1001.0 * 100.0)));
}

TEST_CASE("malformed tempo and time signature events are skipped and counted, not fatal") {
	const Bytes body = cat({
			event(0, {0xFF, 0x51, 0x03, 0x00, 0x00, 0x00}),	 // tempo 0
			event(0, {0xFF, 0x51, 0x02, 0x07, 0xA1}),		 // tempo of the wrong length
			event(0, {0xFF, 0x58, 0x04, 0x00, 0x02, 24, 8}), // numerator 0
			event(0, {0xFF, 0x58, 0x04, 0x03, 0x09, 24, 8}), // denominator 2^9
			event(96, {0x90, 60, 100}),
			end_of_track(),
	});
	const MidiFile midi = parsed(cat({header(0, 1, 96), track(body)}));
	CHECK(midi.ignored_meta_events == 4);
	CHECK(midi.events[0].time == doctest::Approx(0.5));
	CHECK(midi.tempo_map.time_signature_at(0).numerator == 4);
}

TEST_CASE("a four-byte delta time is read in full") {
	// 0x0FFFFFFF ticks at 32767 ticks a quarter, 120 BPM.
	const MidiFile midi =
			parsed(cat({header(0, 1, 32767), track(cat({event(0x0FFFFFFF, {0x90, 60, 100}), end_of_track()}))}));
	CHECK(midi.events[0].time == doctest::Approx(0x0FFFFFFF / 32767.0 * 0.5));
}

// --- bad files: each refused with the offset of what is wrong --------------------------------------
// A file's first track chunk starts at byte 14, its length field at 18 and its data at 22.

TEST_CASE("refused: empty, not MIDI, truncated header, short header length") {
	check_refused({}, 0, "empty");
	check_refused({'R', 'I', 'F', 'F', 0, 0, 0, 0}, 0, "not a Standard MIDI File");
	check_refused({'M', 'T', 'h'}, 3, "ends inside the MThd header");
	check_refused({'M', 'T', 'h', 'd', 0, 0}, 6, "ends inside the MThd header");
	check_refused({'M', 'T', 'h', 'd', 0, 0, 0, 6, 0, 0}, 10, "ends inside the MThd header");
	check_refused(cat({{'M', 'T', 'h', 'd'}, u32(4), u16(0), u16(1)}), 4, "shorter than 6");
	// A header length of 4 GB does not wrap around.
	check_refused(cat({{'M', 'T', 'h', 'd'}, u32(0xFFFFFFFF), u16(0), u16(1), u16(96)}), 14, "ends inside the MThd");
}

TEST_CASE("refused: zero tracks, unsupported formats and divisions") {
	const Bytes one_track = track(end_of_track());
	check_refused(cat({header(1, 0, 96)}), 10, "declares no tracks");
	check_refused(cat({header(2, 1, 96), one_track}), 8, "format 2");
	check_refused(cat({header(7, 1, 96), one_track}), 8, "unknown format 7");
	check_refused(cat({header(0, 2, 96), one_track, one_track}), 10, "format 0 file must have one track");
	check_refused(cat({header(0, 1, 0), one_track}), 12, "division of 0");
	check_refused(cat({header(0, 1, uint16_t((uint8_t(-23) << 8) | 40)), one_track}), 12, "SMPTE division with 23");
	check_refused(cat({header(0, 1, uint16_t(uint8_t(-25) << 8)), one_track}), 13, "0 ticks a frame");
}

TEST_CASE("refused: missing tracks and truncated or overlong chunks") {
	const Bytes good = track(cat({event(0, {0x90, 60, 1}), end_of_track()}));
	check_refused(cat({header(1, 2, 96), good}), 14 + good.size(), "ends after 1 of 2 tracks");
	check_refused(cat({header(0, 1, 96), {'M', 'T', 'r', 'k', 0, 0}}), 14, "inside a chunk header");
	// Truncated track: the chunk says 10 bytes, 4 are there.
	check_refused(cat({header(0, 1, 96), {'M', 'T', 'r', 'k'}, u32(10), {0x00, 0xFF, 0x2F, 0x00}}), 18,
			"chunk length 10 runs past the end of the file (4 bytes left)");
	// Length overflow: 0xFFFFFFFF would wrap a 32-bit offset.
	check_refused(cat({header(0, 1, 96), {'M', 'T', 'r', 'k'}, u32(0xFFFFFFFF), {0x00, 0xFF, 0x2F, 0x00}}), 18,
			"chunk length 4294967295 runs past the end");
	// An alien chunk with a bad length is caught too.
	check_refused(cat({header(0, 1, 96), {'J', 'U', 'N', 'K'}, u32(100), {1, 2}}), 18, "chunk length 100");
}

TEST_CASE("refused: a track that ends inside an event or without an end of track") {
	auto file = [](const Bytes &body) { return cat({header(0, 1, 96), track(body)}); };
	check_refused(file({0x00, 0x90, 0x3C}), 25, "ends inside a channel message");
	check_refused(file({0x81}), 23, "ends inside a delta time");
	check_refused(file({0x00}), 23, "after a delta time");
	check_refused(file({0x00, 0xFF}), 24, "inside a meta event");
	check_refused(file({0x00, 0x90, 0x3C, 0x64}), 26, "track 0 ends without an end-of-track event");
	// The end of track must come before the chunk ends, not after it in the next chunk's bytes.
	const Bytes cut = cat({header(1, 2, 96), track({0x00, 0x90, 0x3C, 0x64}), track(end_of_track())});
	check_refused(cut, 26, "track 0 ends without an end-of-track event");
}

TEST_CASE("refused: huge variable-length quantities and lengths past the end") {
	auto file = [](const Bytes &body) { return cat({header(0, 1, 96), track(body)}); };
	check_refused(file({0xFF, 0xFF, 0xFF, 0xFF, 0x7F, 0x90, 60, 1, 0, 0xFF, 0x2F, 0}), 22,
			"delta time is longer than 4 bytes");
	check_refused(file({0x00, 0xFF, 0x01, 0x8F, 0xFF, 0xFF, 0xFF, 0x7F}), 25, "meta event length is longer than 4");
	check_refused(file({0x00, 0xFF, 0x01, 0xFF, 0xFF, 0xFF, 0x7F, 0x00, 0xFF, 0x2F, 0x00}), 25,
			"meta event length 268435455 runs past the end of the track (4 bytes left)");
	check_refused(file({0x00, 0xF0, 0x20, 0x01, 0x00, 0xFF, 0x2F, 0x00}), 24, "sysex length 32 runs past");
}

TEST_CASE("refused: bytes that cannot be where they are") {
	auto file = [](const Bytes &body) { return cat({header(0, 1, 96), track(body)}); };
	check_refused(file({0x00, 0x3C, 0x64, 0x00, 0xFF, 0x2F, 0x00}), 23, "data byte 0x3C with no running status");
	check_refused(file({0x00, 0x90, 0x3C, 0x90, 0x00, 0xFF, 0x2F, 0x00}), 25, "status byte 0x90 where a data byte");
	check_refused(file({0x00, 0xF8, 0x00, 0xFF, 0x2F, 0x00}), 23, "status 0xF8 cannot appear");
	check_refused(file({0x00, 0xF2, 0x01, 0x02, 0x00, 0xFF, 0x2F, 0x00}), 23, "status 0xF2 cannot appear");
}

TEST_CASE("refused: a file lasting longer than the cap") {
	// 1 tick a quarter at 16.7 s a quarter: 0x0FFFFFFF ticks is over 140 years.
	const Bytes body = cat({tempo(0, 0xFFFFFF), end_of_track(0x0FFFFFFF)});
	check_refused(cat({header(0, 1, 1), track(body)}), 22 + 7 + 4, "hours a MIDI file may last");
}

TEST_CASE("refused: a buffer over the size cap, before reading it") {
	Bytes huge(max_smf_bytes + 1, 0);
	check_refused(huge, 0, "more than the");
}

TEST_CASE("read_smf_file reads a file from disk and reports a missing one") {
	const SmfResult missing = read_smf_file("/nonexistent/cadenza.mid");
	REQUIRE_FALSE(missing.ok());
	CHECK(missing.error.message.find("cannot open /nonexistent/cadenza.mid") != std::string::npos);

	const std::string path = (std::filesystem::temp_directory_path() / "cadenza_test_midi_smf_read.mid").string();
	const Bytes bytes = cat({header(0, 1, 96), track(cat({event(96, {0x90, 60, 100}), end_of_track()}))});
	{
		FILE *out = std::fopen(path.c_str(), "wb");
		REQUIRE(out);
		std::fwrite(bytes.data(), 1, bytes.size(), out);
		std::fclose(out);
	}
	const SmfResult read = read_smf_file(path);
	std::remove(path.c_str());
	REQUIRE(read.ok());
	REQUIRE(read.file->events.size() == 1);
	CHECK(read.file->events[0].time == doctest::Approx(0.5));
}
