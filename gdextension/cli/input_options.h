// The options of the commands that analyse an input file (`features`, `gestures`): the file, the
// frame rate, the MFCC deltas' timing, the beats of MIDI and the progress bar.
#pragma once

#include "cli/arguments.h"
#include "core/features/audio_analyzer.h"

#include <initializer_list>
#include <string>
#include <vector>

namespace cadenza::cli {

struct InputOptions {
	static constexpr long default_frame_rate = 100;
	static constexpr long max_frame_rate = 1000;

	std::string in;
	long fps = default_frame_rate;
	features::DeltaMode delta = features::DeltaMode::Causal;
	bool quiet = false, beats_from_onsets = false;
};

// The options every command that reads an input takes, and `own`.
std::vector<OptionSpec> with_input_options(std::initializer_list<OptionSpec> own);

// The input options of parsed arguments (the input is the first positional); false after saying
// what is wrong.
bool input_options(const Arguments &a, InputOptions *o);

} // namespace cadenza::cli
