"""Folds of BVPs continued in two parameters (ISW = 2 at an LP, coathanger.folds).

The test problem is Bratu's equation with the boundary value mu and the
measure nu = int u ds as a second free parameter (NFPAR = 2), and nu entering
the equation with the factor c:

    u'' + lam exp(u + c nu) = 0,   u(0) = u(1) = mu,   int u ds = nu.

With w = u - mu, Lam = lam exp(mu + c nu), it is Bratu's problem
w'' + Lam exp(w) = 0, w(0) = w(1) = 0, whose solutions are known in closed
form: w(s) = -2 ln(cosh(theta (s - 1/2) / 2) / cosh(theta / 4)),
Lam(theta) = theta^2 / (2 cosh^2(theta / 4)); nu = mu + W(theta), W = int w ds.

* c = 0: the fold in lam is Bratu's, theta tanh(theta/4) = 4; the locus is
  lam = Lam* exp(-mu), nu = mu + W*.
* c = 1: lam = Lam(theta) exp(-2 mu - W(theta)); at fixed mu its fold in lam
  is where d/dtheta [ln Lam - W] = 0 (theta independent of mu); the locus is
  lam = Lam(theta+) exp(-W(theta+)) exp(-2 mu), nu = mu + W(theta+). Here the
  free parameter nu enters f, so the tangent's d_nu enters the linearised ODE.

W is computed by quadrature (scipy) of the closed form, independently of the
engine.
"""

import math
import warnings

import numpy as np
import pytest
import sympy
from scipy.integrate import quad
from scipy.optimize import brentq

import coathanger as ch
from coathanger.folds import direction_parname, fold_bvp_model, tangent_names
from coathanger.runner import RunError
from coathanger.symbolic import Model

TIGHT = {"EPSL": 1e-11, "EPSU": 1e-11, "EPSS": 1e-9}


def bratu_mu(c):
    return Model(f"bratu_mu{c}", unames=["u", "v"], parnames=["lam", "mu", "nu", "c"],
                 f=lambda u, p: [u.v, -p.lam * sympy.exp(u.u + p.c * p.nu)],
                 bc=lambda u0, u1, p: [u0.u - p.mu, u1.u - p.mu],
                 ic=lambda u, p: [u.u - p.nu], start=[0, 0], defaults={"c": c},
                 doc="Bratu with boundary value mu and measure nu (test of ISW = 2)")


def Lam(theta):
    return theta ** 2 / (2 * math.cosh(theta / 4) ** 2)


def W(theta):
    w = lambda s: -2 * math.log(math.cosh(theta * (s - 0.5) / 2) / math.cosh(theta / 4))  # noqa: E731
    return quad(w, 0, 1, epsabs=1e-14, epsrel=1e-14)[0]


def theta_fold(c):
    """theta of the fold in lam at fixed mu (see the module)."""
    if c == 0:
        return brentq(lambda t: t * math.tanh(t / 4) - 4, 1.0, 10.0, xtol=1e-15)
    h = 1e-4
    g = lambda t: (math.log(Lam(t + h)) - W(t + h) - math.log(Lam(t - h)) + W(t - h)) / (2 * h)  # noqa: E731
    return brentq(g, 1.0, 4.0, xtol=1e-13)


def exact_locus(c, mu):
    """(lam, nu) of the fold at boundary value mu."""
    th = theta_fold(c)
    if c == 0:
        return Lam(th) * math.exp(-mu), mu + W(th)
    return Lam(th) * math.exp(-W(th) - 2 * mu), mu + W(th)


def first_fold(c, **kw):
    d = ch.run(bratu_mu(c), ICP=["lam", "nu"], NTST=20, NCOL=5, DS=0.1, DSMAX=0.2, NMX=200,
               ILP=1, ISP=0, STOP=["LP1"], **{**TIGHT, **kw})
    return d("LP1")


@pytest.fixture(scope="module", params=[0, 1])
def locus(request):
    c = request.param
    lp = first_fold(c)
    d = ch.run(lp, ISW=2, ICP=["lam", "mu"], NMX=300, STOP=[], DS=0.05, DSMAX=0.2, UZSTOP={"mu": [-1.0, 1.0]})
    dm = ch.run(lp, ISW=2, ICP=["lam", "mu"], NMX=300, STOP=[], DS=-0.05, DSMAX=0.2,
                UZSTOP={"mu": [-1.0, 1.0]})
    return c, lp, d, dm


def test_the_lp_is_bratus_fold(locus):
    c, lp, _, _ = locus
    lam, nu = exact_locus(c, 0.0)
    assert lp.parameter("lam") == pytest.approx(lam, abs=1e-9)
    assert lp.parameter("nu") == pytest.approx(nu, abs=1e-9)


