// The primitives one at a time, each on music made for it and analysed by the real feature engine.
#include "core/gestures/accent_shrug.h"
#include "core/gestures/head_bob.h"
#include "core/gestures/note_pulse.h"
#include "core/gestures/performance_arc.h"
#include "core/gestures/phrase_shift.h"
#include "core/gestures/pitch_follow.h"
#include "core/gestures/sustain_lift.h"
#include "core/gestures/torso_sway.h"
#include "core/midi/symbolic_analyzer.h"
#include "gesture_test_music.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

using namespace cadenza;
using features::Channel;
using gestures::BodyOffsets;
using gestures::Joint;

namespace {

// Runs one primitive over the frames; returns its offsets per frame.
template <typename Primitive, typename Parameters>
std::vector<BodyOffsets> run(const std::vector<features::Frame> &frames, const Parameters &parameters,
		Primitive *primitive = nullptr, std::vector<bool> *started = nullptr) {
	Primitive own;
	Primitive &p = primitive ? *primitive : own;
	gestures::MusicState music;
	std::vector<BodyOffsets> out;
	for (const features::Frame &frame : frames) {
		music.update(frame, {}, 0.01);
		BodyOffsets pose;
		p.step(music, parameters, 0.01, pose);
		out.push_back(pose);
		if constexpr (std::is_same_v<Primitive, gestures::PhraseShift>) {
			if (started) {
				started->push_back(p.started());
			}
		}
	}
	return out;
}

// When the music first rests (MusicState::resting) at or after `from` s; 1e9 if it does not.
double first_rest(const std::vector<features::Frame> &frames, double from) {
	gestures::MusicState music;
	for (const features::Frame &frame : frames) {
		music.update(frame, {}, 0.01);
		if (frame.time >= from && music.resting()) {
			return frame.time;
		}
	}
	return 1e9;
}

// When the note pulse's spine pitch turns: where the body sets off the other way, whether from a
// moving stroke or from rest at a stroke's end (seconds, the frames' times).
std::vector<double> spine_turns(const std::vector<features::Frame> &frames, const std::vector<BodyOffsets> &poses) {
	std::vector<double> turns;
	int heading = 0;
	for (size_t k = 1; k < poses.size(); ++k) {
		const float step = poses[k][Joint::Spine].x - poses[k - 1][Joint::Spine].x;
		const int now = std::abs(step) < 1e-9f ? 0 : step > 0.0f ? 1 : -1;
		if (now != 0 && now != heading) {
			if (heading != 0) {
				turns.push_back(frames[k - 1].time);
			}
			heading = now;
		}
	}
	return turns;
}

std::vector<float> join(std::vector<float> a, const std::vector<float> &b) {
	a.insert(a.end(), b.begin(), b.end());
	return a;
}

// Skeleton-space hand height with these offsets on the canonical T-pose.
float hand_height(const BodyOffsets &pose) {
	std::array<Quat, body::joint_count> rotations;
	for (size_t j = 0; j < rotations.size(); ++j) {
		rotations[j] = Quat::from_rotation_vector(pose.rotation[j]);
	}
	return body::posed_positions(rotations)[static_cast<size_t>(Joint::LeftHand)].y;
}

// Where a watcher sees the rock stop, as issue 13's kinematic beats: the strict minima of the spine's
// speed smoothed over 2 frames at 30 fps (6.7 at 100), between `from` and `to` s. Returns each one's
// distance from the nearest note, s (negative: before it).
std::vector<double> still_points_from_notes(const std::vector<features::Frame> &frames,
		const std::vector<BodyOffsets> &poses, const std::vector<double> &notes, double from, double to) {
	std::vector<double> speed(poses.size(), 0.0);
	for (size_t k = 1; k + 1 < poses.size(); ++k) {
		speed[k] = std::abs(poses[k + 1][Joint::Spine].x - poses[k - 1][Joint::Spine].x) / 0.02;
	}
	const double sigma = 100.0 * 2.0 / 30.0;
	std::vector<double> smooth(speed.size(), 0.0);
	for (size_t k = 0; k < speed.size(); ++k) {
		double sum = 0.0, weights = 0.0;
		for (int d = -25; d <= 25; ++d) {
			const auto j = static_cast<int64_t>(k) + d;
			if (j >= 0 && j < static_cast<int64_t>(speed.size())) {
				const double w = std::exp(-d * d / (2.0 * sigma * sigma));
				sum += w * speed[static_cast<size_t>(j)];
				weights += w;
			}
		}
		smooth[k] = sum / weights;
	}
	std::vector<double> offsets;
	for (size_t k = 1; k + 1 < smooth.size(); ++k) {
		if (frames[k].time >= from && frames[k].time < to && smooth[k] < smooth[k - 1] && smooth[k] < smooth[k + 1]) {
			double nearest = 1e9;
			for (const double n : notes) {
				nearest = std::abs(frames[k].time - n) < std::abs(nearest) ? frames[k].time - n : nearest;
			}
			offsets.push_back(nearest);
		}
	}
	return offsets;
}

// The still points sit on the notes: a median within 30 ms, most within 50 ms.
void check_still_on_the_notes(const std::vector<double> &offsets) {
	REQUIRE(offsets.size() > 20);
	std::vector<double> sorted = offsets;
	std::sort(sorted.begin(), sorted.end());
	const double median = sorted[sorted.size() / 2];
	const auto close = std::count_if(offsets.begin(), offsets.end(), [](double d) { return std::abs(d) <= 0.05; });
	std::string shown;
	for (const double d : offsets) {
		shown += std::to_string(static_cast<int>(std::lround(d * 1000))) + " ";
	}
	INFO("minima ms from the nearest note: " << shown);
	CHECK(std::abs(median) <= 0.03);
	CHECK(static_cast<double>(close) >= 0.6 * static_cast<double>(offsets.size()));
}

} // namespace

