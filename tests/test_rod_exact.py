"""Checks of the exact rod results (Appendix B, Sections 5.1-5.2) -- pure numpy/scipy.

No engine: the oracle in coathanger.rod.exact is checked against the test-only
transcription of the rod from the paper's vector equations (rod_reference.py),
the package's sympy model against that transcription, and the oracle against
independent numerical solutions
(Chebyshev collocation of the linearised 18-dim BVP and of the beam equations,
scipy's solve_bvp on the full nonlinear BVP), and against the paper's printed
numbers (with the disagreements documented in docs/rod-exact.md).
"""

import math

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.integrate import solve_bvp

import rod_reference as ref
from coathanger.problems import get_model
from coathanger.rod import exact as ex
from coathanger.rod.exact import (
    branch_point, helix, helix_at_B, helix_at_curvature, helix_B, radius, straight_state,
    torsion_frequencies, x_bending_frequencies, y_bending_frequencies,
)

PI = math.pi
GAMMA = 1.0 / 1.3
S = np.linspace(0.0, 1.0, 41)


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------

def random_frames(m, rng):
    """m random right-handed orthonormal frames, as (3, 3, m) with [i, j] = d_{i+1, j+1}."""
    out = np.empty((3, 3, m))
    for k in range(m):
        q, r = np.linalg.qr(rng.standard_normal((3, 3)))
        q = q * np.sign(np.diag(r))
        if np.linalg.det(q) < 0:
            q[:, 2] *= -1
        out[:, :, k] = q.T  # rows are the directors
    return out


def rhs(u, B, omega=0.0, T=0.0, chi=0.0, P=1e-3, R=1.0, Gamma=GAMMA):
    """rod_reference.rhs with the signature of the exact-results calls (T, chi do not enter)."""
    return ref.rhs(u, B, omega, P, R, Gamma)


def boundary_residual(u0, u1, par=None, endbc=1):
    par = par or {}
    return ref.boundary_residual(u0, u1, par.get("T", 0.0), par.get("chi", 0.0), endbc)


integral_centring = ref.integral_centring


def cheb(N):
    """Chebyshev-Lobatto points s in [0, 1] (ascending), d/ds matrix, the x points, weights."""
    k = np.arange(N + 1)
    x = np.cos(PI * k / N)
    c = np.ones(N + 1)
    c[0] = c[-1] = 2.0
    c = c * (-1.0) ** k
    X = np.tile(x, (N + 1, 1)).T
    D = np.outer(c, 1.0 / c) / (X - X.T + np.eye(N + 1))
    D -= np.diag(D.sum(axis=1))
    bw = np.ones(N + 1)
    bw[0] = bw[-1] = 0.5
    bw *= (-1.0) ** k
    return (1.0 - x) / 2.0, -2.0 * D, x, bw


def clenshaw_curtis_weights(x):
    """Quadrature weights on [0, 1] for the nodes x in [-1, 1] (exact for degree N)."""
    N = len(x) - 1
    V = np.polynomial.chebyshev.chebvander(x, N).T
    mom = np.array([(1 + (-1) ** k) / (1 - k * k) if k != 1 else 0.0 for k in range(N + 1)])
    return np.linalg.solve(V, mom) / 2.0


