#include "binding/builtins.h"

#include "binding/calls.h"
#include "binding/errors.h"

namespace gd {

namespace detail {

Lifecycle lifecycles[GDEXTENSION_VARIANT_TYPE_VARIANT_MAX];
GDExtensionVariantFromTypeConstructorFunc variant_from_type[GDEXTENSION_VARIANT_TYPE_VARIANT_MAX];
GDExtensionTypeFromVariantConstructorFunc variant_to_type[GDEXTENSION_VARIANT_TYPE_VARIANT_MAX];

namespace {
void load_lifecycle(GDExtensionVariantType type, int32_t copy_constructor) {
	lifecycles[type] = {api::variant_get_ptr_constructor(type, 0),
			api::variant_get_ptr_constructor(type, copy_constructor), api::variant_get_ptr_destructor(type)};
}
} // namespace

void load_builtins() {
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_STRING, layout::String_copy_constructor);
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_STRING_NAME, layout::StringName_copy_constructor);
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_NODE_PATH, layout::NodePath_copy_constructor);
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_ARRAY, layout::Array_copy_constructor);
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_DICTIONARY, layout::Dictionary_copy_constructor);
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_PACKED_BYTE_ARRAY, layout::PackedByteArray_copy_constructor);
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_PACKED_STRING_ARRAY, layout::PackedStringArray_copy_constructor);
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_PACKED_FLOAT32_ARRAY, layout::PackedFloat32Array_copy_constructor);
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_PACKED_INT32_ARRAY, layout::PackedInt32Array_copy_constructor);
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_PACKED_VECTOR2_ARRAY, layout::PackedVector2Array_copy_constructor);
	load_lifecycle(GDEXTENSION_VARIANT_TYPE_PACKED_VECTOR3_ARRAY, layout::PackedVector3Array_copy_constructor);
	for (int type = GDEXTENSION_VARIANT_TYPE_NIL + 1; type < GDEXTENSION_VARIANT_TYPE_VARIANT_MAX; ++type) {
		const auto t = static_cast<GDExtensionVariantType>(type);
		variant_from_type[type] = api::get_variant_from_type_constructor(t);
		variant_to_type[type] = api::get_variant_to_type_constructor(t);
	}
}

GDExtensionPtrBuiltInMethod builtin_method(GDExtensionVariantType type, const char *name, GDExtensionInt hash) {
	const StringName method(name);
	GDExtensionPtrBuiltInMethod found = api::variant_get_ptr_builtin_method(type, method.ptr(), hash);
	if (found == nullptr) {
		GD_ERROR(std::string("Cadenza: this Godot has no builtin method '") + name + "' with the expected signature.");
	}
	return found;
}

template <typename R, typename... Args>
R call_builtin(GDExtensionPtrBuiltInMethod method, GDExtensionConstTypePtr self, const Args &...args) {
	const GDExtensionConstTypePtr argv[sizeof...(Args) + 1] = {static_cast<GDExtensionConstTypePtr>(&args)..., nullptr};
	if constexpr (std::is_void_v<R>) {
		method(const_cast<GDExtensionTypePtr>(self), argv, nullptr, sizeof...(Args));
	} else {
		typename Traits<R>::Storage result{};
		method(const_cast<GDExtensionTypePtr>(self), argv, &result, sizeof...(Args));
		return Traits<R>::load(result);
	}
}

} // namespace detail

