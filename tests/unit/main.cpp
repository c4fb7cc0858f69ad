// Unit tests of the engine-independent core (doctest).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <cfloat> // doctest's implementation uses DBL_EPSILON without it, which macOS's libc++ does not pull in
#include <doctest/doctest.h>
