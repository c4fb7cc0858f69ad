// Counts every heap allocation in the test binary, the libraries' included, so a test can show that
// a code path allocates nothing: `allocations()` before and after must be equal.
#pragma once

namespace cadenza::test {

long allocations();

} // namespace cadenza::test
