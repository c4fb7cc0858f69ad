// One performance: the path from feature frames to a pose, shared by the node's live playback
// (MusicGestureModifier3D), its bake (GestureBake) and the command line (cadenza-cli gestures), so
// all three make the same motion from the same music. It owns the gesture engine, the learned model
// if there is one, the music's events and the performance's clock: advance_to() steps the engine
// through every feature frame up to a position, and pose() gives the offsets there, one feature
// frame behind the features. A seek starts the performance anew, so the pose depends only on the
// music and where it is, never on how it got there. The model's prediction from frame i is mixed at
// frame i + learned_latency_frames everywhere, whether it runs here in step or on a ModelWorker.
#pragma once

#include "core/gestures/gesture_engine.h"
#include "core/model/gesture_model.h"
#include "core/model/model_worker.h"
#include "core/performance/frame_source.h"
#include "core/performance/shared_learning.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>

namespace cadenza::performance {

// Frames made as they are stepped, for music that has none ahead of it (live MIDI notes).
class FrameMaker {
public:
	virtual ~FrameMaker() = default;
	virtual features::Frame next_frame() = 0;
};

// Told what happened in the music on each step that was heard (not the warm-up's, not silence's).
class EventListener {
public:
	virtual ~EventListener() = default;
	virtual void heard(const gestures::GestureEvents &events) = 0;
};

class PerformanceStepper {
public:
	// A position this far ahead of the last step is a seek: the performance starts this long before
	// it (or at the source's oldest frame), every gesture, the model and the glides at rest, and runs
	// silently up to it, so the beat clock and the levels are where they would be.
	static constexpr double warmup_seconds = 2.0;
	// The heard position wobbles back by up to a mix (93 ms headless) as mixes land and is waited
	// out; only a bigger step back is a seek.
	static constexpr double seek_back_seconds = 0.125;
	// When the node's worker must have a prediction: a stream's look-ahead makes it hundreds of
	// milliseconds early, live music one display frame at 25 frames a second or faster. A
	// performance's model starts with the last learned_latency_frames - 1 frames of its warm-up, so
	// none of its predictions is needed in the display frame that starts it.
	static constexpr int64_t learned_latency_frames = 4; // 40 ms at 100 frames/s
	// The worker is fed a stream's frames as soon as they exist, up to this far ahead of the heard
	// position.
	static constexpr int64_t model_lookahead_frames = 32;

	explicit PerformanceStepper(int64_t frame_rate = 100, const gestures::GestureProfile &profile = {});

	int64_t frame_rate() const { return frame_rate_; }
	// The profile the gestures glide to; the start of a performance takes it at once.
	void set_profile(const gestures::GestureProfile &profile) { engine_.set_profile(profile); }
	// How long the music lasts, for the arc's end (gestures/performance_arc.h); 0: unknown (live).
	void set_length(double seconds) { engine_.set_performance_length(seconds); }
	// The learned model, run here in step with the frames (bake, command line), or on its worker
	// (the node); null: none. Either starts a new performance.
	void set_model(std::unique_ptr<model::GestureModel> model);
	void set_model(std::unique_ptr<model::ModelWorker> model);
	bool has_model() const { return in_step_ || worker_; }
	// The node's model file as it was loaded, for a bake of the same model; null without one.
	const std::string *model_bytes() const {
		return worker_ ? &worker_->bytes() : in_step_ ? &in_step_->bytes() : nullptr;
	}
	// Why the model failed (it then predicts its rest pose), known from the first prediction taken
	// after it did, here or by the one that feeds the model for this one's crowd; empty, and nothing
	// allocated, while it works.
	std::string model_failure() const;

	// Performances that step on the same frames from the same first frame share one hearing of them
	// through `shares`, and those of one model stream one learned motion (the node's, on the main
	// thread: not thread-safe); null: this one hears and learns alone (a bake, the command line).
	// Takes effect when the next performance starts.
	void share_with(CrowdShares *shares) { shares_ = shares; }
	// Whether this performance hears, and takes its learned motion, through ones shared with others.
	// Not for the per-frame path.
	bool hearing_shared() const { return static_cast<bool>(hearing_); }
	bool learning_shared() const { return static_cast<bool>(learning_); }

	// Back to before any music: the next position starts a performance.
	void restart();

