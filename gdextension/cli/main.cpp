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
// (build/tools/cadenza-render on the build machine). Every command reads its arguments the one way
// parse_arguments() does.
#include "cli/audio_file.h"
#include "cli/feature_writer.h"
#include "core/body/retarget.h"
#include "core/features/onset_realign.h"
#include "core/midi/smf_reader.h"
#include "core/midi/symbolic_analyzer.h"
#include "core/model/gesture_model.h"
#include "core/performance/performance_stepper.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <map>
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

int usage(const char *problem) {
	std::fprintf(stderr, "cadenza-cli: %s\n%s", problem, usage_text);
	return 2;
}

// One option a command takes: its name, and what its value is (null for a flag).
struct OptionSpec {
	const char *name;
	const char *value;
};

// A command line as parse_arguments() read it.
struct Arguments {
	std::vector<std::string> positional;
	std::map<std::string, std::string> options; // a flag's value is empty

	bool has(const char *name) const { return options.count(name) > 0; }
	std::string get(const char *name, const std::string &otherwise = {}) const {
		const auto found = options.find(name);
		return found == options.end() ? otherwise : found->second;
	}
};

// Reads a command's arguments: the options in `specs` (each at most once), and `positional`, the
// arguments it needs in order. Returns 0, or the exit status after saying what is wrong.
int parse_arguments(const char *command, int argc, char **argv, const std::vector<OptionSpec> &specs,
		std::initializer_list<const char *> positional, Arguments *out) {
	for (int i = 0; i < argc; ++i) {
		const std::string arg = argv[i];
		if (arg.empty() || arg[0] != '-') {
			if (out->positional.size() == positional.size()) {
				return usage((std::string(command) + " takes " + std::to_string(positional.size()) +
							  (positional.size() == 1 ? " input" : " inputs") + ", not more")
								.c_str());
			}
			out->positional.push_back(arg);
			continue;
		}
		const auto spec = std::find_if(specs.begin(), specs.end(), [&](const OptionSpec &s) { return arg == s.name; });
		if (spec == specs.end()) {
			return usage(("unknown option " + arg + " for " + command).c_str());
		}
		if (spec->value && i + 1 >= argc) {
			return usage((arg + " needs " + spec->value).c_str());
		}
		out->options[arg] = spec->value ? argv[++i] : "";
	}
	if (out->positional.size() < positional.size()) {
		std::string needs = std::string(command) + " needs";
		for (const char *name : positional) {
			needs += std::string(" ") + name;
		}
		return usage((needs + " and its options").c_str());
	}
	return 0;
}

