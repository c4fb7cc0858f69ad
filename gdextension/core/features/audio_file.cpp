#include "core/features/audio_file.h"

#include "core/features/aubio_log.h"
#include "core/features/wav_source.h"

#include <aubio/aubio.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <memory>

namespace cadenza::features {

namespace {

uint32_t little_endian(const unsigned char *p, int bytes) {
	uint32_t value = 0;
	for (int i = bytes - 1; i >= 0; --i) {
		value = value << 8 | p[i];
	}
	return value;
}

// The sample frames a WAV file's header promises, or -1 when it is no WAV. Decoders read a cut-off
// WAV without complaint, so this is how a truncated one is told from a short one.
int64_t wav_declared_frames(const std::string &path) {
	std::ifstream in(path, std::ios::binary);
	unsigned char head[12];
	if (!in.read(reinterpret_cast<char *>(head), 12) || std::memcmp(head, "RIFF", 4) != 0 ||
			std::memcmp(head + 8, "WAVE", 4) != 0) {
		return -1;
	}
	uint32_t block_align = 0;
	unsigned char chunk[8];
	while (in.read(reinterpret_cast<char *>(chunk), 8)) {
		const uint32_t size = little_endian(chunk + 4, 4);
		if (std::memcmp(chunk, "fmt ", 4) == 0 && size >= 16) {
			unsigned char fmt[16];
			in.read(reinterpret_cast<char *>(fmt), 16);
			block_align = little_endian(fmt + 12, 2);
			in.seekg(size - 16 + (size & 1), std::ios::cur);
		} else if (std::memcmp(chunk, "data", 4) == 0) {
			return block_align > 0 && size != 0xffffffffu ? size / block_align : -1;
		} else {
			in.seekg(size + (size & 1), std::ios::cur);
		}
	}
	return -1;
}

} // namespace

bool analyse_audio_file(const std::string &path, int64_t frame_rate, DeltaMode delta,
		const std::function<void(const Frame &)> &on_frame, const std::function<void(double)> &progress,
		AudioFileSummary *summary, std::string *error) {
	route_aubio_log();
	take_aubio_errors();
	constexpr uint_t block = 4096;
	// Plain PCM WAV is read directly (the same samples as aubio's source, faster); the rest by aubio.
	const std::unique_ptr<WavSource> wav = WavSource::open(path);
	const std::unique_ptr<aubio_source_t, void (*)(aubio_source_t *)> source(
			wav ? nullptr : new_aubio_source(path.c_str(), 0, block), &del_aubio_source);
	if (!wav && !source) {
		const std::string why = take_aubio_errors();
		*error = "cannot read audio from '" + path + "'" + (why.empty() ? "" : ": " + why);
		return false;
	}
	const int64_t sample_rate = wav ? wav->sample_rate() : aubio_source_get_samplerate(source.get());
	const int64_t duration = wav ? wav->declared_frames() : aubio_source_get_duration(source.get());
	std::string why;
	auto analyzer = AudioAnalyzer::create({sample_rate, frame_rate, delta}, &why);
	if (!analyzer) {
		*error = "'" + path + "': " + why;
		return false;
	}
	AudioFileSummary result;
	result.sample_rate = sample_rate;
	auto count = [&](const Frame &frame) {
		++result.frames;
		on_frame(frame);
	};
	// Both sources downmix to mono; they decode on the analyser's reading thread, straight into the
	// analyser's block.
	static_assert(block == AudioAnalyzer::offline_block);
	bool ended = false;
	auto read = [&](float *mono, int64_t) -> int64_t {
		if (ended) {
			return 0;
		}
		uint_t read = 0;
		if (wav) {
			read = static_cast<uint_t>(wav->read(mono, block));
		} else {
			fvec_t into{block, mono};
			aubio_source_do(source.get(), &into, &read);
		}
		ended = read < block;
		result.samples += read;
		if (duration > 0) {
			progress(std::min(1.0, static_cast<double>(result.samples) / static_cast<double>(duration)));
		}
		return read;
	};
	analyzer->analyse_offline(1, read, count);
	result.sanitized_samples = analyzer->sanitized_samples();
	result.window_seconds = analyzer->window_seconds();
	result.analysis_rate = analyzer->analysis_rate();
	result.filter_delay_seconds = analyzer->decimation_delay_seconds();
	if (summary) {
		*summary = result;
	}
	// A file shorter than its header says was cut off: its features would be silently short.
	const int64_t declared = wav ? wav->declared_frames() : wav_declared_frames(path);
	if (declared > result.samples) {
		*error = "'" + path + "' is cut off: its header promises " + std::to_string(declared) + " samples, only " +
				 std::to_string(result.samples) + " are there";
		return false;
	}
	if (result.samples == 0) {
		const std::string reason = take_aubio_errors();
		*error = "'" + path + "' holds no audio" + (reason.empty() ? "" : ": " + reason);
		return false;
	}
	return true;
}

} // namespace cadenza::features
