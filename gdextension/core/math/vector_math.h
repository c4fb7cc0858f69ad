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
	// The rotation of a matrix given by its rows (any scale in it is ignored).
	static Quat from_rows(Vec3 r0, Vec3 r1, Vec3 r2) {
		// Columns are the rotated axes; normalise them so scaled bones still give a rotation.
		Vec3 c0{r0.x, r1.x, r2.x}, c1{r0.y, r1.y, r2.y}, c2{r0.z, r1.z, r2.z};
		c0 = c0 * (1.0f / c0.length());
		c1 = c1 * (1.0f / c1.length());
		c2 = c2 * (1.0f / c2.length());
		const float trace = c0.x + c1.y + c2.z;
		Quat q;
		if (trace > 0.0f) {
			const float s = 0.5f / std::sqrt(trace + 1.0f);
			q = {(c1.z - c2.y) * s, (c2.x - c0.z) * s, (c0.y - c1.x) * s, 0.25f / s};
		} else if (c0.x > c1.y && c0.x > c2.z) {
			const float s = 2.0f * std::sqrt(1.0f + c0.x - c1.y - c2.z);
			q = {0.25f * s, (c1.x + c0.y) / s, (c2.x + c0.z) / s, (c1.z - c2.y) / s};
		} else if (c1.y > c2.z) {
			const float s = 2.0f * std::sqrt(1.0f + c1.y - c0.x - c2.z);
			q = {(c1.x + c0.y) / s, 0.25f * s, (c2.y + c1.z) / s, (c2.x - c0.z) / s};
		} else {
			const float s = 2.0f * std::sqrt(1.0f + c2.z - c0.x - c1.y);
			q = {(c2.x + c0.z) / s, (c2.y + c1.z) / s, 0.25f * s, (c0.y - c1.x) / s};
		}
		return q.normalized();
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
