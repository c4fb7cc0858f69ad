#include "cli/report.h"

#include <cstdio>

namespace cadenza::cli {

const char usage_text[] =
		"usage: cadenza-cli features IN --out OUT [--fps N] [--delta causal|centred] [--format npy|csv]\n"
		"                            [--beats-from-onsets] [--quiet]\n"
		"  IN      a WAV file, a Standard MIDI File, or any audio ffmpeg decodes (FLAC, OGG, MP3, ...;\n"
		"          needs ffmpeg on the PATH)\n"
		"  --out   where to write: OUT.npy (with OUT.schema.json) or OUT.csv\n"
		"  --fps   feature frames per second (default 100)\n"
		"  --delta MFCC deltas: causal (default, no look-ahead) or centred (the thesis's, 2 frames ahead)\n"
		"  --format npy or csv (default: from OUT's extension, else npy)\n"
		"  --beats-from-onsets  MIDI only: beats from the notes' timing, not the file's tempo map (for\n"
		"          performances recorded without a click, whose map says nothing about the music)\n"
		"\n"
		"usage: cadenza-cli gestures IN [--out OUT.csv] [--positions OUT.npy] [--profile NAME|FILE]\n"
		"                            [--model PATH | --no-model] [--rate N] and the options above\n"
		"  the node's gestures to IN, as its bake makes them (the procedural gestures and the learned\n"
		"  model), at every pose's time k / rate s\n"
		"  --out       per joint a rotation vector in degrees (x: forward pitch, y: turn left, z: tilt\n"
		"              right) and the root's displacement in cm, as CSV\n"
		"  --positions the 14 joints' positions on Cadenza's canonical skeleton (1.75 m), posed as the\n"
		"              node poses it: a float32 .npy, poses x 42 (14 joints, x y z), metres\n"
		"  --profile   a preset (still, normal, exaggerated, rhythmic; default normal) or a profile file\n"
		"  --model     the learned model (default: the shipped models/default.onnx); --no-model: none\n"
		"  --rate      poses per second, like a bake's fps (default: one for every feature frame)\n"
		"\n"
		"usage: cadenza-cli model MODEL.onnx FEATURES.npy --out JOINTS.npy\n"
		"  a learned model's predicted joints (frames x 42: 14 joints, x y z, hip-centred metres) for a\n"
		"  features file from `cadenza-cli features` (its schema file beside it)\n";

int usage(const std::string &problem) {
	std::fprintf(stderr, "cadenza-cli: %s\n%s", problem.c_str(), usage_text);
	return exit_usage;
}

int fail(const std::string &why) {
	std::fprintf(stderr, "cadenza-cli: %s\n", why.c_str());
	return exit_failure;
}

} // namespace cadenza::cli