TEST_CASE("pitch following: a rising melody lifts head and hands, a falling one lowers them") {
	const auto rising = test::analyse(test::tone(55, 67, 3.0));
	const auto falling = test::analyse(test::tone(67, 55, 3.0));
	const auto up = run<gestures::PitchFollow>(rising, gestures::PitchFollowParameters{});
	const auto down = run<gestures::PitchFollow>(falling, gestures::PitchFollowParameters{});
	const size_t late = up.size() - 20;
	CHECK(up[late][Joint::Head].x < -0.002f);  // chin up
	CHECK(down[late][Joint::Head].x > 0.002f); // chin down
	const float rest = hand_height(BodyOffsets{});
	CHECK(hand_height(up[late]) > rest + 0.002f);
	CHECK(hand_height(down[late]) < rest - 0.002f);
}

TEST_CASE("pitch following is relative: a steady note, high or low, settles back to neutral") {
	for (const double note : {48.0, 84.0}) {
		const auto pose = run<gestures::PitchFollow>(
				test::analyse(test::tone(note, note, 8.0)), gestures::PitchFollowParameters{});
		CHECK(std::abs(pose.back()[Joint::Head].x) < 1e-3f);
	}
}

TEST_CASE("lift: a sustained loud note lifts and leans back; repeated notes do not") {
	const auto held =
			run<gestures::SustainLift>(test::analyse(test::tone(70, 70, 4.0, 0.5f)), gestures::LiftParameters{});
	CHECK(held.back()[Joint::Spine].x < -0.5f * 2.5f * std::numbers::pi / 180.0f); // leaning back
	CHECK(held.back().root_position.y > 0.004f);								   // risen
	const auto repeated =
			run<gestures::SustainLift>(test::analyse(test::click_track(300.0, 4.0, 1.0f)), gestures::LiftParameters{});
	for (const BodyOffsets &pose : repeated) {
		CHECK(pose.root_position.y < 0.001f);
	}
	const auto quiet =
			run<gestures::SustainLift>(test::analyse(test::tone(70, 70, 4.0, 0.01f)), gestures::LiftParameters{});
	CHECK(quiet.back().root_position.y == 0.0f);
}

TEST_CASE("phrase shift: music after a silence starts a phrase and a new posture, reproducibly") {
	const auto music = test::click_track(100.0, 3.0, 0.5f);
	const auto frames = test::analyse(join(join(music, std::vector<float>(test::test_sample_rate * 2, 0.0f)), music));
	std::vector<bool> started;
	const gestures::PhraseParameters parameters;
	const auto poses = run<gestures::PhraseShift>(frames, parameters, nullptr, &started);
	std::vector<double> starts;
	for (size_t k = 0; k < started.size(); ++k) {
		if (started[k]) {
			starts.push_back(frames[k].time);
		}
	}
	REQUIRE(starts.size() >= 1);
	CHECK(std::count_if(starts.begin(), starts.end(), [](double t) { return t > 4.9 && t < 5.2; }) == 1);
	const BodyOffsets settled = poses[static_cast<size_t>(7.5 * 100)];
	CHECK((settled[Joint::Spine] + settled[Joint::Head]).length() > 0.1f * 3.0f * std::numbers::pi / 180.0f);
	// The same seed gives the same postures; another seed others.
	const auto again = run<gestures::PhraseShift>(frames, parameters);
	CHECK(again[750][Joint::Head] == settled[Joint::Head]);
	gestures::PhraseParameters other = parameters;
	other.seed = 2.0f;
	CHECK(run<gestures::PhraseShift>(frames, other)[750][Joint::Head] != settled[Joint::Head]);
	// In the silence the posture went back toward neutral.
	const BodyOffsets silent = poses[static_cast<size_t>(4.9 * 100)];
	CHECK(silent[Joint::Head].length() < poses[290][Joint::Head].length() + 1e-6f);
}

