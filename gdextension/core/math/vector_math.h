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
	// The shortest rotation turning direction `from` onto direction `to` (neither need be unit).
	static Quat between(Vec3 from, Vec3 to) {
		const float lengths = std::sqrt(from.dot(from) * to.dot(to));
		if (lengths == 0.0f) {
			return {};
		}
		const float w = lengths + from.dot(to);
		if (w < 1e-6f * lengths) { // opposite: a half turn about any axis across `from`
			const Vec3 axis =
					std::fabs(from.x) > std::fabs(from.z) ? Vec3{-from.y, from.x, 0.0f} : Vec3{0.0f, -from.z, from.y};
			return from_axis_angle(axis * (1.0f / axis.length()), 3.14159265358979f);
		}
		const Vec3 c = from.cross(to);
		return Quat{c.x, c.y, c.z, w}.normalized();
	}
	Quat normalized() const {
		const float n = std::sqrt(x * x + y * y + z * z + w * w);
		return {x / n, y / n, z / n, w / n};
	}
	Quat inverse() const { return {-x, -y, -z, w}; } // of a unit quaternion
	// The rotation vector (axis times angle, angle in [0, pi]): the inverse of from_rotation_vector.
	Vec3 rotation_vector() const {
		const Quat q = w < 0.0f ? Quat{-x, -y, -z, -w} : *this;
		const float s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
		if (s < 1e-12f) {
			return {2.0f * q.x, 2.0f * q.y, 2.0f * q.z};
		}
		const float angle = 2.0f * std::atan2(s, q.w);
		return Vec3{q.x, q.y, q.z} * (angle / s);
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
