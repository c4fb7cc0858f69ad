// onnxruntime, opened at run time rather than linked.
//
// Godot opens extensions with RTLD_DEEPBIND. Linked into the extension, onnxruntime's own
// dependency libonnx would then bind std::cerr to libstdc++'s copy instead of the executable's
// initialised one and crash on its first message (seen in Godot 4.6.3: a segfault in
// onnx::RegisterOnnxOperatorSetSchema). Opened with dlopen and RTLD_GLOBAL, its symbols resolve
// as in any program. Every binary of the project loads it this one way.
#pragma once

#include <string>

struct OrtApi;

namespace cadenza::model {

// The onnxruntime API, opening the library on first use; null (with why in `error`) if it cannot.
const OrtApi *onnxruntime(std::string *error);

} // namespace cadenza::model
