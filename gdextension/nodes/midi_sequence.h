// MidiSequence: a Standard MIDI File's events for scripts, each with its time in seconds and as the
// InputEventMIDI a live instrument would send, so a scene can play a file live (the addon's
// midi_file_player.gd) and see what the core's offline analysis makes of the same notes, which
// MusicGestureModifier3D bakes.
#pragma once

#include "binding/class_db.h"
#include "core/features/feature_schema.h"
#include "core/midi/smf_reader.h"

#include <vector>

namespace cadenza {

class MidiSequence : public gd::Extension<MidiSequence, gd::RefCounted> {
public:
	static constexpr const char *class_name = "MidiSequence";
	static void bind_members(gd::ClassBinder<MidiSequence> &b);

	// Reads the file; on failure says why, leaves the sequence empty and returns the error.
	gd::Error load(const gd::String &path);
	int64_t get_event_count() const;
	double get_duration() const;
	double get_event_time(int64_t index) const;
	gd::Ref<gd::InputEventMIDI> get_event(int64_t index) const;
	// The feature frames of the whole file, as MusicGestureModifier3D.get_features() names them.
	gd::Array analyze(int64_t frame_rate, bool use_tempo_map) const;
	// The same frames, for the core (frame_rate 1..1000, checked by the caller).
	std::vector<features::Frame> frames(int64_t frame_rate, bool use_tempo_map) const;

private:
	bool check_index(int64_t index, const char *method) const;

	midi::MidiFile file_; // empty until a file loads
};

} // namespace cadenza
