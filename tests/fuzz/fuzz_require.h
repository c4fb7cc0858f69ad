// The fuzz targets' invariant check.
#pragma once

#include <cstdio>
#include <cstdlib>

// A broken invariant: says which, then stops as libFuzzer expects of a finding.
inline void require(bool condition, const char *what) {
	if (!condition) {
		std::fprintf(stderr, "broken: %s\n", what);
		std::abort();
	}
}
