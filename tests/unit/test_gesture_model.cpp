// The learned model's runtime on the tiny ONNX models of data/models/ (made by
// make_test_models.py, with known arithmetic), run by the real onnxruntime.
#include "allocation_counter.h"
#include "core/model/gesture_model.h"
#include "core/model/model_worker.h"
#include "gesture_test_music.h"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

using namespace cadenza;
using features::Channel;
using model::GestureModel;
using model::JointPositions;

namespace {

// The tests run from the repository root; __FILE__ is relative to it.
std::string model_path(const char *name) {
	return (std::filesystem::path(__FILE__).parent_path() / "data" / "models" / name).string();
}

std::string shipped_model(const char *name) {
	return (std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "models" / name).string();
}

std::unique_ptr<GestureModel> load(const std::string &path) {
	std::string error;
	auto model = GestureModel::load_file(path, &error);
	REQUIRE_MESSAGE(model, error);
	return model;
}

std::string refusal(const char *name) {
	std::string error;
	CHECK_FALSE(GestureModel::load_file(model_path(name), &error));
	return error;
}

// What linear.onnx computes on its first frame: joints = rest + [rms, beat] x W, with the script's
// W[i][k] = sin(42 i + k) / 10 and rest, both rounded as it rounds them.
float expected_joint(int k, float rms, float beat) {
	auto weight = [](int i, int k) {
		return static_cast<float>(std::round(std::sin(42.0 * i + k) / 10.0 * 1e3) / 1e3);
	};
	const float rest = std::round((-0.5f + static_cast<float>(k) / 41.0f) * 1e4f) / 1e4f;
	return rest + rms * weight(0, k) + beat * weight(1, k);
}

} // namespace

TEST_CASE("a model that follows the format loads, declares itself and computes what it says") {
	std::string error;
	auto model = GestureModel::load_file(model_path("linear.onnx"), &error);
	REQUIRE_MESSAGE(model, error);
	const model::ModelInfo &info = model->info();
	CHECK(info.name == "linear");
	CHECK(info.frame_rate == 100);
	CHECK(info.state_size == 3);
	REQUIRE(info.channels.size() == 2);
	CHECK(info.channels[0] == Channel::Rms);
	CHECK(info.channels[1] == Channel::Beat);
	CHECK(info.rest_pose[0].x == doctest::Approx(-0.5f));
	CHECK(info.rest_pose[13].z == doctest::Approx(0.5f));

	features::Frame frame;
	frame[Channel::Rms] = 0.25f;
	frame[Channel::Beat] = 1.0f;
	frame[Channel::Pitch] = 60.0f; // not the model's: must not matter
	const auto &joints = model->step(frame);
	for (int k = 0; k < 42; ++k) {
		const float *joint = &joints[static_cast<size_t>(k / 3)].x;
		CHECK(joint[k % 3] == doctest::Approx(expected_joint(k, 0.25f, 1.0f)).epsilon(1e-5));
	}
	CHECK(model->failure().empty());
}

TEST_CASE("the recurrent state is carried from step to step and cleared by reset") {
	// linear.onnx adds sum(state) / 10 to every joint and feeds [rms, beat, 1] + state / 2 back.
	std::string error;
	auto model = GestureModel::load_file(model_path("linear.onnx"), &error);
	REQUIRE(model);
	features::Frame frame;
	frame[Channel::Rms] = 0.2f;
	frame[Channel::Beat] = 1.0f;
	const float first = model->step(frame)[3].y;
	CHECK(first == doctest::Approx(expected_joint(10, 0.2f, 1.0f)));
	const float second = model->step(frame)[3].y;
	CHECK(second - first == doctest::Approx(0.1f * (0.2f + 1.0f + 1.0f)).epsilon(1e-4));
	const float third = model->step(frame)[3].y;
	CHECK(third - first == doctest::Approx(0.1f * 1.5f * 2.2f).epsilon(1e-4));
	model->reset();
	CHECK(model->step(frame)[3].y == first);
}

TEST_CASE("a non-finite feature is read as 0") {
	std::string error;
	auto model = GestureModel::load_file(model_path("linear.onnx"), &error);
	REQUIRE(model);
	features::Frame frame;
	frame[Channel::Rms] = std::numeric_limits<float>::quiet_NaN();
	frame[Channel::Beat] = 1.0f;
	CHECK(model->step(frame)[0].x == doctest::Approx(expected_joint(0, 0.0f, 1.0f)));
}

