"""Periodic orbits (AUTO's IPS=2): the starts the runner hands to the engine.

The engine builds the periodic BVP from the problem's own f (u' = T f(u, p)
on [0, 1], u(0) = u(1), AUTO's integral phase condition, T = PAR(11);
fortran/engine/periodic.f90) and computes the Floquet multipliers
(floquet.f90). Here: the start at a Hopf point of an IPS=1 run, as AUTO's
(the stationary orbit there with period 2 pi / w and the tangent along the
Hopf eigenvector), and the checks of a start.

    hb = ch.run("ab", c="demos/c.ab.1")("HB1")
    cycles = ch.run(hb, IPS=2, ICP=["Da", 11], NTST=40, NMX=50)
"""

from __future__ import annotations

import os

import numpy as np

from . import engine
from .constants import ConstantsError, auto_float

__all__ = ["hopf_start", "check_period", "read_orbit_data", "data_start", "doubled_start",
           "PERIODIC_GAP"]

#: The largest |u(t_end) - u(t_0)| of a data file, relative to the orbit's
#: size (the largest range of a component), taken as one period: the start's
#: Newton closes a small gap, a larger one is no periodic orbit.
PERIODIC_GAP = 0.05


def hopf_start(problem, sol, ntst: int, ncol: int, npar: int) -> "engine.Start":
    """The start of the periodic family at the Hopf point ``sol``.

    The stationary orbit u(t) = u_HB on a uniform mesh of ``ntst``
    intervals (degree ``ncol``), PAR(11) = 2 pi / w, and the tangent
    Re(phi exp(2 pi i t)) = Re phi cos 2 pi t - Im phi sin 2 pi t (phi the
    eigenvector of F_u for i w; the engine normalises it), the parameters'
    components 0: the first step, of length DS, gives the orbit of amplitude
    ~|DS| (AUTO's start from an HB).

    Parameters
    ----------
    problem : CompiledProblem
        The problem (its ``eval_func`` gives F_u).
    sol : Solution
        An HB of an IPS=1 run: ``u`` (1, ndim), ``par``.
    ntst, ncol : int
        The run's mesh.
    npar : int
        The run's parameter count (>= 11).

    Returns
    -------
    engine.Start
        ``u``, ``udot`` (ntst*ncol+1, ndim), ``par`` (npar,), ``pardot`` (2,) zeros.
    """
    from .equilibria import hopf_eigenvector
    u_hb = np.asarray(sol.u, float)[0]
    par = np.zeros(npar)
    p = np.asarray(sol.par, float)[:npar]
    par[:len(p)] = p
    try:
        w, vr, vi, _ = hopf_eigenvector(problem, u_hb, par[:problem.npar])
    except ValueError as exc:
        raise ConstantsError(f"IRS = {sol.label}: {exc}", key="IRS", value=sol.label) from None
    par[engine.PERIOD_SLOT - 1] = 2.0 * np.pi / w
    t = np.linspace(0.0, 1.0, ntst + 1)
    s = 2.0 * np.pi * engine.node_coordinates(t, ncol)
    u = np.repeat(u_hb[None, :], len(s), axis=0)
    udot = np.cos(s)[:, None] * vr[None, :] - np.sin(s)[:, None] * vi[None, :]
    return engine.Start(t=t, ncol=ncol, u=u, par=par, udot=udot, pardot=np.zeros(2))


def check_period(par, consts) -> None:
    """ConstantsError naming PAR if the period PAR(11) of a start is not > 0."""
    period = float(par[engine.PERIOD_SLOT - 1])
    if not period > 0:
        line = consts.line_of("PAR") if hasattr(consts, "line_of") else None
        where = f"{consts.source}, line {line}" if line else f"{consts.source}"
        raise ConstantsError(f"{where}: the period PAR(11) = {period!r} of the starting orbit "
                             "(expected PAR(11) > 0)", key="PAR", value=period, expected="> 0")


