// Plain PCM WAV files read straight from disk, downmixed to mono: the samples aubio's source (through
// libav) gave for them, bit for bit, at a fraction of its cost. Integer PCM of 8, 16, 24 and 32 bits
// and IEEE float of 32 and 64 bits, WAVE_FORMAT_EXTENSIBLE included; anything else is left to
// ffmpeg (cadenza-cli's cli/audio_file.h).
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace cadenza::features {

// The sample frames a WAV file's header promises, whatever its encoding; -1 when it is no WAV or
// its length is unknown. Decoders read a cut-off WAV without complaint, so this is how a truncated
// one is told from a short one.
int64_t wav_declared_frames(const std::string &path);

class WavSource {
public:
	// Null when `path` is not a WAV file this reads (missing, compressed, no data size, ...).
	static std::unique_ptr<WavSource> open(const std::string &path);
	~WavSource();
	WavSource(const WavSource &) = delete;
	WavSource &operator=(const WavSource &) = delete;

	int64_t sample_rate() const { return sample_rate_; }
	int64_t declared_frames() const { return declared_frames_; } // what the header promises
	// Up to `count` sample frames into `mono`, each the mean of its channels as aubio's source makes
	// it; fewer at the end of the file (or where a cut-off file ends).
	int64_t read(float *mono, int64_t count);

private:
	enum class Encoding { UnsignedInt, SignedInt, Float };
	WavSource() = default;

	std::FILE *file_ = nullptr;
	int64_t sample_rate_ = 0, declared_frames_ = 0, left_ = 0; // left_: frames not yet read
	int64_t block_frames_ = 0;								   // read from the file at a time
	int channels_ = 0, bytes_ = 0;							   // per sample
	Encoding encoding_ = Encoding::SignedInt;
	std::vector<unsigned char> raw_;
	std::vector<float> interleaved_;
};

} // namespace cadenza::features
