#include "core/features/audio_analyzer.h"
#include "core/features/onset_realign.h"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace cadenza::features;

namespace {

// Frames 0 .. count - 1, an onset flagged on each of `flagged` with strength 0.1 x its index, and
// a novelty of 0.05 elsewhere.
std::vector<Frame> stream(int count, const std::vector<int> &flagged) {
	std::vector<Frame> frames(static_cast<size_t>(count));
	for (int k = 0; k < count; ++k) {
		frames[static_cast<size_t>(k)].index = k;
		frames[static_cast<size_t>(k)][Channel::OnsetStrength] = 0.05f;
	}
	for (const int k : flagged) {
		frames[static_cast<size_t>(k)][Channel::Onset] = 1.0f;
		frames[static_cast<size_t>(k)][Channel::OnsetStrength] = 0.1f * static_cast<float>(k);
	}
	return frames;
}

std::vector<Frame> realigned(const std::vector<Frame> &in, int lag) {
	OnsetRealigner realigner(lag);
	std::vector<Frame> out;
	auto keep = [&](const Frame &f) { out.push_back(f); };
	for (const Frame &f : in) {
		realigner.push(f, keep);
	}
	realigner.flush(keep);
	return out;
}

std::vector<int> onsets(const std::vector<Frame> &frames) {
	std::vector<int> at;
	for (const Frame &f : frames) {
		if (f[Channel::Onset] > 0.0f) {
			at.push_back(static_cast<int>(f.index));
		}
	}
	return at;
}

} // namespace

TEST_CASE("onset flags go back by the lag, every frame comes out once and in order") {
	const std::vector<Frame> out = realigned(stream(40, {3, 12, 14, 30, 39}), 5);
	REQUIRE(out.size() == 40);
	for (size_t k = 0; k < out.size(); ++k) {
		CHECK(out[k].index == static_cast<int64_t>(k));
	}
	// 3 is within the first 5 frames: frame 0. Two flags 2 frames apart stay 2 apart.
	CHECK(onsets(out) == std::vector<int>{0, 7, 9, 25, 34});
	// The onset's strength goes with it; the flagging frame keeps its novelty, without the flag.
	CHECK(out[7][Channel::OnsetStrength] == doctest::Approx(1.2f));
	CHECK(out[12][Channel::OnsetStrength] == doctest::Approx(1.2f));
	CHECK(out[34][Channel::OnsetStrength] == doctest::Approx(3.9f));
	CHECK(out[6][Channel::OnsetStrength] == doctest::Approx(0.05f));
}

TEST_CASE("a frame is handed out only once the frames that can flag its onsets are in") {
	OnsetRealigner realigner(4);
	std::vector<Frame> out;
	const std::vector<Frame> in = stream(10, {6});
	for (int k = 0; k < 10; ++k) {
		realigner.push(in[static_cast<size_t>(k)], [&](const Frame &f) { out.push_back(f); });
		CHECK(out.size() == static_cast<size_t>(k >= 4 ? k - 3 : 0));
	}
	CHECK(out[2][Channel::Onset] == 1.0f); // flagged on 6, handed out when 6 was in
	realigner.flush([&](const Frame &f) { out.push_back(f); });
	CHECK(out.size() == 10);
	CHECK(onsets(out) == std::vector<int>{2});
}

TEST_CASE("no lag leaves the frames as they are") {
	const std::vector<Frame> in = stream(20, {0, 5, 6, 19});
	const std::vector<Frame> out = realigned(in, 0);
	REQUIRE(out.size() == in.size());
	for (size_t k = 0; k < in.size(); ++k) {
		CHECK(out[k].values == in[k].values);
	}
}

TEST_CASE("the analyser's onset delay is aubio's 4.3 hops at every rate: 50 ms at 44.1 kHz") {
	for (const int64_t rate : {16000, 22050, 44100, 48000, 96000}) {
		std::string error;
		auto analyzer = AudioAnalyzer::create({rate, 100, DeltaMode::Causal}, &error);
		REQUIRE(analyzer);
		CHECK(analyzer->onset_delay_seconds() ==
				doctest::Approx(4.3 / 2.0 * analyzer->window_seconds()).epsilon(0.002));
		if (rate == 44100) {
			CHECK(analyzer->onset_delay_seconds() == doctest::Approx(0.0499).epsilon(0.01));
		}
	}
}
