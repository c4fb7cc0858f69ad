#!/usr/bin/env python3
"""Generates Cadenza's typed wrappers of engine classes from Godot's extension_api.json.

Only what bindings.toml lists is generated: classes (every method whose types the binding knows),
global enums, builtin-method hashes and the builtin layout sizes of the engine's build. Everything
is read from the API description of the Godot being built against, so hashes always match it.

usage: generate.py API_JSON BINDINGS_TOML OUT_DIR
"""

import json
import sys
import tomllib
from pathlib import Path

# Builtin types the binding implements (gdextension/binding/builtins.h), by API name.
BUILTINS = {
    "String", "StringName", "NodePath", "Variant", "Array", "Dictionary",
    "PackedByteArray", "PackedStringArray", "PackedFloat32Array", "PackedInt32Array",
    "PackedVector2Array", "PackedVector3Array", "Vector2", "Vector3", "Quaternion", "Basis", "Transform3D", "Color",
}
CPP_KEYWORDS = {"class", "default", "delete", "new", "operator", "template", "this", "char",
                "enum", "namespace", "typename", "union", "export", "register", "bool", "int",
                "float", "double", "const", "static", "case", "switch", "private", "public"}


def cpp_name(name):
    return name + "_" if name in CPP_KEYWORDS else name


