// The feature engine's input stage: interleaved PCM to mono at the analysis rate. Channels are
// averaged, NaN and infinite samples count as silence (and are counted), samples beyond 16 times
// full scale as 16, and audio from 40 kHz up is low-passed and halved (halfband.h) until its rate
// is below 40 kHz: 44.1 kHz is analysed at 22.05, 48, 96 and 192 kHz at 24 kHz.
//
// Real time: everything is made by the constructor; process() neither allocates nor locks.
#pragma once

#include "core/features/halfband.h"

#include <cstdint>

namespace cadenza::features {

class InputStage {
public:
	// Input blocks of up to `max_block` sample frames at `sample_rate`.
	InputStage(int64_t sample_rate, int max_block);

	// Downmixes `count` (<= max_block) sample frames and halves their rate into `out`, which holds
	// `count` floats; returns how many samples at the analysis rate it wrote.
	int process(const float *interleaved, int64_t count, int channels, float *out);

	double rate() const { return rate_; } // the analysis rate, Hz
	int halvings() const { return decimator_.stages(); }
	// Input samples taken but not yet out of the halving filters.
	int pending() const { return decimator_.pending(); }
	// How much later than the input the analysed audio is, in input samples.
	double delay_samples() const { return decimator_.delay_samples(); }
	// Samples that were NaN or infinite and were replaced by silence.
	int64_t sanitized_samples() const { return sanitized_; }

private:
	HalfbandDecimator decimator_;
	double rate_;
	int64_t sanitized_ = 0;
};

} // namespace cadenza::features
