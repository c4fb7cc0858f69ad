#include "core/model/model_worker.h"

#include "core/util/shared_registry.h"

#include <algorithm>
#include <chrono>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace cadenza::model {

// A shared stream's predictions are kept this many frames back, for its characters behind the one
// that stepped it: each is pushed frames at its own pace, up to `capacity` ahead of what it took,
// and one that joins starts at the stream's first frame. One further behind goes on alone, afresh.
constexpr int64_t stream_history = ModelWorker::capacity;

struct ModelWorker::Stream {
	StreamKey key;
	int character = 0;	 // its recurrent state, in the batch's GestureModel
	int64_t origin = 0;	 // the position of the first frame it stepped
	int64_t stepped = 0; // the position of the next frame it steps
	int users = 0;
	uint64_t stepped_in_round = 0; // the round that steps it, while it is being stepped
	// Frame k of the stream at k % made.size(): stream_history of them when shared, else the latest.
	std::vector<Prediction> made = std::vector<Prediction>(1);
};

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
		slots_.push_back(slot);
		slot_count_.store(static_cast<int>(slots_.size()), std::memory_order_relaxed);
		// A stream for every character: however they group, there is a free one for each that joins.
		if (streams_.size() < slots_.size()) {
			auto stream = std::make_unique<Stream>();
			stream->character = static_cast<int>(streams_.size());
			if (stream->character >= model_->characters()) { // room made ahead: each resize copies every state
				model_->set_characters(std::max(stream->character + 1, 2 * model_->characters()));
			}
			free_streams_.push_back(stream.get());
			streams_.push_back(std::move(stream));
		}
		// A round's lists hold every slot at most once: sized here, never grown by a round.
		jobs_.resize(slots_.size());
		waiting_.resize(slots_.size());
		stepping_.reserve(slots_.size());
		characters_.reserve(slots_.size());
		frames_.reserve(slots_.size());
		free_streams_.reserve(streams_.size());
	}

	void remove(Slot *slot) {
		const std::lock_guard lock(slots_mutex_); // waits for a round that may be stepping it
		const size_t i = static_cast<size_t>(std::find(slots_.begin(), slots_.end(), slot) - slots_.begin());
		leave(slot);
		slots_.erase(slots_.begin() + static_cast<std::ptrdiff_t>(i));
		slot_count_.store(static_cast<int>(slots_.size()), std::memory_order_relaxed);
		jobs_.erase(jobs_.begin() + static_cast<std::ptrdiff_t>(i));
		waiting_.erase(waiting_.begin() + static_cast<std::ptrdiff_t>(i));
	}

	int size() {
		const std::lock_guard lock(slots_mutex_);
		return static_cast<int>(slots_.size());
	}

	// Streams stepped now, for the tests that a crowd of one music is stepped once.
	int streams_in_use() {
		const std::lock_guard lock(slots_mutex_);
		return static_cast<int>(streams_.size() - free_streams_.size());
	}

