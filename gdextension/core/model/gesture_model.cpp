#include "core/model/gesture_model.h"

#include "core/body/pose_rotations.h"
#include "core/model/onnxruntime_library.h"
#include "core/text/parse.h"
#include "core/util/shared_registry.h"

#define ORT_API_MANUAL_INIT
#include <onnxruntime_cxx_api.h>
#undef ORT_API_MANUAL_INIT

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <string_view>
#include <tuple>
#include <utility>

namespace cadenza::model {

namespace {

constexpr int format_version = 2;
constexpr int output_size = 3 * body::joint_count;
// Far above any model's state (the shipped ones carry 138 and 212 numbers), far below what a
// hostile file could make the runtime allocate per character.
constexpr int64_t largest_state = 1 << 16;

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

// A tensor shape as "[N, 42]", N for a symbolic dimension.
std::string shape_text(const std::vector<int64_t> &shape) {
	std::string text = "[";
	for (size_t i = 0; i < shape.size(); ++i) {
		text += (i ? ", " : "") + (shape[i] < 0 ? std::string("N") : std::to_string(shape[i]));
	}
	return text + "]";
}

// A model file's onnxruntime session, checked: one per distinct file in the process, shared by every
// GestureModel of it (onnxruntime's Run may be called from several threads at once).
struct Loaded {
	Ort::Session session{nullptr};
	ModelInfo info;
	std::string bytes;
};

} // namespace

struct GestureModel::Session {
	std::shared_ptr<Loaded> loaded;
	Ort::MemoryInfo memory = Ort::MemoryInfo::CreateCpu(OrtArenaAllocator, OrtMemTypeDefault);
	Ort::RunOptions run_options;
	// One row per character of a batch, for up to `rows` characters.
	size_t rows = 0;
	std::vector<float> features, state, joints, next_state;
	// For a batch of n: bindings[n - 1] binds features, state, joints and state_out over the first
	// n rows, so a run finds its tensors made and bound. (A run by names over the same tensors
	// measured the same to within noise, 0.1-0.2 us.)
	std::vector<Ort::Value> values; // what the bindings read and write
	std::vector<Ort::IoBinding> bindings;