TEST_CASE("the worker runs the model off the caller's thread; push, take and reset do not allocate") {
	std::string error;
	auto loaded = GestureModel::load_file(model_path("linear.onnx"), &error);
	REQUIRE(loaded);
	model::ModelWorker worker(std::move(loaded));
	features::Frame frame;
	frame[Channel::Rms] = 0.2f;
	frame[Channel::Beat] = 1.0f;
	model::Prediction prediction;
	auto wait_for = [&](int64_t index) {
		for (int spin = 0; spin < 2000000; ++spin) {
			if (worker.take(index, &prediction) && prediction.frame_index == index) {
				return true;
			}
			std::this_thread::yield();
		}
		return false;
	};
	frame.index = 0;
	REQUIRE(worker.push(frame));
	REQUIRE(wait_for(0));
	const float first = prediction.joints[3].y;
	frame.index = 1;
	REQUIRE(worker.push(frame));
	REQUIRE(wait_for(1));
	CHECK(prediction.joints[3].y - first == doctest::Approx(0.22f).epsilon(1e-3)); // the state was carried
	worker.reset();
	frame.index = 2;
	REQUIRE(worker.push(frame));
	REQUIRE(wait_for(2));
	CHECK(prediction.joints[3].y == first); // reset before frame 2
	// The worker's runs allocate (the test above); this thread's calls must not: counted while the
	// worker is idle, so whatever is counted was this thread's.
	const long idle = test::allocations();
	for (int k = 0; k < 100; ++k) {
		worker.take(k, &prediction);
		worker.reset();
	}
	CHECK(test::allocations() == idle);
	CHECK_FALSE(worker.failed());
}

TEST_CASE("the worker's predictions are taken in order, by frame; those from before a reset never") {
	model::ModelWorker worker(load(model_path("linear.onnx")));
	features::Frame frame;
	frame[Channel::Rms] = 0.2f;
	frame[Channel::Beat] = 1.0f;
	for (int k = 0; k < 10; ++k) {
		frame.index = k;
		REQUIRE(worker.push(frame));
	}
	model::Prediction prediction;
	auto taken = [&](int64_t up_to, int64_t index) {
		for (int spin = 0; spin < 2000000; ++spin) {
			if (worker.take(up_to, &prediction) && prediction.frame_index == index) {
				return true;
			}
			std::this_thread::yield();
		}
		return false;
	};
	REQUIRE(taken(4, 4)); // the newest up to frame 4, never a later one
	CHECK_FALSE(worker.take(4, &prediction));
	worker.reset(); // frames 5 to 9 were of the performance before
	frame.index = 0;
	REQUIRE(worker.push(frame));
	REQUIRE(taken(100, 0));
	CHECK(prediction.joints == load(model_path("linear.onnx"))->step(frame)); // from the rest state
	CHECK_FALSE(worker.take(100, &prediction));
}

TEST_CASE("the worker drops frames rather than block when it is far behind, and reports failure") {
	std::string error;
	auto loaded = GestureModel::load_file(model_path("poisoned.onnx"), &error);
	REQUIRE(loaded);
	model::ModelWorker worker(std::move(loaded));
	features::Frame frame;
	frame[Channel::Rms] = 1.0f;
	int accepted = 0;
	for (int k = 0; k < 10000; ++k) {
		frame.index = k;
		accepted += worker.push(frame);
	}
	CHECK(accepted == static_cast<int>(model::ModelWorker::capacity)); // none taken: no room for more
	for (int spin = 0; spin < 2000000 && !worker.failed(); ++spin) {
		std::this_thread::yield();
	}
	REQUIRE(worker.failed());
	CHECK(worker.failure() == "the model predicted a value that is not a finite number within its bounds");
}

TEST_CASE("loads of one file share one session; each has its own characters") {
	auto first = load(model_path("linear.onnx")), second = load(model_path("linear.onnx"));
	auto other = load(model_path("poisoned.onnx"));
	CHECK(&first->bytes() == &second->bytes()); // one loaded file, not two copies
	CHECK(&first->bytes() != &other->bytes());
	features::Frame frame;
	frame[Channel::Rms] = 0.5f;
	const JointPositions at_start = first->step(frame);
	const JointPositions carried = first->step(frame);
	CHECK(carried != at_start);
	CHECK(second->step(frame) == at_start); // its own first frame: the state is not shared
}

TEST_CASE("a model that predicts non-finite values falls back to its rest pose and says so") {
	std::string error;
	auto model = GestureModel::load_file(model_path("poisoned.onnx"), &error);
	REQUIRE_MESSAGE(model, error);
	features::Frame frame;
	frame[Channel::Rms] = 0.5f;
	const auto &joints = model->step(frame);
	CHECK(joints[5].y == model->info().rest_pose[5].y);
	CHECK(model->failure() == "the model predicted a value that is not a finite number within its bounds");
	model->reset();
	CHECK(model->failure().empty());
}

