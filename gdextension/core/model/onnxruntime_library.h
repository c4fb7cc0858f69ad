// onnxruntime, opened at run time from the folder of the binary that uses it, rather than linked.
//
// The build copies onnxruntime's official library (CADENZA_ONNXRUNTIME_LIBRARY: its file name per
// platform) beside the extension, the CLI and the tests, and a Godot export copies it beside the
// game (the .gdextension's [dependencies]), so the library found is always the one shipped, never
// whatever the system has. Linux and macOS find that folder with dladdr on a function of this
// module, Windows with GetModuleHandleExW and GetModuleFileNameW, and open the library by its
// full path (Windows: LoadLibraryExW, so the DLLs it needs are looked for in its folder first).
//
// Opened with dlopen and RTLD_GLOBAL, not linked: Godot opens extensions with RTLD_DEEPBIND, and
// Debian's onnxruntime linked in bound std::cerr to a second, uninitialised libstdc++ copy and
// crashed on its first message (Godot 4.6.3: onnx::RegisterOnnxOperatorSetSchema). Every binary of
// the project loads it this one way.
#pragma once

#include <string>

struct OrtApi;

namespace cadenza::model {

// The onnxruntime API, opening the library on first use; null (with why in `error`) if it cannot.
const OrtApi *onnxruntime(std::string *error);

} // namespace cadenza::model
