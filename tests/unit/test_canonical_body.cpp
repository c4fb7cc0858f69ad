#include "core/body/canonical_body.h"

#include <doctest/doctest.h>

#include <set>
#include <string>

using namespace cadenza;
using namespace cadenza::body;

TEST_CASE("the canonical body has 14 uniquely named joints, parents before children") {
	std::set<std::string> names;
	for (size_t i = 0; i < joints().size(); ++i) {
		const JointInfo &joint = joints()[i];
		names.insert(std::string(joint.name));
		CHECK(joint.parent < static_cast<int>(i));
		if (i > 0) {
			CHECK(joint.parent >= 0);
		}
	}
	CHECK(names.size() == joint_count);
	CHECK(joints()[0].parent == -1);
}

TEST_CASE("find_joint maps every name back to its joint and rejects others") {
	for (size_t i = 0; i < joints().size(); ++i) {
		const auto found = find_joint(joints()[i].name);
		REQUIRE(found.has_value());
		CHECK(static_cast<size_t>(*found) == i);
	}
	CHECK_FALSE(find_joint("LeftFoot").has_value());
	CHECK_FALSE(find_joint("head").has_value());
}

TEST_CASE("rest pose: the spine rises, the arms mirror each other across the midline") {
	const Joint chain[] = {Joint::Hips, Joint::Spine, Joint::Chest, Joint::UpperChest, Joint::Neck, Joint::Head};
	for (size_t i = 1; i < std::size(chain); ++i) {
		CHECK(rest_position(chain[i]).y > rest_position(chain[i - 1]).y);
		CHECK(rest_position(chain[i]).x == 0.0f);
	}
	const Joint left[] = {Joint::LeftShoulder, Joint::LeftUpperArm, Joint::LeftLowerArm, Joint::LeftHand};
	const Joint right[] = {Joint::RightShoulder, Joint::RightUpperArm, Joint::RightLowerArm, Joint::RightHand};
	for (size_t i = 0; i < std::size(left); ++i) {
		const Vec3 l = rest_position(left[i]), r = rest_position(right[i]);
		CHECK(l.x > 0.0f); // the character's left is +X
		CHECK(l.x == doctest::Approx(-r.x));
		CHECK(l.y == doctest::Approx(r.y));
		CHECK(info(left[i]).region == Region::LeftArm);
		CHECK(info(right[i]).region == Region::RightArm);
	}
}

TEST_CASE("rest positions scale with body height") {
	const Vec3 reference = rest_position(Joint::Head);
	const Vec3 child = rest_position(Joint::Head, reference_height / 2);
	CHECK(child.y == doctest::Approx(reference.y / 2));
	CHECK(reference.y > 1.4f);
	CHECK(reference.y < reference_height);
}
