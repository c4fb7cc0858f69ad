#include "core/model/gesture_model.h"

#include "core/body/pose_rotations.h"
#include "core/model/model_format_check.h"
#include "core/model/onnxruntime_library.h"
#include "core/util/shared_registry.h"

#define ORT_API_MANUAL_INIT
#include <onnxruntime_cxx_api.h>
#undef ORT_API_MANUAL_INIT

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <string_view>
#include <tuple>
#include <utility>

namespace cadenza::model {

namespace {

Ort::Env &environment() {
	// One per process, made on first use; onnxruntime's own messages only when they are errors.
	static Ort::Env env(ORT_LOGGING_LEVEL_ERROR, "cadenza");
	return env;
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
		joints.assign(rows * joint_coordinates, 0.0f);
		next_state.assign(rows * state_size, 0.0f);
		bindings.clear();
		values.clear();
		for (size_t n = 1; n <= rows; ++n) {
			Ort::IoBinding &binding = bindings.emplace_back(loaded->session);
			for (auto [name, buffer, width, input] : {std::tuple{"features", &features, feature_size, true},
						 {"state", &state, state_size, true}, {"joints", &joints, size_t{joint_coordinates}, false},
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

// Makes and checks a session for a model file's bytes; null (with why in `error`) if it breaks a rule.
std::shared_ptr<Loaded> open_session(const void *data, size_t size, std::string *error) {
	auto fail = [&](const std::string &why) -> std::shared_ptr<Loaded> {
		*error = why;
		return nullptr;
	};
	try {
		auto s = std::make_shared<Loaded>();
		s->session = create_session(data, size);
		if (std::string why = check_model_format(s->session, &s->info); !why.empty()) {
			return fail(why);
		}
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
		const float *joints = &s.joints[k * joint_coordinates], *state = &s.next_state[k * state_size];
		bool sound = true;
		for (size_t i = 0; i < joint_coordinates; ++i) {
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
