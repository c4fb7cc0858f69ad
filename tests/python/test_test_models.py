"""The committed test models (tests/unit/data/models/*.onnx) are what make_test_models.py makes, so
the C++ runtime's tests check what the script says they check."""

import importlib.util
import sys
from pathlib import Path

import onnx

FOLDER = Path(__file__).resolve().parents[1] / "unit" / "data" / "models"


def load_script():
    spec = importlib.util.spec_from_file_location("make_test_models", FOLDER / "make_test_models.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_committed_models_match_the_script():
    made = load_script().models()
    committed = sorted(p.name for p in FOLDER.glob("*.onnx"))
    assert committed == sorted(made)
    for name, model in made.items():
        on_disk = onnx.load(str(FOLDER / name))
        assert on_disk.graph == model.graph, f"{name}: graph differs; rerun make_test_models.py"
        assert {p.key: p.value for p in on_disk.metadata_props} == {p.key: p.value for p in model.metadata_props}, name
