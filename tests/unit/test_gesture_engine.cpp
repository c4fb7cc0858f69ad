#include "core/gestures/gesture_engine.h"
#include "gesture_test_music.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

using namespace cadenza;
using features::Channel;
using gestures::BodyOffsets;
using gestures::GestureEngine;
using gestures::GestureProfile;
using gestures::Joint;

namespace {

// Every primitive at weight 0 and no breathing: what a test then turns on is all that moves.
GestureProfile only(void (*enable)(GestureProfile &)) {
	GestureProfile p;
	p.head_bob.weight = p.pulse.weight = p.sway.weight = p.lift.weight = p.pitch_follow.weight = p.phrase.weight =
			p.shrug.weight = 0.0f;
	p.breathing.depth_degrees = 0.0f;
	enable(p);
	return p;
}

std::vector<BodyOffsets> perform(const std::vector<features::Frame> &frames, const GestureProfile &profile) {
	GestureEngine engine(100.0, profile);
	std::vector<BodyOffsets> out;
	for (const features::Frame &frame : frames) {
		engine.step(frame);
		out.push_back(engine.offsets());
	}
	return out;
}

// Mean angular speed over every joint, radians per second: how much a body moves.
double motion(const std::vector<BodyOffsets> &poses) {
	double sum = 0.0;
	for (size_t k = 1; k < poses.size(); ++k) {
		for (size_t j = 0; j < poses[k].rotation.size(); ++j) {
			sum += (poses[k].rotation[j] - poses[k - 1].rotation[j]).length() * 100.0;
		}
	}
	return sum / static_cast<double>(poses.size() - 1);
}

// A little band: clicks on the beat under a melody of held and moving notes, with a pause.
std::vector<float> band(double seconds) {
	auto audio = test::click_track(110.0, seconds, 0.5f);
	const double notes[] = {60, 64, 67, 72, 67, 64, 62, 65, 69, 74, 69, 65};
	for (size_t i = 0; i < audio.size(); ++i) {
		const double t = static_cast<double>(i) / test::test_sample_rate;
		const double note = notes[static_cast<size_t>(t / 0.8) % 12];
		const bool pause = std::fmod(t, 12.0) > 10.0;
		audio[i] = pause ? 0.0f
						 : audio[i] + 0.2f * static_cast<float>(std::sin(
													 2 * std::numbers::pi * 440 * std::pow(2, (note - 69) / 12) * t));
	}
	return audio;
}

} // namespace

TEST_CASE("sway amplitude rises monotonically with loudness") {
	const auto profile = only([](GestureProfile &p) { p.sway.weight = 1.0f; });
	double previous = 0.0;
	for (const float gain : {0.04f, 0.08f, 0.16f, 0.32f, 0.64f}) {
		auto audio = band(10.0);
		for (float &s : audio) {
			s *= gain;
		}
		const auto poses = perform(test::analyse(audio), profile);
		double peak = 0.0;
		for (size_t k = poses.size() / 2; k < poses.size(); ++k) {
			peak = std::max<double>(peak, std::abs(poses[k][Joint::Spine].z));
		}
		INFO("gain " << gain << ": sway " << peak);
		CHECK(peak > 1.1 * previous);
		previous = peak;
	}
	// The loudest reaches at least half the spine's share of the sway's tilt.
	CHECK(previous >
			0.5 * 0.4 * (1.0 - profile.sway.twist) * profile.sway.amplitude_degrees * std::numbers::pi / 180.0);
}

TEST_CASE("still moves less than normal, which moves less than exaggerated") {
	const auto frames = test::analyse(band(20.0));
	const double still = motion(perform(frames, *gestures::preset("still")));
	const double normal = motion(perform(frames, *gestures::preset("normal")));
	const double exaggerated = motion(perform(frames, *gestures::preset("exaggerated")));
	INFO("still " << still << ", normal " << normal << ", exaggerated " << exaggerated << " rad/s");
	CHECK(still * 1.5 < normal);
	CHECK(normal * 1.3 < exaggerated);
}

