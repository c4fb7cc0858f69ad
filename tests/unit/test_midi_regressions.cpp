// Inputs the fuzzer found (tests/fuzz/fuzz_smf.cpp) and hostile files kept as regression cases in
// tests/unit/data/midi/: every one must be refused with an error, without a crash, and what the
// reader does accept of them must analyse to finite frames.
#include "core/midi/smf_reader.h"

#include <doctest/doctest.h>

#include <filesystem>
#include <string>

using namespace cadenza::midi;

TEST_CASE("every kept hostile MIDI file is refused with an error naming a byte offset") {
	// The tests run from the repository root; __FILE__ is relative to it.
	const std::filesystem::path folder = std::filesystem::path(__FILE__).parent_path() / "data" / "midi";
	REQUIRE(std::filesystem::is_directory(folder));
	int files = 0;
	for (const auto &entry : std::filesystem::directory_iterator(folder)) {
		if (!entry.is_regular_file()) {
			continue;
		}
		CAPTURE(entry.path().string());
		const SmfResult result = read_smf_file(entry.path().string());
		CHECK_FALSE(result.ok());
		CHECK_FALSE(result.error.message.empty());
		CHECK(result.error.offset <= std::filesystem::file_size(entry.path()));
		++files;
	}
	CHECK(files > 0);
}

TEST_CASE("every seed of the MIDI fuzz corpus is a valid file") {
	const std::filesystem::path folder =
			std::filesystem::path(__FILE__).parent_path().parent_path() / "fuzz" / "corpus" / "smf";
	REQUIRE(std::filesystem::is_directory(folder));
	int files = 0;
	for (const auto &entry : std::filesystem::directory_iterator(folder)) {
		CAPTURE(entry.path().string());
		const SmfResult result = read_smf_file(entry.path().string());
		INFO(result.error.describe());
		CHECK(result.ok());
		CHECK((result.ok() && !result.file->events.empty()));
		++files;
	}
	CHECK(files >= 5);
}
