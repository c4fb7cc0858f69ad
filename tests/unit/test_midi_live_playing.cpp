// Live playing through the symbolic analyzer, pushed the way MusicGestureModifier3D pushes it: Godot
// hands the MIDI that came in since the last display frame to _input at the start of the next one,
// the node pushes each event without a time (the analyzer stamps it on its own frame clock) and then
// steps the feature frames up to the display frame's time. Every test here fails with the frozen
// clock of before (every live note taken as played at time 0): no tempo, no beats, a level decaying
// from time 0, a density that falls to 0.
#include "core/gestures/gesture_engine.h"
#include "core/midi/symbolic_analyzer.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <vector>

using namespace cadenza::midi;
using cadenza::features::Channel;
using cadenza::features::Frame;

namespace {

constexpr int feature_rate = 100;

struct LiveRun {
	std::vector<Frame> frames;
	std::vector<double> arrivals; // the time each note-on was stamped with, in order
};

// Plays `events` (times are when the player plays them, ascending) for `seconds`, live, with a
// display frame every 1 / display_fps seconds.
LiveRun play_live(const std::vector<Event> &events, double seconds, double display_fps = 60.0) {
	SymbolicConfig config;
	config.frame_rate = feature_rate;
	const auto analyzer = std::make_unique<SymbolicAnalyzer>(config);
	LiveRun run;
	size_t next = 0;
	std::vector<Event> arrived; // pushed, not yet applied
	for (int64_t n = 1; n / display_fps <= seconds; ++n) {
		const double display_time = static_cast<double>(n) / display_fps;
		for (; next < events.size() && events[next].time < display_time; ++next) {
			Event live = events[next];
			live.time = NAN; // InputEventMIDI has no time stamp
			analyzer->push(live);
			arrived.push_back(events[next]);
		}
		bool stepped = false;
		while (analyzer->next_frame_time() <= display_time) {
			run.frames.push_back(analyzer->next_frame());
			stepped = true;
		}
		if (stepped) { // applied now (above 100 display frames a second, not every frame steps one)
			for (const Event &event : arrived) {
				if (event.type == EventType::NoteOn) {
					run.arrivals.push_back(analyzer->notes().onset_time(event.channel, event.number));
				}
			}
			arrived.clear();
		}
	}
	return run;
}

// Short notes at the given onset times, all at `velocity`.
std::vector<Event> notes_at(const std::vector<double> &onsets, int velocity = 100, double length = 0.1) {
	std::vector<Event> events;
	for (size_t i = 0; i < onsets.size(); ++i) {
		const int note = 60 + static_cast<int>(i % 7);
		events.push_back(Event::note_on(onsets[i], 0, note, velocity));
		events.push_back(Event::note_off(onsets[i] + length, 0, note));
	}
	std::stable_sort(events.begin(), events.end(), [](const Event &a, const Event &b) { return a.time < b.time; });
	return events;
}

std::vector<double> steady(double bpm, int count, double start = 0.5) {
	std::vector<double> onsets;
	for (int i = 0; i < count; ++i) {
		onsets.push_back(start + i * 60.0 / bpm);
	}
	return onsets;
}

double nearest(const std::vector<double> &times, double time) {
	double best = 1e9;
	for (double t : times) {
		best = std::min(best, std::fabs(t - time));
	}
	return best;
}

struct BeatFit {
	int beats = 0;
	double worst_seconds = 0.0; // distance of the worst beat from the nearest played beat
};

// The beats flagged in [from, to) against the played beats.
BeatFit beats_against(const LiveRun &run, const std::vector<double> &played_beats, double from, double to) {
	BeatFit fit;
	for (const Frame &frame : run.frames) {
		if (frame[Channel::Beat] == 1.0f && frame.time >= from && frame.time < to) {
			++fit.beats;
			fit.worst_seconds = std::max(fit.worst_seconds, nearest(played_beats, frame.time));
		}
	}
	return fit;
}

// The largest relative tempo error over the frames in [from, to) against `bpm_at(time)`.
template <typename F> double worst_tempo_error(const LiveRun &run, double from, double to, F bpm_at) {
	double worst = 0.0;
	for (const Frame &frame : run.frames) {
		if (frame.time >= from && frame.time < to) {
			worst = std::max(worst, std::fabs(frame[Channel::Tempo] / bpm_at(frame.time) - 1.0));
		}
	}
	return worst;
}

} // namespace