class Generator:
    def __init__(self, api, config):
        self.api = api
        self.config = config
        self.classes = {c["name"]: c for c in api["classes"]}
        self.wanted = config["classes"]
        missing = [c for c in self.wanted if c not in self.classes]
        if missing:
            sys.exit(f"generate.py: bindings.toml lists classes this Godot lacks: {missing}")
        for name in self.wanted:
            parent = self.classes[name].get("inherits")
            if parent and parent not in self.wanted:
                sys.exit(f"generate.py: {name} needs its parent {parent} in bindings.toml")
        self.singletons = {s["type"]: s["name"] for s in api["singletons"]}
        self.global_enums = {e["name"]: e for e in api["global_enums"]}
        self.skipped = []
        self.order = self.parents_first()

    def parents_first(self):
        ordered = []

        def visit(name):
            if name in ordered:
                return
            parent = self.classes[name].get("inherits")
            if parent:
                visit(parent)
            ordered.append(name)

        for name in self.wanted:
            visit(name)
        return ordered

    # --- types -----------------------------------------------------------------------------
    def cpp_type(self, api_type, meta=None, context=None):
        """C++ type for an API type seen in class `context`, or None when the binding does not know it."""
        if api_type == "bool":
            return "bool"
        if api_type == "int":
            return "int64_t"
        if api_type == "float":
            return "float" if meta == "float" else "double"
        if api_type in BUILTINS:
            return api_type
        if api_type.startswith("typedarray::"):
            return "Array"
        if api_type.startswith("typeddictionary::"):
            return "Dictionary"
        if api_type.startswith(("enum::", "bitfield::")):
            qualified = api_type.split("::", 1)[1]
            if "." in qualified:
                owner, enum = qualified.split(".", 1)
                # A nested enum is only usable once its class is complete.
                if owner in self.wanted and (context is None or self.order.index(owner) <= self.order.index(context)):
                    return f"{owner}::{enum}"
                return "int64_t"
            return qualified if qualified in self.config["global_enums"] else "int64_t"
        if api_type in self.wanted:
            return f"Ref<{api_type}>" if self.classes[api_type]["is_refcounted"] else api_type
        return None

    def arg_type(self, cpp):
        if cpp in ("bool", "int64_t", "float", "double") or "::" in cpp or cpp in self.config["global_enums"]:
            return cpp
        return f"const {cpp} &"

    def default_value(self, cpp, value):
        """C++ default argument for an API default, or None when it has no simple spelling."""
        if cpp == "bool":
            return value
        if cpp in ("int64_t", "float", "double"):
            return value if value.lstrip("-").replace(".", "", 1).isdigit() else None
        if "::" in cpp or cpp in self.config["global_enums"]:
            return f"{cpp}({value})" if value.lstrip("-").isdigit() else None
        if value == "null":
            return f"{cpp}()"
        if cpp in ("String", "StringName") and value in ('""', '&""'):
            return f"{cpp}()"
        if cpp in ("Array", "Dictionary") and value in ("[]", "{}"):
            return f"{cpp}()"
        if cpp.startswith("Packed") and value == f"{cpp}()":
            return f"{cpp}()"
        return None

    # --- classes ---------------------------------------------------------------------------
    def method_signature(self, cls_name, method):
        ret = method.get("return_value")
        ret_cpp = "void"
        if ret:
            ret_cpp = self.cpp_type(ret["type"], ret.get("meta"), cls_name)
            if ret_cpp is None:
                return None
        args = []
        for arg in method.get("arguments", []):
            cpp = self.cpp_type(arg["type"], arg.get("meta"), cls_name)
            if cpp is None:
                return None
            default = self.default_value(cpp, arg["default_value"]) if "default_value" in arg else None
            args.append((cpp, cpp_name(arg["name"]), default, "default_value" in arg))
        # C++ defaults must be a trailing run: drop any before an argument that has none.
        trailing = True
        for i in range(len(args) - 1, -1, -1):
            cpp, name, default, _ = args[i]
            if default is None:
                trailing = False
            if not trailing:
                args[i] = (cpp, name, None, False)
        return ret_cpp, args

    def generate_class(self, name):
        cls = self.classes[name]
        parent = cls.get("inherits", None)
        decl, defs = [], []
        base = parent if parent else "detail::ObjectHandle"
        decl.append(f"class {name} : public {base} {{\npublic:")
        decl.append(f"\tusing {base}::{base.split('::')[-1]};")
        decl.append(f"\tstatic constexpr const char *class_name = \"{name}\";")
        decl.append(f"\tstatic constexpr bool is_refcounted = {str(cls['is_refcounted']).lower()};")
        decl.append(f"\tstatic const StringName &get_class_static();")
        defs.append(f"const StringName &{name}::get_class_static() {{\n"
                    f"\tstatic const StringName &name = detail::intern(\"{name}\");\n\treturn name;\n}}")
        if name in self.singletons:
            decl.append(f"\tstatic {name} singleton();")
            defs.append(f"{name} {name}::singleton() {{\n"
                        f"\tstatic const GDExtensionObjectPtr object = detail::singleton(\"{self.singletons[name]}\");\n"
                        f"\treturn {name}(object);\n}}")
        for enum in cls.get("enums", []):
            values = ", ".join(f"{v['name']} = {v['value']}" for v in enum["values"])
            decl.append(f"\tenum {enum['name']} : int64_t {{ {values} }};")
        for const in cls.get("constants", []):
            decl.append(f"\tstatic constexpr int64_t {const['name']} = {const['value']};")

        virtuals = [m for m in cls.get("methods", []) if m.get("is_virtual")]
        if virtuals:
            decl.append("\tstruct Virtuals {")
            for m in virtuals:
                decl.append(f"\t\tstatic constexpr detail::VirtualId {m['name']}{{\"{m['name']}\", {m['hash']}u}};")
            decl.append("\t};")

        for method in cls.get("methods", []):
            if method.get("is_virtual"):
                continue
            sig = self.method_signature(name, method)
            if sig is None:
                self.skipped.append(f"{name}.{method['name']}")
                continue
            ret_cpp, args = sig
            mname = cpp_name(method["name"])
            static = method.get("is_static", False)
            const = " const" if method.get("is_const") and not static else ""
            params = ", ".join(f"{self.arg_type(c)}{'' if self.arg_type(c).endswith('&') else ' '}{n}"
                               for c, n, _, _ in args)
            params_decl = ", ".join(
                f"{self.arg_type(c)}{'' if self.arg_type(c).endswith('&') else ' '}{n}"
                + (f" = {d}" if d is not None else "") for c, n, d, _ in args)
            bind = (f"\tstatic const GDExtensionMethodBindPtr bind = detail::method_bind("
                    f"get_class_static(), \"{method['name']}\", {method['hash']}u);")
            object_ptr = "nullptr" if static else "object_"
            call_args = "".join(f", {n}" for _, n, _, _ in args)
            if method.get("is_vararg"):
                # One bind for every instantiation of the template, looked up by {mname}_bind(): a
                # caller can resolve it ahead of its first call (ClassBinder::signal does for emit_signal).
                tparams = "template <typename... Extra>\n\t"
                sep = ", " if params_decl else ""
                decl.append(f"\tstatic GDExtensionMethodBindPtr {mname}_bind();")
                decl.append(f"\t{tparams}{'static ' if static else ''}{ret_cpp} {mname}({params_decl}{sep}const Extra &...extra){const} {{\n"
                            f"\t\treturn detail::vararg_call<{ret_cpp}>({mname}_bind(), {object_ptr}{call_args}, extra...);\n\t}}")
                defs.append(f"GDExtensionMethodBindPtr {name}::{mname}_bind() {{\n{bind}\n\treturn bind;\n}}")
                continue
            decl.append(f"\t{'static ' if static else ''}{ret_cpp} {mname}({params_decl}){const};")
            defs.append(f"{ret_cpp} {name}::{mname}({params}){const} {{\n{bind}\n"
                        f"\treturn detail::ptrcall<{ret_cpp}>(bind, {object_ptr}{call_args});\n}}")
        decl.append("};")
        return "\n".join(decl), "\n\n".join(defs)

    # --- everything ------------------------------------------------------------------------
    def layout(self):
        sizes = next(c for c in self.api["builtin_class_sizes"] if c["build_configuration"] == "float_64")
        by_name = {s["name"]: s["size"] for s in sizes["sizes"]}
        lines = [f"inline constexpr size_t {n}_size = {by_name[n]};" for n in sorted(BUILTINS | {"Object"})]
        copy = []
        for b in self.api["builtin_classes"]:
            if b["name"] not in BUILTINS:
                continue
            for ctor in b["constructors"]:
                args = ctor.get("arguments", [])
                if len(args) == 1 and args[0]["type"] == b["name"]:
                    copy.append(f"inline constexpr int32_t {b['name']}_copy_constructor = {ctor['index']};")
        return lines + copy

    def builtin_hashes(self):
        lines = []
        builtins = {b["name"]: b for b in self.api["builtin_classes"]}
        for type_name, methods in self.config["builtin_methods"].items():
            known = {m["name"]: m for m in builtins[type_name].get("methods", [])}
            for method in methods:
                if method not in known:
                    sys.exit(f"generate.py: {type_name}.{method} is not in this Godot's API")
                lines.append(f"inline constexpr GDExtensionInt {type_name}_{method} = {known[method]['hash']};")
        return lines

    def enums(self):
        out = []
        for name in self.config["global_enums"]:
            enum = self.global_enums[name]
            values = ",\n".join(f"\t{v['name']} = {v['value']}" for v in enum["values"])
            out.append(f"enum {name} : int64_t {{\n{values}\n}};\n"
                       f"template <> inline constexpr const char *enum_name<{name}> = \"{name}\";")
        return out

    def write(self, out_dir):
        out_dir.mkdir(parents=True, exist_ok=True)
        header = self.api["header"]
        version = f"{header['version_major']}.{header['version_minor']}.{header['version_patch']}"
        banner = f"// Generated by gdextension/binding/generate.py from Godot {version}'s extension_api.json. Do not edit.\n"
        (out_dir / "api_layout.gen.h").write_text(
            banner + "#pragma once\n#include <cstddef>\n#include <cstdint>\n#include <gdextension_interface.h>\n\n"
            "namespace gd::layout {\n" + "\n".join(self.layout()) + "\n}\n\n"
            "namespace gd::builtin_hash {\n" + "\n".join(self.builtin_hashes()) + "\n}\n\n"
            f"namespace gd::api_version {{\ninline constexpr uint32_t major = {header['version_major']};\n"
            f"inline constexpr uint32_t minor = {header['version_minor']};\n"
            f"inline constexpr uint32_t patch = {header['version_patch']};\n}}\n")
        decls, defs = [], []
        ordered = self.order
        for n in ordered:
            d, f = self.generate_class(n)
            decls.append(d)
            defs.append(f)
        forwards = "\n".join(f"class {n};" for n in ordered)
        (out_dir / "engine_classes.gen.h").write_text(
            banner + "#pragma once\n#include \"binding/calls.h\"\n\nnamespace gd {\n\n"
            + "\n\n".join(self.enums()) + "\n\n" + forwards + "\n\n" + "\n\n".join(decls) + "\n\n} // namespace gd\n")
        (out_dir / "engine_classes.gen.cpp").write_text(
            banner + "#include \"engine_classes.gen.h\"\n\nnamespace gd {\n\n" + "\n\n".join(defs)
            + "\n\n} // namespace gd\n")
        (out_dir / "skipped_methods.txt").write_text(
            "# Methods of bound classes left out because they use types the binding does not know.\n"
            + "\n".join(self.skipped) + "\n")


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    api = json.loads(Path(sys.argv[1]).read_text())
    config = tomllib.loads(Path(sys.argv[2]).read_text())
    Generator(api, config).write(Path(sys.argv[3]))


if __name__ == "__main__":
    main()
