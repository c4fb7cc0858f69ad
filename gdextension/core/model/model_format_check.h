// The rules of models/FORMAT.md, checked on an onnxruntime session of a model file: its inputs and
// outputs with their types and shapes, then its metadata (format and schema versions, channels,
// frame rate, joints, rest pose). A file that breaks a rule is refused with a message naming it.
#pragma once

#include "core/model/gesture_model.h"

#include <string>

namespace Ort {
struct Session;
} // namespace Ort

namespace cadenza::model {

// A prediction's numbers: x, y and z of each canonical joint.
inline constexpr int joint_coordinates = 3 * body::joint_count;

// Why `session` breaks the format, or "" with `info` filled from it. Throws what onnxruntime throws
// reading the session.
std::string check_model_format(const Ort::Session &session, ModelInfo *info);

} // namespace cadenza::model
