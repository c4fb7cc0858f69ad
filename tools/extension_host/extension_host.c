// A stand-in for Godot's side of the GDExtension C interface, just enough to load a Cadenza
// extension library outside the engine (on Windows under Wine too), call its entry point, run every
// initialization level and print what it registers:
//
//   extension_host LIBRARY
//
// prints `class NAME PARENT [abstract]`, then `method`, `property`, `signal` lines for that class,
// `bind CLASS.METHOD HASH` for each engine method it resolves,
// `docs N` for the class reference pages it hands the editor, `missing NAME` for each interface
// function the library asked for that this host does not implement (it gets a stub that returns
// zero and counts calls: `called NAME N`), `error ...` for what it reported, and `initialized`,
// `unregistered N`. Built with zig for Linux and Windows by tests/python/test_extension_host.py. Strings
// and string names are a pointer to a heap copy of their UTF-8 text, which is all the library
// needs to know about them, as both are opaque to it.
#include <gdextension_interface.h>

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

// --- strings ----------------------------------------------------------------------------------------

static char *copy_text(const char *text, size_t length) {
	char *copy = malloc(length + 1);
	memcpy(copy, text, length);
	copy[length] = '\0';
	return copy;
}

static const char *text_of(const void *string) {
	const char *text = string ? *(char *const *)string : NULL;
	return text ? text : "";
}

static void string_name_new_with_utf8_chars(GDExtensionUninitializedStringNamePtr dest, const char *contents) {
	*(char **)dest = copy_text(contents, strlen(contents));
}

static GDExtensionInt string_new_with_utf8_chars_and_len2(
		GDExtensionUninitializedStringPtr dest, const char *contents, GDExtensionInt size) {
	*(char **)dest = copy_text(contents, (size_t)size);
	return 0;
}

static GDExtensionInt string_to_utf8_chars(GDExtensionConstStringPtr self, char *text, GDExtensionInt max_length) {
	const char *own = text_of(self);
	const GDExtensionInt length = (GDExtensionInt)strlen(own);
	if (text != NULL) {
		memcpy(text, own, (size_t)(length < max_length ? length : max_length));
	}
	return length;
}

// Copies of String and StringName (and String from StringName) keep the text; every other builtin
// is left as it is, since registration only passes them through.
static void copy_string(GDExtensionUninitializedTypePtr base, const GDExtensionConstTypePtr *args) {
	const char *text = text_of(args[0]);
	*(char **)base = copy_text(text, strlen(text));
}

static void leave_builtin(GDExtensionUninitializedTypePtr base, const GDExtensionConstTypePtr *args) {
	(void)base;
	(void)args;
}

static GDExtensionPtrConstructor variant_get_ptr_constructor(GDExtensionVariantType type, int32_t index) {
	const int is_text = type == GDEXTENSION_VARIANT_TYPE_STRING || type == GDEXTENSION_VARIANT_TYPE_STRING_NAME;
	return is_text && (index == 1 || index == 2) ? copy_string : leave_builtin;
}

static void destroy_builtin(GDExtensionTypePtr base) {
	(void)base; // the host's strings live until it exits
}

static GDExtensionPtrDestructor variant_get_ptr_destructor(GDExtensionVariantType type) {
	(void)type;
	return destroy_builtin;
}

// A Variant here is its type tag and nothing else: default argument values are not inspected.
enum { VARIANT_SIZE = 24 };

static void variant_from_type(GDExtensionUninitializedVariantPtr variant, GDExtensionTypePtr value) {
	(void)value;
	memset(variant, 0, VARIANT_SIZE);
}

static void type_from_variant(GDExtensionUninitializedTypePtr value, GDExtensionVariantPtr variant) {
	(void)value;
	(void)variant;
}

static GDExtensionVariantFromTypeConstructorFunc get_variant_from_type_constructor(GDExtensionVariantType type) {
	(void)type;
	return variant_from_type;
}

static GDExtensionTypeFromVariantConstructorFunc get_variant_to_type_constructor(GDExtensionVariantType type) {
	(void)type;
	return type_from_variant;
}

static void variant_new_nil(GDExtensionUninitializedVariantPtr dest) {
	memset(dest, 0, VARIANT_SIZE);
}

static void variant_new_copy(GDExtensionUninitializedVariantPtr dest, GDExtensionConstVariantPtr source) {
	memcpy(dest, source, VARIANT_SIZE);
}

static void variant_destroy(GDExtensionVariantPtr self) {
	(void)self;
}

// --- the engine's answers -----------------------------------------------------------------------------

static void get_godot_version2(GDExtensionGodotVersion2 *version) {
	memset(version, 0, sizeof *version);
	version->major = 4;
	version->minor = 6;
	version->patch = 3;
	version->hex = 0x040603;
	version->status = "stable";
	version->build = "cadenza_extension_host";
	version->hash = "";
	version->string = "Godot v4.6.3.stable.cadenza_extension_host";
}

