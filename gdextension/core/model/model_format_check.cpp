#include "core/model/model_format_check.h"

#include "core/text/parse.h"

#define ORT_API_MANUAL_INIT
#include <onnxruntime_cxx_api.h>
#undef ORT_API_MANUAL_INIT

#include <cmath>
#include <cstring>
#include <optional>
#include <string_view>
#include <vector>

namespace cadenza::model {

namespace {

constexpr int format_version = 2;
// Far above any model's state (the shipped ones carry 138 and 212 numbers), far below what a
// hostile file could make the runtime allocate per character.
constexpr int64_t largest_state = 1 << 16;
// cadenza.frame_rate: a whole number of frames a second in this range.
constexpr double lowest_frame_rate = 1, highest_frame_rate = 1000;

// The parts of a list between `separator`s, each trimmed.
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

// A tensor shape as "[N, 42]", N for a symbolic dimension.
std::string shape_text(const std::vector<int64_t> &shape) {
	std::string text = "[";
	for (size_t i = 0; i < shape.size(); ++i) {
		text += (i ? ", " : "") + (shape[i] < 0 ? std::string("N") : std::to_string(shape[i]));
	}
	return text + "]";
}

// A session's custom metadata, looked up by key; nullopt for a key the file does not have.
class Metadata {
public:
	explicit Metadata(const Ort::Session &session) : metadata_(session.GetModelMetadata()) {}