TEST_CASE("in silence only breathing remains, within its documented range") {
	const auto frames = test::analyse(std::vector<float>(test::test_sample_rate * 10, 0.0f));
	GestureEngine engine(100.0, *gestures::preset("exaggerated"));
	const auto &parameters = engine.profile().breathing;
	gestures::Breathing breathing;
	for (const features::Frame &frame : frames) {
		engine.step(frame);
		BodyOffsets expected;
		const float rise = breathing.step(parameters, 0.01);
		gestures::Breathing::apply(rise, expected);
		for (size_t j = 0; j < expected.rotation.size(); ++j) {
			CHECK((engine.offsets().rotation[j] - expected.rotation[j]).length() < 1e-6f);
		}
		CHECK(engine.offsets().root_position.length() == 0.0f);
		CHECK(rise >= 0.0f);
		CHECK(rise <= parameters.depth_degrees * std::numbers::pi / 180.0 + 1e-6);
	}
}

TEST_CASE("all weights and breathing at zero leave the body at rest") {
	const auto profile = only([](GestureProfile &) {});
	for (const BodyOffsets &pose : perform(test::analyse(band(8.0)), profile)) {
		CHECK(pose.root_position.length() == 0.0f);
		for (const Vec3 &r : pose.rotation) {
			CHECK(r.length() == 0.0f);
		}
	}
}

TEST_CASE("random feature streams and settings: finite, within limits, continuous, bounded jerk") {
	double worst_acceleration = 0.0, worst_jerk = 0.0;
	for (uint32_t seed = 1; seed <= 40; ++seed) {
		std::mt19937 rng(seed);
		std::uniform_real_distribution<float> unit(0.0f, 1.0f);
		auto random_profile = [&] {
			GestureProfile p;
			for (const gestures::ProfileField &field : gestures::profile_fields()) {
				field.value(p) = field.minimum + unit(rng) * (field.maximum - field.minimum);
			}
			return p;
		};
		GestureEngine engine(100.0, random_profile());
		features::Frame frame;
		std::vector<BodyOffsets> poses;
		for (int k = 0; k < 2000; ++k) {
			// Features that jump at random, with junk now and then.
			if (unit(rng) < 0.05f) {
				for (float &v : frame.values) {
					v = (unit(rng) - 0.3f) * 200.0f;
				}
				frame[Channel::Tempo] = 40.0f + 200.0f * unit(rng);
				frame[Channel::Envelope] = unit(rng);
			}
			if (unit(rng) < 0.002f) {
				frame[Channel::Envelope] = std::numeric_limits<float>::quiet_NaN();
			}
			frame[Channel::Beat] = unit(rng) < 0.04f ? 1.0f : 0.0f;
			frame[Channel::Onset] = unit(rng) < 0.08f ? 1.0f : 0.0f;
			if (unit(rng) < 0.003f) {
				engine.set_profile(random_profile()); // a designer dragging sliders
			}
			frame.index = k;
			frame.time = k / 100.0;
			engine.step(frame);
			poses.push_back(engine.offsets());
		}
		for (size_t k = 0; k < poses.size(); ++k) {
			CHECK(poses[k].root_position.length() <= gestures::root_position_limit + 1e-6f);
			for (size_t j = 0; j < poses[k].rotation.size(); ++j) {
				const Vec3 r = poses[k].rotation[j];
				REQUIRE(std::isfinite(r.x + r.y + r.z));
				CHECK(r.length() <= gestures::joint_limit(static_cast<Joint>(j)) + 1e-6f);
				if (k < 3) {
					continue;
				}
				const float *c[4] = {&poses[k].rotation[j].x, &poses[k - 1].rotation[j].x, &poses[k - 2].rotation[j].x,
						&poses[k - 3].rotation[j].x};
				for (int axis = 0; axis < 3; ++axis) {
					const double a = (c[0][axis] - 2.0 * c[1][axis] + c[2][axis]) * 1e4;
					const double jerk = (c[0][axis] - 3.0 * c[1][axis] + 3.0 * c[2][axis] - c[3][axis]) * 1e6;
					worst_acceleration = std::max(worst_acceleration, std::abs(a));
					worst_jerk = std::max(worst_jerk, std::abs(jerk));
				}
			}
		}
	}
	MESSAGE("worst acceleration " << worst_acceleration << " rad/s^2, worst jerk " << worst_jerk << " rad/s^3");
	CHECK(worst_acceleration <= gestures::max_acceleration);
	CHECK(worst_jerk <= gestures::max_jerk);
}

