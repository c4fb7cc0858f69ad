// Live MIDI input: raw messages to events, the sounding-note state with the sustain pedal, the
// fixed-capacity queue, and the promise that nothing on the live path allocates.
#include "allocation_counter.h"
#include "core/gestures/gesture_engine.h"
#include "core/midi/note_state.h"
#include "core/midi/symbolic_analyzer.h"

#include <doctest/doctest.h>

#include <memory>

using namespace cadenza::midi;

namespace {

SymbolicConfig at_rate(int frame_rate) {
	SymbolicConfig config;
	config.frame_rate = frame_rate;
	return config;
}

} // namespace

TEST_CASE("raw channel messages become events; note-on velocity 0 is a note-off") {
	CHECK(Event::channel_message(1.5, 0x93, 60, 100) == Event::note_on(1.5, 3, 60, 100));
	const Event off = *Event::channel_message(2.0, 0x93, 60, 0);
	CHECK(off.type == EventType::NoteOff);
	CHECK(off.channel == 3);
	CHECK(Event::channel_message(0, 0x8F, 1, 64)->type == EventType::NoteOff);
	CHECK(Event::channel_message(0, 0xB0, 64, 127) == Event::control(0, 0, 64, 127));
	CHECK(Event::channel_message(0, 0xE0, 0, 64)->bend == 0);
	CHECK(Event::channel_message(0, 0xD1, 77)->value == 77);
	CHECK_FALSE(Event::channel_message(0, 0x7F, 1, 1));	  // a data byte
	CHECK_FALSE(Event::channel_message(0, 0xF8, 1, 1));	  // a system message
	CHECK_FALSE(Event::channel_message(0, 0x90, 128, 1)); // data out of range
	CHECK_FALSE(Event::channel_message(0, 0x90, 60, -1));
	CHECK(data_bytes(0xC0) == 1);
	CHECK(data_bytes(0xD5) == 1);
	CHECK(data_bytes(0x90) == 2);
}

TEST_CASE("note state: keys, velocities, onset times") {
	NoteState state;
	CHECK_FALSE(state.any_sounding());
	CHECK(state.melody_note() == -1);
	state.apply(Event::note_on(0.25, 0, 60, 90));
	state.apply(Event::note_on(0.5, 1, 72, 30));
	CHECK(state.key_down(0, 60));
	CHECK(state.velocity(0, 60) == 90);
	CHECK(state.onset_time(1, 72) == 0.5);
	CHECK(state.sounding_count() == 2);
	CHECK(state.melody_note() == 72);
	CHECK(state.melody_note(0x0001) == 60); // channel 0 only
	state.apply(Event::note_off(1.0, 1, 72));
	CHECK(state.melody_note() == 60);
	state.apply(Event::note_off(1.0, 0, 61)); // a key never pressed
	CHECK(state.sounding_count() == 1);
	int visited = 0;
	state.for_each_sounding([&](int channel, int note, int velocity, double onset) {
		CHECK(channel == 0);
		CHECK(note == 60);
		CHECK(velocity == 90);
		CHECK(onset == 0.25);
		++visited;
	});
	CHECK(visited == 1);
}

TEST_CASE("sustain pedal: released keys sound until the pedal lifts; the melody follows the keys") {
	NoteState state;
	state.apply(Event::control(0, 0, sustain_controller, 127));
	CHECK(state.pedal_down(0));
	CHECK_FALSE(state.pedal_down(1));
	state.apply(Event::note_on(0, 0, 76, 80));
	state.apply(Event::note_off(1, 0, 76));
	CHECK_FALSE(state.key_down(0, 76));
	CHECK(state.sounding(0, 76));
	CHECK(state.melody_note() == 76); // only the pedal holds it
	state.apply(Event::note_on(1, 0, 67, 80));
	CHECK(state.melody_note() == 67); // a held key beats a higher sustained note
	state.apply(Event::note_off(2, 0, 67));
	CHECK(state.melody_note() == 76);
	state.apply(Event::note_on(2, 0, 76, 50)); // re-struck while sustained: held again
	state.apply(Event::control(3, 0, sustain_controller, 10));
	CHECK(state.sounding(0, 76));
	CHECK_FALSE(state.sounding(0, 67));
	state.apply(Event::note_off(4, 0, 76));
	CHECK_FALSE(state.any_sounding());
}

