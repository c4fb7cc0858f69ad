// libFuzzer target: the Standard MIDI File reader on arbitrary bytes, then the symbolic analyzer and
// the live note state on whatever it accepts; bytes it refuses are also played as a live stream. Any crash, sanitizer
// report, hang or broken invariant (events out of order or out of range, a frame value not finite) is a finding.
//
//   scons fuzz=yes && build/fuzz/fuzz_smf -max_total_time=180 NEW_CORPUS tests/fuzz/corpus/smf
//
// (New inputs go to the first folder: give a scratch one so the seed corpus stays small.)
#include "core/midi/smf_reader.h"
#include "core/midi/symbolic_analyzer.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>

using namespace cadenza::midi;

namespace {

void require(bool condition) {
	if (!condition) {
		std::abort();
	}
}

// The bytes as a live stream, 4 to a message: status, two data bytes, and a time step in
// quarter milliseconds (byte 255: a time that is not finite, 254: a step backwards). Everything the
// analyzer can be handed from an input callback, in any order.
void live_stream(const uint8_t *data, size_t size) {
	SymbolicConfig config;
	config.frame_rate = 30;
	auto analyzer = std::make_unique<SymbolicAnalyzer>(config);
	double time = 0.0;
	for (size_t i = 0; i + 4 <= size; i += 4) {
		const uint8_t step = data[i + 3];
		time += step == 254 ? -1.0 : step / 4000.0;
		const double stamp = step == 255 ? NAN : time;
		if (auto event = Event::channel_message(stamp, data[i] | 0x80, data[i + 1] & 0x7F, data[i + 2] & 0x7F)) {
			analyzer->push(*event);
		}
		while (analyzer->next_frame_time() < time) {
			const cadenza::features::Frame frame = analyzer->next_frame();
			for (float value : frame.values) {
				require(std::isfinite(value));
			}
		}
	}
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
	const SmfResult result = parse_smf({data, size});
	if (!result.ok()) {
		require(!result.error.message.empty());
		require(result.error.offset <= size);
		live_stream(data, size);
		return 0;
	}
	const MidiFile &file = *result.file;
	require(file.format == 0 || file.format == 1);
	require(std::isfinite(file.duration) && file.duration >= 0.0 && file.duration <= max_smf_seconds);
	double previous = 0.0;
	for (const Event &event : file.events) {
		require(std::isfinite(event.time) && event.time >= previous && event.time <= file.duration);
		require(event.channel < 16 && event.number < 128 && event.value < 128);
		require(event.bend >= -8192 && event.bend <= 8191);
		require(event.type != EventType::NoteOn || event.value > 0);
		previous = event.time;
	}

	// The analyzer over the first seconds (bounded, so a long file is not a slow input), with the
	// file's tempo map and, as for live playing, with onset-based beats.
	static const int frame_rates[] = {30, 100};
	for (int rate : frame_rates) {
		SymbolicConfig config;
		config.frame_rate = rate;
		const int64_t frames = std::min<int64_t>(static_cast<int64_t>(file.duration * rate) + 2, 20 * rate);
		for (const TempoMap *map : {&file.tempo_map, static_cast<const TempoMap *>(nullptr)}) {
			for (const cadenza::features::Frame &frame : analyze_events(file.events, frames, config, map)) {
				for (float value : frame.values) {
					require(std::isfinite(value));
				}
				require(frame[cadenza::features::Channel::BeatPhase] >= 0.0f);
				require(frame[cadenza::features::Channel::BeatPhase] < 1.0f);
			}
		}
	}
	// Beats of the tempo map across the whole file stay ordered.
	double previous_beat = -1e300;
	for (double t = 0.0; t <= std::min(file.duration, 600.0); t += 0.5) {
		const double beat = file.tempo_map.beats_at_seconds(t);
		require(std::isfinite(beat) && beat >= previous_beat - 1e-9);
		previous_beat = beat;
	}
	// The live path: every event through a queue-fed analyzer.
	auto live = std::make_unique<SymbolicAnalyzer>();
	for (const Event &event : file.events) {
		if (!live->push(event)) {
			live->next_frame();
		}
	}
	for (int i = 0; i < 10; ++i) {
		live->next_frame();
	}
	return 0;
}
