#include "cli/feature_writer.h"

#include "cli/atomic_file.h"
#include "core/features/halfband.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace cadenza::cli {

namespace {

std::string json_string(const std::string &text) {
	std::string out = "\"";
	for (const char c : text) {
		if (c == '"' || c == '\\') {
			out += '\\';
			out += c;
		} else if (static_cast<unsigned char>(c) < 0x20) {
			char escaped[8];
			std::snprintf(escaped, sizeof(escaped), "\\u%04x", c);
			out += escaped;
		} else {
			out += c;
		}
	}
	return out + "\"";
}

} // namespace

std::string schema_path_for(const std::string &features_path) {
	const size_t dot = features_path.find_last_of('.');
	const size_t slash = features_path.find_last_of('/');
	const bool has_extension = dot != std::string::npos && (slash == std::string::npos || dot > slash);
	return (has_extension ? features_path.substr(0, dot) : features_path) + ".schema.json";
}

namespace {

// NumPy format 1.0: magic, version, little-endian header length, a dict padded to 64 bytes.
std::string npy_preamble(int64_t rows, int64_t columns) {
	std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(rows) + ", " +
						 std::to_string(columns) + "), }";
	const size_t preamble = 10;
	header.append(63 - (preamble + header.size()) % 64, ' ');
	header += '\n';
	const auto length = static_cast<uint16_t>(header.size());
	return std::string("\x93NUMPY\x01\x00", 8) + static_cast<char>(length & 0xff) + static_cast<char>(length >> 8) +
		   header;
}

} // namespace

bool write_npy(const std::string &path, const std::vector<features::Frame> &frames, std::string *error) {
	static_assert(sizeof(float) == 4);
	const std::string preamble = npy_preamble(static_cast<int64_t>(frames.size()), features::channel_count);
	return write_atomically(path, error, [&](std::ofstream &out) {
		out.write(preamble.data(), static_cast<std::streamsize>(preamble.size()));
		for (const features::Frame &frame : frames) {
			out.write(reinterpret_cast<const char *>(frame.values.data()),
					static_cast<std::streamsize>(sizeof(frame.values)));
		}
	});
}

bool write_npy_matrix(
		const std::string &path, int64_t rows, int64_t columns, const std::vector<float> &values, std::string *error) {
	const std::string preamble = npy_preamble(rows, columns);
	return write_atomically(path, error, [&](std::ofstream &out) {
		out.write(preamble.data(), static_cast<std::streamsize>(preamble.size()));
		out.write(reinterpret_cast<const char *>(values.data()),
				static_cast<std::streamsize>(values.size() * sizeof(float)));
	});
}

bool read_npy(const std::string &path, int64_t frame_rate, std::vector<features::Frame> *frames, std::string *error) {
	std::ifstream in(path, std::ios::binary);
	char magic[10] = {};
	if (!in || !in.read(magic, 10) || std::string(magic, 6) != "\x93NUMPY" || magic[6] != 1) {
		*error = "'" + path + "' is not a NumPy .npy file (format 1.0)";
		return false;
	}
	const size_t length = static_cast<unsigned char>(magic[8]) | (static_cast<unsigned char>(magic[9]) << 8);
	std::string header(length, '\0');
	in.read(header.data(), static_cast<std::streamsize>(length));
	const std::string shape_key = "'shape': (";
	const size_t shape = header.find(shape_key);
	if (!in || header.find("'descr': '<f4'") == std::string::npos ||
			header.find("'fortran_order': False") == std::string::npos || shape == std::string::npos) {
		*error = "'" + path + "' is not a float32, row-major matrix";
		return false;
	}
	long long rows = 0, columns = 0;
	if (std::sscanf(header.c_str() + shape + shape_key.size(), "%lld, %lld)", &rows, &columns) != 2 ||
			columns != features::channel_count || rows < 0 || rows > 100'000'000) {
		*error = "'" + path + "' is not a features matrix of " + std::to_string(features::channel_count) + " channels";
		return false;
	}
	frames->resize(static_cast<size_t>(rows));
	for (long long k = 0; k < rows; ++k) {
		features::Frame &frame = (*frames)[static_cast<size_t>(k)];
		frame.index = k;
		frame.time = static_cast<double>(k) / static_cast<double>(frame_rate);
		if (!in.read(reinterpret_cast<char *>(frame.values.data()), sizeof(frame.values))) {
			*error = "'" + path + "' ends before its " + std::to_string(rows) + " frames (truncated?)";
			return false;
		}
	}
	return true;
}

