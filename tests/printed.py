"""Compare computed numbers with values printed on the slides, at the printed precision."""

import numpy as np


def decimals(text):
    text = text.strip()
    return len(text.split(".")[1]) if "." in text else 0


def mismatches(computed, printed, slack=0):
    """Entries where ``computed`` rounded to the printed decimals differs from ``printed``.

    ``printed`` is a nested list of strings exactly as on the slide. ``slack`` allows that
    many units in the last printed place (0: must round to the same digits).
    """
    computed = np.asarray(computed, dtype=float)
    flat = np.array(printed, dtype=object).ravel()
    out = []
    for idx, (c, p) in enumerate(zip(computed.ravel(), flat)):
        d = decimals(p)
        unit = 10.0**-d
        if abs(round(c, d) - float(p)) > unit * (slack + 0.5):
            out.append((np.unravel_index(idx, computed.shape), c, p))
    return out
