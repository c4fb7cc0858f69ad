#include "core/features/audio_analyzer.h"
#include "core/features/halfband.h"
#include "core/features/wav_source.h"

#include "allocation_counter.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

using namespace cadenza::features;

namespace {

// A few seconds of music-like sound: decaying tones on a pulse, with a little noise.
std::vector<float> test_signal(int64_t sample_rate, double seconds, double bpm = 120.0, uint32_t seed = 1) {
	std::mt19937 rng(seed);
	std::normal_distribution<float> noise(0.0f, 0.01f);
	const auto n = static_cast<size_t>(seconds * sample_rate);
	std::vector<float> out(n);
	const double beat = 60.0 / bpm;
	const double notes[] = {220.0, 277.18, 329.63, 440.0};
	for (size_t i = 0; i < n; ++i) {
		const double t = static_cast<double>(i) / sample_rate;
		const auto k = static_cast<int>(t / beat);
		const double since = t - k * beat;
		const double f = notes[k % 4];
		out[i] = static_cast<float>(0.5 * std::exp(-since * 4.0) * std::sin(2 * std::numbers::pi * f * t)) + noise(rng);
	}
	return out;
}

// 64 chunk sizes from 1 to `largest`, drawn from `seed`.
std::vector<int64_t> random_chunks(uint32_t seed, int64_t largest) {
	std::mt19937 rng(seed);
	std::uniform_int_distribution<int64_t> size(1, largest);
	std::vector<int64_t> chunks(64);
	for (int64_t &c : chunks) {
		c = size(rng);
	}
	return chunks;
}

std::vector<Frame> analyse(const AudioAnalyzerSettings &settings, const std::vector<float> &audio,
		const std::vector<int64_t> &chunks, int channels = 1) {
	std::string error;
	auto analyzer = AudioAnalyzer::create(settings, &error);
	REQUIRE_MESSAGE(analyzer, error);
	std::vector<Frame> frames;
	auto keep = [&](const Frame &f) { frames.push_back(f); };
	const int64_t total = static_cast<int64_t>(audio.size()) / channels;
	int64_t at = 0;
	for (size_t c = 0; at < total; ++c) {
		const int64_t n = std::min(chunks[c % chunks.size()], total - at);
		analyzer->push(audio.data() + at * channels, n, channels, keep);
		at += n;
	}
	analyzer->flush(keep);
	return frames;
}

bool identical(const std::vector<Frame> &a, const std::vector<Frame> &b) {
	if (a.size() != b.size()) {
		return false;
	}
	for (size_t i = 0; i < a.size(); ++i) {
		if (a[i].index != b[i].index || a[i].time != b[i].time ||
				std::memcmp(a[i].values.data(), b[i].values.data(), sizeof(a[i].values)) != 0) {
			return false;
		}
	}
	return true;
}

// The frames of analyse_offline(), after `pushed` sample frames through push(), its reader handing
// out the rest in `chunks` (each at most what it is asked for).
std::vector<Frame> analyse_offline(const AudioAnalyzerSettings &settings, const std::vector<float> &audio,
		const std::vector<int64_t> &chunks, int channels = 1, int64_t pushed = 0, int64_t *sanitized = nullptr) {
	std::string error;
	auto analyzer = AudioAnalyzer::create(settings, &error);
	REQUIRE_MESSAGE(analyzer, error);
	std::vector<Frame> frames;
	auto keep = [&](const Frame &f) { frames.push_back(f); };
	analyzer->push(audio.data(), pushed, channels, keep);
	const int64_t total = static_cast<int64_t>(audio.size()) / channels;
	int64_t at = pushed;
	size_t c = 0;
	analyzer->analyse_offline(
			channels,
			[&](float *interleaved, int64_t capacity) {
				const int64_t n = std::min({chunks[c++ % chunks.size()], capacity, total - at});
				std::copy_n(audio.data() + at * channels, n * channels, interleaved);
				at += n;
				return n;
			},
			keep);
	if (sanitized) {
		*sanitized = analyzer->sanitized_samples();
	}
	return frames;
}

} // namespace