TEST_CASE("all notes off, all sound off and reset controllers") {
	NoteState state;
	state.apply(Event::note_on(0, 2, 60, 80));
	state.apply(Event::note_on(0, 2, 64, 80));
	state.apply(Event::control(0, 2, all_notes_off_controller, 0));
	CHECK_FALSE(state.any_sounding());

	state.apply(Event::control(0, 2, sustain_controller, 100));
	state.apply(Event::note_on(0, 2, 60, 80));
	state.apply(Event::control(0, 2, all_notes_off_controller, 0));
	CHECK(state.sounding(2, 60)); // the pedal still holds it
	state.apply(Event::control(0, 2, reset_controllers_controller, 0));
	CHECK_FALSE(state.pedal_down(2));
	CHECK_FALSE(state.any_sounding());

	state.apply(Event::control(0, 2, sustain_controller, 100));
	state.apply(Event::note_on(0, 2, 60, 80));
	state.apply(Event::note_off(0, 2, 60));
	state.apply(Event::note_on(0, 2, 62, 80));
	state.apply(Event::control(0, 2, all_sound_off_controller, 0));
	CHECK_FALSE(state.any_sounding());
}

TEST_CASE("event queue: first in first out, fixed capacity, overflow dropped and counted") {
	EventQueue<4> queue;
	CHECK(queue.empty());
	CHECK(queue.front() == nullptr);
	for (int round = 0; round < 3; ++round) { // wraps around the ring
		for (int i = 0; i < 6; ++i) {
			CHECK(queue.push(Event::note_on(i, 0, i, 1)) == (i < 4));
		}
		CHECK(queue.size() == 4);
		for (int i = 0; i < 4; ++i) {
			REQUIRE(queue.front());
			CHECK(queue.front()->number == i);
			queue.pop();
		}
		CHECK(queue.empty());
		queue.pop(); // popping an empty queue is harmless
		queue.push(Event::note_on(9, 0, 9, 1));
		queue.pop();
	}
	CHECK(queue.dropped() == 6);
	CHECK(EventQueue<>::capacity() == 1024);
}

TEST_CASE("the analyzer queues live events until the frame that passes their time") {
	SymbolicAnalyzer analyzer(at_rate(100));
	analyzer.push(Event::note_on(0.013, 0, 64, 100));
	analyzer.push(Event::note_on(0.0305, 0, 67, 100));
	CHECK(analyzer.next_frame()[cadenza::features::Channel::Voiced] == 0.0f); // frame 0, t = 0
	CHECK(analyzer.next_frame()[cadenza::features::Channel::Voiced] == 0.0f); // t = 0.01
	const auto frame2 = analyzer.next_frame();								  // t = 0.02 sees the note at 0.013
	CHECK(frame2[cadenza::features::Channel::Pitch] == 64.0f);
	CHECK(frame2[cadenza::features::Channel::Onset] == 1.0f);
	CHECK(analyzer.next_frame()[cadenza::features::Channel::Pitch] == 64.0f); // t = 0.03 < 0.0305
	CHECK(analyzer.next_frame()[cadenza::features::Channel::Pitch] == 67.0f);
	CHECK(analyzer.notes().key_down(0, 67));
}

TEST_CASE("a full live queue drops events and says how many") {
	auto analyzer = std::make_unique<SymbolicAnalyzer>();
	for (size_t i = 0; i < EventQueue<>::capacity() + 10; ++i) {
		analyzer->push(Event::note_on(0.001, 0, 60, 100));
	}
	CHECK(analyzer->dropped_events() == 10);
	analyzer->next_frame();
	analyzer->next_frame();
	CHECK(analyzer->push(Event::note_on(0.02, 0, 60, 100)));
}

TEST_CASE("nothing on the live path allocates: push, apply and next_frame, with or without a tempo map; nor the "
		  "gestures' step, relative dynamics included") {
	for (bool with_tempo_map : {false, true}) {
		CAPTURE(with_tempo_map);
		auto analyzer = std::make_unique<SymbolicAnalyzer>(at_rate(60));
		// The gesture engine the frames drive: its MusicState keeps the level references
		// (loudness_reference.h) that relative dynamics, the default, updates on every frame.
		auto engine = std::make_unique<cadenza::gestures::GestureEngine>(60.0, cadenza::gestures::GestureProfile{});
		REQUIRE(engine->profile().dynamics.relative == 1.0f);
		if (with_tempo_map) {
			analyzer->use_tempo_map(TempoMap(480, {{0, 500000}, {960, 400000}}, {{0, 3, 4}}));
		}
		const long before = cadenza::test::allocations();
		double time = 0.0;
		for (int frame = 0; frame < 3000; ++frame) {
			for (int i = 0; i < 5; ++i) {
				const int note = 40 + (frame * 7 + i * 5) % 60;
				time += 0.0033;
				analyzer->push(Event::note_on(time, i % 16, note, 1 + (frame + i) % 127));
				analyzer->push(Event::control(time, 0, sustain_controller, (frame / 10) % 2 ? 127 : 0));
				analyzer->push(Event::note_off(time + 0.001, i % 16, note));
			}
			analyzer->apply(Event::note_on(time, 3, 50, 90));
			engine->step(analyzer->next_frame());
		}
		CHECK(cadenza::test::allocations() == before);
	}
}
