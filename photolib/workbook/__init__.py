"""The workbook side of photolib: what the notebooks need besides the library.

- :mod:`~photolib.workbook.datasets`: the lecture's data files (``load_lecture5``, ``data_path``);
- :mod:`~photolib.workbook.scene`: the synthetic aerial photos draped over the terrain;
- :mod:`~photolib.workbook.compare`: an image against its ground truth, tile by tile (``tile_shifts``);
- :mod:`~photolib.workbook.exercises`: the exercises' self-checks, one module per notebook;
- :mod:`~photolib.workbook.student_copies`: the student copies of the notebooks
  (``python -m photolib.workbook.exercises [--check]``);
- :mod:`~photolib.workbook.grading`: ``python -m photolib.workbook.exercises grade DIR`` grades a
  folder of submissions from the pristine checks;
- :mod:`~photolib.workbook.runner`: ``python -m photolib.workbook`` re-executes the notebooks;
- :mod:`~photolib.workbook.figures`, :mod:`~photolib.workbook.figures_rectification`,
  :mod:`~photolib.workbook.plotting`: the lessons' figures (notebooks 01-08 and 09);
- :mod:`~photolib.workbook.interactive`: the B/H explorer of notebook 04 (ipywidgets) and its
  static figure;
- :mod:`~photolib.workbook.gcp_scene`: the ground control points of notebook 08;
- :mod:`~photolib.workbook.ngi`: the real NGI photos of notebook 09 and their cached tie points;
- :mod:`~photolib.workbook.translate`: the Persian edition's catalogues and notebooks
  (``python -m photolib.workbook.translate [--check]``); :func:`set_language` chooses the language
  of the workbook's messages (:mod:`~photolib.workbook.language`).

The library never imports this package; this package builds on the library.
"""

from .language import language, set_language

__all__ = ["language", "set_language"]
