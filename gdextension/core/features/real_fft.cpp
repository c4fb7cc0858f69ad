#include "core/features/real_fft.h"

#if defined(__x86_64__)
#include <cpuid.h>
#endif

// aubio's Ooura FFT (spectral/ooura_fft8g.c), which aubio's own header does not declare:
// `isgn` 1 forward, -1 backward (unnormalised), `a` in place, `ip` and `w` its tables.
extern "C" void aubio_ooura_rdft(int n, int isgn, float *a, int *ip, float *w);
// Its eight-lane copy, built with aubio (SConstruct): `a` holds n groups of eight floats, group j
// element j of each transform; the tables must have been made by aubio_ooura_rdft.
extern "C" void aubio_ooura_rdft_lanes(int n, int isgn, float *a, int *ip, float *w);

#if defined(__x86_64__)
// The same copy built for AVX2 (SConstruct), on x86-64 only.
extern "C" void aubio_ooura_rdft_lanes_avx2(int n, int isgn, float *a, int *ip, float *w);
#endif

namespace cadenza::features {

namespace {

#if defined(__x86_64__)
// AVX2 in the processor (CPUID leaf 7) and its registers saved by the system (XCR0's SSE and AVX
// state bits, readable where CPUID says OSXSAVE), as Intel's manual says to check.
bool avx2_usable() {
	constexpr unsigned xcr0_sse_and_avx = 0x6;
	unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
	if (!__get_cpuid(1, &eax, &ebx, &ecx, &edx) || !(ecx & bit_OSXSAVE) || !(ecx & bit_AVX)) {
		return false;
	}
	unsigned xcr0 = 0, xcr0_high = 0;
	__asm__("xgetbv" : "=a"(xcr0), "=d"(xcr0_high) : "c"(0));
	if ((xcr0 & xcr0_sse_and_avx) != xcr0_sse_and_avx) {
		return false;
	}
	return __get_cpuid_count(7, 0, &eax, &ebx, &ecx, &edx) && (ebx & bit_AVX2);
}
#endif

} // namespace

RealFft::BatchTransform RealFft::portable_batch_transform() {
	return aubio_ooura_rdft_lanes;
}

RealFft::RealFft(int size, BatchCode code) : size_(size), batch_transform_(portable_batch_transform()) {
#if defined(__x86_64__)
	if (code == BatchCode::Fastest && avx2_usable()) {
		batch_transform_ = aubio_ooura_rdft_lanes_avx2;
	}
#else
	(void)code;
#endif
	if (size < 4 || (size & (size - 1)) != 0) {
		return; // Ooura's FFT takes powers of two only
	}
	data_.assign(static_cast<size_t>(size), 0.0f);
	// The sizes aubio_fft gives them; ip_[0] = 0 asks the first call to fill the tables.
	ip_.assign(static_cast<size_t>(bins()), 0);
	w_.assign(static_cast<size_t>(bins()), 0.0f);
	batch_.assign(static_cast<size_t>(size), lanes::Batch{});
	// Ooura's FFT fills its tables on its first call: here, not on the audio thread.
	forward();
	inverse();
}

void RealFft::forward() {
	aubio_ooura_rdft(size_, 1, data_.data(), ip_.data(), w_.data());
}

void RealFft::inverse() {
	aubio_ooura_rdft(size_, -1, data_.data(), ip_.data(), w_.data());
	// aubio_fft_rdo_complex's normalisation, the same multiplication.
	const float scale = static_cast<float>(2.0 / size_);
	for (float &x : data_) {
		x *= scale;
	}
}

void RealFft::forward_batch() {
	batch_transform_(size_, 1, reinterpret_cast<float *>(batch_.data()), ip_.data(), w_.data());
}

void RealFft::inverse_batch() {
	batch_transform_(size_, -1, reinterpret_cast<float *>(batch_.data()), ip_.data(), w_.data());
	const float scale = static_cast<float>(2.0 / size_);
	for (lanes::Batch &x : batch_) {
		x *= scale;
	}
}

} // namespace cadenza::features
