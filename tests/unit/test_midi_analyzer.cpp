// The symbolic analyzer: MIDI to frames on the shared frame clock, at 30, 60 and 100 frames/s.
#include "core/midi/smf_reader.h"
#include "core/midi/symbolic_analyzer.h"

#include "test_midi_smf_builder.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <set>
#include <vector>

using namespace cadenza::midi;
using cadenza::features::Channel;
using cadenza::features::Frame;

namespace {

constexpr int frame_rates[] = {30, 60, 100};

SymbolicConfig at_rate(int frame_rate) {
	SymbolicConfig config;
	config.frame_rate = frame_rate;
	return config;
}

struct Note {
	int on_ms, off_ms, note, velocity;
};

// A melody with a leap, a legato step (off and on at one instant), a chord and a rest.
const std::vector<Note> melody = {
		{250, 700, 60, 100},
		{700, 1150, 64, 80},
		{1150, 1600, 67, 90},
		{1150, 1600, 72, 70},
		{2050, 2400, 62, 127},
		{2400, 2900, 59, 40},
};

std::vector<Event> events_of(const std::vector<Note> &notes) {
	std::vector<Event> events;
	for (const Note &n : notes) {
		events.push_back(Event::note_on(n.on_ms / 1000.0, 0, n.note, n.velocity));
		events.push_back(Event::note_off(n.off_ms / 1000.0, 0, n.note));
	}
	std::stable_sort(events.begin(), events.end(), [](const Event &a, const Event &b) {
		// at one instant, note-offs first, as a sequencer sends a legato step
		return a.time < b.time || (a.time == b.time && a.type == EventType::NoteOff && b.type != EventType::NoteOff);
	});
	return events;
}

// Frame k (time k / fps) sees what happened strictly before it, in exact integer arithmetic.
bool before_frame(int ms, int64_t k, int fps) {
	return int64_t(ms) * fps < k * 1000;
}

void check_finite(const std::vector<Frame> &frames) {
	for (const Frame &frame : frames) {
		for (float value : frame.values) {
			REQUIRE(std::isfinite(value));
		}
	}
}

std::vector<int64_t> frames_with(const std::vector<Frame> &frames, Channel channel) {
	std::vector<int64_t> found;
	for (const Frame &frame : frames) {
		if (frame[channel] == 1.0f) {
			found.push_back(frame.index);
		}
	}
	return found;
}

// A steady pulse of note-ons (with their note-offs) from `start`, `period` apart.
std::vector<Event> pulse(double period, int count, double start = 0.5, double jitter = 0.0) {
	std::vector<Event> events;
	uint32_t random = 12345;
	for (int i = 0; i < count; ++i) {
		random = random * 1664525u + 1013904223u;
		const double offset = jitter * ((random >> 8) / double(1 << 24) * 2.0 - 1.0);
		const double time = start + i * period + offset;
		events.push_back(Event::note_on(time, 0, 60 + i % 5, 100));
		events.push_back(Event::note_off(time + 0.1, 0, 60 + i % 5));
	}
	std::stable_sort(events.begin(), events.end(), [](const Event &a, const Event &b) { return a.time < b.time; });
	return events;
}

} // namespace

TEST_CASE("the analyzer provides the symbolic channels and not the spectral ones") {
	const auto provided = SymbolicAnalyzer::provided_channels();
	for (Channel channel : {Channel::Pitch, Channel::PitchConfidence, Channel::PitchChange, Channel::Voiced,
				 Channel::Beat, Channel::BeatPhase, Channel::Tempo, Channel::TempoConfidence, Channel::BeatAccent,
				 Channel::Rms, Channel::Loudness, Channel::Envelope, Channel::OnsetStrength, Channel::Onset,
				 Channel::NoteDensity}) {
		CHECK(provided.test(size_t(cadenza::features::index(channel))));
	}
	for (int i = 0; i < cadenza::features::mfcc_count; ++i) {
		CHECK_FALSE(provided.test(size_t(cadenza::features::index(cadenza::features::mfcc(i)))));
		CHECK_FALSE(provided.test(size_t(cadenza::features::index(cadenza::features::mfcc_delta(i)))));
	}
	CHECK_FALSE(provided.test(size_t(cadenza::features::index(Channel::SpectralCentroid))));
	CHECK_FALSE(provided.test(size_t(cadenza::features::index(Channel::SpectralFlux))));
	CHECK(provided.count() == 15);
}