TEST_CASE("the same audio in any chunking gives the same frames, bit for bit") {
	for (const int64_t sample_rate : {44100, 22050}) {
		const std::vector<float> audio = test_signal(sample_rate, 3.0);
		for (const int64_t fps : {30, 60, 100}) {
			for (const DeltaMode delta : {DeltaMode::Causal, DeltaMode::Centred}) {
				const AudioAnalyzerSettings settings{sample_rate, fps, delta};
				const auto whole = analyse(settings, audio, {static_cast<int64_t>(audio.size())});
				CHECK(identical(whole, analyse(settings, audio, {1})));
				CHECK(identical(whole, analyse(settings, audio, {441, 7, 4096, 1, 333})));
				CHECK(identical(whole,
						analyse(settings, audio, random_chunks(static_cast<uint32_t>(sample_rate + fps), 5000))));
			}
		}
	}
}

TEST_CASE("chunking does not matter at any sample rate, through the rate halvings too") {
	for (const int64_t sample_rate : {8000, 32000, 48000, 96000, 192000}) {
		CAPTURE(sample_rate);
		const std::vector<float> audio = test_signal(sample_rate, 2.0);
		const AudioAnalyzerSettings settings{sample_rate, 100, DeltaMode::Centred};
		const auto whole = analyse(settings, audio, {static_cast<int64_t>(audio.size())});
		CHECK(identical(whole, analyse(settings, audio, {1})));
		CHECK(identical(whole, analyse(settings, audio, {441, 7, 4096, 1, 333, 4097, 2})));
		CHECK(identical(whole, analyse(settings, audio, random_chunks(static_cast<uint32_t>(sample_rate), 20000))));
	}
}

TEST_CASE("offline analysis on two threads gives push()'s frames, bit for bit, at any rate and chunking") {
	for (const int64_t sample_rate : {8000, 22050, 44100, 48000, 96000, 192000}) {
		for (const int channels : {1, 2}) {
			CAPTURE(sample_rate);
			CAPTURE(channels);
			const std::vector<float> mono = test_signal(sample_rate, 3.0, 100.0, static_cast<uint32_t>(sample_rate));
			std::vector<float> audio(mono.size() * static_cast<size_t>(channels));
			for (size_t i = 0; i < audio.size(); ++i) {
				// A second channel of its own, and a few NaNs for the sanitiser's count.
				audio[i] = i % 2 ? 0.5f * mono[(i * 7) % mono.size()] : mono[i / static_cast<size_t>(channels)];
			}
			audio[777] = std::numeric_limits<float>::quiet_NaN();
			const int64_t frames_in = static_cast<int64_t>(mono.size());
			for (const DeltaMode delta : {DeltaMode::Causal, DeltaMode::Centred}) {
				const AudioAnalyzerSettings settings{sample_rate, sample_rate == 22050 ? 60 : 100, delta};
				const auto pushed = analyse(settings, audio, {frames_in}, channels);
				int64_t sanitized = 0;
				CHECK(identical(pushed, analyse_offline(settings, audio, {4096}, channels, 0, &sanitized)));
				CHECK(sanitized == 1);
				CHECK(identical(pushed, analyse_offline(settings, audio, {1, 4095, 300, 7}, channels)));
				CHECK(identical(
						pushed, analyse_offline(settings, audio,
										random_chunks(static_cast<uint32_t>(sample_rate + channels), 4096), channels)));
				// Going on from a stream pushed partway, inside a hop and a frame.
				CHECK(identical(pushed, analyse_offline(settings, audio, {4096}, channels, 12345)));
			}
		}
	}
}

TEST_CASE("offline analysis of no audio gives push()'s frames for no audio") {
	std::string error;
	auto analyzer = AudioAnalyzer::create({48000, 100, DeltaMode::Centred}, &error);
	std::vector<Frame> pushed;
	auto keep = [&](const Frame &f) { pushed.push_back(f); };
	analyzer->push(nullptr, 0, 1, keep); // frame 0, whose audio (none) is all in
	analyzer->flush(keep);
	CHECK(pushed.size() == 1);
	CHECK(identical(pushed, analyse_offline({48000, 100, DeltaMode::Centred}, {}, {4096})));
}

