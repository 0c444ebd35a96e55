"""The rod's eigenvalues by the paper's 3-step homotopy (Section 5.3).

The extended systems are the built-in problems ``rod_eig30`` (18 + 12: the
imaginary part of the eigenfunction, lam = i lam_i) and ``rod_eig42``
(18 + 12 + 12), generated from :func:`coathanger.rod.linearisation.linearisation`
by :mod:`coathanger.symbolic.eigensystem` (:mod:`coathanger.problems.rod_eigen`:
the measures' weight).

* :func:`unperturbed_branch_points`: step 1 at T = gamma = omega = B = 0.
* :func:`eigenpairs`: steps 1-3 at any solution of ``rod`` whose spectrum is
  imaginary and whose lam-odd terms vanish (omega = damping = 0).
* :func:`trace_straight`: one eigenvalue followed in B along the straight rod.
"""

from __future__ import annotations

import math

from ..problems import rod_eigen
from ..stability.homotopy import EigenHomotopy, eigenvalue, zero_crossing

__all__ = ["rod_homotopy", "straight_solution",
           "unperturbed_branch_points", "eigenpairs", "trace_straight", "eigenvalue",
           "zero_crossing"]

#: discretisation of the homotopy runs on the rod (the unperturbed spectrum to
#: 1e-10: tests/test_eigen_homotopy.py)
ROD_CONSTANTS = {"NTST": 24, "NCOL": 6}


def _lin():
    return rod_eigen.linearisation()


def imaginary_model():
    """The 30-dimensional system (built-in ``rod_eig30``)."""
    return rod_eigen.model30()


def complex_model():
    """The 42-dimensional system (built-in ``rod_eig42``)."""
    return rod_eigen.model42()


def rod_homotopy(constants=None) -> EigenHomotopy:
    """EigenHomotopy on the built-in rod_eig30 / rod_eig42."""
    return EigenHomotopy(_lin(), imaginary="rod_eig30", complex_="rod_eig42",
                         constants={**ROD_CONSTANTS, **(constants or {})})


def straight_solution(h, **params):
    """The straight rod (exact) at the given parameters, as a base Solution."""
    par = {"ENDBC": 0.0, **params}
    return h.base_start(par=par)


def unperturbed_branch_points(lam_i_max=150.0, *, constants=None, P=1e-3, R=1.0,
                              Gamma=1.0 / 1.3):
    """Step 1 at T = gamma = omega = B = 0: (homotopy, diagram, BP solutions)."""
    h = rod_homotopy(constants)
    base = straight_solution(h, P=P, R=R, Gamma=Gamma)
    d, bps = h.branch_points(base, lam_i_max)
    return h, d, bps


def eigenpairs(h, base_sol, lam_i_max, count=None, nu=1.0):
    """Steps 1-3 at a base solution: [(BP, step-2, step-3 solution)]."""
    return h.eigenpairs(base_sol, lam_i_max, count=count, nu=nu)


def trace_straight(h, sol_c, B_stop, *, ds=None, dsmax=None, **kw):
    """Follow the eigenvalue of a complex-system solution in B along the straight rod."""
    B0 = float(sol_c.parameter("B"))
    span = B_stop - B0
    ds = ds or span / 50.0
    return h.trace(sol_c, "B", B_stop, ds=ds, dsmax=dsmax or abs(span) / 10.0, **kw)


def first_critical_B(n=1, R=1.0):
    """B = (n pi)^3 sqrt(R), where the n-th pair of the straight rod reaches 0 (Section 5.1)."""
    return (n * math.pi) ** 3 * math.sqrt(R)
