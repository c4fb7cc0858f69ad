#include "cli/arguments.h"
#include "cli/commands.h"
#include "cli/feature_writer.h"
#include "cli/report.h"
#include "cli/schema_reader.h"
#include "core/model/gesture_model.h"

#include <cstdio>
#include <string>
#include <vector>

namespace cadenza::cli {

namespace {

constexpr int joint_columns = 3 * body::joint_count; // x y z of every joint

// Whether the schema beside `features_path` describes frames `model` takes; false after saying why
// not. `frame_rate` gets the frame rate the schema says.
bool schema_fits(const std::string &features_path, const model::GestureModel &model, long long *frame_rate) {
	const std::string schema_path = schema_path_for(features_path);
	const SchemaSummary schema = read_schema(schema_path);
	*frame_rate = schema.frame_rate;
	if (schema.schema_version != features::schema_version || schema.frame_rate != model.info().frame_rate) {
		std::fprintf(stderr,
				"cadenza-cli: '%s' says schema %lld at %lld frames/s; the model needs schema %d at %d frames/s "
				"(recompute the features with cadenza-cli features --fps %d)\n",
				schema_path.c_str(), schema.schema_version, schema.frame_rate, features::schema_version,
				model.info().frame_rate, model.info().frame_rate);
		return false;
	}
	return true;
}

// The model's joints for each frame, in rows of joint_columns.
std::vector<float> predicted_joints(model::GestureModel &model, const std::vector<features::Frame> &frames) {
	std::vector<float> joints;
	joints.reserve(frames.size() * joint_columns);
	for (const features::Frame &frame : frames) {
		for (const Vec3 &joint : model.step(frame)) {
			joints.insert(joints.end(), {joint.x, joint.y, joint.z});
		}
	}
	return joints;
}

} // namespace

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
		return fail(error);
	}
	long long rate = 0;
	if (!schema_fits(features_path, *model, &rate)) {
		return exit_failure;
	}
	std::vector<features::Frame> frames;
	if (!read_npy(features_path, rate, &frames, &error)) {
		return fail(error);
	}
	const std::vector<float> joints = predicted_joints(*model, frames);
	if (!model->failure().empty()) {
		std::fprintf(stderr, "cadenza-cli: warning: the model failed (%s); those frames hold its rest pose\n",
				model->failure().c_str());
	}
	if (!write_npy_matrix(out, static_cast<int64_t>(frames.size()), joint_columns, joints, &error)) {
		return fail(error);
	}
	return exit_success;
}

} // namespace cadenza::cli