TEST_CASE("the same music at 30, 60 and 144 fps gives the same pose at common times") {
	const auto frames = test::analyse(band(10.0));
	auto render = [&](int fps) {
		GestureEngine engine(100.0);
		std::vector<BodyOffsets> at_sixths; // the times all three rates share: every 1/6 s
		size_t next = 0;
		for (int n = 0; n <= 9 * fps; ++n) {
			const double now = static_cast<double>(n) / fps;
			while (next < frames.size() && frames[next].time <= now + 1e-9) {
				engine.step(frames[next++]);
			}
			if (n % (fps / 6 == 0 ? 1 : fps / 6) == 0 && (n * 6) % fps == 0) {
				at_sixths.push_back(engine.offsets_at(now - 0.01));
			}
		}
		return at_sixths;
	};
	const auto at30 = render(30), at60 = render(60), at144 = render(144);
	REQUIRE(at30.size() == 55);
	REQUIRE(at60.size() == at30.size());
	REQUIRE(at144.size() == at30.size());
	double most = 0.0;
	for (size_t i = 0; i < at30.size(); ++i) {
		for (size_t j = 0; j < at30[i].rotation.size(); ++j) {
			most = std::max<double>(most, (at30[i].rotation[j] - at60[i].rotation[j]).length());
			most = std::max<double>(most, (at30[i].rotation[j] - at144[i].rotation[j]).length());
		}
	}
	CHECK(most < 1e-5);
}

TEST_CASE("offsets between steps are interpolated, so a renderer sees no steps") {
	GestureEngine engine(100.0);
	const auto frames = test::analyse(band(3.0));
	for (const features::Frame &frame : frames) {
		engine.step(frame);
	}
	const BodyOffsets before = engine.offsets_at(engine.time() - 0.01), after = engine.offsets();
	const BodyOffsets mid = engine.offsets_at(engine.time() - 0.005);
	const Vec3 expected = lerp(before[Joint::Head], after[Joint::Head], 0.5f);
	CHECK((mid[Joint::Head] - expected).length() < 1e-7f);
	CHECK(engine.offsets_at(engine.time() + 1.0)[Joint::Head] == after[Joint::Head]);
}

TEST_CASE("a slider dragged to zero glides there") {
	const auto frames = test::analyse(band(6.0));
	GestureEngine engine(100.0, *gestures::preset("exaggerated"));
	for (size_t k = 0; k < 300; ++k) {
		engine.step(frames[k]);
	}
	GestureProfile off = engine.profile();
	off.mix.expressiveness = 0.0f;
	const float before = engine.offsets()[Joint::Head].length();
	engine.set_profile(off);
	engine.step(frames[300]);
	CHECK(engine.offsets()[Joint::Head].length() > 0.5f * before); // no jump
	for (size_t k = 301; k < 400; ++k) {
		engine.step(frames[k]);
	}
	CHECK(engine.offsets()[Joint::Head].length() < 1e-3f); // breathing leaves the head alone
}

TEST_CASE("beats and onsets are reported as events") {
	GestureEngine engine(100.0);
	int beats = 0, onsets = 0;
	for (const features::Frame &frame : test::analyse(test::click_track(120.0, 10.0))) {
		engine.step(frame);
		beats += engine.events().beat;
		onsets += engine.events().onset;
		if (engine.events().beat) {
			CHECK(engine.events().beat_strength == frame[Channel::BeatAccent]);
		}
	}
	CHECK(beats >= 15);
	CHECK(onsets >= 15);
}

