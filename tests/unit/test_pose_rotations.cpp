#include "core/body/pose_rotations.h"
#include "core/body/retarget.h"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <utility>

using namespace cadenza;
using body::Joint;

namespace {

body::Positions rest() {
	body::Positions p;
	for (size_t j = 0; j < p.size(); ++j) {
		p[j] = body::rest_position(static_cast<Joint>(j));
	}
	return p;
}

// A pianist-like reference: elbows bent, forearms forward, a slight stoop; not collinear anywhere.
body::Positions bent_reference() {
	std::array<Quat, body::joint_count> r;
	r[static_cast<size_t>(Joint::Spine)] = Quat::from_axis_angle({1, 0, 0}, 0.2f);
	r[static_cast<size_t>(Joint::LeftUpperArm)] = Quat::from_axis_angle({0, 0, 1}, -1.2f);
	r[static_cast<size_t>(Joint::LeftLowerArm)] = Quat::from_axis_angle({0, 1, 0}, -1.4f);
	r[static_cast<size_t>(Joint::RightUpperArm)] = Quat::from_axis_angle({0, 0, 1}, 1.2f);
	r[static_cast<size_t>(Joint::RightLowerArm)] = Quat::from_axis_angle({0, 1, 0}, 1.4f);
	return body::posed_positions(r);
}

Vec3 direction(Vec3 v) {
	return v * (1.0f / v.length());
}

} // namespace

TEST_CASE("the reference pose itself needs no rotation") {
	const auto reference = bent_reference();
	for (const Quat &q : body::pose_rotations(reference, reference)) {
		CHECK(q.angle() < 1e-3f);
	}
}

TEST_CASE("a pose with joints on top of each other gives finite rotations") {
	// What a model predicting all zeros gives (found by tests/fuzz/fuzz_model.cpp): no bone has a
	// direction, the shoulder line included.
	body::Positions collapsed{};
	for (const body::Positions &pose : {collapsed, rest()}) {
		for (const body::Positions &reference : {rest(), collapsed}) {
			for (const Quat &q : body::pose_rotations(reference, pose)) {
				CHECK((std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w)));
			}
		}
	}
}

TEST_CASE("rotations recovered from a posed body reproduce every bone's direction") {
	std::mt19937 rng(11);
	std::uniform_real_distribution<float> angle(-0.6f, 0.6f);
	for (const auto &reference : {rest(), bent_reference()}) {
		for (int trial = 0; trial < 50; ++trial) {
			std::array<Quat, body::joint_count> truth;
			for (Quat &q : truth) {
				q = Quat::from_rotation_vector({angle(rng), angle(rng), angle(rng)});
			}
			const auto pose = body::reference_posed_positions(reference, truth);
			const auto recovered = body::pose_rotations(reference, pose);
			const auto again = body::reference_posed_positions(reference, recovered);
			for (size_t j = 1; j < pose.size(); ++j) {
				const auto parent = static_cast<size_t>(body::joints()[j].parent);
				CAPTURE(j);
				const Vec3 want = direction(pose[j] - pose[parent]), got = direction(again[j] - again[parent]);
				CHECK((want - got).length() < 2e-3f);
			}
		}
	}
}

TEST_CASE("a nod of the neck is found as a neck rotation about the character's X axis") {
	const auto reference = rest();
	std::array<Quat, body::joint_count> nod;
	nod[static_cast<size_t>(Joint::Neck)] = Quat::from_axis_angle({1, 0, 0}, 0.3f);
	const auto recovered = body::pose_rotations(reference, body::posed_positions(nod));
	const Vec3 v = recovered[static_cast<size_t>(Joint::Neck)].rotation_vector();
	CHECK(v.x == doctest::Approx(0.3f).epsilon(1e-3));
	CHECK(std::abs(v.y) < 1e-4f);
	CHECK(std::abs(v.z) < 1e-4f);
	CHECK(recovered[static_cast<size_t>(Joint::Head)].angle() == 0.0f); // no child: nothing to aim
}

