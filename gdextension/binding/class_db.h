// Registering Cadenza's classes with Godot: methods with typed arguments and defaults, properties
// with hints, groups, signals and overridden engine virtuals.
//
// A class derives from its engine parent's wrapper through gd::Extension and describes itself in a
// static bind_members(), much as a godot-cpp class does in _bind_methods():
//
//   class Foo : public gd::Extension<Foo, gd::Node3D> {
//   public:
//       static constexpr const char *class_name = "Foo";
//       static void bind_members(gd::ClassBinder<Foo> &b) {
//           b.method("set_speed", &Foo::set_speed, {"speed"});
//           b.method("get_speed", &Foo::get_speed);
//           b.group("Motion");
//           b.property({"speed", gd::PROPERTY_HINT_RANGE, "0,10,0.1"}, "set_speed", "get_speed");
//           b.signal("moved", {gd::arg<double>("distance")});
//           b.override_virtual<&Foo::_process>(gd::Node::Virtuals::_process);
//       }
//       void _validate_property(gd::PropertyInfo &property) const; // optional: hide, make read-only
//   };
//   gd::register_class<Foo>();
#pragma once

#include "engine_classes.gen.h"

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

namespace gd {

// A property, argument or return value as the editor shows it.
struct PropertyInfo {
	std::string name;
	PropertyHint hint = PROPERTY_HINT_NONE;
	std::string hint_string;
	uint32_t usage = PROPERTY_USAGE_DEFAULT;
	GDExtensionVariantType type = GDEXTENSION_VARIANT_TYPE_NIL;
	std::string class_name;

