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

import numpy as np

from . import engine
from .constants import ConstantsError

__all__ = ["hopf_start", "check_period"]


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
