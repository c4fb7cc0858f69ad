// Per-frame music features from MIDI, on the same frame clock and schema as the audio analysis, so a
// model or gesture reads a MIDI performance as it reads a recording.
//
// Frame k stands for time k / frame_rate and sees the events strictly before it (FrameClock's rule):
// a note at exactly 0.5 s shows on frame 51 at 100 frames/s. What each channel holds:
//
//  Pitch            the melody note (MIDI number = semitones): the highest held key, or when no key
//                   is held the highest note the pedal sustains; the drum channel (10) is left out.
//                   Held at the last melody note while nothing sounds (0 before the first note).
//  PitchConfidence,
//  Voiced           1 while a melody note sounds, else 0.
//  PitchChange      melody note minus that of the previous voiced frame (0 while it stays, while
//                   unvoiced, and on the first note), so a jump shows once, on the frame it happens.
//  Rms              velocity as level: a note's amplitude is (velocity / 127)^2, i.e.
//                   40 log10(velocity / 127) dB (the General MIDI / DLS curve, the one FluidSynth's
//                   default velocity modulator approximates), decaying by `note_decay_db_per_second`
//                   while it sounds and gone when it stops. Sounding notes add as powers, and the total
//                   is scaled so one velocity-127 note reads as a full-scale sine (0.707).
//  Loudness         20 log10(Rms), floored at -100 dB.
//  Envelope         Rms through the schema's slow follower (attack 50 ms, release 500 ms).
//  Onset            1 on a frame with at least one note-on.
//  OnsetStrength    the loudest of them, velocity / 127.
//  NoteDensity      onsets per second over the last 2 s; notes within 50 ms of an onset's first note
//                   are one onset (a chord, a grace note), as an audio onset detector hears them.
//  Beat             1 on the frame nearest a beat; BeatPhase 0 at a beat rising to 1 at the next.
//  Tempo            beats per minute; TempoConfidence 0..1.
//  BeatAccent       the loudest onset (velocity / 127) within 50 ms of the latest beat, as seen so far
//                   (a late note raises it on its frame); 0 before the first beat.
// Beats come from a tempo map when one is given (a file's: beats of its time signature, confidence 1)
// and otherwise, or with beats_from_onsets, from the inter-onset-interval tracker in ioi_beat_tracker.h
// (live playing: Tempo 0 and confidence 0 until it is sure).
//
// Live playing, as a player expects it: an event pushed without a time is stamped with the time of
// the latest frame computed, i.e. when it arrived on the frame clock the caller steps, to a frame.
// Sustain pedal (CC64) up releases the notes it holds; All Sound Off (CC120) silences the channel,
// All Notes Off (CC123) releases its keys (the pedal keeps them sounding, as on a piano), Reset All
// Controllers (CC121) lifts the pedal. A note-on for a key already down re-strikes it (the note-off
// before it was lost). A note sounding longer than `stuck_note_seconds` is released: its note-off
// was lost (a cable pulled, a device switched off), so it stops counting for level and melody.
//
// The MFCC channels, SpectralCentroid and SpectralFlux have no symbolic meaning here: they stay 0
// and provided_channels() leaves them out.
//
// Real-time: the analyzer is fixed-size; push(), apply() and next_frame() never allocate or lock
// (use_tempo_map copies the map once, outside the live path).
#pragma once

#include "core/features/feature_schema.h"
#include "core/features/frame_clock.h"
#include "core/midi/ioi_beat_tracker.h"
#include "core/midi/midi_event.h"
#include "core/midi/note_state.h"
#include "core/midi/tempo_map.h"

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace cadenza::midi {

struct MidiFile;

struct SymbolicConfig {
	int frame_rate = 100;				   // frames per second, 1..1000
	double note_decay_db_per_second = 6.0; // 0 for instruments that do not decay (organ)
	uint16_t pitch_channels = all_channels & ~(1u << percussion_channel);
	double chord_seconds = 0.05;
	double density_window_seconds = 2.0;
	double accent_window_seconds = 0.05;
	double stuck_note_seconds = 20.0; // longer than a player holds an organ chord
	// Beats from onsets even when a tempo map is given: for a file recorded without a click, whose
	// tempo map (often the default 120 BPM) says nothing about the music.
	bool beats_from_onsets = false;
	IoiTempoConfig tempo;
};

class SymbolicAnalyzer {
public:
	explicit SymbolicAnalyzer(const SymbolicConfig &config = {});

	static features::ChannelSet provided_channels();

	// Beats from this tempo map (a file's) instead of from onsets. Copies it: call before playback.
	void use_tempo_map(const TempoMap &map);

	// Live input: queued until the frame whose time passes the event's (an event stamped ahead
	// waits, and holds back those queued behind it). False when the queue is full (the event is
	// dropped and counted). A time that is not finite means it arrived now: it is stamped with the
	// latest frame's time (0 before the first frame) and applied on the next frame.
	bool push(const Event &event);
	uint64_t dropped_events() const { return queue_.dropped(); }
	// Offline input: applied now. Events come in time order, before next_frame_time(); a time
	// earlier than the previous event's, or not finite, is taken as the previous event's.
	void apply(const Event &event);

	int64_t next_frame_index() const { return next_frame_; }
	double next_frame_time() const { return clock_.time(next_frame_); }
	// Applies the queued events before the next frame's time and computes that frame.
	features::Frame next_frame();

	const NoteState &notes() const { return notes_; }

private:
	struct Onset {
		double time;
		float strength;
	};
	static constexpr size_t onset_history = 256; // onsets are >= chord_seconds apart: 12.8 s at 50 ms

	void note_onset(double time, float strength);
	float accent_near(double beat_time) const;
	void tempo_map_beats(features::Frame &frame, double time);
	void onset_beats(features::Frame &frame, double time);

	SymbolicConfig config_;
	features::FrameClock clock_;
	std::optional<TempoMap> tempo_map_;
	EventQueue<> queue_;
	NoteState notes_;
	IoiBeatTracker beat_tracker_;
	int64_t next_frame_ = 0;
	double last_event_time_ = 0.0;

	// This frame's note-ons.
	bool frame_onset_ = false;
	float frame_onset_strength_ = 0.0f;
	// Merged onsets, oldest first in a ring.
	std::array<Onset, onset_history> onsets_{};
	size_t onset_start_ = 0, onset_count_ = 0;

	int last_melody_note_ = -1;
	double envelope_ = 0.0;
	bool has_beat_ = false;
	double latest_beat_ = 0.0;
	float beat_accent_ = 0.0f;
};

// Frames 0 .. frame_count - 1 of events in time order.
std::vector<features::Frame> analyze_events(std::span<const Event> events, int64_t frame_count,
		const SymbolicConfig &config = {}, const TempoMap *tempo_map = nullptr);
// Every frame up to the file's end plus `tail_seconds`, with beats from the file's tempo map.
std::vector<features::Frame> analyze_file(
		const MidiFile &file, const SymbolicConfig &config = {}, double tail_seconds = 0.0);

} // namespace cadenza::midi
