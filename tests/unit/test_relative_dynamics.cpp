// Level-relative dynamics (DynamicsParameters::relative, music_state.h): the same music at its level
// and 25 dB lower, or played with half the velocity, moves the body alike; the absolute mapping does
// not (what these tests tell it from). Silence and a steady noise floor are never lifted into loud
// music.
#include "core/gestures/gesture_engine.h"
#include "core/midi/symbolic_analyzer.h"
#include "core/midi/tempo_map.h"
#include "gesture_test_music.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

using namespace cadenza;
using features::Channel;
using gestures::GestureProfile;

namespace {

constexpr double fps = 100.0;
constexpr double quieter_db = 25.0;
const float quieter = static_cast<float>(std::pow(10.0, -quieter_db / 20.0));

GestureProfile dynamics(float relative) {
	GestureProfile profile;
	profile.dynamics.relative = relative;
	return profile;
}

std::vector<double> speeds(const std::vector<features::Frame> &frames, const GestureProfile &profile) {
	return test::mean_joint_speeds(frames, profile, fps);
}

double mean(const std::vector<double> &values) {
	double sum = 0.0;
	for (const double v : values) {
		sum += v;
	}
	return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

double pearson(const std::vector<double> &a, const std::vector<double> &b) {
	const double ma = mean(a), mb = mean(b);
	double ab = 0.0, aa = 0.0, bb = 0.0;
	for (size_t i = 0; i < a.size(); ++i) {
		ab += (a[i] - ma) * (b[i] - mb);
		aa += (a[i] - ma) * (a[i] - ma);
		bb += (b[i] - mb) * (b[i] - mb);
	}
	return aa > 0.0 && bb > 0.0 ? ab / std::sqrt(aa * bb) : 0.0;
}

// The figures training.coupling measures, on 1 s windows of the music heard at its own level
// (`music`): r of the window's mean speed with its onset density and with its loudness (mean
// envelope in dB), over the windows with sound; and the beat alignment z, the mean speed on beat
// frames against all frames in standard errors.
struct Coupling {
	double speed, r_density, r_loudness, beat_z;
};

Coupling coupling(const std::vector<double> &speed, const std::vector<features::Frame> &music) {
	const size_t window = static_cast<size_t>(fps);
	std::vector<double> window_speed, density, loudness;
	for (size_t start = 0; start + window <= speed.size(); start += window) {
		double s = 0.0, d = 0.0, l = 0.0;
		for (size_t k = start; k < start + window; ++k) {
			s += speed[k];
			d += music[k][Channel::NoteDensity];
			l += 20.0 * std::log10(std::max(1e-5, static_cast<double>(music[k][Channel::Envelope])));
		}
		if (l / window > -90.0) {
			window_speed.push_back(s / window);
			density.push_back(d / window);
			loudness.push_back(l / window);
		}
	}
	const double all = mean(speed);
	double variance = 0.0;
	for (const double v : speed) {
		variance += (v - all) * (v - all);
	}
	const double sd = std::sqrt(variance / static_cast<double>(speed.size()));
	std::vector<double> on_beat;
	for (size_t k = 0; k < speed.size(); ++k) {
		if (music[k][Channel::Beat] > 0.0f) {
			on_beat.push_back(speed[k]);
		}
	}
	const double z = sd > 0.0 && !on_beat.empty()
							 ? (mean(on_beat) - all) / (sd / std::sqrt(static_cast<double>(on_beat.size())))
							 : 0.0;
	return {all, pearson(window_speed, density), pearson(window_speed, loudness), z};
}

// Clicks on the beat, a melody whose loudness rises and falls over 8 s phrases, 2 s of digital
// silence every 12 s: music with dynamics and rests, at about -15 dBFS in its loud passages.
std::vector<float> phrases(double seconds) {
	auto audio = test::click_track(110.0, seconds, 0.5f);
	const double notes[] = {60, 64, 67, 72, 67, 64, 62, 65, 69, 74, 69, 65};
	for (size_t i = 0; i < audio.size(); ++i) {
		const double t = static_cast<double>(i) / test::test_sample_rate;
		const double note = notes[static_cast<size_t>(t / 0.4) % 12];
		const double swell = 0.55 + 0.45 * std::sin(2.0 * std::numbers::pi * t / 8.0); // a pp-to-f phrase
		const bool rest = std::fmod(t, 12.0) > 10.0;
		audio[i] = rest ? 0.0f
						: static_cast<float>(swell) *
								   (audio[i] + 0.2f * static_cast<float>(std::sin(2 * std::numbers::pi * 440 *
																				  std::pow(2, (note - 69) / 12) * t)));
	}
	return audio;
}

// A soft player: eighth notes at 100 BPM, velocity rising and falling over 8 s phrases (times
// `velocity_scale`), a chord on every bar, a bar's rest every fourth bar.
std::vector<features::Frame> soft_playing(double seconds, double velocity_scale) {
	std::vector<midi::Event> events;
	const double eighth = 0.3;
	for (int i = 0; i * eighth < seconds - 1.0; ++i) {
		const double t = i * eighth;
		if (i / 8 % 4 == 3) {
			continue; // the rest bar
		}
		const double phrase = 0.5 + 0.5 * std::sin(2.0 * std::numbers::pi * t / 8.0);
		const int velocity = static_cast<int>(std::lround(velocity_scale * (30.0 + 45.0 * phrase + (i % 2 ? 0 : 8))));
		const int note = 60 + (i * 5) % 12;
		events.push_back(midi::Event::note_on(t, 0, note, std::max(1, velocity)));
		if (i % 8 == 0) {
			events.push_back(midi::Event::note_on(t, 0, 48, std::max(1, velocity)));
			events.push_back(midi::Event::note_off(t + 1.1, 0, 48));
		}
		events.push_back(midi::Event::note_off(t + 0.25, 0, note));
	}
	const midi::TempoMap map(480, {{0, 600000}}, {{0, 4, 4}});
	return midi::analyze_events(events, static_cast<int64_t>(seconds * fps), {}, &map);
}

void check_invariance(const std::vector<features::Frame> &loud, const std::vector<features::Frame> &soft) {
	const Coupling relative_loud = coupling(speeds(loud, dynamics(1.0f)), loud);
	const Coupling relative_soft = coupling(speeds(soft, dynamics(1.0f)), loud);
	const Coupling absolute_loud = coupling(speeds(loud, dynamics(0.0f)), loud);
	const Coupling absolute_soft = coupling(speeds(soft, dynamics(0.0f)), loud);
	auto show = [](const Coupling &c) {
		return std::to_string(c.speed) + " rad/s, r(density) " + std::to_string(c.r_density) + ", r(loudness) " +
			   std::to_string(c.r_loudness) + ", beat z " + std::to_string(c.beat_z);
	};
	MESSAGE("relative: " << show(relative_loud) << "  |  softer: " << show(relative_soft));
	MESSAGE("absolute: " << show(absolute_loud) << "  |  softer: " << show(absolute_soft));
	CHECK(relative_soft.speed == doctest::Approx(relative_loud.speed).epsilon(0.2));
	CHECK(std::abs(relative_soft.r_density - relative_loud.r_density) <= 0.1);
	CHECK(std::abs(relative_soft.r_loudness - relative_loud.r_loudness) <= 0.1);
	CHECK(std::abs(relative_soft.beat_z - relative_loud.beat_z) <= 0.1 * std::abs(relative_loud.beat_z));
	// The absolute mapping, the behaviour these tests guard against: the softer one barely moves.
	CHECK(absolute_soft.speed < 0.7 * absolute_loud.speed);
}

} // namespace

TEST_CASE("Level invariance, audio: the same music 25 dB lower moves alike; absolute dBFS moves far less") {
	auto audio = phrases(48.0);
	const auto loud = test::analyse(audio);
	for (float &s : audio) {
		s *= quieter;
	}
	check_invariance(loud, test::analyse(audio));
}

TEST_CASE("Level invariance, MIDI: half the velocity moves alike; absolute velocity moves far less") {
	check_invariance(soft_playing(48.0, 1.0), soft_playing(48.0, 0.5));
}

TEST_CASE("relative level: a steady noise floor and digital silence are not lifted; rests stay quiet") {
	gestures::MusicState music;
	const GestureProfile profile;
	features::Frame frame;
	// A minute of a microphone's hiss at -70 dBFS, a steady envelope: no music to be relative to.
	for (int k = 0; k < 6000; ++k) {
		frame[Channel::Envelope] = frame[Channel::Rms] = static_cast<float>(3.2e-4 * (1.0 + 0.02 * std::sin(k * 0.37)));
		music.update(frame, profile.dynamics, 0.01);
	}
	CHECK(music.lift_db() < 0.5);
	CHECK(music.instant_level() == 0.0);
	// Then quiet music, -45 dBFS forte with 20 dB phrases, and 2 s of digital silence in it.
	for (int k = 0; k < 3000; ++k) {
		const double swell = 0.5 + 0.5 * std::sin(2.0 * std::numbers::pi * k / 800.0);
		frame[Channel::Envelope] = frame[Channel::Rms] = static_cast<float>(5.6e-3 * std::pow(10.0, -swell));
		music.update(frame, profile.dynamics, 0.01);
	}
	INFO("lift " << music.lift_db() << " dB");
	CHECK(music.lift_db() > 25.0);
	CHECK(music.level() > 0.3);
	for (int k = 0; k < 200; ++k) {
		frame[Channel::Envelope] = frame[Channel::Rms] = 0.0f;
		music.update(frame, profile.dynamics, 0.01);
	}
	CHECK(music.instant_level() == 0.0);
	CHECK(music.resting());
	// A rest's hiss 40 dB under the music's forte (a decent recording's) reads as quiet, as at a
	// loud level: the lift keeps the span from quiet_db to loud_db.
	for (int k = 0; k < 200; ++k) {
		frame[Channel::Envelope] = frame[Channel::Rms] = 5.6e-5f;
		music.update(frame, profile.dynamics, 0.01);
	}
	CHECK(music.instant_level() == 0.0);
}

// Relative dynamics need some music heard before they know a performance's loud; a quiet input must
// not wait for it still. Over the first two seconds, the music 25 dB lower moves at least 0.65 times
// as much as at its level (0.78 now; 0.47 when the lift took two seconds of evidence and followed
// over a second, and the coupling table's quiet etude stood frozen for its first two seconds).
TEST_CASE("relative level: a quiet input moves from its first notes") {
	auto audio = phrases(6.0);
	const auto loud = speeds(test::analyse(audio), dynamics(1.0f));
	for (float &s : audio) {
		s *= quieter;
	}
	const auto soft = speeds(test::analyse(audio), dynamics(1.0f));
	const size_t first_seconds = static_cast<size_t>(2.0 * fps);
	const double loud_start = mean({loud.begin(), loud.begin() + first_seconds});
	const double soft_start = mean({soft.begin(), soft.begin() + first_seconds});
	MESSAGE("the first 2 s: " << loud_start << " rad/s at its level, " << soft_start << " 25 dB lower");
	CHECK(soft_start >= 0.65 * loud_start);
}