// A model's pose is taken as motion around the character's own: what it holds is posture and fades
// out over learned_posture_seconds, what it changes joins the mix, smoothed and scaled by
// mix.learned and the region masks. Mixing the raw offsets would fail the held-pose checks: the
// shipped model holds the shoulders about 15 degrees off in silence.
TEST_CASE("learned motion joins the mix, scaled by mix.learned and the region masks; a held pose fades out") {
	BodyOffsets held, moved;
	held[Joint::LeftShoulder] = {0.0f, 0.0f, 0.25f}; // the model's own posture, from its first frame
	moved = held;
	moved[Joint::Head] = {0.1f, 0.0f, 0.0f};
	moved[Joint::LeftHand] = {0.0f, 0.05f, 0.0f};
	// The engine after learned_posture_seconds of the held pose and then the smoothing's time of the
	// moved one, or ten times learned_posture_seconds of it.
	auto run = [&](float weight, float head_mask, double moved_seconds) {
		GestureProfile p = only([](GestureProfile &) {});
		p.mix.learned = weight;
		p.mix.head = head_mask;
		GestureEngine engine(100.0, p);
		engine.set_learned(held);
		for (int k = 0; k < static_cast<int>(gestures::learned_posture_seconds * 100); ++k) {
			engine.step(features::Frame{});
			CHECK(engine.offsets()[Joint::LeftShoulder].length() < 1e-6f);
		}
		engine.set_learned(moved);
		for (int k = 0; k < static_cast<int>(moved_seconds * 100); ++k) {
			engine.step(features::Frame{});
		}
		return engine.offsets();
	};
	const double smoothing = gestures::learned_smoothing_seconds;
	const BodyOffsets full = run(1.0f, 1.0f, smoothing);
	CHECK(full[Joint::Head].x > 0.07f); // most of the change, within the smoothing
	CHECK(full[Joint::Head].x < 0.1f);
	CHECK(full[Joint::LeftShoulder].length() < 1e-6f);
	CHECK(run(0.5f, 1.0f, smoothing)[Joint::Head].x == doctest::Approx(0.5f * full[Joint::Head].x));
	CHECK(run(1.0f, 0.0f, smoothing)[Joint::Head].x == 0.0f);
	CHECK(run(1.0f, 0.0f, smoothing)[Joint::LeftHand].y == doctest::Approx(0.5f * full[Joint::Head].x));
	CHECK(run(0.0f, 1.0f, smoothing)[Joint::Head].length() == 0.0f);
	// Held for ten times learned_posture_seconds, the new pose is posture too: back to the character's.
	CHECK(run(1.0f, 1.0f, 10 * gestures::learned_posture_seconds)[Joint::Head].length() < 1e-3f * 0.1f);
}

// A performance left behind by its crowd's shared learned motion goes on by itself from a step the
// crowd made (performance/shared_learning.h): it must take up that step's motion where it was, not
// start again from its rest (a jump of the whole learned motion), and then follow the predictions
// as the crowd's own motion does.
TEST_CASE("learned motion resumed from a step made elsewhere goes on from it, without a jump") {
	const auto prediction = [](int k) {
		BodyOffsets learned;
		learned[Joint::Head] = {0.1f * std::sin(0.05f * static_cast<float>(k)), 0.0f, 0.02f};
		learned[Joint::LeftShoulder] = {0.0f, 0.0f, 0.25f + 0.05f * std::cos(0.03f * static_cast<float>(k))};
		return learned;
	};
	gestures::LearnedMotion crowd, resumed;
	const double dt = 0.01;
	for (int k = 0; k < 500; ++k) {
		crowd.set(prediction(k));
		crowd.follow(dt);
	}
	const float before = crowd.follow(dt).motion[Joint::Head].x; // the motion the crowd left it at
	REQUIRE(std::abs(before) > 0.01f);
	resumed.resume(crowd.follow(0.0));
	float first_apart = 0.0f, last_apart = 0.0f;
	for (int k = 500; k < 1500; ++k) {
		crowd.set(prediction(k));
		resumed.set(prediction(k));
		const float apart = (crowd.follow(dt).motion[Joint::Head] - resumed.follow(dt).motion[Joint::Head]).length();
		first_apart = k == 500 ? apart : first_apart;
		last_apart = apart;
	}
	MESSAGE("resumed at a motion of " << before << " rad: " << first_apart
									  << " rad from the crowd's on its first step, " << last_apart << " rad 10 s on");
	CHECK(resumed.heard());
	CHECK(first_apart < 0.05f * std::abs(before));
	CHECK(last_apart < 1e-4f);
}

// mix.procedural is no factor of its own any more (a gesture's size is its depth, its weight and the
// energy): an old profile's value is folded into the gesture weights, which then scale as it did.
TEST_CASE("an old profile's mix.procedural still scales the procedural gestures, through their weights") {
	const auto frames = test::analyse(band(8.0));
	GestureProfile half = *gestures::preset("normal"), none = half;
	half.mix.procedural = 0.5f;
	none.mix.procedural = 0.0f;
	half.breathing.depth_degrees = none.breathing.depth_degrees = 0.0f;
	GestureProfile full = half;
	full.mix.procedural = 1.0f;
	const double m_full = motion(perform(frames, full)), m_half = motion(perform(frames, half));
	CHECK(m_half == doctest::Approx(0.5 * m_full).epsilon(0.1));
	CHECK(motion(perform(frames, none)) == 0.0);
	GestureEngine engine(100.0, half);
	CHECK(engine.profile().mix.procedural == 1.0f);
	CHECK(engine.profile().head_bob.weight == 0.5f);
}
