// CadenzaHumanoid: script access to the canonical upper body (names, rest pose, a test skeleton).
#pragma once

#include "binding/class_db.h"

namespace cadenza {

class CadenzaHumanoid : public gd::Extension<CadenzaHumanoid, gd::Object> {
public:
	static constexpr const char *class_name = "CadenzaHumanoid";
	static void bind_members(gd::ClassBinder<CadenzaHumanoid> &b);

	static gd::PackedStringArray joint_names();
	static int64_t build_skeleton(gd::Skeleton3D skeleton, double height);
};

} // namespace cadenza