def collocation_eig(A0, A1, Ba, Bb, N, extra_row=None):
    """Eigenvalues lam of  u' = (A0(s) + lam A1(s)) u,  Ba u(0) + Bb u(1) = 0  on [0, 1].

    Rectangular Chebyshev collocation (Driscoll & Hale): the unknowns are the
    values at N+1 Lobatto points, the ODE is collocated at N first-kind points
    (after barycentric interpolation), and the d boundary conditions complete
    the square system; the first-order form keeps the conditioning at O(N^2).
    A0, A1 map s (m,) to (d, d, m).  ``extra_row(x)`` may return a row
    (d, N+1) replacing the last boundary condition (e.g. an integral).
    """
    s, D, x, bw = cheb(N)
    y = np.cos(PI * (np.arange(N) + 0.5) / N)
    Pm = np.empty((N, N + 1))
    for i, yi in enumerate(y):
        t = bw / (yi - x)
        Pm[i] = t / t.sum()
    PD = Pm @ D
    sy = (1.0 - y) / 2.0
    J0, J1 = A0(sy), A1(sy)
    d = J0.shape[0]
    nn = N + 1
    M0 = np.zeros((d * N + d, d * nn))
    M1 = np.zeros_like(M0)
    for i in range(d):
        for m in range(d):
            blk0 = -J0[i, m][:, None] * Pm
            if i == m:
                blk0 = blk0 + PD
            M0[i * N:(i + 1) * N, m * nn:(m + 1) * nn] = blk0
            M1[i * N:(i + 1) * N, m * nn:(m + 1) * nn] = J1[i, m][:, None] * Pm
    for k in range(d):
        M0[d * N:, k * nn + 0] += Ba[:, k]
        M0[d * N:, k * nn + N] += Bb[:, k]
    if extra_row is not None:
        M0[-1, :] = np.asarray(extra_row(x)).ravel()
    ev = sla.eig(M0, M1, right=False)
    ev = ev[np.isfinite(ev)]
    ev = ev[np.abs(ev.imag) <= 1e-8 * np.maximum(1.0, np.abs(ev))].real
    return np.sort(ev)


def linearised_branch_points(T=0.0, omega=0.0, chi=0.0, P=1e-3, R=1.0, Gamma=GAMMA,
                             endbc=0, integral=False, N=36):
    """Values of B where the full 18-dim BVP, linearised about the straight rod, is singular.

    The RHS is affine in B, so this is a generalised eigenproblem for B
    (collocation_eig).  The Jacobians of rhs and boundary_residual are central
    differences (exact up to rounding: both are quadratic in u).
    ``integral=True`` replaces the 18th BC by  int y ds = 0  (Clenshaw-Curtis).
    """
    h = 1e-3

    def jac(sy, Bv):
        ust = straight_state(sy, T=T, chi=chi, R=R, Gamma=Gamma)
        J = np.empty((18, 18, len(sy)))
        for k in range(18):
            up, um = ust.copy(), ust.copy()
            up[k] += h
            um[k] -= h
            J[:, k, :] = (rhs(up, Bv, omega, T, chi, P, R, Gamma)
                          - rhs(um, Bv, omega, T, chi, P, R, Gamma)) / (2 * h)
        return J

    u0 = straight_state([0.0], T=T, chi=chi, R=R, Gamma=Gamma)[:, 0]
    u1 = straight_state([1.0], T=T, chi=chi, R=R, Gamma=Gamma)[:, 0]
    par = dict(T=T, chi=chi)
    Ba, Bb = np.empty((18, 18)), np.empty((18, 18))
    for k in range(18):
        e = np.zeros(18)
        e[k] = h
        Ba[:, k] = (boundary_residual(u0 + e, u1, par, endbc)
                    - boundary_residual(u0 - e, u1, par, endbc)) / (2 * h)
        Bb[:, k] = (boundary_residual(u0, u1 + e, par, endbc)
                    - boundary_residual(u0, u1 - e, par, endbc)) / (2 * h)

    def extra(x):
        row = np.zeros((18, len(x)))
        row[1] = clenshaw_curtis_weights(x)
        return row

    return collocation_eig(lambda sy: jac(sy, 0.0), lambda sy: jac(sy, 1.0) - jac(sy, 0.0),
                           Ba, Bb, N, extra if integral else None)