// The posture is the phrase's: while the music rests (as the nod and the sway stop keeping time) the
// body relaxes to its own pose, and takes the posture up again if the phrase plays on after the rest;
// a rest too short for a new phrase (under the 0.8 s of silence that starts one, as PhraseShift hears
// it on the slow envelope: 1.2 s from the last click to the next) brings no new posture.
TEST_CASE("phrase shift: the posture relaxes while the music rests and comes back when the phrase plays on") {
	constexpr double bpm = 180.0, played = 4.0, rest = 0.9;
	std::vector<float> audio = test::click_track(bpm, played, 0.5f);
	audio.resize(audio.size() + static_cast<size_t>(rest * test::test_sample_rate), 0.0f);
	audio = join(audio, test::click_track(bpm, 4.0, 0.5f));
	audio.resize(audio.size() + static_cast<size_t>(3.0 * test::test_sample_rate), 0.0f);
	const auto frames = test::analyse(audio);
	std::vector<bool> started;
	const auto poses = run<gestures::PhraseShift>(frames, gestures::PhraseParameters{}, nullptr, &started);
	auto posture = [&](double t) {
		const BodyOffsets &pose = poses[std::min(static_cast<size_t>(std::lround(t * 100.0)), poses.size() - 1)];
		return (pose[Joint::Spine] + pose[Joint::Head]).length();
	};
	const double back = played + rest, end = back + 4.0;
	const double paused = first_rest(frames, played - 0.2), stopped = first_rest(frames, end - 0.2);
	int phrases = 0;
	for (size_t k = 0; k < started.size(); ++k) {
		phrases += started[k] && frames[k].time > 1.0 ? 1 : 0;
	}
	INFO("rests at " << paused << " and " << stopped << " s; posture " << posture(played) << " before the rest, "
					 << posture(back) << " as the clicks come back, " << posture(back + 2.5) << " 2.5 s later, "
					 << posture(stopped) << " and " << posture(stopped + 0.5) << " as the music stops and 0.5 s after");
	CHECK(phrases == 0); // the phrase plays on through the rest
	REQUIRE(paused < back);
	CHECK(posture(back) < 0.7 * posture(played));
	CHECK(posture(back + 2.5) > 0.95 * posture(played));
	REQUIRE(stopped < end + 1.0);
	CHECK(posture(stopped + 0.5) < 0.9 * posture(stopped));
}

TEST_CASE("shrug: shoulders lift on accents and sink back between them") {
	const auto poses =
			run<gestures::AccentShrug>(test::analyse(test::click_track(80.0, 10.0)), gestures::ShrugParameters{});
	float highest = 0.0f, lowest = 1.0f;
	for (size_t k = 500; k < 900; ++k) {
		highest = std::max(highest, poses[k][Joint::LeftShoulder].z);
		lowest = std::min(lowest, poses[k][Joint::LeftShoulder].z);
		CHECK(poses[k][Joint::RightShoulder].z == doctest::Approx(-poses[k][Joint::LeftShoulder].z));
	}
	CHECK(highest > 0.1f * 4.0f * std::numbers::pi / 180.0f);
	CHECK(lowest < 0.2f * highest); // sunk to about e^(-0.75 / 0.35) of it by the next beat
}

TEST_CASE("sway follows the beat: a 2-beat sway crosses the middle once a beat") {
	const auto frames = test::analyse(test::click_track(120.0, 16.0));
	const auto poses = run<gestures::TorsoSway>(frames, gestures::SwayParameters{});
	int crossings = 0;
	for (size_t k = 801; k < 1401; ++k) { // 6 s, 12 beats
		crossings += (poses[k][Joint::Spine].z > 0.0f) != (poses[k - 1][Joint::Spine].z > 0.0f);
	}
	CHECK(crossings >= 11);
	CHECK(crossings <= 13);
	gestures::SwayParameters free;
	free.period_beats = 0.0f; // every 4 s
	const auto loose = run<gestures::TorsoSway>(frames, free);
	crossings = 0;
	for (size_t k = 801; k < 1401; ++k) {
		crossings += (loose[k][Joint::Spine].z > 0.0f) != (loose[k - 1][Joint::Spine].z > 0.0f);
	}
	CHECK(crossings >= 2);
	CHECK(crossings <= 4);
}