TEST_CASE("a prediction out of bounds gives the rest pose and the state of a new performance") {
	auto model = load(model_path("linear.onnx"));
	auto fresh = load(model_path("linear.onnx"));
	features::Frame wild, calm;
	wild[Channel::Rms] = 1000.0f; // joints move 1000 x W, up to 100 m: far out of bounds
	calm[Channel::Rms] = 0.3f;
	calm[Channel::Beat] = 1.0f;
	model->step(calm);
	CHECK(model->step(wild)[13].z == model->info().rest_pose[13].z);
	CHECK(model->failure() == "the model predicted a value that is not a finite number within its bounds");
	// Had the state been kept, it would hold what the calm frame fed back (and the wild one would
	// have fed 1000); zeroed, the next frame is a first frame.
	CHECK(model->step(calm) == fresh->step(calm));
}

TEST_CASE("a batched step gives every character what it would get alone") {
	for (const std::string &path :
			{model_path("linear.onnx"), shipped_model("default.onnx"), shipped_model("thesis-lstm64-pbr.onnx")}) {
		CAPTURE(path);
		constexpr int characters = 5;
		auto batch = load(path);
		batch->set_characters(characters);
		std::vector<std::unique_ptr<GestureModel>> alone;
		for (int c = 0; c < characters; ++c) {
			alone.push_back(load(path));
		}
		std::mt19937 rng(3);
		std::uniform_real_distribution<float> value(-1.0f, 1.0f);
		std::vector<features::Frame> frames(characters);
		std::vector<const features::Frame *> pointers;
		for (const auto &frame : frames) {
			pointers.push_back(&frame);
		}
		// Every character each step, then a shuffled subset: rows are not characters.
		const std::vector<int> all = {0, 1, 2, 3, 4}, some = {3, 0, 4};
		for (int k = 0; k < 30; ++k) {
			const std::vector<int> &stepped = k % 3 == 2 ? some : all;
			for (auto &frame : frames) {
				for (float &v : frame.values) {
					v = value(rng);
				}
			}
			batch->step(stepped, std::span(pointers).first(stepped.size()));
			for (size_t row = 0; row < stepped.size(); ++row) {
				const int c = stepped[row];
				const JointPositions &expected = alone[static_cast<size_t>(c)]->step(frames[row]);
				for (size_t j = 0; j < expected.size(); ++j) {
					CHECK(batch->joints(c)[j].x == doctest::Approx(expected[j].x).epsilon(1e-6));
					CHECK(batch->joints(c)[j].y == doctest::Approx(expected[j].y).epsilon(1e-6));
					CHECK(batch->joints(c)[j].z == doctest::Approx(expected[j].z).epsilon(1e-6));
				}
				CHECK(batch->failure(c).empty());
			}
		}
	}
}

TEST_CASE("resetting one character leaves the others as they were") {
	auto batch = load(model_path("linear.onnx"));
	batch->set_characters(3);
	auto fresh = load(model_path("linear.onnx")), carried = load(model_path("linear.onnx"));
	features::Frame frame;
	frame[Channel::Rms] = 0.4f;
	frame[Channel::Beat] = 1.0f;
	const std::vector<int> all = {0, 1, 2};
	const std::vector<const features::Frame *> frames(3, &frame);
	for (int k = 0; k < 3; ++k) {
		batch->step(all, frames);
		carried->step(frame);
	}
	batch->reset(1);
	CHECK(batch->joints(1) == batch->info().rest_pose); // the rest pose until the next step
	batch->step(all, frames);
	const JointPositions &next = carried->step(frame);
	CHECK(batch->joints(0) == next);
	CHECK(batch->joints(1) == fresh->step(frame));
	CHECK(batch->joints(2) == next);
	CHECK(batch->joints(0) != batch->joints(1)); // the state matters, so the checks above tell
}

TEST_CASE("characters added later start at the rest pose; those there keep their state") {
	auto batch = load(model_path("linear.onnx"));
	auto carried = load(model_path("linear.onnx")), fresh = load(model_path("linear.onnx"));
	features::Frame frame;
	frame[Channel::Rms] = 0.7f;
	batch->step(frame);
	carried->step(frame);
	batch->set_characters(4);
	CHECK(batch->joints(3) == batch->info().rest_pose);
	const std::vector<int> both = {0, 3};
	const std::vector<const features::Frame *> frames(2, &frame);
	batch->step(both, frames);
	CHECK(batch->joints(0) == carried->step(frame));
	CHECK(batch->joints(3) == fresh->step(frame));
}

