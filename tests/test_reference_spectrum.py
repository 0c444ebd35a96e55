"""Tests of the independent reference spectra in tests/reference/ (closed forms, symmetries, refinement).

Each check of the reference itself runs in the default suite once; its
repetitions over more parameter values are marked slow (dense eigenproblems
of the Chebyshev discretisation take tens of seconds each).
"""

import numpy as np
import pytest
import scipy.linalg as sla

from reference import chebyshev as cheb
from reference import collocation as col
from reference import rod_spectrum as rs

PI3 = np.pi ** 3


# --- 1. unperturbed closed forms ------------------------------------------------

@pytest.mark.parametrize("R", [1.0, pytest.param(0.55, marks=pytest.mark.slow)])
def test_unperturbed_closed_forms_match_collocation(R):
    """Section 5.2's three families, merged, against the collocated B = 0 spectrum at two n."""
    exact, fam = rs.unperturbed_eigenvalues(R=R, count=12)
    assert set(fam) == {"x", "y", "torsion"}
    for n in (40, 56):
        num = rs.straight_rod_eigenvalues(0.0, R=R, count=12, n=n)
        assert np.max(np.abs(num - exact) / np.abs(exact)) < 1e-11


def test_y_roots_solve_the_transcendental_equation():
    """beta cos(alpha) sinh(beta) + alpha sin(alpha) cosh(beta) = 0 to rounding, roots increasing."""
    P = 0.001
    mu = rs.y_bending_mu(15, P)
    assert np.all(np.diff(mu) > 0)
    alpha = np.sqrt((mu ** 2 * P + np.sqrt(mu ** 4 * P ** 2 + 4 * mu ** 2)) / 2)
    beta = np.sqrt((np.sqrt(mu ** 4 * P ** 2 + 4 * mu ** 2) - mu ** 2 * P) / 2)
    residual = beta * np.cos(alpha) * np.tanh(beta) + alpha * np.sin(alpha)
    scale = beta + alpha
    assert np.max(np.abs(residual) / scale) < 1e-13
    # a 1e-11 relative step in mu changes the sign: the roots are simple and sharp to ~1e-13
    for m in mu[:5]:
        f = [rs._y_characteristic(np.sqrt((x * x * P + np.sqrt(x ** 4 * P * P + 4 * x * x)) / 2), P)
             for x in (m * (1 - 1e-11), m * (1 + 1e-11))]
        assert f[0] * f[1] < 0


def test_y_family_against_scalar_fourth_order_collocation():
    """A differently built check: y'''' + mu^2 P y'' - mu^2 y = 0 by square collocation (row replacement)."""
    P, n = 0.001, 28
    d = cheb.differentiation_matrix(n)
    d2, d3 = d @ d, d @ d @ d
    d4 = d2 @ d2
    K, M = d4.copy(), np.eye(n + 1) - P * d2  # y'''' = mu^2 (y - P y''), lambda = i mu
    K[[0, 1, n - 1, n]] = [d[0], d3[0], d[n], np.eye(n + 1)[n]]
    M[[0, 1, n - 1, n]] = 0.0
    rows = np.linalg.norm(K, axis=1)
    mu2 = sla.eig(K / rows[:, None], M / rows[:, None], right=False)
    mu2 = np.sort(mu2[np.isfinite(mu2)].real)
    mu = np.sqrt(mu2[mu2 > 0])[:5]
    assert np.max(np.abs(mu - rs.y_bending_mu(5, P)) / mu) < 1e-7


# --- 2. straight rod with B, T, omega, gamma -------------------------------------

@pytest.mark.parametrize("R", [1.0, 0.5512])
def test_buckling_loads_pin_static(R):
    """(char_coat): B_n = (n pi)^3 sqrt(R) for T = omega = 0."""
    bs = rs.static_buckling_loads(R=R, count=4)
    np.testing.assert_allclose(bs, PI3 * np.arange(1, 5) ** 3 * np.sqrt(R), rtol=1e-11)


@pytest.mark.parametrize("T,omega,end", [(5.0, 0.0, "pin"), (-3.0, 0.0, "pin"),
                                         (0.0, 2.0, "slide"), (5.0, 2.0, "slide"), (-3.0, 1.5, "slide")])
def test_buckling_loads_formula_B(T, omega, end):
    """Formula (B): (n pi)^3 + n pi T - omega^2/(n pi) + n pi omega^2 P (the sliding end once omega != 0)."""
    bs = rs.static_buckling_loads(T=T, omega=omega, count=4, end=end, n=40)
    np.testing.assert_allclose(bs, rs.formula_B(np.arange(1, 5), T, omega), rtol=1e-11)


