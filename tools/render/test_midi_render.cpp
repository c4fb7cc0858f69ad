// MIDI rendered to audio with FluidSynth and the General MIDI soundfont (build/tools/render_tests).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include "core/midi/smf_reader.h"
#include "render/midi_render.h"

#include "test_midi_smf_builder.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace cadenza::midi;

namespace {

double rms(const RenderResult &audio, double from, double to) {
	const auto begin = size_t(from * audio.sample_rate) * size_t(audio.channels);
	const auto end = size_t(to * audio.sample_rate) * size_t(audio.channels);
	double sum = 0.0;
	for (size_t i = begin; i < end; ++i) {
		sum += double(audio.samples[i]) * audio.samples[i];
	}
	return std::sqrt(sum / double(end - begin));
}

} // namespace

TEST_CASE("a one-note file renders to sound around the note and silence well after it") {
	using namespace midi_test;
	// Middle C, velocity 100, from 0.5 s to 1.0 s (96 ticks a quarter at 120 BPM).
	const Bytes file =
			cat({header(0, 1, 96), track(cat({event(96, {0x90, 60, 100}), event(96, {0x80, 60, 0}), end_of_track()}))});
	const SmfResult midi = parse_smf(file);
	REQUIRE(midi.ok());
	RenderOptions options;
	options.sample_rate = 22050;
	options.tail_seconds = 4.0;
	const RenderResult audio = render_midi(*midi.file, options);
	INFO(audio.error);
	REQUIRE(audio.ok());
	CHECK(audio.channels == 1);
	CHECK(audio.sample_rate == 22050);
	CHECK(audio.frames() == size_t(std::ceil(5.0 * 22050)));
	CHECK(rms(audio, 0.0, 0.49) < 1e-6);  // before the note
	CHECK(rms(audio, 0.55, 0.95) > 1e-3); // the note, at FluidSynth's default gain
	CHECK(rms(audio, 4.0, 5.0) < 1e-5);	  // long after its release
	for (float sample : audio.samples) {
		REQUIRE(std::isfinite(sample));
	}
}

TEST_CASE("stereo rendering interleaves the two channels") {
	RenderOptions options;
	options.sample_rate = 16000;
	options.channels = 2;
	options.tail_seconds = 0.5;
	const Event events[] = {Event::note_on(0.0, 0, 72, 110), Event::note_off(0.3, 0, 72)};
	const RenderResult audio = render_midi(events, 0.3, options);
	REQUIRE(audio.ok());
	CHECK(audio.samples.size() == 2 * size_t(std::ceil(0.8 * 16000)));
	CHECK(rms(audio, 0.05, 0.25) > 1e-3);
}

TEST_CASE("render errors: a missing soundfont, a rate FluidSynth cannot do, bad channels, too long") {
	const Event note[] = {Event::note_on(0.0, 0, 60, 100)};
	RenderOptions missing;
	missing.soundfont = "/nonexistent/soundfont.sf2";
	const RenderResult no_font = render_midi(note, 1.0, missing);
	CHECK_FALSE(no_font.ok());
	CHECK(no_font.error.find("soundfont not found: /nonexistent/soundfont.sf2") != std::string::npos);
	CHECK(no_font.samples.empty());

	RenderOptions fast;
	fast.sample_rate = 1000000;
	CHECK(render_midi(note, 1.0, fast).error.find("not 1000000") != std::string::npos);
	RenderOptions surround;
	surround.channels = 6;
	CHECK(render_midi(note, 1.0, surround).error.find("channels must be 1 or 2") != std::string::npos);
	RenderOptions brief;
	brief.max_seconds = 10.0;
	CHECK(render_midi(note, 100.0, brief).error.find("longer than max_seconds") != std::string::npos);
}

TEST_CASE("normalize_peak scales the loudest sample to the target, and progress reaches the end") {
	const Event events[] = {Event::note_on(0.0, 0, 60, 40), Event::note_off(0.5, 0, 60)};
	RenderOptions options;
	options.sample_rate = 16000;
	options.tail_seconds = 0.5;
	const RenderResult plain = render_midi(events, 0.5, options);
	options.normalize_peak = 0.5;
	std::vector<double> reported;
	options.progress = [&](double fraction) { reported.push_back(fraction); };
	const RenderResult scaled = render_midi(events, 0.5, options);
	REQUIRE(plain.ok());
	REQUIRE(scaled.ok());
	float plain_peak = 0.0f, scaled_peak = 0.0f;
	for (size_t i = 0; i < plain.samples.size(); ++i) {
		plain_peak = std::max(plain_peak, std::abs(plain.samples[i]));
		scaled_peak = std::max(scaled_peak, std::abs(scaled.samples[i]));
	}
	REQUIRE(plain_peak > 0.0f);
	CHECK(plain_peak < 0.5f); // a soft note at FluidSynth's gain: the scaling is really an increase
	CHECK(scaled_peak == doctest::Approx(0.5).epsilon(1e-6));
	const size_t loud = size_t(0.2 * 16000);
	CHECK(scaled.samples[loud] == doctest::Approx(plain.samples[loud] * 0.5f / plain_peak).epsilon(1e-5));
	REQUIRE_FALSE(reported.empty());
	CHECK(std::is_sorted(reported.begin(), reported.end()));
	CHECK(reported.back() == 1.0);
}

TEST_CASE("to_pcm16 rounds to 16 bits, clips what is outside -1..1 and silences NaN") {
	const float samples[] = {0.0f, 0.5f, -0.5f, 1.0f, -1.0f, 1.5f, -2.0f, std::nanf(""), 1e-5f};
	int64_t clipped = -1;
	const std::vector<int16_t> pcm = to_pcm16(samples, &clipped);
	CHECK(pcm == std::vector<int16_t>{0, 16384, -16384, 32767, -32767, 32767, -32767, 0, 0});
	CHECK(clipped == 3);
}
