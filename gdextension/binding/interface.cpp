#include "binding/interface.h"

#include <cstdio>

namespace gd::api {

#define CADENZA_DEFINE_INTERFACE_FUNCTION(name, type) GDExtensionInterface##type name = nullptr;
CADENZA_INTERFACE_FUNCTIONS(CADENZA_DEFINE_INTERFACE_FUNCTION)
#undef CADENZA_DEFINE_INTERFACE_FUNCTION

GDExtensionClassLibraryPtr library = nullptr;

bool load(GDExtensionInterfaceGetProcAddress get_proc_address, GDExtensionClassLibraryPtr p_library) {
	library = p_library;
	bool complete = true;
	// Error reporting itself may be what is missing, so this one failure goes to stderr.
#define CADENZA_LOAD_INTERFACE_FUNCTION(name, type)                                                                    \
	name = reinterpret_cast<GDExtensionInterface##type>(get_proc_address(#name));                                      \
	if (name == nullptr) {                                                                                             \
		std::fprintf(stderr, "ERROR: Cadenza: this Godot has no GDExtension function '%s'.\n", #name);                 \
		complete = false;                                                                                              \
	}
	CADENZA_INTERFACE_FUNCTIONS(CADENZA_LOAD_INTERFACE_FUNCTION)
#undef CADENZA_LOAD_INTERFACE_FUNCTION
	return complete;
}

} // namespace gd::api