// The music rests once its sound has been gone a beat and a half (the clicks last a few ms): a beat's
// silence between clicks is none; two and a half beats kept the character nodding and swaying for a
// second after the last note.
TEST_CASE("the music rests after a beat and a half of silence") {
	constexpr double bpm = 120.0, played = 6.0;
	std::vector<float> audio = test::click_track(bpm, played);
	audio.resize(audio.size() + static_cast<size_t>(3.0 * test::test_sample_rate), 0.0f);
	const auto frames = test::analyse(audio);
	double last_click = 0.0;
	for (const features::Frame &frame : frames) {
		last_click = frame[features::Channel::Onset] > 0.0f ? frame.time : last_click;
	}
	CHECK(first_rest(frames, 2.0) >= played + 0.1); // a beat's silence between clicks is no rest
	const double rest = first_rest(frames, played) - last_click;
	INFO("rests " << rest << " s after the last click");
	CHECK(rest > 1.5 * 60.0 / bpm - 0.02);
	CHECK(rest < 1.5 * 60.0 / bpm + 0.15);
}

// When the music stops, the body stops keeping time: no nod begins once the sound has rested for
// MusicState's rest, and the sway stops at its next turn and settles, rather than both going on,
// ever smaller, to beats nobody plays (the old nod still moved 3 s into the silence). Both start
// again with the music, the sway on the side of the bar it would have been on had the music not
// stopped: rests of an even and an odd number of beats. The clicks themselves leave most of every
// beat quiet, and that must not count as a rest.
TEST_CASE("when the music rests the nod and the sway stop keeping time, and start again with it") {
	constexpr double bpm = 120.0, played = 8.0, beat = 60.0 / bpm;
	const auto throughout = test::analyse(test::click_track(bpm, played + 6.0 + 8.0));
	const auto unbroken = run<gestures::TorsoSway>(throughout, gestures::SwayParameters{});
	for (const double rest : {4.0, 4.5}) {
		CAPTURE(rest);
		std::vector<float> audio = test::click_track(bpm, played);
		audio.resize(audio.size() + static_cast<size_t>(rest * test::test_sample_rate), 0.0f);
		audio = join(audio, test::click_track(bpm, 8.0));
		const auto frames = test::analyse(audio);
		const auto nods = run<gestures::HeadBob>(frames, gestures::HeadBobParameters{});
		const auto sways = run<gestures::TorsoSway>(frames, gestures::SwayParameters{});
		auto head = [&](size_t k) { return nods[k][Joint::Head].x; };
		auto tilt = [&](size_t k) { return sways[k][Joint::Spine].z; };
		auto nod_peaks = [&](double from, double to) {
			int peaks = 0;
			for (size_t k = 1; k + 1 < frames.size(); ++k) {
				const double t = frames[k].time;
				peaks += t >= from && t < to && head(k) > 0.005f && head(k) >= head(k - 1) && head(k) > head(k + 1);
			}
			return peaks;
		};
		// A nod a beat while the clicks play (4 to 8 s: 8 beats), none in the silence once the rest
		// is heard (1.5 beats after the last click) and the nod under way has ended, and a nod a beat
		// again from the second beat after the clicks come back.
		CHECK(nod_peaks(4.0, played) >= 7);
		double moving = 0.0;
		for (size_t k = 0; k < frames.size(); ++k) {
			if (frames[k].time >= played + 2.5 * beat && frames[k].time < played + rest) {
				moving = std::max(moving, static_cast<double>(std::abs(head(k))));
			}
		}
		CHECK(moving == 0.0);
		const double back = played + rest;
		CHECK(nod_peaks(back + 2.0 * beat, back + 6.0) >= 7);
		// The sway turns once a beat while the clicks play, and not at all in the silence after its
		// stop: it only settles towards the middle.
		auto turns = [&](double from, double to) {
			int count = 0;
			for (size_t k = 1; k + 1 < frames.size(); ++k) {
				const double t = frames[k].time;
				const float before = tilt(k) - tilt(k - 1), after = tilt(k + 1) - tilt(k);
				count += t >= from && t < to && before * after < 0.0f;
			}
			return count;
		};
		CHECK(turns(4.0, played) >= 7);
		CHECK(turns(played + 3.0 * beat, back) == 0);
		float settled = 0.0f;
		for (size_t k = 0; k < frames.size(); ++k) {
			settled = frames[k].time >= back - 0.1 && frames[k].time < back ? std::abs(tilt(k)) : settled;
		}
		CHECK(settled < 0.2f * 1.0f * std::numbers::pi_v<float> / 180.0f);
		CHECK(turns(back + 2.0 * beat, back + 6.0) >= 7);
		// Over to the same side on every beat as the sway through clicks that never stopped.
		int beats = 0, same_side = 0;
		for (size_t k = 0; k < frames.size() && k < unbroken.size(); ++k) {
			const double t = frames[k].time, since = t - back;
			if (since >= 4.0 * beat && since < 6.0 && std::abs(std::remainder(since, beat)) < 0.005) {
				++beats;
				same_side += (tilt(k) > 0.0f) == (unbroken[k][Joint::Spine].z > 0.0f);
			}
		}
		CHECK(beats >= 7);
		CHECK(same_side == beats);
	}
}

