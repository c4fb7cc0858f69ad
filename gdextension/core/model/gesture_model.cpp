#include "core/model/gesture_model.h"

#include "core/body/pose_rotations.h"
#include "core/model/onnxruntime_library.h"
#include "core/text/parse.h"

#define ORT_API_MANUAL_INIT
#include <onnxruntime_cxx_api.h>
#undef ORT_API_MANUAL_INIT

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <string_view>

namespace cadenza::model {

namespace {

constexpr int format_version = 1;
constexpr int output_size = 3 * body::joint_count;

Ort::Env &environment() {
	// One per process, made on first use; onnxruntime's own messages only when they are errors.
	static Ort::Env env(ORT_LOGGING_LEVEL_ERROR, "cadenza");
	return env;
}

std::vector<std::string_view> split(std::string_view list, char separator) {
	std::vector<std::string_view> parts;
	size_t start = 0;
	while (true) {
		const size_t end = list.find(separator, start);
		parts.push_back(
				text::trim(list.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)));
		if (end == std::string_view::npos) {
			return parts;
		}
		start = end + 1;
	}
}

// The one tensor shape a name must have, as "[1, 42]".
std::string shape_text(const std::vector<int64_t> &shape) {
	std::string text = "[";
	for (size_t i = 0; i < shape.size(); ++i) {
		text += (i ? ", " : "") + std::to_string(shape[i]);
	}
	return text + "]";
}

} // namespace

struct GestureModel::Session {
	Ort::Session session{nullptr};
	Ort::MemoryInfo memory = Ort::MemoryInfo::CreateCpu(OrtArenaAllocator, OrtMemTypeDefault);
	Ort::RunOptions run_options;
	Ort::IoBinding binding{nullptr};
	std::vector<float> features, state, next_state, joints;
	std::vector<Ort::Value> values; // over the buffers above, bound once
};

GestureModel::GestureModel(std::unique_ptr<Session> session, ModelInfo info) :
		session_(std::move(session)), info_(std::move(info)), joints_(info_.rest_pose) {}

GestureModel::~GestureModel() = default;

std::unique_ptr<GestureModel> GestureModel::load_file(const std::string &path, std::string *error) {
	std::ifstream in(path, std::ios::binary);
	if (!in) {
		*error = "cannot open '" + path + "'";
		return nullptr;
	}
	const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
	auto model = load_memory(bytes.data(), bytes.size(), error);
	if (!model) {
		*error = "'" + path + "': " + *error;
	}
	return model;
}

