// MusicGestureModifier3D: moves the upper body of its parent Skeleton3D to music. It runs after any
// AnimationPlayer/AnimationTree on the skeleton and applies the engine's `influence`.
#pragma once

#include "binding/class_db.h"
#include "core/body/canonical_body.h"
#include "core/gestures/breathing.h"

#include <array>

namespace cadenza {

class MusicGestureModifier3D : public gd::Extension<MusicGestureModifier3D, gd::SkeletonModifier3D> {
public:
	static constexpr const char *class_name = "MusicGestureModifier3D";
	static void bind_members(gd::ClassBinder<MusicGestureModifier3D> &b);

	void set_expressiveness(double value);
	double get_expressiveness() const;
	void set_breathing_depth(double degrees);
	double get_breathing_depth() const;
	void set_breathing_rate(double breaths_per_minute);
	double get_breathing_rate() const;
	void set_bone_map(const gd::Ref<gd::BoneMap> &bone_map);
	gd::Ref<gd::BoneMap> get_bone_map() const;

	// Canonical joints the skeleton lacks (empty when all 14 are mapped).
	gd::PackedStringArray get_missing_bones() const;
	// Back to the start of the performance: time zero, bones looked up again.
	void reset();

	void _notification(int what);
	gd::PackedStringArray _get_configuration_warnings() const;
	void _skeleton_changed(gd::Skeleton3D old_skeleton, gd::Skeleton3D new_skeleton);
	void _process_modification_with_delta(double delta);

private:
	// Looks the canonical joints up on `skeleton`; emits skeleton_bound. Not per frame: only when
	// the skeleton or its bone count changed.
	void bind_bones(gd::Skeleton3D skeleton);
	// The skeleton's name for a canonical joint: through bone_map when it maps the joint.
	gd::String skeleton_bone_name(const body::JointInfo &joint) const;

	double expressiveness_ = 1.0;
	gestures::BreathingParameters breathing_parameters_;
	gestures::Breathing breathing_;
	gd::Ref<gd::BoneMap> bone_map_;

	GDExtensionObjectPtr bound_skeleton_ = nullptr;
	int64_t bound_bone_count_ = -1;
	std::array<int32_t, body::joint_count> bones_{};
};

} // namespace cadenza