def beam_frequencies_cheb(kind, nmax=3, P=1e-3, R=1.0, Gamma=GAMMA, N=40):
    """First nmax mu of (lin_eqs_0) / the M3 equation with (BCs), lambda = i mu.

    First-order form (w, w', w'', w''') resp. (M3, M3'); eigenvalue mu^2
    (collocation_eig).
    """
    if kind in ("x", "y"):
        c = 1.0 / R if kind == "x" else 1.0
        # w'''' = mu^2 (c w - P w'')
        A0 = np.zeros((4, 4))
        A0[0, 1] = A0[1, 2] = A0[2, 3] = 1.0
        A1 = np.zeros((4, 4))
        A1[3, 0], A1[3, 2] = c, -P
        Ba, Bb = np.zeros((4, 4)), np.zeros((4, 4))
        if kind == "x":   # x = x'' = 0 at both ends
            Ba[0, 0] = Ba[1, 2] = 1.0
            Bb[2, 0] = Bb[3, 2] = 1.0
        else:             # y'(0) = y'''(0) = y(1) = y'(1) = 0
            Ba[0, 1] = Ba[1, 3] = 1.0
            Bb[2, 0] = Bb[3, 1] = 1.0
    elif kind == "torsion":  # M3'' = -mu^2 (2P/Gamma) M3; M3'(0) = M3'(1) = 0
        A0 = np.array([[0.0, 1.0], [0.0, 0.0]])
        A1 = np.array([[0.0, 0.0], [-2.0 * P / Gamma, 0.0]])
        Ba = np.array([[0.0, 1.0], [0.0, 0.0]])
        Bb = np.array([[0.0, 0.0], [0.0, 1.0]])
    else:
        raise ValueError(kind)

    def const(A):
        return lambda sy: np.repeat(A[:, :, None], len(sy), axis=2)

    lam = collocation_eig(const(A0), const(A1), Ba, Bb, N)
    lam = lam[lam > 1e-6]
    return np.sqrt(lam[:nmax])


# ---------------------------------------------------------------------------
# the model against the reference transcription
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("omega,P,R,T,chi", [(0.0, 1e-3, 1.0, 0.0, 0.0), (2.0, 1e-2, 1.0, 3.0, 0.4),
                                             (1.3, 1e-2, 0.5512, -2.0, -1.1)])
def test_model_matches_reference_transcription(omega, P, R, T, chi):
    """The sympy model (problems/rod.py, numpy through lambdify) against rod_reference.py."""
    rng = np.random.default_rng(7)
    m = 25
    u = rng.standard_normal((18, m))
    u[9:18] = random_frames(m, rng).reshape(9, m)
    B = 17.3
    ref_f = ref.rhs(u, B, omega, P, R, GAMMA)
    for name in ("rod", "rod_int"):
        model = get_model(name)
        par = model.par_vector(B=B, omega=omega, T=T, chi=chi, P=P, R=R, Gamma=GAMMA)
        got = np.array([model.eval_f(u[:, k], par) for k in range(m)]).T
        assert np.max(np.abs(got - ref_f)) < 1e-12 * max(1.0, np.abs(ref_f).max())
    # boundary conditions (random states: every term of every condition is exercised)
    model = get_model("rod")
    for endbc in (0, 1, 2):
        par = model.par_vector(B=B, omega=omega, T=T, chi=chi, P=P, R=R, Gamma=GAMMA, ENDBC=endbc)
        for k in range(0, m - 1, 3):
            got = model.eval_bc(u[:, k], u[:, k + 1], par)
            want = ref.boundary_residual(u[:, k], u[:, k + 1], T, chi, endbc)
            assert np.max(np.abs(got - want)) < 1e-12 * max(1.0, np.abs(want).max()), endbc
    mi = get_model("rod_int")
    par = mi.par_vector(T=T, chi=chi)
    got = mi.eval_bc(u[:, 0], u[:, 1], par)
    assert np.max(np.abs(got - ref.boundary_residual(u[:, 0], u[:, 1], T, chi, 2)[:17])) < 1e-12
    assert mi.eval_ic(u[:, 0], par)[0] == u[1, 0]
    with pytest.raises(ValueError):
        ref.boundary_residual(u[:, 0], u[:, 1], endbc=3)


