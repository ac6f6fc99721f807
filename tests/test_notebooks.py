"""Notebook hygiene: stored, executed, deterministic, portable; student copies run."""

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SOLUTIONS = sorted((ROOT / "notebooks").glob("*.ipynb"))
STUDENT = sorted((ROOT / "notebooks" / "exercises").glob("*.ipynb"))
# absolute machine paths that must not be stored in a notebook (written in pieces so that this
# file does not itself contain them)
ABSOLUTE = re.compile(
    "|".join(re.escape("/" + d + "/") for d in ("home", "root", "tmp", "Users", "work")) + r"|[A-Z]:\\\\|site-packages"
)


def _load(p):
    return json.loads(p.read_text(encoding="utf-8"))


def _code(nb):
    return [c for c in nb["cells"] if c["cell_type"] == "code" and "".join(c["source"]).strip()]


def test_there_are_notebooks():
    assert len(SOLUTIONS) >= 1


@pytest.mark.parametrize("path", SOLUTIONS, ids=lambda p: p.name)
def test_solution_notebook_hygiene(path):
    nb = _load(path)
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    code = _code(nb)
    assert [c["execution_count"] for c in code] == list(range(1, len(code) + 1)), "re-run top to bottom"
    text = path.read_text(encoding="utf-8")
    assert path.stat().st_size < 3_000_000, "notebook too large: smaller figures"
    for c in code:
        assert "execution" not in c.get("metadata", {}), "timing metadata stored"
        for o in c.get("outputs", []):
            assert o["output_type"] != "error", f"stored error in {path.name}"
            if o["output_type"] == "stream":
                assert o["name"] == "stdout", f"stderr output (a warning?) stored in {path.name}"
            body = json.dumps(o.get("text", "")) + json.dumps(o.get("data", {}).get("text/plain", ""))
            assert "np.float64(" not in body, "numpy scalar repr in an output: format the number"
            assert not re.search(r"-0\.0+(?![0-9])", body), "negative zero printed"
            assert not re.search(r"at 0x[0-9a-f]{6,}", body), "memory address in an output"
    assert not ABSOLUTE.search(text), "absolute machine path stored"
    first = nb["cells"][0]
    assert first["cell_type"] == "markdown" and "".join(first["source"]).startswith("# ")


@pytest.mark.parametrize("path", STUDENT, ids=lambda p: p.name)
def test_student_copy_runs_with_exercises_not_done(path):
    """Run All in a student copy: only the tagged exercise cells fail, everything else runs."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    errors = []
    for c in nb.cells:
        if c.cell_type != "code":
            continue
        for o in c.outputs:
            if o.output_type == "error":
                errors.append((o.ename, "raises-exception" in c.metadata.get("tags", [])))
    assert errors, "a student copy should have unfinished exercises"
    # the exercise stubs raise, and so do their check cells until full marks (photolib.workbook.grading_cell)
    assert all(name in ("NotImplementedError", "NotFullMarks") and tagged for name, tagged in errors), errors
    texts = [
        "".join(o.get("text", "")) + "".join(o.get("data", {}).get("text/plain", ""))
        for c in nb.cells
        if c.cell_type == "code"
        for o in c.outputs
    ]
    assert any("not attempted" in t for t in texts), "the self-checks should report 'not attempted'"