TEST_CASE("models that break the format are refused with the rule they break") {
	CHECK(refusal("misnamed.onnx") ==
			"'" + model_path("misnamed.onnx") +
					"': a Cadenza model's inputs are named features and state, its outputs joints and state_out");
	CHECK(refusal("unbatched.onnx").find("a symbolic batch dimension N and a fixed k (features [1, 2], state [N, 3]") !=
			std::string::npos);
	CHECK(refusal("format1.onnx").find("model format 1 is not supported (this is format 2, with a batch dimension") !=
			std::string::npos);
	CHECK(refusal("huge_state.onnx").find("state [N, 1099511627776] is larger than this runtime carries") !=
			std::string::npos);
	CHECK(refusal("short_joints.onnx").find("joints must be [N, 42]") != std::string::npos);
	CHECK(refusal("no_rest_pose.onnx").find("has no cadenza.rest_pose metadata") != std::string::npos);
	CHECK(refusal("unknown_channel.onnx").find("channel 'loudnesss'") != std::string::npos);
	CHECK(refusal("future_schema.onnx")
					.find("trained on feature schema " + std::to_string(features::schema_version + 1)) !=
			std::string::npos);
	CHECK(refusal("shuffled_joints.onnx").find("14 canonical joints in order") != std::string::npos);
	CHECK(refusal("far_rest_pose.onnx").find("cadenza.rest_pose number 1 ('1e30') is more than 4 m from the hips") !=
			std::string::npos);
	CHECK(refusal("missing.onnx").find("cannot open") != std::string::npos);
}

TEST_CASE("corrupt bytes are refused, never crash") {
	std::ifstream in(model_path("linear.onnx"), std::ios::binary);
	const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
	REQUIRE(bytes.size() > 100);
	std::string error;
	CHECK_FALSE(GestureModel::load_memory(bytes.data(), 0, &error));
	CHECK(error == "the model file is empty");
	for (const size_t keep : {size_t{10}, bytes.size() / 2, bytes.size() - 1}) {
		CAPTURE(keep);
		error.clear();
		CHECK_FALSE(GestureModel::load_memory(bytes.data(), keep, &error));
		CHECK(error.find("not a model onnxruntime can run") != std::string::npos);
	}
	std::string flipped = bytes;
	for (size_t i = 0; i < flipped.size(); i += 7) {
		flipped[i] = static_cast<char>(flipped[i] ^ 0x5a);
	}
	error.clear();
	CHECK_FALSE(GestureModel::load_memory(flipped.data(), flipped.size(), &error));
	CHECK_FALSE(error.empty());
}

TEST_CASE("characters that use one model share one batch, each with its own state, joining and leaving") {
	features::Frame frame;
	frame[Channel::Rms] = 0.2f;
	frame[Channel::Beat] = 1.0f;
	auto wait_for = [](model::ModelWorker &worker, int64_t index, model::Prediction *prediction) {
		for (int spin = 0; spin < 2000000; ++spin) {
			if (worker.take(index, prediction) && prediction->frame_index == index) {
				return true;
			}
			std::this_thread::yield();
		}
		return false;
	};
	auto first = std::make_unique<model::ModelWorker>(load(model_path("linear.onnx")));
	model::ModelWorker second(load(model_path("linear.onnx"))); // loaded again: same bytes, same batch
	model::ModelWorker other(load(model_path("poisoned.onnx")));
	CHECK(first->batch_size() == 2);
	CHECK(second.batch_size() == 2);
	CHECK(other.batch_size() == 1);

	model::Prediction a, b;
	frame.index = 0;
	REQUIRE(first->push(frame));
	REQUIRE(wait_for(*first, 0, &a));
	const float at_start = a.joints[3].y;
	frame.index = 1;
	REQUIRE(first->push(frame)); // `first` is a frame ahead of `second` now
	REQUIRE(wait_for(*first, 1, &a));
	frame.index = 0;
	REQUIRE(second.push(frame));
	REQUIRE(wait_for(second, 0, &b));
	CHECK(b.joints[3].y == at_start);
	CHECK(a.joints[3].y - at_start == doctest::Approx(0.22f).epsilon(1e-3));

	first.reset(); // leaves while `second` runs on
	CHECK(second.batch_size() == 1);
	frame.index = 1;
	REQUIRE(second.push(frame));
	REQUIRE(wait_for(second, 1, &b));
	CHECK(b.joints[3].y == a.joints[3].y);
	model::ModelWorker third(load(model_path("linear.onnx"))); // takes the place `first` left, afresh
	CHECK(third.batch_size() == 2);
	frame.index = 0;
	REQUIRE(third.push(frame));
	REQUIRE(wait_for(third, 0, &a));
	CHECK(a.joints[3].y == at_start);
	CHECK_FALSE(second.failed());
	CHECK_FALSE(third.failed());
}
