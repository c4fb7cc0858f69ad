#include "core/features/wav_source.h"

#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

using namespace cadenza::features;

namespace {

void put(std::string &out, uint32_t value, int bytes) {
	for (int i = 0; i < bytes; ++i) {
		out.push_back(static_cast<char>(value >> (8 * i) & 0xff));
	}
}

// A WAV file of random sample bytes (full scale, both extremes, odd values), with a LIST chunk of
// odd size before the data; float formats get values around -2..2.
std::string wav_bytes(uint16_t format, int bits, int channels, int64_t frames, bool extensible, uint32_t seed) {
	std::mt19937 rng(seed);
	std::string data;
	std::uniform_real_distribution<double> value(-2.0, 2.0);
	for (int64_t i = 0; i < frames * channels; ++i) {
		if (format == 3 && bits == 32) {
			const auto x = static_cast<float>(value(rng));
			uint32_t raw;
			std::memcpy(&raw, &x, 4);
			put(data, raw, 4);
		} else if (format == 3) {
			const double x = value(rng);
			uint64_t raw;
			std::memcpy(&raw, &x, 8);
			put(data, static_cast<uint32_t>(raw), 4);
			put(data, static_cast<uint32_t>(raw >> 32), 4);
		} else {
			const uint32_t edges[] = {0u, ~0u, 1u << (bits - 1), (1u << (bits - 1)) - 1};
			put(data, i < 4 ? edges[i] : static_cast<uint32_t>(rng()), bits / 8);
		}
	}
	std::string fmt;
	put(fmt, extensible ? 0xfffe : format, 2);
	put(fmt, static_cast<uint32_t>(channels), 2);
	put(fmt, 44100, 4);
	put(fmt, static_cast<uint32_t>(44100 * channels * bits / 8), 4);
	put(fmt, static_cast<uint32_t>(channels * bits / 8), 2);
	put(fmt, static_cast<uint32_t>(bits), 2);
	if (extensible) {
		put(fmt, 22, 2);
		put(fmt, static_cast<uint32_t>(bits), 2); // valid bits
		put(fmt, 0, 4);							  // channel mask
		put(fmt, format, 2);
		fmt += std::string("\x00\x00\x00\x00\x10\x00\x80\x00\x00\xaa\x00\x38\x9b\x71", 14);
	}
	std::string body = "WAVEfmt ";
	put(body, static_cast<uint32_t>(fmt.size()), 4);
	body += fmt + "LIST";
	put(body, 3, 4);
	body += std::string("abc\0", 4) + "data";
	put(body, static_cast<uint32_t>(data.size()), 4);
	body += data;
	std::string file = "RIFF";
	put(file, static_cast<uint32_t>(body.size()), 4);
	return file + body;
}

// The mono samples of a wav_bytes() file, one sample at a time, by the rules wav_source.h keeps:
// libav's PCM decoders' (integers scaled by 2^-(bits-1), 8 bits unsigned about 128, doubles
// rounded to float) and aubio's downmix (the channels summed in float from 0, times 1/channels in
// double), which is what aubio's source read for such files.
std::vector<float> reference_mono(const std::string &file, uint16_t format, int bits, int channels, int64_t frames) {
	const size_t bytes = static_cast<size_t>(bits / 8);
	const auto *data = reinterpret_cast<const unsigned char *>(file.data()) + file.size() -
					   static_cast<size_t>(frames * channels) * bytes; // the data chunk comes last
	std::vector<float> out;
	for (int64_t f = 0; f < frames; ++f) {
		float sum = 0.0f;
		for (int c = 0; c < channels; ++c) {
			const unsigned char *p = data + static_cast<size_t>(f * channels + c) * bytes;
			float x = 0.0f;
			if (format == 3 && bits == 32) {
				std::memcpy(&x, p, 4);
			} else if (format == 3) {
				double wide;
				std::memcpy(&wide, p, 8);
				x = static_cast<float>(wide);
			} else if (bits == 8) {
				x = static_cast<float>(p[0] - 128) / 128.0f;
			} else {
				uint32_t raw = 0;
				for (size_t i = 0; i < bytes; ++i) {
					raw |= uint32_t{p[i]} << (8 * i);
				}
				x = static_cast<float>(static_cast<int32_t>(raw << (32 - bits))) / 2147483648.0f;
			}
			sum += x;
		}
		out.push_back(static_cast<float>(sum * (1.0 / channels)));
	}
	return out;
}

std::vector<float> read_directly(const std::string &path, int64_t chunk) {
	auto source = WavSource::open(path);
	REQUIRE(source);
	CHECK(source->sample_rate() == 44100);
	std::vector<float> out(static_cast<size_t>(source->declared_frames()) + 10);
	int64_t at = 0;
	while (const int64_t n = source->read(out.data() + at, chunk)) {
		at += n;
	}
	out.resize(static_cast<size_t>(at));
	return out;
}

std::string temp_file(const std::string &name, const std::string &bytes) {
	const std::string path =
			(std::filesystem::temp_directory_path() / ("cadenza_test_" + std::to_string(getpid()) + "_" + name))
					.string();
	std::ofstream(path, std::ios::binary) << bytes;
	return path;
}

} // namespace

