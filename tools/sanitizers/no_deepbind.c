// Preloaded only for sanitizer runs (ASan, TSan): Godot opens extensions with RTLD_DEEPBIND, which the
// sanitizer runtime refuses (google/sanitizers#611). This drops that one flag and opens as usual.
#define _GNU_SOURCE
#include <dlfcn.h>

void *dlopen(const char *file, int mode) {
	static void *(*next_dlopen)(const char *, int);
	if (!next_dlopen) {
		next_dlopen = (void *(*)(const char *, int))dlsym(RTLD_NEXT, "dlopen");
	}
	return next_dlopen(file, mode & ~RTLD_DEEPBIND);
}
