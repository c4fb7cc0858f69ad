#include "core/features/audio_analyzer.h"
#include "core/features/capture_drain.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

using namespace cadenza::features;

namespace {

constexpr int64_t rate = 44100;
constexpr int64_t fps = 100;

// A capture as LiveAnalysis's worker sees it: `ready` frames of a tone to read, `dropped` frames
// the capture could not keep.
struct FakeCapture {
	int64_t ready = 0, dropped = 0, read_so_far = 0;
	int64_t available() { return ready; }
	int64_t read(float *interleaved, int64_t count) {
		const int64_t n = std::min(count, ready);
		for (int64_t i = 0; i < n; ++i) {
			const auto value = static_cast<float>(0.3 * std::sin(0.05 * static_cast<double>(read_so_far + i)));
			interleaved[2 * i] = interleaved[2 * i + 1] = value;
		}
		ready -= n;
		read_so_far += n;
		return n;
	}
	int64_t discarded() { return dropped; }
};

std::unique_ptr<AudioAnalyzer> analyzer() {
	std::string error;
	auto made = AudioAnalyzer::create({rate, fps, DeltaMode::Causal}, &error);
	REQUIRE_MESSAGE(made, error);
	return made;
}

} // namespace

// The hang it guards against: a worker that made up all the dropped audio in one go did not look
// at its stop flag until it was done, and the main thread joins it when a player stops. Where the
// analysis is slower than the mix the backlog grows while it is analysed, and the join never ends.
TEST_CASE("a pass makes up at most one chunk of dropped audio, however much was dropped") {
	auto engine = analyzer();
	FakeCapture capture;
	capture.dropped = 10 * 60 * rate; // ten minutes the worker missed (a stall, a debugger, a slow machine)
	CaptureDrain drain;
	int64_t frames = 0;
	const auto start = std::chrono::steady_clock::now();
	const bool more = drain.pass(capture, *engine, [&](const Frame &) { ++frames; });
	const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
	CHECK_MESSAGE(frames <= CaptureDrain::chunk_frames * fps / rate + 1,
			"one pass analysed " << frames << " frames (" << seconds
								 << " s): the dropped audio must be made up a chunk a pass, so a stop is seen");
	CHECK(more);
	CHECK(drain.backlog(capture) == capture.dropped - CaptureDrain::chunk_frames);
}

TEST_CASE("a pass reads at most one chunk of the capture and says whether more is waiting") {
	auto engine = analyzer();
	FakeCapture capture;
	capture.ready = 3 * CaptureDrain::chunk_frames + 100;
	CaptureDrain drain;
	int64_t passes = 0;
	while (drain.pass(capture, *engine, [](const Frame &) {})) {
		++passes;
	}
	CHECK(passes == 3);
	CHECK(capture.ready == 0);
	CHECK_FALSE(drain.pass(capture, *engine, [](const Frame &) {})); // drained: the worker sleeps
}

TEST_CASE("dropped audio counts on the frames' clock: it is made up as silence, in passes") {
	auto engine = analyzer();
	FakeCapture capture;
	capture.ready = 2 * rate;	// two seconds heard
	capture.dropped = 3 * rate; // three seconds lost
	CaptureDrain drain;
	int64_t frames = 0;
	int64_t passes = 1;
	while (drain.pass(capture, *engine, [&](const Frame &) { ++frames; })) {
		++passes;
	}
	CHECK(drain.backlog(capture) == 0);
	CHECK(passes >= 3 * rate / CaptureDrain::chunk_frames);
	CHECK(std::abs(frames - 5 * fps) <= 1); // five seconds of frames
}
