// Four floats at a time in GCC's and Clang's portable vectors (an SSE register on plain x86-64),
// for the loops the compiler leaves scalar: it does not vectorise floating-point branches or
// selects (they might trap). Lane by lane the arithmetic is the scalar code's, to the bit.
//
// Batch: eight floats, one of each of eight windows, for the transforms done a batch at a time
// (real_fft.h). An AVX register where the FFT is built for AVX2; two SSE or NEON registers
// elsewhere, as fast per window as four lanes.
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

constexpr int batch_width = 8;
using Batch = float __attribute__((vector_size(batch_width * sizeof(float))));
static_assert(batch_width == 2 * width);

// Interleaves eight rows: out[j][r] = rows[r][j] for j < n (a multiple of width); each half of the
// rows through the four-lane transpose.
inline void interleave(const float *const rows[batch_width], int n, Batch *out) {
	for (int j = 0; j < n; j += width) {
		Floats low[width], high[width];
		const Floats low_in[width] = {load(rows[0] + j), load(rows[1] + j), load(rows[2] + j), load(rows[3] + j)};
		const Floats high_in[width] = {load(rows[4] + j), load(rows[5] + j), load(rows[6] + j), load(rows[7] + j)};
		transpose(low_in, low);
		transpose(high_in, high);
		for (int i = 0; i < width; ++i) {
			std::memcpy(reinterpret_cast<float *>(out + j + i), &low[i], sizeof low[i]);
			std::memcpy(reinterpret_cast<float *>(out + j + i) + width, &high[i], sizeof high[i]);
		}
	}
}

// The reverse: rows[r][j] = in[j][r] for j < n (a multiple of width), for the first `count` rows.
inline void deinterleave(const Batch *in, int n, float *const rows[], int count) {
	for (int j = 0; j < n; j += width) {
		Floats low_in[width], high_in[width], low[width], high[width];
		for (int i = 0; i < width; ++i) {
			std::memcpy(&low_in[i], reinterpret_cast<const float *>(in + j + i), sizeof low_in[i]);
			std::memcpy(&high_in[i], reinterpret_cast<const float *>(in + j + i) + width, sizeof high_in[i]);
		}
		transpose(low_in, low);
		transpose(high_in, high);
		for (int r = 0; r < count; ++r) {
			store(rows[r] + j, r < width ? low[r] : high[r - width]);
		}
	}
}

using BatchMask = int32_t __attribute__((vector_size(batch_width * sizeof(int32_t))));

// A batch's halves as four-lane vectors, and back.
inline void split(const Batch &b, Floats &low, Floats &high) {
	std::memcpy(&low, &b, sizeof low);
	std::memcpy(&high, reinterpret_cast<const char *>(&b) + sizeof low, sizeof high);
}

inline void join(const Floats &low, const Floats &high, Batch &b) {
	std::memcpy(&b, &low, sizeof low);
	std::memcpy(reinterpret_cast<char *>(&b) + sizeof low, &high, sizeof high);
}

// The batch moved up a lane, `first` in lane 0: out[i] = v[i - 1].
inline void shift_in(const Batch &v, float first, Batch &out) {
#ifdef __clang__
	out = __builtin_shufflevector(v, v, 0, 0, 1, 2, 3, 4, 5, 6);
#else
	for (int i = batch_width - 1; i > 0; --i) {
		out[i] = v[i - 1];
	}
#endif
	out[0] = first;
}

// Lane by lane the correctly rounded square root, as std::sqrt gives it, in place (a batch goes by
// reference: passed by value it would change the calling convention between builds with and
// without AVX).
inline void sqrt_in_place(Batch &x) {
#ifdef __clang__
	x = __builtin_elementwise_sqrt(x);
#else
	for (int i = 0; i < batch_width; ++i) {
		x[i] = std::sqrt(x[i]);
	}
#endif
}

} // namespace cadenza::features::lanes
