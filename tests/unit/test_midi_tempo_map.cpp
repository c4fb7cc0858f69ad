// The tempo map: ticks to seconds across tempo changes, and where the time signature puts beats.
#include "core/midi/tempo_map.h"

#include <doctest/doctest.h>

using namespace cadenza::midi;

TEST_CASE("the default map is 120 BPM in 4/4") {
	const TempoMap map;
	CHECK(map.seconds_at_tick(480) == doctest::Approx(0.5));
	CHECK(map.beats_at_seconds(1.25) == doctest::Approx(2.5));
	CHECK(map.beats_per_minute_at(10.0) == doctest::Approx(120.0));
	CHECK(map.seconds_at_beat(3) == doctest::Approx(1.5));
	CHECK(map.time_signature_at(0).numerator == 4);
	CHECK(map.time_signature_at(0).denominator == 4);
	CHECK_FALSE(map.timecode_division());
}

TEST_CASE("tempo changes: unsorted input, the last at one tick wins, seconds accumulate") {
	// 100 ticks a quarter: 120 BPM to tick 200 (1 s), 60 BPM to tick 300 (+1 s), then 240 BPM.
	const TempoMap map(100, {{300, 250000}, {200, 999999}, {200, 1000000}, {0, 500000}}, {});
	REQUIRE(map.tempo_changes().size() == 3);
	CHECK(map.tempo_changes()[1].microseconds_per_quarter == 1000000);
	CHECK(map.tempo_changes()[1].seconds == doctest::Approx(1.0));
	CHECK(map.tempo_changes()[2].seconds == doctest::Approx(2.0));
	CHECK(map.seconds_at_tick(250) == doctest::Approx(1.5));
	CHECK(map.seconds_at_tick(400) == doctest::Approx(2.25));
	CHECK(map.quarters_at_seconds(2.25) == doctest::Approx(4.0));
	CHECK(map.beats_per_minute_at(0.5) == doctest::Approx(120.0));
	CHECK(map.beats_per_minute_at(1.5) == doctest::Approx(60.0));
	CHECK(map.beats_per_minute_at(3.0) == doctest::Approx(240.0));
	CHECK(map.tempo_changes()[2].quarter_notes_per_minute() == doctest::Approx(240.0));
}

TEST_CASE("invalid tempo and time signature entries are dropped") {
	const TempoMap map(96, {{0, 0}, {10, 0x1000000}}, {{0, 0, 4}, {0, 3, 5}, {-1, 3, 4}});
	CHECK(map.tempo_changes().size() == 1);
	CHECK(map.tempo_changes()[0].microseconds_per_quarter == default_microseconds_per_quarter);
	CHECK(map.time_signatures().size() == 1);
	CHECK(map.time_signatures()[0].numerator == 4);
}

TEST_CASE("the beat unit follows the time signature; compound metres beat in dotted notes") {
	auto beat_bpm = [](uint8_t numerator, uint8_t denominator) {
		return TempoMap(480, {}, {{0, numerator, denominator}}).beats_per_minute_at(0.0);
	};
	CHECK(beat_bpm(4, 4) == doctest::Approx(120.0));
	CHECK(beat_bpm(3, 4) == doctest::Approx(120.0));
	CHECK(beat_bpm(2, 2) == doctest::Approx(60.0)); // half notes
	CHECK(beat_bpm(6, 8) == doctest::Approx(80.0)); // dotted quarters
	CHECK(beat_bpm(12, 8) == doctest::Approx(80.0));
	CHECK(beat_bpm(9, 16) == doctest::Approx(160.0)); // dotted eighths
	CHECK(beat_bpm(3, 8) == doctest::Approx(240.0));  // simple: eighths
	CHECK(TimeSignature{0, 6, 8}.beats_per_bar() == 2);
	CHECK(TimeSignature{0, 7, 8}.beats_per_bar() == 7);
}

TEST_CASE("a time signature change starts a bar: the beat count restarts on an integer") {
	// 4/4 at 120 BPM, then 6/8 exactly on beat 4 (tick 4 * 480): no beat is skipped or doubled.
	const TempoMap on_beat(480, {}, {{0, 4, 4}, {4 * 480, 6, 8}});
	CHECK(on_beat.beats_at_seconds(2.0) == doctest::Approx(4.0));
	CHECK(on_beat.seconds_at_beat(5) == doctest::Approx(2.75)); // a dotted quarter later
	CHECK(on_beat.seconds_at_beat(3) == doctest::Approx(1.5));
	// A change half-way through beat 1 (an odd file): the next beat falls on the change.
	const TempoMap mid_beat(480, {}, {{0, 4, 4}, {720, 3, 4}});
	CHECK(mid_beat.beats_at_seconds(0.7) == doctest::Approx(1.4));
	CHECK(mid_beat.beats_at_seconds(0.75) == doctest::Approx(2.0));
	CHECK(mid_beat.beats_at_seconds(1.0) == doctest::Approx(2.5));
	CHECK(mid_beat.time_signature_at(1.0).numerator == 3);
	CHECK(mid_beat.time_signature_at(0.5).numerator == 4);
}

TEST_CASE("beats and seconds round-trip across tempo and metre changes") {
	const TempoMap map(96, {{0, 500000}, {300, 700000}, {777, 400000}}, {{0, 3, 4}, {480, 6, 8}, {960, 2, 2}});
	for (double t = 0.0; t < 20.0; t += 0.05) {
		CAPTURE(t);
		CHECK(map.seconds_at_beat(map.beats_at_seconds(t)) == doctest::Approx(t));
	}
	for (int beat = 0; beat < 30; ++beat) {
		CAPTURE(beat);
		CHECK(map.beats_at_seconds(map.seconds_at_beat(beat)) == doctest::Approx(beat));
	}
	double previous = -1.0;
	for (double t = 0.0; t < 20.0; t += 0.01) {
		const double beats = map.beats_at_seconds(t);
		CHECK(beats >= previous);
		previous = beats;
	}
}

TEST_CASE("before 0 s the first tempo is extended backwards") {
	const TempoMap map;
	CHECK(map.beats_at_seconds(-0.25) == doctest::Approx(-0.5));
	CHECK(map.seconds_at_tick(-480) == doctest::Approx(-0.5));
}

TEST_CASE("timecode maps: constant ticks, tempo sets quarter notes") {
	const TempoMap map = TempoMap::timecode(30, 10, {{0, 500000}, {600, 1000000}}, {});
	CHECK(map.timecode_division());
	CHECK(map.seconds_at_tick(300) == doctest::Approx(1.0));
	CHECK(map.seconds_at_tick(900) == doctest::Approx(3.0));
	CHECK(map.quarters_at_seconds(2.0) == doctest::Approx(4.0)); // 2 s at 120 BPM
	CHECK(map.quarters_at_seconds(3.0) == doctest::Approx(5.0)); // then 1 s at 60 BPM
	CHECK(map.beats_per_minute_at(2.5) == doctest::Approx(60.0));
}
