// libFuzzer target: the learned model's file checks (model/gesture_model.h) on hostile ONNX files.
// The input is not the file itself (onnxruntime's own protobuf parser would get the mutations):
// it steers a small ONNX writer below through the things the checks are for — tensor names,
// element types, ranks and dimensions (symbolic, 0, negative, 2^40, INT64_MAX), the metadata keys
// and values (missing, empty, not numbers, huge, wrong lists), opset and IR versions — over a graph
// that computes joints = features x W + b and state_out = state x s, with W, b and s taken from the
// input as raw floats (NaN, infinities and 1e38 included). A file the checks refuse must say why; one
// they accept is run for a few characters and frames, and every character's joints and offsets
// must stay finite, its joints within GestureModel::joint_bound (its rest pose on the frame it fails).
// Any crash, sanitizer report or broken invariant is a finding.
//
//   scons fuzz=yes && build/fuzz/fuzz_model -max_total_time=180 NEW_CORPUS tests/fuzz/corpus/model
#include "core/model/gesture_model.h"
#include "fuzz_require.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using namespace cadenza;

namespace {

// The fuzzer's bytes, read front to back; zeros once they run out.
struct Input {
	const uint8_t *data;
	size_t size;

	uint8_t byte() {
		if (size == 0) {
			return 0;
		}
		--size;
		return *data++;
	}
	float number() {
		uint32_t bits = 0;
		for (int i = 0; i < 4; ++i) {
			bits = bits << 8 | byte();
		}
		float value;
		std::memcpy(&value, &bits, 4);
		return value;
	}
	std::string text() {
		std::string out(byte() % 24, '\0');
		for (char &c : out) {
			c = static_cast<char>(byte());
		}
		return out;
	}
};

// Protocol buffer wire format, as much as an ONNX ModelProto needs.
struct Message {
	std::string bytes;

