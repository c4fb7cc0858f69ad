#include "core/features/pitch_yinfast.h"

#include "core/features/lanes.h"

#define AUBIO_UNSTABLE 1 // for fvec_min_elem and fvec_quadratic_peak_pos
#include <aubio/aubio.h>

#include <algorithm>
#include <cmath>

namespace cadenza::features {

namespace {

constexpr smpl_t tolerance = 0.15f;

// An aubio vector over `n` floats that stay where they are.
fvec_t view(const float *data, int n) {
	return {static_cast<uint_t>(n), const_cast<smpl_t *>(data)};
}

} // namespace

PitchYinFast::PitchYinFast(int hop, int sample_rate) :
		hop_(hop), size_(4 * hop), half_(2 * hop), rate_(sample_rate), fft_(4 * hop) {
	history_.assign(static_cast<size_t>(hop_) * (3 + max_group), 0.0f);
	for (auto &spectrum : spectra_) {
		spectrum.assign(static_cast<size_t>(size_), 0.0f);
	}
	yin_batch_.assign(static_cast<size_t>(half_), lanes::Batch{});
	running_batch_.assign(static_cast<size_t>(half_), lanes::Batch{});
	running_.assign(static_cast<size_t>(max_group) * static_cast<size_t>(half_), 0.0f);
	yin_.assign(static_cast<size_t>(max_group) * static_cast<size_t>(half_), 0.0f);
	spectra_batch_.assign(static_cast<size_t>(size_), lanes::Batch{});
	windows_batch_.assign(static_cast<size_t>(size_), lanes::Batch{});
}

PitchYinFast::Pitch PitchYinFast::push(const float *hop_samples) {
	Pitch pitch;
	push_hops(hop_samples, 1, &pitch);
	return pitch;
}

void PitchYinFast::push_hops(const float *hops, int count, Pitch *out) {
	float *x = history_.data(); // window i of the group starts at x + i * hop_
	while (count > 0) {
		const int group = std::min(count, max_group);
		std::copy_n(hops, group * hop_, x + 3 * hop_);
		if (group >= min_batched) {
			track_batch(x, group, out);
		} else {
			for (int i = 0; i < group; ++i) {
				out[i] = track_one(x + i * hop_, hops_ + i);
			}
		}
		std::copy(x + group * hop_, x + (group + 3) * hop_, x); // the last three hops stay
		hops_ += group;
		hops += group * hop_;
		out += group;
		count -= group;
	}
}

// Each window's newest half, zero-padded, transformed; the one two hops before is its first
// half's. Then r(tau) from the two, transformed back, and YIN on it.
PitchYinFast::Pitch PitchYinFast::track_one(const float *x, int64_t hop) {
	float *padded = fft_.data();
	std::copy_n(x + half_, half_, padded);
	std::fill(padded + half_, padded + size_, 0.0f);
	fft_.forward();
	std::copy_n(padded, size_, spectrum_of(hop));
	correlate(hop, padded);
	fft_.inverse();
	difference(x, padded);
	return pitch_of(0);
}

// track_one() for the `count` windows from x (hops hops_..), their transforms in one batch. The
// lanes past `count` transform whatever the history holds there, and are not kept.
void PitchYinFast::track_batch(const float *x, int count, Pitch *out) {
	lanes::Batch *batch = fft_.batch();
	const float *newest[max_group];
	float *kept[max_group];
	for (int i = 0; i < max_group; ++i) {
		newest[i] = x + i * hop_ + half_;
		kept[i] = spectrum_of(hops_ + i);
	}
	lanes::interleave(newest, half_, batch);
	std::fill(batch + half_, batch + size_, lanes::Batch{});
	fft_.forward_batch();
	lanes::deinterleave(batch, size_, kept, count);
	correlate_batch(hops_);
	fft_.inverse_batch();
	difference_batch(x, count);
	for (int i = 0; i < count; ++i) {
		out[i] = pitch_of(i);
	}
}

// correlate() for the windows of a batch, hops `first`.. on, lane by lane in the batch, in place:
// the same arithmetic in each lane.
void PitchYinFast::correlate_batch(int64_t first) {
	const float *f1[max_group];
	for (int i = 0; i < max_group; ++i) {
		f1[i] = spectrum_of(first - 2 + i);
	}
	lanes::interleave(f1, size_, spectra_batch_.data());
	auto before = [&](int j) -> const lanes::Batch & { return spectra_batch_[static_cast<size_t>(j)]; };
	lanes::Batch *p = fft_.batch();
	for (const int at : {0, 1}) {
		const lanes::Batch a = before(at);
		p[at] = a * (a + p[at]) + 0.0f;
	}
	auto term = [&](int k, float sign) {
		const lanes::Batch ar = before(2 * k), ai = before(2 * k + 1);
		const lanes::Batch xr = ar + sign * p[2 * k], xi = ai + sign * p[2 * k + 1];
		p[2 * k] = ar * xr + ai * xi;
		p[2 * k + 1] = ar * xi - ai * xr;
	};
	const int half = size_ / 2;
	term(1, -1.0f);
	for (int k = 2; k < half; k += 2) {
		term(k, 1.0f);
		term(k + 1, -1.0f);
	}
}

// YIN's difference function d(tau) = sum(x[j]^2, j < W) + sum(x[j]^2, tau <= j < tau + W) - 2 r(tau)
// for each lag tau < W, and its running sum from tau = 1 for dip(), in one pass: the two sums'
// chains of additions then overlap.
void PitchYinFast::difference(const float *x, const float *correlation) {
	smpl_t head = 0.0f;
	for (int j = 0; j < half_; ++j) {
		head += x[j] * x[j];
	}
	hop_energy_[0] = hop_energy(x + size_ - hop_);
	smpl_t *yin = yin_.data(), *running = running_.data();
	constexpr smpl_t scale = 2.0f;
	smpl_t moving = head, sum = 0.0f;
	yin[0] = (head + moving) - scale * correlation[0];
	for (int tau = 1; tau < half_; ++tau) {
		moving = moving - x[tau - 1] * x[tau - 1] + x[tau + half_ - 1] * x[tau + half_ - 1];
		yin[tau] = (head + moving) - scale * correlation[tau];
		sum += yin[tau];
		running[tau] = sum;
	}
}

// difference() for the windows of a batch (window i at x + i * hop_), their r(tau) in
// fft_.batch(), lane by lane: the same chains of additions, all in flight; the first `count` kept.
void PitchYinFast::difference_batch(const float *x, int count) {
	using lanes::Batch;
	const float *windows[max_group];
	float *yins[max_group], *runnings[max_group];
	for (int i = 0; i < max_group; ++i) {
		windows[i] = x + i * hop_;
		yins[i] = yin_.data() + static_cast<size_t>(i) * static_cast<size_t>(half_);
		runnings[i] = running_.data() + static_cast<size_t>(i) * static_cast<size_t>(half_);
	}
	lanes::interleave(windows, size_, windows_batch_.data());
	auto at = [&](int j) -> const Batch & { return windows_batch_[static_cast<size_t>(j)]; };
	Batch head{};
	for (int j = 0; j < half_; ++j) {
		const Batch v = at(j);
		head += v * v;
	}
	Batch newest{}; // hop_energy() of each window's newest hop, lane by lane
	for (int j = size_ - hop_; j < size_; ++j) {
		const Batch v = at(j);
		newest += v * v;
	}
	for (int i = 0; i < count; ++i) {
		hop_energy_[i] = newest[i];
	}
	Batch *yin = yin_batch_.data(), *running = running_batch_.data();
	const Batch *correlation = fft_.batch();
	constexpr smpl_t scale = 2.0f;
	Batch moving = head, sum{};
	yin[0] = (head + moving) - scale * correlation[0];
	for (int tau = 1; tau < half_; ++tau) {
		const Batch out = at(tau - 1), in = at(tau + half_ - 1);
		moving = moving - out * out + in * in;
		yin[tau] = (head + moving) - scale * correlation[tau];
		sum += yin[tau];
		running[tau] = sum;
	}
	lanes::deinterleave(yin, half_, yins, count);
	lanes::deinterleave(running, half_, runnings, count);
}

// The period of window `x` from the difference function in `lane` of yin_ and running_, and the
// silence test on its newest hop.
PitchYinFast::Pitch PitchYinFast::pitch_of(int lane) {
	smpl_t *yin = yin_.data() + static_cast<size_t>(lane) * static_cast<size_t>(half_);
	const smpl_t period = dip(yin, running_.data() + static_cast<size_t>(lane) * static_cast<size_t>(half_));
	const smpl_t hz = period > 0.0f ? static_cast<smpl_t>(rate_) / period : 0.0f;
	Pitch pitch;
	pitch.midi = silent(hop_energy_[lane]) ? 0.0f : aubio_freqtomidi(hz);
	pitch.confidence = 1.0f - yin[peak_];
	return pitch;
}

// aubio_level_lin's sum of squares, in its order.
float PitchYinFast::hop_energy(const float *hop) const {
	smpl_t energy = 0.0f;
	for (int j = 0; j < hop_; ++j) {
		energy += hop[j] * hop[j];
	}
	return energy;
}

// aubio_silence_detection(hop, silence_db) from the hop's energy: aubio_db_spl's level, computed in
// double and returned as a float, under the threshold.
bool PitchYinFast::silent(float energy) const {
	constexpr double decibels_per_decade = 10.0;
	const auto level = static_cast<smpl_t>(
			decibels_per_decade * std::log10(energy / static_cast<smpl_t>(static_cast<uint_t>(hop_))));
	return level < silence_db;
}

// r(tau) for window `hop`: the inverse FFT of conj(F1) (F1 + (-1)^k F2), F2 its newest half's
// spectrum and F1 that of two hops before, in RealFft's layout. Its imaginary parts are negated,
// which changes no bit of the products: conj(F1) (F1 + s F2) has real part ar xr + ai xi and,
// negated, imaginary part ar (-xi) - (-ai) xr.
void PitchYinFast::correlate(int64_t hop, float *out) {
	const float *f1 = spectrum_of(hop - 2);
	const float *f2 = spectrum_of(hop);
	// The first and last bins, real: their sign is + (k = 0 and k = size / 2 are even).
	for (const int at : {0, 1}) {
		out[at] = f1[at] * (f1[at] + f2[at]) + 0.0f;
	}
	auto term = [&](int k, float sign) {
		const float ar = f1[2 * k], ai = f1[2 * k + 1]; // ai, xi: minus the imaginary parts
		const float xr = ar + sign * f2[2 * k], xi = ai + sign * f2[2 * k + 1];
		out[2 * k] = ar * xr + ai * xi;
		out[2 * k + 1] = ar * xi - ai * xr;
	};
	const int half = size_ / 2; // even
	term(1, -1.0f);
	for (int k = 2; k < half; k += 2) {
		term(k, 1.0f);
		term(k + 1, -1.0f);
	}
}

// The cumulative mean normalised difference, in place, from the running sums of the difference;
// the period at its first dip under the tolerance, else at its minimum, refined by a parabola (0
// for none). aubio normalises as it searches, lag by lag; here a stretch of lags at a time, with
// the same values and the same dip. Nothing reads the lags after the dip's next, which are left.
float PitchYinFast::dip(float *yin, const float *running) {
	yin[0] = 1.0f;
	constexpr int stretch = 4 * lanes::width;
	fvec_t yin_vector = view(yin, half_);
	int normalised = 1, period = 2;
	while (normalised < half_) {
		normalised = normalise(yin, running, normalised, std::min(half_, normalised + stretch));
		for (; period + 3 < half_ && period + 1 < normalised; ++period) {
			if (yin[period] < tolerance && yin[period] < yin[period + 1]) {
				peak_ = period;
				return fvec_quadratic_peak_pos(&yin_vector, static_cast<uint_t>(peak_));
			}
		}
	}
	peak_ = last_minimum(yin);
	return fvec_quadratic_peak_pos(&yin_vector, static_cast<uint_t>(peak_));
}

// The cumulative mean normalisation of lags from..to - 1 in place: yin[tau] * tau / running[tau],
// 1 where the sum is zero; four lags at a time (lanes.h), the zero sums dividing 1 instead.
// Returns `to`.
int PitchYinFast::normalise(float *yin, const float *running, int from, int to) const {
	using namespace lanes;
	const Floats one = Floats{} + 1.0f;
	int tau = from;
	for (; tau + width <= to; tau += width) {
		const Floats r = load(running + tau), lags = Floats{0.0f, 1.0f, 2.0f, 3.0f} + static_cast<float>(tau);
		const Mask nonzero = r != 0.0f;
		store(yin + tau, select(nonzero, load(yin + tau) * (lags / select(nonzero, r, one)), one));
	}
	for (; tau < to; ++tau) {
		yin[tau] = running[tau] != 0.0f ? yin[tau] * (static_cast<smpl_t>(tau) / running[tau]) : 1.0f;
	}
	return to;
}

// fvec_min_elem of the half_ values `yin`: where its running comparison ends, the last of the
// smallest values (ties move it on). Four at a time: the least value, then its last place. A NaN,
// which that comparison treats in its own way, is left to fvec_min_elem itself.
int PitchYinFast::last_minimum(const float *yin) const {
	using namespace lanes;
	Floats least = load(yin);
	Mask unordered = least != least;
	for (int j = width; j < half_; j += width) {
		const Floats v = load(yin + j);
		unordered |= v != v;
		least = select(v < least, v, least);
	}
	bool any_nan = false;
	float smallest = least[0];
	for (int i = 0; i < width; ++i) {
		any_nan = any_nan || unordered[i] != 0;
		smallest = least[i] < smallest ? least[i] : smallest;
	}
	if (any_nan) {
		fvec_t yin_vector = view(yin, half_);
		return static_cast<int>(fvec_min_elem(&yin_vector));
	}
	for (int j = half_ - 1;; --j) {
		if (yin[j] == smallest) {
			return j;
		}
	}
}

} // namespace cadenza::features
