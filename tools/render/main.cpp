// cadenza-render: a Standard MIDI File played with FluidSynth and the FluidR3 GM soundfont into a
// 16-bit WAV. A tool of the build machine (the demo's music, tools/render_demo.py's MIDI input),
// not part of what ships.
//
//   cadenza-render IN.mid --out OUT.wav [--rate N] [--quiet]
#include "cli/atomic_file.h"
#include "core/midi/smf_reader.h"
#include "render/midi_render.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace {

using namespace cadenza;

int usage(const char *problem) {
	std::fprintf(
			stderr, "cadenza-render: %s\nusage: cadenza-render IN.mid --out OUT.wav [--rate N] [--quiet]\n", problem);
	return 2;
}

// A 16-bit PCM WAV of interleaved samples, written beside `path` and renamed over it: a failed
// write leaves no half-written file.
bool write_wav(const std::string &path, const std::vector<int16_t> &samples, int sample_rate, int channels,
		std::string *error) {
	constexpr uint32_t bytes_per_sample = 2;
	const uint64_t data_bytes = samples.size() * bytes_per_sample;
	if (data_bytes > UINT32_MAX - 36) {
		*error = "'" + path + "': too long for a WAV file (4 GB)";
		return false;
	}
	std::string bytes;
	auto u16 = [&](uint32_t v) {
		bytes += static_cast<char>(v & 0xff);
		bytes += static_cast<char>((v >> 8) & 0xff);
	};
	auto u32 = [&](uint32_t v) {
		u16(v & 0xffff);
		u16(v >> 16);
	};
	const auto rate = static_cast<uint32_t>(sample_rate), count = static_cast<uint32_t>(channels);
	bytes += "RIFF";
	u32(static_cast<uint32_t>(36 + data_bytes));
	bytes += "WAVEfmt ";
	u32(16);
	u16(1); // PCM
	u16(count);
	u32(rate);
	u32(rate * count * bytes_per_sample);
	u16(count * bytes_per_sample);
	u16(16);
	bytes += "data";
	u32(static_cast<uint32_t>(data_bytes));
	bytes.reserve(bytes.size() + data_bytes);
	for (const int16_t sample : samples) {
		u16(static_cast<uint16_t>(sample)); // little-endian, as WAV is
	}
	return cli::write_atomically(path, error,
			[&](std::ofstream &out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

bool ends_with(const std::string &s, const std::string &suffix) {
	return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

} // namespace

int main(int argc, char **argv) {
	std::string in, out;
	midi::RenderOptions options = midi::playback_options();
	long rate = options.sample_rate;
	bool quiet = false;
	for (int i = 1; i < argc; ++i) {
		const std::string arg = argv[i];
		if (arg == "--out") {
			if (i + 1 >= argc) {
				return usage("--out needs a path");
			}
			out = argv[++i];
		} else if (arg == "--rate") {
			char *end = nullptr;
			rate = i + 1 < argc ? std::strtol(argv[++i], &end, 10) : 0;
			if (!end || *end != '\0' || rate < 8000 || rate > 96000) {
				return usage("--rate needs a whole number from 8000 to 96000");
			}
		} else if (arg == "--quiet") {
			quiet = true;
		} else if (!arg.empty() && arg[0] == '-') {
			return usage(("unknown option " + arg).c_str());
		} else if (in.empty()) {
			in = arg;
		} else {
			return usage("it takes one input");
		}
	}
	if (in.empty() || out.empty()) {
		return usage("it needs IN.mid and --out OUT.wav");
	}
	if (!ends_with(out, ".wav")) {
		return usage("it writes WAV: --out must end in .wav");
	}
	const midi::SmfResult smf = midi::read_smf_file(in);
	if (!smf.ok()) {
		std::fprintf(stderr, "cadenza-render: '%s' is not a readable MIDI file: %s\n", in.c_str(),
				smf.error.describe().c_str());
		return 1;
	}
	options.sample_rate = static_cast<int>(rate);
	const midi::RenderResult audio = midi::render_midi(*smf.file, options);
	if (!audio.ok()) {
		std::fprintf(stderr, "cadenza-render: cannot render '%s': %s\n", in.c_str(), audio.error.c_str());
		return 1;
	}
	int64_t clipped = 0;
	const std::vector<int16_t> pcm = midi::to_pcm16(audio.samples, &clipped);
	std::string error;
	if (!write_wav(out, pcm, audio.sample_rate, audio.channels, &error)) {
		std::fprintf(stderr, "cadenza-render: %s\n", error.c_str());
		return 1;
	}
	if (clipped > 0) {
		std::fprintf(stderr, "cadenza-render: warning: %lld samples of '%s' were clipped to full scale\n",
				static_cast<long long>(clipped), out.c_str());
	}
	if (!quiet) {
		std::fprintf(stderr, "cadenza-render: %.2f s of %s (%d Hz, %s, 16-bit) -> %s\n",
				static_cast<double>(audio.frames()) / audio.sample_rate, in.c_str(), audio.sample_rate,
				audio.channels == 1 ? "mono" : "stereo", out.c_str());
	}
	return 0;
}