TEST_CASE("an exception from on_frame comes out of offline analysis, its reading thread stopped") {
	std::string error;
	auto analyzer = AudioAnalyzer::create({48000, 100, DeltaMode::Causal}, &error);
	const std::vector<float> audio = test_signal(48000, 10.0);
	int64_t at = 0, frames = 0;
	auto read = [&](float *out, int64_t capacity) {
		const int64_t n = std::min(capacity, static_cast<int64_t>(audio.size()) - at);
		std::copy_n(audio.data() + at, n, out);
		at += n;
		return n;
	};
	CHECK_THROWS_AS(analyzer->analyse_offline(1, read,
							[&](const Frame &) {
								if (++frames == 50) {
									throw std::runtime_error("stop");
								}
							}),
			std::runtime_error);
	CHECK(frames == 50);
	CHECK(at < static_cast<int64_t>(audio.size())); // the reader stopped before the end
}

TEST_CASE("audio from 40 kHz up is analysed at half its rate or less, with the same hop and window in time") {
	std::string error;
	for (const auto &[input, analysed] :
			std::vector<std::pair<int64_t, double>>{{8000, 8000}, {32000, 32000}, {39999, 39999}, {40000, 20000},
					{44100, 22050}, {48000, 24000}, {96000, 24000}, {176400, 22050}, {192000, 24000}}) {
		CAPTURE(input);
		auto analyzer = AudioAnalyzer::create({input, 100, DeltaMode::Causal}, &error);
		REQUIRE(analyzer);
		CHECK(analyzer->analysis_rate() == analysed);
	}
	auto at = [&](int64_t rate) { return AudioAnalyzer::create({rate, 100, DeltaMode::Causal}, &error); };
	CHECK(at(48000)->window_seconds() == at(192000)->window_seconds());
	CHECK(at(44100)->window_seconds() == doctest::Approx(512.0 / 22050.0));
	CHECK(at(48000)->decimation_delay_seconds() == doctest::Approx(23.0 / 48000.0));
	CHECK(at(32000)->decimation_delay_seconds() == 0.0);
}

TEST_CASE("nothing on the audio path allocates: push and flush, mono and stereo, with and without rate halving") {
	for (const int64_t rate : {22050, 48000, 192000}) {
		for (const int channels : {1, 2, 3}) {
			CAPTURE(rate);
			CAPTURE(channels);
			std::string error;
			auto analyzer = AudioAnalyzer::create({rate, 60, DeltaMode::Centred}, &error);
			REQUIRE(analyzer);
			const std::vector<float> mono = test_signal(rate, 2.0);
			std::vector<float> audio(mono.size() * static_cast<size_t>(channels));
			for (size_t i = 0; i < audio.size(); ++i) {
				audio[i] = mono[i / static_cast<size_t>(channels)];
			}
			audio[1000] = std::numeric_limits<float>::quiet_NaN();
			int64_t frames = 0;
			auto count = [&](const Frame &) { ++frames; };
			const long before = cadenza::test::allocations();
			const int64_t total = static_cast<int64_t>(mono.size());
			for (int64_t at = 0, step = 1; at < total; at += step, step = step * 3 % 9973 + 1) {
				const int64_t n = std::min(step, total - at);
				analyzer->push(audio.data() + at * channels, n, channels, count);
			}
			analyzer->flush(count);
			CHECK(cadenza::test::allocations() == before);
			CHECK(frames == 121);
		}
	}
}

