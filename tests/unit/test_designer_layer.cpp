// The designer's controls, measured on the motion: each, moved from its minimum to its maximum,
// changes what its name says by a stated amount, and leaves what the others change within a stated
// band. The music is synthetic and the engine deterministic, so the figures are the same on every
// run; the test prints them.
//
// - energy: the whole body's mean joint speed (it scales every gesture).
// - rhythm_versus_melody: how closely the head follows the melody's pitch (the correlation of its
//   chin-up angle with the note), and how much of the head's motion repeats bar after bar, as the
//   beat's gestures do and the melody's do not.
// - calm_versus_restless: how soon the body responds to a change in the music: after a silence, the
//   time until a held note has brought half of the body's new posture (the neck's turn, which only
//   the phrase postures move) and half of its rise (the hips' height, which only the lift moves).
//
// Breathing is off: no top control scales it, and what is measured is the gestures.
#include "core/gestures/gesture_engine.h"
#include "gesture_test_music.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

using namespace cadenza;
using gestures::BodyOffsets;
using gestures::GestureEngine;
using gestures::GestureProfile;
using gestures::Joint;

namespace {

constexpr double bpm = 100.0, beat_seconds = 60.0 / bpm, frame_rate = 100.0;

// A song: a click on every beat under a melody of one, two and four beat notes, in two phrases of
// 32 beats, each followed by two beats of silence (a breath between phrases).
struct Note {
	double midi, beats;
};
constexpr Note phrase_a[] = {{60, 1}, {62, 1}, {64, 2}, {67, 1}, {65, 1}, {64, 2}, {62, 4}, {64, 1}, {67, 1}, {72, 2},
		{71, 1}, {69, 1}, {67, 2}, {65, 2}, {64, 2}, {62, 4}};
constexpr Note phrase_b[] = {{67, 2}, {69, 1}, {71, 1}, {72, 4}, {74, 1}, {72, 1}, {71, 2}, {69, 2}, {67, 2}, {64, 1},
		{62, 1}, {60, 2}, {62, 2}, {64, 2}, {65, 2}, {67, 4}};
constexpr double phrase_beats = 32.0, rest_beats = 2.0;

// The melody's note at `seconds`, or nothing (-1) in a rest.
double melody_at(double seconds) {
	double beat = std::fmod(seconds / beat_seconds, 2.0 * (phrase_beats + rest_beats));
	const Note *phrase = beat < phrase_beats + rest_beats ? phrase_a : phrase_b;
	beat = std::fmod(beat, phrase_beats + rest_beats);
	double end = 0.0;
	for (size_t i = 0; i < std::size(phrase_a); ++i) {
		end += phrase[i].beats;
		if (beat < end) {
			return phrase[i].midi;
		}
	}
	return -1.0;
}

std::vector<float> song(double seconds) {
	auto audio = test::click_track(bpm, seconds, 0.5f);
	double phase = 0.0;
	for (size_t i = 0; i < audio.size(); ++i) {
		const double note = melody_at(static_cast<double>(i) / test::test_sample_rate);
		phase += note < 0.0 ? 0.0 : 440.0 * std::pow(2.0, (note - 69.0) / 12.0) / test::test_sample_rate;
		audio[i] = note < 0.0 ? 0.0f : audio[i] + 0.25f * static_cast<float>(std::sin(2.0 * std::numbers::pi * phase));
	}
	return audio;
}

// Changes in the music to respond to: four times, three seconds of silence, then a loud note held
// four seconds, with no beat.
constexpr double silence_seconds = 3.0, held_seconds = 4.0;
constexpr int held_notes = 4;

std::vector<float> held_after_silence() {
	std::vector<float> audio;
	for (int n = 0; n < held_notes; ++n) {
		audio.resize(audio.size() + static_cast<size_t>(silence_seconds * test::test_sample_rate), 0.0f);
		const auto note = test::tone(62.0 + 3 * n, 62.0 + 3 * n, held_seconds, 0.5f);
		audio.insert(audio.end(), note.begin(), note.end());
	}
	return audio;
}

GestureProfile base() {
	GestureProfile p;
	p.breathing.depth_degrees = 0.0f;
	return p;
}

std::vector<BodyOffsets> perform(const std::vector<features::Frame> &frames, const GestureProfile &profile) {
	GestureEngine engine(frame_rate, profile);
	std::vector<BodyOffsets> out;
	for (const features::Frame &frame : frames) {
		engine.step(frame);
		out.push_back(engine.offsets());
	}
	return out;
}

// Mean angular speed over every joint, radians per second.
double mean_speed(const std::vector<BodyOffsets> &poses) {
	double sum = 0.0;
	for (size_t k = 1; k < poses.size(); ++k) {
		for (size_t j = 0; j < poses[k].rotation.size(); ++j) {
			sum += (poses[k].rotation[j] - poses[k - 1].rotation[j]).length() * frame_rate;
		}
	}
	return sum / static_cast<double>(poses.size() - 1);
}

// The head's chin-up angle against the melody's note, while the melody plays: Pearson's r.
double melody_following(const std::vector<BodyOffsets> &poses) {
	std::vector<double> chin, note;
	for (size_t k = 0; k < poses.size(); ++k) {
		const double midi = melody_at(static_cast<double>(k) / frame_rate);
		if (midi >= 0.0) {
			chin.push_back(-poses[k][Joint::Head].x);
			note.push_back(midi);
		}
	}
	const auto mean = [](const std::vector<double> &v) {
		double sum = 0.0;
		for (const double x : v) {
			sum += x;
		}
		return sum / static_cast<double>(v.size());
	};
	const double mc = mean(chin), mn = mean(note);
	double cn = 0.0, cc = 0.0, nn = 0.0;
	for (size_t i = 0; i < chin.size(); ++i) {
		cn += (chin[i] - mc) * (note[i] - mn);
		cc += (chin[i] - mc) * (chin[i] - mc);
		nn += (note[i] - mn) * (note[i] - mn);
	}
	return cc > 0.0 ? cn / std::sqrt(cc * nn) : 0.0;
}

// The share of the head's nodding (its pitch's variance about its mean) that repeats bar after bar:
// the variance of its mean at each point of the bar, over every bar, against its whole variance.
double beat_share(const std::vector<BodyOffsets> &poses) {
	constexpr size_t bins = 60;
	const double bar_frames = 4.0 * beat_seconds * frame_rate;
	double mean = 0.0;
	for (const BodyOffsets &pose : poses) {
		mean += pose[Joint::Head].x / static_cast<double>(poses.size());
	}
	std::vector<double> sum(bins, 0.0);
	std::vector<int> count(bins, 0);
	double total = 0.0;
	for (size_t k = 0; k < poses.size(); ++k) {
		const auto bin = std::min(bins - 1, static_cast<size_t>(std::fmod(k / bar_frames, 1.0) * bins));
		const double x = poses[k][Joint::Head].x - mean;
		sum[bin] += x;
		count[bin] += 1;
		total += x * x;
	}
	double repeated = 0.0;
	for (size_t b = 0; b < bins; ++b) {
		repeated += count[b] > 0 ? sum[b] * sum[b] / count[b] : 0.0;
	}
	return total > 0.0 ? repeated / total : 0.0;
}

// After each silence, the seconds until `channel` has covered half of its way from where it was at
// the note's start to where it is at the note's end; the mean over the notes that moved it.
double half_response(const std::vector<BodyOffsets> &poses, float (*channel)(const BodyOffsets &)) {
	double sum = 0.0;
	int counted = 0;
	for (int n = 0; n < held_notes; ++n) {
		const auto start = static_cast<size_t>(((n + 1) * silence_seconds + n * held_seconds) * frame_rate);
		const auto end = std::min(poses.size() - 1, start + static_cast<size_t>(held_seconds * frame_rate) - 1);
		const float from = channel(poses[start]), to = channel(poses[end]);
		if (std::abs(to - from) < 1e-4f) {
			continue; // a posture drawn close to the last
		}
		size_t k = start;
		while (k < end && std::abs(channel(poses[k]) - from) < 0.5f * std::abs(to - from)) {
			++k;
		}
		sum += static_cast<double>(k - start) / frame_rate;
		++counted;
	}
	REQUIRE(counted >= 2);
	return sum / counted;
}

double response_seconds(const std::vector<BodyOffsets> &poses) {
	const double posture = half_response(poses, [](const BodyOffsets &p) { return p[Joint::Neck].y; });
	const double rise = half_response(poses, [](const BodyOffsets &p) { return p.root_position.y; });
	return 0.5 * (posture + rise);
}

struct Measures {
	double speed, melody, beat, response;
};

struct Music {
	std::vector<features::Frame> song = test::analyse(::song(4 * (phrase_beats + rest_beats) * beat_seconds));
	std::vector<features::Frame> changes = test::analyse(held_after_silence());
};

Measures measure(const Music &music, const GestureProfile &profile) {
	const auto poses = perform(music.song, profile);
	return {mean_speed(poses), melody_following(poses), beat_share(poses),
			response_seconds(perform(music.changes, profile))};
}

doctest::String describe(const Measures &m) {
	char text[160];
	std::snprintf(text, sizeof(text), "mean speed %.3f rad/s, melody r %.2f, beat share %.2f, response %.2f s", m.speed,
			m.melody, m.beat, m.response);
	return text;
}

} // namespace

