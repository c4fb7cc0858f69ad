// MIDI to audio with FluidSynth and a General MIDI soundfont (Debian's FluidR3 GM), offline, so a
// MIDI-driven character can use models trained on audio features.
//
// Reverb and chorus are off by default: the output is the dry instrument, the same on every run.
// Events take effect at FluidSynth's 64-sample block boundaries (1.3 ms at 48 kHz).
#pragma once

#include "core/midi/midi_event.h"

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace cadenza::midi {

struct MidiFile;

inline constexpr const char *default_soundfont = "/usr/share/sounds/sf2/FluidR3_GM.sf2";

struct RenderOptions {
	int sample_rate = 48000; // within FluidSynth's range (8 to 96 kHz in 2.x)
	int channels = 1;		 // 1: mono (the mean of left and right); 2: interleaved stereo
	std::string soundfont = default_soundfont;
	double tail_seconds = 2.0;	 // rendered after the end, for releases to ring out
	double gain = 0.2;			 // FluidSynth's synth.gain
	bool effects = false;		 // FluidSynth's reverb and chorus
	double max_seconds = 3600.0; // longer renders are refused rather than allocated
	// If above 0, the output is scaled so that its loudest sample has this magnitude: FluidSynth's
	// level depends on the soundfont, the velocities and how many notes sound at once.
	double normalize_peak = 0.0;
	std::function<void(double)> progress; // if set, called with the fraction rendered so far
};

struct RenderResult {
	std::vector<float> samples; // frames * channels, interleaved
	int sample_rate = 0;
	int channels = 0;
	std::string error; // empty on success

	bool ok() const { return error.empty(); }
	size_t frames() const { return channels ? samples.size() / static_cast<size_t>(channels) : 0; }
};

// How the build renders MIDI for listening (build/tools/cadenza-render): 44.1 kHz,
// Godot's default mix rate, so it plays without resampling; mono, since the character listens to
// one signal (5.3 MB a minute as 16-bit PCM); the peak at -3 dBFS, loud enough to play as it is,
// with headroom for the mix.
RenderOptions playback_options();

// 16-bit PCM of float samples in -1..1: clipped outside it (NaN and infinities read as silence),
// each one counted in *clipped when it is given. The same samples always give the same values.
std::vector<int16_t> to_pcm16(std::span<const float> samples, int64_t *clipped = nullptr);

// Renders `duration` seconds plus the tail; events in time order (earlier times are taken as the
// previous event's).
RenderResult render_midi(std::span<const Event> events, double duration, const RenderOptions &options = {});
RenderResult render_midi(const MidiFile &file, const RenderOptions &options = {});

} // namespace cadenza::midi