TEST_CASE("the half-band decimator: unit gain at 0 Hz, flat to 0.38 of its output rate, 80 dB against aliases") {
	// The amplitude of a sine at `cycles` per input sample after one halving, past the transient.
	auto gain = [](double cycles) {
		HalfbandDecimator decimator(1, 4096);
		std::vector<float> x(8192);
		for (size_t i = 0; i < x.size(); ++i) {
			x[i] = static_cast<float>(std::cos(2 * std::numbers::pi * cycles * static_cast<double>(i)));
		}
		std::vector<float> y(x.size());
		int made = decimator.process(x.data(), 4096, y.data());
		made += decimator.process(x.data() + 4096, 4096, y.data() + made);
		REQUIRE(made == 4096);
		float peak = 0.0f;
		for (int i = 1000; i < made; ++i) {
			peak = std::max(peak, std::fabs(y[static_cast<size_t>(i)]));
		}
		return peak;
	};
	CHECK(gain(0.0) == doctest::Approx(1.0f).epsilon(1e-5));
	for (const double passed : {0.01, 0.1, 0.15, 0.19}) {
		CAPTURE(passed);
		CHECK(gain(passed) == doctest::Approx(1.0f).epsilon(2e-4));
	}
	for (const double rejected : {0.33, 0.4, 0.49}) {
		CAPTURE(rejected);
		CHECK(gain(rejected) < 1e-4f); // -80 dB
	}
}

TEST_CASE("the half-band decimator gives the same samples whatever the blocks") {
	std::mt19937 rng(3);
	std::normal_distribution<float> noise;
	std::vector<float> x(20000);
	for (float &v : x) {
		v = noise(rng);
	}
	auto run = [&](int block) {
		HalfbandDecimator decimator(3, 4096);
		std::vector<float> out, buffer(4096);
		for (size_t at = 0; at < x.size(); at += static_cast<size_t>(block)) {
			const int n = static_cast<int>(std::min(x.size() - at, static_cast<size_t>(block)));
			const int made = decimator.process(x.data() + at, n, buffer.data());
			out.insert(out.end(), buffer.begin(), buffer.begin() + made);
		}
		return out;
	};
	const std::vector<float> whole = run(4096);
	CHECK(whole.size() == x.size() / 8);
	for (const int block : {1, 2, 3, 7, 8, 1000, 4095}) {
		CAPTURE(block);
		CHECK(run(block) == whole);
	}
}

TEST_CASE("the half-band decimator filters with its impulse_response(), keeping the second sample of each pair") {
	// What the features' schema says of the filter (and training/validate_features.py redoes).
	const auto h = HalfbandDecimator::impulse_response();
	constexpr int samples = 64;
	for (const int at : {0, 1}) { // an impulse on the first or the second sample of a pair
		CAPTURE(at);
		HalfbandDecimator decimator(1, samples);
		std::vector<float> x(samples, 0.0f), y(samples);
		x[static_cast<size_t>(at)] = 1.0f;
		const int made = decimator.process(x.data(), samples, y.data());
		REQUIRE(made == samples / 2);
		for (int m = 0; m < made; ++m) {
			CAPTURE(m);
			const int tap = 2 * m + 1 - at; // output m is input 2m + 1 convolved with h
			const double expected = tap < HalfbandDecimator::taps ? h[static_cast<size_t>(tap)] : 0.0;
			CHECK(y[static_cast<size_t>(m)] == doctest::Approx(expected).epsilon(1e-6));
		}
	}
}

TEST_CASE("frame k stands for time k / fps and never drifts, even at fractional hops") {
	const std::vector<float> audio = test_signal(22050, 10.0);
	const auto frames = analyse({22050, 60, DeltaMode::Causal}, audio, {1000});
	// Frames 0..600 end at or before 10 s of audio.
	REQUIRE(frames.size() == 601);
	for (size_t k = 0; k < frames.size(); ++k) {
		CHECK(frames[k].index == static_cast<int64_t>(k));
		CHECK(frames[k].time == static_cast<double>(k) / 60.0);
	}
}

TEST_CASE("a frame is handed out as soon as its audio and its look-ahead are in") {
	for (const DeltaMode delta : {DeltaMode::Causal, DeltaMode::Centred}) {
		std::string error;
		auto analyzer = AudioAnalyzer::create({44100, 100, delta}, &error);
		REQUIRE(analyzer);
		std::vector<float> audio(441 * 10, 0.1f);
		int64_t emitted = 0;
		analyzer->push(audio.data(), static_cast<int64_t>(audio.size()), 1, [&](const Frame &) { ++emitted; });
		// Audio up to frame 10's instant completes frames 0..10.
		CHECK(emitted == 11 - analyzer->lookahead_frames());
	}
}

