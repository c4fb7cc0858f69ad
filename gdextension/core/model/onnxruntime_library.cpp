#include "core/model/onnxruntime_library.h"

#define ORT_API_MANUAL_INIT
#include <onnxruntime_cxx_api.h>
#undef ORT_API_MANUAL_INIT

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#include <unistd.h>
#endif

#include <mutex>

namespace cadenza::model {

namespace {

using GetApiBase = const OrtApiBase *(*)();

#ifdef _WIN32

std::string utf8(const std::wstring &text) {
	const int size =
			WideCharToMultiByte(CP_UTF8, 0, text.data(), static_cast<int>(text.size()), nullptr, 0, nullptr, nullptr);
	std::string out(static_cast<size_t>(size), '\0');
	WideCharToMultiByte(CP_UTF8, 0, text.data(), static_cast<int>(text.size()), out.data(), size, nullptr, nullptr);
	return out;
}

// The entry point of the onnxruntime beside this module, or null with why in `problem`.
GetApiBase open_beside_this_module(std::string *problem) {
	HMODULE self = nullptr;
	if (!GetModuleHandleExW(GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
				reinterpret_cast<LPCWSTR>(&onnxruntime), &self)) {
		*problem = "cannot find the folder of this module (error " + std::to_string(GetLastError()) + ")";
		return nullptr;
	}
	std::wstring path(MAX_PATH, L'\0');
	for (;;) {
		const DWORD length = GetModuleFileNameW(self, path.data(), static_cast<DWORD>(path.size()));
		if (length == 0) {
			*problem = "cannot find the folder of this module (error " + std::to_string(GetLastError()) + ")";
			return nullptr;
		}
		if (length < path.size()) {
			path.resize(length);
			break;
		}
		path.resize(path.size() * 2);
	}
	path.resize(path.find_last_of(L"\\/") + 1);
	path += L"" CADENZA_ONNXRUNTIME_LIBRARY;
	HMODULE library = LoadLibraryExW(path.c_str(), nullptr, LOAD_WITH_ALTERED_SEARCH_PATH);
	if (!library) {
		const DWORD code = GetLastError();
		*problem = "cannot open onnxruntime (" + utf8(path) + "): error " + std::to_string(code) +
				   (code == ERROR_MOD_NOT_FOUND ? " (it or a DLL it needs, such as the VC++ runtime, is missing)" : "");
		return nullptr;
	}
	auto *entry = reinterpret_cast<GetApiBase>(reinterpret_cast<void *>(GetProcAddress(library, "OrtGetApiBase")));
	if (!entry) {
		*problem = "'" + utf8(path) + "' is no onnxruntime (no OrtGetApiBase)";
	}
	return entry;
}

#else

// The entry point of the onnxruntime beside this module, or null with why in `problem`.
GetApiBase open_beside_this_module(std::string *problem) {
	Dl_info info{};
	if (!dladdr(reinterpret_cast<void *>(&onnxruntime), &info) || !info.dli_fname) {
		*problem = "cannot find the folder of this module";
		return nullptr;
	}
	std::string path = info.dli_fname;
#ifdef __linux__
	// For a symbol of the program itself glibc gives the name it was started by, which may lack its
	// folder (found on the PATH); the kernel knows the file.
	if (path.find('/') == std::string::npos) {
		char exe[4096];
		const ssize_t length = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
		path = length > 0 ? std::string(exe, static_cast<size_t>(length)) : std::string();
	}
#endif
	const size_t slash = path.find_last_of('/');
	path = (slash == std::string::npos ? std::string("./") : path.substr(0, slash + 1)) + CADENZA_ONNXRUNTIME_LIBRARY;
	void *library = dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL);
	if (!library) {
		*problem = std::string("cannot open onnxruntime: ") + dlerror();
		return nullptr;
	}
	auto entry = reinterpret_cast<GetApiBase>(dlsym(library, "OrtGetApiBase"));
	if (!entry) {
		*problem = "'" + path + "' is no onnxruntime (no OrtGetApiBase)";
	}
	return entry;
}

#endif

} // namespace

const OrtApi *onnxruntime(std::string *error) {
	static std::once_flag opened;
	static const OrtApi *api = nullptr;
	static std::string problem;
	std::call_once(opened, [] {
		const GetApiBase get_api_base = open_beside_this_module(&problem);
		if (!get_api_base) {
			return;
		}
		const OrtApiBase *base = get_api_base();
		const OrtApi *found = base->GetApi(ORT_API_VERSION);
		if (!found) {
			// An older onnxruntime knows no newer API version than its own.
			problem = std::string("onnxruntime ") + base->GetVersionString() +
					  " beside this module is older than the API this build needs (version " +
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
