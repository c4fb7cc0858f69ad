// Logarithms of four floats at a time (lanes.h): the natural one for the onset tracker's 257 a hop
// (the C library's logf in a loop was a tenth of the feature engine's time), log10 for the MFCC's
// 40 bands a frame. The arithmetic
// is that of the logf the engine's Linux build links (the Zig toolchain's, musl's logf.c, itself
// FreeBSD's e_logf.c): the argument reduced to [sqrt(2) / 2, sqrt(2)] by its exponent, then a
// degree-8 polynomial in s = f / (2 + f), lane by lane in the same order, without contraction into
// fused multiply-adds. So the values are that logf's to the bit, which aubio's cvec_logmag calls;
// tests/unit/test_log_lanes.cpp checks every float in [1, 2) and samples up to the largest (and,
// for log10, down to the smallest subnormal).
#pragma once

#include "core/features/lanes.h"

namespace cadenza::features::lanes {

// The reduction both logarithms share, on the bits of x (normal, positive): x = 2^k (1 + f) with
// 1 + f in [sqrt(2) / 2, sqrt(2)], s = f / (2 + f), and the polynomial's r and hfsq, in musl's order.
struct Reduced {
	Floats dk, f, s, r, hfsq;
};

inline Reduced reduce(Mask x_bits, Mask exponent_offset) {
#ifdef __clang__
#pragma clang fp contract(off)
#endif
	using Bits = uint32_t __attribute__((vector_size(16))); // wraps where Mask's int32 would overflow
	constexpr float lg1 = 0xaaaaaa.0p-24f, lg2 = 0xccce13.0p-25f, lg3 = 0x91e9ee.0p-25f, lg4 = 0xf89e26.0p-26f;
	constexpr uint32_t one_bits = 0x3f800000, sqrt_half_bits = 0x3f3504f3;
	Bits ix = __builtin_bit_cast(Bits, x_bits) + (one_bits - sqrt_half_bits);
	const Bits exponent = ix >> 23;
	const Mask k = __builtin_bit_cast(Mask, exponent) - 0x7f + exponent_offset;
	ix = (ix & 0x007fffffu) + sqrt_half_bits;
	Reduced out;
	out.f = __builtin_bit_cast(Floats, ix) - 1.0f;
	out.s = out.f / (2.0f + out.f);
	const Floats z = out.s * out.s;
	const Floats w = z * z;
	const Floats t1 = w * (lg2 + w * lg4);
	const Floats t2 = z * (lg1 + w * lg3);
	out.r = t2 + t1;
	out.hfsq = 0.5f * out.f * out.f;
	out.dk = __builtin_convertvector(k, Floats);
	return out;
}

// log(x) for x >= 1 (the domain of log(1 + magnitude)), +infinity and NaN passed through.
inline Floats log_from_one(Floats x) {
#ifdef __clang__
#pragma clang fp contract(off)
#endif
	constexpr float ln2_hi = 6.9313812256e-01f, ln2_lo = 9.0580006145e-06f;
	constexpr int32_t infinity_bits = 0x7f800000;
	const Mask x_bits = bits(x);
	const Reduced d = reduce(x_bits, Mask{});
	const Floats log = d.s * (d.hfsq + d.r) + d.dk * ln2_lo - d.hfsq + d.f + d.dk * ln2_hi;
	return select(x_bits >= infinity_bits, x, log);
}

// log10(x) for x > 0, subnormal x included (the MFCC's band energies, clamped above zero), +infinity
// and NaN passed through: musl's log10f.c as the Zig toolchain has it, lane by lane as above.
inline Floats log10_positive(Floats x) {
#ifdef __clang__
#pragma clang fp contract(off)
#endif
	constexpr float ivln10hi = 4.3432617188e-01f, ivln10lo = -3.1689971365e-05f;
	constexpr float log10_2hi = 3.0102920532e-01f, log10_2lo = 7.9034151668e-07f;
	constexpr int32_t smallest_normal_bits = 0x00800000, infinity_bits = 0x7f800000;
	const Mask x_bits = bits(x);
	// Subnormals scaled by 2^25 first, their exponent 25 less.
	const Mask subnormal = x_bits < smallest_normal_bits;
	const Floats scaled = select(subnormal, x * 0x1.0p25f, x);
	const Reduced d = reduce(bits(scaled), subnormal & -25);
	const Floats hi = floats(bits(d.f - d.hfsq) & static_cast<int32_t>(0xfffff000));
	const Floats lo = d.f - hi - d.hfsq + d.s * (d.hfsq + d.r);
	const Floats log10 = d.dk * log10_2lo + (lo + hi) * ivln10lo + lo * ivln10hi + hi * ivln10hi + d.dk * log10_2hi;
	return select(x_bits >= infinity_bits, x, log10);
}

} // namespace cadenza::features::lanes
