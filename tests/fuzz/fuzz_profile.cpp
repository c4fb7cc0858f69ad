// libFuzzer target: the GestureProfile text format (gestures/gesture_profile.h) on arbitrary text.
// A text it accepts must hold only finite values inside their fields' ranges and read back the same
// after writing; a text it refuses must say which line and why. Any crash, sanitizer report or
// broken invariant is a finding.
//
//   scons fuzz=yes && build/fuzz/fuzz_profile -max_total_time=180 NEW_CORPUS tests/fuzz/corpus/profile
#include "core/gestures/gesture_profile.h"
#include "fuzz_require.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

using namespace cadenza::gestures;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
	const std::string_view text(reinterpret_cast<const char *>(data), size);
	std::string error;
	const auto profile = profile_from_text(text, &error);
	if (!profile) {
		require(error.starts_with("line ") && error.size() > 8, "a refusal names its line");
		return 0;
	}
	for (const ProfileField &field : profile_fields()) {
		const float value = field.read(*profile);
		require(std::isfinite(value) && value >= field.minimum && value <= field.maximum,
				"every value finite and in its range");
	}
	std::string again_error;
	const auto again = profile_from_text(profile_to_text(*profile), &again_error);
	require(again && *again == *profile, "the written profile reads back the same");
	return 0;
}