def _data_error(path, message, line=None):
    where = f"{os.fspath(path)}, line {line}" if line else os.fspath(path)
    return ConstantsError(f"{where}: {message}", key="dat", value=os.fspath(path),
                          source=os.fspath(path), line=line)


def resolve_data_path(dat, consts=None):
    """The data file named by ``dat``: the path as given, else with AUTO's
    suffix ``.dat`` (``dat = 'lor'`` reads lor.dat); a relative one is looked
    up in the working directory, then beside the constants file."""
    name = os.fspath(dat)
    dirs = [""]
    source = getattr(consts, "source", None)
    if source and os.path.exists(str(source)):
        dirs.append(os.path.dirname(os.path.abspath(str(source))))
    for d in dirs:
        for cand in (name, name + ".dat"):
            path = os.path.join(d, cand) if d and not os.path.isabs(cand) else cand
            if os.path.isfile(path):
                return path
    where = f"{source}: " if source else ""
    line = consts.line_of("dat") if hasattr(consts, "line_of") else None
    if source and line:
        where = f"{source}, line {line}: "
    raise ConstantsError(f"{where}dat = {name!r}: no such data file ({name} or {name}.dat)",
                         key="dat", value=name)


def read_orbit_data(path, ndim: int, periodic: bool = True):
    """One period of an orbit (or a BVP's solution) from a data file, AUTO's
    ``dat=`` layout.

    Each non-empty line holds t and u1..u_ndim (whitespace separated; Fortran
    exponents such as ``0.1D+01`` accepted; ``#`` starts a comment).

    Parameters
    ----------
    path : str or os.PathLike
        The data file.
    ndim : int
        The problem's dimension.
    periodic : bool
        Whether the data is one period of an orbit (then checked to close).

    Returns
    -------
    t : ndarray, shape (m,)
        The times, strictly increasing, m >= 2.
    u : ndarray, shape (m, ndim)
        The states.

    Raises
    ------
    ConstantsError
        Naming the file (and the line): unreadable numbers, a row without
        1 + ndim columns, t not increasing, fewer than two rows, or (periodic)
        an orbit that does not close (|u(t_end) - u(t_0)| above
        :data:`PERIODIC_GAP` times the orbit's size).
    """
    try:
        with open(path, encoding="utf-8") as fh:
            lines = fh.read().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise _data_error(path, f"cannot be read as a data file ({exc})") from None
    rows, lineno = [], []
    for k, text in enumerate(lines, 1):
        words = text.split("#", 1)[0].split()
        if not words:
            continue
        if len(words) != ndim + 1:
            raise _data_error(path, f"{len(words)} columns, expected {ndim + 1} (t and u1..u{ndim} of a "
                              f"problem with NDIM = {ndim})", k)
        try:
            vals = [auto_float(w) for w in words]
        except ValueError:
            bad = next(w for w in words if not _is_number(w))
            raise _data_error(path, f"{bad!r} is not a number", k) from None
        if not all(np.isfinite(vals)):
            raise _data_error(path, "a value is not finite (NaN or Inf)", k)
        if rows and not vals[0] > rows[-1][0]:
            raise _data_error(path, f"t = {vals[0]!r} does not increase (the line before has "
                              f"t = {rows[-1][0]!r})", k)
        rows.append(vals)
        lineno.append(k)
    if len(rows) < 2:
        raise _data_error(path, f"{len(rows)} data row(s): one period of an orbit needs at least two "
                          "(columns t, u1..un)")
    data = np.array(rows)
    t, u = data[:, 0], data[:, 1:]
    if not periodic:
        return t, u
    size = float(np.max(u.max(axis=0) - u.min(axis=0)))
    gap = float(np.max(np.abs(u[-1] - u[0])))
    if not size > 0 or gap > PERIODIC_GAP * size:
        raise _data_error(path, f"not one period of an orbit: |u(t_end) - u(t_0)| = {gap:.3g} (line "
                          f"{lineno[-1]} against line {lineno[0]}), the orbit's size {size:.3g} "
                          f"(expected a gap below {PERIODIC_GAP} of the size)")
    return t, u