	void make_rows(size_t count, size_t feature_size, size_t state_size) {
		rows = count;
		features.assign(rows * feature_size, 0.0f);
		state.assign(rows * state_size, 0.0f);
		joints.assign(rows * output_size, 0.0f);
		next_state.assign(rows * state_size, 0.0f);
		bindings.clear();
		values.clear();
		for (size_t n = 1; n <= rows; ++n) {
			Ort::IoBinding &binding = bindings.emplace_back(loaded->session);
			for (auto [name, buffer, width, input] : {std::tuple{"features", &features, feature_size, true},
						 {"state", &state, state_size, true}, {"joints", &joints, size_t{output_size}, false},
						 {"state_out", &next_state, state_size, false}}) {
				const std::array<int64_t, 2> shape = {static_cast<int64_t>(n), static_cast<int64_t>(width)};
				values.push_back(
						Ort::Value::CreateTensor<float>(memory, buffer->data(), n * width, shape.data(), shape.size()));
				if (input) {
					binding.BindInput(name, values.back());
				} else {
					binding.BindOutput(name, values.back());
				}
			}
		}
	}
};

GestureModel::GestureModel(std::unique_ptr<Session> session, ModelInfo info) :
		session_(std::move(session)), info_(std::move(info)) {
	set_characters(1);
}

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

namespace {

// The session's options, then the session: onnxruntime throws if the bytes are no model it can run.
Ort::Session create_session(const void *data, size_t size) {
	Ort::SessionOptions options;
	// A model of a few thousand weights: threads would cost more than they save, and spinning
	// ones would burn a core the game needs.
	options.SetIntraOpNumThreads(1);
	options.SetInterOpNumThreads(1);
	options.AddConfigEntry("session.intra_op.allow_spinning", "0");
	options.AddConfigEntry("session.inter_op.allow_spinning", "0");
	options.SetGraphOptimizationLevel(GraphOptimizationLevel::ORT_ENABLE_ALL);
	return Ort::Session(environment(), data, size, options);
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
	if ((*joints_shape)[1] != output_size) {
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
	if (rest.size() != output_size) {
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
	if (!rate || *rate < 1 || *rate > 1000 || *rate != std::floor(*rate)) {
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

// Makes and checks a session for a model file's bytes; null (with why in `error`) if it breaks a rule.
std::shared_ptr<Loaded> open_session(const void *data, size_t size, std::string *error) {
	auto fail = [&](const std::string &why) -> std::shared_ptr<Loaded> {
		*error = why;
		return nullptr;
	};
	try {
		auto s = std::make_shared<Loaded>();
		s->session = create_session(data, size);
		// The version first: a file of another version breaks the rules below for that reason.
		const Metadata meta(s->session);
		if (std::string why = check_metadata(meta); !why.empty()) {
			return fail(why);
		}
		Shapes shapes;
		if (std::string why = check_shapes(s->session, &shapes); !why.empty()) {
			return fail(why);
		}
		ModelInfo info;
		if (std::string why = read_info(meta, shapes, &info); !why.empty()) {
			return fail(why);
		}
		s->info = std::move(info);
		s->bytes.assign(static_cast<const char *>(data), size);
		return s;
	} catch (const Ort::Exception &e) {
		return fail(std::string("not a model onnxruntime can run: ") + e.what());
	}
}

} // namespace

std::unique_ptr<GestureModel> GestureModel::load_memory(const void *data, size_t size, std::string *error) {
	if (size == 0) {
		*error = "the model file is empty";
		return nullptr;
	}
	if (!onnxruntime(error)) {
		return nullptr;
	}
	// Loading a session takes milliseconds; a file loaded before (another character's) takes none.
	// Files are filed by their bytes' hash and told apart by the bytes themselves.
	static util::SharedRegistry<size_t, Loaded> loaded_files;
	const std::string_view bytes(static_cast<const char *>(data), size);
	const auto same_file = [&](const Loaded &file) { return file.bytes == bytes; };
	const std::shared_ptr<Loaded> loaded = loaded_files.get(
			std::hash<std::string_view>{}(bytes), same_file, [&] { return open_session(data, size, error); });
	if (!loaded) {
		return nullptr;
	}
	auto session = std::make_unique<Session>();
	session->loaded = loaded;
	return std::unique_ptr<GestureModel>(new GestureModel(std::move(session), loaded->info));
}

const std::string &GestureModel::bytes() const {
	return session_->loaded->bytes;
}

void GestureModel::set_characters(int count) {
	const auto state_size = static_cast<size_t>(info_.state_size);
	states_.resize(static_cast<size_t>(count) * state_size, 0.0f);
	joints_.resize(static_cast<size_t>(count), info_.rest_pose);
	failures_.resize(static_cast<size_t>(count));
	if (session_->rows < static_cast<size_t>(count)) {
		session_->make_rows(static_cast<size_t>(count), info_.channels.size(), state_size);
	}
}

void GestureModel::reset(int character) {
	const auto state_size = static_cast<size_t>(info_.state_size);
	std::fill_n(
			states_.begin() + static_cast<ptrdiff_t>(static_cast<size_t>(character) * state_size), state_size, 0.0f);
	joints_[static_cast<size_t>(character)] = info_.rest_pose;
	failures_[static_cast<size_t>(character)].clear();
}

void GestureModel::reset() {
	for (int c = 0; c < characters(); ++c) {
		reset(c);
	}
}

void GestureModel::step(std::span<const int> characters, std::span<const features::Frame *const> frames) {
	Session &s = *session_;
	const size_t count = std::min(characters.size(), frames.size());
	if (count == 0) {
		return;
	}
	const size_t feature_size = info_.channels.size(), state_size = static_cast<size_t>(info_.state_size);
	for (size_t k = 0; k < count; ++k) {
		float *row = &s.features[k * feature_size];
		for (size_t i = 0; i < feature_size; ++i) {
			const float value = (*frames[k])[info_.channels[i]];
			row[i] = std::isfinite(value) ? value : 0.0f;
		}
		std::copy_n(&states_[static_cast<size_t>(characters[k]) * state_size], state_size, &s.state[k * state_size]);
	}
	// The recovery rule of models/FORMAT.md: the rest pose, and the state of a new performance.
	auto start_over = [&](int character, const char *why) {
		reset(character);
		failures_[static_cast<size_t>(character)] = why;
	};
	try {
		s.loaded->session.Run(s.run_options, s.bindings[count - 1]);
	} catch (const Ort::Exception &e) {
		for (size_t k = 0; k < count; ++k) {
			start_over(characters[k], e.what());
		}
		return;
	}
	for (size_t k = 0; k < count; ++k) {
		const float *joints = &s.joints[k * output_size], *state = &s.next_state[k * state_size];
		bool sound = true;
		for (size_t i = 0; i < output_size; ++i) {
			sound = sound && std::isfinite(joints[i]) && std::abs(joints[i]) <= joint_bound;
		}
		for (size_t i = 0; i < state_size; ++i) {
			sound = sound && std::isfinite(state[i]);
		}
		const int character = characters[k];
		if (!sound) {
			start_over(character, "the model predicted a value that is not a finite number within its bounds");
			continue;
		}
		std::copy_n(state, state_size, &states_[static_cast<size_t>(character) * state_size]);
		JointPositions &out = joints_[static_cast<size_t>(character)];
		for (size_t j = 0; j < out.size(); ++j) {
			out[j] = {joints[3 * j], joints[3 * j + 1], joints[3 * j + 2]};
		}
	}
}

const JointPositions &GestureModel::step(const features::Frame &frame) {
	const int character = 0;
	const features::Frame *frames[] = {&frame};
	step(std::span(&character, 1), frames);
	return joints_[0];
}

gestures::BodyOffsets learned_offsets(const ModelInfo &info, const JointPositions &joints) {
	return gestures::BodyOffsets::from_rotations(body::pose_rotations(info.rest_pose, joints));
}

} // namespace cadenza::model
