// libFuzzer target: the PCM path of the feature engine. The input picks a sample rate, frame rate,
// delta mode, channel count and chunk sizes, and the rest is raw float samples (NaN, infinities,
// denormals and huge values included). Every frame must come out finite, in order, on its clock.
#include "core/features/audio_analyzer.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace cadenza::features;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
	if (size < 4) {
		return 0;
	}
	static constexpr int64_t rates[] = {8000, 11025, 16000, 22050, 44100, 48000, 96000, 192000};
	static constexpr int64_t fps[] = {30, 60, 100, 1, 1000, 144};
	const AudioAnalyzerSettings settings{
			rates[data[0] % 8], fps[data[1] % 6], data[2] & 1 ? DeltaMode::Centred : DeltaMode::Causal};
	const int channels = 1 + (data[2] >> 1) % 2;
	const size_t chunk = 1 + data[3] * 37u;
	data += 4;
	size -= 4;
	std::vector<float> samples(size / sizeof(float));
	if (!samples.empty()) {
		std::memcpy(samples.data(), data, samples.size() * sizeof(float));
	}

	std::string error;
	auto analyzer = AudioAnalyzer::create(settings, &error);
	if (!analyzer) {
		std::abort(); // every setting above is valid
	}
	int64_t expected = 0;
	auto check = [&](const Frame &frame) {
		if (frame.index != expected++ || frame.time != static_cast<double>(frame.index) / settings.frame_rate) {
			std::abort();
		}
		for (int c = 0; c < channel_count; ++c) {
			if (!std::isfinite(frame.values[static_cast<size_t>(c)])) {
				std::fprintf(stderr, "frame %lld: %s is %f\n", static_cast<long long>(frame.index),
						std::string(info(static_cast<Channel>(c)).name).c_str(), frame.values[static_cast<size_t>(c)]);
				std::abort();
			}
		}
	};
	const int64_t total = static_cast<int64_t>(samples.size()) / channels;
	for (int64_t at = 0; at < total;) {
		const int64_t n = std::min<int64_t>(static_cast<int64_t>(chunk), total - at);
		analyzer->push(samples.data() + at * channels, n, channels, check);
		at += n;
	}
	analyzer->flush(check);
	return 0;
}
