"""Where the workbook's data files live, and loaders for the lecture's data sets."""

from __future__ import annotations

from pathlib import Path

from photolib import InputError, Project, load_project

__all__ = ["DATA_DIR", "data_path", "load_lecture5"]

#: The repository's ``data/`` folder (photolib is installed in editable mode from the repository).
DATA_DIR = Path(__file__).resolve().parents[2] / "data"


def data_path(name: str) -> Path:
    """Path of a file in the workbook's ``data/`` folder.

    Parameters
    ----------
    name : str
        File name, e.g. ``"lecture5.json"``.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputError
        If there is no such file.
    """
    p = DATA_DIR / name
    if not p.is_file():
        have = ", ".join(sorted(q.name for q in DATA_DIR.glob("*") if q.is_file())) if DATA_DIR.is_dir() else "none"
        raise InputError(f"no data file {name!r} in the workbook's data folder (available: {have})")
    return p


def load_lecture5() -> Project:
    """The lecture's Example 1/2 photos and the points 1-8 of exercise 5 (a :class:`~photolib.io.Project`)."""
    return load_project(data_path("lecture5.json"))
