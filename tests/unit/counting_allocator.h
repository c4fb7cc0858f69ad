// Every allocation in the unit-test binary is counted (counting_allocator.cpp), so a test can show
// that a real-time path never allocates: by replacing operator new (its sized, array and nothrow
// forms all end up there), or under AddressSanitizer, which keeps operator new to itself, by the
// sanitizer's allocation hook, which also sees malloc.
#pragma once

namespace cadenza::testing {

long allocations();

} // namespace cadenza::testing
