// The small amount of 3D maths the core needs, in Godot's conventions (Y up, right-handed,
// quaternions as x, y, z, w) so values cross into the engine unchanged.
#pragma once

#include <cmath>

namespace cadenza {

struct Vec3 {
	float x = 0, y = 0, z = 0;

	friend Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
	friend Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
	friend Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
	friend bool operator==(Vec3 a, Vec3 b) = default;
	float length() const { return std::sqrt(x * x + y * y + z * z); }
};

struct Quat {
	float x = 0, y = 0, z = 0, w = 1;

	// Rotation by `angle` radians about the unit vector `axis`.
	static Quat from_axis_angle(Vec3 axis, float angle) {
		const float s = std::sin(angle * 0.5f);
		return {axis.x * s, axis.y * s, axis.z * s, std::cos(angle * 0.5f)};
	}
	// Hamilton product: applies b first, then a (as Godot's Quaternion * Quaternion).
	friend Quat operator*(Quat a, Quat b) {
		return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y + a.y * b.w + a.z * b.x - a.x * b.z,
				a.w * b.z + a.z * b.w + a.x * b.y - a.y * b.x, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
	}
	// The angle in radians of this (unit) rotation, in [0, pi].
	float angle() const { return 2.0f * std::acos(std::fmin(1.0f, std::fabs(w))); }
};

} // namespace cadenza
