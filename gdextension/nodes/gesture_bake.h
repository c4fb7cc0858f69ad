// GestureBake: a MusicGestureModifier3D's gestures to a stream or a MIDI file, baked into an
// Animation a slice at a time, so an editor dialog can show progress and stay responsive. A stream
// is analysed on a worker thread (StreamAnalysis); a MIDI file's frames are its symbolic analysis,
// made before (MidiSequence::frames). process() turns the frames analysed so far into keys on the
// calling thread, through the same PerformanceStepper the modifier plays with, asked for each key's
// time as the modifier asks for the heard position, with the model run in step with the frames.
// Made by MusicGestureModifier3D.start_bake(); bake_animation() runs one to the end.
#pragma once

#include "binding/class_db.h"
#include "core/model/gesture_model.h"
#include "core/performance/performance_stepper.h"
#include "nodes/skeleton_retarget.h"
#include "nodes/stream_analysis.h"

#include <array>
#include <memory>
#include <vector>

namespace cadenza {

class GestureBake : public gd::Extension<GestureBake, gd::RefCounted> {
public:
	static constexpr const char *class_name = "GestureBake";
	static void bind_members(gd::ClassBinder<GestureBake> &b);

	// What the modifier bakes with, checked by it.
	struct Setup {
		gd::Skeleton3D skeleton;
		gd::Ref<gd::BoneMap> bone_map;
		gestures::GestureProfile profile;
		std::unique_ptr<model::GestureModel> model; // null: procedural only
		gd::Ref<gd::AudioStream> stream;			// with a length; or null, and:
		std::vector<features::Frame> frames;		// the music's frames, made before (a MIDI file's)
		double length_seconds = 0.0;				// how long they last
		int64_t fps = 30;
		int64_t frame_rate = 100; // feature frames per second, as the modifier steps them
	};
	// Reads the skeleton and starts analysing; on a new instance, main thread.
	void start(Setup setup);

	// Makes keys for up to `max_msec` milliseconds (fewer when the analysis has not got further).
	// True once the bake is finished, well or not.
	bool process(double max_msec);
	// Blocks until finished.
	void finish();
	bool is_finished() const { return finished_; }
	// The share of keys made, 0 to 1.
	double get_progress() const;
	// The baked animation once finished; null before, and if the stream could not be analysed.
	gd::Ref<gd::Animation> get_animation() const;

private:
	void add_key();

	std::unique_ptr<performance::FrameSource> source_;
	StreamAnalysis *analysis_ = nullptr; // source_, when it is a stream's
	std::unique_ptr<performance::PerformanceStepper> stepper_;
	SkeletonRetarget retarget_;
	gd::Ref<gd::Animation> animation_;
	std::array<int64_t, body::joint_count> tracks_{};
	int64_t hips_position_track_ = -1;
	int64_t fps_ = 30;
	int64_t keys_ = 0, next_key_ = 0;
	bool finished_ = true; // until started
};

} // namespace cadenza