#define CADENZA_BUILTIN_METHOD(type_enum, type, method)                                                                \
	[] {                                                                                                               \
		static const GDExtensionPtrBuiltInMethod m =                                                                   \
				detail::builtin_method(type_enum, #method, builtin_hash::type##_##method);                             \
		return m;                                                                                                      \
	}()

String::String(std::string_view utf8) : Builtin(detail::Uninitialized{}) {
	api::string_new_with_utf8_chars_and_len2(ptr(), utf8.data(), static_cast<GDExtensionInt>(utf8.size()));
}

String::String(const StringName &name) : Builtin(detail::Uninitialized{}) {
	static const GDExtensionPtrConstructor from_string_name = api::variant_get_ptr_constructor(variant_type, 2);
	const GDExtensionConstTypePtr args[1] = {name.ptr()};
	from_string_name(ptr(), args);
}

std::string String::utf8() const {
	const GDExtensionInt length = api::string_to_utf8_chars(ptr(), nullptr, 0);
	std::string out(static_cast<size_t>(length), '\0');
	api::string_to_utf8_chars(ptr(), out.data(), length);
	return out;
}

bool NodePath::is_empty() const {
	return detail::call_builtin<bool>(
			CADENZA_BUILTIN_METHOD(GDEXTENSION_VARIANT_TYPE_NODE_PATH, NodePath, is_empty), ptr());
}

int64_t String::length() const {
	return detail::call_builtin<int64_t>(
			CADENZA_BUILTIN_METHOD(GDEXTENSION_VARIANT_TYPE_STRING, String, length), ptr());
}

StringName::StringName(const char *utf8) : Builtin(detail::Uninitialized{}) {
	api::string_name_new_with_utf8_chars(ptr(), utf8);
}

StringName::StringName(const String &string) : Builtin(detail::Uninitialized{}) {
	static const GDExtensionPtrConstructor from_string = api::variant_get_ptr_constructor(variant_type, 2);
	const GDExtensionConstTypePtr args[1] = {string.ptr()};
	from_string(ptr(), args);
}

std::string StringName::utf8() const {
	return String(*this).utf8();
}

NodePath::NodePath(const String &path) : Builtin(detail::Uninitialized{}) {
	static const GDExtensionPtrConstructor from_string = api::variant_get_ptr_constructor(variant_type, 2);
	const GDExtensionConstTypePtr args[1] = {path.ptr()};
	from_string(ptr(), args);
}

String NodePath::to_string() const {
	return Variant(*this).as<String>();
}

int64_t Array::size() const {
	return detail::call_builtin<int64_t>(CADENZA_BUILTIN_METHOD(GDEXTENSION_VARIANT_TYPE_ARRAY, Array, size), ptr());
}

Variant Array::get(int64_t index) const {
	const auto *element = static_cast<const Variant *>(api::array_operator_index_const(ptr(), index));
	if (element == nullptr) {
		GD_ERROR("Array index " + std::to_string(index) + " is out of range.");
		return Variant();
	}
	return *element;
}

void Array::set(int64_t index, const Variant &value) {
	auto *element = static_cast<Variant *>(api::array_operator_index(ptr(), index));
	if (element == nullptr) {
		GD_ERROR("Array index " + std::to_string(index) + " is out of range.");
		return;
	}
	*element = value;
}

void Array::append(const Variant &value) {
	detail::call_builtin<void>(CADENZA_BUILTIN_METHOD(GDEXTENSION_VARIANT_TYPE_ARRAY, Array, append), ptr(), value);
}

void Array::clear() {
	detail::call_builtin<void>(CADENZA_BUILTIN_METHOD(GDEXTENSION_VARIANT_TYPE_ARRAY, Array, clear), ptr());
}

int64_t Dictionary::size() const {
	return detail::call_builtin<int64_t>(
			CADENZA_BUILTIN_METHOD(GDEXTENSION_VARIANT_TYPE_DICTIONARY, Dictionary, size), ptr());
}

bool Dictionary::has(const Variant &key) const {
	return detail::call_builtin<bool>(
			CADENZA_BUILTIN_METHOD(GDEXTENSION_VARIANT_TYPE_DICTIONARY, Dictionary, has), ptr(), key);
}

Variant Dictionary::get(const Variant &key) const {
	return has(key) ? *static_cast<const Variant *>(
							  api::dictionary_operator_index(const_cast<GDExtensionTypePtr>(ptr()), key.ptr()))
					: Variant();
}

void Dictionary::set(const Variant &key, const Variant &value) {
	*static_cast<Variant *>(api::dictionary_operator_index(ptr(), key.ptr())) = value;
}

Array Dictionary::keys() const {
	return detail::call_builtin<Array>(
			CADENZA_BUILTIN_METHOD(GDEXTENSION_VARIANT_TYPE_DICTIONARY, Dictionary, keys), ptr());
}

void PackedStringArray::push_back(const String &value) {
	detail::call_builtin<bool>(
			CADENZA_BUILTIN_METHOD(GDEXTENSION_VARIANT_TYPE_PACKED_STRING_ARRAY, PackedStringArray, push_back), ptr(),
			value);
}

Variant &Variant::operator=(const Variant &other) {
	if (this != &other) {
		api::variant_destroy(ptr());
		api::variant_new_copy(ptr(), other.ptr());
	}
	return *this;
}

String Variant::stringify() const {
	String out;
	api::variant_stringify(ptr(), out.ptr());
	return out;
}

} // namespace gd
