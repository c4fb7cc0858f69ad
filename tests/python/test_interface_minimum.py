"""compatibility_minimum in cadenza.gdextension is true to what the binding calls.

Every C interface function the binding loads (gdextension/binding/interface.h) must exist since a
version no newer than compatibility_minimum, by the @since tags of the engine's own header, and
none may be deprecated. The extension refuses older engines at load; this test keeps that promise
honest when someone adds a function.
"""

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
ENGINE_HEADER = REPO / "build/godot_api/gdextension_interface.h"


def version(text):
    return tuple(int(part) for part in text.split("."))


def used_functions():
    source = (REPO / "gdextension/binding/interface.h").read_text()
    block = source.split("#define CADENZA_INTERFACE_FUNCTIONS(X)", 1)[1].split("\nnamespace", 1)[0]
    return re.findall(r"X\((\w+),", block)


def engine_docs():
    """name -> (since, deprecated) for every function the engine header documents."""
    docs = {}
    for comment in re.findall(r"/\*\*(.*?)\*/", ENGINE_HEADER.read_text(), re.S):
        name = re.search(r"@name (\w+)", comment)
        since = re.search(r"@since ([\d.]+)", comment)
        if name and since:
            docs[name.group(1)] = (version(since.group(1)), "@deprecated" in comment)
    return docs


def compatibility_minimum():
    text = (REPO / "godot_project/addons/cadenza/cadenza.gdextension").read_text()
    return version(re.search(r'compatibility_minimum\s*=\s*"([\d.]+)"', text).group(1))


def test_binding_loads_a_meaningful_set_of_functions():
    functions = used_functions()
    assert len(functions) > 40
    assert "classdb_register_extension_class5" in functions


def test_every_function_exists_in_the_minimum_version_and_is_current():
    docs = engine_docs()
    minimum = compatibility_minimum()
    problems = []
    for name in used_functions():
        if name not in docs:
            problems.append(f"{name}: not in the engine header")
            continue
        since, deprecated = docs[name]
        if since > minimum:
            problems.append(f"{name}: since {since}, newer than compatibility_minimum {minimum}")
        if deprecated:
            problems.append(f"{name}: deprecated")
    assert not problems, "\n".join(problems)
