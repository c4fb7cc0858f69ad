#include "core/model/onnxruntime_library.h"

#define ORT_API_MANUAL_INIT
#include <onnxruntime_cxx_api.h>
#undef ORT_API_MANUAL_INIT

#include <dlfcn.h>

#include <mutex>

namespace cadenza::model {

const OrtApi *onnxruntime(std::string *error) {
	static std::once_flag opened;
	static const OrtApi *api = nullptr;
	static std::string problem;
	std::call_once(opened, [] {
		// CADENZA_ONNXRUNTIME_LIBRARY: the soname SConstruct found at build time.
		void *library = dlopen(CADENZA_ONNXRUNTIME_LIBRARY, RTLD_NOW | RTLD_GLOBAL);
		if (!library) {
			problem = std::string("cannot open onnxruntime (" CADENZA_ONNXRUNTIME_LIBRARY "): ") + dlerror();
			return;
		}
		using GetApiBase = const OrtApiBase *(*)();
		const auto get_api_base = reinterpret_cast<GetApiBase>(dlsym(library, "OrtGetApiBase"));
		const OrtApi *found = get_api_base ? get_api_base()->GetApi(ORT_API_VERSION) : nullptr;
		if (!found) {
			problem = "onnxruntime (" CADENZA_ONNXRUNTIME_LIBRARY ") is older than the API this build needs (version " +
					  std::to_string(ORT_API_VERSION) + ")";
			return;
		}
		Ort::InitApi(found);
		api = found;
	});
	if (!api && error) {
		*error = problem;
	}
	return api;
}

} // namespace cadenza::model
