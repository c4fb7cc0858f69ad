// The functions of Godot's C interface that Cadenza uses, loaded once at startup.
//
// Only what is listed in CADENZA_INTERFACE_FUNCTIONS is loaded; tools/check_interface_minimum.py
// checks that each was available in the compatibility_minimum of cadenza.gdextension.
#pragma once

#include <gdextension_interface.h>

#define CADENZA_INTERFACE_FUNCTIONS(X)                                                                                 \
	X(get_godot_version2, GetGodotVersion2)                                                                            \
	X(print_error, PrintError)                                                                                         \
	X(print_warning, PrintWarning)                                                                                     \
	X(variant_new_copy, VariantNewCopy)                                                                                \
	X(variant_new_nil, VariantNewNil)                                                                                  \
	X(variant_destroy, VariantDestroy)                                                                                 \
	X(variant_get_type, VariantGetType)                                                                                \
	X(variant_stringify, VariantStringify)                                                                             \
	X(variant_can_convert_strict, VariantCanConvertStrict)                                                             \
	X(variant_construct, VariantConstruct)                                                                             \
	X(variant_get_ptr_constructor, VariantGetPtrConstructor)                                                           \
	X(variant_get_ptr_destructor, VariantGetPtrDestructor)                                                             \
	X(variant_get_ptr_builtin_method, VariantGetPtrBuiltinMethod)                                                      \
	X(get_variant_from_type_constructor, GetVariantFromTypeConstructor)                                                \
	X(get_variant_to_type_constructor, GetVariantToTypeConstructor)                                                    \
	X(string_new_with_utf8_chars_and_len2, StringNewWithUtf8CharsAndLen2)                                              \
	X(string_to_utf8_chars, StringToUtf8Chars)                                                                         \
	X(string_name_new_with_utf8_chars, StringNameNewWithUtf8Chars)                                                     \
	X(array_operator_index, ArrayOperatorIndex)                                                                        \
	X(array_operator_index_const, ArrayOperatorIndexConst)                                                             \
	X(dictionary_operator_index, DictionaryOperatorIndex)                                                              \
	X(packed_byte_array_operator_index, PackedByteArrayOperatorIndex)                                                  \
	X(packed_byte_array_operator_index_const, PackedByteArrayOperatorIndexConst)                                       \
	X(packed_string_array_operator_index, PackedStringArrayOperatorIndex)                                              \
	X(packed_string_array_operator_index_const, PackedStringArrayOperatorIndexConst)                                   \
	X(packed_float32_array_operator_index, PackedFloat32ArrayOperatorIndex)                                            \
	X(packed_float32_array_operator_index_const, PackedFloat32ArrayOperatorIndexConst)                                 \
	X(packed_int32_array_operator_index, PackedInt32ArrayOperatorIndex)                                                \
	X(packed_int32_array_operator_index_const, PackedInt32ArrayOperatorIndexConst)                                     \
	X(packed_vector2_array_operator_index, PackedVector2ArrayOperatorIndex)                                            \
	X(packed_vector2_array_operator_index_const, PackedVector2ArrayOperatorIndexConst)                                 \
	X(packed_vector3_array_operator_index, PackedVector3ArrayOperatorIndex)                                            \
	X(packed_vector3_array_operator_index_const, PackedVector3ArrayOperatorIndexConst)                                 \
	X(object_method_bind_call, ObjectMethodBindCall)                                                                   \
	X(object_method_bind_ptrcall, ObjectMethodBindPtrcall)                                                             \
	X(object_destroy, ObjectDestroy)                                                                                   \
	X(object_cast_to, ObjectCastTo)                                                                                    \
	X(object_get_instance_binding, ObjectGetInstanceBinding)                                                           \
	X(object_set_instance_binding, ObjectSetInstanceBinding)                                                           \
	X(object_set_instance, ObjectSetInstance)                                                                          \
	X(object_get_instance_id, ObjectGetInstanceId)                                                                     \
	X(object_get_instance_from_id, ObjectGetInstanceFromId)                                                            \
	X(global_get_singleton, GlobalGetSingleton)                                                                        \
	X(ref_get_object, RefGetObject)                                                                                    \
	X(ref_set_object, RefSetObject)                                                                                    \
	X(classdb_construct_object2, ClassdbConstructObject2)                                                              \
	X(classdb_get_method_bind, ClassdbGetMethodBind)                                                                   \
	X(classdb_get_class_tag, ClassdbGetClassTag)                                                                       \
	X(classdb_register_extension_class5, ClassdbRegisterExtensionClass5)                                               \
	X(classdb_register_extension_class_method, ClassdbRegisterExtensionClassMethod)                                    \
	X(classdb_register_extension_class_property, ClassdbRegisterExtensionClassProperty)                                \
	X(classdb_register_extension_class_property_indexed, ClassdbRegisterExtensionClassPropertyIndexed)                 \
	X(classdb_register_extension_class_property_group, ClassdbRegisterExtensionClassPropertyGroup)                     \
	X(classdb_register_extension_class_property_subgroup, ClassdbRegisterExtensionClassPropertySubgroup)               \
	X(classdb_register_extension_class_signal, ClassdbRegisterExtensionClassSignal)                                    \
	X(classdb_unregister_extension_class, ClassdbUnregisterExtensionClass)                                             \
	X(editor_help_load_xml_from_utf8_chars_and_len, EditorHelpLoadXmlFromUtf8CharsAndLen)

// The engine's header spells this one typedef "GDExtensions...".
using GDExtensionInterfaceEditorHelpLoadXmlFromUtf8CharsAndLen =
		GDExtensionsInterfaceEditorHelpLoadXmlFromUtf8CharsAndLen;

namespace gd::api {

#define CADENZA_DECLARE_INTERFACE_FUNCTION(name, type) extern GDExtensionInterface##type name;
CADENZA_INTERFACE_FUNCTIONS(CADENZA_DECLARE_INTERFACE_FUNCTION)
#undef CADENZA_DECLARE_INTERFACE_FUNCTION

// The library handle Godot gave this extension; identifies it in registration calls.
extern GDExtensionClassLibraryPtr library;

// Loads every function; false (after printing which one) if this Godot lacks any.
bool load(GDExtensionInterfaceGetProcAddress get_proc_address, GDExtensionClassLibraryPtr library);

} // namespace gd::api
