// libFuzzer target: the WAV reader (features/wav_source.h) on arbitrary bytes, as a file (an
// in-memory one). A file it accepts must have a sample rate and be read to its end in blocks of
// any size, never giving more frames than asked for or than its header declares. Any crash,
// sanitizer report, allocation over 64 MB or broken invariant is a finding.
//
//   scons fuzz=yes && build/fuzz/fuzz_wav -max_total_time=180 NEW_CORPUS tests/fuzz/corpus/wav
#include "core/features/wav_source.h"
#include "fuzz_require.h"

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace cadenza::features;

// A reader's buffers are bounded whatever the header claims: one allocation over 64 MB is a
// finding too (libFuzzer reads the flag after this adds it).
extern "C" int LLVMFuzzerInitialize(int *argc, char ***argv) {
	static std::vector<char *> arguments(*argv, *argv + *argc);
	static char limit[] = "-malloc_limit_mb=64";
	arguments.insert(arguments.begin() + 1, limit);
	arguments.push_back(nullptr);
	*argc = static_cast<int>(arguments.size()) - 1;
	*argv = arguments.data();
	return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
	if (size < 1) {
		return 0;
	}
	// The first byte picks the read size (1 to 2048 frames, or 3 frames for odd block edges); the
	// rest is the file.
	const int64_t block = data[0] == 0 ? 3 : int64_t{data[0]} * 8;
	static const int file = memfd_create("fuzz.wav", 0);
	require(file >= 0, "an in-memory file");
	require(ftruncate(file, 0) == 0 && pwrite(file, data + 1, size - 1, 0) == static_cast<ssize_t>(size - 1),
			"the input written to it");
	auto source = WavSource::open("/proc/self/fd/" + std::to_string(file));
	if (!source) {
		return 0;
	}
	require(source->sample_rate() >= 1, "a sample rate");
	std::vector<float> mono(static_cast<size_t>(block));
	int64_t total = 0;
	for (int64_t got; (got = source->read(mono.data(), block)) > 0;) {
		require(got <= block, "no more frames than asked for");
		total += got;
	}
	require(total <= source->declared_frames(), "no more frames than declared");
	return 0;
}
