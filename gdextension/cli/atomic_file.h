// Files written whole or not at all: through a temporary file beside the target, renamed over it
// only when complete, so a failed write (a full disk, a folder that cannot be written) leaves the
// previous file, or none, and never half of one.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

namespace cadenza::cli {

// Calls write_body(std::ofstream &) on `path`.partial and renames it to `path`; false, with why in
// `error`, if any step fails.
template <typename WriteBody>
bool write_atomically(const std::string &path, std::string *error, WriteBody &&write_body) {
	const std::string temporary = path + ".partial";
	auto fail = [&](const std::string &what) {
		*error = what + ": " + std::strerror(errno);
		std::remove(temporary.c_str());
		return false;
	};
	{
		std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
		if (!out) {
			// Not removed: what is in the way (a folder of that name, say) is not ours.
			*error = "cannot write '" + temporary + "': " + std::strerror(errno);
			return false;
		}
		write_body(out);
		out.close();
		if (!out) {
			return fail("writing '" + temporary + "' failed (disk full?)");
		}
	}
	if (std::rename(temporary.c_str(), path.c_str()) != 0) {
		return fail("cannot move '" + temporary + "' to '" + path + "'");
	}
	return true;
}

} // namespace cadenza::cli