static void print_error(
		const char *description, const char *function, const char *file, int32_t line, GDExtensionBool notify) {
	(void)notify;
	printf("error %s (%s at %s:%d)\n", description, function, file, (int)line);
}

static void print_warning(
		const char *description, const char *function, const char *file, int32_t line, GDExtensionBool notify) {
	(void)notify;
	printf("warning %s (%s at %s:%d)\n", description, function, file, (int)line);
}

// --- what the library registers ------------------------------------------------------------------------

static int registered_classes = 0, unregistered_classes = 0, doc_pages = 0;

static void classdb_register_extension_class5(GDExtensionClassLibraryPtr library, GDExtensionConstStringNamePtr name,
		GDExtensionConstStringNamePtr parent, const GDExtensionClassCreationInfo5 *info) {
	(void)library;
	printf("class %s %s%s\n", text_of(name), text_of(parent), info->is_abstract ? " abstract" : "");
	++registered_classes;
}

static void classdb_register_extension_class_method(GDExtensionClassLibraryPtr library,
		GDExtensionConstStringNamePtr class_name, const GDExtensionClassMethodInfo *info) {
	(void)library;
	printf("method %s.%s %u\n", text_of(class_name), text_of(info->name), (unsigned)info->argument_count);
}

static void classdb_register_extension_class_property(GDExtensionClassLibraryPtr library,
		GDExtensionConstStringNamePtr class_name, const GDExtensionPropertyInfo *info,
		GDExtensionConstStringNamePtr setter, GDExtensionConstStringNamePtr getter) {
	(void)library;
	printf("property %s.%s %d %s %s usage=%u\n", text_of(class_name), text_of(info->name), (int)info->type,
			text_of(setter), text_of(getter), (unsigned)info->usage);
}

static void classdb_register_extension_class_property_indexed(GDExtensionClassLibraryPtr library,
		GDExtensionConstStringNamePtr class_name, const GDExtensionPropertyInfo *info,
		GDExtensionConstStringNamePtr setter, GDExtensionConstStringNamePtr getter, GDExtensionInt index) {
	(void)library;
	printf("property %s.%s %d %s %s %lld usage=%u\n", text_of(class_name), text_of(info->name), (int)info->type,
			text_of(setter), text_of(getter), (long long)index, (unsigned)info->usage);
}

static void classdb_register_extension_class_signal(GDExtensionClassLibraryPtr library,
		GDExtensionConstStringNamePtr class_name, GDExtensionConstStringNamePtr signal,
		const GDExtensionPropertyInfo *arguments, GDExtensionInt argument_count) {
	(void)library;
	(void)arguments;
	printf("signal %s.%s %lld\n", text_of(class_name), text_of(signal), (long long)argument_count);
}

// The engine's own methods the library resolves while it registers (emit_signal, for the signals'
// first emit): found, as Godot finds them. The host never calls one; whether the hash is the
// engine's is for the tests that run in Godot.
static GDExtensionMethodBindPtr classdb_get_method_bind(
		GDExtensionConstStringNamePtr class_name, GDExtensionConstStringNamePtr method, GDExtensionInt hash) {
	static const char engine_method = 0;
	printf("bind %s.%s %lld\n", text_of(class_name), text_of(method), (long long)hash);
	return (GDExtensionMethodBindPtr)&engine_method;
}

static void classdb_unregister_extension_class(GDExtensionClassLibraryPtr library, GDExtensionConstStringNamePtr name) {
	(void)library;
	(void)name;
	++unregistered_classes;
}

static void editor_help_load_xml_from_utf8_chars_and_len(const char *data, GDExtensionInt size) {
	(void)data;
	(void)size;
	++doc_pages;
}

// --- everything else: a counting stub per name ------------------------------------------------------------

enum { STUB_COUNT = 64 };
static const char *stub_names[STUB_COUNT];
static int stub_calls[STUB_COUNT];
static int stubs_used = 0;

// Numbered in octal by token pasting (stub_000 .. stub_077), which is each one's index.
#define STUB(n)                                                                                                        \
	static uint64_t stub_##n(void) {                                                                                   \
		++stub_calls[n];                                                                                               \
		return 0;                                                                                                      \
	}
