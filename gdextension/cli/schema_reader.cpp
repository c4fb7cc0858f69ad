#include "cli/schema_reader.h"

#include <nlohmann/json.hpp>

#include <fstream>

namespace cadenza::cli {

namespace {

// The whole number `schema` holds under `key`, or -1.
long long whole_number(const nlohmann::json &schema, const char *key) {
	const auto found = schema.find(key);
	return found != schema.end() && found->is_number_integer() ? found->get<long long>() : -1;
}

} // namespace

SchemaSummary read_schema(const std::string &path) {
	std::ifstream in(path, std::ios::binary);
	const auto schema = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
	if (!schema.is_object()) {
		return {};
	}
	return {whole_number(schema, "schema_version"), whole_number(schema, "frame_rate")};
}

} // namespace cadenza::cli
