#include "core/gestures/gesture_profile.h"

#include <doctest/doctest.h>

#include <random>
#include <set>
#include <string>

using namespace cadenza::gestures;

TEST_CASE("every profile field has a unique key, a sane range and a default inside it") {
	std::set<std::string> keys;
	const GestureProfile defaults;
	for (const ProfileField &field : profile_fields()) {
		const std::string key = std::string(field.section) + "." + std::string(field.name);
		INFO(key);
		CHECK(keys.insert(key).second);
		CHECK(field.minimum < field.maximum);
		CHECK(field.read(defaults) >= field.minimum);
		CHECK(field.read(defaults) <= field.maximum);
		CHECK(find_profile_field(key) == &field);
	}
	CHECK(keys.size() > 30);
	CHECK(find_profile_field("head_bob.depth") == nullptr);
	CHECK(find_profile_field("head_bob") == nullptr);
}

TEST_CASE("presets and random profiles round-trip through the text format exactly") {
	for (const std::string_view name : preset_names()) {
		const auto profile = preset(name);
		REQUIRE(profile);
		std::string error;
		const auto back = profile_from_text(profile_to_text(*profile), &error);
		INFO(name << ": " << error);
		REQUIRE(back);
		CHECK(*back == *profile);
	}
	std::mt19937 rng(3);
	for (int i = 0; i < 200; ++i) {
		GestureProfile profile;
		for (const ProfileField &field : profile_fields()) {
			field.value(profile) = std::uniform_real_distribution<float>(field.minimum, field.maximum)(rng);
		}
		clamp_profile(profile);
		std::string error;
		const auto back = profile_from_text(profile_to_text(profile), &error);
		REQUIRE(back);
		CHECK(*back == profile);
	}
	CHECK_FALSE(preset("loud"));
}

TEST_CASE("presets differ where their names say") {
	const auto still = *preset("still"), normal = *preset("normal"), exaggerated = *preset("exaggerated");
	CHECK(still.mix.expressiveness < normal.mix.expressiveness);
	CHECK(normal.mix.expressiveness < exaggerated.mix.expressiveness);
	CHECK(preset("rhythmic")->sway.period_beats == 1.0f);
}

TEST_CASE("a broken profile text is refused with its line and reason") {
	auto error_of = [](std::string_view text) {
		std::string error;
		CHECK_FALSE(profile_from_text(text, &error));
		return error;
	};
	CHECK(error_of("") == "line 0: empty profile: it needs at least \"version = 2\"");
	CHECK(error_of("head_bob.weight = 1\n") == "line 1: a profile starts with \"version = 2\"");
	CHECK(error_of("version = 3\n") == "line 1: profile version 3 is not supported (this reads versions 1 to 2)");
	CHECK(error_of("version = 1.5\n") == "line 1: profile version 1.5 is not supported (this reads versions 1 to 2)");
	CHECK(error_of("version = 1\n\nhead_bob.wait = 1\n") == "line 3: unknown parameter \"head_bob.wait\"");
	CHECK(error_of("version = 1\nsway.weight = much\n") == "line 2: \"much\" is not a number");
	CHECK(error_of("version = 1\nsway.weight = nan\n") == "line 2: \"nan\" is not a number");
	CHECK(error_of("version = 1\nsway.weight 1\n") == "line 2: expected \"name = value\", got \"sway.weight 1\"");
	CHECK(error_of("version = 1\nsway.weight = 5\n") == "line 2: sway.weight = 5 is outside 0..2");
}

TEST_CASE("a text may leave fields out, comment and space freely") {
	std::string error;
	const auto profile = profile_from_text("# mine\n  version=1 \r\n sway.weight = 0.5 # softer\n", &error);
	REQUIRE(profile);
	GestureProfile expected;
	expected.sway.weight = 0.5f;
	CHECK(*profile == expected);
}

TEST_CASE("a version 1 text still reads: its mix.procedural is folded into the gesture weights") {
	std::string error;
	const auto profile = profile_from_text("version = 1\nmix.procedural = 0.5\nhead_bob.weight = 1.5\n", &error);
	REQUIRE(profile);
	CHECK(profile->mix.procedural == 1.0f);
	CHECK(profile->head_bob.weight == 0.75f);
	CHECK(profile->pulse.weight == 0.5f);
	CHECK(profile->phrase.weight == 0.5f);
	CHECK(profile_to_text(*profile).find("procedural") == std::string::npos);
	CHECK(profile_to_text(*profile).starts_with("# Cadenza gesture profile\nversion = 2\n"));
}

TEST_CASE("a text's style is applied as its macros apply it, and the details it names win") {
	std::string error;
	const auto profile = profile_from_text(
			"version = 2\nhead_bob.weight = 1.1\nstyle.rhythm_versus_melody = 1\nstyle.calm_versus_restless = 0\n",
			&error);
	REQUIRE(profile);
	GestureProfile expected;
	set_rhythm_versus_melody(expected, 1.0f);
	set_calm_versus_restless(expected, 0.0f);
	expected.head_bob.weight = 1.1f;
	CHECK(*profile == expected);
	CHECK(profile->style.rhythm_versus_melody == 1.0f);
	CHECK(profile->pitch_follow.weight > GestureProfile{}.pitch_follow.weight);
	CHECK(profile->phrase.settle_seconds > GestureProfile{}.phrase.settle_seconds);
}

TEST_CASE("clamping brings any value into range and the sway onto a bar division") {
	GestureProfile profile;
	profile.head_bob.depth_degrees = 1e9f;
	profile.mix.expressiveness = -3.0f;
	profile.sway.period_beats = 3.0f;
	profile.lift.weight = std::numeric_limits<float>::quiet_NaN();
	clamp_profile(profile);
	CHECK(profile.head_bob.depth_degrees == 20.0f);
	CHECK(profile.mix.expressiveness == 0.0f);
	CHECK(profile.sway.period_beats == 4.0f);
	CHECK(profile.lift.weight == GestureProfile{}.lift.weight);
}