	std::optional<std::string> operator()(const char *key) const {
		auto value = metadata_.LookupCustomMetadataMapAllocated(key, allocator_);
		return value ? std::optional<std::string>(value.get()) : std::nullopt;
	}

private:
	Ort::ModelMetadata metadata_;
	mutable Ort::AllocatorWithDefaultOptions allocator_;
};

// The required keys, then the format and schema versions; why not, or "" if the file passes.
std::string check_metadata(const Metadata &meta) {
	for (const char *key : {"cadenza.format", "cadenza.schema_version", "cadenza.channels", "cadenza.frame_rate",
				 "cadenza.joints", "cadenza.rest_pose"}) {
		if (!meta(key)) {
			return std::string("the model has no ") + key + " metadata (see models/FORMAT.md)";
		}
	}
	if (text::parse_number<double>(*meta("cadenza.format")) != format_version) {
		return "model format " + *meta("cadenza.format") + " is not supported (this is format " +
			   std::to_string(format_version) +
			   ", with a batch dimension: export the model again with python3 -m training.onnx_export)";
	}
	if (text::parse_number<double>(*meta("cadenza.schema_version")) != features::schema_version) {
		return "the model was trained on feature schema " + *meta("cadenza.schema_version") +
			   "; this engine computes schema " + std::to_string(features::schema_version);
	}
	return "";
}

// The shape of the input or output called `name`: empty if it is no float tensor, nullopt if there is none.
std::optional<std::vector<int64_t>> tensor_shape(const Ort::Session &session, bool input, const char *name) {
	Ort::AllocatorWithDefaultOptions allocator;
	const size_t count = input ? session.GetInputCount() : session.GetOutputCount();
	for (size_t i = 0; i < count; ++i) {
		const auto found =
				input ? session.GetInputNameAllocated(i, allocator) : session.GetOutputNameAllocated(i, allocator);
		if (std::strcmp(found.get(), name) != 0) {
			continue;
		}
		const Ort::TypeInfo type = input ? session.GetInputTypeInfo(i) : session.GetOutputTypeInfo(i);
		if (type.GetONNXType() != ONNX_TYPE_TENSOR ||
				type.GetTensorTypeAndShapeInfo().GetElementType() != ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT) {
			return std::vector<int64_t>{};
		}
		return type.GetTensorTypeAndShapeInfo().GetShape();
	}
	return std::nullopt;
}

// The shapes of a model's two inputs and two outputs, each [N, k] once checked.
struct Shapes {
	std::vector<int64_t> features, state, joints, state_out;
};

// The inputs' and outputs' count, names, types and shapes; why not, or "" with `shapes` filled.
std::string check_shapes(const Ort::Session &session, Shapes *shapes) {
	if (session.GetInputCount() != 2 || session.GetOutputCount() != 2) {
		return "a Cadenza model has two inputs (features, state) and two outputs (joints, state_out)";
	}
	const auto features_shape = tensor_shape(session, true, "features"),
			   state_shape = tensor_shape(session, true, "state");
	const auto joints_shape = tensor_shape(session, false, "joints"),
			   state_out_shape = tensor_shape(session, false, "state_out");
	if (!features_shape || !state_shape || !joints_shape || !state_out_shape) {
		return "a Cadenza model's inputs are named features and state, its outputs joints and state_out";
	}
	// onnxruntime reports a symbolic dimension as -1.
	auto batched_row = [](const std::vector<int64_t> &shape) {
		return shape.size() == 2 && shape[0] < 0 && shape[1] > 0;
	};
	if (!batched_row(*features_shape) || !batched_row(*state_shape) || !batched_row(*joints_shape) ||
			!batched_row(*state_out_shape)) {
		return "every input and output is a float32 tensor of shape [N, k], a symbolic batch dimension N "
			   "and a fixed k (features " +
			   shape_text(*features_shape) + ", state " + shape_text(*state_shape) + ", joints " +
			   shape_text(*joints_shape) + ", state_out " + shape_text(*state_out_shape) + ")";
	}
	if ((*joints_shape)[1] != joint_coordinates) {
		return "joints must be [N, 42] (14 joints, x y z), not " + shape_text(*joints_shape);
	}
	if ((*state_shape)[1] != (*state_out_shape)[1]) {
		return "state " + shape_text(*state_shape) + " and state_out " + shape_text(*state_out_shape) +
			   " must have the same size";
	}
	if ((*state_shape)[1] > largest_state) {
		return "state " + shape_text(*state_shape) + " is larger than this runtime carries (" +
			   std::to_string(largest_state) + " numbers)";
	}
	*shapes = {*features_shape, *state_shape, *joints_shape, *state_out_shape};
	return "";
}

// The feature channels cadenza.channels names, one per column of features; why not, or "".
std::string read_channels(const Metadata &meta, const Shapes &shapes, ModelInfo *info) {
	const std::string channel_list = *meta("cadenza.channels");
	for (const std::string_view name : split(channel_list, ',')) {
		const auto channel = features::find_channel(name);
		if (!channel) {
			return "the model reads a feature channel '" + std::string(name) + "' that feature schema " +
				   std::to_string(features::schema_version) + " does not have";
		}
		info->channels.push_back(*channel);
	}
	if (static_cast<int64_t>(info->channels.size()) != shapes.features[1]) {
		return "cadenza.channels names " + std::to_string(info->channels.size()) + " channels but features is " +
			   shape_text(shapes.features);
	}
	return "";
}

// cadenza.rest_pose: 42 finite numbers, each within the joint bound; why not, or "".
std::string read_rest_pose(const Metadata &meta, ModelInfo *info) {
	const std::string rest_list = *meta("cadenza.rest_pose");
	const auto rest = split(rest_list, ',');
	if (rest.size() != joint_coordinates) {
		return "cadenza.rest_pose has " + std::to_string(rest.size()) + " numbers, not 42";
	}
	for (size_t i = 0; i < rest.size(); ++i) {
		const auto value = text::parse_number<double>(rest[i]);
		if (!value) {
			return "cadenza.rest_pose number " + std::to_string(i + 1) + " ('" + std::string(rest[i]) +
				   "') is not a finite number";
		}
		// The bound its predictions are held to: beyond it, it is no body (and its bones overflow).
		if (std::abs(*value) > GestureModel::joint_bound) {
			return "cadenza.rest_pose number " + std::to_string(i + 1) + " ('" + std::string(rest[i]) +
				   "') is more than " + std::to_string(static_cast<int>(GestureModel::joint_bound)) +
				   " m from the hips";
		}
		float *joint = &info->rest_pose[i / 3].x;
		joint[i % 3] = static_cast<float>(*value);
	}
	return "";
}

// The model's description from its metadata, checked against its shapes; why not, or "" with `info` filled.
std::string read_info(const Metadata &meta, const Shapes &shapes, ModelInfo *info) {
	info->name = meta("cadenza.name").value_or("unnamed");
	info->description = meta("cadenza.description").value_or("");
	info->licence = meta("cadenza.licence").value_or("");
	const auto rate = text::parse_number<double>(*meta("cadenza.frame_rate"));
	if (!rate || *rate < lowest_frame_rate || *rate > highest_frame_rate || *rate != std::floor(*rate)) {
		return "cadenza.frame_rate '" + *meta("cadenza.frame_rate") + "' is not a whole number of frames/s";
	}
	info->frame_rate = static_cast<int>(*rate);
	if (std::string why = read_channels(meta, shapes, info); !why.empty()) {
		return why;
	}
	const std::string joint_list = *meta("cadenza.joints");
	const auto joint_names = split(joint_list, ',');
	bool canonical = joint_names.size() == body::joint_count;
	for (size_t j = 0; canonical && j < joint_names.size(); ++j) {
		canonical = joint_names[j] == body::joints()[j].name;
	}
	if (!canonical) {
		return "cadenza.joints must list the 14 canonical joints in order (Hips, Spine, ... RightHand)";
	}
	if (std::string why = read_rest_pose(meta, info); !why.empty()) {
		return why;
	}
	info->state_size = static_cast<int>(shapes.state[1]);
	return "";
}

} // namespace

std::string check_model_format(const Ort::Session &session, ModelInfo *info) {
	// The version first: a file of another version breaks the rules below for that reason.
	const Metadata meta(session);
	if (std::string why = check_metadata(meta); !why.empty()) {
		return why;
	}
	Shapes shapes;
	if (std::string why = check_shapes(session, &shapes); !why.empty()) {
		return why;
	}
	return read_info(meta, shapes, info);
}

} // namespace cadenza::model