TEST_CASE("live notes are stamped when they arrive: within a display frame and a feature frame of when they were "
		  "played") {
	const std::vector<double> played = steady(97.0, 40);
	for (double display_fps : {30.0, 60.0, 144.0}) {
		CAPTURE(display_fps);
		const LiveRun run = play_live(notes_at(played), 26.0, display_fps);
		REQUIRE(run.arrivals.size() == played.size());
		double sum = 0.0, sum_squares = 0.0, worst = 0.0;
		for (size_t i = 0; i < played.size(); ++i) {
			const double late = played[i] - run.arrivals[i]; // a stamp is never after the playing
			CHECK(late >= 0.0);
			CHECK(late < 1.0 / display_fps + 1.0 / feature_rate);
			sum += late;
			sum_squares += late * late;
			worst = std::max(worst, late);
		}
		const double mean = sum / played.size();
		const double sd = std::sqrt(std::max(0.0, sum_squares / played.size() - mean * mean));
		std::printf("live MIDI stamp at %.0f display fps: played - stamped mean %.1f ms, sd %.1f ms, worst %.1f ms\n",
				display_fps, mean * 1e3, sd * 1e3, worst * 1e3);
	}
}

TEST_CASE("steady playing at 60, 90, 120 and 180 BPM: the tempo within 3 % after eight beats, beats within 40 ms") {
	for (double bpm : {60.0, 90.0, 120.0, 180.0}) {
		CAPTURE(bpm);
		const std::vector<double> played = steady(bpm, 24);
		const double eighth_beat = played[8];
		const LiveRun run = play_live(notes_at(played), played.back() + 0.5);
		const double error = worst_tempo_error(run, eighth_beat, played.back(), [&](double) { return bpm; });
		const BeatFit fit = beats_against(run, played, eighth_beat, played.back());
		std::printf("live MIDI at %.0f BPM: worst tempo error %.2f %% after 8 beats, beats %d, worst beat %.1f ms "
					"from the played one\n",
				bpm, error * 100.0, fit.beats, fit.worst_seconds * 1e3);
		CHECK(error <= 0.03);
		CHECK(fit.beats >= 14); // one per played beat, 15 of them
		CHECK(fit.beats <= 16);
		CHECK(fit.worst_seconds <= 0.04);
	}
}

TEST_CASE("a player who speeds up or slows down by 15 %: the tempo and the beats follow") {
	for (double change : {0.15, -0.15}) {
		CAPTURE(change);
		// 120 BPM for 8 beats, then the tempo glides by `change` over 16 beats and stays there.
		std::vector<double> played{0.5};
		std::vector<double> bpm_of{120.0};
		for (int i = 1; i < 40; ++i) {
			const double bpm = 120.0 * (1.0 + change * std::clamp((i - 8) / 16.0, 0.0, 1.0));
			played.push_back(played.back() + 60.0 / bpm);
			bpm_of.push_back(bpm);
		}
		const auto played_bpm = [&](double time) { // the tempo of the interval being played
			size_t i = 1;
			while (i + 1 < played.size() && played[i] < time) {
				++i;
			}
			return bpm_of[i];
		};
		const LiveRun run = play_live(notes_at(played), played.back() + 0.5);
		const double during = worst_tempo_error(run, played[8], played[24], played_bpm);
		const double after = worst_tempo_error(run, played[28], played.back(), played_bpm);
		const BeatFit drifting = beats_against(run, played, played[8], played[28]);
		const BeatFit settled = beats_against(run, played, played[28], played.back()); // 4 beats on
		std::printf("live MIDI drifting %+.0f %%: worst tempo error %.2f %% while it drifts, %.2f %% after; worst "
					"beat %.1f ms from the played one while it drifts, %.1f ms after\n",
				change * 100.0, during * 100.0, after * 100.0, drifting.worst_seconds * 1e3,
				settled.worst_seconds * 1e3);
		// While the tempo glides the estimate lags it by a few per cent, so the beats lag a little.
		CHECK(during <= 0.06);
		CHECK(after <= 0.03);
		CHECK(drifting.beats + settled.beats >= 29);
		CHECK(drifting.worst_seconds <= 0.06);
		CHECK(settled.worst_seconds <= 0.04);
	}
}

