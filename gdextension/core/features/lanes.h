// Four floats at a time in GCC's and Clang's portable vectors (an SSE register on plain x86-64),
// for the loops the compiler leaves scalar: it does not vectorise floating-point branches or
// selects (they might trap). Lane by lane the arithmetic is the scalar code's, to the bit.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace cadenza::features::lanes {

constexpr int width = 4;
using Floats = float __attribute__((vector_size(16)));
using Mask = int32_t __attribute__((vector_size(16))); // all ones where true, as comparisons give

inline Floats load(const float *p) {
	Floats v;
	std::memcpy(&v, p, sizeof v);
	return v;
}

inline void store(float *p, Floats v) {
	std::memcpy(p, &v, sizeof v);
}

inline Mask bits(Floats v) {
	Mask m;
	std::memcpy(&m, &v, sizeof m);
	return m;
}

inline Floats floats(Mask m) {
	Floats v;
	std::memcpy(&v, &m, sizeof v);
	return v;
}

// Lane by lane: `if_true` where `mask`, else `if_false`.
inline Floats select(Mask mask, Floats if_true, Floats if_false) {
	return floats((mask & bits(if_true)) | (~mask & bits(if_false)));
}

// Lane by lane the correctly rounded square root, as std::sqrt gives it.
inline Floats sqrt(Floats x) {
#ifdef __clang__
	return __builtin_elementwise_sqrt(x);
#else
	return Floats{std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3])};
#endif
}

} // namespace cadenza::features::lanes
