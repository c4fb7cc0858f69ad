#include "cli/input_analysis.h"

#include "cli/audio_file.h"
#include "cli/progress.h"
#include "cli/report.h"
#include "core/features/onset_realign.h"
#include "core/midi/smf_reader.h"
#include "core/midi/symbolic_analyzer.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace cadenza::cli {

namespace {

constexpr char midi_magic[] = "MThd";
constexpr size_t midi_magic_size = sizeof(midi_magic) - 1;

bool analyse_midi(const InputOptions &o, std::vector<features::Frame> *frames, FeatureMetadata *metadata,
		double *length_seconds) {
	midi::SmfResult smf = midi::read_smf_file(o.in);
	if (!smf.ok()) {
		fail("'" + o.in + "' is not a readable MIDI file: " + smf.error.describe());
		return false;
	}
	metadata->source_kind = "midi";
	midi::SymbolicConfig config;
	config.frame_rate = static_cast<int>(o.fps);
	config.beats_from_onsets = o.beats_from_onsets;
	*frames = midi::analyze_file(*smf.file, config);
	*length_seconds = smf.file->duration;
	metadata->provided = midi::SymbolicAnalyzer::provided_channels();
	return true;
}

// `frames` with their onset flags moved `delay_frames` earlier, onto the frames where they were heard.
std::vector<features::Frame> onsets_when_heard(const std::vector<features::Frame> &frames, int delay_frames) {
	features::OnsetRealigner realigner(delay_frames);
	std::vector<features::Frame> heard;
	heard.reserve(frames.size());
	auto keep = [&](const features::Frame &f) { heard.push_back(f); };
	for (const features::Frame &f : frames) {
		realigner.push(f, keep);
	}
	realigner.flush(keep);
	return heard;
}

bool analyse_audio(const InputOptions &o, OnsetFrames onsets, std::vector<features::Frame> *frames,
		FeatureMetadata *metadata, double *length_seconds) {
	ProgressBar bar(!o.quiet && isatty(STDERR_FILENO));
	AudioFileSummary summary;
	std::string error;
	const bool read = analyse_audio_file(
			o.in, o.fps, o.delta, [&](const features::Frame &f) { frames->push_back(f); },
			[&](double fraction) { bar.show(fraction); }, &summary, &error);
	bar.done();
	if (!read) {
		fail(error);
		return false;
	}
	if (onsets == OnsetFrames::WhenHeard) {
		*frames = onsets_when_heard(
				*frames, static_cast<int>(std::lround(summary.onset_delay_seconds * static_cast<double>(o.fps))));
	}
	if (summary.sanitized_samples > 0) {
		std::fprintf(stderr, "cadenza-cli: warning: %lld NaN or infinite samples in '%s' were read as silence\n",
				static_cast<long long>(summary.sanitized_samples), o.in.c_str());
	}
	metadata->source_kind = "audio";
	*length_seconds = static_cast<double>(summary.samples) / static_cast<double>(summary.sample_rate);
	metadata->sample_rate = summary.sample_rate;
	metadata->lookahead_frames = summary.lookahead_frames;
	metadata->window_seconds = summary.window_seconds;
	metadata->analysis_rate = summary.analysis_rate;
	metadata->hop_samples = summary.hop_samples;
	metadata->halvings = summary.halvings;
	metadata->filter_delay_seconds = summary.filter_delay_seconds;
	metadata->provided.set();
	return true;
}

} // namespace

bool is_midi_file(const std::string &path) {
	std::ifstream in(path, std::ios::binary);
	char magic[midi_magic_size] = {};
	return in.read(magic, midi_magic_size) && std::memcmp(magic, midi_magic, midi_magic_size) == 0;
}

bool analyse_input(const InputOptions &o, OnsetFrames onsets, std::vector<features::Frame> *frames,
		FeatureMetadata *metadata, double *length_seconds) {
	metadata->source = o.in;
	metadata->frame_rate = o.fps;
	metadata->delta = o.delta == features::DeltaMode::Centred ? "centred" : "causal";
	return is_midi_file(o.in) ? analyse_midi(o, frames, metadata, length_seconds)
							  : analyse_audio(o, onsets, frames, metadata, length_seconds);
}

} // namespace cadenza::cli
