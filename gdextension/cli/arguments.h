// A command's arguments as cadenza-cli reads them, the one way for every command: the options it
// takes, each at most once and a flag or followed by its value, and the inputs it needs, in order.
#pragma once

#include <initializer_list>
#include <map>
#include <string>
#include <vector>

namespace cadenza::cli {

// One option a command takes: its name, and what its value is (null for a flag).
struct OptionSpec {
	const char *name;
	const char *value;
};

// A command line as parse_arguments() read it.
struct Arguments {
	std::vector<std::string> positional;
	std::map<std::string, std::string> options; // a flag's value is empty

	bool has(const char *name) const { return options.count(name) > 0; }
	std::string get(const char *name, const std::string &otherwise = {}) const {
		const auto found = options.find(name);
		return found == options.end() ? otherwise : found->second;
	}
};

// Reads the `argc` arguments after `command`: the options in `specs`, and `positional`, the names
// of the inputs it needs in order. Returns exit_success, or exit_usage after saying what is wrong.
int parse_arguments(const char *command, int argc, char **argv, const std::vector<OptionSpec> &specs,
		std::initializer_list<const char *> positional, Arguments *out);

// A whole number option from `low` to `high`, or `otherwise` when it is not given; false after
// saying what is wrong.
bool whole_number(const Arguments &a, const char *name, long low, long high, long otherwise, long *value);

} // namespace cadenza::cli