# ---------------------------------------------------------------------------
# straight rod
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("chi", [0.0, 0.3, -0.7, 1.2])
@pytest.mark.parametrize("T", [0.0, 5.0, -5.0])
def test_straight_state_solves_bvp(chi, T):
    u = straight_state(S, T=T, chi=chi)
    for B, omega in [(0.0, 0.0), (123.0, 2.0)]:
        f = rhs(u, B, omega, T, chi)
        du = np.gradient(u, S, axis=1, edge_order=2)
        assert np.max(np.abs(f - du)) < 1e-3 * max(1.0, abs(chi)) ** 2
        # exact derivative: only d11, d12, d21, d22 vary
        a = chi * (S - 1.0)
        exact = np.zeros_like(u)
        exact[2] = 1.0
        exact[9], exact[10] = -chi * np.sin(a), chi * np.cos(a)
        exact[12], exact[13] = -chi * np.cos(a), -chi * np.sin(a)
        assert np.max(np.abs(f - exact)) < 1e-13
    par = dict(T=T, chi=chi)
    for endbc in (0, 1, 2):
        assert np.max(np.abs(boundary_residual(u[:, 0], u[:, -1], par, endbc))) < 1e-14
    # twist k3 = +chi, M3 = Gamma chi (R = 1)
    assert np.allclose(ref.curvatures(u[6:9])[2], chi) and np.allclose(u[8], GAMMA * chi)


def test_straight_state_signs():
    """F = +T e3 (the paper's (trivial_sol) has -T e3) and twist k3 = +chi for v0 = (sin chi, cos chi, 0)."""
    T, chi = 5.0, 0.4
    u = straight_state([0.0, 1.0], T=T, chi=chi)
    wrong_T = u.copy()
    wrong_T[5] = -T
    r = boundary_residual(wrong_T[:, 0], wrong_T[:, 1], dict(T=T, chi=chi), 2)
    assert abs(r[4] + 2 * T) < 1e-14      # F(0).e3 = -T violates (BC40)
    wrong_chi = straight_state([0.0, 1.0], T=T, chi=-chi)
    r = boundary_residual(wrong_chi[:, 0], wrong_chi[:, 1], dict(T=T, chi=chi), 2)
    assert abs(abs(r[0]) - abs(math.sin(2 * chi))) < 1e-14   # d1(0).v0 = -sin(2 chi) != 0


# ---------------------------------------------------------------------------
# exact helices
# ---------------------------------------------------------------------------

HELIX_CASES = [
    (n, th, T, om, P)
    for n in range(1, 7)
    for th in (0.05, 0.5, 1.0, 1.45)
    for T in (-5.0, 0.0, 5.0)
    for om in (0.0, 2.0)
    for P in (1e-3, 1e-2)
]


@pytest.mark.parametrize("n,theta,T,omega,P", HELIX_CASES)
@pytest.mark.parametrize("sign", [1, -1])
def test_helix_solves_ode_and_bcs(n, theta, T, omega, P, sign):
    h = helix(n, theta, T=T, omega=omega, P=P, sign=sign)
    u = h.state(S)
    du = h.derivative(S)
    f = rhs(u, h.B, omega, T, 0.0, P)
    scale = max(1.0, np.abs(du).max())
    # ODE against the analytic derivative
    assert np.max(np.abs(f - du)) < 1e-12 * scale
    # ... and against a central difference of state(s)
    hh = 1e-5
    fd = (h.state(S + hh) - h.state(S - hh)) / (2 * hh)
    assert np.max(np.abs(f - fd)) < 1e-7 * scale
    # directors orthonormal and right-handed
    d = u[9:18].reshape(3, 3, -1)
    G = np.einsum("ikm,jkm->ijm", d, d)
    assert np.max(np.abs(G - np.eye(3)[:, :, None])) < 1e-14
    assert np.max(np.abs(np.cross(d[0], d[1], axis=0) - d[2])) < 1e-14
    # all 18 boundary conditions, sliding and centring forms
    par = dict(B=h.B, omega=omega, T=T, chi=0.0, P=P)
    bscale = max(1.0, np.abs(u).max())
    for endbc in (1, 2):
        res = boundary_residual(u[:, 0], u[:, -1], par, endbc)
        assert np.max(np.abs(res)) < 1e-12 * bscale, (endbc, res)
    # y(1) = 0 is NOT satisfied by a helix: y(1) = r_1 = +-r
    res0 = boundary_residual(u[:, 0], u[:, -1], par, 0)
    assert abs(abs(res0[-1]) - abs(h.r)) < 1e-14 and abs(res0[-1] - h.y1) < 1e-14
    # integral centring, Gauss-Legendre on [0, 1]
    xg, wg = np.polynomial.legendre.leggauss(64)
    sg, wg = (xg + 1) / 2, wg / 2
    assert abs(integral_centring(h.state(sg), wg)) < 1e-13
    # end torque = M(0).e3, constant along the rod
    Mz = np.einsum("im,im->m", u[6:9], u[[11, 14, 17]])
    assert np.max(np.abs(Mz - h.torque)) < 1e-12 * max(1.0, abs(h.torque))
    # geometric relations
    assert abs(h.r - math.sin(theta) / (n * PI)) < 1e-15
    assert abs(h.kappa - n * PI * math.sin(theta)) < 1e-13
    assert abs(h.kappa * h.r - math.sin(theta) ** 2) < 1e-14
    k1, k2, k3 = ref.curvatures(u[6:9])
    assert np.max(np.abs(np.hypot(k1, k2) - h.kappa)) < 1e-12
    assert np.allclose(np.hypot(u[0], u[1]), h.r, rtol=0, atol=1e-15)