// The note pulse's turns are its still points, where the body reads as keeping time: each must sit
// just after a note (the onset detector's delay and no more), and each note must get one, however
// the tempo changes and with no beat to go by. A rock on a steady clock of its own (a sway), one
// that turns between the notes (its fastest point on them), or one that ignores notes closer than
// the stroke allows (a stroke per beat at the first tempo) fails.
TEST_CASE("note pulse: the upper body turns on every note, slow or fast, and only there") {
	const std::vector<std::pair<double, double>> segments = {{70.0, 4.0}, {140.0, 4.0}, {50.0, 4.8}, {95.0, 4.0}};
	std::vector<float> audio;
	std::vector<double> notes;
	double start = 0.0;
	for (const auto &[bpm, seconds] : segments) {
		audio = join(audio, test::click_track(bpm, seconds));
		for (double t = start; t < start + seconds - 1e-6; t += 60.0 / bpm) {
			notes.push_back(t);
		}
		start += seconds;
	}
	const auto frames = test::analyse(audio);
	const auto poses = run<gestures::NotePulse>(frames, gestures::PulseParameters{});
	const std::vector<double> turns = spine_turns(frames, poses);
	auto after_a_note = [&](double t) {
		return std::any_of(notes.begin(), notes.end(), [&](double n) { return t >= n && t <= n + 0.12; });
	};
	int turned = 0, counted = 0;
	for (const double note : notes) {
		if (note < 1.0) {
			continue; // the level is still rising
		}
		++counted;
		turned += std::any_of(turns.begin(), turns.end(), [&](double t) { return t >= note && t <= note + 0.12; });
	}
	std::string delays;
	for (const double t : turns) {
		double nearest = 1e9;
		for (const double n : notes) {
			nearest = t >= n ? std::min(nearest, t - n) : nearest;
		}
		delays += std::to_string(static_cast<int>(nearest * 1000)) + " ";
	}
	INFO(turned << " of " << counted << " notes turned the body; " << turns.size()
				<< " turns, ms after a note: " << delays);
	CHECK(turned >= 0.95 * counted);
	CHECK(std::count_if(turns.begin(), turns.end(), after_a_note) >= 0.95 * static_cast<double>(turns.size()));
	// It moves between the notes: the rock spans a good share of its depth.
	float lowest = 0.0f, highest = 0.0f;
	for (size_t k = 200; k < poses.size(); ++k) {
		lowest = std::min(lowest, poses[k][Joint::Spine].x);
		highest = std::max(highest, poses[k][Joint::Spine].x);
	}
	CHECK((highest - lowest) / 0.4f > 0.3f * 10.0f * std::numbers::pi_v<float> / 180.0f);
}

TEST_CASE("note pulse: the first note after a rest moves the body on its own frame, a full stroke") {
	// Before the smoothed level has risen, the note's own level sizes the stroke: a live player's
	// first note after a rest must show at once.
	const auto frames =
			test::analyse(join(std::vector<float>(test::test_sample_rate, 0.0f), test::click_track(70.0, 6.0)));
	const auto poses = run<gestures::NotePulse>(frames, gestures::PulseParameters{});
	size_t first = 0;
	while (first < frames.size() && frames[first][Channel::Onset] <= 0.0f) {
		++first;
	}
	REQUIRE(first < frames.size());
	CHECK(first >= 100);
	CHECK(poses[first - 1][Joint::Spine].x == 0.0f);
	CHECK(std::abs(poses[first][Joint::Spine].x) > 1e-5f);
	float first_stroke = 0.0f, widest = 0.0f;
	for (size_t k = first; k < poses.size(); ++k) {
		const float lean = std::abs(poses[k][Joint::Spine].x);
		widest = std::max(widest, lean);
		if (k < first + 40) {
			first_stroke = std::max(first_stroke, lean);
		}
	}
	INFO("first stroke " << first_stroke << " rad in 0.4 s, widest " << widest);
	CHECK(first_stroke > 0.3f * widest);
}