def test_pin_with_whirl_is_not_formula_B():
    """y(1) = 0 with omega = 2 moves the loads below formula (B); the notes' independent BVP: 28.43, 246.80, 836.36."""
    bs = rs.static_buckling_loads(omega=2.0, count=3, end="pin")
    np.testing.assert_allclose(bs, [28.43, 246.80, 836.36], atol=0.006)
    assert np.all(rs.formula_B(np.arange(1, 4), 0.0, 2.0) - bs > 0.4)


@pytest.mark.parametrize("R", [1.0, pytest.param(0.55, marks=pytest.mark.slow)])
def test_lowest_pair_reaches_zero_at_buckling(R):
    """lambda^2 of the lowest mode passes through 0 at B_1 = pi^3 sqrt(R): simple zero, sign change."""
    b1 = PI3 * np.sqrt(R)
    at = rs.straight_rod_lambda_squared(b1, R=R, count=2)
    assert abs(at[0]) < 1e-9 * abs(at[1])
    below = rs.straight_rod_lambda_squared(b1 - 0.1, R=R, count=1)[0].real
    above = rs.straight_rod_lambda_squared(b1 + 0.1, R=R, count=1)[0].real
    assert below < 0 < above  # lambda = +-i mu below, a real pair +-a above
    lam = rs.straight_rod_eigenvalues(b1, R=R, count=3)
    # the double zero splits by ~sqrt(rounding): +-i eps (one kept, Im >= 0) or a real pair +-eps
    small = np.abs(lam) < 1e-4
    assert small.sum() in (1, 2) and np.all(np.abs(lam[~small]) > 1.0)
    lam = rs.straight_rod_eigenvalues(b1 + 5.0, R=R, count=2)
    assert lam[0].imag == 0 and lam[1].imag == 0 and lam[0].real == pytest.approx(-lam[1].real, rel=1e-9)


@pytest.mark.parametrize("B", [0.0, 20.0, 100.0, 300.0, 1000.0])
def test_lambda_squared_real_without_whirl_or_damping(B):
    """omega = T = gamma = 0: self-adjoint pencil, every lambda^2 real; the quadratic solver agrees."""
    mu = rs.straight_rod_lambda_squared(B, count=12)
    assert np.max(np.abs(mu.imag)) < 1e-9 * np.max(np.abs(mu))
    lam, fam = rs.straight_rod_eigenvalues(B, count=12, families=True)
    lb = lam[fam == "bending"]
    for z in lb:  # each eigenvalue of the quadratic solver squares to one of the linear pencil's
        assert np.min(np.abs(z * z - mu)) < 1e-10 * max(1.0, abs(z * z))
    assert np.all((np.abs(lam.real) < 1e-9 * np.abs(lam)) | (np.abs(lam.imag) < 1e-9 * np.abs(lam)))


@pytest.mark.parametrize("B,T,omega,end", [(20.0, 0.0, 2.0, "pin"), (35.0, 5.0, 2.0, "pin"),
                                           (300.0, 0.0, 3.0, "slide"), (100.0, -2.0, 1.0, "pin")])
def test_undamped_spectrum_is_hamiltonian(B, T, omega, end):
    """gamma = 0: the (gyroscopic) spectrum is closed under lambda -> -conj(lambda) and conj."""
    lam = col.quadratic_eigenvalues(*rs.bending_matrices(B, T, omega, end=end, n=40))
    lam = lam[np.abs(lam) < 400]
    assert lam.size > 20
    for z in lam:
        for image in (-np.conj(z), np.conj(z)):
            assert np.min(np.abs(lam - image)) < 1e-9 * max(1.0, abs(z))


def test_damping_is_dissipative_below_buckling():
    """gamma > 0, omega = 0, B < B_1: every eigenvalue in the open left half plane."""
    lam = rs.straight_rod_eigenvalues(20.0, gamma=0.01, count=12)
    assert np.all(lam.real < 0)


@pytest.mark.parametrize("gamma", [0.0, 0.01, 0.05])
def test_torsion_against_closed_form(gamma):
    num = col.select_upper(rs._physical(col.quadratic_eigenvalues(*rs.torsion_matrices(gamma=gamma, n=40)),
                                        gamma, 0.1), 6)
    exact = rs.torsion_exact(12, gamma=gamma)
    exact = exact[np.abs(gamma * exact + 1) >= 0.1] if gamma else exact
    exact = exact[col.modulus_order(exact)][:6]
    np.testing.assert_allclose(num, exact, rtol=1e-11)


