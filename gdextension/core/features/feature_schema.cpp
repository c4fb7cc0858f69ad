#include "core/features/feature_schema.h"

#include <string>

namespace cadenza::features {

namespace {

constexpr std::string_view mfcc_names[mfcc_count] = {"mfcc_0", "mfcc_1", "mfcc_2", "mfcc_3", "mfcc_4", "mfcc_5",
		"mfcc_6", "mfcc_7", "mfcc_8", "mfcc_9", "mfcc_10", "mfcc_11", "mfcc_12", "mfcc_13", "mfcc_14", "mfcc_15"};
constexpr std::string_view delta_names[mfcc_count] = {"mfcc_delta_0", "mfcc_delta_1", "mfcc_delta_2", "mfcc_delta_3",
		"mfcc_delta_4", "mfcc_delta_5", "mfcc_delta_6", "mfcc_delta_7", "mfcc_delta_8", "mfcc_delta_9", "mfcc_delta_10",
		"mfcc_delta_11", "mfcc_delta_12", "mfcc_delta_13", "mfcc_delta_14", "mfcc_delta_15"};

std::array<ChannelInfo, channel_count> make_table() {
	std::array<ChannelInfo, channel_count> table{};
	for (int i = 0; i < mfcc_count; ++i) {
		// Log-mel cepstra: coefficient 0 carries the level, the rest the spectral shape.
		table[index(mfcc(i))] = {
				mfcc_names[i], "log-mel cepstrum", i == 0 ? -1000.0f : -100.0f, i == 0 ? 100.0f : 100.0f};
		table[index(mfcc_delta(i))] = {delta_names[i], "per frame", -20.0f, 20.0f};
	}
	table[index(Channel::Pitch)] = {"pitch", "semitones (MIDI note)", 21.0f, 108.0f};
	table[index(Channel::PitchConfidence)] = {"pitch_confidence", "0..1", 0.0f, 1.0f};
	table[index(Channel::PitchChange)] = {"pitch_change", "semitones", -12.0f, 12.0f};
	table[index(Channel::Voiced)] = {"voiced", "flag", 0.0f, 1.0f};
	table[index(Channel::Beat)] = {"beat", "flag", 0.0f, 1.0f};
	table[index(Channel::BeatPhase)] = {"beat_phase", "0..1 of a beat", 0.0f, 1.0f};
	table[index(Channel::Tempo)] = {"tempo", "BPM", 40.0f, 220.0f};
	table[index(Channel::TempoConfidence)] = {"tempo_confidence", "0..1", 0.0f, 1.0f};
	table[index(Channel::BeatAccent)] = {"beat_accent", "0..1", 0.0f, 1.0f};
	table[index(Channel::Rms)] = {"rms", "linear, full scale 1", 0.0f, 0.5f};
	table[index(Channel::Loudness)] = {"loudness", "dBFS", -100.0f, 0.0f};
	table[index(Channel::Envelope)] = {"envelope", "linear, full scale 1", 0.0f, 0.5f};
	table[index(Channel::OnsetStrength)] = {"onset_strength", "novelty", 0.0f, 1.0f};
	table[index(Channel::Onset)] = {"onset", "flag", 0.0f, 1.0f};
	table[index(Channel::SpectralCentroid)] = {"spectral_centroid", "Hz", 0.0f, 8000.0f};
	table[index(Channel::SpectralFlux)] = {"spectral_flux", "novelty", 0.0f, 1.0f};
	table[index(Channel::NoteDensity)] = {"note_density", "onsets per second", 0.0f, 16.0f};
	return table;
}

const std::array<ChannelInfo, channel_count> table = make_table();

} // namespace

const ChannelInfo &info(Channel channel) {
	return table[static_cast<size_t>(channel)];
}

std::optional<Channel> find_channel(std::string_view name) {
	for (int i = 0; i < channel_count; ++i) {
		if (table[static_cast<size_t>(i)].name == name) {
			return static_cast<Channel>(i);
		}
	}
	return std::nullopt;
}

} // namespace cadenza::features
