// cadenza-cli: the command line of Cadenza's core, what the training pipeline calls.
//
//   cadenza-cli features IN --out OUT [--fps N] [--delta causal|centred] [--format npy|csv]
//                        [--beats-from-onsets] [--quiet]
//   cadenza-cli gestures IN --out OUT.csv [--profile NAME|FILE] [--fps N] ...
//
// `features` writes the feature frames of the audio or MIDI file IN to OUT (.npy with
// OUT.schema.json beside it, or CSV), computed by the same feature engine the Godot node runs.
// `gestures` runs the procedural gestures on those frames and writes every joint's offset per frame
// (audio onsets put back where they were heard, as the node does for a stream it analyses ahead).
//   cadenza-cli model MODEL.onnx FEATURES.npy --out JOINTS.npy
// runs a learned model (models/FORMAT.md) through the C++ runtime over a features file.
// MIDI is analysed from its notes; to analyse how a MIDI file sounds, render it to WAV first
// (build/tools/cadenza-render on the build machine).
#include "cli/audio_file.h"
#include "cli/feature_writer.h"
#include "core/features/onset_realign.h"
#include "core/gestures/gesture_engine.h"
#include "core/midi/smf_reader.h"
#include "core/midi/symbolic_analyzer.h"
#include "core/model/gesture_model.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

