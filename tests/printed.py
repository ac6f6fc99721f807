"""Compare computed numbers with values printed on the slides, at the printed precision.

The comparison itself is photolib's (:func:`photolib.report.compare_with_slide`, the one the
notebooks show); this only lists the entries that differ, for assertions.
"""

import numpy as np

from photolib.report import compare_with_slide


def mismatches(computed, printed, slack=0):
    """Entries where ``computed`` rounded to the printed decimals differs from ``printed``.

    ``printed`` is a nested list of strings exactly as on the slide (as many as ``computed`` has
    values). ``slack`` allows that many units in the last printed place (0: must round to the same
    digits). Returns a list of (index in ``computed``, computed value, printed text).
    """
    computed = np.asarray(computed, dtype=float)
    printed = np.array(printed, dtype=object).reshape(computed.shape)
    table = compare_with_slide(computed, printed, slack=slack)
    return [
        (idx, value, text)
        for idx, (_, value, text, _, agrees) in zip(np.ndindex(computed.shape), table.rows)
        if not agrees
    ]
