#include "core/features/wav_source.h"

#include <algorithm>
#include <cstring>

namespace cadenza::features {

namespace {

// Read from the file at a time: as many frames as fit, one at least. In bytes, so a header claiming
// 65535 channels cannot make the buffers take a gigabyte.
constexpr int64_t block_bytes = 1 << 16;

uint32_t little_endian(const unsigned char *p, int bytes) {
	uint32_t value = 0;
	for (int i = bytes - 1; i >= 0; --i) {
		value = value << 8 | p[i];
	}
	return value;
}

constexpr uint16_t format_pcm = 1, format_float = 3, format_extensible = 0xfffe;

// What a WAV file's header says, up to its data chunk.
struct WavHeader {
	uint32_t format = 0; // the format tag (the sub-format's for WAVE_FORMAT_EXTENSIBLE; 0 for one
						 // whose valid bits do not fill the container)
	int channels = 0;
	int64_t sample_rate = 0, block_align = 0;
	int bits = 0;
	uint32_t data_size = 0;
};

// Reads a RIFF WAVE header, leaving `f` at the start of the data; false when `f` is no WAV with a
// format chunk before its data.
bool read_header(std::FILE *f, WavHeader *h) {
	unsigned char head[12];
	if (std::fread(head, 1, 12, f) != 12 || std::memcmp(head, "RIFF", 4) != 0 ||
			std::memcmp(head + 8, "WAVE", 4) != 0) {
		return false;
	}
	unsigned char chunk[8];
	while (std::fread(chunk, 1, 8, f) == 8) {
		const uint32_t size = little_endian(chunk + 4, 4);
		if (std::memcmp(chunk, "fmt ", 4) == 0 && size >= 16 && h->block_align == 0) {
			unsigned char fmt[40] = {};
			const uint32_t kept = std::min<uint32_t>(size, sizeof fmt);
			if (std::fread(fmt, 1, kept, f) != kept || std::fseek(f, size - kept + (size & 1), SEEK_CUR) != 0) {
				return false;
			}
			h->format = little_endian(fmt, 2);
			h->channels = static_cast<int>(little_endian(fmt + 2, 2));
			h->sample_rate = little_endian(fmt + 4, 4);
			h->block_align = little_endian(fmt + 12, 2);
			h->bits = static_cast<int>(little_endian(fmt + 14, 2));
			if (h->format == format_extensible) {
				// The sub-format's first two bytes are the format tag; valid bits must fill the container.
				const bool filled = size >= 40 && static_cast<int>(little_endian(fmt + 18, 2)) == h->bits;
				h->format = filled ? little_endian(fmt + 24, 2) : 0;
			}
		} else if (std::memcmp(chunk, "data", 4) == 0) {
			h->data_size = size;
			return h->block_align > 0;
		} else if (std::fseek(f, size + (size & 1), SEEK_CUR) != 0) {
			return false;
		}
	}
	return false;
}

// A data size of 0 or ~0 marks a stream written without knowing its length.
bool known_length(const WavHeader &h) {
	return h.data_size != 0 && h.data_size != 0xffffffffu;
}

} // namespace

int64_t wav_declared_frames(const std::string &path) {
	std::FILE *f = std::fopen(path.c_str(), "rb");
	if (!f) {
		return -1;
	}
	WavHeader h;
	const bool read = read_header(f, &h);
	std::fclose(f);
	return read && h.data_size != 0xffffffffu ? h.data_size / h.block_align : -1;
}

std::unique_ptr<WavSource> WavSource::open(const std::string &path) {
	std::unique_ptr<WavSource> source(new WavSource());
	source->file_ = std::fopen(path.c_str(), "rb");
	WavHeader h;
	// Anything this does not read is left to ffmpeg, streams of unknown length included.
	if (!source->file_ || !read_header(source->file_, &h) || !known_length(h)) {
		return nullptr;
	}
	const bool integer = h.format == format_pcm && h.bits % 8 == 0 && h.bits >= 8 && h.bits <= 32;
	const bool floating = h.format == format_float && (h.bits == 32 || h.bits == 64);
	source->channels_ = h.channels;
	source->sample_rate_ = h.sample_rate;
	source->bytes_ = h.bits / 8;
	if (!(integer || floating) || source->channels_ < 1 || source->sample_rate_ < 1 ||
			h.block_align != int64_t{source->channels_} * source->bytes_) {
		return nullptr;
	}
	source->encoding_ = floating ? Encoding::Float : (h.bits == 8 ? Encoding::UnsignedInt : Encoding::SignedInt);
	source->declared_frames_ = source->left_ = h.data_size / h.block_align;
	source->block_frames_ = std::max<int64_t>(1, block_bytes / h.block_align);
	source->raw_.resize(static_cast<size_t>(source->block_frames_ * h.block_align));
	source->interleaved_.resize(static_cast<size_t>(source->block_frames_ * source->channels_));
	return source;
}

WavSource::~WavSource() {
	if (file_) {
		std::fclose(file_);
	}
}

int64_t WavSource::read(float *mono, int64_t count) {
	int64_t done = 0;
	while (done < count && left_ > 0) {
		const int64_t want = std::min({count - done, left_, block_frames_});
		const size_t frame_bytes = static_cast<size_t>(channels_ * bytes_);
		const auto got = static_cast<int64_t>(std::fread(raw_.data(), frame_bytes, static_cast<size_t>(want), file_));
		if (got == 0) {
			left_ = 0; // cut off
			break;
		}
		left_ -= got;
		// libav's PCM decoders and swresample's conversions to float: integers scaled by 2^-(bits-1) (24
		// bits widened to 32 first), 8 bits unsigned about 128, doubles rounded to float.
		const int64_t values = got * channels_;
		const unsigned char *p = raw_.data();
		float *x = interleaved_.data();
		switch (encoding_) {
			case Encoding::UnsignedInt:
				for (int64_t i = 0; i < values; ++i) {
					x[i] = static_cast<float>(static_cast<int>(p[i]) - 0x80) * (1.0f / (1 << 7));
				}
				break;
			case Encoding::SignedInt:
				if (bytes_ == 2) { // the common case, without the general loop's byte gathering
					for (int64_t i = 0; i < values; ++i) {
						int16_t v;
						std::memcpy(&v, p + 2 * i, 2);
						x[i] = static_cast<float>(v) * (1.0f / (1 << 15));
					}
					break;
				}
				for (int64_t i = 0; i < values; ++i, p += bytes_) {
					const uint32_t raw = little_endian(p, bytes_) << (32 - 8 * bytes_);
					x[i] = static_cast<float>(static_cast<int32_t>(raw)) * (1.0f / static_cast<float>(1u << 31));
				}
				break;
			case Encoding::Float:
				for (int64_t i = 0; i < values; ++i, p += bytes_) {
					if (bytes_ == 4) {
						std::memcpy(&x[i], p, 4);
					} else {
						double d;
						std::memcpy(&d, p, 8);
						x[i] = static_cast<float>(d);
					}
				}
				break;
		}
		// aubio's downmix: the channels summed in float from 0, times 1/channels in double (for mono
		// just 0 + x, which the compiler vectorises).
		if (channels_ == 1) {
			for (int64_t i = 0; i < got; ++i) {
				mono[done + i] = 0.0f + x[i];
			}
		} else {
			const double scale = 1.0 / channels_;
			for (int64_t i = 0; i < got; ++i) {
				float sum = 0.0f;
				for (int c = 0; c < channels_; ++c) {
					sum += x[i * channels_ + c];
				}
				mono[done + i] = static_cast<float>(sum * scale);
			}
		}
		done += got;
	}
	return done;
}

} // namespace cadenza::features