namespace {

using namespace cadenza;

constexpr const char *usage_text =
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
		"usage: cadenza-cli gestures IN --out OUT.csv [--profile NAME|FILE] and the options above\n"
		"  the procedural gestures' offsets for every frame of IN: per joint, a rotation vector in\n"
		"  degrees (x: forward pitch, y: turn left, z: tilt right), and the root's displacement in cm\n"
		"  --profile a preset (still, normal, exaggerated, rhythmic; default normal) or a profile file\n"
		"\n"
		"usage: cadenza-cli model MODEL.onnx FEATURES.npy --out JOINTS.npy\n"
		"  a learned model's predicted joints (frames x 42: 14 joints, x y z, hip-centred metres) for a\n"
		"  features file from `cadenza-cli features` (its schema file beside it)\n";

int usage(const char *problem) {
	std::fprintf(stderr, "cadenza-cli: %s\n%s", problem, usage_text);
	return 2;
}

bool ends_with(const std::string &s, const char *suffix) {
	const size_t n = std::strlen(suffix);
	return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

bool is_midi_file(const std::string &path) {
	std::ifstream in(path, std::ios::binary);
	char magic[4] = {};
	return in.read(magic, 4) && std::memcmp(magic, "MThd", 4) == 0;
}

// The frames of a MIDI file, from its notes.
bool analyse_midi(const std::string &path, int64_t fps, bool beats_from_onsets, std::vector<features::Frame> *frames,
		cli::FeatureMetadata *metadata, std::string *error) {
	midi::SmfResult smf = midi::read_smf_file(path);
	if (!smf.ok()) {
		*error = "'" + path + "' is not a readable MIDI file: " + smf.error.describe();
		return false;
	}
	metadata->source_kind = "midi";
	midi::SymbolicConfig config;
	config.frame_rate = static_cast<int>(fps);
	config.beats_from_onsets = beats_from_onsets;
	*frames = midi::analyze_file(*smf.file, config);
	metadata->provided = midi::SymbolicAnalyzer::provided_channels();
	return true;
}

class ProgressBar {
public:
	explicit ProgressBar(bool enabled) : enabled_(enabled) {}
	void show(double fraction) {
		const int percent = static_cast<int>(fraction * 100.0);
		if (!enabled_ || percent == shown_) {
			return;
		}
		shown_ = percent;
		const int filled = percent * 30 / 100;
		std::fprintf(stderr, "\r[%.*s%*s] %3d%%", filled, "##############################", 30 - filled, "", percent);
		std::fflush(stderr);
	}
	void done() {
		if (enabled_ && shown_ >= 0) {
			std::fputc('\n', stderr);
		}
	}

private:
	bool enabled_;
	int shown_ = -1;
};

struct Options {
	std::string in, out, format, profile = "normal";
	long fps = 100;
	features::DeltaMode delta = features::DeltaMode::Causal;
	bool quiet = false, beats_from_onsets = false;
};

// Returns 0 when the options are good, else the exit status after saying what is wrong.
int parse_options(int argc, char **argv, bool gestures, Options *options) {
	Options &o = *options;
	for (int i = 0; i < argc; ++i) {
		const std::string arg = argv[i];
		auto value = [&]() -> const char * { return i + 1 < argc ? argv[++i] : nullptr; };
		if (arg == "--out") {
			const char *v = value();
			if (!v) {
				return usage("--out needs a path");
			}
			o.out = v;
		} else if (arg == "--fps") {
			const char *v = value();
			char *end = nullptr;
			o.fps = v ? std::strtol(v, &end, 10) : 0;
			if (!v || *end != '\0' || o.fps < 1 || o.fps > 1000) {
				return usage("--fps needs a whole number from 1 to 1000");
			}
		} else if (arg == "--delta") {
			const char *v = value();
			if (v && std::strcmp(v, "causal") == 0) {
				o.delta = features::DeltaMode::Causal;
			} else if (v && std::strcmp(v, "centred") == 0) {
				o.delta = features::DeltaMode::Centred;
			} else {
				return usage("--delta is causal or centred");
			}
		} else if (arg == "--format" && !gestures) {
			const char *v = value();
			if (!v || (std::strcmp(v, "npy") != 0 && std::strcmp(v, "csv") != 0)) {
				return usage("--format is npy or csv");
			}
			o.format = v;
		} else if (arg == "--profile" && gestures) {
			const char *v = value();
			if (!v) {
				return usage("--profile needs a preset name or a file");
			}
			o.profile = v;
		} else if (arg == "--quiet") {
			o.quiet = true;
		} else if (arg == "--beats-from-onsets") {
			o.beats_from_onsets = true;
		} else if (!arg.empty() && arg[0] == '-') {
			return usage(("unknown option " + arg).c_str());
		} else if (o.in.empty()) {
			o.in = arg;
		} else {
			return usage("more than one input");
		}
	}
	if (o.in.empty() || o.out.empty()) {
		return usage(gestures ? "gestures needs IN and --out OUT" : "features needs IN and --out OUT");
	}
	if (o.beats_from_onsets && !is_midi_file(o.in)) {
		return usage("--beats-from-onsets is for MIDI input");
	}
	if (o.format.empty()) {
		o.format = ends_with(o.out, ".csv") ? "csv" : "npy";
	}
	return 0;
}

// The feature frames of the input, audio or MIDI; on failure says why and returns false.
// With `onsets_when_heard` (the gestures of a file, known whole as a stream the node plays is),
// audio onsets are put back on the frame where they were heard (OnsetRealigner).
bool analyse_input(const Options &o, std::vector<features::Frame> *frames, cli::FeatureMetadata *metadata,
		bool onsets_when_heard = false) {
	metadata->source = o.in;
	metadata->frame_rate = o.fps;
	metadata->delta = o.delta == features::DeltaMode::Centred ? "centred" : "causal";
	std::string error;
	if (is_midi_file(o.in)) {
		if (!analyse_midi(o.in, o.fps, o.beats_from_onsets, frames, metadata, &error)) {
			std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
			return false;
		}
		return true;
	}
	ProgressBar bar(!o.quiet && isatty(STDERR_FILENO));
	cli::AudioFileSummary summary;
	const bool read = cli::analyse_audio_file(
			o.in, o.fps, o.delta, [&](const features::Frame &f) { frames->push_back(f); },
			[&](double fraction) { bar.show(fraction); }, &summary, &error);
	bar.done();
	if (!read) {
		std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
		return false;
	}
	if (onsets_when_heard) {
		features::OnsetRealigner realigner(
				static_cast<int>(std::lround(summary.onset_delay_seconds * static_cast<double>(o.fps))));
		std::vector<features::Frame> heard;
		heard.reserve(frames->size());
		auto keep = [&](const features::Frame &f) { heard.push_back(f); };
		for (const features::Frame &f : *frames) {
			realigner.push(f, keep);
		}
		realigner.flush(keep);
		*frames = std::move(heard);
	}
	if (summary.sanitized_samples > 0) {
		std::fprintf(stderr, "cadenza-cli: warning: %lld NaN or infinite samples in '%s' were read as silence\n",
				static_cast<long long>(summary.sanitized_samples), o.in.c_str());
	}
	metadata->source_kind = "audio";
	metadata->sample_rate = summary.sample_rate;
	metadata->lookahead_frames = o.delta == features::DeltaMode::Centred ? 2 : 0;
	metadata->window_seconds = summary.window_seconds;
	metadata->analysis_rate = summary.analysis_rate;
	metadata->filter_delay_seconds = summary.filter_delay_seconds;
	metadata->provided.set();
	return true;
}

int features_command(int argc, char **argv) {
	Options o;
	if (const int status = parse_options(argc, argv, false, &o)) {
		return status;
	}
	std::vector<features::Frame> frames;
	cli::FeatureMetadata metadata;
	if (!analyse_input(o, &frames, &metadata)) {
		return 1;
	}
	std::string error;
	bool written = false;
	if (o.format == "csv") {
		written = cli::write_csv(o.out, frames, &error);
	} else {
		// The schema first: features never stand without the description of their columns.
		const std::string schema = cli::schema_path_for(o.out);
		written = cli::write_schema(schema, metadata, static_cast<int64_t>(frames.size()), &error);
		if (written && !cli::write_npy(o.out, frames, &error)) {
			std::remove(schema.c_str());
			written = false;
		}
	}
	if (!written) {
		std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
		return 1;
	}
	if (!o.quiet) {
		std::fprintf(stderr, "cadenza-cli: %lld frames (%.2f s, %s) of %s -> %s\n",
				static_cast<long long>(frames.size()), static_cast<double>(frames.size()) / static_cast<double>(o.fps),
				metadata.source_kind.c_str(), o.in.c_str(), o.out.c_str());
	}
	return 0;
}

// A preset's name, or a profile file.
std::optional<gestures::GestureProfile> load_profile(const std::string &name_or_path, std::string *error) {
	if (auto profile = gestures::preset(name_or_path)) {
		return profile;
	}
	std::ifstream in(name_or_path, std::ios::binary);
	if (!in) {
		*error = "'" + name_or_path + "' is neither a preset (" + gestures::preset_list() + ") nor a readable file";
		return std::nullopt;
	}
	const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
	auto profile = gestures::profile_from_text(text, error);
	if (!profile) {
		*error = "'" + name_or_path + "', " + *error;
	}
	return profile;
}

int gestures_command(int argc, char **argv) {
	Options o;
	if (const int status = parse_options(argc, argv, true, &o)) {
		return status;
	}
	std::string error;
	const auto profile = load_profile(o.profile, &error);
	if (!profile) {
		std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
		return 1;
	}
	std::vector<features::Frame> frames;
	cli::FeatureMetadata metadata;
	if (!analyse_input(o, &frames, &metadata, true)) {
		return 1;
	}
	gestures::GestureEngine engine(static_cast<double>(o.fps), *profile);
	engine.set_performance_length(static_cast<double>(frames.size()) / static_cast<double>(o.fps));
	std::vector<gestures::BodyOffsets> poses;
	poses.reserve(frames.size());
	for (const features::Frame &frame : frames) {
		engine.step(frame);
		poses.push_back(engine.offsets());
	}
	if (!cli::write_gesture_csv(o.out, frames, poses, &error)) {
		std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
		return 1;
	}
	if (!o.quiet) {
		std::fprintf(stderr, "cadenza-cli: gestures (%s) for %lld frames of %s -> %s\n", o.profile.c_str(),
				static_cast<long long>(frames.size()), o.in.c_str(), o.out.c_str());
	}
	return 0;
}

// The number after `"key": ` in a schema file's text, or -1.
long long schema_number(const std::string &text, const std::string &key) {
	const size_t at = text.find("\"" + key + "\": ");
	return at == std::string::npos ? -1 : std::atoll(text.c_str() + at + key.size() + 4);
}

int model_command(int argc, char **argv) {
	std::string model_path, features_path, out;
	for (int i = 0; i < argc; ++i) {
		const std::string arg = argv[i];
		if (arg == "--out" && i + 1 < argc) {
			out = argv[++i];
		} else if (!arg.empty() && arg[0] == '-') {
			return usage(("unknown option " + arg).c_str());
		} else if (model_path.empty()) {
			model_path = arg;
		} else if (features_path.empty()) {
			features_path = arg;
		} else {
			return usage("model takes MODEL and FEATURES");
		}
	}
	if (model_path.empty() || features_path.empty() || out.empty()) {
		return usage("model needs MODEL, FEATURES and --out OUT");
	}
	std::string error;
	auto model = model::GestureModel::load_file(model_path, &error);
	if (!model) {
		std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
		return 1;
	}
	const std::string schema_path = cli::schema_path_for(features_path);
	std::ifstream schema_file(schema_path);
	const std::string schema((std::istreambuf_iterator<char>(schema_file)), std::istreambuf_iterator<char>());
	const long long schema_version = schema_number(schema, "schema_version"),
					rate = schema_number(schema, "frame_rate");
	if (schema_version != features::schema_version || rate != model->info().frame_rate) {
		std::fprintf(stderr,
				"cadenza-cli: '%s' says schema %lld at %lld frames/s; the model needs schema %d at %d frames/s "
				"(recompute the features with cadenza-cli features --fps %d)\n",
				schema_path.c_str(), schema_version, rate, features::schema_version, model->info().frame_rate,
				model->info().frame_rate);
		return 1;
	}
	std::vector<features::Frame> frames;
	if (!cli::read_npy(features_path, rate, &frames, &error)) {
		std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
		return 1;
	}
	std::vector<float> joints;
	joints.reserve(frames.size() * 3 * body::joint_count);
	for (const features::Frame &frame : frames) {
		for (const Vec3 &joint : model->step(frame)) {
			joints.insert(joints.end(), {joint.x, joint.y, joint.z});
		}
	}
	if (!model->failure().empty()) {
		std::fprintf(stderr, "cadenza-cli: warning: the model failed (%s); those frames hold its rest pose\n",
				model->failure().c_str());
	}
	if (!cli::write_npy_matrix(out, static_cast<int64_t>(frames.size()), 3 * body::joint_count, joints, &error)) {
		std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
		return 1;
	}
	return 0;
}

} // namespace

int main(int argc, char **argv) {
	if (argc >= 2 && std::strcmp(argv[1], "features") == 0) {
		return features_command(argc - 2, argv + 2);
	}
	if (argc >= 2 && std::strcmp(argv[1], "gestures") == 0) {
		return gestures_command(argc - 2, argv + 2);
	}
	if (argc >= 2 && std::strcmp(argv[1], "model") == 0) {
		return model_command(argc - 2, argv + 2);
	}
	if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
		std::fputs(usage_text, stdout);
		return 0;
	}
	return usage(argc < 2 ? "no command" : "unknown command");
}
