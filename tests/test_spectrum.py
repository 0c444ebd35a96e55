"""The direct spectrum (coathanger.spectrum, fortran/engine/spectrum.f90).

Toy linearisations with exact spectra (closed forms written here, not taken
from the code under test), compiled at run time about a base problem whose
only state is the arc length (so coefficients may depend on s); the built-in
gyroscopic string (problems/gyrostring.py); then the unperturbed rod against
Section 5.2's formulas.
"""

import os
import shutil
import time

import numpy as np
import pytest
import sympy
from scipy.optimize import brentq

import coathanger
from coathanger.compile import compile_linearisation
from coathanger.engine import node_coordinates
from coathanger.problems import get_model, gyrostring
from coathanger.results import Solution
from coathanger.spectral import SingularShiftError, SpectrumError
from coathanger.symbolic import Linearisation, Model

pytestmark = pytest.mark.skipif(shutil.which(os.environ.get("FC", "gfortran")) is None,
                                reason="gfortran not installed")

PI = np.pi


# ------------------------------------------------------------------ toys
def arc_model():
    """u = s (x' = 1, x(0) = 0), parameters a, b for the toys' coefficients."""
    return Model("arc", unames=["x"], parnames=["a", "b"], f=lambda u, p: [1],
                 bc=lambda u0, u1, p: [u0.x], start=lambda s, p: [s], defaults={"a": 0.0, "b": 0.0})


ARC = arc_model()


def solution(ntst, ncol, par=(0.0, 0.0), mesh=None):
    t = node_coordinates(np.linspace(0, 1, ntst + 1) if mesh is None else mesh, ncol)
    return Solution(label=1, ty=9, pt=1, branch=1, ntst=ntst, ncol=ncol, t=t, u=t[:, None],
                    par=np.asarray(par, float))


def _m(rows):
    return sympy.Matrix(rows)


def string_lin(m=ARC):
    """v'' = lam^2 v, v(0) = v(1) = 0, as (v, e^s v'): coefficients in s (= x)."""
    x = m.u.x
    L0 = _m([[0, sympy.exp(-x)], [0, 1]])
    L2 = _m([[0, 0], [sympy.exp(x), 0]])
    return Linearisation(m, ["v", "w"], E=[sympy.eye(2)], L=[L0, 0 * L0, L2],
                         Ba=[_m([[1, 0], [0, 0]])], Bb=[_m([[0, 0], [1, 0]])], name="string")