TEST_CASE("pitch follows the highest sounding note, onsets land on the right frames, at 30, 60 and 100 fps") {
	const std::vector<Event> events = events_of(melody);
	for (int fps : frame_rates) {
		CAPTURE(fps);
		const std::vector<Frame> frames = analyze_events(events, fps * 7 / 2, at_rate(fps));
		REQUIRE(frames.size() == size_t(fps * 7 / 2));
		check_finite(frames);
		int last_voiced = -1, held_pitch = 0;
		for (const Frame &frame : frames) {
			const int64_t k = frame.index;
			CAPTURE(k);
			CHECK(frame.time == double(k) / fps);
			int expected = -1;
			bool onset = false;
			float strength = 0.0f;
			for (const Note &n : melody) {
				if (before_frame(n.on_ms, k, fps) && !before_frame(n.off_ms, k, fps)) {
					expected = std::max(expected, n.note);
				}
				// The onset shows on the first frame after it.
				if (before_frame(n.on_ms, k, fps) && !before_frame(n.on_ms, k - 1, fps)) {
					onset = true;
					strength = std::max(strength, n.velocity / 127.0f);
				}
			}
			CHECK(frame[Channel::Onset] == (onset ? 1.0f : 0.0f));
			CHECK(frame[Channel::OnsetStrength] == doctest::Approx(strength));
			if (expected >= 0) {
				CHECK(frame[Channel::Pitch] == float(expected));
				CHECK(frame[Channel::Voiced] == 1.0f);
				CHECK(frame[Channel::PitchConfidence] == 1.0f);
				CHECK(frame[Channel::PitchChange] == float(last_voiced >= 0 ? expected - last_voiced : 0));
				last_voiced = held_pitch = expected;
			} else {
				CHECK(frame[Channel::Pitch] == float(held_pitch)); // held through the rest
				CHECK(frame[Channel::Voiced] == 0.0f);
				CHECK(frame[Channel::PitchConfidence] == 0.0f);
				CHECK(frame[Channel::PitchChange] == 0.0f);
			}
		}
	}
}

TEST_CASE("dynamics: velocity to level by the (v/127)^2 curve, decaying, summed as power; slow envelope") {
	const std::vector<Event> events = events_of(melody);
	const int fps = 100;
	const std::vector<Frame> frames = analyze_events(events, 350, at_rate(fps));
	auto level = [](int velocity, double since) {
		return std::pow(velocity / 127.0, 2) * std::pow(10.0, -6.0 * since / 20.0);
	};
	// Frame 206 (2.06 s): the velocity-127 note from 2.05 s alone.
	CHECK(frames[206][Channel::Rms] == doctest::Approx(0.70710678 * level(127, 0.01)).epsilon(1e-5));
	CHECK(frames[206][Channel::Loudness] == doctest::Approx(20.0 * std::log10(frames[206][Channel::Rms])));
	// Frame 150 (1.5 s): the chord's two notes add as powers.
	const double chord = std::hypot(level(90, 0.35), level(70, 0.35));
	CHECK(frames[150][Channel::Rms] == doctest::Approx(0.70710678 * chord).epsilon(1e-5));
	// Frame 40 (0.4 s): velocity 100, 0.15 s old.
	CHECK(frames[40][Channel::Rms] == doctest::Approx(0.70710678 * level(100, 0.15)).epsilon(1e-5));
	// The rest: silence, while the envelope releases slowly.
	CHECK(frames[180][Channel::Rms] == 0.0f);
	CHECK(frames[180][Channel::Loudness] == -100.0f);
	CHECK(frames[180][Channel::Envelope] > 0.0f);
	CHECK(frames[180][Channel::Envelope] < frames[160][Channel::Envelope]);
	// The envelope attacks: below the level on the onset frame, close to it 200 ms later.
	CHECK(frames[206][Channel::Envelope] < 0.5f * frames[206][Channel::Rms]);
	CHECK(frames[226][Channel::Envelope] > 0.9f * frames[226][Channel::Rms]);
	CHECK(frames[0][Channel::Loudness] == -100.0f);

	SymbolicConfig organ = at_rate(fps);
	organ.note_decay_db_per_second = 0.0;
	const std::vector<Frame> sustained = analyze_events(events, 350, organ);
	CHECK(sustained[60][Channel::Rms] == doctest::Approx(0.70710678 * level(100, 0.0)));
}