// Where a watcher sees the rock stop: issue 13's kinematic beats, the minima of the speed smoothed
// over 2 frames at 30 fps (6.7 at 100), must sit on the notes when the notes come on time (MIDI, or
// audio onsets put back where they were heard): a median within 30 ms, most within 50 ms. Notes 0.3
// to 0.8 s apart with rubato, exact onsets from the symbolic analysis. A stroke that has all but
// stopped before the next note (a spring as quick as the notes are apart: median -55 ms, 42 %
// within 50 ms) has its smoothed minimum before the note; one twice as slow, after it (+75 ms, 30 %).
TEST_CASE("note pulse: the rock's smoothed speed is least on the notes") {
	std::mt19937 rng(5);
	std::uniform_real_distribution<double> gap(0.3, 0.8);
	std::vector<midi::Event> events;
	std::vector<double> notes;
	for (double t = 0.5; t < 40.0; t += gap(rng)) {
		notes.push_back(t);
		events.push_back(midi::Event::note_on(t, 0, 60, 90));
		events.push_back(midi::Event::note_off(t + 0.1, 0, 60));
	}
	const auto frames = midi::analyze_events(events, 4100);
	const auto poses = run<gestures::NotePulse>(frames, gestures::PulseParameters{});
	const std::vector<double> offsets = still_points_from_notes(frames, poses, notes, 1.5, 40.0);
	check_still_on_the_notes(offsets);
}

// A dotted rhythm (a march: dotted eighth, sixteenth, quarter, twice a bar, at 112 BPM with a little
// rubato) alternates strokes of 0.4 and 0.67 s, the sixteenth riding on the second. Its still points
// must sit on its notes too, played as written or stamped on 30 fps display frames as live notes are. A
// stroke as long as the notes' smoothed spacing (0.53 s) is cut short by the 0.4 s gap and rests before
// the end of the 0.67 s one; a stroke as long as the gap before it, the other way round.
TEST_CASE("note pulse: a dotted rhythm's rock is least on its notes") {
	for (const bool live : {false, true}) {
		std::mt19937 rng(3);
		std::uniform_real_distribution<double> early_or_late(-0.008, 0.008);
		std::vector<midi::Event> events;
		std::vector<double> notes;
		double beat_start = 0.5;
		for (int beat = 0; beat < 72; beat += 2) {
			const double beat_seconds = 60.0 / (112.0 * (1.0 + 0.03 * std::sin(beat * std::numbers::pi / 16.0)));
			for (const double at : {0.0, 0.75, 1.0}) {
				const double played = beat_start + at * beat_seconds + early_or_late(rng);
				const double heard = live ? (std::floor(played * 30.0) + 1.0) / 30.0 : played;
				notes.push_back(played);
				events.push_back(midi::Event::note_on(heard, 0, 60, 90));
				events.push_back(midi::Event::note_off(heard + 0.05, 0, 60));
			}
			beat_start += 2.0 * beat_seconds;
		}
		const auto frames = midi::analyze_events(events, static_cast<size_t>(beat_start * 100.0) + 100);
		const auto poses = run<gestures::NotePulse>(frames, gestures::PulseParameters{});
		const std::string heard = live ? "stamped on display frames" : "as played";
		INFO("notes " << heard);
		check_still_on_the_notes(still_points_from_notes(frames, poses, notes, 3.0, beat_start));
	}
}

// A run's notes are grouped into strokes, a few notes each: the rock must quicken as the playing
// does and slow as it slows. Regrouping at each tempo (a turn at the first note 0.25 s after the last)
// makes 7 notes a second rock faster than 9 (two notes a stroke, 286 ms, against three, 333 ms).
TEST_CASE("note pulse: a run keeps its grouping, so the rock follows the run's tempo") {
	const std::vector<std::pair<double, double>> runs = {{9.0, 6.0}, {7.0, 6.0}, {10.0, 6.0}}; // notes/s, seconds
	std::vector<midi::Event> events;
	std::vector<std::pair<double, double>> spans;
	double start = 0.5;
	for (const auto &[rate, seconds] : runs) {
		for (double t = start; t < start + seconds - 1e-6; t += 1.0 / rate) {
			events.push_back(midi::Event::note_on(t, 0, 60, 90));
			events.push_back(midi::Event::note_off(t + 0.05, 0, 60));
		}
		spans.emplace_back(start + 1.0, start + seconds); // a second to settle into the tempo
		start += seconds;
	}
	const auto frames = midi::analyze_events(events, static_cast<size_t>(start * 100.0) + 100);
	const auto poses = run<gestures::NotePulse>(frames, gestures::PulseParameters{});
	std::vector<double> speeds;
	for (const auto &[from, to] : spans) {
		double sum = 0.0;
		int count = 0;
		for (size_t k = 1; k < poses.size(); ++k) {
			if (frames[k].time >= from && frames[k].time < to) {
				sum += std::abs(poses[k][Joint::Spine].x - poses[k - 1][Joint::Spine].x) / 0.01;
				++count;
			}
		}
		speeds.push_back(sum / count);
	}
	INFO("mean spine speed at 9, 7 and 10 notes/s: " << speeds[0] << " " << speeds[1] << " " << speeds[2]);
	CHECK(speeds[1] < 0.9 * speeds[0]);
	CHECK(speeds[2] > 1.05 * speeds[0]);
}

