// The learned model's runtime on the tiny ONNX models of data/models/ (made by
// make_test_models.py, with known arithmetic), run by the real onnxruntime.
#include "allocation_counter.h"
#include "core/model/gesture_model.h"
#include "core/model/model_worker.h"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

using namespace cadenza;
using features::Channel;
using model::GestureModel;

namespace {

// The tests run from the repository root; __FILE__ is relative to it.
std::string model_path(const char *name) {
	return (std::filesystem::path(__FILE__).parent_path() / "data" / "models" / name).string();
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

TEST_CASE("onnxruntime allocates on every run, which is why models run on a worker thread") {
	std::string error;
	auto model = GestureModel::load_file(model_path("linear.onnx"), &error);
	REQUIRE(model);
	features::Frame frame;
	model->step(frame);
	const long before = test::allocations();
	model->step(frame);
	MESSAGE("allocations in one onnxruntime run: " << test::allocations() - before);
	CHECK(test::allocations() > before); // if this fails, onnxruntime stopped allocating: simplify
}

TEST_CASE("the worker runs the model off the caller's thread; push, latest and reset do not allocate") {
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
			if (worker.latest(&prediction) && prediction.frame_index == index) {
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
		worker.latest(&prediction);
		worker.reset();
	}
	CHECK(test::allocations() == idle);
	CHECK_FALSE(worker.failed());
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
	CHECK(accepted >= static_cast<int>(model::ModelWorker::capacity));
	for (int spin = 0; spin < 2000000 && !worker.failed(); ++spin) {
		std::this_thread::yield();
	}
	REQUIRE(worker.failed());
	CHECK(worker.failure() == "the model predicted a value that is not a finite number");
}

TEST_CASE("a model that predicts non-finite values falls back to its rest pose and says so") {
	std::string error;
	auto model = GestureModel::load_file(model_path("poisoned.onnx"), &error);
	REQUIRE_MESSAGE(model, error);
	features::Frame frame;
	frame[Channel::Rms] = 0.5f;
	const auto &joints = model->step(frame);
	CHECK(joints[5].y == model->info().rest_pose[5].y);
	CHECK(model->failure() == "the model predicted a value that is not a finite number");
	model->reset();
	CHECK(model->failure().empty());
}

TEST_CASE("models that break the format are refused with the rule they break") {
	CHECK(refusal("misnamed.onnx") ==
			"'" + model_path("misnamed.onnx") +
					"': a Cadenza model's inputs are named features and state, its outputs joints and state_out");
	CHECK(refusal("dynamic.onnx").find("fixed N (features [-1, 2]") != std::string::npos);
	CHECK(refusal("short_joints.onnx").find("joints must be [1, 42]") != std::string::npos);
	CHECK(refusal("no_rest_pose.onnx").find("has no cadenza.rest_pose metadata") != std::string::npos);
	CHECK(refusal("unknown_channel.onnx").find("channel 'loudnesss'") != std::string::npos);
	CHECK(refusal("future_schema.onnx")
					.find("trained on feature schema " + std::to_string(features::schema_version + 1)) !=
			std::string::npos);
	CHECK(refusal("shuffled_joints.onnx").find("14 canonical joints in order") != std::string::npos);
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