	PropertyInfo(const char *p_name, PropertyHint p_hint = PROPERTY_HINT_NONE, std::string p_hint_string = "",
			uint32_t p_usage = PROPERTY_USAGE_DEFAULT) :
			name(p_name), hint(p_hint), hint_string(std::move(p_hint_string)), usage(p_usage) {}
};

// The description of an argument or signal parameter of C++ type T.
template <typename T> PropertyInfo arg(const char *name) {
	using Tr = Traits<Decayed<T>>;
	PropertyInfo info(name);
	info.type = Tr::variant_type;
	if constexpr (Tr::variant_type == GDEXTENSION_VARIANT_TYPE_OBJECT) {
		info.class_name = Tr::class_name().utf8();
		if constexpr (is_ref<Decayed<T>>::value) {
			info.hint = PROPERTY_HINT_RESOURCE_TYPE;
			info.hint_string = info.class_name;
		}
	}
	if constexpr (std::is_same_v<Decayed<T>, Variant>) {
		info.usage |= PROPERTY_USAGE_NIL_IS_VARIANT;
	}
	if constexpr (enum_name<Decayed<T>> != nullptr) {
		info.class_name = enum_name<Decayed<T>>;
		info.usage |= PROPERTY_USAGE_CLASS_IS_ENUM;
	}
	return info;
}

enum class ClassKind {
	Concrete,
	Abstract, // registered, visible to scripts, never instantiated (e.g. static-only helpers)
};

namespace detail {

// What the engine needs of a registered class, kept until the extension unloads.
struct VirtualEntry {
	StringName name;
	uint32_t hash;
	void (*call)(GDExtensionClassInstancePtr instance, const GDExtensionConstTypePtr *args, GDExtensionTypePtr ret);
};

struct ClassData {
	StringName name;
	StringName parent;
	std::vector<VirtualEntry> virtuals;
	std::vector<std::pair<std::string, PropertyInfo>> returns; // method name -> return info
};

struct MethodBinding {
	virtual ~MethodBinding() = default;
	std::vector<Variant> defaults;
};

ClassData &add_class(const char *name, const StringName &parent);
void keep(std::unique_ptr<MethodBinding> binding);
void register_method(ClassData &cls, const char *name, MethodBinding *binding, GDExtensionClassMethodCall call,
		GDExtensionClassMethodPtrCall ptrcall, uint32_t flags, const PropertyInfo *ret,
		const std::vector<PropertyInfo> &args);
void register_property(ClassData &cls, PropertyInfo info, const char *setter, const char *getter, int64_t index = -1);
void register_group(ClassData &cls, const char *name, const char *prefix, bool subgroup);
void register_signal(ClassData &cls, const char *name, const std::vector<PropertyInfo> &args);
void register_class(ClassData &cls, ClassKind kind, bool runs_in_editor, GDExtensionClassCreateInstance2 create,
		GDExtensionClassFreeInstance free, GDExtensionClassNotification2 notification,
		GDExtensionClassValidateProperty validate, GDExtensionClassSet set);
// Runs `validate` (a class's _validate_property) on a property the engine is about to list, and
// hands back the usage, hint and hint string it leaves.
GDExtensionBool validate_property(GDExtensionPropertyInfo *property, const void *instance,
		void (*validate)(const void *instance, PropertyInfo &property));
void notify_postinitialize(GDExtensionObjectPtr object);
bool check_argument(const Variant &value, GDExtensionVariantType expected, int32_t index, GDExtensionCallError *error);

// check_argument, and for objects that the object is of the argument's class (or null).
template <typename T> bool check_typed_argument(const Variant &value, int32_t index, GDExtensionCallError *error) {
	if (!check_argument(value, Traits<T>::variant_type, index, error)) {
		return false;
	}
	if constexpr (Traits<T>::variant_type == GDEXTENSION_VARIANT_TYPE_OBJECT) {
		if (!value.is_nil() && value.as<T>().ptr() == nullptr) {
			error->error = GDEXTENSION_CALL_ERROR_INVALID_ARGUMENT;
			error->argument = index;
			error->expected = GDEXTENSION_VARIANT_TYPE_OBJECT;
			return false;
		}
	}
	return true;
}

// Reading one argument the engine passes by pointer (ptrcalls and virtuals).
template <typename T> decltype(auto) read_ptr_arg(GDExtensionConstTypePtr p) {
	using Tr = Traits<T>;
	if constexpr (is_ref<T>::value) {
		return Tr::load(api::ref_get_object(const_cast<GDExtensionTypePtr>(p)));
	} else if constexpr (std::is_class_v<typename Tr::Storage>) {
		return *static_cast<const T *>(p);
	} else {
		return Tr::load(*static_cast<const typename Tr::Storage *>(p));
	}
}

// Writing a return value into the engine's slot.
template <typename T> void write_ptr_ret(GDExtensionTypePtr p, const T &value) {
	using Tr = Traits<T>;
	if constexpr (is_ref<T>::value) {
		api::ref_set_object(p, value.ptr());
	} else if constexpr (std::is_class_v<typename Tr::Storage>) {
		*static_cast<T *>(p) = value;
	} else {
		*static_cast<typename Tr::Storage *>(p) = Tr::store(value);
	}
}

// The shape of a bindable C++ function: member (const or not) or static.
template <typename F> struct Signature;
template <typename R, typename C, typename... A> struct Signature<R (C::*)(A...)> {
	using Ret = R;
	using Class = C;
	using Args = std::tuple<Decayed<A>...>;
	static constexpr bool is_static = false, is_const = false;
};
template <typename R, typename C, typename... A> struct Signature<R (C::*)(A...) const> : Signature<R (C::*)(A...)> {
	static constexpr bool is_const = true;
};
template <typename R, typename... A> struct Signature<R (*)(A...)> {
	using Ret = R;
	using Class = void;
	using Args = std::tuple<Decayed<A>...>;
	static constexpr bool is_static = true, is_const = false;
};

template <typename F, typename... A> decltype(auto) invoke(F fn, GDExtensionClassInstancePtr instance, A &&...args) {
	using S = Signature<F>;
	if constexpr (S::is_static) {
		return fn(std::forward<A>(args)...);
	} else {
		return (static_cast<typename S::Class *>(instance)->*fn)(std::forward<A>(args)...);
	}
}

// Calls fn with arguments the engine passes by pointer, writing its result to `ret`.
template <typename F>
void call_with_ptr_args(
		F fn, GDExtensionClassInstancePtr instance, const GDExtensionConstTypePtr *args, GDExtensionTypePtr ret) {
	using S = Signature<F>;
	[&]<size_t... I>(std::index_sequence<I...>) {
		if constexpr (std::is_void_v<typename S::Ret>) {
			invoke(fn, instance, read_ptr_arg<std::tuple_element_t<I, typename S::Args>>(args[I])...);
		} else {
			write_ptr_ret<Decayed<typename S::Ret>>(
					ret, invoke(fn, instance, read_ptr_arg<std::tuple_element_t<I, typename S::Args>>(args[I])...));
		}
	}(std::make_index_sequence<std::tuple_size_v<typename S::Args>>());
}

template <typename F> struct BoundMethod : MethodBinding {
	F fn;
	explicit BoundMethod(F f) : fn(f) {}

	using S = Signature<F>;
	static constexpr size_t arity = std::tuple_size_v<typename S::Args>;

	static void ptrcall(void *userdata, GDExtensionClassInstancePtr instance, const GDExtensionConstTypePtr *args,
			GDExtensionTypePtr ret) {
		call_with_ptr_args(static_cast<BoundMethod *>(userdata)->fn, instance, args, ret);
	}

	static void call(void *userdata, GDExtensionClassInstancePtr instance, const GDExtensionConstVariantPtr *args,
			GDExtensionInt count, GDExtensionVariantPtr ret, GDExtensionCallError *error) {
		const auto *self = static_cast<const BoundMethod *>(userdata);
		const size_t required = arity - self->defaults.size();
		error->error = GDEXTENSION_CALL_OK;
		if (static_cast<size_t>(count) > arity || static_cast<size_t>(count) < required) {
			error->error = count > static_cast<GDExtensionInt>(arity) ? GDEXTENSION_CALL_ERROR_TOO_MANY_ARGUMENTS
																	  : GDEXTENSION_CALL_ERROR_TOO_FEW_ARGUMENTS;
			error->expected = static_cast<int32_t>(count > static_cast<GDExtensionInt>(arity) ? arity : required);
			return;
		}
		auto value = [&](size_t i) -> const Variant & {
			return i < static_cast<size_t>(count) ? *static_cast<const Variant *>(args[i])
												  : self->defaults[i - required];
		};
		[&]<size_t... I>(std::index_sequence<I...>) {
			const bool valid = (check_typed_argument<std::tuple_element_t<I, typename S::Args>>(
										value(I), static_cast<int32_t>(I), error) &&
								...);
			if (!valid) {
				return;
			}
			if constexpr (std::is_void_v<typename S::Ret>) {
				invoke(self->fn, instance, value(I).template as<std::tuple_element_t<I, typename S::Args>>()...);
			} else {
				*static_cast<Variant *>(ret) = Variant(invoke(
						self->fn, instance, value(I).template as<std::tuple_element_t<I, typename S::Args>>()...));
			}
		}(std::make_index_sequence<arity>());
	}
};

template <auto Method>
void call_virtual(GDExtensionClassInstancePtr instance, const GDExtensionConstTypePtr *args, GDExtensionTypePtr ret) {
	call_with_ptr_args(Method, instance, args, ret);
}

template <typename T> PropertyInfo return_info() {
	if constexpr (std::is_void_v<T>) {
		return PropertyInfo("");
	} else {
		return arg<T>("");
	}
}

// Cadenza's instances are also bound to their engine objects under the library's token, so an
// object the engine hands back (a resource in a property, say) leads to its C++ instance.
extern const GDExtensionInstanceBindingCallbacks own_instance_callbacks;

} // namespace detail

template <typename T> void register_class(ClassKind kind = ClassKind::Concrete, bool runs_in_editor = true);

// Base of every Cadenza class: T is the class itself, Parent the engine class it extends. The
// object it wraps is the engine object Godot created for it.
template <typename T, typename Parent> class Extension : public Parent {
public:
	using EngineParent = Parent;
	static const StringName &get_class_static() {
		static const StringName &name = detail::intern(T::class_name); // looked up once, not per call
		return name;
	}

private:
	template <typename U> friend void register_class(ClassKind kind, bool runs_in_editor);

	static GDExtensionObjectPtr create_none(void *, GDExtensionBool) { return nullptr; }
	static GDExtensionObjectPtr create(void *, GDExtensionBool notify_postinitialize) {
		GDExtensionObjectPtr object = api::classdb_construct_object2(Parent::get_class_static().ptr());
		T *self = new T();
		self->object_ = object;
		api::object_set_instance(object, T::get_class_static().ptr(), self);
		api::object_set_instance_binding(object, api::library, self, &detail::own_instance_callbacks);
		if (notify_postinitialize) {
			detail::notify_postinitialize(object);
		}
		return object;
	}
	static void destroy(void *, GDExtensionClassInstancePtr instance) { delete static_cast<T *>(instance); }
	static void notify(GDExtensionClassInstancePtr instance, int32_t what, GDExtensionBool) {
		if constexpr (requires(T &t) { t._notification(what); }) {
			static_cast<T *>(instance)->_notification(what);
		}
	}
	// For a class with `void _validate_property(gd::PropertyInfo &property) const`, which changes
	// how its properties are shown (hidden, read-only, ...) from its state, as Godot's own do.
	static GDExtensionBool validate(GDExtensionClassInstancePtr instance, GDExtensionPropertyInfo *property) {
		return detail::validate_property(property, instance,
				[](const void *self, PropertyInfo &info) { static_cast<const T *>(self)->_validate_property(info); });
	}
	// For a class with `bool _set(const StringName &name, const Variant &value)`, which the engine
	// asks before the registered properties: how a class reads properties saved in an older form.
	static GDExtensionBool set(GDExtensionClassInstancePtr instance, GDExtensionConstStringNamePtr name,
			GDExtensionConstVariantPtr value) {
		return static_cast<T *>(instance)->_set(
				*static_cast<const StringName *>(name), *static_cast<const Variant *>(value));
	}
};

template <typename T> T *instance_of(GDExtensionObjectPtr object) {
	if (!detail::cast_to(object, T::get_class_static())) {
		return nullptr;
	}
	return static_cast<T *>(api::object_get_instance_binding(object, api::library, &detail::own_instance_callbacks));
}

// A new RefCounted object of class T: an engine class or a Cadenza one.
template <typename T> Ref<T> create_ref() {
	GDExtensionObjectPtr object = api::classdb_construct_object2(T::get_class_static().ptr());
	RefCounted(object).init_ref();
	return Ref<T>::adopt(object);
}

template <typename T> class ClassBinder {
public:
	explicit ClassBinder(detail::ClassData &cls) : cls_(cls) {}

	// Binds a member or static function; `defaults` are the values of the last arguments.
	template <typename F>
	ClassBinder &method(const char *name, F fn, std::initializer_list<const char *> arg_names = {},
			std::initializer_list<Variant> defaults = {}) {
		using B = detail::BoundMethod<F>;
		using S = typename B::S;
		auto binding = std::make_unique<B>(fn);
		binding->defaults.assign(defaults.begin(), defaults.end());
		std::vector<PropertyInfo> args;
		auto names = arg_names.begin();
		[&]<size_t... I>(std::index_sequence<I...>) {
			(args.push_back(
					 gd::arg<std::tuple_element_t<I, typename S::Args>>(names != arg_names.end() ? *names++ : "arg")),
					...);
		}(std::make_index_sequence<B::arity>());
		const PropertyInfo ret = detail::return_info<Decayed<typename S::Ret>>();
		uint32_t flags = GDEXTENSION_METHOD_FLAG_NORMAL;
		flags |= S::is_const ? GDEXTENSION_METHOD_FLAG_CONST : 0;
		flags |= S::is_static ? GDEXTENSION_METHOD_FLAG_STATIC : 0;
		detail::register_method(cls_, name, binding.get(), &B::call, &B::ptrcall, flags,
				std::is_void_v<typename S::Ret> ? nullptr : &ret, args);
		detail::keep(std::move(binding));
		return *this;
	}

	// A property over an already bound setter and getter; its type is the getter's return type.
	ClassBinder &property(PropertyInfo info, const char *setter, const char *getter) {
		detail::register_property(cls_, std::move(info), setter, getter);
		return *this;
	}
	// One of many properties over a shared setter(index, value) and getter(index): the engine
	// passes `index` first. Its type is the getter's return type.
	ClassBinder &indexed_property(PropertyInfo info, const char *setter, const char *getter, int64_t index) {
		detail::register_property(cls_, std::move(info), setter, getter, index);
		return *this;
	}
	ClassBinder &group(const char *name, const char *prefix = "") {
		detail::register_group(cls_, name, prefix, false);
		return *this;
	}
	ClassBinder &subgroup(const char *name, const char *prefix = "") {
		detail::register_group(cls_, name, prefix, true);
		return *this;
	}
	ClassBinder &signal(const char *name, std::initializer_list<PropertyInfo> args = {}) {
		detail::register_signal(cls_, name, std::vector<PropertyInfo>(args));
		return *this;
	}
	// Overrides an engine virtual (Node::_ready, SkeletonModifier3D::_process_modification_with_delta, ...).
	template <auto Method> ClassBinder &override_virtual(detail::VirtualId id) {
		cls_.virtuals.push_back({StringName(id.name), id.hash, &detail::call_virtual<Method>});
		return *this;
	}

private:
	detail::ClassData &cls_;
};

// Registers T with the engine. Classes that run in the editor get their virtuals called there too
// (live preview); others are placeholders in the editor.
template <typename T> void register_class(ClassKind kind, bool runs_in_editor) {
	detail::ClassData &cls = detail::add_class(T::class_name, T::EngineParent::get_class_static());
	GDExtensionClassValidateProperty validate = nullptr;
	if constexpr (requires(const T &t, PropertyInfo &p) { t._validate_property(p); }) {
		validate = &T::validate;
	}
	GDExtensionClassSet set = nullptr;
	if constexpr (requires(T &t, const StringName &n, const Variant &v) { t._set(n, v); }) {
		set = &T::set;
	}
	detail::register_class(cls, kind, runs_in_editor, kind == ClassKind::Abstract ? &T::create_none : &T::create,
			&T::destroy, &T::notify, validate, set);
	ClassBinder<T> binder(cls);
	T::bind_members(binder);
}

// Unregisters every class and frees what registration kept; called when the extension unloads.
void unregister_classes();

// Loads class reference XML into the editor's help.
void load_class_docs(const char *xml, size_t length);

} // namespace gd
