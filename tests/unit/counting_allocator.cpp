#include "counting_allocator.h"

#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

namespace {

std::atomic<long> counted{0};

} // namespace

long cadenza::testing::allocations() {
	return counted.load();
}

#if defined(__SANITIZE_ADDRESS__)
extern "C" int __sanitizer_install_malloc_and_free_hooks(
		void (*malloc_hook)(const volatile void *, size_t), void (*free_hook)(const volatile void *));
namespace {
[[maybe_unused]] const int hooks_installed = __sanitizer_install_malloc_and_free_hooks(
		[](const volatile void *, size_t) { ++counted; }, [](const volatile void *) {});
} // namespace
#else
void *operator new(std::size_t size) {
	++counted;
	if (void *memory = std::malloc(size ? size : 1)) {
		return memory;
	}
	throw std::bad_alloc();
}
void operator delete(void *memory) noexcept {
	std::free(memory);
}
void operator delete(void *memory, std::size_t) noexcept {
	std::free(memory);
}
#endif

TEST_CASE("the counting allocator sees allocations (so the tests that use it can fail)") {
	const long before = cadenza::testing::allocations();
	auto value = std::make_unique<int>(5);
	CHECK(cadenza::testing::allocations() == before + 1);
}
