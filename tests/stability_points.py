"""Helpers of the stability checks (tests/test_stability_checks.py, the benchmark).

Exact rod states as Solutions on a chosen mesh (so that only the linear
problem is discretised), the direct spectrum with a named end condition, and
the location of Hopf and Hamiltonian-Hopf points by secants on smooth
functions of the spectrum:

* Hopf: max Re lam of the eigenvalues near the axis (the crossing pair's real
  part is smooth where it is the maximum).
* Hamiltonian-Hopf (omega = gamma = 0): two imaginary pairs i mu_a, i mu_b
  collide and leave as a quartet. lam_a^2, lam_b^2 are the roots of a
  quadratic with coefficients analytic in the parameter, so
  D = (lam_a^2 - lam_b^2)^2 is analytic: (mu_a^2 - mu_b^2)^2 > 0 before,
  -4 Im(lam_a^2)^2 < 0 after, a simple zero at the collision.
"""

from __future__ import annotations

import warnings

import numpy as np

import coathanger
from coathanger.engine import node_coordinates
from coathanger.problems import rod as rod_model
from coathanger.results import Solution
from coathanger.rod import exact
from coathanger.rod import linearisation as lin

#: the end condition names of the checks -> (problem, LINBC); "paper": the default (as ENDBC);
#: "centre_M1": (per:bc12) linearised in M1^t = (1 + gamma lam) m1 (rod.linearisation.LINBC_CENTRE_M1)
ENDS = {"paper": ("rod", float(lin.LINBC_AS_ENDBC)), "pin": ("rod", float(lin.LINBC_PIN)),
        "centre": ("rod", float(lin.LINBC_CENTRE)), "slide": ("rod", float(lin.LINBC_SLIDE)),
        "centre_M1": ("rod", float(lin.LINBC_CENTRE_M1)), "int": ("rod_int", float(lin.LINBC_AS_ENDBC))}


def rod_par(**params) -> np.ndarray:
    """The rod's parameter vector (PARNAMES order) from DEFAULTS and ``params``."""
    unknown = set(params) - set(rod_model.PARNAMES)
    if unknown:
        raise KeyError(f"unknown rod parameters {sorted(unknown)}")
    return np.array([float(params.get(k, rod_model.DEFAULTS[k])) for k in rod_model.PARNAMES])


def _solution(t, u, par, ntst, ncol):
    return Solution(label=1, ty=9, pt=1, branch=1, ntst=ntst, ncol=ncol, t=t, u=u, par=par,
                    unames=dict(enumerate(rod_model.UNAMES, 1)),
                    parnames=dict(enumerate(rod_model.PARNAMES, 1)))


def straight_solution(ntst=16, ncol=6, **params) -> Solution:
    """The straight rod (exact, ENDBC = 0) at the nodes of a uniform mesh."""
    par = rod_par(**{"ENDBC": 0.0, **params})
    t = node_coordinates(np.linspace(0, 1, ntst + 1), ncol)
    p = dict(zip(rod_model.PARNAMES, par))
    u = exact.straight_state(t, T=p["T"], chi=p["chi"], omega=p["omega"], P=p["P"], R=p["R"],
                             Gamma=p["Gamma"], B=p["B"])
    return _solution(t, np.asarray(u).T.copy(), par, ntst, ncol)


def helix_solution(n, B, ntst=16, ncol=6, **params) -> Solution:
    """The exact helix of branch n at load B (R = 1, ENDBC = 1: the centring statics)."""
    par = rod_par(**{"ENDBC": 1.0, "B": B, **params})
    p = dict(zip(rod_model.PARNAMES, par))
    h = exact.helix_at_B(n, B, T=p["T"], omega=p["omega"], chi=p["chi"], P=p["P"], R=p["R"],
                         Gamma=p["Gamma"])
    t = node_coordinates(np.linspace(0, 1, ntst + 1), ncol)
    return _solution(t, h.state(t).T.copy(), par, ntst, ncol)


