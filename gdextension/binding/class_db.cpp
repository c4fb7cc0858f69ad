#include "binding/class_db.h"

#include "binding/errors.h"

#include <deque>
#include <mutex>

namespace gd {

namespace detail {

// Objects of other classes get no binding; Cadenza's own are set when they are created and freed
// with their instance.
const GDExtensionInstanceBindingCallbacks own_instance_callbacks = {
		[](void *, void *) -> void * { return nullptr; },
		[](void *, void *, void *) {},
		[](void *, void *, GDExtensionBool) -> GDExtensionBool { return true; },
};

namespace {

// Registration state, filled at initialisation and read-only afterwards.
std::deque<ClassData> classes;
std::vector<std::unique_ptr<MethodBinding>> bindings;

std::mutex interned_mutex;
// Allocated once and never freed: see intern() in calls.h.
std::deque<std::pair<std::string, StringName>> &interned = *new std::deque<std::pair<std::string, StringName>>();

// GDExtensionPropertyInfo borrows its names; this keeps them alive for one registration call.
struct PropertyInfoHolder {
	StringName name, class_name;
	String hint_string;
	GDExtensionPropertyInfo info;

	explicit PropertyInfoHolder(const PropertyInfo &p) :
			name(p.name.c_str()), class_name(p.class_name.c_str()), hint_string(p.hint_string.c_str()) {
		info = {p.type, name.ptr(), class_name.ptr(), static_cast<uint32_t>(p.hint), hint_string.ptr(), p.usage};
	}
	PropertyInfoHolder(const PropertyInfoHolder &) = delete;
};

void *get_virtual_call_data(void *class_userdata, GDExtensionConstStringNamePtr name, uint32_t hash) {
	auto *cls = static_cast<ClassData *>(class_userdata);
	const auto &wanted = *static_cast<const StringName *>(name);
	for (VirtualEntry &entry : cls->virtuals) {
		if (entry.name == wanted) {
			if (entry.hash != hash) {
				GD_ERROR("Cadenza: engine virtual '" + wanted.utf8() + "' changed signature; not overriding it.");
				return nullptr;
			}
			return &entry;
		}
	}
	return nullptr;
}

void call_virtual_with_data(GDExtensionClassInstancePtr instance, GDExtensionConstStringNamePtr, void *userdata,
		const GDExtensionConstTypePtr *args, GDExtensionTypePtr ret) {
	static_cast<VirtualEntry *>(userdata)->call(instance, args, ret);
}

} // namespace

const StringName &intern(const char *name) {
	std::lock_guard lock(interned_mutex);
	for (const auto &[key, value] : interned) {
		if (key == name) {
			return value;
		}
	}
	return interned.emplace_back(name, StringName(name)).second;
}

GDExtensionMethodBindPtr method_bind(const StringName &class_name, const char *method, GDExtensionInt hash) {
	const StringName method_name(method);
	GDExtensionMethodBindPtr bind = api::classdb_get_method_bind(class_name.ptr(), method_name.ptr(), hash);
	if (bind == nullptr) {
		GD_ERROR("Cadenza: this Godot has no method " + class_name.utf8() + "." + method + " with hash " +
				 std::to_string(hash) + "; the call does nothing.");
	}
	return bind;
}

GDExtensionObjectPtr singleton(const char *name) {
	const StringName singleton_name(name);
	return api::global_get_singleton(singleton_name.ptr());
}

GDExtensionObjectPtr cast_to(GDExtensionObjectPtr object, const StringName &class_name) {
	if (object == nullptr) {
		return nullptr;
	}
	return api::object_cast_to(object, api::classdb_get_class_tag(class_name.ptr()));
}

void reference(GDExtensionObjectPtr object) {
	RefCounted(object).reference();
}

bool unreference(GDExtensionObjectPtr object) {
	return RefCounted(object).unreference();
}

void notify_postinitialize(GDExtensionObjectPtr object) {
	Object(object).notification(Object::NOTIFICATION_POSTINITIALIZE);
}

bool check_argument(const Variant &value, GDExtensionVariantType expected, int32_t index, GDExtensionCallError *error) {
	const GDExtensionVariantType given = value.get_type();
	if (expected == GDEXTENSION_VARIANT_TYPE_NIL || given == expected ||
			(expected == GDEXTENSION_VARIANT_TYPE_OBJECT && given == GDEXTENSION_VARIANT_TYPE_NIL) ||
			api::variant_can_convert_strict(given, expected)) {
		return true;
	}
	error->error = GDEXTENSION_CALL_ERROR_INVALID_ARGUMENT;
	error->argument = index;
	error->expected = expected;
	return false;
}

ClassData &add_class(const char *name, const StringName &parent) {
	ClassData &cls = classes.emplace_back();
	cls.name = StringName(name);
	cls.parent = parent;
	return cls;
}

void keep(std::unique_ptr<MethodBinding> binding) {
	bindings.push_back(std::move(binding));
}

void register_class(ClassData &cls, ClassKind kind, bool runs_in_editor, GDExtensionClassCreateInstance2 create,
		GDExtensionClassFreeInstance free, GDExtensionClassNotification2 notification,
		GDExtensionClassValidateProperty validate, GDExtensionClassSet set) {
	GDExtensionClassCreationInfo5 info{};
	info.is_abstract = kind == ClassKind::Abstract;
	info.is_exposed = true;
	info.is_runtime = !runs_in_editor;
	info.notification_func = notification;
	info.validate_property_func = validate;
	info.set_func = set;
	info.create_instance_func = create;
	info.free_instance_func = free;
	info.get_virtual_call_data_func = &get_virtual_call_data;
	info.call_virtual_with_data_func = &call_virtual_with_data;
	info.class_userdata = &cls;
	api::classdb_register_extension_class5(api::library, cls.name.ptr(), cls.parent.ptr(), &info);
}

GDExtensionBool validate_property(GDExtensionPropertyInfo *property, const void *instance,
		void (*validate)(const void *instance, PropertyInfo &property)) {
	auto &hint_string = *static_cast<String *>(property->hint_string);
	PropertyInfo info(static_cast<const StringName *>(property->name)->utf8().c_str(),
			static_cast<PropertyHint>(property->hint), hint_string.utf8(), property->usage);
	info.type = property->type;
	info.class_name = static_cast<const StringName *>(property->class_name)->utf8();
	validate(instance, info);
	property->usage = info.usage;
	property->hint = static_cast<uint32_t>(info.hint);
	if (info.hint_string != hint_string.utf8()) {
		hint_string = String(std::string_view(info.hint_string));
	}
	return true;
}

void register_method(ClassData &cls, const char *name, MethodBinding *binding, GDExtensionClassMethodCall call,
		GDExtensionClassMethodPtrCall ptrcall, uint32_t flags, const PropertyInfo *ret,
		const std::vector<PropertyInfo> &args) {
	const StringName method_name(name);
	std::deque<PropertyInfoHolder> arg_holders;
	std::vector<GDExtensionPropertyInfo> arg_infos;
	std::vector<GDExtensionClassMethodArgumentMetadata> arg_metadata;
	for (const PropertyInfo &a : args) {
		arg_infos.push_back(arg_holders.emplace_back(a).info);
		arg_metadata.push_back(GDEXTENSION_METHOD_ARGUMENT_METADATA_NONE);
	}
	std::vector<GDExtensionVariantPtr> defaults;
	for (Variant &v : binding->defaults) {
		defaults.push_back(v.ptr());
	}
	const PropertyInfo no_return("");
	PropertyInfoHolder ret_holder(ret ? *ret : no_return);

	GDExtensionClassMethodInfo info{};
	info.name = const_cast<GDExtensionStringNamePtr>(method_name.ptr());
	info.method_userdata = binding;
	info.call_func = call;
	info.ptrcall_func = ptrcall;
	info.method_flags = flags;
	info.has_return_value = ret != nullptr;
	info.return_value_info = &ret_holder.info;
	info.return_value_metadata = GDEXTENSION_METHOD_ARGUMENT_METADATA_NONE;
	info.argument_count = static_cast<uint32_t>(arg_infos.size());
	info.arguments_info = arg_infos.data();
	info.arguments_metadata = arg_metadata.data();
	info.default_argument_count = static_cast<uint32_t>(defaults.size());
	info.default_arguments = defaults.data();
	api::classdb_register_extension_class_method(api::library, cls.name.ptr(), &info);
	if (ret) {
		cls.returns.emplace_back(name, *ret);
	}
}

void register_property(ClassData &cls, PropertyInfo info, const char *setter, const char *getter, int64_t index) {
	const PropertyInfo *getter_return = nullptr;
	for (const auto &[method, ret] : cls.returns) {
		if (method == getter) {
			getter_return = &ret;
		}
	}
	if (getter_return == nullptr) {
		GD_ERROR("Cadenza: property '" + info.name + "' names getter '" + getter + "', which is not bound yet.");
		return;
	}
	info.type = getter_return->type;
	if (info.class_name.empty()) {
		info.class_name = getter_return->class_name;
	}
	if (info.hint == PROPERTY_HINT_RESOURCE_TYPE && info.hint_string.empty()) {
		info.hint_string = getter_return->class_name;
	}
	const PropertyInfoHolder holder(info);
	const StringName setter_name(setter), getter_name(getter);
	if (index < 0) {
		api::classdb_register_extension_class_property(
				api::library, cls.name.ptr(), &holder.info, setter_name.ptr(), getter_name.ptr());
	} else {
		api::classdb_register_extension_class_property_indexed(
				api::library, cls.name.ptr(), &holder.info, setter_name.ptr(), getter_name.ptr(), index);
	}
}

void register_group(ClassData &cls, const char *name, const char *prefix, bool subgroup) {
	const String group_name(name), group_prefix(prefix);
	(subgroup ? api::classdb_register_extension_class_property_subgroup
			  : api::classdb_register_extension_class_property_group)(
			api::library, cls.name.ptr(), group_name.ptr(), group_prefix.ptr());
}

void register_signal(ClassData &cls, const char *name, const std::vector<PropertyInfo> &args) {
	// The name interned and emit_signal's bind resolved now, so that a first emit in the middle of a
	// performance takes no lock and allocates nothing.
	const StringName &signal_name = intern(name);
	Object::emit_signal_bind();
	std::deque<PropertyInfoHolder> holders;
	std::vector<GDExtensionPropertyInfo> infos;
	for (const PropertyInfo &a : args) {
		infos.push_back(holders.emplace_back(a).info);
	}
	api::classdb_register_extension_class_signal(
			api::library, cls.name.ptr(), signal_name.ptr(), infos.data(), static_cast<GDExtensionInt>(infos.size()));
}

} // namespace detail

void unregister_classes() {
	for (auto it = detail::classes.rbegin(); it != detail::classes.rend(); ++it) {
		api::classdb_unregister_extension_class(api::library, it->name.ptr());
	}
	detail::classes.clear();
	detail::bindings.clear();
}

void load_class_docs(const char *xml, size_t length) {
	api::editor_help_load_xml_from_utf8_chars_and_len(xml, static_cast<GDExtensionInt>(length));
}

} // namespace gd