TEST_CASE("note density: onsets per second over the last 2 s, a chord counted once") {
	std::vector<Event> events;
	for (int i = 0; i < 40; ++i) { // a 3-note chord, spread over 20 ms, every 0.25 s
		for (int j = 0; j < 3; ++j) {
			events.push_back(Event::note_on(i * 0.25 + j * 0.01, 0, 60 + 4 * j, 80));
		}
	}
	const std::vector<Frame> frames = analyze_events(events, 1300, at_rate(100));
	CHECK(frames[1][Channel::NoteDensity] == doctest::Approx(0.5)); // one onset seen
	CHECK(frames[301][Channel::NoteDensity] == doctest::Approx(4.0));
	CHECK(frames[500][Channel::NoteDensity] == doctest::Approx(4.0));
	CHECK(frames[1100][Channel::NoteDensity] == doctest::Approx(2.0)); // at 11 s: 9.0 .. 9.75 s
	CHECK(frames[1200][Channel::NoteDensity] == 0.0f);
}

TEST_CASE("beats from a tempo map land on the frame nearest each beat, with its tempo and phase") {
	// 120 BPM for four beats, then 587300 us a quarter (102.16 BPM), in 4/4.
	const TempoMap map(480, {{0, 500000}, {4 * 480, 587300}}, {{0, 4, 4}});
	for (int fps : frame_rates) {
		CAPTURE(fps);
		const int64_t count = 12 * fps;
		const std::vector<Frame> frames = analyze_events({}, count, at_rate(fps), &map);
		check_finite(frames);
		std::vector<int64_t> expected;
		for (int beat = 0; std::llround(map.seconds_at_beat(beat) * fps) < count; ++beat) {
			expected.push_back(std::llround(map.seconds_at_beat(beat) * fps));
		}
		CHECK(expected.size() > 20);
		CHECK(frames_with(frames, Channel::Beat) == expected);
		for (const Frame &frame : frames) {
			CHECK(frame[Channel::TempoConfidence] == 1.0f);
			CHECK(frame[Channel::Tempo] == doctest::Approx(frame.time < 2.0 ? 120.0 : 60e6 / 587300));
			CHECK(frame[Channel::BeatPhase] >= 0.0f);
			CHECK(frame[Channel::BeatPhase] < 1.0f);
		}
		// The phase rises linearly through a beat: 1.0 s to 1.5 s, and one after the tempo change.
		for (const Frame &frame : frames) {
			if (frame.time > 1.05 && frame.time < 1.45) {
				CHECK(frame[Channel::BeatPhase] == doctest::Approx((frame.time - 1.0) / 0.5));
			}
			const double beat5 = map.seconds_at_beat(5), beat6 = map.seconds_at_beat(6);
			if (frame.time > beat5 + 0.05 && frame.time < beat6 - 0.05) {
				CHECK(frame[Channel::BeatPhase] == doctest::Approx((frame.time - beat5) / (beat6 - beat5)));
			}
		}
	}
}

