#include "core/model/model_worker.h"

namespace cadenza::model {

ModelWorker::ModelWorker(std::unique_ptr<GestureModel> model) : model_(std::move(model)), thread_([this] { run(); }) {}

ModelWorker::~ModelWorker() {
	stopping_.store(true, std::memory_order_release);
	pushes_.fetch_add(1, std::memory_order_release);
	pushes_.notify_one();
	thread_.join();
}

bool ModelWorker::push(const features::Frame &frame) {
	const bool reset_first = reset_requested_.exchange(false, std::memory_order_acq_rel);
	if (!jobs_.push({frame, reset_first})) {
		if (reset_first) {
			reset_requested_.store(true, std::memory_order_release);
		}
		return false;
	}
	pushes_.fetch_add(1, std::memory_order_release);
	pushes_.notify_one();
	return true;
}

bool ModelWorker::latest(Prediction *prediction) {
	if (!predictions_.take()) {
		return false;
	}
	*prediction = predictions_.front();
	return true;
}

void ModelWorker::run() {
	Job job;
	while (true) {
		const uint32_t seen = pushes_.load(std::memory_order_acquire);
		while (jobs_.pop(job)) {
			if (job.reset_first) {
				model_->reset();
			}
			Prediction &prediction = predictions_.back();
			prediction.frame_index = job.frame.index;
			prediction.joints = model_->step(job.frame);
			prediction.offsets = learned_offsets(model_->info(), prediction.joints); // off the caller's thread
			predictions_.publish();
			if (!model_->failure().empty() && !failed_.load(std::memory_order_relaxed)) {
				failure_ = model_->failure();
				failed_.store(true, std::memory_order_release);
			}
		}
		if (stopping_.load(std::memory_order_acquire)) {
			return;
		}
		pushes_.wait(seen, std::memory_order_acquire);
	}
}

} // namespace cadenza::model
