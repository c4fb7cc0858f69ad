// A MIDI file's tempo map: how its ticks become seconds, and where its beats fall.
//
// Ticks map to seconds piecewise linearly between tempo changes. Beats are the time signature's:
// one beat per denominator note (a quarter in 4/4, a half in 2/2), except in compound metres
// (6/8, 9/8, 12/8, ...), whose felt beat is the dotted note of three denominator notes. Each time
// signature change starts a bar, so the beat count restarts on an integer there. Without any time
// signature the file is 4/4; without any tempo event it is 120 quarter notes a minute (the SMF
// default).
//
// With SMPTE division ticks are fixed fractions of a second and tempo events move no notes; they
// still say how long a quarter note is, which is all the beat grid needs.
#pragma once

#include <cstdint>
#include <vector>

namespace cadenza::midi {

inline constexpr uint32_t default_microseconds_per_quarter = 500000; // 120 BPM

struct TempoChange {
	int64_t tick = 0;
	uint32_t microseconds_per_quarter = default_microseconds_per_quarter; // 1..0xFFFFFF
	double seconds = 0.0;												  // filled in by TempoMap

	double quarter_notes_per_minute() const { return 60e6 / microseconds_per_quarter; }
};

struct TimeSignature {
	int64_t tick = 0;
	uint8_t numerator = 4;
	uint8_t denominator = 4; // the note value itself (4 = quarter), a power of two 1..64
	double seconds = 0.0;	 // filled in by TempoMap

	bool compound() const { return numerator > 3 && numerator % 3 == 0 && denominator >= 8; }
	double quarters_per_beat() const { return (compound() ? 3.0 : 1.0) * 4.0 / denominator; }
	int beats_per_bar() const { return compound() ? numerator / 3 : numerator; }
};

class TempoMap {
public:
	// 120 BPM in 4/4, 480 ticks to the quarter note.
	TempoMap() : TempoMap(480, {}, {}) {}
	// Metrical division: `ticks_per_quarter` (1..32767). Changes need not be sorted; of several at
	// one tick the last given wins. Invalid entries (tempo 0, denominator not a power of two up to
	// 64, numerator 0) are dropped.
	TempoMap(int ticks_per_quarter, std::vector<TempoChange> tempos, std::vector<TimeSignature> meters);
	// SMPTE division: `frames_per_second` is 24, 25, 29 (29.97 drop-frame) or 30.
	static TempoMap timecode(int frames_per_second, int ticks_per_frame, std::vector<TempoChange> tempos,
			std::vector<TimeSignature> meters);

	double seconds_at_tick(int64_t tick) const;
	// Position in quarter notes and in beats (an integer at every beat) at a time in seconds.
	// Before 0 s the first tempo and metre are extended backwards.
	double quarters_at_seconds(double seconds) const;
	double beats_at_seconds(double seconds) const;
	double seconds_at_beat(double beat) const;
	// Beats (of the time signature's beat unit) per minute at a time.
	double beats_per_minute_at(double seconds) const;
	const TimeSignature &time_signature_at(double seconds) const;

	bool timecode_division() const { return timecode_; }
	const std::vector<TempoChange> &tempo_changes() const { return tempos_; }
	const std::vector<TimeSignature> &time_signatures() const { return meters_; }

private:
	// From its first tick on: seconds = seconds + ticks * seconds_scale / tick_divisor, and likewise
	// for quarters. Kept as a ratio so a time that is a whole number of ticks comes out as the
	// correctly rounded double (one division), which a frame time of equal value then equals.
	struct TempoSegment {
		int64_t tick;
		double seconds, quarters;
		double seconds_scale, quarters_scale, tick_divisor;
	};
	struct MeterSegment {
		double quarters, beats, quarters_per_beat;
	};

	TempoMap(bool timecode, double timecode_ticks_per_second, int ticks_per_quarter, std::vector<TempoChange> tempos,
			std::vector<TimeSignature> meters);
	const TempoSegment &segment_at_tick(int64_t tick) const;
	const TempoSegment &segment_at_seconds(double seconds) const;
	double quarters_at_tick(int64_t tick) const;
	double seconds_at_quarters(double quarters) const;

	bool timecode_ = false;
	std::vector<TempoChange> tempos_;		   // sorted, one per tick, the first at tick 0
	std::vector<TimeSignature> meters_;		   // likewise
	std::vector<TempoSegment> tempo_segments_; // parallel to tempos_
	std::vector<MeterSegment> meter_segments_; // parallel to meters_
};

} // namespace cadenza::midi
