"""The workbook side of photolib: what the notebooks need besides the library.

- :mod:`~photolib.workbook.datasets`: the lecture's data files (``load_lecture5``, ``data_path``);
- :mod:`~photolib.workbook.scene`: the synthetic aerial photos draped over the terrain;
- :mod:`~photolib.workbook.exercises`: the exercises' self-checks and the student copies;
- :mod:`~photolib.workbook.runner`: ``python -m photolib.workbook`` re-executes the notebooks.

The library never imports this package; this package builds on the library.
"""