// An onset detector misses soft notes: aubio flags 315 of the 384 sixteenths of the coupling set's
// etude. The run's time goes on through a note not heard, so the rock must keep turning every two
// notes on the notes as played, heard or not. Counting only the notes heard, a stroke missing one
// of its notes waits for a third and comes to rest between notes before it turns.
TEST_CASE("note pulse: a run keeps its time through notes that were not heard") {
	for (const unsigned seed : {11u, 12u, 13u, 14u}) {
		std::mt19937 rng(seed);
		std::bernoulli_distribution unheard(0.2);
		std::vector<midi::Event> events;
		std::vector<double> played;
		for (int i = 0; i < 240; ++i) {
			const double t = 0.5 + 0.11 * i;
			played.push_back(t);
			if (i < 8 || !unheard(rng)) { // the run is heard whole as it starts
				events.push_back(midi::Event::note_on(t, 0, 60, 90));
				events.push_back(midi::Event::note_off(t + 0.05, 0, 60));
			}
		}
		const auto frames = midi::analyze_events(events, 2800);
		const auto poses = run<gestures::NotePulse>(frames, gestures::PulseParameters{});
		const std::vector<double> turns = spine_turns(frames, poses);
		int two_notes = 0, three_notes = 0, strokes = 0;
		for (size_t i = 1; i < turns.size(); ++i) {
			if (turns[i - 1] > 2.0) {
				++strokes;
				const double stroke = turns[i] - turns[i - 1];
				two_notes += std::abs(stroke - 0.22) < 0.02 ? 1 : 0;
				three_notes += std::abs(stroke - 0.33) < 0.02 ? 1 : 0;
			}
		}
		const std::vector<double> offsets = still_points_from_notes(frames, poses, played, 2.0, 26.5);
		const auto on_a_note =
				std::count_if(offsets.begin(), offsets.end(), [](double d) { return std::abs(d) <= 0.02; });
		INFO("seed " << seed << ": " << two_notes << " and " << three_notes << " of " << strokes
					 << " strokes two and three notes long; " << on_a_note << " of " << offsets.size()
					 << " still points within 20 ms of a played note");
		CHECK(strokes >= 80);
		CHECK(two_notes >= 0.6 * strokes);
		CHECK(two_notes + three_notes >= 0.8 * strokes);
		CHECK(on_a_note >= 0.68 * static_cast<double>(offsets.size()));
	}
}

// Running sixteenths at 132 BPM (114 ms, the coupling set's etude) are rocked two a stroke, on the
// eighths, whichever of the run's first notes a detector missed. Groups kept as first formed left
// such a run two notes a stroke or three by its first notes: three on these notes, two on the
// etude's render and three on the same render 25 dB quieter (98 and 65 mm/s).
TEST_CASE("note pulse: a run groups alike whichever of its first notes were not heard") {
	constexpr double sixteenth = 60.0 / 132.0 / 4.0;
	const std::vector<std::vector<int>> unheard = {{}, {1}, {2}, {3}, {4}, {5}, {1, 4}, {2, 5}, {3, 6}};
	for (const std::vector<int> &missed : unheard) {
		std::vector<midi::Event> events;
		for (int i = 0; i < 160; ++i) {
			if (std::find(missed.begin(), missed.end(), i) == missed.end()) {
				const double t = 0.5 + sixteenth * i;
				events.push_back(midi::Event::note_on(t, 0, 60, 90));
				events.push_back(midi::Event::note_off(t + 0.05, 0, 60));
			}
		}
		const auto frames = midi::analyze_events(events, 2000);
		const auto poses = run<gestures::NotePulse>(frames, gestures::PulseParameters{});
		const std::vector<double> turns = spine_turns(frames, poses);
		int two_notes = 0, strokes = 0;
		for (size_t i = 1; i < turns.size(); ++i) {
			if (turns[i - 1] > 3.0 && turns[i] < 0.5 + sixteenth * 159) {
				++strokes;
				two_notes += std::abs(turns[i] - turns[i - 1] - 2 * sixteenth) < 0.025 ? 1 : 0;
			}
		}
		std::string which;
		for (const int note : missed) {
			which += " " + std::to_string(note);
		}
		INFO("notes not heard:" << (missed.empty() ? " none" : which) << "; " << two_notes << " of " << strokes
								<< " strokes two notes long");
		CHECK(strokes >= 60);
		CHECK(two_notes >= 0.9 * strokes);
	}
}

