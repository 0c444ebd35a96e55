"""What the scenes of families of equilibria and cycles share (ab_cycles, lorenz_pd)."""

from __future__ import annotations

import numpy as np


def complex_pairs(values) -> list:
    """Complex values as [[re, im], ...] (the JSON's eigenvalues and multipliers).

    Parameters
    ----------
    values : array_like, shape (n,), complex
        The values.

    Returns
    -------
    list of list of float
        n pairs.
    """
    return [[float(z.real), float(z.imag)] for z in np.asarray(values, complex)]


def stability_runs(x, y, stable) -> list:
    """A curve cut into runs of equal stability.

    Each run after the first starts at the last point of the one before, so
    the curve is unbroken and a change is drawn at the point where it was
    found (a located PD or HB is the last point of the old stability). A point
    without stability (None: the Hopf point or the doubled orbit that starts a
    family) is drawn as the next.

    Parameters
    ----------
    x, y : sequence of float, length n
        The curve.
    stable : sequence of bool or None, length n
        The stability at each point.

    Returns
    -------
    list of tuple
        (xs, ys, stable) per run.
    """
    flags = list(stable)
    for k in range(len(flags) - 2, -1, -1):
        if flags[k] is None:
            flags[k] = flags[k + 1]
    out, i = [], 0
    while i < len(x):
        j = i
        while j + 1 < len(x) and flags[j + 1] == flags[i]:
            j += 1
        first = max(i - 1, 0)
        out.append((x[first:j + 1], y[first:j + 1], flags[i]))
        i = j + 1
    return out