@pytest.mark.parametrize("n", [-3, -1, 0, 1, 2, 5])
@pytest.mark.parametrize("chi", [0.3, -0.7, 1.1])
@pytest.mark.parametrize("omega,T", [(0.0, 0.0), (2.0, 5.0), (2.0, -5.0)])
def test_helix_with_twist(n, chi, omega, T):
    """chi != 0: the generalised B(theta) is verified against the equations and all BCs."""
    for theta in (0.3, 1.2):
        for sign in (1, -1):
            h = helix(n, theta, T=T, omega=omega, chi=chi, P=1e-2, sign=sign)
            u, du = h.state(S), h.derivative(S)
            f = rhs(u, h.B, omega, T, chi, 1e-2)
            assert np.max(np.abs(f - du)) < 1e-12 * max(1.0, np.abs(du).max())
            par = dict(B=h.B, omega=omega, T=T, chi=chi, P=1e-2)
            for endbc in (1, 2):
                res = boundary_residual(u[:, 0], u[:, -1], par, endbc)
                assert np.max(np.abs(res)) < 1e-12 * max(1.0, np.abs(u).max())
            # ∫ y ds = sign r sin(chi)/Omega != 0: the integral centring is a chi = 0 condition
            xg, wg = np.polynomial.legendre.leggauss(64)
            Iy = integral_centring(h.state((xg + 1) / 2), wg / 2)
            assert abs(Iy - sign * h.r * math.sin(chi) / h.Omega) < 1e-13
    # theta -> 0 is the twisted straight rod and B -> (buckling)
    h0 = helix(n, 0.0, T=T, omega=omega, chi=chi, P=1e-2)
    assert np.max(np.abs(h0.state(S) - straight_state(S, T=T, chi=chi))) < 1e-14
    assert abs(h0.B - branch_point(n, T=T, omega=omega, chi=chi, P=1e-2)) < 1e-10 * max(1, abs(h0.B))


def test_pitchfork_halves_are_mirror_images():
    hp, hm = helix(2, 0.7, sign=1), helix(2, 0.7, sign=-1)
    up, um = hp.state(S), hm.state(S)
    # phi0 -> phi0 + pi (psi0 -> psi0 - pi) = rotation by pi about e3 combined with
    # d1 -> -d1, d2 -> -d2: x, y, F1, F2, M1 (= kappa1), M2, d13, d23, d31, d32 change sign
    flip = np.ones(18)
    flip[[0, 1, 3, 4, 6, 7, 11, 14, 15, 16]] = -1
    assert np.max(np.abs(um - flip[:, None] * up)) < 1e-12
    assert hp.B == hm.B and hp.r == hm.r and hp.y1 == -hm.y1