CASES = [dict(B=0.0), dict(B=20.0), dict(B=35.0), dict(B=100.0), dict(B=300.0),
         dict(B=20.0, omega=2.0), dict(B=35.0, omega=2.0), dict(B=20.0, T=5.0),
         dict(B=20.0, gamma=0.05), dict(B=35.0, omega=2.0, gamma=0.05), dict(B=20.0, R=0.55),
         dict(B=35.0, omega=2.0, end="slide")]


def _case_id(c):
    return ",".join(f"{k}={v}" for k, v in c.items())


# one damped and whirling case by default, the rest slow
@pytest.mark.parametrize("case", [c if c == dict(B=35.0, omega=2.0, gamma=0.05) else
                                  pytest.param(c, marks=pytest.mark.slow, id=_case_id(c)) for c in CASES],
                         ids=_case_id)
def test_refinement_converges(case):
    """The lowest six agree to 1e-10 (relative to max(1, |lambda|)) between n = 36 and n = 56."""
    a = rs.straight_rod_eigenvalues(count=6, n=36, **case)
    b = rs.straight_rod_eigenvalues(count=6, n=56, **case)
    assert np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))) < 1e-10


def test_bad_input():
    with pytest.raises(ValueError, match="end"):
        rs.straight_rod_eigenvalues(1.0, end="clamp")
    with pytest.raises(ValueError, match="positive"):
        rs.straight_rod_eigenvalues(1.0, P=0.0)
    with pytest.raises(ValueError, match="slide"):
        rs.static_buckling_loads(end="slide")
    with pytest.raises(ValueError, match="count"):
        rs.unperturbed_eigenvalues(count=0)


# --- 3. full nonlinear linearisation (rod_helix_spectrum) ---------------------------

from reference import rod_helix_spectrum as rh  # noqa: E402


@pytest.mark.parametrize("B,branch,T,omega", [(35.0, 1, 0.0, 0.0), (100.0, 1, 0.0, 0.0), (300.0, 2, 0.0, 0.0),
                                              (50.0, 1, 3.0, 2.0), (400.0, 2, -4.0, 1.0)])
def test_exact_helix_solves_the_nonlinear_bvp(B, branch, T, omega):
    """Appendix B's helix with the notes' B(theta): f(u0) = u0' and the 18 coat-hanger BCs, to rounding."""
    theta = rh.helix_theta(B, branch, T, omega)
    s = np.linspace(0.0, 1.0, 9)
    h = 1e-20
    du = rh.helix_state(s + 1j * h, theta, branch, B, T, omega).imag / h  # exact d/ds by complex step
    u = rh.helix_state(s, theta, branch, B, T, omega)
    zero = np.zeros_like(u)
    assert np.max(np.abs(du - rh.rhs(u, zero, zero, B, omega))) < 1e-12 * max(1.0, B)
    ends = rh.helix_state(np.array([0.0, 1.0]), theta, branch, B, T, omega)
    for end in ("centre", "pin", "slide"):
        assert np.max(np.abs(rh.boundary_residual(ends[0], ends[1], T, end, ends[1][1]))) < 1e-13
    assert np.sin(theta) / (branch * np.pi) == pytest.approx(np.hypot(u[0, 0], u[0, 1]), rel=1e-14)


def test_no_helix_below_its_branch_point():
    with pytest.raises(ValueError, match="no helix on branch 2"):
        rh.helix_theta(100.0, 2)


@pytest.mark.parametrize("B,T,omega,end", [(20.0, 5.0, 2.0, "pin"),
                                            pytest.param(300.0, 0.0, 1.0, "slide", marks=pytest.mark.slow)])
def test_full_linearisation_reproduces_beam_reduction(B, T, omega, end):
    """Two independent routes to the straight-rod spectrum: complex-step 18-component PDE vs derived beam equations."""
    full = rh.straight_eigenvalues(B, T, omega, end=end, n=24, count=8)
    beam = rs.straight_rod_eigenvalues(B, T, omega, end=end, count=8)
    assert np.max(np.abs(full - beam) / np.maximum(1.0, np.abs(beam))) < 1e-10


def test_chebyshev_differentiation_and_interpolation():
    """d/ds and barycentric interpolation on [0, 1] against exact polynomials (sign and orientation included)."""
    n = 12
    s = cheb.points(n)
    assert s[0] == 0.0 and s[-1] == pytest.approx(1.0) and np.all(np.diff(s) > 0)
    f, df = s ** 5 - 3 * s ** 2 + s, 5 * s ** 4 - 6 * s + 1
    np.testing.assert_allclose(cheb.differentiation_matrix(n) @ f, df, atol=1e-12)
    t = cheb.first_kind_points(7)
    np.testing.assert_allclose(cheb.interpolation_matrix(n, t) @ f, t ** 5 - 3 * t ** 2 + t, atol=1e-13)


