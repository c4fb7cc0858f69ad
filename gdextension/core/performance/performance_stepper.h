// One performance: the path from feature frames to a pose, shared by the node's live playback
// (MusicGestureModifier3D), its bake (GestureBake) and the command line (cadenza-cli gestures), so
// all three make the same motion from the same music.
//
// It owns the procedural gesture engine, the learned model if there is one, the music's events,
// the performance's length and its clock. Each display frame (or baked key) asks for the music at
// one position: advance_to() steps the engine through every feature frame up to it, and pose()
// gives the offsets for that position, one feature frame behind the features (what the engine
// interpolates between its last two steps).
//
// The clock. A position more than `warmup_seconds` ahead of the last step, or more than
// `seek_back_seconds` behind it, is a seek: the performance starts anew from `warmup_seconds`
// before the new position (or the source's oldest frame) with every gesture, the model and the
// glides at rest, and runs silently through the music up to the position, so the beat clock and
// the levels are where they would be. The pose then depends only on the music and where it is,
// never on how it got there: a seek gives the pose of a performance that started at the new
// position. A smaller step back (the heard position wobbling back as audio mixes land) is waited
// out. Other music (another source, or a source after none: music starting after silence, the
// stream taking over from live notes) starts a performance at its position too.
//
// The learned part has one timing everywhere: the engine mixes, at frame i, the model's prediction
// from frame i - learned_latency_frames. The bake and the command line run the model here, in
// step with the frames; the node runs it on its ModelWorker thread, fed each frame as soon as the
// frame exists (a stream's frames ahead of the heard position, up to `model_lookahead_frames`), and
// takes the prediction it needs from a lock-free ring, so the per-frame path neither waits nor
// allocates. Both give the same predictions; the latency only decides when the node's prediction
// must be there, which a stream's look-ahead makes hundreds of milliseconds before it is needed and
// live music (a bus, MIDI notes) one display frame at 25 frames a second or faster. A prediction not
// there in time is stood in for by the newest earlier one, and counted (late_predictions()). A
// performance's model starts with the last learned_latency_frames - 1 frames of its warm-up, so
// that none of its predictions is needed in the display frame that starts it: a live start within
// 30 ms of the music's beginning is a bake's start, and after any seek the worker's predictions are
// the in-step ones.
#pragma once

#include "core/gestures/gesture_engine.h"
#include "core/model/gesture_model.h"
#include "core/model/model_worker.h"
#include "core/performance/frame_source.h"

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
	static constexpr double warmup_seconds = 2.0;
	// The heard position wobbles back by up to a mix (93 ms headless) as mixes land; only a bigger
	// step back is a seek.
	static constexpr double seek_back_seconds = 0.125;
	static constexpr int64_t learned_latency_frames = 4; // 40 ms at 100 frames/s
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
	// Why the model failed (it then predicts its rest pose); empty, and nothing allocated, while it
	// works.
	std::string model_failure() const;

	// Back to before any music: the next position starts a performance.
	void restart();

	// The music is at `seconds` of `source`'s frames: steps the engine through every frame up to
	// there (silence past the end of a finished source; where the source has not got that far,
	// waiting for it). Returns the frames stepped.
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
	// Steps whose prediction was not there in time (the node's worker only).
	int64_t late_predictions() const { return late_; }
	// How many streams the worker's batch steps (performances of the same frames from the same one
	// share one); 0 without a worker. Not for the per-frame path.
	int model_streams() const { return worker_ ? worker_->streams() : 0; }

private:
	int64_t advance(double seconds, const FrameSource *source, FrameMaker *maker, EventListener *listener);
	// A new performance from frame `first`, heard from frame `heard`, its model from `model_first`.
	void start(int64_t first, int64_t heard, int64_t model_first);
	void step(const features::Frame &frame, bool heard, EventListener *listener);
	// The worker gets the frames that exist ahead of the next step.
	void feed_ahead(const FrameSource &source);
	void feed(const features::Frame &frame);

	int64_t frame_rate_;
	gestures::GestureEngine engine_;
	std::unique_ptr<model::GestureModel> in_step_;
	std::unique_ptr<model::ModelWorker> worker_;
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
	double heard_ = 0.0;				  // the position last advanced to, seconds
	double own_clock_ = 0.0;			  // advance_by's: how far past frame next_'s time it is, seconds
	int64_t late_ = 0;
	features::Frame last_frame_{};
};

} // namespace cadenza::performance
