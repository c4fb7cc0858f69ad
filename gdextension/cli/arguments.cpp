#include "cli/arguments.h"

#include "cli/report.h"

#include <algorithm>
#include <cstdlib>

namespace cadenza::cli {

namespace {

bool is_option(const std::string &arg) {
	return !arg.empty() && arg[0] == '-';
}

std::string too_many_inputs(const char *command, size_t inputs) {
	return std::string(command) + " takes " + std::to_string(inputs) + (inputs == 1 ? " input" : " inputs") +
		   ", not more";
}

std::string missing_inputs(const char *command, std::initializer_list<const char *> positional) {
	std::string needs = std::string(command) + " needs";
	for (const char *name : positional) {
		needs += std::string(" ") + name;
	}
	return needs + " and its options";
}

} // namespace

int parse_arguments(const char *command, int argc, char **argv, const std::vector<OptionSpec> &specs,
		std::initializer_list<const char *> positional, Arguments *out) {
	for (int i = 0; i < argc; ++i) {
		const std::string arg = argv[i];
		if (!is_option(arg)) {
			if (out->positional.size() == positional.size()) {
				return usage(too_many_inputs(command, positional.size()));
			}
			out->positional.push_back(arg);
			continue;
		}
		const auto spec = std::find_if(specs.begin(), specs.end(), [&](const OptionSpec &s) { return arg == s.name; });
		if (spec == specs.end()) {
			return usage("unknown option " + arg + " for " + command);
		}
		if (spec->value && i + 1 >= argc) {
			return usage(arg + " needs " + spec->value);
		}
		out->options[arg] = spec->value ? argv[++i] : "";
	}
	if (out->positional.size() < positional.size()) {
		return usage(missing_inputs(command, positional));
	}
	return exit_success;
}

bool whole_number(const Arguments &a, const char *name, long low, long high, long otherwise, long *value) {
	*value = otherwise;
	if (!a.has(name)) {
		return true;
	}
	const std::string text = a.get(name);
	char *end = nullptr;
	*value = std::strtol(text.c_str(), &end, 10);
	if (text.empty() || *end != '\0' || *value < low || *value > high) {
		usage(std::string(name) + " needs a whole number from " + std::to_string(low) + " to " + std::to_string(high));
		return false;
	}
	return true;
}

} // namespace cadenza::cli
