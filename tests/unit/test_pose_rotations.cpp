#include "core/body/pose_rotations.h"

#include <doctest/doctest.h>

#include <random>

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
