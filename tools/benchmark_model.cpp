// Times the C++ model runtime: microseconds per step of one character, and per character-step
// when 100 characters step in one batched run (models/FORMAT.md's batch dimension).
//
//   build/template_release/benchmark-model MODEL.onnx [STEPS]
//
// Prints figures; asserts nothing. training/benchmark_model.py runs it beside PyTorch eager. Wall
// time and this thread's CPU time, both: on a shared machine the gap is time spent descheduled.
#include "core/model/gesture_model.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

using namespace cadenza;

namespace {

// Features that change every step, so no run is a replay of the one before: a cycle of 101
// frames, made before timing so that the timings are the runtime's alone.
std::vector<features::Frame> frame_cycle() {
	std::vector<features::Frame> frames(101);
	for (size_t k = 0; k < frames.size(); ++k) {
		for (size_t c = 0; c < features::channel_count; ++c) {
			frames[k].values[c] = static_cast<float>((k * 7 + c * 13) % frames.size()) / 100.0f;
		}
	}
	return frames;
}

double thread_cpu_microseconds() {
	timespec now{};
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
	return static_cast<double>(now.tv_sec) * 1e6 + static_cast<double>(now.tv_nsec) / 1e3;
}

struct Timing {
	double wall, cpu; // microseconds per run
};

// Per batched run of every character.
Timing time_runs(model::GestureModel &model, int64_t steps) {
	std::vector<int> characters(static_cast<size_t>(model.characters()));
	std::iota(characters.begin(), characters.end(), 0);
	const std::vector<features::Frame> cycle = frame_cycle();
	std::vector<const features::Frame *> rows(characters.size());
	auto run = [&](int64_t k) {
		for (size_t c = 0; c < rows.size(); ++c) { // each character a different frame
			rows[c] = &cycle[(static_cast<size_t>(k) + c) % cycle.size()];
		}
		model.step(characters, rows);
	};
	for (int64_t k = 0; k < 50; ++k) { // warm up
		run(k);
	}
	const auto start = std::chrono::steady_clock::now();
	const double cpu_start = thread_cpu_microseconds();
	for (int64_t k = 0; k < steps; ++k) {
		run(k);
	}
	const std::chrono::duration<double, std::micro> elapsed = std::chrono::steady_clock::now() - start;
	const auto per_run = [&](double total) { return total / static_cast<double>(steps); };
	return {per_run(elapsed.count()), per_run(thread_cpu_microseconds() - cpu_start)};
}

} // namespace

int main(int argc, char **argv) {
	if (argc < 2) {
		std::fprintf(stderr, "usage: benchmark-model MODEL.onnx [STEPS]\n");
		return 2;
	}
	const int64_t steps = argc > 2 ? std::atoll(argv[2]) : 20000;
	std::string error;
	auto model = model::GestureModel::load_file(argv[1], &error);
	if (!model) {
		std::fprintf(stderr, "benchmark-model: %s\n", error.c_str());
		return 1;
	}
	for (const int characters : {1, 100}) {
		model->set_characters(characters);
		const Timing run = time_runs(*model, characters == 1 ? steps : steps / 20);
		std::printf("batch %d: %.2f us (CPU %.2f) per character-step\n", characters, run.wall / characters,
				run.cpu / characters);
	}
	return 0;
}
