// MidiRenderer: a MIDI file made into an AudioStreamWAV with FluidSynth and the system's General
// MIDI soundfont, so a scene can play (and a MusicGestureModifier3D follow) a user's MIDI file.
#pragma once

#include "binding/class_db.h"

namespace cadenza {

class MidiRenderer : public gd::Extension<MidiRenderer, gd::RefCounted> {
public:
	static constexpr const char *class_name = "MidiRenderer";
	static void bind_members(gd::ClassBinder<MidiRenderer> &b);

	// Null, with an error naming the cause, when the file or the soundfont cannot be used.
	static gd::Ref<gd::AudioStreamWAV> render_file(const gd::String &path, const gd::String &soundfont);
};

} // namespace cadenza
