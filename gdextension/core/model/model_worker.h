// Runs GestureModels on threads of their own, so the per-frame path never enters onnxruntime,
// which allocates on every run. Every character that uses one model (the same file bytes) shares
// one session and one thread: each round, the thread takes at most one queued frame from every
// character and steps them all in one batched run. Frames go in through a lock-free ring per
// character and its predictions come back, in order, through another: pushing, taking and
// resetting neither lock nor allocate. Characters join and leave while the others run; only
// that, off the per-frame path, takes the lock a round holds.
//
// Characters fed the same frames from the same start (a crowd listening to one music, their
// performances started on one frame) would make the same predictions: each reset names its
// stream (the music's frames and the first of them), and the characters of one stream share one
// recurrent state, stepped once for all of them, each given the prediction as its own.
#pragma once

#include "core/model/gesture_model.h"
#include "core/realtime/spsc_ring.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

namespace cadenza::model {

// Names the frames a character is fed: those of the music `music` names (a FrameSource's serial)
// from frame `first` on.
struct StreamKey {
	uint64_t music = 0; // 0: frames of this character's own
	int64_t first = 0;
	bool operator==(const StreamKey &) const = default;
};

struct Prediction {
	int64_t frame_index = -1; // of the features it answers
	JointPositions joints{};
	gestures::BodyOffsets offsets; // the joints as offsets from the model's rest pose, made off the caller's thread
};

// One character's place in the batch of its model.
class ModelWorker {
public:
	// Joins the characters already running a model with the same bytes as `model` (then `model`
	// itself is dropped), or starts that model's thread with it.
	explicit ModelWorker(std::unique_ptr<GestureModel> model);
	~ModelWorker(); // leaves the batch; the last character to leave stops its thread
	ModelWorker(const ModelWorker &) = delete;
	ModelWorker &operator=(const ModelWorker &) = delete;

	const ModelInfo &info() const;
	// The model file's bytes as they were loaded (another GestureModel of them shares the session).
	const std::string &bytes() const;
	// Queues a frame; false if `capacity` of this character's frames are queued or predicted and not
	// taken yet (the frame is dropped).
	bool push(const features::Frame &frame);
	// The newest prediction made so far from a frame whose index is at most `index`; false if none
	// came since the last call (predictions from later frames wait for a later call). Predictions
	// are taken in the order of their frames, so take the indices in increasing order.
	bool take(int64_t index, Prediction *prediction);
	// This character starts a new performance before the next frame queued after this call; what
	// was predicted from the frames before it is never taken. `stream`: the frames it will be fed
	// from then on, the same for every character reset with the same stream, which share one run of
	// the model; none: its own.
	void reset(const StreamKey &stream = {});
	// True once the model has failed for this character (see GestureModel::step for what it then
	// predicts); the reason is failure().
	bool failed() const { return slot_->failed.load(std::memory_order_acquire); }
	// Why, for the Output panel; read it only once failed() is true. Not for the per-frame path.
	const std::string &failure() const { return slot_->failure; }
	// How many characters share this one's run, this one included. Not for the per-frame path.
	int batch_size() const;
	// How many frames this character has queued since it was made. Not for the per-frame path.
	uint64_t frames_pushed() const { return pushed_; }
	// How many streams this character's batch steps now (characters fed alike share one). Not for
	// the per-frame path.
	int streams() const;

	static constexpr size_t capacity = 64;

	class Batch; // a model, its thread and its characters' slots (model_worker.cpp)
	struct Job {
		features::Frame frame;
		bool reset_first = false;
		StreamKey stream; // with reset_first
	};
	struct Stream; // frames a group of characters is fed, and their one recurrent state (model_worker.cpp)
	struct Slot {
		realtime::SpscRing<Job, capacity> jobs;
		realtime::SpscRing<Prediction, capacity> predictions; // never full: push() keeps count
		std::atomic<bool> reset_requested{false};
		StreamKey reset_stream; // written before reset_requested, read by the push that takes it
		// The thread's side: the stream this character is in, the next frame of it, a job waiting.
		Stream *stream = nullptr;
		int64_t position = 0;
		std::atomic<bool> failed{false};
		std::string failure; // written by the thread once, before failed
	};

private:
	std::shared_ptr<Batch> batch_;
	std::unique_ptr<Slot> slot_;
	// The caller's side, never touched by the thread.
	uint64_t pushed_ = 0, popped_ = 0; // frames queued, and predictions popped from the ring
	uint64_t stale_ = 0;			   // predictions still to come from before the latest reset
	Prediction held_;				   // popped, from a frame later than the last take asked for
	bool holding_ = false;
};

} // namespace cadenza::model