def test_variable_coefficient_assembly():
    """w' = s w, w(0) = 1 (coefficient depending on s): the exact w = exp(s^2/2) leaves a rounding residual."""
    n = 20
    K, _, _ = col.assemble([np.eye(1)], [lambda s: s[:, None, None]], np.ones((1, 1)), np.zeros((1, 1)), n)
    r = K @ np.exp(cheb.points(n) ** 2 / 2)
    assert np.max(np.abs(r[:-1])) < 1e-12 and r[-1] == pytest.approx(1.0)


def _twisted(s, T, k=np.pi, Gamma=rs.GAMMA_DEFAULT):
    """Straight rod twisted by kappa3 = k under end force T (an equilibrium for k = n pi)."""
    s = np.asarray(s)
    u = np.zeros(s.shape + (18,), dtype=np.result_type(s, float))
    u[..., 2], u[..., 5], u[..., 8] = s, T, Gamma * k
    u[..., 9], u[..., 10] = np.cos(k * s), np.sin(k * s)
    u[..., 12], u[..., 13] = -np.sin(k * s), np.cos(k * s)
    u[..., 17] = 1.0
    return u


def test_twisted_rod_full_linearisation_against_beam_reduction():
    """s-dependent directors: the complex-step linearisation against a hand-derived reduction.

    Twisted straight rod (R = 1, kappa3 = k = pi, M3 = Gamma k, F = T e3): with delta kappa_i = alpha'.d_i
    and delta M = sum_i c_i (alpha'.d_i) d_i + alpha x M0 the bending pair gains the coupling
    -Gamma k y3 in the x3' row and +Gamma k x3 in the y3' row; torsion Gamma a'' = 2 P lambda^2 a is
    unchanged. BCs as (BCs) with the sliding end (x'' + Gamma k y' = 0 and y' = 0 give x'' = 0).
    """
    k, T, P = np.pi, -30.0, 0.1
    e, l, g0, g1 = rs.bending_system(0.0, T, 0.0, P, 1.0, 0.0, "slide")
    l[0][3, 7], l[0][7, 3] = -rs.GAMMA_DEFAULT * k, rs.GAMMA_DEFAULT * k
    K, _, M = col.assemble(e, l, g0, g1, 32)
    beam = sla.eig(K, -M, right=False)
    tors = -rs.GAMMA_DEFAULT * (np.pi * np.arange(1, 8)) ** 2 / (2 * P)
    expected = np.concatenate([beam[np.isfinite(beam)].real, tors])
    s = np.linspace(0.0, 1.0, 7)
    zero = np.zeros((7, 18))
    h = 1e-20
    assert np.max(np.abs(_twisted(s + 1j * h, T).imag / h - rh.rhs(_twisted(s, T), zero, zero, 0.0, P=P))) < 1e-13
    ends = _twisted(np.array([0.0, 1.0]), T)
    assert np.max(np.abs(rh.boundary_residual(ends[0], ends[1], T, "slide"))) < 1e-13
    Kf, _, Mf = rh.linear_matrices(lambda s: _twisted(s, T), 0.0, T=T, P=P, end="slide", n=24)
    full = sla.eig(Kf, -Mf, right=False)
    full = full[np.isfinite(full) & (np.abs(full) < 1500)]
    assert full.size >= 12
    assert np.max(np.abs(full.imag)) < 1e-8 * np.max(np.abs(full))
    for mu in full:
        assert np.min(np.abs(expected - mu)) < 1e-8 * max(1.0, abs(mu))


@pytest.mark.parametrize("B,branch,stable", [(35.0, 1, True), (300.0, 2, False)])
def test_helix_stability_section_6_1(B, branch, stable):
    """omega = 0, centring end: lambda^2 real (conservative); b1 stable (all imaginary), b2 a real pair."""
    lam = rh.helix_eigenvalues(B, branch, end="centre", n=24, count=8)
    assert np.all((np.abs(lam.real) < 1e-9 * np.abs(lam)) | (lam.imag == 0))
    real_pairs = np.sum((lam.imag == 0) & (lam.real > 1e-6))
    assert (real_pairs == 0) if stable else (real_pairs >= 1)


@pytest.mark.slow
def test_helix_spectrum_converges():
    """b1 at B = 35, centring end: the lowest eight agree between n = 24 and n = 36."""
    a = rh.helix_eigenvalues(35.0, 1, end="centre", n=24, count=8)
    b = rh.helix_eigenvalues(35.0, 1, end="centre", n=36, count=8)
    assert np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))) < 1e-9
