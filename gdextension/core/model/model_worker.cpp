#include "core/model/model_worker.h"

#include <algorithm>
#include <mutex>
#include <thread>
#include <vector>

namespace cadenza::model {

class ModelWorker::Batch {
public:
	explicit Batch(std::unique_ptr<GestureModel> model) : model_(std::move(model)), thread_([this] { run(); }) {}

	~Batch() {
		stopping_.store(true, std::memory_order_release);
		wake();
		thread_.join();
	}

	const GestureModel &model() const { return *model_; }

	void wake() {
		pushes_.fetch_add(1, std::memory_order_release);
		pushes_.notify_one();
	}

	void add(Slot *slot) {
		const std::lock_guard lock(slots_mutex_);
		if (free_characters_.empty()) {
			free_characters_.push_back(model_->characters());
			model_->set_characters(model_->characters() + 1);
		}
		slot->character = free_characters_.back();
		free_characters_.pop_back();
		model_->reset(slot->character);
		slots_.push_back(slot);
		// A round's lists hold every slot at most once: sized here, never grown by a round.
		jobs_.resize(slots_.size());
		stepped_.reserve(slots_.size());
		characters_.reserve(slots_.size());
		frames_.reserve(slots_.size());
	}

	void remove(Slot *slot) {
		const std::lock_guard lock(slots_mutex_); // waits for a round that may be stepping it
		slots_.erase(std::find(slots_.begin(), slots_.end(), slot));
		free_characters_.push_back(slot->character);
	}

	int size() {
		const std::lock_guard lock(slots_mutex_);
		return static_cast<int>(slots_.size());
	}

private:
	// Steps every character with a queued frame in one run; false if none had one.
	bool round() {
		const std::lock_guard lock(slots_mutex_);
		stepped_.clear();
		characters_.clear();
		frames_.clear();
		for (size_t i = 0; i < slots_.size(); ++i) {
			Slot *slot = slots_[i];
			if (!slot->jobs.pop(jobs_[i])) {
				continue;
			}
			if (jobs_[i].reset_first) {
				model_->reset(slot->character);
			}
			stepped_.push_back(slot);
			characters_.push_back(slot->character);
			frames_.push_back(&jobs_[i].frame);
		}
		if (stepped_.empty()) {
			return false;
		}
		model_->step(characters_, frames_);
		for (size_t k = 0; k < stepped_.size(); ++k) {
			Slot &slot = *stepped_[k];
			prediction_.frame_index = frames_[k]->index;
			prediction_.joints = model_->joints(slot.character);
			prediction_.offsets = learned_offsets(model_->info(), prediction_.joints);
			slot.predictions.push(prediction_); // room for it: push() counts what is not taken
			const std::string &failure = model_->failure(slot.character);
			if (!failure.empty() && !slot.failed.load(std::memory_order_relaxed)) {
				slot.failure = failure;
				slot.failed.store(true, std::memory_order_release);
			}
		}
		return true;
	}

	void run() {
		while (true) {
			const uint32_t seen = pushes_.load(std::memory_order_acquire);
			while (round()) {
			}
			if (stopping_.load(std::memory_order_acquire)) {
				return;
			}
			pushes_.wait(seen, std::memory_order_acquire);
		}
	}

	std::unique_ptr<GestureModel> model_;
	std::mutex slots_mutex_; // held by a round and by add/remove; never by push, take or reset
	std::vector<Slot *> slots_;
	std::vector<int> free_characters_{0}; // a new model has one character
	std::vector<Job> jobs_;				  // a round's frames, one per slot
	std::vector<Slot *> stepped_;
	std::vector<int> characters_;
	std::vector<const features::Frame *> frames_;
	Prediction prediction_;			  // the one being made
	std::atomic<uint32_t> pushes_{0}; // what the thread sleeps on
	std::atomic<bool> stopping_{false};
	std::thread thread_;
};

namespace {

// The batches running now, by their model's bytes; a batch ends with its last character.
std::shared_ptr<ModelWorker::Batch> batch_for(std::unique_ptr<GestureModel> model) {
	static std::mutex mutex;
	static std::vector<std::weak_ptr<ModelWorker::Batch>> batches;
	const std::lock_guard lock(mutex);
	std::erase_if(batches, [](const auto &batch) { return batch.expired(); });
	for (const auto &weak : batches) {
		if (auto batch = weak.lock(); batch && batch->model().bytes() == model->bytes()) {
			return batch;
		}
	}
	auto batch = std::make_shared<ModelWorker::Batch>(std::move(model));
	batches.push_back(batch);
	return batch;
}

} // namespace

ModelWorker::ModelWorker(std::unique_ptr<GestureModel> model) :
		batch_(batch_for(std::move(model))), slot_(std::make_unique<Slot>()) {
	batch_->add(slot_.get());
}

ModelWorker::~ModelWorker() {
	batch_->remove(slot_.get());
}

const ModelInfo &ModelWorker::info() const {
	return batch_->model().info();
}

const std::string &ModelWorker::bytes() const {
	return batch_->model().bytes();
}

int ModelWorker::batch_size() const {
	return batch_->size();
}

bool ModelWorker::push(const features::Frame &frame) {
	if (pushed_ - popped_ >= capacity) {
		return false; // the jobs and predictions waiting would not fit the rings
	}
	const bool reset_first = slot_->reset_requested.exchange(false, std::memory_order_acq_rel);
	if (!slot_->jobs.push({frame, reset_first})) {
		if (reset_first) {
			slot_->reset_requested.store(true, std::memory_order_release);
		}
		return false;
	}
	++pushed_;
	batch_->wake();
	return true;
}

bool ModelWorker::take(int64_t index, Prediction *prediction) {
	bool taken = false;
	while (holding_ || slot_->predictions.pop(held_)) {
		if (!holding_) {
			++popped_;
			if (stale_ > 0) {
				--stale_; // from before a reset
				continue;
			}
		}
		if (held_.frame_index > index) {
			holding_ = true;
			break;
		}
		holding_ = false;
		*prediction = held_;
		taken = true;
	}
	return taken;
}

void ModelWorker::reset() {
	slot_->reset_requested.store(true, std::memory_order_release);
	stale_ = pushed_ - popped_;
	holding_ = false;
}

} // namespace cadenza::model
