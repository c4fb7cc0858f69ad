// The feature frames of a command's input file: a MIDI file analysed from its notes
// (core/midi/symbolic_analyzer.h), any other file as audio (audio_file.h), with what the
// schema says about them.
#pragma once

#include "cli/feature_writer.h"
#include "cli/input_options.h"

#include <string>
#include <vector>

namespace cadenza::cli {

// Whether `path` is a Standard MIDI File (it begins with "MThd").
bool is_midi_file(const std::string &path);

// Where the frames of audio flag its onsets: on the frame where the analyser can tell (as a live
// stream is analysed), or put back on the frame where they were heard (OnsetRealigner, as the node
// does for a file known whole, a stream it analyses ahead).
enum class OnsetFrames { WhenFlagged, WhenHeard };

// The feature frames of the input, audio or MIDI, and how long it lasts (a MIDI file to its last
// end of track, audio to its last sample); false after saying why it cannot.
bool analyse_input(const InputOptions &o, OnsetFrames onsets, std::vector<features::Frame> *frames,
		FeatureMetadata *metadata, double *length_seconds);

} // namespace cadenza::cli
