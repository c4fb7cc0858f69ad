#include "cli/commands.h"
#include "cli/feature_writer.h"
#include "cli/input_analysis.h"
#include "cli/report.h"
#include "core/body/retarget.h"
#include "core/model/gesture_model.h"
#include "core/performance/performance_stepper.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cadenza::cli {

namespace {

constexpr const char *default_profile = "normal";
constexpr long max_pose_rate = 1000;					// poses per second
constexpr int position_columns = 3 * body::joint_count; // x y z of every joint

struct GesturesOptions {
	InputOptions input;
	long rate = 0;			   // poses per second
	std::string out;		   // the offsets' CSV, or empty
	std::string positions_out; // the canonical joint positions' .npy, or empty
	std::string profile;	   // a preset's name or a profile file
	bool use_model = true;
	std::string model_path;
};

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

// The options of `gestures`; exit_success, or exit_usage after saying what is wrong.
int gestures_options(const char *program, int argc, char **argv, GesturesOptions *o) {
	Arguments a;
	if (const int status = parse_arguments("gestures", argc, argv,
				with_input_options({{"--out", "a path"}, {"--positions", "a path"},
						{"--profile", "a preset name or a file"}, {"--model", "a path"}, {"--no-model", nullptr},
						{"--rate", "a whole number from 1 to 1000"}}),
				{"IN"}, &a)) {
		return status;
	}
	if (!input_options(a, &o->input) || !whole_number(a, "--rate", 1, max_pose_rate, o->input.fps, &o->rate)) {
		return exit_usage;
	}
	o->out = a.get("--out");
	o->positions_out = a.get("--positions");
	if (o->out.empty() && o->positions_out.empty()) {
		return usage("gestures needs IN and --out OUT.csv or --positions OUT.npy");
	}
	if (a.has("--model") && a.has("--no-model")) {
		return usage("--model and --no-model: one or the other");
	}
	o->profile = a.get("--profile", default_profile);
	o->use_model = !a.has("--no-model");
	o->model_path = o->use_model ? a.get("--model", shipped_model(program)) : "";
	return exit_success;
}

// The learned model at o.model_path, stepping at the input's frame rate; false after saying why not.
bool load_model(const GesturesOptions &o, std::unique_ptr<model::GestureModel> *model) {
	std::string error;
	*model = model::GestureModel::load_file(o.model_path, &error);
	if (!*model) {
		fail(error + " (--no-model for the procedural gestures alone)");
		return false;
	}
	if ((*model)->info().frame_rate != o.input.fps) {
		std::fprintf(stderr, "cadenza-cli: '%s' steps at %d frames/s, not the --fps %ld asked for\n",
				o.model_path.c_str(), (*model)->info().frame_rate, o.input.fps);
		return false;
	}
	return true;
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

// What a bake of the gestures made: each pose, and its canonical joint positions in rows of
// position_columns.
struct Bake {
	std::vector<GesturePose> poses;
	std::vector<float> positions;
};

// The node's bake: a pose every 1 / rate s of the music, from 0 to its length.
Bake bake(performance::PerformanceStepper &stepper, const performance::FrameList &source, double length, long rate) {
	const auto count = static_cast<int64_t>(std::floor(length * static_cast<double>(rate))) + 1;
	Bake made;
	made.poses.reserve(static_cast<size_t>(count));
	made.positions.reserve(static_cast<size_t>(count) * position_columns);
	for (int64_t k = 0; k < count; ++k) {
		const double t = static_cast<double>(k) / static_cast<double>(rate);
		stepper.advance_to(t, source);
		made.poses.push_back({t, stepper.last_frame(), stepper.pose()});
		for (const Vec3 &joint : canonical_positions(made.poses.back().offsets)) {
			made.positions.insert(made.positions.end(), {joint.x, joint.y, joint.z});
		}
	}
	return made;
}

// The bake to the files asked for; false with why in `error`.
bool write_bake(const GesturesOptions &o, const Bake &made, std::string *error) {
	const auto count = static_cast<int64_t>(made.poses.size());
	return (o.out.empty() || write_gesture_csv(o.out, made.poses, error)) &&
		   (o.positions_out.empty() ||
				   write_npy_matrix(o.positions_out, count, position_columns, made.positions, error));
}

} // namespace

int gestures_command(const char *program, int argc, char **argv) {
	GesturesOptions o;
	if (const int status = gestures_options(program, argc, argv, &o)) {
		return status;
	}
	std::string error;
	const auto profile = load_profile(o.profile, &error);
	if (!profile) {
		return fail(error);
	}
	std::unique_ptr<model::GestureModel> model;
	if (o.use_model && !load_model(o, &model)) {
		return exit_failure;
	}
	std::vector<features::Frame> frames;
	FeatureMetadata metadata;
	double length = 0.0;
	if (!analyse_input(o.input, OnsetFrames::WhenHeard, &frames, &metadata, &length)) {
		return exit_failure;
	}
	performance::PerformanceStepper stepper(o.input.fps, *profile);
	stepper.set_length(length);
	stepper.set_model(std::move(model));
	const performance::FrameList source(std::move(frames));
	const Bake made = bake(stepper, source, length, o.rate);
	if (const std::string failure = stepper.model_failure(); !failure.empty()) {
		std::fprintf(stderr, "cadenza-cli: warning: the model failed (%s); it then predicted its rest pose\n",
				failure.c_str());
	}
	if (!write_bake(o, made, &error)) {
		return fail(error);
	}
	if (!o.input.quiet) {
		std::fprintf(stderr, "cadenza-cli: gestures (%s, %s) for %lld poses of %s -> %s\n", o.profile.c_str(),
				stepper.has_model() ? "with the model" : "procedural", static_cast<long long>(made.poses.size()),
				o.input.in.c_str(), (o.out.empty() ? o.positions_out : o.out).c_str());
	}
	return exit_success;
}

} // namespace cadenza::cli
