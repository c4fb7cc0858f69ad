// cadenza-cli: the command line of Cadenza's core, what the training pipeline calls.
//
//   cadenza-cli features IN --out OUT [--fps N] [--delta causal|centred] [--format npy|csv]
//                        [--render] [--beats-from-onsets] [--quiet]
//
// Writes the feature frames of the audio or MIDI file IN to OUT (.npy with OUT.schema.json beside
// it, or CSV), computed by the same feature engine the Godot node runs.
#include "cli/feature_writer.h"
#include "core/features/audio_file.h"
#include "core/midi/midi_render.h"
#include "core/midi/smf_reader.h"
#include "core/midi/symbolic_analyzer.h"

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace {

using namespace cadenza;

constexpr const char *usage_text =
		"usage: cadenza-cli features IN --out OUT [--fps N] [--delta causal|centred] [--format npy|csv]\n"
		"                            [--render] [--beats-from-onsets] [--quiet]\n"
		"  IN      an audio file (WAV, FLAC, OGG, MP3, ...) or a Standard MIDI File\n"
		"  --out   where to write: OUT.npy (with OUT.schema.json) or OUT.csv\n"
		"  --fps   feature frames per second (default 100)\n"
		"  --delta MFCC deltas: causal (default, no look-ahead) or centred (the thesis's, 2 frames ahead)\n"
		"  --format npy or csv (default: from OUT's extension, else npy)\n"
		"  --render MIDI only: play it with FluidSynth (FluidR3 GM) and analyse that audio, so models\n"
		"          trained on audio see the features they know; without it, features come from the notes\n"
		"  --beats-from-onsets  MIDI only: beats from the notes' timing, not the file's tempo map (for\n"
		"          performances recorded without a click, whose map says nothing about the music)\n";

int usage(const char *problem) {
	std::fprintf(stderr, "cadenza-cli: %s\n%s", problem, usage_text);
	return 2;
}

bool ends_with(const std::string &s, const char *suffix) {
	const size_t n = std::strlen(suffix);
	return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

bool is_midi_file(const std::string &path) {
	std::ifstream in(path, std::ios::binary);
	char magic[4] = {};
	return in.read(magic, 4) && std::memcmp(magic, "MThd", 4) == 0;
}

// The frames of a MIDI file: from its notes, or from FluidSynth's rendering of it.
bool analyse_midi(const std::string &path, int64_t fps, features::DeltaMode delta, bool render, bool beats_from_onsets,
		std::vector<features::Frame> *frames, cli::FeatureMetadata *metadata, std::string *error) {
	midi::SmfResult smf = midi::read_smf_file(path);
	if (!smf.ok()) {
		*error = "'" + path + "' is not a readable MIDI file: " + smf.error.describe();
		return false;
	}
	metadata->source_kind = render ? "midi-rendered" : "midi";
	if (!render) {
		midi::SymbolicConfig config;
		config.frame_rate = static_cast<int>(fps);
		config.beats_from_onsets = beats_from_onsets;
		*frames = midi::analyze_file(*smf.file, config);
		metadata->provided = midi::SymbolicAnalyzer::provided_channels();
		return true;
	}
	const midi::RenderResult audio = midi::render_midi(*smf.file);
	if (!audio.ok()) {
		*error = "cannot render '" + path + "': " + audio.error;
		return false;
	}
	auto analyzer = features::AudioAnalyzer::create({audio.sample_rate, fps, delta}, error);
	if (!analyzer) {
		return false;
	}
	auto keep = [&](const features::Frame &f) { frames->push_back(f); };
	analyzer->push(audio.samples.data(), static_cast<int64_t>(audio.frames()), audio.channels, keep);
	analyzer->flush(keep);
	metadata->sample_rate = audio.sample_rate;
	metadata->lookahead_frames = analyzer->lookahead_frames();
	metadata->window_seconds = analyzer->window_seconds();
	metadata->analysis_rate = analyzer->analysis_rate();
	metadata->filter_delay_seconds = analyzer->decimation_delay_seconds();
	metadata->provided = analyzer->provided_channels();
	return true;
}

class ProgressBar {
public:
	explicit ProgressBar(bool enabled) : enabled_(enabled) {}
	void show(double fraction) {
		const int percent = static_cast<int>(fraction * 100.0);
		if (!enabled_ || percent == shown_) {
			return;
		}
		shown_ = percent;
		const int filled = percent * 30 / 100;
		std::fprintf(stderr, "\r[%.*s%*s] %3d%%", filled, "##############################", 30 - filled, "", percent);
		std::fflush(stderr);
	}
	void done() {
		if (enabled_ && shown_ >= 0) {
			std::fputc('\n', stderr);
		}
	}

private:
	bool enabled_;
	int shown_ = -1;
};

int features_command(int argc, char **argv) {
	std::string in, out, format;
	long fps = 100;
	features::DeltaMode delta = features::DeltaMode::Causal;
	bool quiet = false, render = false, beats_from_onsets = false;
	for (int i = 0; i < argc; ++i) {
		const std::string arg = argv[i];
		auto value = [&]() -> const char * { return i + 1 < argc ? argv[++i] : nullptr; };
		if (arg == "--out") {
			const char *v = value();
			if (!v) {
				return usage("--out needs a path");
			}
			out = v;
		} else if (arg == "--fps") {
			const char *v = value();
			char *end = nullptr;
			fps = v ? std::strtol(v, &end, 10) : 0;
			if (!v || *end != '\0' || fps < 1 || fps > 1000) {
				return usage("--fps needs a whole number from 1 to 1000");
			}
		} else if (arg == "--delta") {
			const char *v = value();
			if (v && std::strcmp(v, "causal") == 0) {
				delta = features::DeltaMode::Causal;
			} else if (v && std::strcmp(v, "centred") == 0) {
				delta = features::DeltaMode::Centred;
			} else {
				return usage("--delta is causal or centred");
			}
		} else if (arg == "--format") {
			const char *v = value();
			if (!v || (std::strcmp(v, "npy") != 0 && std::strcmp(v, "csv") != 0)) {
				return usage("--format is npy or csv");
			}
			format = v;
		} else if (arg == "--quiet") {
			quiet = true;
		} else if (arg == "--render") {
			render = true;
		} else if (arg == "--beats-from-onsets") {
			beats_from_onsets = true;
		} else if (!arg.empty() && arg[0] == '-') {
			return usage(("unknown option " + arg).c_str());
		} else if (in.empty()) {
			in = arg;
		} else {
			return usage("more than one input");
		}
	}
	if (in.empty() || out.empty()) {
		return usage("features needs IN and --out OUT");
	}
	if (format.empty()) {
		format = ends_with(out, ".csv") ? "csv" : "npy";
	}

	std::vector<features::Frame> frames;
	cli::FeatureMetadata metadata;
	metadata.source = in;
	metadata.frame_rate = fps;
	metadata.delta = delta == features::DeltaMode::Centred ? "centred" : "causal";
	std::string error;
	if (is_midi_file(in)) {
		if (!analyse_midi(in, fps, delta, render, beats_from_onsets, &frames, &metadata, &error)) {
			std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
			return 1;
		}
	} else {
		if (render || beats_from_onsets) {
			return usage(render ? "--render is for MIDI input" : "--beats-from-onsets is for MIDI input");
		}
		ProgressBar bar(!quiet && isatty(STDERR_FILENO));
		features::AudioFileSummary summary;
		const bool read = features::analyse_audio_file(
				in, fps, delta, [&](const features::Frame &f) { frames.push_back(f); },
				[&](double fraction) { bar.show(fraction); }, &summary, &error);
		bar.done();
		if (!read) {
			std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
			return 1;
		}
		if (summary.sanitized_samples > 0) {
			std::fprintf(stderr, "cadenza-cli: warning: %lld NaN or infinite samples in '%s' were read as silence\n",
					static_cast<long long>(summary.sanitized_samples), in.c_str());
		}
		metadata.source_kind = "audio";
		metadata.sample_rate = summary.sample_rate;
		metadata.lookahead_frames = delta == features::DeltaMode::Centred ? 2 : 0;
		metadata.window_seconds = summary.window_seconds;
		metadata.analysis_rate = summary.analysis_rate;
		metadata.filter_delay_seconds = summary.filter_delay_seconds;
		metadata.provided.set();
	}

	bool written = false;
	if (format == "csv") {
		written = cli::write_csv(out, frames, &error);
	} else {
		// The schema first: features never stand without the description of their columns.
		const std::string schema = cli::schema_path_for(out);
		written = cli::write_schema(schema, metadata, static_cast<int64_t>(frames.size()), &error);
		if (written && !cli::write_npy(out, frames, &error)) {
			std::remove(schema.c_str());
			written = false;
		}
	}
	if (!written) {
		std::fprintf(stderr, "cadenza-cli: %s\n", error.c_str());
		return 1;
	}
	if (!quiet) {
		std::fprintf(stderr, "cadenza-cli: %lld frames (%.2f s, %s) of %s -> %s\n",
				static_cast<long long>(frames.size()), static_cast<double>(frames.size()) / static_cast<double>(fps),
				metadata.source_kind.c_str(), in.c_str(), out.c_str());
	}
	return 0;
}

} // namespace

int main(int argc, char **argv) {
	if (argc >= 2 && std::strcmp(argv[1], "features") == 0) {
		return features_command(argc - 2, argv + 2);
	}
	if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
		std::fputs(usage_text, stdout);
		return 0;
	}
	return usage(argc < 2 ? "no command" : "unknown command");
}
