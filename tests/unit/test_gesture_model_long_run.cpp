// The shipped models over an hour of input at 100 frames/s, for characters fed real music, junk
// and extremes in one batch: the outputs must stay finite and near the body, without the runtime
// ever having to fall back to the rest pose (models/FORMAT.md, "Recovery").
#include "core/model/gesture_model.h"
#include "gesture_test_music.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace cadenza;

TEST_CASE("an hour of music, junk and extremes keeps the shipped models bounded and finite") {
	constexpr int64_t hour = 60 * 60 * 100;
	// Real features: a click track with a melody over it, looped.
	std::vector<float> audio = test::click_track(118.0, 12.0);
	const std::vector<float> melody = test::tone(55.0, 79.0, 12.0);
	for (size_t i = 0; i < audio.size(); ++i) {
		audio[i] += melody[i];
	}
	const std::vector<features::Frame> music = test::analyse(audio);
	REQUIRE(music.size() > 1000);
	const std::string models =
			(std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "models").string();
	for (const char *file : {"default.onnx", "thesis-lstm64-pbr.onnx"}) {
		CAPTURE(std::string(file));
		std::string error;
		auto model = model::GestureModel::load_file(models + "/" + file, &error);
		REQUIRE_MESSAGE(model, error);
		// 0: the music; 1: uniform junk over +-1e4, a tenth of it NaN or infinite; 2: +-1e30,
		// alternating every second; 3: silence.
		model->set_characters(4);
		const std::vector<int> characters = {0, 1, 2, 3};
		std::vector<features::Frame> frames(4);
		const std::vector<const features::Frame *> rows = {&frames[0], &frames[1], &frames[2], &frames[3]};
		std::mt19937 rng(11);
		std::uniform_real_distribution<float> junk(-1e4f, 1e4f);
		std::uniform_int_distribution<int> tenth(0, 9);
		constexpr float inf = std::numeric_limits<float>::infinity();
		const float specials[] = {std::numeric_limits<float>::quiet_NaN(), inf, -inf};
		float farthest = 0.0f; // from the rest pose, any joint, any character, any frame
		bool finite = true, recovered = false;
		for (int64_t k = 0; k < hour; ++k) {
			frames[0] = music[static_cast<size_t>(k) % music.size()];
			for (float &v : frames[1].values) {
				v = tenth(rng) == 0 ? specials[static_cast<size_t>(tenth(rng)) % 3] : junk(rng);
			}
			std::fill(frames[2].values.begin(), frames[2].values.end(), (k / 100) % 2 ? 1e30f : -1e30f);
			model->step(characters, rows);
			for (const int c : characters) {
				recovered = recovered || !model->failure(c).empty();
				const model::JointPositions &joints = model->joints(c);
				for (size_t j = 0; j < joints.size(); ++j) {
					const Vec3 d = joints[j] - model->info().rest_pose[j];
					finite = finite && std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z);
					farthest = std::max({farthest, std::abs(d.x), std::abs(d.y), std::abs(d.z)});
				}
			}
		}
		MESSAGE(std::string(file) << ": farthest coordinate from the rest pose in an hour: " << farthest << " m");
		CHECK(finite);
		CHECK_FALSE(recovered);
		CHECK(farthest < 1.0f); // a metre: a body that moves, not one that flies apart
	}
}