TEST_CASE("stereo is downmixed: a signal in both channels equals the mono signal") {
	// Mono takes its own vectorised path: samples far past full scale, NaN, infinity and -0 included.
	std::vector<float> mono = test_signal(44100, 1.0);
	const float odd[] = {40.0f, -40.0f, 16.0f, -16.5f, std::numeric_limits<float>::quiet_NaN(),
			std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(), -0.0f, 1e-40f, 3.0f};
	for (size_t i = 0; i < std::size(odd); ++i) {
		mono[5000 + 3 * i] = odd[i];
	}
	std::vector<float> stereo(mono.size() * 2);
	for (size_t i = 0; i < mono.size(); ++i) {
		stereo[2 * i] = stereo[2 * i + 1] = mono[i];
	}
	for (const int64_t rate : {44100, 22050}) {
		const AudioAnalyzerSettings settings{rate, 100, DeltaMode::Causal};
		std::string error;
		auto analyzer = AudioAnalyzer::create(settings, &error);
		std::vector<Frame> frames;
		auto keep = [&](const Frame &f) { frames.push_back(f); };
		analyzer->push(mono.data(), 777, 1, keep); // blocks not a multiple of four
		analyzer->push(mono.data() + 777, static_cast<int64_t>(mono.size()) - 777, 1, keep);
		analyzer->flush(keep);
		CHECK(analyzer->sanitized_samples() == 3);
		CHECK(identical(frames, analyse(settings, stereo, {300}, 2)));
	}
}

TEST_CASE("silence gives finite, quiet, unvoiced frames") {
	const std::vector<float> silence(44100 * 2, 0.0f);
	for (const Frame &f : analyse({44100, 100, DeltaMode::Centred}, silence, {1024})) {
		for (float v : f.values) {
			REQUIRE(std::isfinite(v));
		}
		CHECK(f[Channel::Rms] == 0.0f);
		CHECK(f[Channel::Loudness] == -100.0f);
		CHECK(f[Channel::Voiced] == 0.0f);
		CHECK(f[Channel::Onset] == 0.0f);
		CHECK(f[Channel::NoteDensity] == 0.0f);
	}
}

TEST_CASE("NaN and infinite samples are counted and treated as silence") {
	std::vector<float> audio = test_signal(44100, 1.0);
	std::vector<float> cleaned = audio;
	for (size_t i = 1000; i < 1100; ++i) {
		audio[i] = i % 2 ? NAN : INFINITY;
		cleaned[i] = 0.0f;
	}
	std::string error;
	auto analyzer = AudioAnalyzer::create({44100, 100, DeltaMode::Causal}, &error);
	std::vector<Frame> frames;
	analyzer->push(audio.data(), static_cast<int64_t>(audio.size()), 1, [&](const Frame &f) { frames.push_back(f); });
	analyzer->flush([&](const Frame &f) { frames.push_back(f); });
	CHECK(analyzer->sanitized_samples() == 100);
	CHECK(identical(frames, analyse({44100, 100, DeltaMode::Causal}, cleaned, {static_cast<int64_t>(cleaned.size())})));
}

TEST_CASE("a steady 440 Hz tone is A4, voiced, with its energy and centroid where they belong") {
	std::vector<float> tone(44100 * 2);
	for (size_t i = 0; i < tone.size(); ++i) {
		tone[i] = 0.5f * static_cast<float>(std::sin(2 * std::numbers::pi * 440.0 * i / 44100.0));
	}
	const auto frames = analyse({44100, 100, DeltaMode::Causal}, tone, {4096});
	const Frame &f = frames[150];
	CHECK(f[Channel::Voiced] == 1.0f);
	CHECK(f[Channel::Pitch] == doctest::Approx(69.0f).epsilon(0.002));
	CHECK(f[Channel::PitchChange] == doctest::Approx(0.0f).epsilon(0.05));
	CHECK(f[Channel::Rms] == doctest::Approx(0.5f / std::numbers::sqrt2_v<float>).epsilon(0.02));
	CHECK(f[Channel::Loudness] ==
			doctest::Approx(20.0f * std::log10(0.5f / std::numbers::sqrt2_v<float>)).epsilon(0.02));
	CHECK(f[Channel::SpectralCentroid] == doctest::Approx(440.0f).epsilon(0.1));
	CHECK(f[Channel::Envelope] == doctest::Approx(f[Channel::Rms]).epsilon(0.05));
}