std::unique_ptr<GestureModel> GestureModel::load_memory(const void *data, size_t size, std::string *error) {
	auto fail = [&](const std::string &why) -> std::unique_ptr<GestureModel> {
		*error = why;
		return nullptr;
	};
	if (size == 0) {
		return fail("the model file is empty");
	}
	std::string problem;
	if (!onnxruntime(&problem)) {
		return fail(problem);
	}
	try {
		auto s = std::make_unique<Session>();
		Ort::SessionOptions options;
		// A model of a few thousand weights: threads would cost more than they save, and spinning
		// ones would burn a core the game needs.
		options.SetIntraOpNumThreads(1);
		options.SetInterOpNumThreads(1);
		options.AddConfigEntry("session.intra_op.allow_spinning", "0");
		options.SetGraphOptimizationLevel(GraphOptimizationLevel::ORT_ENABLE_ALL);
		s->session = Ort::Session(environment(), data, size, options);

		Ort::AllocatorWithDefaultOptions allocator;
		if (s->session.GetInputCount() != 2 || s->session.GetOutputCount() != 2) {
			return fail("a Cadenza model has two inputs (features, state) and two outputs (joints, state_out)");
		}
		auto tensor_shape = [&](bool input, const char *name) -> std::optional<std::vector<int64_t>> {
			const size_t count = input ? s->session.GetInputCount() : s->session.GetOutputCount();
			for (size_t i = 0; i < count; ++i) {
				const auto found = input ? s->session.GetInputNameAllocated(i, allocator)
										 : s->session.GetOutputNameAllocated(i, allocator);
				if (std::strcmp(found.get(), name) != 0) {
					continue;
				}
				const Ort::TypeInfo type = input ? s->session.GetInputTypeInfo(i) : s->session.GetOutputTypeInfo(i);
				if (type.GetONNXType() != ONNX_TYPE_TENSOR ||
						type.GetTensorTypeAndShapeInfo().GetElementType() != ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT) {
					return std::vector<int64_t>{};
				}
				return type.GetTensorTypeAndShapeInfo().GetShape();
			}
			return std::nullopt;
		};
		const auto features_shape = tensor_shape(true, "features"), state_shape = tensor_shape(true, "state");
		const auto joints_shape = tensor_shape(false, "joints"), state_out_shape = tensor_shape(false, "state_out");
		if (!features_shape || !state_shape || !joints_shape || !state_out_shape) {
			return fail("a Cadenza model's inputs are named features and state, its outputs joints and state_out");
		}
		auto fixed_row = [](const std::vector<int64_t> &shape) {
			return shape.size() == 2 && shape[0] == 1 && shape[1] > 0;
		};
		if (!fixed_row(*features_shape) || !fixed_row(*state_shape) || !fixed_row(*joints_shape) ||
				!fixed_row(*state_out_shape)) {
			return fail("every input and output is a float32 tensor of shape [1, N] with a fixed N (features " +
						shape_text(*features_shape) + ", state " + shape_text(*state_shape) + ", joints " +
						shape_text(*joints_shape) + ", state_out " + shape_text(*state_out_shape) + ")");
		}
		if ((*joints_shape)[1] != output_size) {
			return fail("joints must be [1, 42] (14 joints, x y z), not " + shape_text(*joints_shape));
		}
		if ((*state_shape)[1] != (*state_out_shape)[1]) {
			return fail("state " + shape_text(*state_shape) + " and state_out " + shape_text(*state_out_shape) +
						" must have the same size");
		}

		const Ort::ModelMetadata metadata = s->session.GetModelMetadata();
		auto meta = [&](const char *key) -> std::optional<std::string> {
			auto value = metadata.LookupCustomMetadataMapAllocated(key, allocator);
			return value ? std::optional<std::string>(value.get()) : std::nullopt;
		};
		for (const char *key : {"cadenza.format", "cadenza.schema_version", "cadenza.channels", "cadenza.frame_rate",
					 "cadenza.joints", "cadenza.rest_pose"}) {
			if (!meta(key)) {
				return fail(std::string("the model has no ") + key + " metadata (see models/FORMAT.md)");
			}
		}
		if (text::parse_number<double>(*meta("cadenza.format")) != format_version) {
			return fail("model format " + *meta("cadenza.format") + " is not supported (this is format " +
						std::to_string(format_version) + ")");
		}
		if (text::parse_number<double>(*meta("cadenza.schema_version")) != features::schema_version) {
			return fail("the model was trained on feature schema " + *meta("cadenza.schema_version") +
						"; this engine computes schema " + std::to_string(features::schema_version));
		}
		ModelInfo info;
		info.name = meta("cadenza.name").value_or("unnamed");
		info.description = meta("cadenza.description").value_or("");
		info.licence = meta("cadenza.licence").value_or("");
		const auto rate = text::parse_number<double>(*meta("cadenza.frame_rate"));
		if (!rate || *rate < 1 || *rate > 1000 || *rate != std::floor(*rate)) {
			return fail("cadenza.frame_rate '" + *meta("cadenza.frame_rate") + "' is not a whole number of frames/s");
		}
		info.frame_rate = static_cast<int>(*rate);
		const std::string channel_list = *meta("cadenza.channels");
		for (const std::string_view name : split(channel_list, ',')) {
			const auto channel = features::find_channel(name);
			if (!channel) {
				return fail("the model reads a feature channel '" + std::string(name) + "' that feature schema " +
							std::to_string(features::schema_version) + " does not have");
			}
			info.channels.push_back(*channel);
		}
		if (static_cast<int64_t>(info.channels.size()) != (*features_shape)[1]) {
			return fail("cadenza.channels names " + std::to_string(info.channels.size()) +
						" channels but features is " + shape_text(*features_shape));
		}
		const std::string joint_list = *meta("cadenza.joints");
		const auto joint_names = split(joint_list, ',');
		bool canonical = joint_names.size() == body::joint_count;
		for (size_t j = 0; canonical && j < joint_names.size(); ++j) {
			canonical = joint_names[j] == body::joints()[j].name;
		}
		if (!canonical) {
			return fail("cadenza.joints must list the 14 canonical joints in order (Hips, Spine, ... RightHand)");
		}
		const std::string rest_list = *meta("cadenza.rest_pose");
		const auto rest = split(rest_list, ',');
		if (rest.size() != output_size) {
			return fail("cadenza.rest_pose has " + std::to_string(rest.size()) + " numbers, not 42");
		}
		for (size_t i = 0; i < rest.size(); ++i) {
			const auto value = text::parse_number<double>(rest[i]);
			if (!value) {
				return fail("cadenza.rest_pose number " + std::to_string(i + 1) + " ('" + std::string(rest[i]) +
							"') is not a finite number");
			}
			float *joint = &info.rest_pose[i / 3].x;
			joint[i % 3] = static_cast<float>(*value);
		}
		info.state_size = static_cast<int>((*state_shape)[1]);

		s->features.assign(info.channels.size(), 0.0f);
		s->state.assign(static_cast<size_t>(info.state_size), 0.0f);
		s->next_state.assign(static_cast<size_t>(info.state_size), 0.0f);
		s->joints.assign(output_size, 0.0f);
		auto over = [&](std::vector<float> &buffer) {
			const std::array<int64_t, 2> shape = {1, static_cast<int64_t>(buffer.size())};
			return Ort::Value::CreateTensor<float>(s->memory, buffer.data(), buffer.size(), shape.data(), shape.size());
		};
		s->values.push_back(over(s->features));
		s->values.push_back(over(s->state));
		s->values.push_back(over(s->joints));
		s->values.push_back(over(s->next_state));
		s->binding = Ort::IoBinding(s->session);
		s->binding.BindInput("features", s->values[0]);
		s->binding.BindInput("state", s->values[1]);
		s->binding.BindOutput("joints", s->values[2]);
		s->binding.BindOutput("state_out", s->values[3]);
		return std::unique_ptr<GestureModel>(new GestureModel(std::move(s), std::move(info)));
	} catch (const Ort::Exception &e) {
		return fail(std::string("not a model onnxruntime can run: ") + e.what());
	}
}

