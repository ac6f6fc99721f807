"""The layout rules of CONTRIBUTING.md, checked: module and function sizes, import direction, privacy.

Each rule keeps the library readable beside the lecture; a failure names the place to split or fix.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "photolib"
MAX_MODULE_LINES = 800
MAX_FUNCTION_LINES = 80  # body, without the docstring


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        if "_generated" not in path.parts:
            yield path


def _name(path):
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(module_name, is_package, node):
    """Absolute name of what an ``ImportFrom`` node imports from."""
    if node.level == 0:
        return node.module or ""
    base = module_name.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(path):
    """(target module, imported names, inside a function?) of every photolib import in a file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    name, is_pkg = _name(path), path.name == "__init__.py"
    nested = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for inner in ast.walk(node):
                nested.add(id(inner))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            target = _resolve(name, is_pkg, node)
            if target.startswith("photolib"):
                out.append((target, [a.name for a in node.names], id(node) in nested))
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("photolib"):
                    out.append((a.name, [], id(node) in nested))
    return out


def test_no_module_is_oversized():
    big = [
        f"{p.relative_to(ROOT)}: {n} lines"
        for p in _modules()
        if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES
    ]
    assert not big, f"split these modules by responsibility (limit {MAX_MODULE_LINES} lines): {big}"


def test_no_function_is_oversized():
    long = []
    for path in _modules():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                body = node.body
                doc = isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant)
                start = body[1].lineno if doc and len(body) > 1 else body[0].lineno
                n = node.end_lineno - start + 1
                if n > MAX_FUNCTION_LINES:
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({n} lines)")
    assert not long, f"split these functions into named stages (limit {MAX_FUNCTION_LINES} lines): {long}"


def test_no_private_name_crosses_a_module():
    bad = []
    for path in _modules():
        me = _name(path)
        for target, names, _ in _imports(path):
            for n in names:
                if n.startswith("_") and not n.startswith("__") and target != me:
                    bad.append(f"{path.relative_to(ROOT)} imports {n} from {target}")
    assert not bad, f"make what two modules share public within the package: {bad}"


def test_library_never_imports_the_cli_or_the_workbook():
    bad = []
    for path in _modules():
        me = _name(path)
        if me.startswith(("photolib.cli", "photolib.workbook")) or me in ("photolib.__main__",):
            continue
        for target, _, _ in _imports(path):
            if target.startswith(("photolib.cli", "photolib.workbook")):
                bad.append(f"{me} imports {target}")
    assert not bad, f"imports flow from the cli and workbook to the library, never back: {bad}"


def test_imports_flow_one_way():
    """No import cycle among the library's modules (module-level and function-level imports alike)."""
    graph = {}
    for path in _modules():
        me = _name(path)
        deps = set()
        for target, names, _ in _imports(path):
            if target == "photolib" and me != "photolib":
                deps.add("photolib")
            elif target != me:
                deps.add(target)
                deps.update(f"{target}.{n}" for n in names)  # `from photolib.workbook import exercises`
        graph[me] = deps
    graph = {m: {d for d in deps if d in graph and d != m} for m, deps in graph.items()}
    # a package's __init__ importing its own submodules is a re-export, not a cycle
    for m, deps in graph.items():
        graph[m] = {d for d in deps if not (d.startswith(m + ".") and PACKAGE.joinpath(*m.split(".")[1:]).is_dir())}
    state, stack, cycles = {}, [], []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                cycles.append(" -> ".join(stack[stack.index(d) :] + [d]))
            elif d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert not cycles, f"import cycles: {cycles}"


@pytest.mark.parametrize("name", ["photolib", "photolib.workbook", "photolib.cli"])
def test_public_names_are_documented(name):
    import importlib

    mod = importlib.import_module(name)
    undocumented = [
        n for n in getattr(mod, "__all__", []) if not (getattr(getattr(mod, n), "__doc__", None) or "").strip()
    ]
    assert not undocumented, f"{name}: public names without a docstring: {undocumented}"
