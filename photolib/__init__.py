"""photolib: analytical photogrammetry, chapter 5 (space intersection).

The public API: everything a notebook or a script needs is importable from here,
``from photolib import Camera, Photo, collinearity_intersection``. Each name lives in exactly
one module (named in the groups below); the modules themselves stay importable for the details
(result classes, constants). The teaching helpers (datasets, synthetic scenes, self-checks) are
in :mod:`photolib.workbook`; the command line is :mod:`photolib.cli`.

The names are loaded lazily (as SPEC 1 describes it for scientific Python): ``import photolib``
reads the list of public names from ``__init__.pyi`` and imports nothing else; a module (and
SciPy or scikit-image behind it) is imported the first time one of its names is used. So every
command and every notebook kernel starts quickly, and Ctrl-C during start-up is handled. Four
public functions share their name with their module (``collinearity``, ``dlt_resection``,
``monoplot``, ``mosaic``): as attributes of the package they are the functions; the modules are
``importlib.import_module("photolib.monoplot")``.

>>> import photolib
>>> photolib.rotation_matrix(0, 0, 0, unit="deg").tolist()
[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
"""

import importlib
import sys

__version__ = "0.1.0"


def _public_names() -> tuple[dict[str, str], list[str]]:
    """The public name -> its module (the ``from .module import name`` lines) and ``__all__``, read
    from the stub ``__init__.pyi`` with plain string operations (no import: this runs at start-up)."""
    where: dict[str, str] = {}
    order: list[str] = []
    module, target, open_bracket = "", None, False
    with open(__file__[: -len(".py")] + ".pyi", encoding="utf-8") as stub:
        for line in stub:
            words = line.split("#")[0].replace(",", " ").replace("(", " ( ").replace(")", " ) ").split()
            if words[:1] == ["from"] and words[1].startswith(".") and words[2:3] == ["import"]:
                module, target, words = words[1][1:], "import", words[3:]
                open_bracket = words[:1] == ["("]
            elif words[:2] == ["__all__", "="]:
                target, words, open_bracket = "all", words[2:], True
            for word in words:
                if target == "import" and word not in ("(", ")"):
                    where[word] = module
                elif target == "all" and word[:1] in "'\"":
                    order.append(word.strip("'\""))
            if not open_bracket or ")" in words or "]" in words:
                target, open_bracket = None, False
    return where, order


_WHERE, __all__ = _public_names()


def __getattr__(name: str) -> object:
    """Import the module of a public name when the name is first used, and keep the name."""
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'photolib' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names with the package's own attributes (tab completion)."""
    return sorted(set(globals()) | set(__all__))


class _Package(type(sys)):
    """The package's module type: a submodule that shares its name with a public function (``photolib.monoplot``)
    does not replace the function as an attribute when the submodule is imported."""

    def __setattr__(self, name: str, value: object) -> None:
        if isinstance(value, type(sys)) and name in _WHERE:
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