def test_B_theta_formula_chi0():
    """rod-model.md's B(theta) for chi = 0 equals the general B(theta) with Omega = n pi."""
    for n in range(1, 7):
        th = np.linspace(0, 1.5, 16)
        for T, om, P in [(0, 0, 1e-3), (5, 2, 1e-3), (-5, 2, 1e-2)]:
            ref = ((n * PI) ** 3 * ((1 - GAMMA) + GAMMA / np.cos(th)) + n * PI * T / np.cos(th)
                   - om ** 2 / (n * PI) + n * PI * om ** 2 * P)
            assert np.max(np.abs(helix_B(n, th, T, om, 0.0, P) - ref)) < 1e-12 * np.abs(ref).max()


@pytest.mark.parametrize("n", range(1, 7))
def test_B_theta_to_branch_point(n):
    for T, om, P in [(0, 0, 1e-3), (5, 2, 1e-3), (-5, 2, 1e-2), (5, 0, 1e-2)]:
        Bn = branch_point(n, T=T, omega=om, P=P)
        for th in (1e-2, 1e-4, 1e-6):
            B = helix(n, th, T=T, omega=om, P=P).B
            # B - B_n = (Gamma (n pi)^3 + n pi T)(1/cos - 1) ~ theta^2/2
            assert abs(B - Bn) <= (GAMMA * (n * PI) ** 3 + abs(n * PI * T)) * th ** 2 + 1e-9 * Bn


@pytest.mark.parametrize("n", range(1, 7))
def test_radius_large_B(n):
    Bn = branch_point(n)
    rs = [radius(n, Bn * f) for f in (1.0 + 1e-9, 2.0, 10.0, 1e3, 1e6)]
    assert rs[0] < 1e-4                 # r starts from 0 at the branch point
    assert np.all(np.diff(rs) > 0)      # and grows with B
    assert abs(rs[-1] - 1 / (n * PI)) < 1e-6 * (1 / (n * PI))   # r -> 1/(n pi) as B -> infinity
    with pytest.raises(ValueError, match="below the branch point"):
        radius(n, 0.999 * Bn)


def test_helix_at_B_roundtrip_and_errors():
    for n, T, om in [(1, 0, 0), (3, 5, 2), (2, -5, 2)]:
        h = helix(n, 0.9, T=T, omega=om, sign=-1)
        g = helix_at_B(n, h.B, T=T, omega=om, sign=-1)
        assert abs(g.theta - 0.9) < 1e-12 and abs(g.r - h.r) < 1e-14
    # strong compression: b < 0, B(theta) decreases from the branch point
    T = -20.0
    Bn = branch_point(1, T=T)
    h = helix_at_B(1, Bn - 10.0, T=T)
    assert abs(h.B - (Bn - 10.0)) < 1e-10
    with pytest.raises(ValueError, match="above the branch point"):
        helix_at_B(1, Bn + 1.0, T=T)
    with pytest.raises(ValueError, match="isotropic"):
        helix(1, 0.3, R=0.5512)
    with pytest.raises(ValueError):
        helix(1, PI / 2)
    with pytest.raises(ValueError):
        helix(0, 0.3)            # n = 0 needs chi != 0


def test_helix_at_curvature():
    for n in range(1, 5):
        h = helix_at_curvature(n, 2.0)
        assert abs(h.kappa - 2.0) < 1e-13 and abs(math.sin(h.theta) * n * PI - 2.0) < 1e-13
    with pytest.raises(ValueError, match="impossible"):
        helix_at_curvature(1, 8.0)


# ---------------------------------------------------------------------------
# branch points: formulas, independent numerics, the paper's printed numbers
# ---------------------------------------------------------------------------

def test_char_coat_R1_printed_values():
    printed = [31.006, 248.050, 837.169, 1984.402, 3875.785, 6697.356]
    got = [branch_point(n) for n in range(1, 7)]
    assert [round(b, 3) for b in got] == printed
    # Section 6.1: BP1 = 31.01, BP2 = 248.05, BP3 = 837.17
    assert [round(b, 2) for b in got[:3]] == [31.01, 248.05, 837.17]