def beam_lin(m=ARC):
    """v'''' = -lam^2 v, pinned: v = v'' = 0 at both ends."""
    L0 = _m([[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0]])
    L2 = _m([[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [-1, 0, 0, 0]])
    Ba = _m([[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 0], [0, 0, 0, 0]])
    Bb = _m([[0, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0]])
    return Linearisation(m, ["v", "v1", "v2", "v3"], E=[sympy.eye(4)], L=[L0, None, L2], Ba=[Ba], Bb=[Bb],
                         name="beam")


def damped_lin(m=ARC):
    """v'' = lam^2 v + 2 a lam v (a = PAR(1)), Dirichlet."""
    L0 = _m([[0, 1], [0, 0]])
    L1 = _m([[0, 0], [2 * m.p.a, 0]])
    L2 = _m([[0, 0], [1, 0]])
    return Linearisation(m, ["v", "dv"], E=[sympy.eye(2)], L=[L0, L1, L2],
                         Ba=[_m([[1, 0], [0, 0]])], Bb=[_m([[0, 0], [1, 0]])], name="damped")


def voigt_lin(m=ARC):
    """(1 + b lam) v'' = lam^2 v (b = PAR(2)), Dirichlet: lam in E."""
    E1 = _m([[0, 0], [0, m.p.b]])
    return Linearisation(m, ["v", "dv"], E=[sympy.eye(2), E1], L=[_m([[0, 1], [0, 0]]), None, _m([[0, 0], [1, 0]])],
                         Ba=[_m([[1, 0], [0, 0]])], Bb=[_m([[0, 0], [1, 0]])], name="voigt")


def integral_lin(m=ARC):
    """v'' = lam^2 v + c, c' = 0, v(0) = v(1) = 0, int v ds = 0."""
    L0 = _m([[0, 1, 0], [0, 0, 1], [0, 0, 0]])
    L2 = _m([[0, 0, 0], [1, 0, 0], [0, 0, 0]])
    Ba = _m([[1, 0, 0], [0, 0, 0]])
    Bb = _m([[0, 0, 0], [1, 0, 0]])
    return Linearisation(m, ["v", "dv", "c"], E=[sympy.eye(3)], L=[L0, None, L2], Ba=[Ba], Bb=[Bb],
                         Q=[_m([[1, 0, 0]])], name="withint")


def antiperiodic_lin(m=ARC):
    """v'' = lam^2 v, v(0) = -v(1), v'(0) = -v'(1): rows coupling both ends."""
    return Linearisation(m, ["v", "dv"], E=[sympy.eye(2)], L=[_m([[0, 1], [0, 0]]), None, _m([[0, 0], [1, 0]])],
                         Ba=[sympy.eye(2)], Bb=[sympy.eye(2)], name="antiper")


def neumann_lin(m=ARC):
    """v'' = lam^2 v, v'(0) = v'(1) = 0: lam = 0 is an eigenvalue (constants)."""
    return Linearisation(m, ["v", "dv"], E=[sympy.eye(2)], L=[_m([[0, 1], [0, 0]]), None, _m([[0, 0], [1, 0]])],
                         Ba=[_m([[0, 1], [0, 0]])], Bb=[_m([[0, 0], [0, 1]])], name="neumann")


@pytest.fixture(scope="module")
def lins(tmp_path_factory):
    wd = tmp_path_factory.mktemp("linear")
    return {f.__name__[:-4]: compile_linearisation(f(), workdir=wd)
            for f in (string_lin, beam_lin, damped_lin, voigt_lin, integral_lin, antiperiodic_lin, neumann_lin)}


def nearest_error(computed, exact):
    exact = np.asarray(exact)
    return np.array([np.min(np.abs(exact - z)) for z in computed])


def tan_roots(count):
    """Positive roots of tan x = x (x sin x ... : sin x - x cos x = 0), in (k pi, k pi + pi/2)."""
    f = lambda x: np.sin(x) - x * np.cos(x)  # noqa: E731
    return np.array([brentq(f, k * PI + 1e-9, k * PI + PI / 2 - 1e-9, xtol=1e-15, rtol=1e-15)
                     for k in range(1, count + 1)])


# --------------------------------------------------------- closed forms
def test_string_with_s_dependent_coefficients(lins):
    sp = coathanger.spectrum(solution(16, 6), count=10, linearisation=lins["string"])
    exact = [s * 1j * n * PI for n in range(1, 12) for s in (1, -1)]
    assert len(sp) == 10
    assert nearest_error(sp.eigenvalues, exact).max() < 1e-10
    # the five nearest pairs, no more, no less
    np.testing.assert_allclose(np.sort(np.abs(sp.eigenvalues)), np.repeat(PI * np.arange(1, 6), 2), rtol=1e-11)
    assert sp.estimate.max() < 1e-9 and sp.backward.max() < 1e-13


def test_beam(lins):
    sp = coathanger.spectrum(solution(16, 6), count=8, linearisation=lins["beam"])
    exact = [s * 1j * (n * PI) ** 2 for n in range(1, 8) for s in (1, -1)]
    err = nearest_error(sp.eigenvalues, exact)
    assert err.max() < 1e-10 * np.abs(sp.eigenvalues).max(), err
    # completeness: the four nearest pairs, no spurious ones (the error bound is the one above)
    np.testing.assert_allclose(np.sort(np.abs(sp.eigenvalues)), np.repeat((PI * np.arange(1, 5)) ** 2, 2),
                               rtol=1e-10)


@pytest.mark.parametrize("a", [0.3, 4.0])
def test_damped_string(lins, a):
    # lam^2 + 2 a lam + (n pi)^2 = 0: underdamped pairs, overdamped real roots for n pi < a
    sp = coathanger.spectrum(solution(16, 6, par=(a, 0.0)), count=8, linearisation=lins["damped"])
    exact = [-a + s * np.sqrt(complex(a * a - (n * PI) ** 2)) for n in range(1, 12) for s in (1, -1)]
    assert nearest_error(sp.eigenvalues, exact).max() < 1e-10
    assert np.all(sp.eigenvalues.real < 0)


def test_lambda_in_E(lins):
    # (1 + b lam) v'' = lam^2 v: lam^2 + b k^2 lam + k^2 = 0, k = n pi
    b = 0.02
    sp = coathanger.spectrum(solution(16, 6, par=(0.0, b)), count=10, linearisation=lins["voigt"])
    exact = []
    for n in range(1, 15):
        k2 = (n * PI) ** 2
        exact += list(np.roots([1.0, b * k2, k2]))
    assert nearest_error(sp.eigenvalues, exact).max() < 1e-10
    assert np.all(np.abs(sp.eigenvalues.imag) > 0)  # the five underdamped pairs nearest 0


def test_integral_condition(lins):
    # v'' = lam^2 v + c, v(0) = v(1) = 0, int v = 0: lam = +-i mu with
    # mu = 2 m pi (odd modes about s = 1/2) or tan(mu/2) = mu/2.
    sp = coathanger.spectrum(solution(16, 6), count=10, linearisation=lins["integral"])
    mus = np.sort(np.concatenate([2 * PI * np.arange(1, 8), 2 * tan_roots(6)]))
    exact = np.concatenate([1j * mus, -1j * mus])
    assert nearest_error(sp.eigenvalues, exact).max() < 1e-10
    np.testing.assert_allclose(np.sort(np.abs(sp.eigenvalues)), np.repeat(mus[:5], 2), rtol=1e-11)


def test_boundary_rows_coupling_both_ends(lins):
    # anti-periodic string: lam = +-i (2n+1) pi, each double (cos and sin)
    sp = coathanger.spectrum(solution(16, 6), count=8, linearisation=lins["antiperiodic"], method="dense",
                             estimate=False)
    exact = [s * 1j * (2 * n + 1) * PI for n in range(6) for s in (1, -1)]
    assert nearest_error(sp.eigenvalues, exact).max() < 1e-10
    np.testing.assert_allclose(np.sort(np.abs(sp.eigenvalues)), np.repeat([PI, 3 * PI], 4), rtol=1e-11)
    sa = coathanger.spectrum(solution(16, 6), count=4, linearisation=lins["antiperiodic"])
    assert nearest_error(sa.eigenvalues, exact).max() < 1e-10


def test_gyroscopic_builtin_and_symmetry():
    Omega, mu = 1.0, 15.0   # the first pair is unstable: Re lam = +-sqrt(mu - Omega^2 - pi^2)
    sp = coathanger.spectrum(solution(16, 6, par=(Omega, mu)), count=8, problem="gyrostring")
    exact = gyrostring.exact_eigenvalues(Omega, mu, 10)
    assert nearest_error(sp.eigenvalues, exact).max() < 1e-10
    assert np.max(sp.eigenvalues.real) == pytest.approx(np.sqrt(mu - Omega ** 2 - PI ** 2), abs=1e-10)
    # undamped gyroscopic: lam -> -conj(lam) maps the computed set to itself
    mirrored = -np.conj(sp.eigenvalues)
    assert nearest_error(mirrored, sp.eigenvalues).max() < 1e-10


def test_builtin_and_runtime_compiled_agree(tmp_path):
    m = get_model("gyrostring")
    rt = compile_linearisation(gyrostring.linearisation(m), workdir=tmp_path)
    sol = solution(8, 5, par=(2.5, 3.0))
    a = coathanger.spectrum(sol, count=6, problem="gyrostring", estimate=False)
    b = coathanger.spectrum(sol, count=6, linearisation=rt, estimate=False)
    np.testing.assert_allclose(a.eigenvalues, b.eigenvalues, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["gyrostring", "rod_int", "rod"])
def test_generated_coefficients_match_sympy(name):
    """The compiled (built-in) routines against sympy's own evaluation of the Linearisation."""
    from coathanger.compile import builtin_linearisation
    from coathanger.problems import get_linearisation
    lin, comp = get_linearisation(name), builtin_linearisation(name)
    m = lin.model
    assert (comp.nlin, comp.nbc, comp.nq, comp.vnames) == (lin.nlin, lin.nbc, lin.nq, lin.vnames)
    rng = np.random.default_rng(7)
    u, u0, u1 = (rng.uniform(-1, 1, m.ndim) for _ in range(3))
    par = rng.uniform(0.5, 1.5, m.npar)
    got = comp.eval_coefficients(u, u0, u1, par)
    pv = dict(zip([s for _, s in m.par_symbols], [par[k - 1] for k, _ in m.par_symbols]))
    subs = {"E": dict(zip(m.u, u)), "L": dict(zip(m.u, u)), "Q": dict(zip(m.u, u)),
            "Ba": dict(zip(m.u0, u0)), "Bb": dict(zip(m.u1, u1))}
    for key, vals in subs.items():
        vals = {**vals, **pv}
        want = np.array([np.array(M.xreplace(vals).evalf(), dtype=float) for M in getattr(lin, key)])
        np.testing.assert_allclose(got[key], want.reshape(got[key].shape), rtol=1e-12, atol=1e-12,
                                   err_msg=f"{name}: {key}")


# ----------------------------------------------------------- convergence
def _error_at(lin, ntst, ncol, n=4):
    sp = coathanger.spectrum(solution(ntst, ncol), count=2 * n, linearisation=lin, estimate=False)
    lam = sp.eigenvalues[np.argmax(np.abs(sp.eigenvalues.imag))]
    return abs(abs(lam.imag) - n * PI)


@pytest.mark.parametrize("ncol", [2, 3])
def test_order_in_ntst(lins, ncol):
    # Gauss collocation: eigenvalue errors O(h^(2 ncol))
    errs = [_error_at(lins["string"], ntst, ncol) for ntst in (4, 8, 16)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 2 * ncol) < 0.5), (errs, orders)


