#include "core/gestures/gesture_profile.h"

#include "core/text/parse.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

namespace cadenza::gestures {

namespace {

constexpr int text_version = 2, oldest_text_version = 1;

#define CADENZA_FIELD_OF(section, name, minimum, maximum, step, unit, legacy)                                          \
	ProfileField {                                                                                                     \
		#section, #name, minimum, maximum, step, unit, [](GestureProfile &p) -> float & { return p.section.name; },    \
				[](const GestureProfile &p) { return p.section.name; }, legacy                                         \
	}
#define CADENZA_FIELD(section, name, minimum, maximum, step, unit)                                                     \
	CADENZA_FIELD_OF(section, name, minimum, maximum, step, unit, false)

const std::array fields = {
		CADENZA_FIELD(style, rhythm_versus_melody, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(style, calm_versus_restless, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(mix, learned, 0.0f, 2.0f, 0.0f, ""),
		CADENZA_FIELD_OF(mix, procedural, 0.0f, 2.0f, 0.0f, "", true),
		CADENZA_FIELD(mix, expressiveness, 0.0f, 2.0f, 0.0f, ""),
		CADENZA_FIELD(mix, head, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(mix, torso, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(mix, left_arm, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(mix, right_arm, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(mix, response_seconds, 0.05f, 2.0f, 0.0f, "s"),
		CADENZA_FIELD(dynamics, quiet_db, -100.0f, -10.0f, 0.0f, "dB"),
		CADENZA_FIELD(dynamics, loud_db, -60.0f, 0.0f, 0.0f, "dB"),
		CADENZA_FIELD(dynamics, relative, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(head_bob, weight, 0.0f, 2.0f, 0.0f, ""),
		CADENZA_FIELD(head_bob, depth_degrees, 0.0f, 20.0f, 0.0f, "°"),
		CADENZA_FIELD(head_bob, lead_seconds, 0.0f, 0.1f, 0.0f, "s"),
		CADENZA_FIELD(head_bob, accent_weight, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(pulse, weight, 0.0f, 2.0f, 0.0f, ""),
		CADENZA_FIELD(pulse, depth_degrees, 0.0f, 15.0f, 0.0f, "°"),
		CADENZA_FIELD(sway, weight, 0.0f, 2.0f, 0.0f, ""),
		CADENZA_FIELD(sway, amplitude_degrees, 0.0f, 15.0f, 0.0f, "°"),
		CADENZA_FIELD(sway, period_beats, 0.0f, 4.0f, 1.0f, "beats"),
		CADENZA_FIELD(sway, free_period_seconds, 1.0f, 12.0f, 0.0f, "s"),
		CADENZA_FIELD(sway, twist, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(lift, weight, 0.0f, 2.0f, 0.0f, ""),
		CADENZA_FIELD(lift, lean_degrees, 0.0f, 15.0f, 0.0f, "°"),
		CADENZA_FIELD(lift, rise_centimetres, 0.0f, 5.0f, 0.0f, "cm"),
		CADENZA_FIELD(lift, hold_seconds, 0.1f, 3.0f, 0.0f, "s"),
		CADENZA_FIELD(lift, threshold, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(lift, response_seconds, 0.1f, 3.0f, 0.0f, "s"),
		CADENZA_FIELD(pitch_follow, weight, 0.0f, 2.0f, 0.0f, ""),
		CADENZA_FIELD(pitch_follow, head_degrees_per_octave, 0.0f, 20.0f, 0.0f, "°"),
		CADENZA_FIELD(pitch_follow, shoulder_degrees_per_octave, 0.0f, 20.0f, 0.0f, "°"),
		CADENZA_FIELD(pitch_follow, memory_seconds, 0.2f, 10.0f, 0.0f, "s"),
		CADENZA_FIELD(phrase, weight, 0.0f, 2.0f, 0.0f, ""),
		CADENZA_FIELD(phrase, amplitude_degrees, 0.0f, 10.0f, 0.0f, "°"),
		CADENZA_FIELD(phrase, silence_seconds, 0.1f, 5.0f, 0.0f, "s"),
		CADENZA_FIELD(phrase, onset_strength, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(phrase, settle_seconds, 0.1f, 5.0f, 0.0f, "s"),
		CADENZA_FIELD(phrase, seed, 0.0f, 1000000.0f, 1.0f, ""),
		CADENZA_FIELD(shrug, weight, 0.0f, 2.0f, 0.0f, ""),
		CADENZA_FIELD(shrug, lift_degrees, 0.0f, 15.0f, 0.0f, "°"),
		CADENZA_FIELD(shrug, threshold, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(shrug, release_seconds, 0.05f, 2.0f, 0.0f, "s"),
		CADENZA_FIELD(breathing, depth_degrees, 0.0f, 10.0f, 0.0f, "°"),
		CADENZA_FIELD(breathing, breaths_per_minute, 4.0f, 30.0f, 0.0f, "/min"),
		CADENZA_FIELD(arc, weight, 0.0f, 1.0f, 0.0f, ""),
		CADENZA_FIELD(arc, ramp_in_seconds, 0.0f, 120.0f, 0.0f, "s"),
		CADENZA_FIELD(arc, ramp_out_seconds, 0.0f, 120.0f, 0.0f, "s"),
		CADENZA_FIELD(arc, start_scale, 0.0f, 1.0f, 0.0f, ""),
};

#undef CADENZA_FIELD
#undef CADENZA_FIELD_OF

// What rhythm_versus_melody writes: the beat's gestures' weight and the melody's, at 0, 0.5 and 1.
// The melody's gestures move less and slower than the beat's, so they grow more than the beat's
// shrink: the whole body's mean speed stays within a quarter of the default's on
// tests/unit/test_designer_layer.cpp's song.
constexpr float beat_weight_at[3] = {1.2f, 1.0f, 0.7f}, melody_weight_at[3] = {0.2f, 1.0f, 2.0f};
// calm_versus_restless: how much slower its timings are at 0 (and quicker at 1) than the defaults.
constexpr float calm_slowdown = 2.5f;

constexpr std::array<std::string_view, 7> rhythm_fields = {"head_bob.weight", "pulse.weight", "sway.weight",
		"shrug.weight", "pitch_follow.weight", "lift.weight", "phrase.weight"};
constexpr std::array<std::string_view, 8> calm_fields = {"lift.response_seconds", "phrase.silence_seconds",
		"phrase.onset_strength", "phrase.settle_seconds", "shrug.release_seconds", "sway.period_beats",
		"sway.free_period_seconds", "breathing.breaths_per_minute"};

// Through the middle value at 0.5: `at[0]` at 0, `at[2]` at 1, straight lines between.
float through(const float (&at)[3], float x) {
	return x < 0.5f ? at[0] + (at[1] - at[0]) * 2.0f * x : at[1] + (at[2] - at[1]) * (2.0f * x - 1.0f);
}

// What the macros write is rounded to hundredths, so the inspector and saved files show plain numbers.
float hundredths(float value) {
	return std::round(value * 100.0f) / 100.0f;
}

float &weight_of(GestureProfile &p, size_t index) {
	float *weights[] = {&p.head_bob.weight, &p.pulse.weight, &p.sway.weight, &p.shrug.weight, &p.pitch_follow.weight,
			&p.lift.weight, &p.phrase.weight};
	return *weights[index];
}

std::string key_of(const ProfileField &field) {
	return std::string(field.section) + "." + std::string(field.name);
}

std::string format_number(float value) {
	char buffer[32];
	const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
	return ec == std::errc() ? std::string(buffer, end) : std::string("0");
}

// Each preset sets the designer's controls first, then the details that make it itself.
GestureProfile make_still() {
	GestureProfile p;
	p.mix.expressiveness = 0.35f;
	set_calm_versus_restless(p, 0.2f); // slow to react, swaying over a bar
	p.sway.weight = 0.5f;
	p.phrase.weight = 0.4f;
	p.shrug.weight = 0.3f;
	p.breathing.depth_degrees = 1.5f;
	return p;
}

GestureProfile make_exaggerated() {
	GestureProfile p;
	p.mix.expressiveness = 1.6f;
	p.head_bob.depth_degrees = 8.0f;
	p.sway.amplitude_degrees = 5.0f;
	p.lift.lean_degrees = 8.0f;
	p.lift.rise_centimetres = 2.0f;
	p.pitch_follow.head_degrees_per_octave = 9.0f;
	p.phrase.amplitude_degrees = 5.0f;
	p.shrug.lift_degrees = 6.0f;
	p.breathing.depth_degrees = 2.5f;
	return p;
}

GestureProfile make_rhythmic() {
	GestureProfile p;
	set_rhythm_versus_melody(p, 0.2f);
	set_calm_versus_restless(p, 0.8f); // the sway on every beat
	p.head_bob.depth_degrees = 10.0f;
	p.head_bob.accent_weight = 0.8f;
	p.sway.amplitude_degrees = 4.0f;
	p.shrug.threshold = 0.4f;
	p.shrug.lift_degrees = 5.0f;
	return p;
}

constexpr std::array<std::string_view, 4> names = {"still", "normal", "exaggerated", "rhythmic"};

} // namespace

bool operator==(const GestureProfile &a, const GestureProfile &b) {
	return std::ranges::all_of(fields, [&](const ProfileField &f) { return f.read(a) == f.read(b); });
}

std::span<const ProfileField> profile_fields() {
	return fields;
}

const ProfileField *find_profile_field(std::string_view key) {
	for (const ProfileField &field : fields) {
		if (key.size() == field.section.size() + 1 + field.name.size() && key.starts_with(field.section) &&
				key[field.section.size()] == '.' && key.ends_with(field.name)) {
			return &field;
		}
	}
	return nullptr;
}

void clamp_profile(GestureProfile &profile) {
	float &procedural = profile.mix.procedural;
	if (procedural != 1.0f) {
		const float share = std::isfinite(procedural) ? std::clamp(procedural, 0.0f, 2.0f) : 1.0f;
		for (size_t i = 0; i < rhythm_fields.size(); ++i) {
			weight_of(profile, i) *= share;
		}
		procedural = 1.0f;
	}
	for (const ProfileField &field : fields) {
		float &value = field.value(profile);
		value = std::isfinite(value) ? std::clamp(value, field.minimum, field.maximum) : field.read(GestureProfile{});
		if (field.step > 0.0f) {
			value = field.minimum + std::round((value - field.minimum) / field.step) * field.step;
		}
	}
	// The sway's period is a whole bar division: 3 beats would drift against 4/4 bars.
	float &period = profile.sway.period_beats;
	period = period >= 3.0f ? 4.0f : period;
}

void set_rhythm_versus_melody(GestureProfile &profile, float value) {
	value = std::isfinite(value) ? std::clamp(value, 0.0f, 1.0f) : 0.5f;
	profile.style.rhythm_versus_melody = value;
	const float beat = hundredths(through(beat_weight_at, value)),
				melody = hundredths(through(melody_weight_at, value));
	for (size_t i = 0; i < rhythm_fields.size(); ++i) {
		weight_of(profile, i) = i < 4 ? beat : melody;
	}
	clamp_profile(profile);
}

void set_calm_versus_restless(GestureProfile &profile, float value) {
	value = std::isfinite(value) ? std::clamp(value, 0.0f, 1.0f) : 0.5f;
	profile.style.calm_versus_restless = value;
	const GestureProfile defaults;
	// `slower` times every reaction: calm_slowdown at 0, 1 at 0.5, 1 / calm_slowdown at 1.
	const float slower = std::pow(calm_slowdown, 1.0f - 2.0f * value), gently = std::sqrt(slower);
	profile.lift.response_seconds = hundredths(defaults.lift.response_seconds * gently);
	profile.phrase.silence_seconds = hundredths(defaults.phrase.silence_seconds * slower);
	profile.phrase.settle_seconds = hundredths(defaults.phrase.settle_seconds * slower);
	const float onset_strength_at[3] = {1.0f, defaults.phrase.onset_strength, 0.8f};
	profile.phrase.onset_strength = hundredths(through(onset_strength_at, value));
	profile.shrug.release_seconds = hundredths(defaults.shrug.release_seconds * slower);
	profile.sway.period_beats = value < 0.25f ? 4.0f : value <= 0.75f ? 2.0f : 1.0f;
	profile.sway.free_period_seconds = hundredths(defaults.sway.free_period_seconds * slower);
	profile.breathing.breaths_per_minute = std::round(defaults.breathing.breaths_per_minute / gently * 10.0f) / 10.0f;
	clamp_profile(profile);
}

std::span<const std::string_view> macro_fields(std::string_view macro) {
	if (macro == "rhythm_versus_melody") {
		return rhythm_fields;
	}
	if (macro == "calm_versus_restless") {
		return calm_fields;
	}
	return {};
}

std::string profile_to_text(const GestureProfile &profile) {
	std::string text = "# Cadenza gesture profile\nversion = " + std::to_string(text_version) + "\n";
	std::string_view section;
	for (const ProfileField &field : fields) {
		if (field.legacy) {
			continue;
		}
		if (field.section != section) {
			section = field.section;
			text += "\n";
		}
		text += key_of(field) + " = " + format_number(field.read(profile)) + "\n";
	}
	return text;
}

std::optional<GestureProfile> profile_from_text(std::string_view text, std::string *error) {
	GestureProfile profile;
	std::vector<std::pair<const ProfileField *, float>> named; // in the text's order
	bool versioned = false;
	int line_number = 0;
	auto fail = [&](const std::string &why) {
		if (error) {
			*error = "line " + std::to_string(line_number) + ": " + why;
		}
		return std::nullopt;
	};
	while (!text.empty()) {
		++line_number;
		const auto end = text.find('\n');
		std::string_view line = text.substr(0, end);
		text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
		line = text::trim(line.substr(0, line.find('#')));
		if (line.empty()) {
			continue;
		}
		const auto equals = line.find('=');
		if (equals == std::string_view::npos) {
			return fail("expected \"name = value\", got \"" + std::string(line) + "\"");
		}
		const std::string_view key = text::trim(line.substr(0, equals)),
							   value_text = text::trim(line.substr(equals + 1));
		const auto value = text::parse_number<float>(value_text);
		if (!value) {
			return fail("\"" + std::string(value_text) + "\" is not a number");
		}
		if (key == "version") {
			if (*value != std::round(*value) || *value < oldest_text_version || *value > text_version) {
				return fail("profile version " + std::string(value_text) + " is not supported (this reads versions " +
							std::to_string(oldest_text_version) + " to " + std::to_string(text_version) + ")");
			}
			versioned = true;
			continue;
		}
		if (!versioned) {
			return fail("a profile starts with \"version = " + std::to_string(text_version) + "\"");
		}
		const ProfileField *field = find_profile_field(key);
		if (!field) {
			return fail("unknown parameter \"" + std::string(key) + "\"");
		}
		if (*value < field->minimum || *value > field->maximum) {
			return fail(std::string(key) + " = " + std::string(value_text) + " is outside " +
						format_number(field->minimum) + ".." + format_number(field->maximum));
		}
		named.emplace_back(field, *value);
	}
	if (!versioned) {
		return fail("empty profile: it needs at least \"version = " + std::to_string(text_version) + "\"");
	}
	// The macros first, so the details the text names win over what they write.
	for (const auto &[field, value] : named) {
		if (field->section == "style") {
			(field->name == "rhythm_versus_melody" ? set_rhythm_versus_melody : set_calm_versus_restless)(
					profile, value);
		}
	}
	for (const auto &[field, value] : named) {
		field->value(profile) = value;
	}
	clamp_profile(profile);
	return profile;
}

std::span<const std::string_view> preset_names() {
	return names;
}

std::string preset_list() {
	std::string list;
	for (const std::string_view name : names) {
		list += (list.empty() ? "" : ", ") + std::string(name);
	}
	return list;
}

std::optional<GestureProfile> preset(std::string_view name) {
	if (name == "still") {
		return make_still();
	}
	if (name == "normal") {
		return GestureProfile{};
	}
	if (name == "exaggerated") {
		return make_exaggerated();
	}
	if (name == "rhythmic") {
		return make_rhythmic();
	}
	return std::nullopt;
}

} // namespace cadenza::gestures