TEST_CASE("swung eighths at 120 BPM: the tempo is the beat's, and the beats fall on the beat notes") {
	std::vector<double> played, on_beats;
	for (int beat = 0; beat < 24; ++beat) {
		const double time = 0.5 + beat * 0.5;
		on_beats.push_back(time);
		played.push_back(time);
		played.push_back(time + 0.5 * 2.0 / 3.0); // the swung off-beat, two thirds into the beat
	}
	const LiveRun run = play_live(notes_at(played), on_beats.back() + 0.5);
	const double error = worst_tempo_error(run, on_beats[8], on_beats.back(), [](double) { return 120.0; });
	const BeatFit fit = beats_against(run, on_beats, on_beats[8], on_beats.back());
	std::printf("live MIDI swung at 120 BPM: worst tempo error %.2f %%, worst beat %.1f ms from the beat note\n",
			error * 100.0, fit.worst_seconds * 1e3);
	CHECK(error <= 0.03);
	CHECK(fit.beats >= 14);
	CHECK(fit.worst_seconds <= 0.04);
}

// A run states its beat as surely as quarter notes do: sixteenths at 132 BPM are 110 ms apart, faster
// than any tempo, and each note's intervals to the three before it are a quarter, a half and three
// quarters of a beat. Counted as unexplained, they held the confidence under the beats' threshold:
// no beat ever came, however long the run. Which note of four is the beat, the timing cannot say; the
// accent on it does (a beat on any note but the accented one is at least 110 ms from a played beat).
// The run starts on the beat's last sixteenth, so a tracker that ignores loudness starts its beats
// from the note it happens to be on. (Whether even notes are triplets or eighths, nothing says.)
TEST_CASE("running sixteenths at 132 BPM, accented on the beat: the beat's tempo, and a beat on every accent") {
	enum class Accent { plain, chord, late };
	for (const Accent accent : {Accent::plain, Accent::chord, Accent::late}) {
		// A chord whose first tone is soft: the onset is as strong as its loudest. Late: leaned on, 12 ms
		// after its place, so the sixteenth before it begins the longer interval.
		const char *name = accent == Accent::plain	 ? ""
						   : accent == Accent::chord ? ", accents as chords"
													 : ", accents late";
		CAPTURE(name);
		const std::vector<double> played = steady(4 * 132.0, 97);
		std::vector<Event> events;
		std::vector<double> beats;
		for (size_t i = 0; i < played.size(); ++i) {
			const bool on_the_beat = i % 4 == 1;
			const int note = 60 + static_cast<int>(i % 7);
			const double at = played[i] + (on_the_beat && accent == Accent::late ? 0.012 : 0.0);
			beats.insert(beats.end(), on_the_beat, at);
			if (on_the_beat && accent == Accent::chord) {
				events.push_back(Event::note_on(at - 0.004, 0, note - 12, 40));
				events.push_back(Event::note_off(at + 0.05, 0, note - 12));
			}
			events.push_back(Event::note_on(at, 0, note, on_the_beat ? 110 : 70));
			events.push_back(Event::note_off(at + 0.05, 0, note));
		}
		std::stable_sort(events.begin(), events.end(), [](const Event &a, const Event &b) { return a.time < b.time; });
		const double eighth_beat = beats[8];
		const LiveRun run = play_live(events, played.back() + 0.5);
		const double error = worst_tempo_error(run, eighth_beat, played.back(), [&](double) { return 132.0; });
		const BeatFit fit = beats_against(run, beats, eighth_beat, played.back());
		// Each beat's accent is the accented note's, seen within the 50 ms it may come after the beat.
		float weakest_accent = 1.0f;
		for (size_t k = 0; k + 5 < run.frames.size(); ++k) {
			if (run.frames[k][Channel::Beat] == 1.0f && run.frames[k].time >= eighth_beat &&
					run.frames[k].time < played.back()) {
				weakest_accent = std::min(weakest_accent, run.frames[k + 5][Channel::BeatAccent]);
			}
		}
		std::printf("live MIDI, sixteenths at 132 BPM%s: worst tempo error %.2f %% after 8 beats, beats %d, worst "
					"beat %.1f ms from a played beat, weakest beat accent %.2f\n",
				name, error * 100.0, fit.beats, fit.worst_seconds * 1e3, weakest_accent);
		CHECK(error <= 0.03);
		CHECK(fit.beats >= 14); // one per played beat, 15 of them
		CHECK(fit.beats <= 16);
		CHECK(fit.worst_seconds <= 0.04);
		CHECK(weakest_accent == doctest::Approx(110.0 / 127.0));
	}
}