def test_char_coat_R05512_paper_values_disagree():
    """(char_coat) at R = 0.5512 gives 23.020, 184.160, 621.538; the paper prints
    23.058, 184.56, 622.55 (0.16-0.22 % higher; they correspond to R ~ 0.553)."""
    got = np.array([branch_point(n, R=0.5512) for n in (1, 2, 3)])
    assert np.allclose(got, [23.0199, 184.1595, 621.5384], rtol=0, atol=1e-4)
    paper = np.array([23.058, 184.56, 622.55])
    rel = paper / got - 1
    assert np.all((rel > 1.5e-3) & (rel < 2.3e-3))
    R_implied = (paper / (np.array([1, 2, 3]) * PI) ** 3) ** 2
    assert np.all(np.abs(R_implied - 0.553) < 1e-3)


def test_formula_B_omega2_printed_values():
    got = [branch_point(n, omega=2.0) for n in (1, 2, 3)]
    assert [round(b, 2) for b in got] == [29.75, 247.44, 836.78]
    # the paper prints 836.80 for the third: off by 0.017 (2e-5 relative)
    assert abs(got[2] - 836.80) > 0.015 and abs(got[2] - 836.80) < 0.02


@pytest.mark.parametrize("R", [1.0, 0.5512])
def test_char_coat_against_linearised_bvp(R):
    """(char_coat) is exact: the linearised full BVP (endbc 0 = y(1) = 0) is singular there."""
    ev = linearised_branch_points(R=R, endbc=0)
    pos = ev[ev > 1.0][:4]
    ref = np.array([branch_point(n, R=R) for n in (1, 2, 3, 4)])
    assert np.max(np.abs(pos / ref - 1)) < 1e-9


@pytest.mark.parametrize("T,omega,chi,endbc,integral", [
    (0.0, 2.0, 0.0, 2, False),    # whirl, sliding condition F(1).e2 = 0
    (0.0, 2.0, 0.0, 1, True),     # whirl, integral centring
    (5.0, 2.0, 0.0, 2, False),    # whirl + tension
    (-5.0, 0.0, 0.0, 0, False),   # compression, static: y(1) = 0 is fine
    (1.0, 0.0, 0.3, 2, False),    # twist, sliding
    (-2.0, 1.5, -0.7, 2, False),  # twist + whirl + compression
])
def test_buckling_formula_against_linearised_bvp(T, omega, chi, endbc, integral):
    ev = linearised_branch_points(T=T, omega=omega, chi=chi, endbc=endbc, integral=integral)
    ns = range(-3, 4) if chi != 0 else [n for n in range(-3, 4) if n != 0]
    ref = np.sort([branch_point(n, T=T, omega=omega, chi=chi) for n in ns])
    for b in ref:
        assert np.min(np.abs(ev - b)) < 1e-8 * max(1.0, abs(b)), (b, ev[np.argmin(np.abs(ev - b))])
    # ... and there are no other (non-helical) branch points in that range
    inside = ev[np.abs(ev) < 0.9 * np.abs(ref).max()]
    for b in inside:
        assert np.min(np.abs(ref - b)) < 1e-8 * max(1.0, abs(b)), b


def test_whirl_with_pinned_end_gives_other_branch_points():
    """With omega = 2 the condition y(1) = 0 pins the end off the centred-helix axis:
    branch points 28.43, 246.80, 836.36 instead of (B)'s 29.75, 247.44, 836.78."""
    ev = linearised_branch_points(omega=2.0, endbc=0)
    pos = ev[ev > 1.0][:3]
    assert np.allclose(np.round(pos, 2), [28.43, 246.80, 836.36], rtol=0, atol=1e-9)


def test_fig5_curvature_reading():
    caption = np.array([61.68, 270.69, 868.72, 2024.70])
    k = 2 * math.sqrt(2)          # kappa^2 = 8
    got = np.array([helix_at_curvature(n, k).B for n in range(1, 5)])
    assert np.allclose(got, [61.955, 270.925, 868.287, 2024.601], rtol=0, atol=1e-3)
    assert np.all(np.abs(got / caption - 1) < 5e-3)
    # kappa = 8 literally: impossible on b1 and b2 (kappa <= n pi), far off on b3, b4
    for n in (1, 2):
        with pytest.raises(ValueError):
            helix_at_curvature(n, 8.0)
    k8 = [helix_at_curvature(n, 8.0).B for n in (3, 4)]
    assert np.allclose(k8, [1411.296, 2437.330], rtol=0, atol=1e-3)


