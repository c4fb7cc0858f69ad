#include "core/math/vector_math.h"

#include <doctest/doctest.h>

#include <numbers>

using cadenza::Quat;
using cadenza::Vec3;

TEST_CASE("quaternion product composes rotations about one axis by adding angles") {
	const Quat a = Quat::from_axis_angle({0, 1, 0}, 0.3f);
	const Quat b = Quat::from_axis_angle({0, 1, 0}, 0.5f);
	const Quat ab = a * b;
	const Quat expected = Quat::from_axis_angle({0, 1, 0}, 0.8f);
	CHECK(ab.x == doctest::Approx(expected.x));
	CHECK(ab.y == doctest::Approx(expected.y));
	CHECK(ab.z == doctest::Approx(expected.z));
	CHECK(ab.w == doctest::Approx(expected.w));
	CHECK(ab.angle() == doctest::Approx(0.8f));
}

TEST_CASE("quaternion product is not commutative for different axes") {
	const Quat x = Quat::from_axis_angle({1, 0, 0}, std::numbers::pi_v<float> / 2);
	const Quat y = Quat::from_axis_angle({0, 1, 0}, std::numbers::pi_v<float> / 2);
	const Quat xy = x * y, yx = y * x;
	CHECK(xy.z == doctest::Approx(-yx.z));
	CHECK(xy.z != doctest::Approx(0.0f));
}
