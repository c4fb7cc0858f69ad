// The little text parsing the core does (profile files, model metadata): trimming and strict numbers.
#pragma once

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

namespace cadenza::text {

// `s` without leading and trailing spaces, tabs and carriage returns.
inline std::string_view trim(std::string_view s) {
	const auto first = s.find_first_not_of(" \t\r");
	if (first == std::string_view::npos) {
		return {};
	}
	return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

// The number `text` spells, all of it, if it is finite; otherwise nothing.
template <typename T> std::optional<T> parse_number(std::string_view text) {
	T value{};
	const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
	if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
		return std::nullopt;
	}
	return value;
}

} // namespace cadenza::text