TEST_CASE("at the middle of their range the designer's macros give the defaults") {
	GestureProfile p;
	gestures::set_rhythm_versus_melody(p, 0.9f);
	gestures::set_calm_versus_restless(p, 0.1f);
	gestures::set_rhythm_versus_melody(p, 0.5f);
	gestures::set_calm_versus_restless(p, 0.5f);
	CHECK(p == GestureProfile{});
}

TEST_CASE("a macro writes only its fields, and a field set afterwards changes only itself") {
	for (const std::string_view macro : {"rhythm_versus_melody", "calm_versus_restless"}) {
		INFO(macro);
		GestureProfile p;
		(macro == "rhythm_versus_melody" ? gestures::set_rhythm_versus_melody : gestures::set_calm_versus_restless)(
				p, 1.0f);
		const auto written = gestures::macro_fields(macro);
		REQUIRE(!written.empty());
		for (const gestures::ProfileField &field : gestures::profile_fields()) {
			const std::string key = std::string(field.section) + "." + std::string(field.name);
			INFO(key);
			const bool is_macro = field.section == "style" && field.name == macro;
			const bool driven = std::ranges::find(written, key) != written.end();
			CHECK((is_macro || driven) == (field.read(p) != field.read(GestureProfile{})));
		}
		GestureProfile tuned = p;
		gestures::find_profile_field(written[0])->value(tuned) = 0.3f;
		gestures::clamp_profile(tuned);
		int differ = 0;
		for (const gestures::ProfileField &field : gestures::profile_fields()) {
			differ += field.read(tuned) != field.read(p);
		}
		CHECK(differ == 1);
	}
}