	// The music is at `seconds` of `source`'s frames: steps the engine through every frame up to
	// there (silence past the end of a finished source; where the source has not got that far,
	// waiting for it). Other music than the last advance's (another source, music after silence, the
	// stream taking over from live notes) starts a performance at its position. Returns the frames
	// stepped.
	int64_t advance_to(double seconds, const FrameSource &source, EventListener *listener = nullptr);
	// No music with a position: the performance's own clock runs on `delta` seconds, through frames
	// from `maker` (each heard), or silence when it is null. Returns the frames stepped.
	int64_t advance_by(double delta, FrameMaker *maker, EventListener *listener = nullptr);

	// The offsets for the position last advanced to.
	gestures::BodyOffsets pose() const;
	const gestures::GestureEngine &engine() const { return engine_; }
	// The latest frame stepped on.
	const features::Frame &last_frame() const { return last_frame_; }
	// The index of the next frame to step on.
	int64_t next_frame() const { return next_; }
	// Every frame up to the position last advanced to has been stepped on (none was waited for).
	bool caught_up() const { return next_ > target_; }
	// Steps since the model was set whose prediction was not there in time (the node's worker only);
	// the newest earlier one stood in for it.
	int64_t late_predictions() const { return late_; }
	// How many frames this performer has fed its worker since it was set; 0 without a worker. Not
	// for the per-frame path.
	int64_t frames_fed() const { return worker_ ? static_cast<int64_t>(worker_->frames_pushed()) : 0; }
	// How many streams the worker's batch steps (performances of the same frames from the same one
	// share one); 0 without a worker. Not for the per-frame path.
	int model_streams() const { return worker_ ? worker_->streams() : 0; }

private:
	int64_t advance(double seconds, const FrameSource *source, FrameMaker *maker, EventListener *listener);
	// A new performance from frame `first`, heard from frame `heard`, its model from `model_first`.
	void start(int64_t first, int64_t heard, int64_t model_first);
	void step(const features::Frame &frame, bool heard, EventListener *listener);
	// The model's prediction for this step, taken (null: none came in time, or none is due yet).
	const gestures::BodyOffsets *take_prediction(const features::Frame &frame);
	// The learned motion of this step from the crowd's shared one; null: the engine makes its own,
	// given `taken`.
	const gestures::LearnedStep *learned_step(const gestures::BodyOffsets *taken, double dt);
	// Shares the learned motion of this performance's model stream, from model_first_.
	void join_learning();
	// The learned motion of frame `index`, made already by another of the crowd; null: none.
	const gestures::LearnedStep *learned_kept(int64_t index) const;
	// The worker gets the frames that exist ahead of the next step (from the frame needed now, for
	// one that took the crowd's learned motion until now).
	void feed_ahead(const FrameSource &source);
	void feed(const features::Frame &frame);
	// A performance that took the crowd's learned motion feeds the model itself from now on.
	void take_over_feeding();

	int64_t frame_rate_;
	gestures::GestureEngine engine_;
	std::unique_ptr<model::GestureModel> in_step_;
	std::unique_ptr<model::ModelWorker> worker_;
	CrowdShares *shares_ = nullptr;
	SharedHearings::Share hearing_;	  // this performance's part in a shared hearing, if it has one
	SharedLearnings::Share learning_; // and in a shared learned motion
	// In step: the predictions of the latest frames, by frame index modulo the ring's size.
	std::array<gestures::BodyOffsets, learned_latency_frames + 1> predictions_{};
	model::Prediction prediction_; // the worker's, as taken

	bool started_ = false;
	const FrameSource *source_ = nullptr; // of the latest advance; null: none (the own clock)
	int64_t next_ = 0;					  // the next frame to step on
	int64_t target_ = -1;				  // the frame of the position last advanced to
	int64_t quiet_until_ = 0;			  // frames before this one are a warm-up
	int64_t model_first_ = 0;			  // the model's first frame in this performance
	int64_t fed_ = 0;					  // the next frame for the model
	bool follows_ = false;				  // the latest step took the crowd's learned motion, feeding nothing
	bool model_failed_ = false;			  // a prediction taken came after the model failed
	double heard_ = 0.0;				  // the position last advanced to, seconds
	double own_clock_ = 0.0;			  // advance_by's: how far past frame next_'s time it is, seconds
	int64_t late_ = 0;
	features::Frame last_frame_{};
};

} // namespace cadenza::performance