bool write_csv(const std::string &path, const std::vector<features::Frame> &frames, std::string *error) {
	return write_atomically(path, error, [&](std::ofstream &out) {
		out << "time";
		for (int c = 0; c < features::channel_count; ++c) {
			out << ',' << features::info(static_cast<features::Channel>(c)).name;
		}
		out << '\n';
		char number[32];
		for (const features::Frame &frame : frames) {
			std::snprintf(number, sizeof(number), "%.6f", frame.time);
			out << number;
			for (const float v : frame.values) {
				std::snprintf(number, sizeof(number), "%.9g", v);
				out << ',' << number;
			}
			out << '\n';
		}
	});
}

bool write_schema(const std::string &path, const FeatureMetadata &m, int64_t frames, std::string *error) {
	std::ostringstream json;
	json << "{\n  \"schema_version\": " << features::schema_version << ",\n  \"source\": " << json_string(m.source)
		 << ",\n  \"source_kind\": " << json_string(m.source_kind) << ",\n  \"sample_rate\": " << m.sample_rate
		 << ",\n  \"frame_rate\": " << m.frame_rate << ",\n  \"frames\": " << frames
		 << ",\n  \"frame_time\": \"frame k is at k / frame_rate seconds and uses the audio before it\""
		 << ",\n  \"delta\": " << json_string(m.delta) << ",\n  \"lookahead_frames\": " << m.lookahead_frames
		 << ",\n  \"window_seconds\": " << m.window_seconds << ",\n  \"analysis_rate\": " << m.analysis_rate
		 << ",\n  \"filter_delay_seconds\": " << m.filter_delay_seconds << ",\n  \"hop_samples\": " << m.hop_samples
		 << ",\n  \"halvings\": " << m.halvings
		 << ",\n  \"halfband_taps\": " << nlohmann::json(features::HalfbandDecimator::impulse_response()).dump()
		 << ",\n  \"channels\": [\n";
	for (int c = 0; c < features::channel_count; ++c) {
		const auto &info = features::info(static_cast<features::Channel>(c));
		json << "    {\"index\": " << c << ", \"name\": " << json_string(std::string(info.name))
			 << ", \"unit\": " << json_string(std::string(info.unit)) << ", \"typical_min\": " << info.typical_min
			 << ", \"typical_max\": " << info.typical_max << ", \"provided\": " << (m.provided[c] ? "true" : "false")
			 << "}" << (c + 1 < features::channel_count ? "," : "") << "\n";
	}
	json << "  ]\n}\n";
	const std::string text = json.str();
	return write_atomically(path, error, [&](std::ofstream &out) { out << text; });
}

bool write_gesture_csv(const std::string &path, const std::vector<GesturePose> &poses, std::string *error) {
	return write_atomically(path, error, [&](std::ostream &out) {
		using features::Channel;
		out << "time,beat,rms,loudness_db";
		for (const body::JointInfo &joint : body::joints()) {
			out << "," << joint.name << "_x," << joint.name << "_y," << joint.name << "_z";
		}
		out << ",root_x,root_y,root_z\n";
		constexpr double degrees = 180.0 / 3.14159265358979323846;
		char number[64];
		for (const GesturePose &pose : poses) {
			const features::Frame &f = pose.frame;
			std::snprintf(number, sizeof(number), "%.6f", pose.time);
			out << number << "," << f[Channel::Beat] << "," << f[Channel::Rms] << "," << f[Channel::Loudness];
			for (const Vec3 &r : pose.offsets.rotation) {
				std::snprintf(number, sizeof(number), ",%.5f,%.5f,%.5f", r.x * degrees, r.y * degrees, r.z * degrees);
				out << number;
			}
			const Vec3 root = pose.offsets.root_position * 100.0f;
			std::snprintf(number, sizeof(number), ",%.5f,%.5f,%.5f\n", root.x, root.y, root.z);
			out << number;
		}
	});
}

} // namespace cadenza::cli