// A whole number option from `low` to `high`, or `otherwise` when it is not given; false after
// saying what is wrong.
bool whole_number(const Arguments &a, const char *name, long low, long high, long otherwise, long *value) {
	*value = otherwise;
	if (!a.has(name)) {
		return true;
	}
	const std::string text = a.get(name);
	char *end = nullptr;
	*value = std::strtol(text.c_str(), &end, 10);
	if (text.empty() || *end != '\0' || *value < low || *value > high) {
		usage((std::string(name) + " needs a whole number from " + std::to_string(low) + " to " + std::to_string(high))
						.c_str());
		return false;
	}
	return true;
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
		cli::FeatureMetadata *metadata, double *length_seconds, std::string *error) {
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
	*length_seconds = smf.file->duration;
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

// What `features` and `gestures` read their input with.
struct InputOptions {
	std::string in;
	long fps = 100;
	features::DeltaMode delta = features::DeltaMode::Causal;
	bool quiet = false, beats_from_onsets = false;
};

// The options every command that reads an input takes, and `own`.
std::vector<OptionSpec> with_input_options(std::initializer_list<OptionSpec> own) {
	std::vector<OptionSpec> all(own);
	all.insert(all.end(), {{"--fps", "a whole number from 1 to 1000"}, {"--delta", "causal or centred"},
								  {"--beats-from-onsets", nullptr}, {"--quiet", nullptr}});
	return all;
}

// The input options of parsed arguments; false after saying what is wrong.
bool input_options(const Arguments &a, InputOptions *o) {
	o->in = a.positional[0];
	if (!whole_number(a, "--fps", 1, 1000, 100, &o->fps)) {
		return false;
	}
	const std::string delta = a.get("--delta", "causal");
	if (delta != "causal" && delta != "centred") {
		usage("--delta is causal or centred");
		return false;
	}
	o->delta = delta == "centred" ? features::DeltaMode::Centred : features::DeltaMode::Causal;
	o->quiet = a.has("--quiet");
	o->beats_from_onsets = a.has("--beats-from-onsets");
	if (o->beats_from_onsets && !is_midi_file(o->in)) {
		usage("--beats-from-onsets is for MIDI input");
		return false;
	}
	return true;
}

// The feature frames of the input, audio or MIDI, and how long it lasts (a MIDI file to its last
// end of track, audio to its last sample); on failure says why and returns false. With
// `onsets_when_heard` (the gestures of a file, known whole as a stream the node plays is), audio
// onsets are put back on the frame where they were heard (OnsetRealigner).
bool analyse_input(const InputOptions &o, std::vector<features::Frame> *frames, cli::FeatureMetadata *metadata,
		double *length_seconds, bool onsets_when_heard = false) {
	metadata->source = o.in;
	metadata->frame_rate = o.fps;
	metadata->delta = o.delta == features::DeltaMode::Centred ? "centred" : "causal";
	std::string error;
	if (is_midi_file(o.in)) {
		if (!analyse_midi(o.in, o.fps, o.beats_from_onsets, frames, metadata, length_seconds, &error)) {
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
	*length_seconds = static_cast<double>(summary.samples) / static_cast<double>(summary.sample_rate);
	metadata->sample_rate = summary.sample_rate;
	metadata->lookahead_frames = o.delta == features::DeltaMode::Centred ? 2 : 0;
	metadata->window_seconds = summary.window_seconds;
	metadata->analysis_rate = summary.analysis_rate;
	metadata->filter_delay_seconds = summary.filter_delay_seconds;
	metadata->provided.set();
	return true;
}

int features_command(int argc, char **argv) {
	Arguments a;
	if (const int status = parse_arguments("features", argc, argv,
				with_input_options({{"--out", "a path"}, {"--format", "npy or csv"}}), {"IN"}, &a)) {
		return status;
	}
	InputOptions o;
	if (!input_options(a, &o)) {
		return 2;
	}
	const std::string out = a.get("--out");
	const std::string format = a.get("--format", ends_with(out, ".csv") ? "csv" : "npy");
	if (out.empty()) {
		return usage("features needs IN and --out OUT");
	}
	if (format != "npy" && format != "csv") {
		return usage("--format is npy or csv");
	}
	std::vector<features::Frame> frames;
	cli::FeatureMetadata metadata;
	double length = 0.0;
	if (!analyse_input(o, &frames, &metadata, &length)) {
		return 1;
	}
	std::string error;
	bool written = false;
	if (format == "csv") {
		written = cli::write_csv(out, frames, &error);
	} else {
		// The schema first: features never stand without the description of their columns.
		const std::string schema = cli::schema_path_for(out);
		written = cli::write_schema(schema, metadata, static_cast<int64_t>(frames.size()), &error);
		if (written && !cli::write_npy(out, frames, &error)) {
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
				metadata.source_kind.c_str(), o.in.c_str(), out.c_str());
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

// The shipped model, found from the program's own path as the build lays it out
// (build/<target>/cadenza-cli beside models/ of the repository).
std::string shipped_model(const char *program) {
	std::filesystem::path path(program);
#ifdef __linux__
	std::error_code error;
	if (const auto exe = std::filesystem::read_symlink("/proc/self/exe", error); !error) {
		path = exe; // the kernel knows the file, also when it was found on the PATH
	}
#endif
	return (path.parent_path() / ".." / ".." / "models" / "default.onnx").lexically_normal().string();
}

// The joints of Cadenza's canonical skeleton (body::reference_height tall) turned by `offsets`, as
// the node turns the bones of CadenzaHumanoid's skeleton (SkeletonRetarget, whose rests there are
// the identity) and a bake's keys compose.
std::array<Vec3, body::joint_count> canonical_positions(const gestures::BodyOffsets &offsets) {
	std::array<Quat, body::joint_count> rotations;
	for (size_t j = 0; j < rotations.size(); ++j) {
		rotations[j] = body::offset_pose(Quat{}, Quat{}, offsets.rotation[j]);
	}
	return body::posed_positions(rotations, offsets.root_position);
}

int gestures_command(const char *program, int argc, char **argv) {
	Arguments a;
	if (const int status = parse_arguments("gestures", argc, argv,
				with_input_options({{"--out", "a path"}, {"--positions", "a path"},
						{"--profile", "a preset name or a file"}, {"--model", "a path"}, {"--no-model", nullptr},
						{"--rate", "a whole number from 1 to 1000"}}),
				{"IN"}, &a)) {
		return status;
	}
	InputOptions o;
	long rate = 0;
	if (!input_options(a, &o) || !whole_number(a, "--rate", 1, 1000, o.fps, &rate)) {
		return 2;
	}
	const std::string out = a.get("--out"), positions_out = a.get("--positions");
	if (out.empty() && positions_out.empty()) {
		return usage("gestures needs IN and --out OUT.csv or --positions OUT.npy");
	}
	if (a.has("--model") && a.has("--no-model")) {
		return usage("--model and --no-model: one or the other");
	}
	std::string error;
	const std::string profile_name = a.get("--profile", "normal");
	const auto profile = load_profile(profile_name, &error);
	if (!profile) {
		std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
		return 1;
	}
	std::unique_ptr<model::GestureModel> model;
	if (!a.has("--no-model")) {
		const std::string path = a.get("--model", shipped_model(program));
		model = model::GestureModel::load_file(path, &error);
		if (!model) {
			std::fprintf(stderr, "cadenza-cli: %s (--no-model for the procedural gestures alone)\n", error.c_str());
			return 1;
		}
		if (model->info().frame_rate != o.fps) {
			std::fprintf(stderr, "cadenza-cli: '%s' steps at %d frames/s, not the --fps %ld asked for\n", path.c_str(),
					model->info().frame_rate, o.fps);
			return 1;
		}
	}
	std::vector<features::Frame> frames;
	cli::FeatureMetadata metadata;
	double length = 0.0;
	if (!analyse_input(o, &frames, &metadata, &length, true)) {
		return 1;
	}
	// The node's bake: a pose every 1 / rate s of the music, from 0 to its length.
	performance::PerformanceStepper stepper(o.fps, *profile);
	stepper.set_length(length);
	stepper.set_model(std::move(model));
	const performance::FrameList source(std::move(frames));
	const auto count = static_cast<int64_t>(std::floor(length * static_cast<double>(rate))) + 1;
	std::vector<cli::GesturePose> poses;
	poses.reserve(static_cast<size_t>(count));
	std::vector<float> joints;
	joints.reserve(static_cast<size_t>(count) * 3 * body::joint_count);
	for (int64_t k = 0; k < count; ++k) {
		const double t = static_cast<double>(k) / static_cast<double>(rate);
		stepper.advance_to(t, source);
		poses.push_back({t, stepper.last_frame(), stepper.pose()});
		for (const Vec3 &joint : canonical_positions(poses.back().offsets)) {
			joints.insert(joints.end(), {joint.x, joint.y, joint.z});
		}
	}
	if (const std::string failure = stepper.model_failure(); !failure.empty()) {
		std::fprintf(stderr, "cadenza-cli: warning: the model failed (%s); it then predicted its rest pose\n",
				failure.c_str());
	}
	if ((!out.empty() && !cli::write_gesture_csv(out, poses, &error)) ||
			(!positions_out.empty() &&
					!cli::write_npy_matrix(positions_out, count, 3 * body::joint_count, joints, &error))) {
		std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
		return 1;
	}
	if (!o.quiet) {
		std::fprintf(stderr, "cadenza-cli: gestures (%s, %s) for %lld poses of %s -> %s\n", profile_name.c_str(),
				stepper.has_model() ? "with the model" : "procedural", static_cast<long long>(count), o.in.c_str(),
				(out.empty() ? positions_out : out).c_str());
	}
	return 0;
}

// The number after `"key": ` in a schema file's text, or -1.
long long schema_number(const std::string &text, const std::string &key) {
	const size_t at = text.find("\"" + key + "\": ");
	return at == std::string::npos ? -1 : std::atoll(text.c_str() + at + key.size() + 4);
}

int model_command(int argc, char **argv) {
	Arguments a;
	if (const int status = parse_arguments("model", argc, argv, {{"--out", "a path"}}, {"MODEL", "FEATURES"}, &a)) {
		return status;
	}
	const std::string &model_path = a.positional[0], &features_path = a.positional[1], out = a.get("--out");
	if (out.empty()) {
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
		return gestures_command(argv[0], argc - 2, argv + 2);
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