def test_order_in_ncol(lins):
    # at fixed NTST the error falls faster than geometrically in NCOL
    errs = np.array([_error_at(lins["string"], 4, ncol) for ncol in (2, 3, 4, 5)])
    ratios = errs[:-1] / errs[1:]
    assert np.all(ratios > 10) and np.all(np.diff(ratios) > 0), errs


def test_estimate_tracks_the_error(lins):
    sp = coathanger.spectrum(solution(4, 3), count=8, linearisation=lins["string"])
    err = nearest_error(sp.eigenvalues, [s * 1j * n * PI for n in range(1, 10) for s in (1, -1)])
    # the halved mesh is 2^(2 ncol) = 64 times more accurate: estimate ~ error
    np.testing.assert_allclose(sp.estimate, err, rtol=0.1)


def test_dense_and_arnoldi_agree(lins):
    for lin, par in ((lins["integral"], (0, 0)), (lins["damped"], (0.7, 0)), (lins["voigt"], (0, 0.05))):
        sol = solution(6, 4, par=par)
        a = coathanger.spectrum(sol, count=8, linearisation=lin, estimate=False)
        d = coathanger.spectrum(sol, count=8, linearisation=lin, method="dense", estimate=False)
        assert nearest_error(a.eigenvalues, d.eigenvalues).max() < 1e-10
        assert nearest_error(d.eigenvalues, a.eigenvalues).max() < 1e-10


