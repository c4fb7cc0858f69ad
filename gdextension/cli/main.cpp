// cadenza-cli: the command line of Cadenza's core, what the training pipeline calls.
//
//   cadenza-cli features IN --out OUT [--fps N] [--delta causal|centred] [--format npy|csv]
//                        [--beats-from-onsets] [--quiet]
//   cadenza-cli gestures IN [--out OUT.csv] [--positions OUT.npy] [--profile NAME|FILE]
//                        [--model PATH | --no-model] [--rate N] ...
//   cadenza-cli model MODEL.onnx FEATURES.npy --out JOINTS.npy
//
// `features` writes the feature frames of the audio or MIDI file IN to OUT (.npy with
// OUT.schema.json beside it, or CSV), computed by the same feature engine the Godot node runs.
// `gestures` plays those frames through the node's own performance (core/performance: the
// procedural gestures and the learned model, timed as the node and its bake time them) and writes
// every joint's offset, and the canonical skeleton's joint positions, at each pose's time (audio onsets
// put back where they were heard, as the node does for a stream it analyses ahead).
// `model` runs a learned model (models/FORMAT.md) through the C++ runtime over a features file.
// MIDI is analysed from its notes; to analyse how a MIDI file sounds, render it to WAV first
// (build/tools/cadenza-render on the build machine).
//
// Each command is in its own file (commands.h); they read their arguments the one way
// parse_arguments() does (arguments.h), and the input file with analyse_input() (input_analysis.h).
#include "cli/commands.h"
#include "cli/report.h"

#include <cstdio>
#include <string_view>

int main(int argc, char **argv) {
	using namespace cadenza::cli;
	const std::string_view command = argc >= 2 ? argv[1] : "";
	// The arguments after the command's name.
	const int rest = argc - 2;
	char **after = argv + 2;
	if (command == "features") {
		return features_command(rest, after);
	}
	if (command == "gestures") {
		return gestures_command(argv[0], rest, after);
	}
	if (command == "model") {
		return model_command(rest, after);
	}
	if (command == "--help" || command == "-h") {
		std::fputs(usage_text, stdout);
		return exit_success;
	}
	return usage(argc < 2 ? "no command" : "unknown command");
}
