"""The workbook side of photolib: what the notebooks need besides the library.

- :mod:`~photolib.workbook.datasets`: the lecture's data files (``load_lecture5``, ``data_path``);
- :mod:`~photolib.workbook.scene`: the synthetic aerial photos draped over the terrain;
- :mod:`~photolib.workbook.compare`: an image against its ground truth, tile by tile (``tile_shifts``);
- :mod:`~photolib.workbook.exercises`: the exercises' self-checks, one module per notebook;
- :mod:`~photolib.workbook.student_copies`: the student copies of the notebooks
  (``python -m photolib.workbook.exercises [--check]``);
- :mod:`~photolib.workbook.runner`: ``python -m photolib.workbook`` re-executes the notebooks.

The library never imports this package; this package builds on the library.
"""