# ---------------------------------------------------------------------------
# straight-rod spectrum (Section 5.2)
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("P,R", [(1e-3, 1.0), (1e-2, 1.0), (1e-3, 0.5512)])
def test_spectrum_against_chebyshev(P, R):
    mx = x_bending_frequencies(3, P, R)
    assert np.max(np.abs(beam_frequencies_cheb("x", 3, P=P, R=R) / mx - 1)) < 1e-9
    my = y_bending_frequencies(3, P)
    assert np.max(np.abs(beam_frequencies_cheb("y", 3, P=P) / my - 1)) < 1e-9
    mt = torsion_frequencies(3, P, GAMMA)
    assert np.max(np.abs(beam_frequencies_cheb("torsion", 3, P=P) / mt - 1)) < 1e-9


def test_y_bending_roots():
    mu = y_bending_frequencies(8, 1e-3)
    assert np.all(np.diff(mu) > 0)
    for m in mu:
        al, be = ex._alpha_beta(m, 1e-3)
        f = be * math.cos(al) * math.sinh(be) + al * math.sin(al) * math.cosh(be)
        assert abs(f) < 1e-9 * al * math.cosh(be)
        assert abs(al * be - m) < 1e-12 * m          # alpha beta = mu
        assert abs(al ** 2 - be ** 2 - m ** 2 * 1e-3) < 1e-10 * al ** 2
    # P -> 0: alpha = beta = sqrt(mu), tan(alpha) = -tanh(alpha)
    mu0 = y_bending_frequencies(2, 0.0)
    for m in mu0:
        a = math.sqrt(m)
        assert abs(math.tan(a) + math.tanh(a)) < 1e-9


# ---------------------------------------------------------------------------
# other branch-point rules
# ---------------------------------------------------------------------------

def test_branch_point_errors():
    with pytest.raises(ValueError, match="anisotropic"):
        branch_point(1, T=1.0, R=0.5)
    with pytest.raises(ValueError, match="anisotropic"):
        branch_point(1, omega=2.0, R=0.5)
    with pytest.raises(ValueError, match="anisotropic"):
        branch_point(1, chi=0.1, R=0.5)
    with pytest.raises(ValueError):
        branch_point(0)
    assert branch_point(-1) == -branch_point(1)


def test_table1_P_inconsistent():
    """Table 1: L = 5 m, A = 3e-5 m^2, I1 = 9e-11 m^4 give P = I1/(A L^2) = 1.2e-7, not 0.001."""
    assert abs(9e-11 / (3e-5 * 5.0 ** 2) - 1.2e-7) < 1e-20


# ---------------------------------------------------------------------------
# the helix is an isolated solution of the nonlinear BVP
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("n,theta,omega,chi,endbc", [
    (1, 0.5, 0.0, 0.0, 1),
    (1, 0.5, 2.0, 0.0, 2),
    (1, 0.5, 0.0, 0.3, 2),
])
def test_solve_bvp_returns_to_helix(n, theta, omega, chi, endbc):
    h = helix(n, theta, omega=omega, chi=chi)
    par = dict(B=h.B, omega=omega, chi=chi)
    s = np.linspace(0, 1, 41)
    rng = np.random.default_rng(3)
    pert = 1e-3 * (rng.standard_normal((18, 1)) * np.cos(PI * s) + rng.standard_normal((18, 1)) * s)
    sol = solve_bvp(lambda s, u: rhs(u, h.B, omega, 0.0, chi),
                    lambda a, b: boundary_residual(a, b, par, endbc),
                    s, h.state(s) + pert, tol=1e-8, max_nodes=20000)
    assert sol.status == 0, sol.message
    assert np.max(np.abs(boundary_residual(sol.y[:, 0], sol.y[:, -1], par, endbc))) < 1e-10
    ss = np.linspace(0, 1, 201)
    assert np.max(np.abs(sol.sol(ss) - h.state(ss))) < 1e-7
