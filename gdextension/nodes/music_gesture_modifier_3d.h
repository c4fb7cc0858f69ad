// MusicGestureModifier3D: moves the upper body of its parent Skeleton3D to music. It runs after any
// AnimationPlayer/AnimationTree on the skeleton, adds the procedural gestures to whatever pose they
// set, and applies the engine's `influence`.
//
// Music comes from the AudioStreamPlayer (or AudioStreamPlayer3D) `source` points at: its stream is
// analysed ahead on a worker thread (StreamAnalysis), and each frame the gestures are stepped to
// the position the listener hears. A crowd listening to one player shares its analysis and its
// clock (PlayerClock: the player asked once a frame), and no frame looks anything up in the scene.
// A player of a stream without a length (a microphone, a generator) is captured live from its bus,
// as is `bus` itself when no source is set (LiveAnalysis). With midi_input, notes played live on a
// MIDI instrument (InputEventMIDI) drive it whenever no player plays. Without music the character
// breathes. A learned model (models/FORMAT.md) runs on a worker thread shared by every modifier
// that uses the same model, in one batched run (ModelWorker), and joins the mix. Under the movie
// writer (`--write-movie`) the stream's analysis is waited for and the model runs in step, so a
// render does not depend on how the threads kept up and is the same every time. The stepping
// itself, the same as a bake's and the command line's, is core/performance/performance_stepper.h.
#pragma once

#include "binding/class_db.h"
#include "core/midi/symbolic_analyzer.h"
#include "core/performance/performance_stepper.h"
#include "nodes/gesture_bake.h"
#include "nodes/gesture_model_resource.h"
#include "nodes/gesture_profile.h"
#include "nodes/live_analysis.h"
#include "nodes/player_clock.h"
#include "nodes/skeleton_retarget.h"
#include "nodes/stream_analysis.h"

#include <memory>

namespace cadenza {

class MusicGestureModifier3D : public gd::Extension<MusicGestureModifier3D, gd::SkeletonModifier3D> {
public:
	static constexpr const char *class_name = "MusicGestureModifier3D";
	static void bind_members(gd::ClassBinder<MusicGestureModifier3D> &b);

	void set_model(const gd::Ref<GestureModelResource> &model);
	gd::Ref<GestureModelResource> get_model() const;
	void set_source(const gd::NodePath &source);
	gd::NodePath get_source() const;
	void set_bus(const gd::StringName &bus);
	gd::StringName get_bus() const;
	void set_midi_input(bool enabled);
	bool is_midi_input_enabled() const;
	void set_profile(const gd::Ref<GestureProfile> &profile);
	gd::Ref<GestureProfile> get_profile() const;
	void set_expressiveness(double value);
	double get_expressiveness() const;
	void set_bone_map(const gd::Ref<gd::BoneMap> &bone_map);
	gd::Ref<gd::BoneMap> get_bone_map() const;

	// Canonical joints the skeleton lacks (empty when all 14 are mapped).
	gd::PackedStringArray get_missing_bones() const;
	void set_editor_preview(bool enabled);
	bool is_editor_preview_enabled() const;

	// The latest feature frame the gestures stepped on, by channel name.
	gd::Dictionary get_features() const;
	// The mix shares, region masks and gesture weights in use now (gliding towards the profile's,
	// expressiveness applied), by GestureProfile property name.
	gd::Dictionary get_gesture_weights() const;
	// Back to the start of a performance: gestures at rest, bones looked up again.
	void reset();
	// How many scene look-ups of sources, shared-registry look-ups and queries of players every
	// modifier has made so far: what a frame of a crowd costs the engine, for tests and profiling.
	static gd::Dictionary get_frame_counters();
	// How many steps the learned model's prediction was not ready in time since the model was set
	// (the latest earlier one stood in): the model's thread did not keep up on this machine.
	int64_t get_late_predictions() const { return stepper_.late_predictions(); }
	// The gestures this modifier would make to `music` (an AudioStream with a length, or a
	// MidiSequence: its notes as a player's, beats from their timing), as an Animation with a
	// rotation track per mapped bone (and the Hips position) keyed `fps` times a second, from the
	// bones' rests.
	gd::Ref<gd::Animation> bake_animation(const gd::Ref<gd::RefCounted> &music, int64_t fps);
	// The same bake, made a slice at a time by the returned GestureBake's process(), for progress.
	gd::Ref<GestureBake> start_bake(const gd::Ref<gd::RefCounted> &music, int64_t fps);