def with_params(sol, **params) -> Solution:
    """The same nodes with some parameters changed (those the statics do not read:
    damping, LINBC; or any, when the state does not depend on them)."""
    par = np.array(sol.par, float).copy()
    for k, v in params.items():
        par[rod_model.PARNAMES.index(k)] = v
    return _solution(sol.t, sol.u, par, sol.ntst, sol.ncol)


def spectrum(sol, end="paper", count=12, shift=0.0, **kw):
    """Direct spectrum of ``sol`` with end condition ``end`` (a key of ENDS)."""
    problem, linbc = ENDS[end]
    s = with_params(sol, LINBC=linbc)
    kw.setdefault("estimate", False)
    return coathanger.spectrum(s, count=count, shift=shift, problem=problem, **kw)


def upper(lam, tol=1e-9):
    """Eigenvalues with Im >= -tol, sorted by |lam|."""
    lam = np.asarray(lam)
    lam = lam[lam.imag >= -tol]
    return lam[np.argsort(np.abs(lam), kind="stable")]


def max_real(sol, end="paper", count=12, shift=0.0):
    return float(np.max(spectrum(sol, end, count, shift).eigenvalues.real))


def secant(f, x0, x1, tol=1e-11, maxit=40):
    """Root of f by the secant method from x0, x1 (bracketing not required)."""
    f0, f1 = f(x0), f(x1)
    for _ in range(maxit):
        if f1 == f0:
            break
        x2 = x1 - f1 * (x1 - x0) / (f1 - f0)
        x0, f0, x1, f1 = x1, f1, x2, f(x2)
        if abs(x1 - x0) < tol * max(1.0, abs(x1)):
            return x1
    raise RuntimeError(f"secant: no convergence (last {x0}, {x1}, f = {f1})")


def hopf_in_omega(B, damping, end, w0, w1, count=12, ntst=16, ncol=6, **params):
    """omega where max Re lam crosses 0 on the exact b1 helix at load B (R = 1)."""
    def f(w):
        return max_real(helix_solution(1, B, ntst, ncol, omega=w, damping=damping, **params), end, count)
    w = secant(f, w0, w1, tol=1e-10)
    lam = spectrum(helix_solution(1, B, ntst, ncol, omega=w, damping=damping, **params), end, count).eigenvalues
    return w, lam[np.argmax(lam.real)]


# ------------------------------------------------------------ b1 for R /= 1
def b1_branch(R, B_stop, dsmax=None, **params):
    """b1 of the rod (centring statics, omega = 0) from BP1 to B_stop: the driver's branch."""
    from coathanger.rod import driver
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bp1 = driver.straight_branch({"R": R, **params}, nbp=1).branch_points[0]
        consts = {"NPR": 1, **({"DSMAX": dsmax} if dsmax else {})}   # every point labelled
        d = driver.helical_branch(bp1, 1, B_stop=B_stop, constants=consts)
    return bp1, d[0].solutions


def solution_at_B(sol, B, **constants):
    """Continue the statics from ``sol`` to load B exactly (UZSTOP): the solution there."""
    from coathanger.runner import run
    ds = 0.02 * (1 if B > sol.par[0] else -1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = run(sol, ICP=["B"], ISP=0, ILP=0, DS=ds, DSMAX=0.2, NMX=400, UZSTOP={"B": [B]},
                **{"IAD": 0, "EPSL": 1e-11, "EPSU": 1e-11, **constants})
    last = d[0].solutions[-1]
    if abs(last.par[0] - B) > 1e-9:
        raise RuntimeError(f"solution_at_B: stopped at B = {last.par[0]} ({d.message})")
    return last


def collision_function(lam, centre):
    """D = (lam_a^2 - lam_b^2)^2 of the two eigenvalues (Im >= 0) nearest ``centre``."""
    lam = upper(lam)
    a, b = lam[np.argsort(np.abs(lam - centre))[:2]]
    return float(((a * a - b * b) ** 2).real)


def off_axis(lam, tol=1e-7):
    """The eigenvalues (Im >= 0) with |Re lam| > tol."""
    lam = upper(lam)
    return lam[np.abs(lam.real) > tol]