#define STUBS8(n)                                                                                                      \
	STUB(0##n##0) STUB(0##n##1) STUB(0##n##2) STUB(0##n##3) STUB(0##n##4) STUB(0##n##5) STUB(0##n##6) STUB(0##n##7)
STUBS8(0)
STUBS8(1)
STUBS8(2)
STUBS8(3)
STUBS8(4)
STUBS8(5)
STUBS8(6)
STUBS8(7)
#define STUB_ENTRIES8(n)                                                                                               \
	stub_0##n##0, stub_0##n##1, stub_0##n##2, stub_0##n##3, stub_0##n##4, stub_0##n##5, stub_0##n##6, stub_0##n##7
static uint64_t (*const stubs[STUB_COUNT])(void) = {STUB_ENTRIES8(0), STUB_ENTRIES8(1), STUB_ENTRIES8(2),
		STUB_ENTRIES8(3), STUB_ENTRIES8(4), STUB_ENTRIES8(5), STUB_ENTRIES8(6), STUB_ENTRIES8(7)};

// Through void (*)(void), the type that may stand for any function without a warning.
#define AS_INTERFACE_FUNCTION(function) ((GDExtensionInterfaceFunctionPtr)(void (*)(void))(function))
#define IMPLEMENTED(name) {#name, AS_INTERFACE_FUNCTION(name)}
static const struct {
	const char *name;
	GDExtensionInterfaceFunctionPtr function;
} implemented[] = {
		IMPLEMENTED(get_godot_version2),
		IMPLEMENTED(print_error),
		IMPLEMENTED(print_warning),
		IMPLEMENTED(string_name_new_with_utf8_chars),
		IMPLEMENTED(string_new_with_utf8_chars_and_len2),
		IMPLEMENTED(string_to_utf8_chars),
		IMPLEMENTED(variant_get_ptr_constructor),
		IMPLEMENTED(variant_get_ptr_destructor),
		IMPLEMENTED(get_variant_from_type_constructor),
		IMPLEMENTED(get_variant_to_type_constructor),
		IMPLEMENTED(variant_new_nil),
		IMPLEMENTED(variant_new_copy),
		IMPLEMENTED(variant_destroy),
		IMPLEMENTED(classdb_register_extension_class5),
		IMPLEMENTED(classdb_register_extension_class_method),
		IMPLEMENTED(classdb_register_extension_class_property),
		IMPLEMENTED(classdb_register_extension_class_property_indexed),
		IMPLEMENTED(classdb_register_extension_class_signal),
		IMPLEMENTED(classdb_get_method_bind),
		IMPLEMENTED(classdb_unregister_extension_class),
		IMPLEMENTED(editor_help_load_xml_from_utf8_chars_and_len),
};

static GDExtensionInterfaceFunctionPtr get_proc_address(const char *name) {
	for (size_t i = 0; i < sizeof implemented / sizeof implemented[0]; ++i) {
		if (strcmp(implemented[i].name, name) == 0) {
			return implemented[i].function;
		}
	}
	for (int i = 0; i < stubs_used; ++i) {
		if (strcmp(stub_names[i], name) == 0) {
			return AS_INTERFACE_FUNCTION(stubs[i]);
		}
	}
	printf("missing %s\n", name);
	if (stubs_used == STUB_COUNT) {
		return NULL; // as an engine without the function would answer
	}
	stub_names[stubs_used] = name;
	return AS_INTERFACE_FUNCTION(stubs[stubs_used++]);
}

// --- loading ---------------------------------------------------------------------------------------------

static GDExtensionInitializationFunction load_entry_point(const char *path) {
#ifdef _WIN32
	HMODULE library = LoadLibraryExA(path, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
	if (library == NULL) {
		fprintf(stderr, "extension_host: cannot load %s (Windows error %lu)\n", path, GetLastError());
		return NULL;
	}
	FARPROC entry = GetProcAddress(library, "cadenza_library_init");
#else
	void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
	if (library == NULL) {
		fprintf(stderr, "extension_host: cannot load %s: %s\n", path, dlerror());
		return NULL;
	}
	void *entry = dlsym(library, "cadenza_library_init");
#endif
	if (entry == NULL) {
		fprintf(stderr, "extension_host: %s has no cadenza_library_init\n", path);
	}
	return (GDExtensionInitializationFunction)entry;
}

int main(int argc, char **argv) {
	if (argc != 2) {
		fprintf(stderr, "usage: extension_host LIBRARY\n");
		return 2;
	}
	setvbuf(stdout, NULL, _IONBF, 0); // every line out before a crash, if the library crashes
	GDExtensionInitializationFunction entry = load_entry_point(argv[1]);
	if (entry == NULL) {
		return 1;
	}
	static int library_handle;
	GDExtensionInitialization initialization = {0};
	if (!entry(get_proc_address, &library_handle, &initialization)) {
		fprintf(stderr, "extension_host: cadenza_library_init returned false\n");
		return 1;
	}
	for (int level = initialization.minimum_initialization_level; level < GDEXTENSION_MAX_INITIALIZATION_LEVEL;
			++level) {
		initialization.initialize(initialization.userdata, (GDExtensionInitializationLevel)level);
	}
	printf("initialized\ndocs %d\n", doc_pages);
	for (int level = GDEXTENSION_MAX_INITIALIZATION_LEVEL - 1;
			level >= (int)initialization.minimum_initialization_level; --level) {
		initialization.deinitialize(initialization.userdata, (GDExtensionInitializationLevel)level);
	}
	printf("unregistered %d of %d\n", unregistered_classes, registered_classes);
	for (int i = 0; i < stubs_used; ++i) {
		if (stub_calls[i] > 0) {
			printf("called %s %d\n", stub_names[i], stub_calls[i]);
		}
	}
	return 0;
}