def test_fold_locus_matches_the_closed_form(locus):
    """Every point of both halves of the locus on the exact fold curve, to
    1e-9 (NTST 20, NCOL 5); both halves reach mu = -1 and +1."""
    c, _, d, dm = locus
    ends = []
    for diagram in (d, dm):
        sols = diagram[0].solutions
        assert diagram.status == 0 and sols[-1].ty_name == "UZ"
        ends.append(sols[-1].parameter("mu"))
        for s in sols:
            mu = s.parameter("mu")
            lam, nu = exact_locus(c, mu)
            assert s.parameter("lam") == pytest.approx(lam, rel=1e-9)
            assert s.parameter("nu") == pytest.approx(nu, abs=1e-9)
    assert sorted(ends) == pytest.approx([-1.0, 1.0], abs=1e-12)
    # and the points in between, on the b-file rows
    for diagram in (d, dm):
        P = diagram[0].par
        for lam, mu, nu in P[:, :3]:
            want = exact_locus(c, mu)
            assert (lam, nu) == pytest.approx(want, rel=1e-9, abs=1e-9)


def test_the_null_vector_is_a_unit_tangent_of_the_fold(locus):
    """Along the locus, v solves the linearised BVP (the extended system's
    conditions hold) and d_nu is the tangent's nu-component: at mu = 0 it
    equals the LP's stored tangent, normalised (c = 0: the fold's shape does
    not depend on mu, so v and d_nu stay the same)."""
    c, lp, d, _ = locus
    s = d[0].solutions[-1]
    v = s.u[:, 2:]
    assert np.max(np.abs(v[0, 0])) < 1e-10 and np.max(np.abs(v[-1, 0])) < 1e-10   # v_u(0) = v_u(1) = 0
    dnu = s.parameter(direction_parname("nu"))
    from coathanger.results import auto_l2norm
    assert auto_l2norm(s.t, v, s.ncol) ** 2 + dnu ** 2 == pytest.approx(1.0, abs=1e-10)
    if c == 0:
        first = d[0].solutions[0]
        assert dnu == pytest.approx(first.parameter(direction_parname("nu")), abs=1e-9)


def test_fold_model_generated_from_the_model():
    m = fold_bvp_model(bratu_mu(0), [3])
    assert list(m.unames) == ["u", "v"] + tangent_names(bratu_mu(0))
    assert (m.ndim, m.nbc, m.nint, m.npar) == (4, 4, 3, 5)
    assert m.parnames[5] == "d_nu"
    assert m.nbc + m.nint - m.ndim + 1 == 4          # lam, mu, nu, d_nu


def test_isw2_refuses_a_point_that_is_not_an_lp():
    d = ch.run(bratu_mu(0), ICP=["lam", "nu"], NTST=10, NCOL=4, DS=0.1, DSMAX=0.2, NMX=5)
    with pytest.raises(RunError, match="restart from an LP"):
        ch.run(d[0].solutions[-1], ISW=2, ICP=["lam", "mu"])
    with pytest.raises(RunError, match="a fresh start"):
        ch.run(bratu_mu(0), ISW=2, ICP=["lam", "mu"])


def test_isw2_needs_a_second_parameter():
    lp = first_fold(0)
    # the LP run's own free parameters only: no new one
    with pytest.raises(RunError, match="needs 3"):
        ch.run(lp, ISW=2, ICP=["lam", "nu"], STOP=[])


def test_bratu_demo_fold_in_a_scaled_length():
    """AUTO's demo exp (one free parameter) with its fold continued in the
    interval length L (u'' + lam L^2 e^u = 0 on [0, 1]): lam L^2 = lam*."""
    from coathanger.problems.exp import FOLD_LAMBDA
    m = Model("exp_len", unames=["u", "v"], parnames=["lam", "L"],
              f=lambda u, p: [u.v, -p.lam * p.L ** 2 * sympy.exp(u.u)],
              bc=lambda u0, u1, p: [u0.u, u1.u], start=[0, 0], defaults={"L": 1.0})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lp = ch.run(m, ICP=["lam"], NTST=20, NCOL=5, DS=0.1, DSMAX=0.2, NMX=200, ISP=0,
                    STOP=["LP1"], **TIGHT)("LP1")
        d = ch.run(lp, ISW=2, ICP=["lam", "L"], NMX=300, STOP=[], DS=0.05, DSMAX=0.2,
                   UZSTOP={"L": [0.8]})   # lam grows: L falls
    assert d[0].solutions[-1].parameter("L") == pytest.approx(0.8, abs=1e-12)
    for lam, L in d[0].par[:, :2]:
        assert lam * L ** 2 == pytest.approx(FOLD_LAMBDA, rel=1e-9)
