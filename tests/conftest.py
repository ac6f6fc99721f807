import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from photolib.workbook.datasets import load_lecture5  # noqa: E402


@pytest.fixture(scope="session")
def lecture():
    """The lecture's project (Examples 1/2, points 1-8)."""
    return load_lecture5()


@pytest.fixture(scope="session")
def pair(lecture):
    return [lecture.photos["1"], lecture.photos["2"]]


@pytest.fixture(scope="session")
def lecture_xy(lecture):
    """Image coordinates of points 1-8, shape (8, 2, 2), in point order."""
    ids = [str(i) for i in range(1, 9)]
    return np.array([[lecture.points[i]["1"], lecture.points[i]["2"]] for i in ids])