TEST_CASE("beat accent: the loudest note within 50 ms of the latest beat, held until the next") {
	const TempoMap map; // beats every 0.5 s
	const std::vector<Event> events = {
			Event::note_on(0.49, 0, 60, 40),
			Event::note_on(0.51, 0, 64, 100), // around beat 1
			Event::note_on(1.2, 0, 60, 127),  // between beats: no accent
			Event::note_on(1.5, 0, 62, 64),	  // on beat 3
	};
	const std::vector<Frame> frames = analyze_events(events, 120, at_rate(60), &map);
	CHECK(frames[29][Channel::BeatAccent] == 0.0f);
	CHECK(frames[30][Channel::Beat] == 1.0f);
	CHECK(frames[30][Channel::BeatAccent] == doctest::Approx(40 / 127.0));	// the note at 0.49 s so far
	CHECK(frames[31][Channel::BeatAccent] == doctest::Approx(100 / 127.0)); // 0.51 s raised it
	CHECK(frames[59][Channel::BeatAccent] == doctest::Approx(100 / 127.0));
	CHECK(frames[60][Channel::BeatAccent] == 0.0f); // beat 2 at 1.0 s falls on no note
	CHECK(frames[89][Channel::BeatAccent] == 0.0f);
	CHECK(frames[90][Channel::BeatAccent] == 0.0f); // beat 3's note is at exactly 1.5 s: seen next frame
	CHECK(frames[91][Channel::BeatAccent] == doctest::Approx(64 / 127.0));
}

TEST_CASE("live tempo from inter-onset intervals: within 2 BPM on a steady pulse at 90 and 140 BPM") {
	for (double bpm : {90.0, 140.0}) {
		for (int fps : frame_rates) {
			CAPTURE(bpm);
			CAPTURE(fps);
			const double period = 60.0 / bpm;
			const std::vector<Event> events = pulse(period, int(12.0 / period));
			const auto analyzer = std::make_unique<SymbolicAnalyzer>(at_rate(fps));
			std::vector<Frame> frames;
			for (const Event &event : events) {
				analyzer->push(event);
			}
			for (int k = 0; k < 13 * fps; ++k) {
				frames.push_back(analyzer->next_frame());
			}
			check_finite(frames);
			CHECK(frames[0][Channel::Tempo] == 0.0f);
			CHECK(frames[0][Channel::TempoConfidence] == 0.0f);
			int beats = 0;
			for (const Frame &frame : frames) {
				if (frame.time < 5.0 || frame.time > 12.0) {
					continue;
				}
				CAPTURE(frame.time);
				CHECK(std::fabs(frame[Channel::Tempo] - bpm) <= 2.0);
				CHECK(frame[Channel::TempoConfidence] > 0.9f);
				if (frame[Channel::Beat] == 1.0f) {
					++beats;
					// On the frame nearest a played beat.
					const double nearest = 0.5 + std::round((frame.time - 0.5) / period) * period;
					CHECK(std::fabs(frame.time - nearest) <= 0.5 / fps + 1e-9);
					CHECK(frame[Channel::BeatPhase] < 0.1f);
					// The beat's note is seen by the next frame at the latest.
					CHECK(frames[size_t(frame.index + 1)][Channel::BeatAccent] == doctest::Approx(100 / 127.0));
				}
			}
			CHECK(std::abs(beats - int(7.0 / period)) <= 1);
		}
	}
}

TEST_CASE("live tempo holds up under human timing jitter, and picks the beat over its eighths") {
	const auto tempo_at_end = [](const std::vector<Event> &events) {
		return analyze_events(events, 1300, at_rate(100)).back();
	};
	const Frame jittered = tempo_at_end(pulse(0.5, 24, 0.5, 0.02)); // +-20 ms at 120 BPM
	CHECK(std::fabs(jittered[Channel::Tempo] - 120.0) <= 2.0);
	CHECK(jittered[Channel::TempoConfidence] > 0.5f);
	const Frame eighths = tempo_at_end(pulse(0.3, 40)); // eighths at 100 BPM
	CHECK(std::fabs(eighths[Channel::Tempo] - 100.0) <= 2.0);
}