TEST_CASE("plain PCM WAV read directly gives the samples aubio's source gave, bit for bit") {
	struct Format {
		uint16_t tag;
		int bits;
	};
	uint32_t seed = 1;
	for (const Format format :
			{Format{1, 8}, Format{1, 16}, Format{1, 24}, Format{1, 32}, Format{3, 32}, Format{3, 64}}) {
		for (const int channels : {1, 2, 3}) {
			for (const bool extensible : {false, true}) {
				CAPTURE(format.tag);
				CAPTURE(format.bits);
				CAPTURE(channels);
				CAPTURE(extensible);
				const int64_t frames = 10007;
				const std::string bytes = wav_bytes(format.tag, format.bits, channels, frames, extensible, seed++);
				const std::string path = temp_file("wav_source.wav", bytes);
				const std::vector<float> expected = reference_mono(bytes, format.tag, format.bits, channels, frames);
				REQUIRE(expected.size() == static_cast<size_t>(frames));
				for (const int64_t chunk : {4096, 1000, 1}) {
					const std::vector<float> got = read_directly(path, chunk);
					REQUIRE(got.size() == expected.size());
					CHECK(std::memcmp(got.data(), expected.data(), got.size() * sizeof(float)) == 0);
				}
				std::filesystem::remove(path);
			}
		}
	}
}

TEST_CASE("WAV files the direct reader does not handle are left to ffmpeg") {
	const std::string pcm = wav_bytes(1, 16, 1, 100, false, 9);
	auto with_format = [&](uint16_t tag) {
		std::string bytes = pcm;
		bytes[20] = static_cast<char>(tag & 0xff);
		bytes[21] = static_cast<char>(tag >> 8);
		return bytes;
	};
	auto opens = [](const std::string &bytes) {
		const std::string path = temp_file("wav_source_refused.wav", bytes);
		const bool opened = WavSource::open(path) != nullptr;
		std::filesystem::remove(path);
		return opened;
	};
	CHECK(opens(pcm));
	CHECK_FALSE(opens(with_format(2)));	   // ADPCM
	CHECK_FALSE(opens(with_format(0x55))); // MP3 in WAV
	CHECK_FALSE(opens(pcm.substr(0, 30))); // cut inside the header
	CHECK_FALSE(opens("RIFF\x04\x00\x00\x00WAVE"));
	CHECK_FALSE(opens("not a wav file at all"));
	CHECK_FALSE(opens(wav_bytes(1, 16, 1, 0, false, 9))); // no data
	CHECK_FALSE(WavSource::open("/no/such/file.wav"));
}

TEST_CASE("a WAV cut off inside its data reads up to the cut") {
	const std::string bytes = wav_bytes(1, 16, 2, 1000, false, 4);
	const std::string path = temp_file("wav_source_cut.wav", bytes.substr(0, bytes.size() - 1001));
	auto source = WavSource::open(path);
	REQUIRE(source);
	CHECK(source->declared_frames() == 1000);
	std::vector<float> out(1000);
	CHECK(source->read(out.data(), 1000) == 1000 - 251); // 1001 bytes: 250 frames of 4 bytes and a part
	CHECK(source->read(out.data(), 1000) == 0);
	std::filesystem::remove(path);
}