TEST_CASE("the designer layer: each top control changes what it says, and leaves the others' measures in a band") {
	static const Music music; // analysed once for every subcase
	const Measures middle = measure(music, base());
	MESSAGE("defaults: " << describe(middle));

	SUBCASE("energy: how much the whole body moves") {
		auto at = [&](float energy) {
			GestureProfile p = base();
			p.mix.expressiveness = energy;
			return measure(music, p);
		};
		GestureProfile still = base();
		still.mix.expressiveness = 0.0f;
		CHECK(mean_speed(perform(music.song, still)) == 0.0);
		const Measures low = at(0.25f), high = at(2.0f);
		MESSAGE("energy 0.25: " << describe(low));
		MESSAGE("energy 2:    " << describe(high));
		// From 0 (still) to 2 the speed rises from nothing to twice the default's; from 0.25 to 2, eightfold.
		CHECK(high.speed > 1.9 * middle.speed);
		CHECK(high.speed > 7.5 * low.speed);
		// What the other controls change stays put: their measures within 0.02 and 5 %.
		for (const Measures &m : {low, high}) {
			CHECK(std::abs(m.melody - middle.melody) < 0.02);
			CHECK(std::abs(m.beat - middle.beat) < 0.02);
			CHECK(std::abs(m.response / middle.response - 1.0) < 0.05);
		}
	}

	SUBCASE("rhythm_versus_melody: the beat's gestures or the melody's") {
		auto at = [&](float value) {
			GestureProfile p = base();
			gestures::set_rhythm_versus_melody(p, value);
			return measure(music, p);
		};
		const Measures rhythm = at(0.0f), melody = at(1.0f);
		MESSAGE("rhythm_versus_melody 0: " << describe(rhythm));
		MESSAGE("rhythm_versus_melody 1: " << describe(melody));
		// The head follows the melody's pitch: from hardly (r < 0.15) to closely (r > 0.5).
		CHECK(rhythm.melody < 0.15);
		CHECK(melody.melody > 0.5);
		CHECK(melody.melody > rhythm.melody + 0.4);
		// Its nodding repeats with the bar, or hardly: the beat's share falls by more than 0.4.
		CHECK(rhythm.beat > 0.6);
		CHECK(melody.beat < rhythm.beat - 0.4);
		// The whole body moves about as much: mean speed within 25 % of the default's.
		for (const Measures &m : {rhythm, melody}) {
			CHECK(std::abs(m.speed / middle.speed - 1.0) < 0.25);
			CHECK(std::abs(m.response / middle.response - 1.0) < 0.05);
		}
	}

	SUBCASE("calm_versus_restless: how soon and how quickly the body responds") {
		auto at = [&](float value) {
			GestureProfile p = base();
			gestures::set_calm_versus_restless(p, value);
			return measure(music, p);
		};
		const Measures calm = at(0.0f), restless = at(1.0f);
		MESSAGE("calm_versus_restless 0: " << describe(calm));
		MESSAGE("calm_versus_restless 1: " << describe(restless));
		// Restless responds more than twice as soon as calm; calm is half as slow again as the
		// default, restless a quarter quicker.
		CHECK(calm.response > 2.2 * restless.response);
		CHECK(calm.response > 1.5 * middle.response);
		CHECK(restless.response < middle.response / 1.25);
		// As much motion, as much of it on the beat and with the melody.
		for (const Measures &m : {calm, restless}) {
			CHECK(std::abs(m.speed / middle.speed - 1.0) < 0.15);
			CHECK(std::abs(m.melody - middle.melody) < 0.1);
			CHECK(std::abs(m.beat - middle.beat) < 0.1);
		}
	}
}
