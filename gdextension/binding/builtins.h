// Godot's builtin types as Cadenza uses them from C++.
//
// Value types (Vector3, Quaternion, ...) are plain structs with the engine's layout; the maths on
// them lives in the engine-independent core. Reference-like types (String, Array, ...) are opaque
// storage of the engine's size, built and destroyed through the engine's own constructors.
#pragma once

#include "api_layout.gen.h"
#include "binding/interface.h"

#include <cstring>
#include <string>
#include <string_view>

namespace gd {

struct Vector2 {
	float x = 0, y = 0;
};
struct Vector3 {
	float x = 0, y = 0, z = 0;
};
struct Quaternion {
	float x = 0, y = 0, z = 0, w = 1;
};
struct Basis {
	Vector3 rows[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
};
struct Transform3D {
	Basis basis;
	Vector3 origin;
};
struct Color {
	float r = 0, g = 0, b = 0, a = 1;
};
static_assert(sizeof(Vector2) == layout::Vector2_size);
static_assert(sizeof(Vector3) == layout::Vector3_size);
static_assert(sizeof(Quaternion) == layout::Quaternion_size);
static_assert(sizeof(Basis) == layout::Basis_size);
static_assert(sizeof(Transform3D) == layout::Transform3D_size);
static_assert(sizeof(Color) == layout::Color_size);

class Variant;

namespace detail {

// Tag for constructing storage that an engine function then initialises.
struct Uninitialized {};

struct Lifecycle {
	GDExtensionPtrConstructor construct_default = nullptr;
	GDExtensionPtrConstructor construct_copy = nullptr;
	GDExtensionPtrDestructor destroy = nullptr;
};
extern Lifecycle lifecycles[GDEXTENSION_VARIANT_TYPE_VARIANT_MAX];
extern GDExtensionVariantFromTypeConstructorFunc variant_from_type[GDEXTENSION_VARIANT_TYPE_VARIANT_MAX];
extern GDExtensionTypeFromVariantConstructorFunc variant_to_type[GDEXTENSION_VARIANT_TYPE_VARIANT_MAX];

// Loads constructors, destructors and Variant conversions; called once when the extension loads.
void load_builtins();
GDExtensionPtrBuiltInMethod builtin_method(GDExtensionVariantType type, const char *name, GDExtensionInt hash);

template <GDExtensionVariantType Type, size_t Size> class Builtin {
public:
	static constexpr GDExtensionVariantType variant_type = Type;

	Builtin() { lifecycles[Type].construct_default(opaque_, nullptr); }
	explicit Builtin(Uninitialized) {}
	Builtin(const Builtin &other) { copy_from(other); }
	Builtin(Builtin &&other) noexcept : Builtin() { swap(other); }
	Builtin &operator=(const Builtin &other) {
		if (this != &other) {
			lifecycles[Type].destroy(opaque_);
			copy_from(other);
		}
		return *this;
	}
	Builtin &operator=(Builtin &&other) noexcept {
		swap(other);
		return *this;
	}
	~Builtin() { lifecycles[Type].destroy(opaque_); }

	GDExtensionTypePtr ptr() { return opaque_; }
	GDExtensionConstTypePtr ptr() const { return opaque_; }

protected:
	void copy_from(const Builtin &other) {
		const GDExtensionConstTypePtr args[1] = {other.opaque_};
		lifecycles[Type].construct_copy(opaque_, args);
	}
	// The engine's builtins are relocatable handles: swapping the bytes swaps the values.
	void swap(Builtin &other) noexcept {
		alignas(8) unsigned char held[Size];
		std::memcpy(held, opaque_, Size);
		std::memcpy(opaque_, other.opaque_, Size);
		std::memcpy(other.opaque_, held, Size);
	}

	alignas(8) unsigned char opaque_[Size];
};

} // namespace detail

class StringName;

class String : public detail::Builtin<GDEXTENSION_VARIANT_TYPE_STRING, layout::String_size> {
public:
	using Builtin::Builtin;
	String(std::string_view utf8);
	String(const char *utf8) : String(std::string_view(utf8)) {}
	explicit String(const StringName &name);
	std::string utf8() const;
	int64_t length() const;
};

class StringName : public detail::Builtin<GDEXTENSION_VARIANT_TYPE_STRING_NAME, layout::StringName_size> {
public:
	using Builtin::Builtin;
	StringName(const char *utf8);
	StringName(const String &string);
	std::string utf8() const;
	// Interned: equal names share one engine pointer.
	bool operator==(const StringName &other) const { return std::memcmp(opaque_, other.opaque_, sizeof(opaque_)) == 0; }
};

class NodePath : public detail::Builtin<GDEXTENSION_VARIANT_TYPE_NODE_PATH, layout::NodePath_size> {
public:
	using Builtin::Builtin;
	NodePath(const String &path);
	NodePath(const char *path) : NodePath(String(path)) {}
	String to_string() const;
	bool is_empty() const;
};

class Array : public detail::Builtin<GDEXTENSION_VARIANT_TYPE_ARRAY, layout::Array_size> {
public:
	using Builtin::Builtin;
	int64_t size() const;
	Variant get(int64_t index) const;
	void set(int64_t index, const Variant &value);
	void append(const Variant &value);
	void clear();
};

class Dictionary : public detail::Builtin<GDEXTENSION_VARIANT_TYPE_DICTIONARY, layout::Dictionary_size> {
public:
	using Builtin::Builtin;
	int64_t size() const;
	bool has(const Variant &key) const;
	Variant get(const Variant &key) const;
	void set(const Variant &key, const Variant &value);
	Array keys() const;
};

namespace detail {

struct PackedHashes {
	GDExtensionInt size, resize;
};

constexpr PackedHashes packed_hashes(GDExtensionVariantType type) {
	using namespace builtin_hash;
	switch (type) {
		case GDEXTENSION_VARIANT_TYPE_PACKED_BYTE_ARRAY:
			return {PackedByteArray_size, PackedByteArray_resize};
		case GDEXTENSION_VARIANT_TYPE_PACKED_FLOAT32_ARRAY:
			return {PackedFloat32Array_size, PackedFloat32Array_resize};
		case GDEXTENSION_VARIANT_TYPE_PACKED_INT32_ARRAY:
			return {PackedInt32Array_size, PackedInt32Array_resize};
		case GDEXTENSION_VARIANT_TYPE_PACKED_VECTOR2_ARRAY:
			return {PackedVector2Array_size, PackedVector2Array_resize};
		case GDEXTENSION_VARIANT_TYPE_PACKED_VECTOR3_ARRAY:
			return {PackedVector3Array_size, PackedVector3Array_resize};
		default:
			return {PackedStringArray_size, PackedStringArray_resize};
	}
}

// Packed arrays differ only in element type and the interface functions that index them.
template <GDExtensionVariantType Type, size_t Size, typename Element, auto &Index, auto &IndexConst>
class PackedArray : public Builtin<Type, Size> {
public:
	using Builtin<Type, Size>::Builtin;
	int64_t size() const { return call_int(size_method(), this->ptr()); }
	bool is_empty() const { return size() == 0; }
	void resize(int64_t count) { call_int(resize_method(), this->ptr(), count); }
	Element *data() { return size() ? static_cast<Element *>(Index(this->ptr(), 0)) : nullptr; }
	const Element *data() const { return size() ? static_cast<const Element *>(IndexConst(this->ptr(), 0)) : nullptr; }
	// Unchecked, like std::vector's: the index must be below size().
	Element &operator[](int64_t i) { return *static_cast<Element *>(Index(this->ptr(), i)); }
	const Element &operator[](int64_t i) const { return *static_cast<const Element *>(IndexConst(this->ptr(), i)); }

private:
	static GDExtensionPtrBuiltInMethod size_method() {
		static const GDExtensionPtrBuiltInMethod method = builtin_method(Type, "size", packed_hashes(Type).size);
		return method;
	}
	static GDExtensionPtrBuiltInMethod resize_method() {
		static const GDExtensionPtrBuiltInMethod method = builtin_method(Type, "resize", packed_hashes(Type).resize);
		return method;
	}
	static int64_t call_int(GDExtensionPtrBuiltInMethod method, GDExtensionConstTypePtr self) {
		int64_t result = 0;
		method(const_cast<GDExtensionTypePtr>(self), nullptr, &result, 0);
		return result;
	}
	static void call_int(GDExtensionPtrBuiltInMethod method, GDExtensionTypePtr self, int64_t arg) {
		int64_t result = 0;
		const GDExtensionConstTypePtr args[1] = {&arg};
		method(self, args, &result, 1);
	}
};

} // namespace detail

using PackedByteArray = detail::PackedArray<GDEXTENSION_VARIANT_TYPE_PACKED_BYTE_ARRAY, layout::PackedByteArray_size,
		uint8_t, api::packed_byte_array_operator_index, api::packed_byte_array_operator_index_const>;
using PackedFloat32Array =
		detail::PackedArray<GDEXTENSION_VARIANT_TYPE_PACKED_FLOAT32_ARRAY, layout::PackedFloat32Array_size, float,
				api::packed_float32_array_operator_index, api::packed_float32_array_operator_index_const>;
using PackedInt32Array = detail::PackedArray<GDEXTENSION_VARIANT_TYPE_PACKED_INT32_ARRAY, layout::PackedInt32Array_size,
		int32_t, api::packed_int32_array_operator_index, api::packed_int32_array_operator_index_const>;
using PackedVector2Array =
		detail::PackedArray<GDEXTENSION_VARIANT_TYPE_PACKED_VECTOR2_ARRAY, layout::PackedVector2Array_size, Vector2,
				api::packed_vector2_array_operator_index, api::packed_vector2_array_operator_index_const>;
using PackedVector3Array =
		detail::PackedArray<GDEXTENSION_VARIANT_TYPE_PACKED_VECTOR3_ARRAY, layout::PackedVector3Array_size, Vector3,
				api::packed_vector3_array_operator_index, api::packed_vector3_array_operator_index_const>;

class PackedStringArray
		: public detail::PackedArray<GDEXTENSION_VARIANT_TYPE_PACKED_STRING_ARRAY, layout::PackedStringArray_size,
				  String, api::packed_string_array_operator_index, api::packed_string_array_operator_index_const> {
public:
	using PackedArray::PackedArray;
	void push_back(const String &value);
};

class Variant {
public:
	Variant() { api::variant_new_nil(ptr()); }
	Variant(const Variant &other) { api::variant_new_copy(ptr(), other.ptr()); }
	Variant(Variant &&other) noexcept : Variant() { std::swap(opaque_, other.opaque_); }
	Variant &operator=(const Variant &other);
	Variant &operator=(Variant &&other) noexcept {
		std::swap(opaque_, other.opaque_);
		return *this;
	}
	~Variant() { api::variant_destroy(ptr()); }

	// From any type the binding knows (bool, numbers, enums, builtins, engine objects, Ref<>).
	template <typename T> Variant(const T &value);
	Variant(const char *utf8) : Variant(String(utf8)) {}

	// To any type the binding knows; a value of another type converts as Godot would.
	template <typename T> T as() const;

	GDExtensionVariantType get_type() const { return api::variant_get_type(ptr()); }
	bool is_nil() const { return get_type() == GDEXTENSION_VARIANT_TYPE_NIL; }
	String stringify() const;

	GDExtensionVariantPtr ptr() { return opaque_.bytes; }
	GDExtensionConstVariantPtr ptr() const { return opaque_.bytes; }

private:
	struct Storage {
		alignas(8) unsigned char bytes[layout::Variant_size];
	} opaque_;
};

} // namespace gd
