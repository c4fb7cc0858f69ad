// Counts every heap allocation in the test binary, the libraries' included on Linux, so a test can
// show that a code path allocates nothing: `allocations()` before and after must be equal.
#pragma once

#include <cstdlib> // defines __GLIBC__ where the C library is glibc

namespace cadenza::test {

long allocations();
// This thread's allocations only: for a path whose other threads allocate on their own (the model
// worker's onnxruntime runs) while the path under test must not.
long thread_allocations();

// Whether allocations() sees the allocations of every library (glibc's malloc interposed, or the
// sanitizer's hook), or only the program's own C++ ones (allocation_counter.cpp).
#if defined(__GLIBC__) || defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool counts_library_allocations = true;
#else
inline constexpr bool counts_library_allocations = false;
#endif

} // namespace cadenza::test