TEST_CASE("live beats follow a player who rushes or drags: phase correction re-locks within a few beats") {
	for (double shift : {-0.1, 0.1}) {
		CAPTURE(shift);
		// 120 BPM; from the 12th onset on every note comes `shift` seconds early or late.
		std::vector<double> onsets;
		std::vector<Event> events;
		for (int i = 0; i < 30; ++i) {
			onsets.push_back(0.5 + 0.5 * i + (i >= 12 ? shift : 0.0));
			events.push_back(Event::note_on(onsets.back(), 0, 60, 100));
		}
		const std::vector<Frame> frames = analyze_events(events, 1600, at_rate(100));
		int late_beats = 0;
		for (const Frame &frame : frames) {
			if (frame[Channel::Beat] == 1.0f && frame.time > onsets[18] - 0.1 && frame.time < onsets[29]) {
				CAPTURE(frame.time);
				double nearest = 1e9;
				for (double onset : onsets) {
					nearest = std::min(nearest, std::fabs(frame.time - onset));
				}
				CHECK(nearest <= 0.005 + 0.003); // the nearest frame, give or take the remaining error
				++late_beats;
			}
		}
		CHECK(late_beats >= 10);
	}
}

TEST_CASE("live beats stop a few beats after the playing does, and start again with it") {
	std::vector<Event> events = pulse(0.5, 12); // 0.5 .. 6.0 s
	for (const Event &event : pulse(0.5, 12, 12.0)) {
		events.push_back(event);
	}
	const std::vector<Frame> frames = analyze_events(events, 1800, at_rate(100));
	int beats_in_silence = 0, beats_after = 0;
	for (const Frame &frame : frames) {
		beats_in_silence += frame.time > 8.2 && frame.time < 12.0 && frame[Channel::Beat] == 1.0f;
		beats_after += frame.time > 13.0 && frame[Channel::Beat] == 1.0f;
	}
	CHECK(beats_in_silence == 0);
	CHECK(frames[1000][Channel::TempoConfidence] == 0.0f);
	CHECK(frames[1000][Channel::Tempo] == doctest::Approx(120.0)); // kept
	CHECK(beats_after >= 8);
}

TEST_CASE("same events and frame rate, same frames: offline and live paths agree bit for bit") {
	std::vector<Event> events = events_of(melody);
	for (const Event &event : pulse(0.45, 20, 3.0)) {
		events.push_back(event);
	}
	std::stable_sort(events.begin(), events.end(), [](const Event &a, const Event &b) { return a.time < b.time; });
	for (int fps : frame_rates) {
		CAPTURE(fps);
		const auto first = analyze_events(events, 13 * fps, at_rate(fps));
		const auto second = analyze_events(events, 13 * fps, at_rate(fps));
		const auto live = std::make_unique<SymbolicAnalyzer>(at_rate(fps));
		size_t next = 0;
		for (const Frame &expected : first) {
			// Events arrive a little ahead of the frame that uses them, as from an input callback.
			while (next < events.size() && events[next].time < expected.time + 0.5 / fps) {
				live->push(events[next++]);
			}
			const Frame frame = live->next_frame();
			CHECK(frame.index == expected.index);
			CHECK(std::memcmp(frame.values.data(), expected.values.data(), sizeof frame.values) == 0);
		}
		REQUIRE(first.size() == second.size());
		for (size_t i = 0; i < first.size(); ++i) {
			CHECK(first[i].time == second[i].time);
			CHECK(std::memcmp(first[i].values.data(), second[i].values.data(), sizeof first[i].values) == 0);
		}
	}
}

TEST_CASE("frame times never drift: frame k is at exactly k / fps, an hour in") {
	for (int fps : frame_rates) {
		CAPTURE(fps);
		SymbolicAnalyzer analyzer(at_rate(fps));
		Frame frame;
		for (int64_t k = 0; k <= 3600 * fps; ++k) {
			frame = analyzer.next_frame();
		}
		CHECK(frame.index == 3600 * fps);
		CHECK(frame.time == 3600.0);
	}
}