private:
	void leave(Slot *slot) {
		Stream *stream = std::exchange(slot->stream, nullptr);
		if (stream && --stream->users == 0) {
			free_streams_.push_back(stream);
		}
	}

	// `slot` goes on the stream `key` names at its frame `index`: one that holds that frame's
	// prediction or steps it next, else a stream of its own from there.
	void join(Slot *slot, const StreamKey &key, int64_t index) {
		leave(slot);
		// A shared stream's positions are its frames' from its first; a character's own, its frames'
		// from the one it joined on.
		const int64_t position = key.music ? index - key.first : 0;
		Stream *joined = nullptr;
		for (const auto &stream : streams_) {
			if (key.music && stream->users > 0 && stream->key == key && reaches(*stream, position)) {
				joined = stream.get();
				break;
			}
		}
		if (!joined) {
			joined = free_streams_.back();
			free_streams_.pop_back();
			joined->key = key;
			joined->origin = joined->stepped = position;
			// Made at a performance's start, on this thread: never on the per-frame path.
			joined->made.resize(key.music ? stream_history : 1);
			model_->reset(joined->character);
		}
		++joined->users;
		slot->stream = joined;
		slot->position = position;
	}

	// The oldest position of `stream` still kept.
	static int64_t oldest_kept(const Stream &stream) {
		return std::max(stream.origin, stream.stepped - static_cast<int64_t>(stream.made.size()));
	}

	// Whether a slot at `position` of `stream` is given a kept prediction or steps it next.
	static bool reaches(const Stream &stream, int64_t position) {
		return position <= stream.stepped && position >= oldest_kept(stream);
	}

	// The prediction of frame `position` of `stream`, if it is still kept.
	static const Prediction *kept(const Stream &stream, int64_t position) {
		if (position >= stream.stepped || position < oldest_kept(stream)) {
			return nullptr;
		}
		return &stream.made[static_cast<size_t>(position % static_cast<int64_t>(stream.made.size()))];
	}

	void deliver(Slot &slot, const Prediction &prediction) {
		// The failure first: a character that takes a prediction made after it sees it.
		const std::string &failure = model_->failure(slot.stream->character);
		if (!failure.empty() && !slot.failed.load(std::memory_order_relaxed)) {
			slot.failure = failure;
			slot.failed.store(true, std::memory_order_release);
		}
		slot.predictions.push(prediction); // room for it: push() counts what is not taken
		++slot.position;
	}

	// Takes a frame from every slot that has none waiting, gives each the prediction of its
	// stream's frame (kept, or stepped now: each stream once, all in one run); false if no slot
	// had a frame.
	bool round() {
		const std::lock_guard lock(slots_mutex_);
		++rounds_;
		stepping_.clear();
		characters_.clear();
		frames_.clear();
		bool any = false;
		for (size_t i = 0; i < slots_.size(); ++i) {
			Slot *slot = slots_[i];
			if (!slot->jobs.pop(jobs_[i])) {
				continue;
			}
			any = true;
			const int64_t index = jobs_[i].frame.index;
			if (jobs_[i].reset_first || !slot->stream) {
				join(slot, jobs_[i].reset_first ? jobs_[i].stream : StreamKey{}, index);
			}
			Stream &stream = *slot->stream;
			if (stream.key.music) {
				// In a shared stream a character's place is its frame's: while others of its crowd
				// are fed the frames, it is fed none (performance/shared_learning.h).
				slot->position = index - stream.key.first;
			}
			if (const Prediction *prediction = kept(stream, slot->position)) {
				deliver(*slot, *prediction);
				continue;
			}
			if (!reaches(stream, slot->position)) { // behind what the stream keeps, or ahead of it: on its own now
				join(slot, {}, index);
			}
			waiting_[i] = true; // for the run below
			if (slot->stream->stepped_in_round != rounds_) {
				slot->stream->stepped_in_round = rounds_;
				stepping_.push_back(slot->stream);
				characters_.push_back(slot->stream->character);
				frames_.push_back(&jobs_[i].frame);
			}
		}
		if (stepping_.empty()) {
			return any;
		}
		model_->step(characters_, frames_);
		for (size_t k = 0; k < stepping_.size(); ++k) {
			Stream &stream = *stepping_[k];
			Prediction &made =
					stream.made[static_cast<size_t>(stream.stepped % static_cast<int64_t>(stream.made.size()))];
			made.frame_index = frames_[k]->index;
			made.joints = model_->joints(stream.character);
			made.offsets = learned_offsets(model_->info(), made.joints);
			++stream.stepped;
		}
		for (size_t i = 0; i < slots_.size(); ++i) {
			if (waiting_[i]) { // its stream was stepped to its frame just now
				waiting_[i] = false;
				deliver(*slots_[i], *kept(*slots_[i]->stream, slots_[i]->position));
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
			if (slot_count_.load(std::memory_order_relaxed) >= gather_from_characters) {
				gather();
			}
		}
	}

	// A crowd's display frame pushes every character's frames one after another: they are let
	// gather (until none came for gather_quiet, at most gather_longest) so that one round steps
	// them together, rather than each push waking a round over every character (rounds times
	// characters a frame). A few characters are stepped at once: a performance's first
	// predictions are needed within a display frame, and waiting made them late.
	void gather() {
		const auto until = std::chrono::steady_clock::now() + gather_longest;
		while (!stopping_.load(std::memory_order_acquire) && std::chrono::steady_clock::now() < until) {
			const uint32_t before = pushes_.load(std::memory_order_acquire);
			std::this_thread::sleep_for(gather_quiet);
			if (pushes_.load(std::memory_order_acquire) == before) {
				return;
			}
		}
	}
	static constexpr int gather_from_characters = 64;
	static constexpr auto gather_quiet = std::chrono::microseconds(100);
	static constexpr auto gather_longest = std::chrono::milliseconds(2);

	std::unique_ptr<GestureModel> model_;
	std::mutex slots_mutex_; // held by a round and by add/remove; never by push, take or reset
	std::vector<Slot *> slots_;
	std::vector<std::unique_ptr<Stream>> streams_; // one per slot; those in use have users
	std::vector<Stream *> free_streams_;
	std::vector<Job> jobs_;		// a round's frames, one per slot
	std::vector<char> waiting_; // per slot, within a round: its frame waits for its stream's run
	uint64_t rounds_ = 0;
	std::vector<Stream *> stepping_; // the streams this round's run steps, with their characters and frames
	std::vector<int> characters_;
	std::vector<const features::Frame *> frames_;
	std::atomic<uint32_t> pushes_{0}; // what the thread sleeps on
	std::atomic<int> slot_count_{0};  // slots_.size(), for the thread outside the lock
	std::atomic<bool> stopping_{false};
	std::thread thread_;
};

namespace {

// The batches running now, filed by their model's bytes' hash and told apart by the bytes
// themselves; a batch ends with its last character.
std::shared_ptr<ModelWorker::Batch> batch_for(std::unique_ptr<GestureModel> model) {
	static util::SharedRegistry<size_t, ModelWorker::Batch> batches;
	const std::string &bytes = model->bytes();
	const auto same_model = [&](const ModelWorker::Batch &batch) { return batch.model().bytes() == bytes; };
	return batches.get(std::hash<std::string>{}(bytes), same_model,
			[&] { return std::make_shared<ModelWorker::Batch>(std::move(model)); });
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

int ModelWorker::streams() const {
	return batch_->streams_in_use();
}

bool ModelWorker::push(const features::Frame &frame) {
	if (pushed_ - popped_ >= capacity) {
		return false; // the jobs and predictions waiting would not fit the rings
	}
	const bool reset_first = slot_->reset_requested.exchange(false, std::memory_order_acq_rel);
	if (!slot_->jobs.push({frame, reset_first, slot_->reset_stream})) {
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

void ModelWorker::reset(const StreamKey &stream) {
	slot_->reset_stream = stream;
	slot_->reset_requested.store(true, std::memory_order_release);
	stale_ = pushed_ - popped_;
	holding_ = false;
}

} // namespace cadenza::model
