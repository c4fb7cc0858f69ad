#include "core/features/input_stage.h"

#include "core/features/lanes.h"

#include <algorithm>
#include <cmath>

namespace cadenza::features {

namespace {

constexpr float max_amplitude = 16.0f; // samples beyond +-16 full scale count as +-16

// Halvings of the input rate before analysis: audio from 40 kHz up is analysed at 20..40 kHz.
int halvings_for(int64_t sample_rate) {
	int halvings = 0;
	while ((sample_rate >> halvings) >= 40000) {
		++halvings;
	}
	return halvings;
}

// process() for mono, four samples at a time (lanes.h): each sample bounded to +-max_amplitude,
// NaN and infinity as 0 and counted in `sanitized`, plus 0 as in the plain loop's sum, to the bit.
// Returns how many samples it did, a multiple of four.
int64_t bounded_mono(const float *in, int64_t count, float *out, int64_t &sanitized) {
	using namespace lanes;
	const Floats zero = {}, low = zero - max_amplitude, high = zero + max_amplitude;
	Mask not_finite = {};
	int64_t i = 0;
	for (; i + width <= count; i += width) {
		const Floats x = load(in + i);
		const Mask finite = (bits(x) & 0x7f800000) != 0x7f800000; // exponent not all ones
		not_finite -= ~finite;
		const Floats bounded = select(x < low, low, select(x > high, high, x));
		store(out + i, 0.0f + select(finite, bounded, zero));
	}
	sanitized += not_finite[0] + not_finite[1] + not_finite[2] + not_finite[3];
	return i;
}

} // namespace

InputStage::InputStage(int64_t sample_rate, int max_block) :
		decimator_(halvings_for(sample_rate), max_block),
		rate_(static_cast<double>(sample_rate) / static_cast<double>(1 << decimator_.stages())) {}

int InputStage::process(const float *interleaved, int64_t count, int channels, float *out) {
	const float scale = 1.0f / static_cast<float>(channels);
	int64_t i = channels == 1 ? bounded_mono(interleaved, count, out, sanitized_) : 0;
	for (; i < count; ++i) {
		float sum = 0.0f;
		for (int c = 0; c < channels; ++c) {
			const float x = interleaved[i * channels + c];
			if (std::isfinite(x)) {
				// Far past clipping is not music; bounding it keeps every spectrum finite.
				sum += std::clamp(x, -max_amplitude, max_amplitude);
			} else {
				++sanitized_;
			}
		}
		out[i] = sum * scale;
	}
	return decimator_.process(out, static_cast<int>(count), out);
}

} // namespace cadenza::features
