// A learned gesture model (models/FORMAT.md) run by onnxruntime, one feature frame at a time.
//
// Loading checks everything the format promises (inputs, outputs, shapes, metadata, channels,
// joints, rest pose) and refuses a model that breaks a rule with a message naming it. After
// loading, a step copies the model's channels out of the frame into a buffer bound to the
// session once, runs it and carries the recurrent state; Cadenza allocates nothing per step.
#pragma once

#include "core/body/canonical_body.h"
#include "core/features/feature_schema.h"
#include "core/gestures/body_offsets.h"

#include <array>
#include <memory>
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
	// On failure returns null and says why in `error`.
	static std::unique_ptr<GestureModel> load_file(const std::string &path, std::string *error);
	static std::unique_ptr<GestureModel> load_memory(const void *data, size_t size, std::string *error);
	~GestureModel();

	const ModelInfo &info() const { return info_; }
	// Runs one frame and returns the predicted joints (hip-centred metres). If the model fails or
	// predicts a non-finite value, returns the rest pose, keeps the state it had and sets failed().
	const JointPositions &step(const features::Frame &frame);
	// Zero state: the start of a performance.
	void reset();
	// Why the latest step failed; empty while steps succeed.
	const std::string &failure() const { return failure_; }

private:
	struct Session;
	GestureModel(std::unique_ptr<Session> session, ModelInfo info);

	std::unique_ptr<Session> session_;
	ModelInfo info_;
	JointPositions joints_{};
	std::string failure_;
};

} // namespace cadenza::model
