// The global operator new and delete of the macOS library, hidden in it.
//
// libc++ gives its operator new and delete default visibility on purpose (a program may replace
// them), so the copy that Zig links statically into the library would be exported beside the entry
// point, and Zig's Mach-O linker has no export list to leave them out. Defined here, in a file
// compiled with -fvisibility-global-new-delete=force-hidden, they are the library's own: libc++'s
// are never linked in and nothing but cadenza_library_init is exported (tools/check_binaries.py).
// Linux uses a version script and Windows exports only what is dllexport, so this is macOS only.
#ifdef __APPLE__

#include <cstdlib>
#include <new>

namespace {

void *allocate(std::size_t size, std::size_t alignment) {
	if (size == 0) {
		size = 1;
	}
	for (;;) {
		void *memory = nullptr;
		if (alignment <= alignof(std::max_align_t)) {
			memory = std::malloc(size);
		} else if (posix_memalign(&memory, alignment, size) != 0) {
			memory = nullptr;
		}
		if (memory) {
			return memory;
		}
		// As the standard's operator new: the new-handler may free memory, else bad_alloc.
		const std::new_handler handler = std::get_new_handler();
		if (!handler) {
			throw std::bad_alloc();
		}
		handler();
	}
}

} // namespace

void *operator new(std::size_t size) {
	return allocate(size, 0);
}
void *operator new[](std::size_t size) {
	return allocate(size, 0);
}
void *operator new(std::size_t size, std::align_val_t alignment) {
	return allocate(size, static_cast<std::size_t>(alignment));
}
void *operator new[](std::size_t size, std::align_val_t alignment) {
	return allocate(size, static_cast<std::size_t>(alignment));
}
void *operator new(std::size_t size, const std::nothrow_t &) noexcept {
	try {
		return allocate(size, 0);
	} catch (...) {
		return nullptr;
	}
}
void *operator new[](std::size_t size, const std::nothrow_t &tag) noexcept {
	return operator new(size, tag);
}
void *operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t &) noexcept {
	try {
		return allocate(size, static_cast<std::size_t>(alignment));
	} catch (...) {
		return nullptr;
	}
}
void *operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t &tag) noexcept {
	return operator new(size, alignment, tag);
}

void operator delete(void *memory) noexcept {
	std::free(memory);
}
void operator delete[](void *memory) noexcept {
	std::free(memory);
}
void operator delete(void *memory, std::size_t) noexcept {
	std::free(memory);
}
void operator delete[](void *memory, std::size_t) noexcept {
	std::free(memory);
}
void operator delete(void *memory, std::align_val_t) noexcept {
	std::free(memory);
}
void operator delete[](void *memory, std::align_val_t) noexcept {
	std::free(memory);
}
void operator delete(void *memory, std::size_t, std::align_val_t) noexcept {
	std::free(memory);
}
void operator delete[](void *memory, std::size_t, std::align_val_t) noexcept {
	std::free(memory);
}
void operator delete(void *memory, const std::nothrow_t &) noexcept {
	std::free(memory);
}
void operator delete[](void *memory, const std::nothrow_t &) noexcept {
	std::free(memory);
}
void operator delete(void *memory, std::align_val_t, const std::nothrow_t &) noexcept {
	std::free(memory);
}
void operator delete[](void *memory, std::align_val_t, const std::nothrow_t &) noexcept {
	std::free(memory);
}

#endif
