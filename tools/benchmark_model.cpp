// Times the C++ model runtime: microseconds per step of one model, and per character-step when 100
// characters each run their own model in turn (models/FORMAT.md has no batch dimension yet).
//
//   build/template_release/benchmark-model MODEL.onnx [STEPS]
//
// Prints figures; asserts nothing. training/benchmark_model.py runs it beside PyTorch eager.
#include "core/model/gesture_model.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

using namespace cadenza;

namespace {

// Features that change every step, so no run is a replay of the one before.
features::Frame frame_at(int64_t k) {
	features::Frame frame;
	frame.index = k;
	for (int c = 0; c < features::channel_count; ++c) {
		frame.values[static_cast<size_t>(c)] = static_cast<float>((k * 7 + c * 13) % 101) / 100.0f;
	}
	return frame;
}

double microseconds_per_step(std::vector<std::unique_ptr<model::GestureModel>> &models, int64_t steps) {
	for (int64_t k = 0; k < 50; ++k) { // warm up
		for (auto &m : models) {
			m->step(frame_at(k));
		}
	}
	const auto start = std::chrono::steady_clock::now();
	for (int64_t k = 0; k < steps; ++k) {
		const features::Frame frame = frame_at(k);
		for (auto &m : models) {
			m->step(frame);
		}
	}
	const std::chrono::duration<double, std::micro> elapsed = std::chrono::steady_clock::now() - start;
	return elapsed.count() / static_cast<double>(steps * static_cast<int64_t>(models.size()));
}

} // namespace

int main(int argc, char **argv) {
	if (argc < 2) {
		std::fprintf(stderr, "usage: benchmark-model MODEL.onnx [STEPS]\n");
		return 2;
	}
	const int64_t steps = argc > 2 ? std::atoll(argv[2]) : 20000;
	for (const int characters : {1, 100}) {
		std::vector<std::unique_ptr<model::GestureModel>> models;
		for (int i = 0; i < characters; ++i) {
			std::string error;
			auto m = model::GestureModel::load_file(argv[1], &error);
			if (!m) {
				std::fprintf(stderr, "benchmark-model: %s\n", error.c_str());
				return 1;
			}
			models.push_back(std::move(m));
		}
		const int64_t per = characters == 1 ? steps : steps / 50;
		std::printf("characters %d: %.2f us per character-step\n", characters, microseconds_per_step(models, per));
	}
	return 0;
}