	void varint(uint64_t value) {
		do {
			const auto low = static_cast<char>(value & 0x7f);
			value >>= 7;
			bytes += static_cast<char>(low | (value ? 0x80 : 0));
		} while (value);
	}
	Message &integer(int field, int64_t value) {
		varint(static_cast<uint64_t>(field) << 3);
		varint(static_cast<uint64_t>(value));
		return *this;
	}
	Message &text(int field, const std::string &value) {
		varint(static_cast<uint64_t>(field) << 3 | 2);
		varint(value.size());
		bytes += value;
		return *this;
	}
	Message &message(int field, const Message &value) { return text(field, value.bytes); }
};

constexpr int float_type = 1; // TensorProto.FLOAT
constexpr const char *joint_names = "Hips,Spine,Chest,UpperChest,Neck,Head,LeftShoulder,LeftUpperArm,LeftLowerArm,"
									"LeftHand,RightShoulder,RightUpperArm,RightLowerArm,RightHand";

// A graph input or output: its name, element type and shape, each usually as the format wants.
Message value_info(Input &in, const char *name, int64_t width) {
	const uint8_t how = in.byte();
	Message shape;
	const int rank = how & 0x40 ? in.byte() % 4 : 2;
	for (int d = 0; d < rank; ++d) {
		Message dim;
		// Dimension 0 is the batch (N), 1 the row width; anything else is a surplus dimension.
		const uint8_t kind = in.byte();
		static constexpr int64_t odd[] = {
				0, -1, 1, 3, 1 << 16, (1 << 16) + 1, int64_t{1} << 40, std::numeric_limits<int64_t>::max()};
		if (kind < 160 && d == 0) {
			dim.text(2, "N");
		} else if (kind < 160) {
			dim.integer(1, width);
		} else if (kind < 224) {
			dim.integer(1, odd[kind % 8]);
		} else if (kind < 240) {
			dim.text(2, in.text());
		} // else: a dimension with neither value nor name
		shape.message(1, dim);
	}
	Message tensor;
	tensor.integer(1, how & 0x80 ? in.byte() % 17 : float_type);
	if (!(how & 0x20)) {
		tensor.message(2, shape);
	}
	Message type;
	type.message(1, tensor);
	Message info;
	info.text(1, (how & 0x1f) == 0x1f ? in.text() : std::string(name));
	if ((how & 0x1f) != 0x1e) {
		info.message(2, type);
	}
	return info;
}

Message float_tensor(Input &in, const char *name, std::vector<int64_t> dims) {
	Message tensor;
	int64_t count = 1;
	for (const int64_t d : dims) {
		tensor.integer(1, d);
		count *= d;
	}
	tensor.integer(2, float_type).text(8, name);
	std::string raw;
	for (int64_t i = 0; i < count; ++i) {
		const float value = in.byte() >= 224 ? in.number() : 0.01f * static_cast<float>(i % 7);
		raw.append(reinterpret_cast<const char *>(&value), 4);
	}
	return tensor.text(9, raw);
}

Message node(const char *op, std::vector<std::string> inputs, const char *output) {
	Message n;
	for (const auto &input : inputs) {
		n.text(1, input);
	}
	return n.text(2, output).text(4, op);
}

std::string model_file(Input &in, int64_t features, int64_t state) {
	Message graph;
	graph.message(1, node("MatMul", {"features", "weights"}, "moved"));
	graph.message(1, node("Add", {"moved", "bias"}, "joints"));
	graph.message(1, node("Mul", {"state", "scale"}, "state_out"));
	graph.text(2, "fuzz");
	graph.message(5, float_tensor(in, "weights", {features, 42}));
	graph.message(5, float_tensor(in, "bias", {1, 42}));
	graph.message(5, float_tensor(in, "scale", {1}));
	graph.message(11, value_info(in, "features", features));
	graph.message(11, value_info(in, "state", state));
	graph.message(12, value_info(in, "joints", 42));
	graph.message(12, value_info(in, "state_out", state));

	std::string channels;
	for (int64_t c = 0; c < features; ++c) {
		channels += (c ? "," : "") + std::string(features::info(static_cast<features::Channel>(c)).name);
	}
	// The rest pose: a plausible one, every joint at the hips, or far away.
	const uint8_t pose = in.byte();
	std::string rest;
	for (int i = 0; i < 42; ++i) {
		const double plausible = 0.01 * (i % 5) + 0.1 * (i / 3);
		rest += (i ? "," : "") + std::to_string(pose < 200 ? plausible : pose < 228 ? 0.0 : 1e30 * plausible);
	}
	const std::string entries[][2] = {{"cadenza.format", "2"},
			{"cadenza.schema_version", std::to_string(features::schema_version)}, {"cadenza.channels", channels},
			{"cadenza.frame_rate", "100"}, {"cadenza.joints", joint_names}, {"cadenza.rest_pose", rest},
			{"cadenza.name", "fuzz"}};
	static const char *odd_values[] = {"", "nan", "inf", "-1", "1e999", "0x10", " 2 ", "2.5", "1,2,,3", ",", "100.0"};
	Message model;
	const uint8_t versions = in.byte();
	model.integer(1, versions & 0x80 ? versions % 12 : 8).text(2, "cadenza-fuzz");
	Message opset;
	opset.text(1, "").integer(2, versions & 0x40 ? versions % 24 : 17);
	model.message(8, opset).message(7, graph);
	for (const auto &[key, value] : entries) {
		const uint8_t how = in.byte();
		Message entry;
		entry.text(1, key);
		if (how < 200) {
			entry.text(2, value);
		} else if (how < 220) {
			entry.text(2, odd_values[how % 11]);
		} else if (how < 240) {
			entry.text(2, in.text());
		} else if (how < 250) {
			entry.text(2, value + "," + value); // a list too long, a number followed by more
		} else {
			continue; // missing
		}
		model.message(14, entry);
	}
	return model.bytes;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
	Input in{data, size};
	const int64_t features = 1 + in.byte() % 8, state = 1 + in.byte() % 16;
	const int characters = 1 + in.byte() % 3;
	const std::string file = model_file(in, features, state);

	std::string error;
	auto model = model::GestureModel::load_memory(file.data(), file.size(), &error);
	if (!model) {
		require(!error.empty(), "a refusal says why");
		return 0;
	}
	const model::ModelInfo &info = model->info();
	require(info.channels.size() == static_cast<size_t>(features) && info.state_size >= 1,
			"the channels and state declared");
	model->set_characters(characters);
	std::vector<features::Frame> frames(static_cast<size_t>(characters));
	std::vector<const features::Frame *> pointers;
	std::vector<int> all;
	for (int c = 0; c < characters; ++c) {
		pointers.push_back(&frames[static_cast<size_t>(c)]);
		all.push_back(c);
	}
	constexpr float bound = model::GestureModel::joint_bound;
	for (int step = 0; step < 4; ++step) {
		for (auto &frame : frames) {
			for (float &value : frame.values) {
				value = in.byte() >= 240 ? in.number() : 0.1f * static_cast<float>(step);
			}
		}
		std::vector<bool> sound_before;
		for (int c = 0; c < characters; ++c) {
			sound_before.push_back(model->failure(c).empty());
		}
		model->step(all, pointers);
		for (int c = 0; c < characters; ++c) {
			// A failure stays reported until the character's reset; the rest pose is its first frame.
			const bool failed_now = sound_before[static_cast<size_t>(c)] && !model->failure(c).empty();
			const auto offsets = model::learned_offsets(info, model->joints(c));
			for (size_t j = 0; j < offsets.rotation.size(); ++j) {
				const Vec3 p = model->joints(c)[j], r = offsets.rotation[j];
				require(std::abs(p.x) <= bound && std::abs(p.y) <= bound && std::abs(p.z) <= bound,
						"joints finite and within bounds");
				require(!failed_now || p == info.rest_pose[j], "a character that fails at its rest pose");
				require(std::isfinite(r.x) && std::isfinite(r.y) && std::isfinite(r.z), "offsets finite");
			}
		}
	}
	return 0;
}
