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
	friend Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
	Vec3 &operator+=(Vec3 b) { return *this = *this + b; }
	friend bool operator==(Vec3 a, Vec3 b) = default;
	float dot(Vec3 b) const { return x * b.x + y * b.y + z * b.z; }
	Vec3 cross(Vec3 b) const { return {y * b.z - z * b.y, z * b.x - x * b.z, x * b.y - y * b.x}; }
	float length() const { return std::sqrt(x * x + y * y + z * z); }
};

inline Vec3 lerp(Vec3 a, Vec3 b, float t) {
	return a + (b - a) * t;
}

struct Quat {
	float x = 0, y = 0, z = 0, w = 1;

	// Rotation by `angle` radians about the unit vector `axis`.
	static Quat from_axis_angle(Vec3 axis, float angle) {
		const float s = std::sin(angle * 0.5f);
		return {axis.x * s, axis.y * s, axis.z * s, std::cos(angle * 0.5f)};
	}
	// The rotation about `v`'s direction by |v| radians (the exponential map).
	static Quat from_rotation_vector(Vec3 v) {
		const float angle = v.length();
		return angle > 0.0f ? from_axis_angle(v * (1.0f / angle), angle) : Quat{};
	}
	// Hamilton product: applies b first, then a (as Godot's Quaternion * Quaternion).
	friend Quat operator*(Quat a, Quat b) {
		return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y + a.y * b.w + a.z * b.x - a.x * b.z,
				a.w * b.z + a.z * b.w + a.x * b.y - a.y * b.x, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
	}
	Vec3 rotate(Vec3 v) const {
		const Vec3 u{x, y, z};
		const Vec3 t = u.cross(v) * 2.0f;
		return v + t * w + u.cross(t);
	}
	// The angle in radians of this (unit) rotation, in [0, pi].
	float angle() const { return 2.0f * std::acos(std::fmin(1.0f, std::fabs(w))); }
};

} // namespace cadenza
