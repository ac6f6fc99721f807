"""Start-up: ``import photolib`` is lazy (no NumPy, SciPy or scikit-image until a name is used), its
list of public names is the stub's, and Ctrl-C / SIGTERM right after ``python -m photolib`` starts
ends the command with its status and one plain line, never a traceback."""

import ast
import importlib
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import photolib
from photolib.workbook.datasets import data_path

STUB = Path(photolib.__file__).with_suffix(".pyi")


def _stub_names():
    where, order = {}, []
    for node in ast.parse(STUB.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.ImportFrom):
            where.update({a.name: node.module for a in node.names})
        elif isinstance(node, ast.Assign) and node.targets[0].id == "__all__":
            order = ast.literal_eval(node.value)
    return where, order


def test_the_lazy_table_is_the_stub_as_python_reads_it():
    where, order = _stub_names()
    assert photolib.__all__ == order
    assert {name: f"photolib.{module}" for name, module in where.items()} == {
        name: f"photolib.{module}" for name, module in importlib.import_module("photolib")._WHERE.items()
    }
    assert set(order) == set(where), "every public name is imported in the stub, and listed in __all__"


@pytest.mark.parametrize("name", _stub_names()[1])
def test_every_public_name_comes_from_its_module(name):
    where, _ = _stub_names()
    module = importlib.import_module(f"photolib.{where[name]}")
    assert getattr(photolib, name) is getattr(module, name)


def test_functions_named_like_their_module_stay_the_functions():
    for name in ("collinearity", "dlt_resection", "monoplot", "mosaic"):
        importlib.import_module(f"photolib.{name}")  # importing the module must not replace the attribute
        assert callable(getattr(photolib, name)) and not isinstance(getattr(photolib, name), type(sys)), name


def test_import_photolib_loads_no_numerical_library():
    code = "import sys, photolib; print(sorted(m for m in ('numpy', 'scipy', 'skimage', 'matplotlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'collinearty'"):
        photolib.collinearty  # noqa: B018


@pytest.mark.parametrize("sig, status, name", [(signal.SIGINT, 130, "SIGINT"), (signal.SIGTERM, 143, "SIGTERM")])
@pytest.mark.parametrize("delay", [0.25, 0.5, 1.0])
def test_a_signal_during_start_up_is_quiet(sig, status, name, delay):
    # Before the lazy package import this window (the ~1 s of SciPy and scikit-image) gave a traceback on
    # SIGINT and a silent kill on SIGTERM. The first ~30 ms are Python's own start-up (site), before any code
    # of the project runs.
    argv = [sys.executable, "-m", "photolib", "intersect", str(data_path("lecture5.json"))]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=30)
    if proc.returncode in (0, -sig):  # finished before the signal, or it came while Python was exiting
        assert out == subprocess.run(argv, capture_output=True, text=True, check=True).stdout, err
        return
    assert proc.returncode == status, err
    assert "Traceback" not in err
    assert err.strip() == f"interrupted ({name})"