TEST_CASE("a file analysed whole: its tempo map's beats, its notes' onsets") {
	using namespace midi_test;
	// 96 ticks a quarter; 3/4 at 100 BPM (600000 us); a note on every beat for 6 beats.
	Bytes notes;
	for (int i = 0; i < 6; ++i) {
		notes = cat(
				{notes, event(i == 0 ? 0 : 86, {0x90, uint8_t(60 + i), 100}), event(10, {0x80, uint8_t(60 + i), 0})});
	}
	const Bytes file =
			cat({header(0, 1, 96), track(cat({tempo(0, 600000), time_signature(0, 3, 2), notes, end_of_track()}))});
	const SmfResult parsed = parse_smf(file);
	REQUIRE(parsed.ok());
	const std::vector<Frame> frames = analyze_file(*parsed.file, at_rate(100), 1.0);
	CHECK(parsed.file->duration == doctest::Approx(3.0 + 10 * 0.6 / 96));
	CHECK(frames.size() == size_t(std::floor((parsed.file->duration + 1.0) * 100)) + 1);
	std::vector<int64_t> beats = frames_with(frames, Channel::Beat);
	REQUIRE(beats.size() >= 6);
	for (int i = 0; i < 6; ++i) {
		CHECK(beats[size_t(i)] == 60 * i);
	}
	const std::vector<int64_t> onsets = frames_with(frames, Channel::Onset);
	REQUIRE(onsets.size() == 6);
	for (int i = 0; i < 6; ++i) {
		CHECK(onsets[size_t(i)] == 60 * i + 1); // a note at exactly 0.6 i s shows on the next frame
	}
	CHECK(frames[30][Channel::Tempo] == doctest::Approx(100.0));
	CHECK(frames[200][Channel::Pitch] == 63.0f);
}

TEST_CASE("hostile events: not-finite and backward times, out-of-range numbers, are absorbed") {
	SymbolicAnalyzer analyzer(at_rate(30));
	Event wild = Event::note_on(NAN, 0, 60, 100);
	analyzer.push(wild);
	wild.time = INFINITY;
	analyzer.push(wild);
	wild.time = -1e300;
	analyzer.apply(wild);
	Event odd;
	odd.channel = 200;
	odd.number = 250;
	odd.value = 255;
	analyzer.apply(odd);
	analyzer.apply(Event::note_on(5.0, 0, 61, 100));
	analyzer.apply(Event::note_on(1.0, 0, 62, 100)); // backwards: taken as 5.0
	std::vector<Frame> frames;
	for (int i = 0; i < 300; ++i) {
		frames.push_back(analyzer.next_frame());
	}
	check_finite(frames);
	CHECK(frames.back()[Channel::Pitch] == 122.0f); // 250 & 127: note 122 on channel 200 & 15 = 8
	CHECK(analyzer.notes().onset_time(0, 62) == 5.0);
}

TEST_CASE("beats_from_onsets: a file's beats from its playing rather than its tempo map") {
	const TempoMap map; // 120 BPM, while the music pulses at 90
	const std::vector<Event> events = pulse(60.0 / 90.0, 15);
	SymbolicConfig config = at_rate(100);
	config.beats_from_onsets = true;
	const Frame from_onsets = analyze_events(events, 900, config, &map).back();
	CHECK(std::fabs(from_onsets[Channel::Tempo] - 90.0) <= 2.0);
	const Frame from_map = analyze_events(events, 900, at_rate(100), &map).back();
	CHECK(from_map[Channel::Tempo] == doctest::Approx(120.0));
}

TEST_CASE("offline: an event whose time is not a number does not hold back the ones after it") {
	const std::vector<Event> events = {
			Event::note_on(0.1, 0, 60, 100), Event::note_on(NAN, 0, 62, 100), Event::note_on(0.3, 0, 64, 100)};
	const std::vector<Frame> frames = analyze_events(events, 40, at_rate(100));
	CHECK(frames[39][Channel::Pitch] == 64.0f);
	CHECK(frames[25][Channel::Pitch] == 62.0f); // taken at the time of the event before it
}
