// Halving the sample rate, streaming: each stage low-passes with a half-band FIR (47 taps,
// Kaiser window, about 80 dB of stopband rejection) and keeps every second sample. Its state
// carries from one sample to the next, so the output does not depend on how the input is cut up.
//
// The feature engine analyses audio from 40 kHz up at half (or a quarter, an eighth) of its rate,
// 20..40 kHz, with FFTs half (...) as long. A stage passes 0..0.38 of its output rate (8.4 kHz at
// 22.05 kHz, so all of the MFCC's 0..8 kHz) to within 1e-4, and rejects by 80 dB what would fold
// onto it; 0.38..0.5 of the output rate keeps some aliased energy from just above it.
#pragma once

#include "core/features/lanes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace cadenza::features {

class HalfbandDecimator {
public:
	static constexpr int taps = 47;				 // odd; the centre tap is 1/2, every other one 0
	static constexpr int side = (taps + 1) / 4;	 // nonzero taps on each side of the centre
	static constexpr int delay = (taps - 1) / 2; // in input samples of the stage
	static constexpr double kaiser_beta = 7.857; // 80 dB: 0.1102 * (80 - 8.7)
	static constexpr double centre_tap = 0.5;	 // h[delay]

	// The nonzero coefficients beside the centre, nearest first: h[centre +- (2j + 1)].
	static std::array<double, side> coefficients() {
		std::array<double, side> h{};
		auto bessel_i0 = [](double x) {
			double sum = 1.0, term = 1.0;
			for (int k = 1; k < 40; ++k) {
				term *= (x / (2.0 * k)) * (x / (2.0 * k));
				sum += term;
			}
			return sum;
		};
		for (int j = 0; j < side; ++j) {
			const int n = 2 * j + 1;
			const double r = static_cast<double>(n) / delay;
			const double window = bessel_i0(kaiser_beta * std::sqrt(1.0 - r * r)) / bessel_i0(kaiser_beta);
			h[static_cast<size_t>(j)] = std::sin(std::numbers::pi * n / 2.0) / (std::numbers::pi * n) * window;
		}
		// A gain of exactly 1 at 0 Hz: the side taps sum to 1/4 on each side of the centre's 1/2.
		double sum = 0.0;
		for (const double x : h) {
			sum += x;
		}
		const double each_side = (1.0 - centre_tap) / 2.0;
		for (double &x : h) {
			x *= each_side / sum;
		}
		return h;
	}

	// The whole filter, h[0..taps): centre_tap at `delay`, coefficients() at the odd distances from
	// it, zeros at the even ones.
	static std::array<double, taps> impulse_response() {
		const auto h = coefficients();
		std::array<double, taps> response{};
		response[delay] = centre_tap;
		for (int j = 0; j < side; ++j) {
			const int distance = 2 * j + 1;
			response[static_cast<size_t>(delay - distance)] = h[static_cast<size_t>(j)];
			response[static_cast<size_t>(delay + distance)] = h[static_cast<size_t>(j)];
		}
		return response;
	}

	// `stages` halvings (0 passes samples through) of blocks up to `max_block` samples. Allocates;
	// process() does not.
	HalfbandDecimator(int stages, int max_block) : stages_(static_cast<size_t>(stages)) {
		const auto h = coefficients();
		for (int j = 0; j < side; ++j) {
			h_[static_cast<size_t>(j)] = static_cast<float>(h[static_cast<size_t>(j)]);
		}
		for (Stage &stage : stages_) {
			stage.buffer.assign(static_cast<size_t>(taps - 1 + max_block), 0.0f);
		}
		taps_phase_.assign(static_cast<size_t>(max_block / 2 + taps), 0.0f);
		centre_phase_.assign(static_cast<size_t>(max_block / 2 + 1), 0.0f);
	}

	int stages() const { return static_cast<int>(stages_.size()); }
	// Input samples by which the output lags, at the input rate.
	double delay_samples() const {
		double d = 0.0;
		for (size_t s = 0; s < stages_.size(); ++s) {
			d += static_cast<double>(delay) * static_cast<double>(1 << s);
		}
		return d;
	}
	// Input samples taken since the last output sample, 0 .. 2^stages - 1.
	int pending() const {
		int pending = 0;
		for (size_t s = 0; s < stages_.size(); ++s) {
			pending |= stages_[s].odd ? 1 << s : 0;
		}
		return pending;
	}

	// Filters `n` (<= max_block) input samples into `out`, which may be `in`; returns how many
	// output samples it wrote. Each output sample comes with the second input sample of its pair.
	int process(const float *in, int n, float *out) {
		for (Stage &stage : stages_) {
			// The stage's last taps - 1 inputs, then this block: every window is contiguous.
			float *buffer = stage.buffer.data();
			std::copy_n(in, n, buffer + taps - 1);
			// Output m filters window[2m .. 2m + taps): its nonzero side taps all fall on samples of
			// one parity, gathered in taps_phase_, and its centre on the other, so the sums run over
			// contiguous memory (each summed centre first, then the taps nearest first, whatever the
			// block size).
			const float *window = buffer + (stage.odd ? 0 : 1);
			const int produced = (n + (stage.odd ? 1 : 0)) / 2;
			float *phase = taps_phase_.data(), *centre = centre_phase_.data();
			for (int i = 0; i < produced + 2 * side - 1; ++i) {
				phase[i] = window[2 * i];
			}
			for (int i = 0; i < produced; ++i) {
				centre[i] = window[2 * i + delay];
			}
			// Eight outputs at a time, in two vectors (lanes.h) through all the taps.
			using namespace lanes;
			int m = 0;
			for (; m + 2 * width <= produced; m += 2 * width) {
				Floats sum[2];
				for (int r = 0; r < 2; ++r) {
					sum[r] = static_cast<float>(centre_tap) * load(centre + m + r * width);
				}
				for (int j = 0; j < side; ++j) {
					const float h = h_[static_cast<size_t>(j)];
					for (int r = 0; r < 2; ++r) {
						const int at = m + r * width;
						sum[r] += h * (load(phase + at + side - 1 - j) + load(phase + at + side + j));
					}
				}
				for (int r = 0; r < 2; ++r) {
					store(out + m + r * width, sum[r]);
				}
			}
			for (; m < produced; ++m) {
				float sum = static_cast<float>(centre_tap) * centre[m];
				for (int j = 0; j < side; ++j) {
					sum += h_[static_cast<size_t>(j)] * (phase[m + side - 1 - j] + phase[m + side + j]);
				}
				out[m] = sum;
			}
			stage.odd = (stage.odd + n) % 2 != 0;
			std::copy(buffer + n, buffer + n + taps - 1, buffer);
			in = out;
			n = produced;
		}
		if (stages_.empty() && out != in) {
			std::copy_n(in, n, out);
		}
		return n;
	}

private:
	struct Stage {
		std::vector<float> buffer;
		bool odd = false; // one input of a pair taken
	};

	std::vector<float> taps_phase_, centre_phase_; // scratch of process(): the two parities of a window
	std::vector<Stage> stages_;
	std::array<float, side> h_{};
};

} // namespace cadenza::features
