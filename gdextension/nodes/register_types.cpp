// The extension's entry point: checks the engine, registers Cadenza's classes and their docs.
#include "binding/class_db.h"
#include "binding/errors.h"
#include "class_docs.gen.h"
#include "nodes/cadenza_humanoid.h"
#include "nodes/gesture_bake.h"
#include "nodes/gesture_model_resource.h"
#include "nodes/gesture_profile.h"
#include "nodes/midi_sequence.h"
#include "nodes/music_gesture_modifier_3d.h"

#include <string>

namespace {

void initialize(void *, GDExtensionInitializationLevel level) {
	if (level == GDEXTENSION_INITIALIZATION_SCENE) {
		gd::detail::load_builtins();
		gd::register_class<cadenza::CadenzaHumanoid>(gd::ClassKind::Abstract);
		gd::register_class<cadenza::GestureProfile>();
		gd::register_class<cadenza::GestureModelResource>();
		gd::register_class<cadenza::GestureModelLoader>();
		cadenza::GestureModelLoader::add();
		gd::register_class<cadenza::GestureBake>();
		gd::register_class<cadenza::MidiSequence>();
		gd::register_class<cadenza::MusicGestureModifier3D>();
	} else if (level == GDEXTENSION_INITIALIZATION_EDITOR) {
		for (const cadenza::ClassDoc &doc : cadenza::class_docs) {
			gd::load_class_docs(doc.xml, doc.size);
		}
	}
}

void deinitialize(void *, GDExtensionInitializationLevel level) {
	if (level == GDEXTENSION_INITIALIZATION_SCENE) {
		cadenza::GestureModelLoader::remove();
		gd::unregister_classes();
	}
}

} // namespace

// The one symbol each library exports (SConstruct keeps every other one hidden).
#ifdef _WIN32
#define CADENZA_ENTRY_POINT __declspec(dllexport)
#else
#define CADENZA_ENTRY_POINT __attribute__((visibility("default")))
#endif

extern "C" CADENZA_ENTRY_POINT GDExtensionBool cadenza_library_init(GDExtensionInterfaceGetProcAddress get_proc_address,
		GDExtensionClassLibraryPtr library, GDExtensionInitialization *initialization) {
	if (!gd::api::load(get_proc_address, library)) {
		return false;
	}
	GDExtensionGodotVersion2 version{};
	gd::api::get_godot_version2(&version);
	// The build takes CADENZA_GODOT_MINIMUM_* from compatibility_minimum in cadenza.gdextension.
	if (version.major != CADENZA_GODOT_MINIMUM_MAJOR || version.minor < CADENZA_GODOT_MINIMUM_MINOR) {
		GD_ERROR("Cadenza needs Godot " + std::to_string(CADENZA_GODOT_MINIMUM_MAJOR) + "." +
				 std::to_string(CADENZA_GODOT_MINIMUM_MINOR) + " or a newer " +
				 std::to_string(CADENZA_GODOT_MINIMUM_MAJOR) + ".x; this is " + version.string + ".");
		return false;
	}
	initialization->minimum_initialization_level = GDEXTENSION_INITIALIZATION_SCENE;
	initialization->initialize = &initialize;
	initialization->deinitialize = &deinitialize;
	return true;
}