def test_shift_and_eigenfunctions(lins):
    sp = coathanger.spectrum(solution(16, 6), count=2, shift=3j * PI + 0.1, eigenfunctions=True,
                             linearisation=lins["string"], estimate=False)
    assert sp.eigenvalues[0] == pytest.approx(3j * PI, abs=1e-10)
    assert sp.eigenfunctions.shape == (2, 16 * 6 + 1, 2)
    v = sp.eigenfunctions[0][:, 0]
    exact = np.sin(3 * PI * sp.t)
    v = v / v[np.argmax(np.abs(v))] * np.max(np.abs(exact)) * np.sign(exact[np.argmax(np.abs(v))])
    np.testing.assert_allclose(v, exact, atol=1e-9)


# ------------------------------------------------------------ bad input
def test_bad_input(lins):
    sol = solution(8, 4)
    with pytest.raises(ValueError, match="count must be a positive integer"):
        coathanger.spectrum(sol, count=0, linearisation=lins["string"])
    with pytest.raises(ValueError, match="count must be a positive integer"):
        coathanger.spectrum(sol, count=-3, linearisation=lins["string"])
    with pytest.raises(ValueError, match="unknown method"):
        coathanger.spectrum(sol, method="qr", linearisation=lins["string"])
    with pytest.raises(SpectrumError, match="exceeds the order"):
        coathanger.spectrum(sol, count=10 ** 6, linearisation=lins["string"])
    with pytest.raises(SingularShiftError, match="singular at the shift"):
        coathanger.spectrum(sol, shift=0.0, linearisation=lins["neumann"])
    # away from it the Neumann string is fine, and lam = 0 is found: a
    # defective eigenvalue (lam^2 = 0, a Jordan block of the companion
    # form), so only to about sqrt(rounding)
    sp = coathanger.spectrum(sol, count=3, shift=0.3, linearisation=lins["neumann"])
    assert abs(sp.eigenvalues[0]) < 1e-7
    assert abs(abs(sp.eigenvalues[2]) - PI) < 1e-9
    with pytest.raises(SpectrumError, match="no linearisation declared"):
        coathanger.spectrum(solution(8, 4), problem="exp")
    with pytest.raises(SpectrumError, match="carries no problem"):
        coathanger.spectrum(sol)
    rod_sol = solution(8, 4)
    with pytest.raises(SpectrumError, match="components"):
        coathanger.spectrum(rod_sol, problem="rod")