TEST_CASE("a 10 s pause: the beats stop, and follow again when the player resumes at another tempo") {
	std::vector<double> played = steady(100.0, 16);
	const double pause_from = played.back();
	const std::vector<double> resumed = steady(80.0, 20, pause_from + 10.0);
	played.insert(played.end(), resumed.begin(), resumed.end());
	const LiveRun run = play_live(notes_at(played), played.back() + 0.5);
	const BeatFit in_pause = beats_against(run, played, pause_from + 3.0, resumed.front());
	CHECK(in_pause.beats == 0);
	const double error = worst_tempo_error(run, resumed[8], resumed.back(), [](double) { return 80.0; });
	const BeatFit fit = beats_against(run, resumed, resumed[8], resumed.back());
	std::printf("live MIDI resumed at 80 BPM after a 10 s pause: worst tempo error %.2f %% after 8 beats, worst beat "
				"%.1f ms\n",
			error * 100.0, fit.worst_seconds * 1e3);
	CHECK(error <= 0.03);
	CHECK(fit.beats >= 10);
	CHECK(fit.worst_seconds <= 0.04);
}

TEST_CASE("equal velocities give a steady loudness and note density, however long the playing") {
	const std::vector<double> played = steady(120.0, 40);
	const LiveRun run = play_live(notes_at(played, 90, 0.3), played.back() + 0.5);
	float quietest = 0.0f, loudest = -200.0f; // dB
	for (const Frame &frame : run.frames) {
		if (frame[Channel::Onset] == 1.0f && frame.time > 1.0) {
			// Two frames after each onset: the note's level before it decays much.
			const Frame &after = run.frames[static_cast<size_t>(frame.index + 2)];
			quietest = std::min(quietest, after[Channel::Loudness]);
			loudest = std::max(loudest, after[Channel::Loudness]);
			if (frame.time > 3.0) {
				CHECK(after[Channel::NoteDensity] == doctest::Approx(2.0).epsilon(0.15));
			}
		}
	}
	std::printf("live MIDI equal velocities: loudness after each onset from %.2f to %.2f dB\n", quietest, loudest);
	CHECK(loudest - quietest < 0.5f);
	CHECK(quietest > -12.0f); // velocity 90: 40 log10(90 / 127) - 3 dB = -9 dB
}

TEST_CASE("chords, the sustain pedal, a lost note-off and a stuck note, as a player expects them") {
	SUBCASE("a chord spread over two display frames is one onset, and the tempo is the chords'") {
		std::vector<Event> events;
		for (int i = 0; i < 20; ++i) {
			const double time = 0.5 + i * 0.6; // 100 BPM
			for (int voice = 0; voice < 3; ++voice) {
				events.push_back(Event::note_on(time + voice * 0.012, 0, 60 + 4 * voice, 80));
				events.push_back(Event::note_off(time + 0.4, 0, 60 + 4 * voice));
			}
		}
		std::stable_sort(events.begin(), events.end(), [](const Event &a, const Event &b) { return a.time < b.time; });
		const LiveRun run = play_live(events, 12.5);
		CHECK(run.frames[1100][Channel::NoteDensity] == doctest::Approx(1.0 / 0.6).epsilon(0.2));
		CHECK(run.frames[1100][Channel::Tempo] == doctest::Approx(100.0).epsilon(0.03));
		CHECK(run.frames[1100][Channel::Pitch] == 68.0f);
	}
	SUBCASE("the pedal keeps released notes sounding until it lifts") {
		const LiveRun run =
				play_live({Event::control(0.2, 0, sustain_controller, 127), Event::note_on(0.5, 0, 60, 100),
								  Event::note_off(0.7, 0, 60), Event::control(1.5, 0, sustain_controller, 0)},
						2.0);
		CHECK(run.frames[100][Channel::Rms] > 0.0f); // 1.0 s: released, held by the pedal
		CHECK(run.frames[100][Channel::Voiced] == 1.0f);
		CHECK(run.frames[170][Channel::Rms] == 0.0f); // pedal up at 1.5 s
		CHECK(run.frames[170][Channel::Voiced] == 0.0f);
	}
	SUBCASE("a key struck again without its note-off is one note, struck anew") {
		const LiveRun run = play_live(
				{Event::note_on(0.5, 0, 60, 40), Event::note_on(1.0, 0, 60, 120), Event::note_off(1.5, 0, 60)}, 2.0);
		CHECK(run.frames[120][Channel::Loudness] > run.frames[90][Channel::Loudness] + 8.0f);
		CHECK(run.frames[180][Channel::Rms] == 0.0f);
	}
	SUBCASE("a note without a note-off stops sounding after 20 s; All Notes Off and All Sound Off silence at once") {
		const LiveRun run = play_live(
				{Event::note_on(0.5, 0, 72, 100), Event::note_on(0.5, 1, 48, 100), Event::note_on(30.0, 2, 50, 100),
						Event::control(31.0, 2, all_notes_off_controller, 0), Event::note_on(32.0, 3, 52, 100),
						Event::control(33.0, 3, all_sound_off_controller, 0)},
				34.0);
		CHECK(run.frames[2000][Channel::Voiced] == 1.0f); // 20.0 s: still held
		CHECK(run.frames[2000][Channel::Pitch] == 72.0f);
		CHECK(run.frames[2100][Channel::Voiced] == 0.0f); // 21.0 s: taken as lost
		CHECK(run.frames[2100][Channel::Rms] == 0.0f);
		CHECK(run.frames[2100][Channel::Pitch] == 72.0f); // the last melody note is kept
		CHECK(run.frames[3050][Channel::Voiced] == 1.0f);
		CHECK(run.frames[3150][Channel::Voiced] == 0.0f);
		CHECK(run.frames[3250][Channel::Voiced] == 1.0f);
		CHECK(run.frames[3350][Channel::Voiced] == 0.0f);
	}
}

