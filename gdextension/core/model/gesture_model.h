// A learned gesture model (models/FORMAT.md) run by onnxruntime, one feature frame at a time for
// any number of characters, in one batched run.
//
// Loading checks everything the format promises (model_format_check.h) and refuses a model that
// breaks a rule with a message naming it. Each character has its own recurrent state. A step
// copies the characters' channels and states into buffers that onnxruntime reads in place (tensors
// made over them once per batch size, when the number of characters changes), runs the session
// once and copies the new states back; Cadenza allocates nothing per step.
#pragma once

#include "core/body/canonical_body.h"
#include "core/features/feature_schema.h"
#include "core/gestures/body_offsets.h"

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace cadenza::model {

using JointPositions = std::array<Vec3, body::joint_count>;

struct ModelInfo {
	std::string name, description, licence;
	int frame_rate = 0;
	std::vector<features::Channel> channels; // what `features` holds, in order
	int state_size = 0;
	JointPositions rest_pose{}; // the model's neutral pose, hip-centred metres
};

// A prediction as offsets from the model's rest pose: what the gesture mix takes (body/pose_rotations.h).
gestures::BodyOffsets learned_offsets(const ModelInfo &info, const JointPositions &joints);

class GestureModel {
public:
	// On failure returns null and says why in `error`. The model starts with one character. Every
	// GestureModel of one file's bytes shares one onnxruntime session, made by the first.
	static std::unique_ptr<GestureModel> load_file(const std::string &path, std::string *error);
	static std::unique_ptr<GestureModel> load_memory(const void *data, size_t size, std::string *error);
	~GestureModel();

	const ModelInfo &info() const { return info_; }
	// The file's bytes, which tell two loads of one model from two models.
	const std::string &bytes() const;

	// Room for `count` characters; those already there keep their state, new ones start at the
	// rest pose. Allocates: call it when characters come and go, not per frame.
	void set_characters(int count);
	int characters() const { return static_cast<int>(states_.size() / static_cast<size_t>(info_.state_size)); }

	// One frame for each listed character (distinct, each < characters()), all in one run: then
	// joints(characters[k]) is the prediction from frames[k]. A character whose prediction or state
	// is not finite, or whose joints leave `joint_bound`, gets the rest pose and starts over from it
	// (its state is zeroed); failure() says so.
	void step(std::span<const int> characters, std::span<const features::Frame *const> frames);
	const JointPositions &joints(int character) const { return joints_[static_cast<size_t>(character)]; }
	// Character 0 alone (the command line, baking): its prediction.
	const JointPositions &step(const features::Frame &frame);

	// Zero state, the rest pose: the start of a performance, for one character or all of them.
	void reset(int character);
	void reset();
	// Why the latest step went wrong for a character since its reset; empty while it succeeds.
	const std::string &failure(int character = 0) const { return failures_[static_cast<size_t>(character)]; }

	// A predicted joint coordinate beyond this many metres from the hips is a model out of control.
	static constexpr float joint_bound = 4.0f;

private:
	struct Session;
	GestureModel(std::unique_ptr<Session> session, ModelInfo info);

	std::unique_ptr<Session> session_;
	ModelInfo info_;
	std::vector<float> states_; // characters x state_size, each row a character's carried state
	std::vector<JointPositions> joints_;
	std::vector<std::string> failures_;
};

} // namespace cadenza::model