def test_no_linearisation_for_an_engine_solution():
    d = coathanger.run("exp", NMX=3, NTST=4, NCOL=3, ICP=[1], DS=0.01)
    sol = d()[0]
    assert sol.problem.name == "exp"
    with pytest.raises(SpectrumError, match="no linearisation declared"):
        coathanger.spectrum(sol)


# -------------------------------------------------------- unperturbed rod
def rod_section52(P, R, Gamma, nmax):
    """Section 5.2, lam = i mu: x-bending, torsion and y-bending (roots of
    beta cos(alpha) sinh(beta) + alpha sin(alpha) cosh(beta) = 0)."""
    n = np.arange(1, nmax + 1)
    xb = (n * PI) ** 2 / np.sqrt((n * PI) ** 2 * P + 1 / R)
    tor = n * PI * np.sqrt(Gamma / (2 * P))

    def g(mu):
        root = np.sqrt(mu ** 4 * P ** 2 + 4 * mu ** 2)
        al = np.sqrt(0.5 * mu ** 2 * P + 0.5 * root)
        be = np.sqrt(0.5 * root - 0.5 * mu ** 2 * P)
        # divided by cosh(beta) (> 0) to stay finite
        return be * np.cos(al) * np.tanh(be) + al * np.sin(al)

    grid = np.linspace(0.5, 400.0, 80001)
    vals = g(grid)
    yb = [brentq(g, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-15)
          for i in np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0]]
    return {"x": xb, "torsion": tor, "y": np.array(yb)[:nmax]}


def rod_solution(name, ntst=16, ncol=6):
    m = get_model(name)
    t = node_coordinates(np.linspace(0, 1, ntst + 1), ncol)
    u, par = m.starting_solution(t)   # the straight rod, T = omega = B = damping = 0
    return Solution(label=1, ty=9, pt=1, branch=1, ntst=ntst, ncol=ncol, t=t, u=u, par=par), par


def test_unperturbed_rod_section_52():
    sol, par = rod_solution("rod")
    m = get_model("rod")
    P, R, Gamma = (par[m.par_index(k) - 1] for k in ("P", "R", "Gamma"))
    ex = rod_section52(P, R, Gamma, 6)
    mus = np.sort(np.concatenate([ex["x"], ex["torsion"], ex["y"]]))
    t0 = time.process_time()
    sp = coathanger.spectrum(sol, count=14, problem="rod")
    seconds = time.process_time() - t0
    # every computed eigenvalue is imaginary and one of Section 5.2's
    assert np.abs(sp.eigenvalues.real).max() < 1e-9
    err = nearest_error(sp.eigenvalues, np.concatenate([1j * mus, -1j * mus]))
    assert np.all(err < 1e-10), err
    # and the seven nearest pairs are all there (no spurious or missing ones)
    np.testing.assert_allclose(np.sort(np.abs(sp.eigenvalues)), np.repeat(mus[:7], 2), rtol=1e-10)
    # the NTST=32 estimate bounds the error within a factor of 10
    assert np.all(err < 10 * sp.estimate + 1e-12)
    print(f"rod spectrum NTST=16 NCOL=6, 14 eigenvalues: {seconds:.3f} s cpu (with the NTST=32 estimate)")