TEST_CASE("a pitch step is reported as a change relative to the previous note") {
	std::vector<float> audio(44100 * 2);
	for (size_t i = 0; i < audio.size(); ++i) {
		const double f = i < audio.size() / 2 ? 440.0 : 440.0 * std::pow(2.0, 3.0 / 12.0); // A4, then C5
		audio[i] = 0.5f * static_cast<float>(std::sin(2 * std::numbers::pi * f * i / 44100.0));
	}
	const auto frames = analyse({44100, 100, DeltaMode::Causal}, audio, {512});
	float largest_change = 0.0f;
	for (const Frame &f : frames) {
		largest_change = std::max(largest_change, f[Channel::PitchChange]);
	}
	CHECK(largest_change == doctest::Approx(3.0f).epsilon(0.05));
	CHECK(frames.back()[Channel::Pitch] == doctest::Approx(72.0f).epsilon(0.002));
}

TEST_CASE("out-of-range settings are refused with a message") {
	std::string error;
	CHECK_FALSE(AudioAnalyzer::create({4000, 100, DeltaMode::Causal}, &error));
	CHECK(error.find("4000") != std::string::npos);
	CHECK_FALSE(AudioAnalyzer::create({44100, 0, DeltaMode::Causal}, &error));
	CHECK(error.find("frame rate") != std::string::npos);
	CHECK(AudioAnalyzer::create({8000, 30, DeltaMode::Causal}, &error));
	CHECK(AudioAnalyzer::create({192000, 60, DeltaMode::Causal}, &error));
}

TEST_CASE("DC offset and hard clipping leave the features finite and the pitch found") {
	std::vector<float> offset(44100 * 2), clipped(44100 * 2);
	for (size_t i = 0; i < offset.size(); ++i) {
		const float s = static_cast<float>(std::sin(2 * std::numbers::pi * 440.0 * i / 44100.0));
		offset[i] = 0.3f + 0.4f * s;
		clipped[i] = std::clamp(3.0f * s, -1.0f, 1.0f); // a tone driven far into clipping
	}
	for (const auto *audio : {&offset, &clipped}) {
		const auto frames = analyse({44100, 100, DeltaMode::Causal}, *audio, {1000});
		for (const Frame &f : frames) {
			for (float v : f.values) {
				REQUIRE(std::isfinite(v));
			}
		}
		CHECK(frames[150][Channel::Voiced] == 1.0f);
		CHECK(frames[150][Channel::Pitch] == doctest::Approx(69.0f).epsilon(0.002));
	}
}

TEST_CASE("analysers made and destroyed on several threads at once are all made") {
	// A new song is analysed while the last one's analysis ends: making an analyser must be safe on
	// any thread at once (its FFT set-up and aubio's DCT share no state that needs a lock).
	std::vector<std::thread> threads;
	std::atomic<int> made{0};
	for (int t = 0; t < 4; ++t) {
		threads.emplace_back([&made] {
			for (int i = 0; i < 40; ++i) {
				std::string error;
				made += AudioAnalyzer::create(AudioAnalyzerSettings{}, &error) != nullptr;
			}
		});
	}
	for (std::thread &thread : threads) {
		thread.join();
	}
	CHECK(made == 160);
}