TEST_CASE("the same notes give the same motion live as offline, within what arriving on a display frame shifts") {
	// Expressive playing: rubato around 96 BPM, dynamics, a chord every fourth beat, a held note.
	std::vector<Event> events;
	double time = 0.4;
	for (int i = 0; i < 48; ++i) {
		const double bpm = 96.0 * (1.0 + 0.08 * std::sin(i * 0.4));
		const int velocity = 50 + (i * 37) % 70;
		events.push_back(Event::note_on(time, 0, 60 + (i * 5) % 12, velocity));
		events.push_back(Event::note_off(time + 0.3, 0, 60 + (i * 5) % 12));
		if (i % 4 == 0) {
			events.push_back(Event::note_on(time + 0.01, 0, 48, velocity));
			events.push_back(Event::note_off(time + 1.5, 0, 48));
		}
		time += 60.0 / bpm;
	}
	std::stable_sort(events.begin(), events.end(), [](const Event &a, const Event &b) { return a.time < b.time; });
	const LiveRun live = play_live(events, time + 1.0);
	SymbolicConfig config;
	config.frame_rate = feature_rate;
	const std::vector<Frame> offline =
			analyze_events(events, static_cast<int64_t>(live.frames.size()), config); // no tempo map, as live
	REQUIRE(offline.size() == live.frames.size());

	// The motion: the gesture engine stepped on each path's frames, as the node steps it.
	const auto live_engine = std::make_unique<cadenza::gestures::GestureEngine>(feature_rate);
	const auto offline_engine = std::make_unique<cadenza::gestures::GestureEngine>(feature_rate);
	const auto frozen_engine = std::make_unique<cadenza::gestures::GestureEngine>(feature_rate);
	double worst = 0.0, sum_squares = 0.0, frozen_sum_squares = 0.0;
	size_t count = 0;
	for (size_t k = 0; k < offline.size(); ++k) {
		live_engine->step(live.frames[k]);
		offline_engine->step(offline[k]);
		frozen_engine->step(Frame{static_cast<int64_t>(k), offline[k].time, {}}); // a path that hears nothing
		for (size_t j = 0; j < cadenza::body::joint_count; ++j) {
			const auto difference = live_engine->offsets().rotation[j] - offline_engine->offsets().rotation[j];
			const auto from_rest = offline_engine->offsets().rotation[j] - frozen_engine->offsets().rotation[j];
			const double d =
					std::sqrt(difference.x * difference.x + difference.y * difference.y + difference.z * difference.z);
			worst = std::max(worst, d);
			sum_squares += d * d;
			frozen_sum_squares += from_rest.x * from_rest.x + from_rest.y * from_rest.y + from_rest.z * from_rest.z;
			++count;
		}
	}
	const double rms = std::sqrt(sum_squares / count), music_rms = std::sqrt(frozen_sum_squares / count);
	std::printf("live vs offline motion: worst joint difference %.3f deg, rms %.4f deg; the music's own motion rms "
				"%.3f deg\n",
			worst * 180.0 / std::numbers::pi, rms * 180.0 / std::numbers::pi, music_rms * 180.0 / std::numbers::pi);
	// Live notes arrive up to a display frame and a feature frame early (see the stamp test above):
	// that shift, not a different response, is the difference.
	CHECK(worst * 180.0 / std::numbers::pi < 2.0);
	CHECK(rms < 0.15 * music_rms);
}
