// malloc and its relatives are interposed here, in the executable, so calls from shared libraries
// (onnxruntime, aubio, libstdc++'s operator new) land here too and are passed on to glibc. Under
// AddressSanitizer or ThreadSanitizer, which own malloc, the sanitizer's allocation hook counts instead, and sees
// more: FFTW's aligned allocations pass the interposed functions by, so only
// `tools/cadenza test --asan` catches those (it found aubio's DCT allocating on every frame).
#include "allocation_counter.h"

#include <doctest/doctest.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <thread>

namespace {
std::atomic<long> count{0};
// Plain, zero-initialised thread-local storage of the executable: reading it allocates nothing, so
// malloc may count into it.
thread_local long thread_count = 0;

void counted() {
	++count;
	++thread_count;
}
} // namespace

long cadenza::test::allocations() {
	return count.load();
}

long cadenza::test::thread_allocations() {
	return thread_count;
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
extern "C" int __sanitizer_install_malloc_and_free_hooks(
		void (*malloc_hook)(const volatile void *, size_t), void (*free_hook)(const volatile void *));
namespace {
[[maybe_unused]] const int hooks_installed = __sanitizer_install_malloc_and_free_hooks(
		[](const volatile void *, size_t) { counted(); }, [](const volatile void *) {});
} // namespace
#elif !defined(__GLIBC__)
// Windows and macOS have no __libc_malloc to pass on to, and their C runtime is a system library:
// the program's C++ allocations (the core's, libc++'s) are counted through the replaceable
// operator new instead; aubio's mallocs and onnxruntime's allocations go uncounted there.
void *operator new(size_t size) {
	counted();
	if (void *memory = std::malloc(size ? size : 1)) {
		return memory;
	}
	throw std::bad_alloc();
}
void operator delete(void *memory) noexcept {
	std::free(memory);
}
#else
extern "C" {
void *__libc_malloc(size_t);
void *__libc_calloc(size_t, size_t);
void *__libc_realloc(void *, size_t);
void *__libc_memalign(size_t, size_t);

void *malloc(size_t size) {
	counted();
	return __libc_malloc(size);
}
void *calloc(size_t n, size_t size) {
	counted();
	return __libc_calloc(n, size);
}
void *realloc(void *memory, size_t size) {
	counted();
	return __libc_realloc(memory, size);
}
void *memalign(size_t alignment, size_t size) {
	counted();
	return __libc_memalign(alignment, size);
}
void *aligned_alloc(size_t alignment, size_t size) {
	counted();
	return __libc_memalign(alignment, size);
}
int posix_memalign(void **memory, size_t alignment, size_t size) {
	counted();
	*memory = __libc_memalign(alignment, size);
	return *memory || size == 0 ? 0 : ENOMEM;
}
}
#endif

TEST_CASE("the allocation counter sees allocations (so the tests that use it can fail)") {
	// Through operator new, which every platform's counter sees (glibc's malloc beneath it, or the
	// replaced operator new), and a volatile pointer, so the compiler cannot elide the allocation.
	static void *(*volatile allocate)(size_t) = [](size_t size) { return ::operator new(size); };
	const long before = cadenza::test::allocations(), mine = cadenza::test::thread_allocations();
	void *memory = allocate(16);
	CHECK(cadenza::test::allocations() == before + 1);
	CHECK(cadenza::test::thread_allocations() == mine + 1);
	::operator delete(memory);
	// Another thread's allocation counts in the total, not in this thread's (counted once the thread
	// exists: making it allocates here).
	std::atomic<bool> go{false};
	std::thread other([&go] {
		while (!go) {
		}
		::operator delete(allocate(16));
	});
	const long total = cadenza::test::allocations(), own = cadenza::test::thread_allocations();
	go = true;
	other.join();
	CHECK(cadenza::test::allocations() > total);
	CHECK(cadenza::test::thread_allocations() == own);
}