TEST_CASE("a torso twist is kept through the shoulder line") {
	const auto reference = rest();
	std::array<Quat, body::joint_count> twist;
	twist[static_cast<size_t>(Joint::UpperChest)] = Quat::from_axis_angle({0, 1, 0}, 0.4f);
	const auto recovered = body::pose_rotations(reference, body::posed_positions(twist));
	CHECK(recovered[static_cast<size_t>(Joint::UpperChest)].rotation_vector().y == doctest::Approx(0.4f).epsilon(1e-3));
}

TEST_CASE("rotation vectors and quaternions convert both ways") {
	std::mt19937 rng(5);
	std::uniform_real_distribution<float> c(-1.5f, 1.5f);
	for (int i = 0; i < 200; ++i) {
		const Vec3 v{c(rng), c(rng), c(rng)};
		const Vec3 back = Quat::from_rotation_vector(v).rotation_vector();
		CHECK((back - v).length() < 1e-4f);
	}
	const Quat half = Quat::between({1, 0, 0}, {-1, 0, 0});
	CHECK(half.rotate({1, 0, 0}).x == doctest::Approx(-1.0f));
}

TEST_CASE("retargeting: rigs with different rest axes move the same in skeleton space") {
	// Two two-bone chains with the same joint positions: one with identity rests, one whose bones
	// have Blender-style axes (Y along the bone, rolled). The same canonical offsets on both must
	// give the same skeleton-space rotation of each bone relative to its rest.
	const Quat blender_parent = Quat::from_axis_angle({0, 0, 1}, 0.7f) * Quat::from_axis_angle({0, 1, 0}, 1.1f);
	const Quat blender_child = Quat::from_axis_angle({1, 0, 0}, -0.4f) * blender_parent;
	const Vec3 parent_offset{0.1f, -0.2f, 0.05f}, child_offset{-0.3f, 0.1f, 0.2f};
	auto world = [&](Quat parent_rest, Quat child_rest) {
		// Local rests as a rig stores them, posed at rest, then offset as the modifier does.
		const Quat parent_local = body::offset_pose(parent_rest, parent_rest, parent_offset);
		const Quat child_local = body::offset_pose(parent_rest.inverse() * child_rest, child_rest, child_offset);
		const Quat parent_world = parent_local, child_world = parent_local * child_local;
		// Motion relative to rest, in skeleton space.
		return std::pair{parent_world * parent_rest.inverse(), child_world * child_rest.inverse()};
	};
	const auto [plain_parent, plain_child] = world({}, {});
	const auto [rig_parent, rig_child] = world(blender_parent, blender_child);
	for (const Vec3 probe : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
		CHECK((plain_parent.rotate(probe) - rig_parent.rotate(probe)).length() < 1e-5f);
		CHECK((plain_child.rotate(probe) - rig_child.rotate(probe)).length() < 1e-5f);
	}
	// And the identity rig turns exactly by the offsets.
	CHECK((plain_parent.rotation_vector() - parent_offset).length() < 1e-5f);
}

TEST_CASE("a rotation matrix's quaternion, scale ignored") {
	const Quat q = Quat::from_axis_angle(Vec3{1, 2, 3} * (1.0f / std::sqrt(14.0f)), 2.5f);
	const Vec3 x = q.rotate({1, 0, 0}) * 2.0f, y = q.rotate({0, 1, 0}) * 0.5f, z = q.rotate({0, 0, 1}) * 3.0f;
	const Quat back = Quat::from_rows({x.x, y.x, z.x}, {x.y, y.y, z.y}, {x.z, y.z, z.z});
	for (const Vec3 probe : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.3f, -0.2f, 0.9f}}) {
		CHECK((back.rotate(probe) - q.rotate(probe)).length() < 1e-5f);
	}
}
