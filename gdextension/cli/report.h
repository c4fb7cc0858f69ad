// What cadenza-cli tells its user on stderr, with the exit status that goes with it: the usage of
// its commands when a command line is wrong, and why a command could not do its work.
#pragma once

#include <string>

namespace cadenza::cli {

inline constexpr int exit_success = 0;
inline constexpr int exit_failure = 1; // the command could not do its work
inline constexpr int exit_usage = 2;   // the command line is wrong

// The usage of every command, what --help prints.
extern const char usage_text[];

// Says `problem` and the usage; returns exit_usage.
int usage(const std::string &problem);
// Says `why`; returns exit_failure.
int fail(const std::string &why);

} // namespace cadenza::cli