	void _notification(int what);
	void _input(const gd::Ref<gd::InputEvent> &event);
	gd::PackedStringArray _get_configuration_warnings() const;
	void _skeleton_changed(gd::Skeleton3D old_skeleton, gd::Skeleton3D new_skeleton);
	void _process_modification_with_delta(double delta);
	// Hides `bus` while a source is set: only the source's own bus is listened to then.
	void _validate_property(gd::PropertyInfo &property) const;
	// `model` given as a file path, as scenes saved before it was a resource hold it (and scripts
	// may set it): the file is read now, as a GestureModel of that path.
	bool _set(const gd::StringName &name, const gd::Variant &value);

	static constexpr int64_t frame_rate = 100; // feature frames per second

private:
	// A stepper whose performances share their hearing of the music with the other modifiers'.
	static performance::PerformanceStepper sharing_stepper();
	// The player `source` names, or a null handle: a scene look-up.
	gd::Node source_player() const;
	// The clock of the player `source` names, looked up again only when that may have changed; null
	// without one.
	PlayerClock *source_clock();
	// The profile's values to the stepper, when the profile or its values changed since.
	void follow_profile();
	// While the source finds no player, it is looked for again this often (a player added later).
	static constexpr int64_t source_retry_frames = 30;
	// The live analysis of `bus` (null: none), made when the bus changes; null in the editor and
	// when the bus cannot be listened to (said once).
	const LiveAnalysis *listen_live(const gd::StringName *bus);
	struct Signals;	  // the stepper's events, emitted as signals
	struct LiveNotes; // live MIDI as the stepper's frames
	void emit_events(const gestures::GestureEvents &events);
	// Says once that the model failed.
	void check_model();
	gestures::GestureProfile effective_profile() const;
	void bind_skeleton(const gd::Skeleton3D &skeleton);
	// Makes the runtime model from `model_`; on failure says why once and leaves the gestures procedural.
	void load_model();
	void refuse_model(const std::string &problem);
	std::unique_ptr<model::GestureModel> read_model(std::string *error) const;
	// A started GestureBake, or null after saying what is wrong (`method` names the caller).
	gd::Ref<GestureBake> make_bake(const gd::Ref<gd::RefCounted> &music, int64_t fps, const char *method) const;

	gd::Ref<GestureModelResource> model_;
	std::string model_problem_; // why the model is not used, for the configuration warning
	gd::NodePath source_;
	gd::StringName bus_; // listened to when source_ is empty
	bool has_bus_ = false;
	std::unique_ptr<midi::SymbolicAnalyzer> midi_; // while midi_input is on
	gd::Ref<GestureProfile> profile_;
	bool profile_stale_ = true;		// the stepper's profile is not profile_'s values now
	uint64_t profile_revision_ = 0; // of profile_'s values the stepper has
	std::shared_ptr<PlayerClock> player_clock_;
	bool source_stale_ = true;		   // source_ must be looked up again
	int64_t source_looked_up_ = -1000; // the process frame of the last look-up
	double expressiveness_ = 1.0;
	bool editor_preview_ = true;
	gd::Ref<gd::BoneMap> bone_map_;

	performance::PerformanceStepper stepper_ = sharing_stepper();
	std::shared_ptr<StreamAnalysis> analysis_;
	std::shared_ptr<LiveAnalysis> live_;
	std::string live_problem_; // why live_ could not be made, for the configuration warning
	gd::StringName failed_bus_;
	SkeletonRetarget retarget_;
	int64_t beats_ = 0;
};

} // namespace cadenza
