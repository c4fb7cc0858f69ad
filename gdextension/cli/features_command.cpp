#include "cli/commands.h"
#include "cli/feature_writer.h"
#include "cli/input_analysis.h"
#include "cli/report.h"

#include <cstdio>

namespace cadenza::cli {

namespace {

// The frames as CSV, or as .npy with the schema beside it; false with why in `error`.
bool write_features(const std::string &format, const std::string &out, const std::vector<features::Frame> &frames,
		const FeatureMetadata &metadata, std::string *error) {
	if (format == "csv") {
		return write_csv(out, frames, error);
	}
	// The schema first: features never stand without the description of their columns.
	const std::string schema = schema_path_for(out);
	if (!write_schema(schema, metadata, static_cast<int64_t>(frames.size()), error)) {
		return false;
	}
	if (!write_npy(out, frames, error)) {
		std::remove(schema.c_str());
		return false;
	}
	return true;
}

} // namespace

int features_command(int argc, char **argv) {
	Arguments a;
	if (const int status = parse_arguments("features", argc, argv,
				with_input_options({{"--out", "a path"}, {"--format", "npy or csv"}}), {"IN"}, &a)) {
		return status;
	}
	InputOptions o;
	if (!input_options(a, &o)) {
		return exit_usage;
	}
	const std::string out = a.get("--out");
	const std::string format = a.get("--format", out.ends_with(".csv") ? "csv" : "npy");
	if (out.empty()) {
		return usage("features needs IN and --out OUT");
	}
	if (format != "npy" && format != "csv") {
		return usage("--format is npy or csv");
	}
	std::vector<features::Frame> frames;
	FeatureMetadata metadata;
	double length = 0.0;
	if (!analyse_input(o, OnsetFrames::WhenFlagged, &frames, &metadata, &length)) {
		return exit_failure;
	}
	std::string error;
	if (!write_features(format, out, frames, metadata, &error)) {
		return fail(error);
	}
	if (!o.quiet) {
		std::fprintf(stderr, "cadenza-cli: %lld frames (%.2f s, %s) of %s -> %s\n",
				static_cast<long long>(frames.size()), static_cast<double>(frames.size()) / static_cast<double>(o.fps),
				metadata.source_kind.c_str(), o.in.c_str(), out.c_str());
	}
	return exit_success;
}

} // namespace cadenza::cli