def _is_number(word):
    try:
        auto_float(word)
        return True
    except ValueError:
        return False


def data_start(t_data, u_data, ntst: int, ncol: int, par, periodic: bool = True) -> "engine.Start":
    """The starting solution from data (t, u): time rescaled to [0, 1] (the
    period t_end - t_0 into PAR(11) when ``periodic``), a mesh of ``ntst``
    intervals equidistributing the arclength of the curve (t, u / size) so
    that fast parts get short intervals, and the node values interpolated
    (cubic, periodic when ``periodic``: the gap of the data closed at its
    mean).

    Parameters
    ----------
    t_data : ndarray, shape (m,)
    u_data : ndarray, shape (m, ndim)
    ntst, ncol : int
        The run's mesh.
    par : ndarray, shape (npar,)
        The starting parameters (PAR(11) is set here when ``periodic``).
    periodic : bool

    Returns
    -------
    engine.Start
        ``t`` (ntst+1,), ``u`` (ntst*ncol+1, ndim), ``par``; no tangent.
    """
    from scipy.interpolate import CubicSpline
    t_data = np.asarray(t_data, float)
    u_data = np.array(u_data, float)
    s = (t_data - t_data[0]) / (t_data[-1] - t_data[0])
    par = np.array(par, float)
    if periodic:
        par[engine.PERIOD_SLOT - 1] = t_data[-1] - t_data[0]
        mean = 0.5 * (u_data[0] + u_data[-1])
        u_data[0] = u_data[-1] = mean
    spline = CubicSpline(s, u_data, axis=0, bc_type="periodic" if periodic and len(s) > 2 else "not-a-knot")
    size = max(float(np.max(u_data.max(axis=0) - u_data.min(axis=0))), 1e-300)
    fine = np.linspace(0.0, 1.0, 20 * max(ntst, len(s)) + 1)
    du = np.diff(spline(fine), axis=0) / size
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(fine), np.linalg.norm(du, axis=1)))])
    mesh = np.interp(np.linspace(0.0, arc[-1], ntst + 1), arc, fine)
    mesh[0], mesh[-1] = 0.0, 1.0
    nodes = engine.node_coordinates(mesh, ncol)
    return engine.Start(t=mesh, ncol=ncol, u=spline(nodes), par=par)


def doubled_start(sol) -> "engine.Start":
    """The orbit at a period doubling run twice (AUTO's start of the
    period-doubled family): the mesh halved onto [0, 1/2] and repeated, the
    period PAR(11) doubled, the node values and the stored tangent repeated.
    The engine's branch switch then finds the other direction, the
    eigenfunction of the multiplier -1 (v on the first half, -v on the
    second), as the null vector of the doubled orbit's bordered Jacobian.

    Parameters
    ----------
    sol : Solution
        A PD of an IPS=2 run: ``mesh`` (ntst+1,), ``u``, ``udot``
        (ntst*ncol+1, ndim), ``par``.

    Returns
    -------
    engine.Start
        On 2*ntst intervals: ``u``, ``udot`` (2*ntst*ncol+1, ndim), ``par``, ``pardot``.
    """
    mesh = np.asarray(sol.mesh, float)
    mesh = np.concatenate([0.5 * mesh[:-1], 0.5 + 0.5 * mesh])
    u = np.asarray(sol.u, float)
    udot = np.zeros_like(u) if sol.udot is None else np.asarray(sol.udot, float)
    # the second copy continues the first from its end (a closed orbit: u(1) = u(0))
    u2 = np.concatenate([u, u[-1] + u[1:] - u[0]])
    udot2 = np.concatenate([udot, udot[-1] + udot[1:] - udot[0]])
    par = np.array(sol.par, float)
    par[engine.PERIOD_SLOT - 1] *= 2.0
    return engine.Start(t=mesh, ncol=sol.ncol, u=u2, par=par, udot=udot2, pardot=sol.pardot)
