"""Chebyshev tools on s in [0, 1] for the reference spectra (numpy only).

Rectangular collocation (Driscoll & Hale, IMA J. Numer. Anal. 36 (2016)):
an unknown is held by its values at the n + 1 Chebyshev points of the second
kind; an equation of order m is collocated at the n + 1 - m Chebyshev points
of the first kind (reached by barycentric interpolation); the m boundary rows
complete a square system. No equation row is dropped, so no spurious
eigenvalues come from row replacement.
"""

import numpy as np


def points(n):
    """The n + 1 Chebyshev points of the second kind on [0, 1], increasing."""
    return (1.0 - np.cos(np.pi * np.arange(n + 1) / n)) / 2.0


def first_kind_points(m):
    """The m Chebyshev points of the first kind on [0, 1], increasing."""
    return (1.0 - np.cos(np.pi * (np.arange(m) + 0.5) / m)) / 2.0


def differentiation_matrix(n):
    """d/ds on the n + 1 points of `points(n)` (Trefethen, Spectral Methods in MATLAB, cheb)."""
    t = np.cos(np.pi * np.arange(n + 1) / n)  # decreasing on [-1, 1]
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(n + 1)
    dt = t[:, None] - t[None, :]
    d = np.outer(c, 1.0 / c) / (dt + np.eye(n + 1))
    d -= np.diag(d.sum(axis=1))  # negative-sum trick: exact on constants
    # s_j = (1 - t_j)/2 in the same order j (s increasing): d/ds = -2 d/dt
    return -2.0 * d


def interpolation_matrix(n, targets):
    """Values at `targets` from values at `points(n)` (barycentric formula, second kind)."""
    s = points(n)
    w = (-1.0) ** np.arange(n + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    targets = np.asarray(targets, dtype=float)
    diff = targets[:, None] - s[None, :]
    exact = np.isclose(diff, 0.0, rtol=0.0, atol=1e-15)
    diff[exact] = 1.0
    q = w[None, :] / diff
    q /= q.sum(axis=1, keepdims=True)
    rows = exact.any(axis=1)
    q[rows] = exact[rows].astype(float)
    return q
