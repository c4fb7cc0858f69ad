// The feature schema: every per-frame music feature Cadenza computes, in a fixed order, with its
// unit and normalisation hint. Models declare the schema version and channels they were trained on;
// a source (audio analysis, MIDI) declares which channels it fills.
//
// Version 1 holds the thesis's 35 features (16 MFCC, 16 MFCC deltas, pitch, beat, RMS) and more.
// New channels are appended with a new version; existing indices never change meaning.
// Version 2, same channels: audio from 40 kHz up is analysed at half its rate or less (20..40 kHz,
// audio_analyzer.h), so at 44.1 kHz and up the spectral centroid and flux, onset strength and the
// beat tracker see 0 to about 10 kHz instead of the whole band; at any rate below 40 kHz, and for
// the MFCC (0..8 kHz), RMS, pitch and hop and window lengths at every rate, nothing changed.
#pragma once

#include <array>
#include <bitset>
#include <cstdint>
#include <optional>
#include <string_view>

namespace cadenza::features {

inline constexpr int schema_version = 2;
inline constexpr int mfcc_count = 16;

enum class Channel : uint16_t {
	Mfcc0 = 0,						 // Mfcc0 + i, i < mfcc_count
	MfccDelta0 = Mfcc0 + mfcc_count, // MfccDelta0 + i
	Pitch = MfccDelta0 + mfcc_count, // semitones (MIDI note number); held at the last voiced value
	PitchConfidence,
	PitchChange, // semitones from the previous voiced note; 0 while unvoiced
	Voiced,		 // 1 when the pitch is trusted this frame
	Beat,		 // 1 on the first frame at or after a beat
	BeatPhase,	 // 0 at a beat, rising to 1 at the next
	Tempo,		 // beats per minute
	TempoConfidence,
	BeatAccent,		  // strength of the latest beat, 0..1
	Rms,			  // linear, of full-scale sine = 0.707
	Loudness,		  // dBFS of the RMS, floored at -100
	Envelope,		  // slow dynamics (RMS attack 50 ms, release 500 ms), linear
	OnsetStrength,	  // spectral novelty relative to its recent peak, 0..1
	Onset,			  // 1 on a frame with a detected onset
	SpectralCentroid, // Hz
	SpectralFlux,	  // >= 0
	NoteDensity,	  // onsets per second over the last 2 s
	Count,
};
inline constexpr int channel_count = static_cast<int>(Channel::Count);

constexpr Channel mfcc(int i) {
	return static_cast<Channel>(static_cast<int>(Channel::Mfcc0) + i);
}
constexpr Channel mfcc_delta(int i) {
	return static_cast<Channel>(static_cast<int>(Channel::MfccDelta0) + i);
}
constexpr int index(Channel c) {
	return static_cast<int>(c);
}

struct ChannelInfo {
	std::string_view name;
	std::string_view unit;
	// Range the values usually fall in, a hint for normalisation (models fit their own scaling).
	float typical_min, typical_max;
};

const ChannelInfo &info(Channel channel);
std::optional<Channel> find_channel(std::string_view name);

using ChannelSet = std::bitset<channel_count>;

// One analysis frame: the values of every channel at `time` seconds from the stream start.
struct Frame {
	int64_t index = 0;
	double time = 0.0;
	std::array<float, channel_count> values{};

	float operator[](Channel c) const { return values[static_cast<size_t>(c)]; }
	float &operator[](Channel c) { return values[static_cast<size_t>(c)]; }
};

} // namespace cadenza::features