namespace {

// FNV-1a, 64 bits, over `n` bytes, going on from `hash`.
uint64_t fnv1a(const void *data, size_t n, uint64_t hash = 0xcbf29ce484222325u) {
	const auto *p = static_cast<const unsigned char *>(data);
	for (size_t i = 0; i < n; ++i) {
		hash = (hash ^ p[i]) * 0x100000001b3u;
	}
	return hash;
}

// What the Träumerei digests stand for, checked on their own so that a digest re-recorded after a
// change still has to describe the piece: about two minutes of a slow piano piece whose melody
// sings through most of it, with a few hundred onsets and beats at the tempo the engine reports.
void check_the_piece_is_heard(const std::vector<Frame> &frames, int64_t frame_rate) {
	int onsets = 0, beats = 0, voiced = 0;
	float loudest = -100.0f;
	std::vector<float> tempi;
	for (const Frame &f : frames) {
		onsets += f[Channel::Onset] > 0.5f;
		beats += f[Channel::Beat] > 0.5f;
		voiced += f[Channel::Voiced] > 0.5f;
		loudest = std::max(loudest, f[Channel::Loudness]);
		if (f[Channel::Tempo] > 0.0f) {
			tempi.push_back(f[Channel::Tempo]);
		}
	}
	const double minutes = static_cast<double>(frames.size()) / static_cast<double>(frame_rate) / 60.0;
	CHECK(onsets > 150);
	CHECK(onsets < 400);
	const double voiced_share = static_cast<double>(voiced) / static_cast<double>(frames.size());
	CHECK(voiced_share > 0.4);
	CHECK(voiced_share < 0.9);
	CHECK(loudest > -20.0f); // FluidSynth's render peaks near -13 dB
	CHECK(loudest < -6.0f);
	REQUIRE(tempi.size() > frames.size() / 2);
	std::nth_element(tempi.begin(), tempi.begin() + static_cast<std::ptrdiff_t>(tempi.size() / 2), tempi.end());
	const double median_tempo = tempi[tempi.size() / 2];
	CHECK(static_cast<double>(beats) / minutes == doctest::Approx(median_tempo).epsilon(0.1));
}

} // namespace

TEST_CASE("the features of real music are the recorded ones, to the bit") {
	// The demo's Träumerei (rendered by tools/cadenza build) through analyse_offline(), as
	// `cadenza-cli features` reads it. The digests are FNV-1a of the samples and of the frames'
	// values in order, the bytes of the .npy's data that the CLI writes: any change to what the engine
	// computes shows here, and is to be explained by a test of the property it changes (the quiet
	// gates: test_loudness_not_count.cpp, tests/python/test_motion_follows_player.py); beside it,
	// check_the_piece_is_heard() says what right features of this piece are. A failure prints the
	// new digest.
	constexpr const char *path = "godot_project/demo/music/traumerei.wav";
	auto wav = WavSource::open(path);
	REQUIRE_MESSAGE(wav, path << " is missing: tools/cadenza build renders it");
	std::vector<float> music(static_cast<size_t>(wav->declared_frames()));
	REQUIRE(wav->read(music.data(), static_cast<int64_t>(music.size())) == static_cast<int64_t>(music.size()));
	const uint64_t music_digest = fnv1a(music.data(), music.size() * sizeof(float));
	if (music_digest != 0x18eccdb674d21ac1u) {
		WARN_MESSAGE(false, "the rendered music is not the recorded one (FluidSynth or its soundfont changed?): digest "
									<< std::hex << music_digest << "; the features are not checked");
		return;
	}
	struct Recorded {
		AudioAnalyzerSettings settings;
		size_t frames;
		uint64_t digest;
	};
	for (const Recorded &recorded : {Recorded{{wav->sample_rate(), 100, DeltaMode::Causal}, 11826, 0xc9bf6c5a576745e5u},
				 Recorded{{wav->sample_rate(), 60, DeltaMode::Centred}, 7096, 0xae522be58e6383c2u}}) {
		CAPTURE(recorded.settings.frame_rate);
		const std::vector<Frame> frames = analyse_offline(recorded.settings, music, {4096});
		uint64_t digest = 0xcbf29ce484222325u;
		for (const Frame &f : frames) {
			digest = fnv1a(f.values.data(), sizeof(f.values), digest);
		}
		CHECK(frames.size() == recorded.frames);
		check_the_piece_is_heard(frames, recorded.settings.frame_rate);
#if defined(__clang__)
		CHECK_MESSAGE(digest == recorded.digest, "features digest " << std::hex << digest);
#else
		// The digests are the shipped builds' (Zig's clang, Linux and Windows alike); the sanitizer
		// builds' g++ rounds some values otherwise, to the last bits.
		WARN_MESSAGE(digest == recorded.digest, "features digest " << std::hex << digest << " (g++)");
#endif
	}
}