void GestureModel::reset() {
	std::fill(session_->state.begin(), session_->state.end(), 0.0f);
	joints_ = info_.rest_pose;
	failure_.clear();
}

const JointPositions &GestureModel::step(const features::Frame &frame) {
	Session &s = *session_;
	for (size_t i = 0; i < info_.channels.size(); ++i) {
		const float value = frame[info_.channels[i]];
		s.features[i] = std::isfinite(value) ? value : 0.0f;
	}
	try {
		s.session.Run(s.run_options, s.binding);
	} catch (const Ort::Exception &e) {
		if (failure_.empty()) {
			failure_ = e.what(); // assigned once: a failing model is not run into the ground
		}
		joints_ = info_.rest_pose;
		return joints_;
	}
	bool finite = true;
	for (const float value : s.joints) {
		finite = finite && std::isfinite(value);
	}
	for (const float value : s.next_state) {
		finite = finite && std::isfinite(value);
	}
	if (!finite) {
		if (failure_.empty()) {
			failure_ = "the model predicted a value that is not a finite number";
		}
		joints_ = info_.rest_pose;
		return joints_;
	}
	std::copy(s.next_state.begin(), s.next_state.end(), s.state.begin());
	for (size_t j = 0; j < joints_.size(); ++j) {
		joints_[j] = {s.joints[3 * j], s.joints[3 * j + 1], s.joints[3 * j + 2]};
	}
	return joints_;
}

gestures::BodyOffsets learned_offsets(const ModelInfo &info, const JointPositions &joints) {
	return gestures::BodyOffsets::from_rotations(body::pose_rotations(info.rest_pose, joints));
}

} // namespace cadenza::model
