"""Stability charts of b1: a grid of parameters coloured by the
largest Re lambda from the direct spectrum, computed as a sweep
(:func:`coathanger.sweep.sweep`, any executor).

* :func:`chart_omega_B` -- R = 1, a grid in (omega, B) above the first buckling
  curve B_1(omega); every cell's b1 is the exact whirling helix of Appendix B
  (:func:`helix_solution`), so a task is one spectrum (:func:`omega_B_cell`).
* :func:`chart_R_B` -- omega = gamma = 0, a grid in (R, B) with B = pi^3 sqrt(R) + dB;
  b1 is not exact for R != 1, so a task is one continuation in B from BP1 at one R
  with user points at the column's B values, and the spectrum at each (:func:`R_B_column`).
* :func:`sign_changes`, :func:`brackets`, :func:`check_boundary` -- where the chart
  changes from stable to unstable between neighbouring cells, and whether those
  changes lie on given curves (Hopf / Hamiltonian-Hopf loci) within the grid spacing.
* :func:`read_loci` -- the loci of the scenes fig15 / fig20 (their JSON).

A chart is a dict of plain lists (JSON as it stands): ``x_name``, ``y_name``, ``X``,
``Y`` (n_x by n_y: cell (i, j) is at (X[i][j], Y[i][j])), ``max_re``, ``unstable``,
``lambda`` (the eigenvalue of largest real part, [re, im]), None where a cell is
not computed (``masked``: below the buckling curve) or failed (``failures``: each
with its task's parameters, the error and the ``cells`` [i, j] it leaves empty).

Stable means no eigenvalue right of the imaginary axis beyond the direct
spectrum's rounding (coathanger.rod.stability.on_axis, AXIS_TOL): undamped
(Hamiltonian) spectra put stable eigenvalues on the axis to ~1e-10, whose sign
means nothing.
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np

from ..problems import rod as rod_model
from . import exact, stability

__all__ = ["helix_solution", "omega_B_cell", "R_B_column", "chart_omega_B", "chart_R_B",
           "sign_changes", "brackets", "check_boundary", "read_loci", "cell_verdict",
           "DAMPED_COUNT", "DAMPED_SHIFTS", "PAIRS"]

#: damped spectra: the six eigenvalues nearest 3i, as the damped checks of
#: tests/test_stability_checks.py (-1/gamma accumulates the Kelvin-Voigt spectrum:
#: docs/spectrum.md "Damping").  The lowest pairs of b1 lie between 0 and ~9i for
#: B <= 100, omega <= 3, nearer 3i than the real eigenvalues towards -1/gamma.
DAMPED_COUNT = 6
DAMPED_SHIFTS = (3j, 3.1j + 0.013, 2.9j - 0.021)   # the next when one is an eigenvalue
#: undamped (R_B) charts: the lowest pairs (one eigenvalue of each +-lambda)
PAIRS = 6
#: the rod parameters a chart task passes on (no state: the worker builds the rod)
_ROD_KEYS = ("T", "chi", "P", "Gamma", "LINBC")


def helix_solution(B, omega=0.0, damping=0.0, *, n=1, ntst=16, ncol=6, **params):
    """The exact helix of branch n at (B, omega) (R = 1, Appendix B) as a Solution.

    A solution of problem ``rod`` with the centring statics (ENDBC = 1), at
    the nodes of a uniform mesh: only the linear problem is then discretised.

    Parameters
    ----------
    B : float
        Load, above the branch point of branch n.
    omega : float, optional
        Whirling speed.
    damping : float, optional
        Damping gamma, stored among the parameters (it does not change the helix).
    n : int, optional
        Branch number.
    ntst, ncol : int, optional
        Mesh intervals and collocation nodes per interval.
    **params
        T, chi, P, Gamma, LINBC (rod defaults otherwise).

    Returns
    -------
    coathanger.results.Solution
        ``u`` of shape (ntst * ncol + 1, 18).

    Raises
    ------
    ValueError
        An unknown parameter (named), or B on the straight side of the branch point.
    """
    unknown = sorted(set(params) - set(_ROD_KEYS))
    if unknown:
        raise ValueError(f"helix_solution: unknown parameter(s) {', '.join(unknown)}; known: "
                         f"{', '.join(_ROD_KEYS)}")
    p = {**rod_model.DEFAULTS, **params, "B": float(B), "omega": float(omega),
         "damping": float(damping), "R": 1.0, "ENDBC": float(rod_model.ENDBC_CENTRE)}
    h = exact.helix_at_B(n, p["B"], T=p["T"], omega=p["omega"], chi=p["chi"], P=p["P"], R=1.0,
                         Gamma=p["Gamma"])
    par = np.array([float(p[k]) for k in rod_model.PARNAMES])
    return h.solution(par, ntst, ncol, label=1, ty=9, pt=1, problem="rod")


def cell_verdict(lam, sp=None):
    """The verdict on one cell from its eigenvalues.

    Unstable when an eigenvalue lies right of the axis beyond the rounding
    (:func:`coathanger.rod.stability.on_axis`), or when the rightmost search
    of the spectrum they come from found one beyond them.

    Parameters
    ----------
    lam : array_like, shape (k,)
        Eigenvalues (complex).
    sp : coathanger.spectral.Spectrum, optional
        The spectrum ``lam`` comes from; its rightmost search
        (``Spectrum.verdict``, ``.rightmost``) adds the eigenvalues beyond them.

    Returns
    -------
    max_re : float or None
        The largest real part (None when the search is undecided).
    top : list of float
        [re, im] of the eigenvalue of largest real part.
    unstable : bool or None
        None when the search is undecided.
    """
    lam = np.asarray(lam, complex)
    top = lam[int(np.argmax(lam.real))]
    if sp is not None and sp.rightmost is not None and sp.rightmost.real > top.real:
        top = sp.rightmost
    if sp is not None and sp.verdict == "undecided":
        return None, [float(top.real), float(top.imag)], None
    right = (lam.real > 0) & ~stability.on_axis(lam)
    unstable = bool(np.any(right)) or (sp is not None and sp.verdict == "unstable")
    return float(top.real), [float(top.real), float(top.imag)], unstable


def _damped_spectrum(sol, count):
    return stability.point_spectrum(sol, count, shifts=DAMPED_SHIFTS, refine=False)


def omega_B_cell(omega, B, damping, *, count=DAMPED_COUNT, ntst=16, ncol=6, **params):
    """One cell of the (omega, B) chart.

    The ``count`` eigenvalues nearest 3i of the exact b1 helix (R = 1) with
    damping gamma.

    Parameters
    ----------
    omega, B : float
        The cell's coordinates.
    damping : float
        Damping gamma.
    count : int, optional
        Number of eigenvalues.
    ntst, ncol : int, optional
        The mesh (see :func:`helix_solution`).
    **params
        T, chi, P, Gamma, LINBC (rod defaults otherwise).

    Returns
    -------
    dict
        ``max_re``, ``lambda`` ([re, im]), ``unstable``, ``backward`` (the
        largest backward error): plain numbers.
    """
    sol = helix_solution(B, omega, damping, ntst=ntst, ncol=ncol, **params)
    sp = _damped_spectrum(sol, count)
    max_re, top, unstable = cell_verdict(sp.eigenvalues, sp)
    return {"max_re": max_re, "lambda": top, "unstable": unstable,
            "backward": float(np.max(sp.backward))}


def R_B_column(R, B, *, pairs=PAIRS, constants=None, **params):
    """One column of the (R, B) chart (omega = gamma = 0).

    b1 continued in B from BP1 at this R with user points at ``B``, the
    ``pairs`` lowest pairs at each.

    Parameters
    ----------
    R : float
        Bending stiffness ratio of the column.
    B : sequence of float, shape (m,)
        Loads, increasing, above BP1.
    pairs : int, optional
        Number of eigenvalue pairs (one of each +-lambda).
    constants : dict, optional
        AUTO constants over the driver's defaults.
    **params
        T, chi, P, Gamma, LINBC (rod defaults otherwise).

    Returns
    -------
    dict
        ``cells``: a list of m dicts as :func:`omega_B_cell` returns (None where
        the branch did not reach that B), ``BP1`` (the computed branch point),
        ``reached`` (the last B of the branch), ``message``.

    Raises
    ------
    ValueError
        An unknown parameter, B not increasing, or B[0] not above BP1.
    """
    from . import driver
    unknown = sorted(set(params) - set(_ROD_KEYS))
    if unknown:
        raise ValueError(f"R_B_column: unknown parameter(s) {', '.join(unknown)}; known: {', '.join(_ROD_KEYS)}")
    B = [float(b) for b in B]
    if any(b2 <= b1 for b1, b2 in zip(B, B[1:])):
        raise ValueError(f"R_B_column: B must increase, got {B}")
    p = {**driver.DEFAULT_PARAMS, **params, "R": float(R), "omega": 0.0, "damping": 0.0}
    consts = {**driver.DEFAULT_CONSTANTS, **(constants or {})}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")       # the driver's MX warnings: a missing cell says it
        bp, B_1 = stability.helical_start(1, p, consts)
        if B[0] <= B_1:
            raise ValueError(f"R_B_column: B = {B[0]:g} is not above BP1 = {B_1:.10g} at R = {R:g}")
        d = driver.helical_branch(bp, 1, B_stop=B[-1] + 0.5, constants={**consts, "UZR": {"B": B}})
    found = {}
    for s in d[0].solutions:
        if s.ty_name == "UZ":
            j = int(np.argmin([abs(float(s.par[0]) - b) for b in B]))
            if abs(float(s.par[0]) - B[j]) <= 1e-9 * max(1.0, B[j]):
                found[j] = s
    out = []
    for j in range(len(B)):
        if j not in found:
            out.append(None)
            continue
        sol = stability.with_par(found[j], LINBC=p["LINBC"])
        reps, sp = stability.lowest_pairs(sol, pairs, symmetric=True, refine=False)
        max_re, top, unstable = cell_verdict(reps, sp)
        out.append({"max_re": max_re, "lambda": top, "unstable": unstable,
                    "backward": float(np.max(sp.backward))})
    return {"cells": out, "BP1": B_1, "reached": float(d[0].par[-1, 0]), "message": d.message or ""}


# --------------------------------------------------------------------- the charts
def _grid_chart(x_name, y_name, X, Y):
    nx, ny = np.shape(X)
    none = [[None] * ny for _ in range(nx)]
    return {"x_name": x_name, "y_name": y_name, "X": np.asarray(X, float).tolist(),
            "Y": np.asarray(Y, float).tolist(), "max_re": [r[:] for r in none],
            "unstable": [r[:] for r in none], "lambda": [r[:] for r in none],
            "backward": [r[:] for r in none], "masked": [r[:] for r in none], "failures": []}


def _store(chart, i, j, cell):
    for key in ("max_re", "unstable", "lambda", "backward"):
        chart[key][i][j] = cell[key]


def _sweep(fn, tasks, executor, workers, progress, desc):
    from ..sweep import sweep
    return sweep(fn, tasks, executor=executor, workers=workers, progress=progress, desc=desc,
                 preload=[__name__])


def chart_omega_B(omega, B, damping=0.05, *, params=None, ntst=16, ncol=6, count=DAMPED_COUNT,
                  executor=None, workers=None, progress=None):
    """The (omega, B) chart of b1 at R = 1.

    Cell (i, j) is at (omega[i], B[j]); cells at or below the first buckling
    curve B_1(omega) (Appendix B, formula (B)) are masked.

    Parameters
    ----------
    omega : sequence of float, shape (nx,)
    B : sequence of float, shape (ny,)
    damping : float, optional
        Damping gamma.
    params : dict, optional
        T, chi, P, Gamma, LINBC (rod defaults otherwise).
    ntst, ncol, count : int, optional
        As for :func:`omega_B_cell`.
    executor, workers, progress
        As for :func:`coathanger.sweep.sweep`.

    Returns
    -------
    dict
        The chart (see the module's description), with ``buckling``, the
        curve B_1(omega), and the sweep's timing.
    """
    params = dict(params or {})
    omega = [float(w) for w in omega]
    B = [float(b) for b in B]
    X, Y = np.meshgrid(omega, B, indexing="ij")
    chart = _grid_chart("omega", "B", X, Y)
    p = {**rod_model.DEFAULTS, **params}
    B_1 = [exact.branch_point(1, T=p["T"], omega=w, chi=p["chi"], P=p["P"], Gamma=p["Gamma"]) for w in omega]
    chart["buckling"] = {"x": omega, "y": B_1, "name": "B_1(omega) (Appendix B)"}
    tasks, where = [], []
    for i, w in enumerate(omega):
        for j, b in enumerate(B):
            if b <= B_1[i] * (1 + 1e-12):
                chart["masked"][i][j] = "at or below B_1(omega): the straight rod, no b1"
                continue
            tasks.append({"omega": w, "B": b, "damping": float(damping), "count": int(count),
                          "ntst": int(ntst), "ncol": int(ncol), **params})
            where.append((i, j))
    res = _sweep(omega_B_cell, tasks, executor, workers, progress, "chart omega-B")
    for (i, j), cell in zip(where, res.results):
        if cell is not None:
            _store(chart, i, j, cell)
    chart["failures"] = [{**f.as_dict(), "cells": [list(where[f.index])]} for f in res.failures]
    chart.update({"kind": "omega_B", "damping": float(damping), "R": 1.0, "params": params,
                  "NTST": int(ntst), "NCOL": int(ncol), "count": int(count),
                  "shift": [DAMPED_SHIFTS[0].real, DAMPED_SHIFTS[0].imag],
                  "cells": len(tasks), "sweep_seconds": res.seconds, "executor": res.executor,
                  "workers": res.workers})
    return chart


def chart_R_B(R, dB, *, params=None, constants=None, pairs=PAIRS, executor=None, workers=None,
              progress=None):
    """The (R, B) chart of b1 at omega = gamma = 0.

    Cell (i, j) is at (R[i], pi^3 sqrt(R[i]) + dB[j]) ((char_coat): BP1 of the
    straight rod), one task per R (a continuation from BP1).

    Parameters
    ----------
    R : sequence of float, shape (nx,)
        Positive stiffness ratios.
    dB : sequence of float, shape (ny,)
        Positive, increasing distances above BP1.
    params : dict, optional
        P, Gamma, LINBC; T = chi = 0 is required (BP1 is then pi^3 sqrt(R)).
    constants : dict, optional
        AUTO constants of the continuations.
    pairs : int, optional
        As for :func:`R_B_column`.
    executor, workers, progress
        As for :func:`coathanger.sweep.sweep`.

    Returns
    -------
    dict
        The chart (see the module's description), with ``buckling`` and
        ``BP1_computed`` (one per R).

    Raises
    ------
    ValueError
        T or chi non-zero, dB not positive and increasing, or R not positive.
    """
    params = dict(params or {})
    if params.get("T", 0.0) or params.get("chi", 0.0):
        raise ValueError("chart_R_B: T and chi must be 0 (the grid is B = pi^3 sqrt(R) + dB)")
    R = [float(r) for r in R]
    dB = [float(d) for d in dB]
    if any(d <= 0 for d in dB) or any(b <= a for a, b in zip(dB, dB[1:])):
        raise ValueError(f"chart_R_B: dB must be positive and increasing, got {dB}")
    if any(r <= 0 for r in R):
        raise ValueError(f"chart_R_B: R must be positive, got {R}")
    B_1 = [exact.branch_point(1, R=r) for r in R]
    X = np.array([[r] * len(dB) for r in R])
    Y = np.array([[b + d for d in dB] for b in B_1])
    chart = _grid_chart("R", "B", X, Y)
    chart["buckling"] = {"x": R, "y": B_1, "name": "pi^3 sqrt(R) (char_coat)"}
    tasks = [{"R": r, "B": list(Y[i]), "pairs": int(pairs), "constants": dict(constants or {}), **params}
             for i, r in enumerate(R)]
    res = _sweep(R_B_column, tasks, executor, workers, progress, "chart R-B")
    for i, col in enumerate(res.results):
        if col is None:
            continue
        for j, cell in enumerate(col["cells"]):
            if cell is None:
                chart["failures"].append({"index": i, "params": {"R": R[i], "B": float(Y[i][j])},
                                          "cells": [[i, j]], "error": "NotReached",
                                          "message": f"b1 ended at B = {col['reached']:.10g} "
                                                     f"({col['message'] or 'EP'})"})
            else:
                _store(chart, i, j, cell)
    chart["failures"] = [{**f.as_dict(), "cells": [[f.index, j] for j in range(len(dB))]}
                         for f in res.failures] + chart["failures"]
    chart.update({"kind": "R_B", "omega": 0.0, "damping": 0.0, "dB": dB, "params": params,
                  "pairs": int(pairs), "cells": len(R) * len(dB), "sweep_seconds": res.seconds,
                  "executor": res.executor, "workers": res.workers,
                  "BP1_computed": [None if c is None else c["BP1"] for c in res.results]})
    return chart


# ------------------------------------------------------------- boundary and loci
def _local_spacing(values, k):
    """Spacing of a 1-D coordinate sequence at index k (to the nearer neighbour)."""
    if len(values) < 2:
        return 1.0
    gaps = [abs(values[k + 1] - values[k])] if k + 1 < len(values) else []
    gaps += [abs(values[k] - values[k - 1])] if k > 0 else []
    return max(min(gaps), 1e-300)


def sign_changes(chart):
    """Neighbouring computed cells of which one is stable and the other not.

    Pairs (i, j)-(i+1, j) (axis "x") and (i, j)-(i, j+1) (axis "y").

    Parameters
    ----------
    chart : dict
        A chart (:func:`chart_omega_B`, :func:`chart_R_B`).

    Returns
    -------
    list of dict
        One per change: the two cells' coordinates ``a``, ``b``, their indices
        ``cells``, the ``axis``, the local spacings ``h`` = (hx, hy) and what it
        ``becomes``.
    """
    X, Y, U = chart["X"], chart["Y"], chart["unstable"]
    nx, ny = len(X), len(X[0]) if X else 0
    out = []
    for i in range(nx):
        for j in range(ny):
            if U[i][j] is None:
                continue
            for di, dj, axis in ((1, 0, "x"), (0, 1, "y")):
                k, m = i + di, j + dj
                if k >= nx or m >= ny or U[k][m] is None or U[k][m] == U[i][j]:
                    continue
                hx = _local_spacing([X[q][j] for q in range(nx)], i) if axis == "y" else abs(X[k][m] - X[i][j])
                hy = _local_spacing(Y[i], j) if axis == "x" else abs(Y[k][m] - Y[i][j])
                out.append({"a": [X[i][j], Y[i][j]], "b": [X[k][m], Y[k][m]], "cells": [[i, j], [k, m]],
                            "axis": axis, "h": [hx, hy],
                            "becomes": "unstable" if U[k][m] else "stable"})
    return out


def _point_segment(p, a, b):
    ab = b - a
    t = 0.0 if not ab.any() else float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def _segments_distance(a, b, c, d):
    """Distance between the segments ab and cd (0 when they cross)."""
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if ((o1 > 0) != (o2 > 0)) and ((o3 > 0) != (o4 > 0)) and 0 not in (o1, o2, o3, o4):
        return 0.0
    return min(_point_segment(c, a, b), _point_segment(d, a, b), _point_segment(a, c, d),
               _point_segment(b, c, d))


def _curve_distance(change, curve):
    """Distance from a sign change's segment to a curve (polyline, or a single point), in
    units of the local grid spacing (x / hx, y / hy)."""
    h = np.asarray(change["h"], float)
    a = np.asarray(change["a"], float) / h
    b = np.asarray(change["b"], float) / h
    pts = np.column_stack([np.asarray(curve["x"], float), np.asarray(curve["y"], float)]) / h
    if len(pts) == 1:
        return _point_segment(pts[0], a, b)
    return min(_segments_distance(a, b, pts[k], pts[k + 1]) for k in range(len(pts) - 1))


def check_boundary(chart, curves, tol=1.0):
    """Does every stable/unstable change of the chart lie on one of ``curves``?

    Parameters
    ----------
    chart : dict
        A chart.
    curves : iterable of dict
        Each with ``x``, ``y`` lists (a polyline or a single point) and a ``name``.
    tol : float, optional
        Largest distance, in local grid spacings.

    Returns
    -------
    dict
        ``ok``, ``tol``, ``worst`` (largest distance, in spacings), ``changes``
        (every sign change with its nearest curve and distance; 0: the curve
        crosses the segment between the two cells, which bracket it),
        ``unexplained`` (those farther than tol).

    Raises
    ------
    ValueError
        No curves given.
    """
    curves = list(curves)
    if not curves:
        raise ValueError("check_boundary: no curves given")
    rows = []
    for ch in sign_changes(chart):
        dist = [_curve_distance(ch, c) for c in curves]
        k = int(np.argmin(dist))
        rows.append({**ch, "curve": curves[k].get("name", str(k)), "distance": float(dist[k])})
    bad = [r for r in rows if r["distance"] > tol]
    return {"ok": not bad, "tol": tol, "worst": max((r["distance"] for r in rows), default=0.0),
            "changes": rows, "unexplained": bad}


def brackets(chart, point, axis):
    """Whether a stable/unstable change along ``axis`` brackets ``point``.

    Parameters
    ----------
    chart : dict
        A chart.
    point : (float, float)
        (x, y).
    axis : {'x', 'y'}

    Returns
    -------
    bool
        True if ``point`` lies on the segment between the two cells of such a change.

    Raises
    ------
    ValueError
        axis not 'x' or 'y'.
    """
    if axis not in ("x", "y"):
        raise ValueError(f"axis must be 'x' or 'y', got {axis!r}")
    p = np.asarray(point, float)
    for ch in sign_changes(chart):
        if ch["axis"] != axis:
            continue
        h = np.asarray(ch["h"], float)
        if _point_segment(p / h, np.asarray(ch["a"]) / h, np.asarray(ch["b"]) / h) <= 1e-9:
            return True
    return False


def read_loci(path, kind):
    """The loci written by the scenes fig15 / fig20, as curves for :func:`check_boundary`.

    Parameters
    ----------
    path : str or os.PathLike
        fig15.json (kind 'omega_B': loci with ``gamma``, ``omega``, ``B``,
        ``ends``) or fig20.json (kind 'R_B': ``name``, ``R``, ``B``, ``ends``).
    kind : {'omega_B', 'R_B'}

    Returns
    -------
    list of dict
        ``name``, ``x``, ``y``, ``ends`` (and ``gamma`` for 'omega_B').

    Raises
    ------
    ValueError
        The file is unreadable, not JSON, or a locus lacks a key or has lists
        of different lengths; the message names the file.
    """
    xkey, label = {"omega_B": ("omega", "gamma"), "R_B": ("R", "name")}[kind]
    try:
        with open(path) as f:
            data = json.load(f)
    except OSError as exc:
        raise ValueError(f"loci file {path}: {exc.strerror or exc}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"loci file {path}: not JSON ({exc})") from None
    loci = data.get("loci") if isinstance(data, dict) else None
    if not isinstance(loci, list):
        raise ValueError(f"loci file {path}: no \"loci\" list (expected fig15.json / fig20.json)")
    out = []
    for k, loc in enumerate(loci):
        missing = [key for key in (label, xkey, "B") if key not in loc]
        if missing:
            raise ValueError(f"loci file {path}: locus {k} lacks {', '.join(missing)} "
                             f"(a {kind} chart reads {label}, {xkey}, B)")
        x, y = np.asarray(loc[xkey], float), np.asarray(loc["B"], float)
        if x.shape != y.shape or x.ndim != 1 or not len(x):
            raise ValueError(f"loci file {path}: locus {k}: {xkey} and B must be lists of one length")
        name = f"gamma = {loc['gamma']:g}" if kind == "omega_B" else str(loc["name"])
        c = {"name": name, "x": x.tolist(), "y": y.tolist(), "ends": loc.get("ends", [])}
        if kind == "omega_B":
            c["gamma"] = float(loc["gamma"])
        out.append(c)
    return out
