// What the schema beside a features file (written by feature_writer.h's write_schema) says about
// its frames, read as JSON (nlohmann/json).
#pragma once

#include <string>

namespace cadenza::cli {

struct SchemaSummary {
	long long schema_version = -1; // -1 where the schema does not say
	long long frame_rate = -1;
};

// The schema file at `path`; a file that is missing or not a JSON object says nothing.
SchemaSummary read_schema(const std::string &path);

} // namespace cadenza::cli
