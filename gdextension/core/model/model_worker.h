// Runs a GestureModel on a thread of its own, so the per-frame path never enters onnxruntime,
// which allocates on every run. Frames go in through a lock-free ring and the newest prediction
// comes back through a triple buffer: pushing, reading and resetting neither lock nor allocate.
// A prediction for frame k is ready a few microseconds of model time after it is pushed.
#pragma once

#include "core/model/gesture_model.h"
#include "core/realtime/spsc_ring.h"
#include "core/realtime/triple_buffer.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

namespace cadenza::model {

struct Prediction {
	int64_t frame_index = -1; // of the features it answers
	JointPositions joints{};
	gestures::BodyOffsets offsets; // the joints as offsets from the model's rest pose, made here
};

class ModelWorker {
public:
	explicit ModelWorker(std::unique_ptr<GestureModel> model);
	~ModelWorker(); // stops and joins the thread
	ModelWorker(const ModelWorker &) = delete;
	ModelWorker &operator=(const ModelWorker &) = delete;

	const ModelInfo &info() const { return model_->info(); }
	// Queues a frame; false if the worker is `capacity` frames behind (the frame is dropped).
	bool push(const features::Frame &frame);
	// The newest prediction since the last call, if there is one.
	bool latest(Prediction *prediction);
	// The model starts a new performance before the next frame queued after this call.
	void reset() { reset_requested_.store(true, std::memory_order_release); }
	// True once the model has failed (it then predicts its rest pose); the reason is failure().
	bool failed() const { return failed_.load(std::memory_order_acquire); }
	// Why, for the Output panel; read it only once failed() is true. Not for the per-frame path.
	const std::string &failure() const { return failure_; }

	static constexpr size_t capacity = 64;

private:
	struct Job {
		features::Frame frame;
		bool reset_first = false;
	};
	void run();

	std::unique_ptr<GestureModel> model_;
	realtime::SpscRing<Job, capacity> jobs_;
	std::atomic<uint32_t> pushes_{0}; // what the worker sleeps on
	realtime::TripleBuffer<Prediction> predictions_;
	std::atomic<bool> reset_requested_{false};
	std::atomic<bool> failed_{false};
	std::string failure_; // written by the worker once, before failed_
	std::atomic<bool> stopping_{false};
	std::thread thread_;
};

} // namespace cadenza::model