// A run that slows to half its speed (sixteenths, then eighths) is notes played slower, not notes
// not heard: after a stroke or two the rock regroups and turns on the eighths. Taking every eighth
// for a sixteenth and a missing one would keep strokes of three sixteenths' length, each at rest for
// the last 110 ms before its turn.
TEST_CASE("note pulse: a run that slows down regroups and turns on its notes") {
	std::vector<midi::Event> events;
	std::vector<double> notes;
	double t = 0.5;
	for (; t < 6.5; t += 0.11) {
		notes.push_back(t);
	}
	const double slower = t;
	for (; t < 22.0; t += 0.22) {
		notes.push_back(t);
	}
	for (const double note : notes) {
		events.push_back(midi::Event::note_on(note, 0, 60, 90));
		events.push_back(midi::Event::note_off(note + 0.05, 0, 60));
	}
	const auto frames = midi::analyze_events(events, 2300);
	const auto poses = run<gestures::NotePulse>(frames, gestures::PulseParameters{});
	check_still_on_the_notes(still_points_from_notes(frames, poses, notes, slower + 2.5, 22.0));
}

TEST_CASE("the performance arc grows gestures at the start and shrinks them at a known end") {
	const auto frames = test::analyse(test::click_track(100.0, 30.0));
	gestures::ArcParameters arc;
	arc.weight = 1.0f;
	gestures::PerformanceArc performance;
	gestures::MusicState music;
	std::vector<double> scale;
	for (const features::Frame &frame : frames) {
		music.update(frame, {}, 0.01);
		scale.push_back(performance.step(music, arc, 30.0));
	}
	CHECK(scale[100] < 0.5);
	CHECK(scale[1500] == doctest::Approx(1.0));
	CHECK(scale[2950] < 0.45);
	for (size_t k = 1; k < scale.size(); ++k) {
		CHECK(std::abs(scale[k] - scale[k - 1]) < 0.01);
	}
	arc.weight = 0.0f;
	CHECK(performance.step(music, arc, 30.0) == 1.0);
}

// Live notes are stamped on display frames (Godot gives InputEventMIDI no time): 110 ms sixteenths
// played a little unevenly (up to 12 ms early or late) come 67, 100, 133 or 167 ms apart at 30 fps.
// The run must keep its grouping of two notes a stroke as it does from a file (at 110 ms, as in
// the test above); a gap pair judged uneven drops it to one note a stroke, or a stroke stretched by
// late stamps to three, and the rock's speed changes for no change in the playing.
TEST_CASE("note pulse: a run stamped on 30 fps display frames keeps its grouping") {
	for (const unsigned seed : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u}) {
		std::mt19937 rng(seed);
		std::uniform_real_distribution<double> early_or_late(-0.012, 0.012);
		std::vector<midi::Event> events;
		for (int i = 0; i < 180; ++i) {
			const double played = 0.5 + 0.11 * i + early_or_late(rng);
			const double stamped = (std::floor(played * 30.0) + 1.0) / 30.0; // the display frame after it
			events.push_back(midi::Event::note_on(stamped, 0, 60, 90));
			events.push_back(midi::Event::note_off(stamped + 0.05, 0, 60));
		}
		const auto frames = midi::analyze_events(events, 2200);
		const auto poses = run<gestures::NotePulse>(frames, gestures::PulseParameters{});
		const std::vector<double> turns = spine_turns(frames, poses);
		double shortest = 1e9;
		for (size_t i = 1; i < turns.size(); ++i) {
			if (turns[i - 1] > 1.5) {
				shortest = std::min(shortest, turns[i] - turns[i - 1]);
			}
		}
		INFO("seed " << seed << ": " << turns.size() << " turns, the shortest stroke " << shortest << " s");
		CHECK(turns.size() >= 80); // two notes a stroke: 90 turns; three: 60; one: 180
		CHECK(turns.size() <= 100);
		CHECK(shortest >= 0.17); // two notes a stroke: 200 to 267 ms; one: 67 to 167
	}
}
