// How C++ values cross into the engine and back: object handles, Ref<>, and the one table of type
// traits that ptrcalls, Variant conversions and method registration all use.
#pragma once

#include "binding/builtins.h"

#include <tuple>
#include <type_traits>
#include <utility>

namespace gd {

namespace detail {

// Base of the generated engine-class wrappers: a non-owning handle on an engine Object.
class ObjectHandle {
public:
	ObjectHandle() = default;
	explicit ObjectHandle(GDExtensionObjectPtr object) : object_(object) {}
	GDExtensionObjectPtr ptr() const { return object_; }
	explicit operator bool() const { return object_ != nullptr; }
	bool operator==(const ObjectHandle &other) const { return object_ == other.object_; }

protected:
	GDExtensionObjectPtr object_ = nullptr;
};

// RefCounted's own methods, defined where the generated RefCounted wrapper is complete.
void reference(GDExtensionObjectPtr object);
bool unreference(GDExtensionObjectPtr object);

// Interned names are never destroyed: static StringNames would be destroyed after the engine, and
// references to them are kept in function-local statics. A few dozen names leak at exit.
const StringName &intern(const char *name);

GDExtensionMethodBindPtr method_bind(const StringName &class_name, const char *method, GDExtensionInt hash);
GDExtensionObjectPtr singleton(const char *name);
GDExtensionObjectPtr cast_to(GDExtensionObjectPtr object, const StringName &class_name);

// A virtual method of an engine class, as the engine asks for it.
struct VirtualId {
	const char *name;
	uint32_t hash;
};

} // namespace detail

// The C++ instance of a Cadenza class behind an engine object, or null if the object is not a T
// (defined in class_db.h).
template <typename T> T *instance_of(GDExtensionObjectPtr object);

// Cadenza's own classes (gd::Extension) name their engine parent.
template <typename T>
concept OwnClass = requires { typename T::EngineParent; };

// A counted reference to a RefCounted (Resource, Animation, FileAccess, ...): an engine class,
// held as its handle, or a Cadenza class (GestureProfile, ...), held as its C++ instance, which is
// a handle on its engine object too.
template <typename T> class Ref {
	using Held = std::conditional_t<OwnClass<T>, T *, T>;

public:
	Ref() = default;
	// Takes a new reference on `object`, which the engine already holds (a freshly constructed
	// RefCounted needs init_ref() instead: see create_ref).
	explicit Ref(const T &object) : held_(hold(object)) { take_reference(); }
	Ref(const Ref &other) : held_(other.held_) { take_reference(); }
	Ref(Ref &&other) noexcept : held_(std::exchange(other.held_, Held())) {}
	Ref &operator=(Ref other) noexcept {
		std::swap(held_, other.held_);
		return *this;
	}
	~Ref() {
		if (ptr() && detail::unreference(ptr())) {
			api::object_destroy(ptr());
		}
	}
	// Wraps a reference the caller already owns (what the engine hands back from a ptrcall).
	static Ref adopt(GDExtensionObjectPtr owned) {
		Ref ref;
		if constexpr (OwnClass<T>) {
			ref.held_ = instance_of<T>(owned);
		} else {
			ref.held_ = T(owned);
		}
		return ref;
	}
	// A new reference on an object someone else holds.
	static Ref share(GDExtensionObjectPtr object) {
		Ref ref = adopt(object);
		ref.take_reference();
		return ref;
	}

	T *operator->() { return get(); }
	const T *operator->() const { return get(); }
	const T &operator*() const { return *get(); }
	GDExtensionObjectPtr ptr() const { return get() ? get()->ptr() : nullptr; }
	bool is_valid() const { return ptr() != nullptr; }
	bool is_null() const { return ptr() == nullptr; }

private:
	static Held hold(const T &object) {
		if constexpr (OwnClass<T>) {
			return const_cast<T *>(&object);
		} else {
			return object;
		}
	}
	T *get() const {
		if constexpr (OwnClass<T>) {
			return held_;
		} else {
			return const_cast<T *>(&held_);
		}
	}
	void take_reference() {
		if (ptr()) {
			detail::reference(ptr());
		}
	}

	Held held_{};
};

// The handle as a `To` if the object is one, else a null handle.
template <typename To> To object_cast(const detail::ObjectHandle &object) {
	return To(detail::cast_to(object.ptr(), To::get_class_static()));
}

template <typename T> struct is_ref : std::false_type {};
template <typename T> struct is_ref<Ref<T>> : std::true_type {};

// Traits<T>: its Variant type, what a ptrcall slot holds for it (Storage), and the conversions.
template <typename T, typename = void> struct Traits;

template <> struct Traits<bool> {
	static constexpr GDExtensionVariantType variant_type = GDEXTENSION_VARIANT_TYPE_BOOL;
	using Storage = GDExtensionBool;
	static Storage store(bool v) { return v; }
	static bool load(Storage s) { return s != 0; }
};

template <typename T>
struct Traits<T, std::enable_if_t<(std::is_integral_v<T> && !std::is_same_v<T, bool>) || std::is_enum_v<T>>> {
	static constexpr GDExtensionVariantType variant_type = GDEXTENSION_VARIANT_TYPE_INT;
	using Storage = int64_t;
	static Storage store(T v) { return static_cast<int64_t>(v); }
	static T load(Storage s) { return static_cast<T>(s); }
};

template <typename T> struct Traits<T, std::enable_if_t<std::is_floating_point_v<T>>> {
	static constexpr GDExtensionVariantType variant_type = GDEXTENSION_VARIANT_TYPE_FLOAT;
	using Storage = double;
	static Storage store(T v) { return v; }
	static T load(Storage s) { return static_cast<T>(s); }
};

// Builtins travel as themselves.
template <typename T, GDExtensionVariantType Type> struct ValueTraits {
	static constexpr GDExtensionVariantType variant_type = Type;
	using Storage = T;
	static const T &store(const T &v) { return v; }
	static T load(const Storage &s) { return s; }
};
template <typename T>
struct Traits<T, std::enable_if_t<std::is_same_v<decltype(T::variant_type), const GDExtensionVariantType>>>
		: ValueTraits<T, T::variant_type> {};
template <> struct Traits<Vector2> : ValueTraits<Vector2, GDEXTENSION_VARIANT_TYPE_VECTOR2> {};
template <> struct Traits<Vector3> : ValueTraits<Vector3, GDEXTENSION_VARIANT_TYPE_VECTOR3> {};
template <> struct Traits<Quaternion> : ValueTraits<Quaternion, GDEXTENSION_VARIANT_TYPE_QUATERNION> {};
template <> struct Traits<Basis> : ValueTraits<Basis, GDEXTENSION_VARIANT_TYPE_BASIS> {};
template <> struct Traits<Transform3D> : ValueTraits<Transform3D, GDEXTENSION_VARIANT_TYPE_TRANSFORM3D> {};
template <> struct Traits<Color> : ValueTraits<Color, GDEXTENSION_VARIANT_TYPE_COLOR> {};

template <> struct Traits<Variant> {
	static constexpr GDExtensionVariantType variant_type = GDEXTENSION_VARIANT_TYPE_NIL;
	using Storage = Variant;
	static const Variant &store(const Variant &v) { return v; }
	static Variant load(const Variant &s) { return s; }
};

// Engine objects travel as their Object pointer.
template <typename T> struct Traits<T, std::enable_if_t<std::is_base_of_v<detail::ObjectHandle, T>>> {
	static constexpr GDExtensionVariantType variant_type = GDEXTENSION_VARIANT_TYPE_OBJECT;
	using Storage = GDExtensionObjectPtr;
	static Storage store(const T &v) { return v.ptr(); }
	static T load(Storage s) { return T(s); }
	static const StringName &class_name() { return T::get_class_static(); }
};

template <typename T> struct Traits<Ref<T>> {
	static constexpr GDExtensionVariantType variant_type = GDEXTENSION_VARIANT_TYPE_OBJECT;
	using Storage = GDExtensionObjectPtr;
	static Storage store(const Ref<T> &v) { return v.ptr(); }
	// Takes a new reference: the Storage's owner keeps its own.
	static Ref<T> load(Storage s) { return Ref<T>::share(s); }
	static const StringName &class_name() { return T::get_class_static(); }
};

template <typename T> using Decayed = std::remove_cvref_t<T>;

// The name Godot gives an enum, for the global enums generate.py wraps (Error, ...); null for the
// others, which scripts see as plain ints.
template <typename T> inline constexpr const char *enum_name = nullptr;

template <typename T> Variant::Variant(const T &value) {
	using Tr = Traits<T>;
	typename Tr::Storage storage = Tr::store(value);
	detail::variant_from_type[Tr::variant_type](ptr(), &storage);
}

template <typename T> T Variant::as() const {
	using Tr = Traits<T>;
	if constexpr (std::is_same_v<T, Variant>) {
		return *this;
	} else {
		const Variant *source = this;
		Variant converted;
		if (get_type() != Tr::variant_type) {
			// Let the engine convert (int <-> float, String <-> StringName, ...) as GDScript would.
			GDExtensionCallError error;
			GDExtensionConstVariantPtr args[1] = {ptr()};
			api::variant_destroy(converted.ptr());
			api::variant_construct(Tr::variant_type, converted.ptr(), args, 1, &error);
			source = &converted;
			if (source->get_type() != Tr::variant_type) {
				return T(); // no conversion exists; reading it as T would read the wrong union member
			}
		}
		if constexpr (std::is_base_of_v<detail::ObjectHandle, T> || is_ref<T>::value) {
			GDExtensionObjectPtr object = nullptr;
			if (!source->is_nil()) {
				detail::variant_to_type[Tr::variant_type](&object, const_cast<GDExtensionVariantPtr>(source->ptr()));
			}
			// An object of another class reads as null, never as a T it is not.
			return Tr::load(detail::cast_to(object, Tr::class_name()));
		} else if constexpr (std::is_class_v<typename Tr::Storage> &&
							 std::is_constructible_v<typename Tr::Storage, detail::Uninitialized>) {
			typename Tr::Storage storage{detail::Uninitialized{}};
			detail::variant_to_type[Tr::variant_type](&storage, const_cast<GDExtensionVariantPtr>(source->ptr()));
			return Tr::load(storage);
		} else {
			typename Tr::Storage storage{};
			detail::variant_to_type[Tr::variant_type](&storage, const_cast<GDExtensionVariantPtr>(source->ptr()));
			return Tr::load(storage);
		}
	}
}

namespace detail {

// Holds one ptrcall argument for the duration of the call.
template <typename T> struct PtrArg {
	typename Traits<T>::Storage value;
	explicit PtrArg(const T &v) : value(Traits<T>::store(v)) {}
	GDExtensionConstTypePtr get() const { return &value; }
};
// Builtins are passed by address, without a copy.
template <typename T>
	requires std::is_class_v<typename Traits<T>::Storage>
struct PtrArg<T> {
	const T *value;
	explicit PtrArg(const T &v) : value(&v) {}
	GDExtensionConstTypePtr get() const { return value; }
};

// Calls an engine method through its ptrcall entry; R is what the method returns.
template <typename R, typename... Args>
R ptrcall(GDExtensionMethodBindPtr bind, GDExtensionObjectPtr object, const Args &...args) {
	std::tuple<PtrArg<Decayed<Args>>...> held{PtrArg<Decayed<Args>>(args)...};
	return std::apply(
			[&](const auto &...arg) -> R {
				const GDExtensionConstTypePtr argv[sizeof...(Args) + 1] = {arg.get()..., nullptr};
				if constexpr (std::is_void_v<R>) {
					if (bind) {
						api::object_method_bind_ptrcall(bind, object, argv, nullptr);
					}
				} else if constexpr (is_ref<R>::value) {
					GDExtensionObjectPtr owned = nullptr; // the engine writes a referenced pointer
					if (bind) {
						api::object_method_bind_ptrcall(bind, object, argv, &owned);
					}
					return R::adopt(owned);
				} else {
					typename Traits<R>::Storage result{};
					if (bind) {
						api::object_method_bind_ptrcall(bind, object, argv, &result);
					}
					return Traits<R>::load(result);
				}
			},
			held);
}

// Calls a vararg engine method (emit_signal, call, ...) through Variants.
template <typename R, typename... Args>
R vararg_call(GDExtensionMethodBindPtr bind, GDExtensionObjectPtr object, const Args &...args) {
	const Variant values[sizeof...(Args) + 1] = {Variant(args)..., Variant()};
	GDExtensionConstVariantPtr argv[sizeof...(Args) + 1];
	for (size_t i = 0; i < sizeof...(Args); ++i) {
		argv[i] = values[i].ptr();
	}
	Variant result;
	GDExtensionCallError error{};
	if (bind) {
		api::variant_destroy(result.ptr());
		api::object_method_bind_call(bind, object, argv, sizeof...(Args), result.ptr(), &error);
	}
	if constexpr (!std::is_void_v<R>) {
		return result.template as<R>();
	}
}

} // namespace detail
} // namespace gd
