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

// A 4 x 4 block transposed: out[i][r] = in[r][i]. Four rows of four floats become four vectors of
// one element of each row, and back.
inline void transpose(const Floats in[width], Floats out[width]) {
#ifdef __clang__
	const Floats ab_low = __builtin_shufflevector(in[0], in[1], 0, 4, 1, 5);
	const Floats ab_high = __builtin_shufflevector(in[0], in[1], 2, 6, 3, 7);
	const Floats cd_low = __builtin_shufflevector(in[2], in[3], 0, 4, 1, 5);
	const Floats cd_high = __builtin_shufflevector(in[2], in[3], 2, 6, 3, 7);
	out[0] = __builtin_shufflevector(ab_low, cd_low, 0, 1, 4, 5);
	out[1] = __builtin_shufflevector(ab_low, cd_low, 2, 3, 6, 7);
	out[2] = __builtin_shufflevector(ab_high, cd_high, 0, 1, 4, 5);
	out[3] = __builtin_shufflevector(ab_high, cd_high, 2, 3, 6, 7);
#else
	for (int i = 0; i < width; ++i) {
		out[i] = Floats{in[0][i], in[1][i], in[2][i], in[3][i]};
	}
#endif
}

// Interleaves four rows: out[j][r] = rows[r][j] for j < n (a multiple of width).
inline void interleave(const float *const rows[width], int n, Floats *out) {
	for (int j = 0; j < n; j += width) {
		const Floats in[width] = {load(rows[0] + j), load(rows[1] + j), load(rows[2] + j), load(rows[3] + j)};
		transpose(in, out + j);
	}
}

// The reverse: rows[r][j] = in[j][r] for j < n (a multiple of width).
inline void deinterleave(const Floats *in, int n, float *const rows[width]) {
	for (int j = 0; j < n; j += width) {
		Floats out[width];
		transpose(in + j, out);
		for (int r = 0; r < width; ++r) {
			store(rows[r] + j, out[r]);
		}
	}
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
