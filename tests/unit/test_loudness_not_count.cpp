// Loudness, not only the note count: a loud sparse melody over a soft busy accompaniment moves the
// body more than the accompaniment alone, though both have the same onsets (the melody's notes
// fall on the accompaniment's, one onset each). A body that only counts notes moves alike in both.
// One performance alternates the two, so the relative dynamics (the default) hears both in one
// range, as a player's own soft and loud passages; in absolute mode two performances compare.
#include "core/midi/symbolic_analyzer.h"
#include "core/midi/tempo_map.h"
#include "gesture_test_music.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

using namespace cadenza;
using gestures::GestureProfile;

namespace {

constexpr double fps = 100.0;
constexpr double sixteenth_seconds = 0.15; // 100 BPM
constexpr int sixteenths_per_beat = 4;
constexpr double section_seconds = 8.0; // accompaniment alone, then with the melody, in turn
constexpr int sections = 8;
constexpr int soft_velocity = 35, loud_velocity = 110;
constexpr float soft_gain = 0.03f, loud_gain = 0.3f; // the same 20 dB on audio
// With the melody the body moves at least this much faster than without it.
constexpr double melody_factor = 1.5;

bool melody_section(double t) {
	return static_cast<int>(t / section_seconds) % 2 == 1;
}

std::vector<features::Frame> midi_performance(bool melody_everywhere, bool melody_nowhere) {
	std::vector<midi::Event> events;
	for (int i = 0; i * sixteenth_seconds < sections * section_seconds; ++i) {
		const double t = i * sixteenth_seconds;
		const int note = 48 + (i * 7) % 12;
		events.push_back(midi::Event::note_on(t, 0, note, soft_velocity));
		events.push_back(midi::Event::note_off(t + 0.1, 0, note));
		const bool melody = melody_everywhere || (!melody_nowhere && melody_section(t));
		if (melody && i % sixteenths_per_beat == 0) {
			const int high = 72 + (i / sixteenths_per_beat * 5) % 12;
			events.push_back(midi::Event::note_on(t, 0, high, loud_velocity));
			events.push_back(midi::Event::note_off(t + 0.5, 0, high));
		}
	}
	std::ranges::stable_sort(events, {}, &midi::Event::time);
	const midi::TempoMap map(480, {{0, 600000}}, {{0, 4, 4}});
	return midi::analyze_events(events, static_cast<int64_t>(sections * section_seconds * fps), {}, &map);
}

// A decaying piano-like tone: a struck sine with its octave.
void strike(std::vector<float> &audio, double t, double note, float gain, double seconds) {
	const auto start = static_cast<size_t>(t * test::test_sample_rate);
	const double hz = 440.0 * std::pow(2.0, (note - 69.0) / 12.0);
	for (size_t i = 0; i < static_cast<size_t>(seconds * test::test_sample_rate) && start + i < audio.size(); ++i) {
		const double s = static_cast<double>(i) / test::test_sample_rate;
		const double wave = std::sin(2 * std::numbers::pi * hz * s) + 0.3 * std::sin(4 * std::numbers::pi * hz * s);
		audio[start + i] += gain * static_cast<float>(std::exp(-s / 0.12) * wave);
	}
}

std::vector<features::Frame> audio_performance(bool melody_everywhere, bool melody_nowhere) {
	std::vector<float> audio(static_cast<size_t>(sections * section_seconds * test::test_sample_rate));
	for (int i = 0; i * sixteenth_seconds < sections * section_seconds; ++i) {
		const double t = i * sixteenth_seconds;
		strike(audio, t, 48 + (i * 7) % 12, soft_gain, 0.14);
		const bool melody = melody_everywhere || (!melody_nowhere && melody_section(t));
		if (melody && i % sixteenths_per_beat == 0) {
			strike(audio, t, 72 + (i / sixteenths_per_beat * 5) % 12, loud_gain, 0.5);
		}
	}
	return test::analyse(audio);
}

// Mean speed over the sections with and without the melody, the first pair left out (the
// references are still learning the performance).
struct Sections {
	double with_melody = 0.0, without = 0.0;
};

Sections by_section(const std::vector<double> &speed) {
	Sections mean;
	int with = 0, without = 0;
	for (size_t k = static_cast<size_t>(2 * section_seconds * fps); k < speed.size(); ++k) {
		const bool melody = melody_section(static_cast<double>(k) / fps);
		(melody ? mean.with_melody : mean.without) += speed[k];
		++(melody ? with : without);
	}
	mean.with_melody /= with;
	mean.without /= without;
	return mean;
}

double mean_of(const std::vector<double> &values) {
	double sum = 0.0;
	for (const double v : values) {
		sum += v;
	}
	return sum / static_cast<double>(values.size());
}

// The frames a body that only counts notes would hear: every loudness channel held at one value
// (its mean over the performance, so the body is as large), the onsets and beats as they are.
std::vector<features::Frame> without_loudness(std::vector<features::Frame> frames) {
	using features::Channel;
	for (const Channel channel :
			{Channel::Rms, Channel::Loudness, Channel::Envelope, Channel::OnsetStrength, Channel::BeatAccent}) {
		double sum = 0.0;
		for (const features::Frame &frame : frames) {
			sum += frame[channel];
		}
		for (features::Frame &frame : frames) {
			frame[channel] = static_cast<float>(sum / static_cast<double>(frames.size()));
		}
	}
	return frames;
}

template <typename Performance> void check_loudness_moves_more(Performance performance) {
	GestureProfile relative;
	const auto music = performance(false, false);
	const Sections alternating = by_section(test::mean_joint_speeds(music, relative, fps));
	MESSAGE("relative: with the melody " << alternating.with_melody << " rad/s, accompaniment alone "
										 << alternating.without);
	CHECK(alternating.with_melody > melody_factor * alternating.without);
	// The check tells the two apart: deaf to loudness, the body moves alike in both sections.
	const Sections counting = by_section(test::mean_joint_speeds(without_loudness(music), relative, fps));
	MESSAGE("counting notes only: with the melody " << counting.with_melody << " rad/s, alone " << counting.without);
	CHECK(counting.with_melody < melody_factor * counting.without);

	GestureProfile absolute;
	absolute.dynamics.relative = 0.0f;
	const double with_melody = mean_of(test::mean_joint_speeds(performance(true, false), absolute, fps));
	const double without = mean_of(test::mean_joint_speeds(performance(false, true), absolute, fps));
	MESSAGE("absolute: with the melody " << with_melody << " rad/s, accompaniment alone " << without);
	CHECK(with_melody > melody_factor * without);
}

} // namespace

TEST_CASE("Loudness, MIDI: a loud melody over soft sixteenths moves more than the sixteenths alone") {
	// The melody's notes are chords with the sixteenths: the onsets, and so the density, are the same.
	const auto alone = midi_performance(false, true), with = midi_performance(true, false);
	REQUIRE(alone.size() == with.size());
	double onsets_alone = 0.0, onsets_with = 0.0;
	for (size_t k = 0; k < alone.size(); ++k) {
		onsets_alone += alone[k][features::Channel::Onset];
		onsets_with += with[k][features::Channel::Onset];
	}
	CHECK(onsets_alone == onsets_with);
	check_loudness_moves_more(midi_performance);
}

TEST_CASE("Loudness, audio: a loud melody over soft sixteenths moves more than the sixteenths alone") {
	check_loudness_moves_more(audio_performance);
}
