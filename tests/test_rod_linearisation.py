"""The rod's linearisation (coathanger.rod.linearisation) against independent results.

(a) at lambda = 0, any damping: the variational equation of the static BVP
    (the Jacobians of problems/rod.py's f, bc, ic) on orthonormality-preserving
    perturbations;
(b) the straight rod: the dispersion relation of the paper's (lin_eqs), the
    closed-form unperturbed spectrum of Section 5.2 (rod.exact), the buckling
    loads (char_coat) and formula (B) of Appendix B, all through an Evans
    function det(Ba + Bb Phi(1)) of the linear system (Phi its fundamental matrix);
(c) the undamped problem is Hamiltonian: lambda and -lambda are eigenvalues together.
"""

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.optimize
import sympy

from coathanger.problems import get_model
from coathanger.rod import exact
from coathanger.rod.linearisation import VNAMES, linearisation, state_perturbation

LAM = sympy.Symbol("lambda")


class Numeric:
    """numpy evaluation of a Linearisation's matrices at one point and lambda."""

    def __init__(self, lin):
        self.lin, m = lin, lin.model
        inner = list(m.u) + list(m.p) + [LAM]

        def poly(mats, args):
            total = sum((LAM ** k * mats[k] for k in range(3)), sympy.zeros(*mats[0].shape))
            return sympy.lambdify(args, total, "numpy")

        self._E, self._L = poly(lin.E, inner), poly(lin.L, inner)
        self._Ba = poly(lin.Ba, list(m.u0) + list(m.p) + [LAM])
        self._Bb = poly(lin.Bb, list(m.u1) + list(m.p) + [LAM])
        self._Q = poly(lin.Q, inner) if lin.nq else None

    @staticmethod
    def _c(a):
        return np.array(a, dtype=complex)

    def E(self, u, par, lam):
        return self._c(self._E(*u, *par, lam))

    def L(self, u, par, lam):
        return self._c(self._L(*u, *par, lam))

    def A(self, u, par, lam):
        return np.linalg.solve(self.E(u, par, lam), self.L(u, par, lam))

    def Ba(self, u0, par, lam):
        return self._c(self._Ba(*u0, *par, lam))

    def Bb(self, u1, par, lam):
        return self._c(self._Bb(*u1, *par, lam))

    def Q(self, u, par, lam):
        return self._c(self._Q(*u, *par, lam))


@pytest.fixture(scope="module")
def lins():
    return {name: linearisation(name) for name in ("rod", "rod_int")}


@pytest.fixture(scope="module")
def nums(lins):
    return {name: Numeric(lin) for name, lin in lins.items()}


def par_vector(model, **kw):
    return model.par_vector(kw)


def random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    return q if np.linalg.det(q) > 0 else -q


def random_state(rng):
    u = rng.uniform(-1.5, 1.5, 18)
    u[9:18] = random_rotation(rng).ravel()       # rows d1, d2, d3
    return u


def test_structure(lins):
    rod, rod_int = lins["rod"], lins["rod_int"]
    assert rod.vnames == VNAMES and rod.nlin == 12 and (rod.nbc, rod.nq) == (12, 0)
    assert (rod_int.nbc, rod_int.nq) == (11, 1) and rod.degree == 2
    p = rod.model.p
    # E = diag(1 x 9, (1 + damping lambda) x 3): the moment rows carry the viscoelastic factor
    assert rod.E[0] == sympy.eye(12) and rod.E[2] == sympy.zeros(12, 12)
    assert rod.E[1] == sympy.diag(*([0] * 9 + [p.damping] * 3))
    # the integral condition is int y^t ds = 0
    assert list(rod_int.Q[0]) == [0, 1] + [0] * 10 and rod_int.Q[1].is_zero_matrix
    # rows 1-6 of the BCs at s = 0, rows 7-12 at s = 1 (separated conditions)
    assert all(rod.Ba[k][6:, :].is_zero_matrix and rod.Bb[k][:6, :].is_zero_matrix for k in range(3))


# ------------------------------------------------------------------- (a)

def _perturbation_maps(model):
    """Numeric S(u) (18 x 12, delta u = S v) and dS/ds v along u' = f(u), at lambda = 0."""
    v = sympy.symbols("v0:12", real=True)
    du = sympy.Matrix(state_perturbation(model.u, model.p, v, 0))
    S = du.jacobian(v)
    dSv = du.jacobian(list(model.u)) * sympy.Matrix(model.f)
    args = list(model.u) + list(model.p)
    S_f = sympy.lambdify(args, S, "numpy")
    dS_f = sympy.lambdify(args + list(v), dSv, "numpy")
    return (lambda u, par: np.array(S_f(*u, *par), dtype=float),
            lambda u, par, vv: np.array(dS_f(*u, *par, *vv), dtype=float).ravel())


def _points(rng):
    pts = [random_state(rng) for _ in range(4)]
    h = exact.helix(1, 0.7, T=1.0, omega=2.0)
    pts += list(h.state(np.array([0.0, 0.37, 1.0])).T)
    return pts


@pytest.mark.parametrize("damping", [0.0, 0.37])
def test_lambda_zero_is_the_static_variational_equation(lins, nums, damping):
    model = get_model("rod")
    num = nums["rod"]
    S, dSv = _perturbation_maps(model)
    rng = np.random.default_rng(3)
    for u in _points(rng):
        par = par_vector(model, B=37.0, omega=1.3, T=0.7, P=0.01, R=0.8, Gamma=0.7, damping=damping)
        v, dv = rng.normal(size=12), rng.normal(size=12)
        # static variational residual of delta u = S v, delta u' = S v' + (S)' v
        f, fu = model.eval_f(u, par, ijac=1)
        Su = S(u, par)
        r18 = Su @ dv + dSv(u, par, v) - fu @ (Su @ v)
        res = (num.E(u, par, 0.0) @ dv - num.L(u, par, 0.0) @ v).real
        np.testing.assert_allclose(r18[0:3], res[0:3], atol=1e-12)
        np.testing.assert_allclose(r18[3:9], res[6:12], atol=1e-12)
        D = u[9:18].reshape(3, 3)
        rot = D.T @ res[3:6]                       # the alpha rows, as an e-frame rotation
        for i in range(3):
            np.testing.assert_allclose(r18[9 + 3 * i: 12 + 3 * i], np.cross(rot, D[i]), atol=1e-12)


def test_lambda_zero_boundary_conditions_are_the_static_ones(nums):
    rng = np.random.default_rng(5)
    model, num = get_model("rod"), nums["rod"]
    S, _ = _perturbation_maps(model)
    for _ in range(3):
        u0, u1 = random_state(rng), random_state(rng)
        va, vb = rng.normal(size=12), rng.normal(size=12)
        for endbc in (0, 1, 2):
            for linbc, statics in ((-1, endbc), (endbc, (endbc + 1) % 3)):
                par = par_vector(model, chi=0.4, T=1.1, R=0.9, damping=0.2, ENDBC=statics, LINBC=linbc)
                spar = par_vector(model, chi=0.4, T=1.1, R=0.9, ENDBC=endbc)
                _, J0, J1 = model.eval_bc(u0, u1, spar, ijac=1)
                db = J0 @ S(u0, spar) @ va + J1 @ S(u1, spar) @ vb
                lin = (num.Ba(u0, par, 0.0) @ va + num.Bb(u1, par, 0.0) @ vb).real
                np.testing.assert_allclose(db[6:12], 0.0, atol=1e-12)   # orthonormality is kept
                np.testing.assert_allclose(np.r_[db[0:6], db[12:18]], lin, atol=1e-12)
    # rod_int: the integral condition and 17 conditions
    mi, ni = get_model("rod_int"), nums["rod_int"]
    u = random_state(rng)
    par = par_vector(mi, damping=0.3)
    _, Ju = mi.eval_ic(u, par, ijac=1)
    v = rng.normal(size=12)
    np.testing.assert_allclose(Ju @ S(u, par) @ v, ni.Q(u, par, 0.0).real @ v, atol=1e-13)


def test_damping_enters_as_the_viscoelastic_factor(nums):
    """M^t = (1 + damping lambda) m: the moment rows and moment BCs, and nothing else."""
    model, num = get_model("rod"), nums["rod"]
    rng = np.random.default_rng(11)
    u = random_state(rng)
    lam = 0.3 + 1.7j
    p0 = par_vector(model, omega=1.0, damping=0.0)
    p1 = par_vector(model, omega=1.0, damping=0.25)
    dE = num.E(u, p1, lam) - num.E(u, p0, lam)
    np.testing.assert_allclose(dE, np.diag([0] * 9 + [0.25 * lam] * 3), atol=1e-14)
    # L's damping terms: the rows of M' = ... hold -kappa^t x (M^t) with M^t = (1+gamma lam) m
    dL = num.L(u, p1, lam) - num.L(u, p0, lam)
    assert np.abs(dL[:9]).max() == 0.0 and np.abs(dL[9:, :9]).max() == 0.0
    assert np.abs(dL[9:, 9:]).max() > 0.0


# ------------------------------------------------------------------- (b) straight rod

def test_straight_rod_dispersion_relation_is_lin_eqs(lins):
    """det(sigma E - L) on the straight rod (T = omega = damping = 0) is the
    product of the dispersion relations of (lin_eqs): the coupled x-y bending,
    the torsion M3'' = (2 lambda^2 P / Gamma) M3 and the axial pair (z^t, F3^t)."""
    lin = lins["rod"]
    m = lin.model
    p = m.p
    straight = dict(zip(m.u, [0, 0, sympy.Symbol("s"), 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1]))
    pars = {p.omega: 0, p.T: 0, p.damping: 0}
    sig = sympy.Symbol("sigma")
    E = sum((LAM ** k * lin.E[k] for k in range(3)), sympy.zeros(12, 12)).xreplace(straight).xreplace(pars)
    L = sum((LAM ** k * lin.L[k] for k in range(3)), sympy.zeros(12, 12)).xreplace(straight).xreplace(pars)
    det = sympy.factor((sig * E - L).det(method="berkowitz"))
    B, P, R, G = p.B, p.P, p.R, p.Gamma
    bx = sig ** 4 - LAM ** 2 * P * sig ** 2 + LAM ** 2 / R
    by = sig ** 4 - LAM ** 2 * P * sig ** 2 + LAM ** 2
    paper = (bx * by + B ** 2 * sig ** 2 / R) * (sig ** 2 - 2 * LAM ** 2 * P / G) * sig ** 2
    ratio = sympy.simplify(det / paper)
    assert ratio.free_symbols <= {R, G} and ratio != 0


def _straight_evans(num, par, lam, problem="rod"):
    """det of the linear BVP on the straight untwisted rod (constant coefficients)."""
    u = exact.straight_state(np.array([0.5]), T=par[2]).ravel()
    u0 = exact.straight_state(np.array([0.0]), T=par[2]).ravel()
    u1 = exact.straight_state(np.array([1.0]), T=par[2]).ravel()
    A = num.A(u, par, lam)
    if problem == "rod":
        Phi = scipy.linalg.expm(A)
        return np.linalg.det(num.Ba(u0, par, lam) + num.Bb(u1, par, lam) @ Phi)
    aug = np.zeros((24, 24), dtype=complex)
    aug[:12, :12], aug[:12, 12:] = A, np.eye(12)
    big = scipy.linalg.expm(aug)
    Phi, intPhi = big[:12, :12], big[:12, 12:]       # Phi(1), int_0^1 Phi ds
    M = np.vstack([num.Ba(u0, par, lam) + num.Bb(u1, par, lam) @ Phi, num.Q(u, par, lam) @ intPhi])
    return np.linalg.det(M)


def _secant(fun, z0, z1, tol=1e-13, maxit=60):
    f0, f1 = fun(z0), fun(z1)
    for _ in range(maxit):
        if f1 == f0:
            break
        z2 = z1 - f1 * (z1 - z0) / (f1 - f0)
        z0, f0, z1 = z1, f1, z2
        f1 = fun(z1)
        if abs(z1 - z0) <= tol * max(1.0, abs(z1)):
            return z1
    raise AssertionError(f"secant did not converge near {z1}")


def test_unperturbed_spectrum_matches_section_5_2(nums):
    """T = omega = damping = B = 0, y(1) = 0: lambda = i mu with the closed forms."""
    num, model = nums["rod"], get_model("rod")
    P, R = 1e-3, 0.8
    par = par_vector(model, P=P, R=R, ENDBC=0)
    closed = list(exact.x_bending_frequencies(3, P=P, R=R)) + list(exact.y_bending_frequencies(3, P=P)) \
        + list(exact.torsion_frequencies(2, P=P))
    for mu in closed:
        root = _secant(lambda z: _straight_evans(num, par, z), 1j * mu * (1 + 1e-4), 1j * mu * (1 - 1e-4))
        assert abs(root - 1j * mu) <= 1e-9 * mu, (mu, root)


def _real_root_in_B(fun, lo, hi):
    return scipy.optimize.brentq(lambda B: fun(B).real, lo, hi, xtol=1e-13, rtol=1e-14)


@pytest.mark.parametrize("R", [1.0, 0.55])
def test_buckling_loads_at_lambda_zero(nums, R):
    num, model = nums["rod"], get_model("rod")
    for n in (1, 2):
        Bn = (n * math.pi) ** 3 * math.sqrt(R)
        D = lambda B: _straight_evans(num, par_vector(model, B=B, R=R, ENDBC=0), 0.0)
        assert abs(_real_root_in_B(D, 0.97 * Bn, 1.03 * Bn) - Bn) <= 1e-9 * Bn


def test_whirl_and_tension_buckling_formula_needs_a_regular_centring(nums):
    """Formula (B), B_n = (n pi)^3 + n pi T - omega^2/(n pi) + n pi omega^2 P, holds for the
    sliding end (LINBC = 2) and for rod_int's int y^t = 0; the pin y^t(1) = 0 moves it
    (rod-model.md: 28.43 at omega = 2, T = 0)."""
    model = get_model("rod")
    T, w, P = 1.5, 2.0, 1e-3
    for n in (1, 2):
        Bn = (n * math.pi) ** 3 + n * math.pi * T - w ** 2 / (n * math.pi) + n * math.pi * w ** 2 * P
        for problem, extra in (("rod", {"LINBC": 2}), ("rod_int", {})):
            D = lambda B: _straight_evans(nums[problem], par_vector(model, B=B, T=T, omega=w, P=P, **extra),
                                          0.0, problem)
            assert abs(_real_root_in_B(D, 0.95 * Bn, 1.05 * Bn) - Bn) <= 1e-9 * Bn
    D = lambda B: _straight_evans(nums["rod"], par_vector(model, B=B, omega=2.0, LINBC=0), 0.0)
    assert abs(_real_root_in_B(D, 27.0, 29.5) - 28.43) < 0.01


# ------------------------------------------------------------------- (b) Appendix A, term by term
# Appendix A as printed (an independent transcription, read as: (a x omega) . e for
# "(a x omega . e)", a x (omega x b) for "a x omega x b", and F_3 for the printed F_3
# without superscript in B4); ``fixes`` applies the one correction documented in
# docs/linearisation.md.

def _skew(a):
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])

def appendix_a(u, du, par, fixes=()):
    """Matrices as printed; 'fixes' names corrections to apply."""
    B, w, T, chi, P, R, G = par[:7]
    gam = par[8]
    x, y, z = u[0:3]
    F = u[3:6]; M = u[6:9]; D = u[9:18].reshape(3, 3)
    dF = du[3:6]; dM = du[6:9]
    K3 = G * (1 + R) / 2
    k = np.array([M[0], M[1] / R, M[2] / K3])
    d1, d2, d3 = D
    (d11, d12, d13), (d21, d22, d23), (d31, d32, d33) = D
    k1, k2, k3 = k
    F1, F2, F3 = F; M1, M2, M3 = M
    dF1, dF2, dF3 = dF; dM1, dM2, dM3 = dM
    B1 = np.array([[0, -k3, k2], [k3, 0, -k1], [-k2, k1, 0]])
    B2 = w**2 * np.array([[d11, d12, 0], [d21, d22, 0], [d31, d32, 0]])
    B3 = np.array([[0, F3, -F2], [-F3, 0, F1], [F2, -F1, 0]])
    F3b = F3  # 'F_3 kappa_3^0' printed without superscript: read as F_3^0
    t11 = d22*d11 - d21*d12
    B4 = np.array([
        [F2*k2 + F3*k3 - B*t11, dF3 - F1*k2, -dF2 - F1*k3],
        [-dF3 - F2*k1, F3b*k3 + F1*k1 - B*t11, dF1 - F2*k3],
        [dF2 - F3b*k1 - B*(d22*d31 - d21*d32), -dF1 - F3*k2 + B*(d12*d31 - d11*d32), F1*k1 + F2*k2]])
    B5 = D.copy()
    B6 = 2 * w * np.array([[d12, -d11, 0], [d22, -d21, 0], [d32, -d31, 0]])
    C1 = B1
    C2 = np.array([[0, M3, -M2], [-M3, 0, M1], [M2, -M1, 0]])
    om = np.array([0, 0, w])
    od = [om @ d1, om @ d2, om @ d3]
    c = lambda a, b, e: np.cross(a, om) @ e      # (a x omega) . e
    C3 = np.zeros((3, 3))
    C3[0, 0] = M3*k3 + M2*k2 - P*od[2]*c(d2, om, d1) - P*od[1]*c(d3, om, d1)
    C3[0, 1] = dM3 - M1*k2 - P*R*od[0]*c(d1, om, d3)
    C3[0, 2] = -dM2 - M1*k3 - F1 + P*R*od[0]*c(d1, om, d2) + P*od[0]*c(d2, om, d1)
    C3[1, 0] = -dM3 - M2*k1 + P*od[1]*c(d2, om, d3)
    C3[1, 1] = M3*k3 + M1*k1 + P*R*od[2]*c(d1, om, d2) + P*R*od[0]*c(d3, om, d2)
    C3[1, 2] = dM1 - M2*k3 - F2 - P*R*od[1]*c(d1, om, d2) - P*od[1]*c(d2, om, d1)
    C3[2, 0] = dM2 - M3*k1 + F1 - P*od[2]*c(d2, om, d3)
    C3[2, 1] = -dM1 - M3*k2 + F2 + P*R*od[2]*c(d1, om, d3)
    C3[2, 2] = M2*k2 + M1*k1 + P*(1-R)*od[1]*c(d1, om, d3) + P*(1-R)*od[0]*c(d2, om, d3)
    C4 = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 0]])
    C5 = P * np.diag([1, R, 1 + R])
    t = lambda a, b, e: np.cross(a, np.cross(om, b)) @ e    # (a x (omega x b)) . e
    C6 = 2 * P * np.array([
        [t(d2, d3, d1), 0, -t(d2, d1, d1)],
        [0, -R*t(d1, d3, d2), R*t(d1, d2, d2)],
        [t(d2, d3, d3), -R*t(d1, d3, d3), R*t(d1, d2, d3) - t(d2, d1, d3)]])
    D1 = -np.diag([1, R, K3])
    d2_21 = -R * k3 if "D2_21" in fixes else -k3
    D2 = np.array([[0, k3, -M2 - (1-R)*k2], [d2_21, 0, M1 - (1-R)*k1],
                   [M2 - k2*(R - K3), -M1 + k1*(1 - K3), 0]])
    D3 = gam * np.array([[0, -k3, k2], [R*k3, 0, -R*k1], [-K3*k2, K3*k1, 0]])
    D4 = -gam * D1
    return dict(B1=B1, B2=B2, B3=B3, B4=B4, B5=B5, B6=B6, C1=C1, C2=C2, C3=C3, C4=C4, C5=C5, C6=C6,
                D1=D1, D2=D2, D3=D3, D4=D4, k=k)


def paper_system(u, du, par, lam, **kw):
    """The paper's (per:lmomentum)-(per:tangent) in the variables v = (xt, alpha, Ft, m):
    rows of E v' = L v, returned as (Lx, La, LF, Lm) blocks for the F rows, M rows and alpha rows."""
    A = appendix_a(u, du, par, **kw)
    gam = par[8]
    K = -A["D1"]
    Kinv = np.linalg.inv(K)
        # constitutive (per:constitutive): M^t = -D1 a' - D2 a + lam D3 a + lam D4 a'
    # with M^t = (1 + gam lam) m:  a' = (-D1 + lam D4)^{-1} [(1+gam lam) m + (D2 - lam D3) a]
    W = np.linalg.inv(-A["D1"] + lam * A["D4"])
    a_m = W * (1 + gam * lam)
    a_a = W @ (A["D2"] - lam * A["D3"])
    D = u[9:18].reshape(3, 3)
    # F rows: Ft' = -B1 Ft - B2 xt - B3 a' - B4 a + lam^2 B5 xt + lam B6 xt
    F = dict(x=-A["B2"] + lam**2 * A["B5"] + lam * A["B6"], a=-A["B4"] - A["B3"] @ a_a,
             F=-A["B1"], m=-A["B3"] @ a_m)
    # M rows: (1+gam lam) m' = -C1 (1+gam lam) m - C2 a' - C3 a - C4 Ft + lam^2 C5 a + lam C6 a
    Mr = dict(x=np.zeros((3, 3)), a=-A["C3"] - A["C2"] @ a_a + lam**2 * A["C5"] + lam * A["C6"],
              F=-A["C4"], m=-(1 + gam * lam) * A["C1"] - A["C2"] @ a_m)
    # alpha rows
    Ar = dict(x=np.zeros((3, 3)), a=a_a, F=np.zeros((3, 3)), m=a_m)
    # tangent (per:tangent): xt' = alpha x d3 (alpha in d^0 components)
    X = dict(x=np.zeros((3, 3)), a=np.array([np.cross(D.T @ e, D[2]) for e in np.eye(3)]).T,
             F=np.zeros((3, 3)), m=np.zeros((3, 3)))
    return X, Ar, F, Mr


def _compare_with_appendix(nums, R, fixes):
    model, num = get_model("rod"), nums["rod"]
    rng = np.random.default_rng(1)
    worst = {}
    for _ in range(3):
        u = random_state(rng)
        par = par_vector(model, B=3.1, omega=1.7, T=0.4, P=0.13, R=R, Gamma=0.8, damping=0.3)
        lam = complex(rng.normal(), rng.normal())
        L = num.L(u, par, lam)
        X, Ar, F, M = paper_system(u, model.eval_f(u, par), par, lam, fixes=fixes)
        cols = {"x": slice(0, 3), "a": slice(3, 6), "F": slice(6, 9), "m": slice(9, 12)}
        for rname, rows, paper in (("x", slice(0, 3), X), ("alpha", slice(3, 6), Ar),
                                   ("F", slice(6, 9), F), ("M", slice(9, 12), M)):
            for c, sl in cols.items():
                d = np.abs(L[rows, sl] - paper[c])
                worst[(rname, c)] = max(worst.get((rname, c), 0.0), d.max())
    return worst


def test_appendix_a_with_its_one_typo_corrected(nums):
    """Every block of (per:lmomentum)-(per:tangent) agrees with the derived system
    (R != 1, whirl, damping, complex lambda) once D2[2,1] = -kappa_3 is read -R kappa_3."""
    worst = _compare_with_appendix(nums, 0.6, fixes=("D2_21",))
    assert max(worst.values()) < 1e-12, worst


def test_appendix_a_as_printed_differs_only_through_D2_21(nums):
    worst = _compare_with_appendix(nums, 0.6, fixes=())
    bad = {k for k, v in worst.items() if v > 1e-12}
    # D2[2,1] enters alpha' = K^{-1} m - kappa x alpha, hence the alpha column of every row
    # that uses alpha' (alpha, F and M rows)
    assert bad == {("alpha", "a"), ("F", "a"), ("M", "a")}
    # invisible for the isotropic rod: -kappa_3 = -R kappa_3 at R = 1
    assert max(_compare_with_appendix(nums, 1.0, fixes=()).values()) < 1e-12


def test_boundary_conditions_are_per_bc1_to_bc12(nums):
    """At an exact whirling helix (it satisfies the O(1) conditions), the linearised
    conditions span the same rows as (per:bc1)-(per:bc12); (per:bc12) is the LINBC = 1
    row divided by kappa_1^0(1), with kappa_1^t = m_1 (not M_1^t: they differ by 1 + gamma lambda)."""
    model, num = get_model("rod"), nums["rod"]
    h = exact.helix(1, 0.6, T=1.0, omega=2.0)
    u0, u1 = h.state(np.array([0.0])).ravel(), h.state(np.array([1.0])).ravel()
    lam, g = 0.4 + 2.3j, 0.05
    par = par_vector(model, B=h.B, omega=2.0, T=1.0, damping=g, ENDBC=1)
    Ba, Bb = num.Ba(u0, par, lam), num.Bb(u1, par, lam)
    idx = {n: i for i, n in enumerate(VNAMES)}

    def row(**coef):
        r = np.zeros(12, dtype=complex)
        for k, c in coef.items():
            r[idx[k]] = c
        return r

    d13, d33 = u0[11], u0[17]
    F1, F3 = u0[3], u0[5]
    paper0 = [row(alpha1=1), row(alpha3=1), row(xt=1),
              row(Ft1=d13, Ft3=d33, alpha2=d13 * F3 - d33 * F1),       # (eq:bc4)
              row(Ft2=1), row(m2=1 + g * lam)]                          # M_2^t = (1 + gamma lambda) m_2
    k1, D1 = u1[6], u1[9:18].reshape(3, 3)
    c33 = D1[2, 2]
    # d3^t . e3 = (alpha x d3^0) . e3 with alpha = sum alpha_j d_j^0
    d3t_e3 = {f"alpha{j + 1}": np.cross(D1[j], D1[2])[2] for j in range(3)}
    bc12 = row(yt=1, m1=(1 - c33 ** 2) / k1 ** 2, **{k: 2 / k1 * c33 * v for k, v in d3t_e3.items()})
    paper1 = [row(xt=1), row(zt=1), row(alpha1=1), row(alpha3=1), row(m2=1 + g * lam), bc12]

    def same_span(a, b):
        ra, rb = np.linalg.matrix_rank(a, 1e-10), np.linalg.matrix_rank(b, 1e-10)
        return ra == rb == np.linalg.matrix_rank(np.vstack([a, b]), 1e-10)

    assert same_span(Ba[:6], np.array(paper0)) and np.linalg.matrix_rank(Ba[:6], 1e-10) == 6
    assert same_span(Bb[6:11], np.array(paper1[:5]))
    assert same_span(Bb[6:], np.array(paper1))
    # (per:bc12) is the centring row divided by kappa_1^0(1)
    np.testing.assert_allclose(Bb[11] / k1, bc12, atol=1e-12)


# ------------------------------------------------------------------- (c) Hamiltonian symmetry

def _real_roots(fun, lo, hi, n=400):
    x = np.linspace(lo, hi, n)
    f = np.array([fun(t).real for t in x])
    return [scipy.optimize.brentq(lambda t: fun(t).real, x[i], x[i + 1], xtol=1e-14)
            for i in range(n - 1) if f[i] * f[i + 1] < 0]


def _whirling_straight_evans(nums, problem, linbc, damping):
    par = par_vector(get_model("rod"), B=60.0, omega=2.0, T=0.5, LINBC=linbc, damping=damping)
    return lambda lam: _straight_evans(nums[problem], par, lam, problem)


@pytest.mark.parametrize("linbc", [0, 2])
def test_undamped_whirling_spectrum_is_symmetric(nums, linbc):
    """Straight rod past BP1 with whirl (B = 60, omega = 2): real pairs +-lambda when
    undamped (pin and sliding end); damping breaks the symmetry (the test can fail)."""
    D = _whirling_straight_evans(nums, "rod", linbc, 0.0)
    plus = _real_roots(D, 0.05, 12.0)
    minus = _real_roots(lambda t: D(-t), 0.05, 12.0)
    assert plus and np.allclose(plus, minus, rtol=1e-9)
    D = _whirling_straight_evans(nums, "rod", linbc, 0.05)
    plus_d = _real_roots(D, 0.05, 12.0)
    minus_d = _real_roots(lambda t: D(-t), 0.05, 12.0)
    assert plus_d and not any(abs(m - plus_d[0]) <= 1e-3 * plus_d[0] for m in minus_d)


def test_integral_centring_is_not_a_dynamic_condition(nums):
    """rod_int's int y^t = 0 breaks the symmetry of the undamped whirling problem
    (docs/linearisation.md): its real eigenvalues are not +- pairs."""
    D = _whirling_straight_evans(nums, "rod_int", -1, 0.0)
    plus = _real_roots(D, 0.05, 12.0)
    minus = _real_roots(lambda t: D(-t), 0.05, 12.0)
    assert plus and minus
    assert not any(abs(m - q) <= 1e-3 * q for m in minus for q in plus)


def _helix_evans(num, h, par, lam):
    """Evans function on an exact helix: Phi' = A(s) Phi by DOP853 (rtol 1e-11)."""
    u0, u1 = h.state(np.array([0.0])).ravel(), h.state(np.array([1.0])).ravel()

    def rhs(s, y):
        return (num.A(h.state(np.array([s])).ravel(), par, lam) @ y.reshape(12, 12)).ravel()

    sol = scipy.integrate.solve_ivp(rhs, (0.0, 1.0), np.eye(12, dtype=complex).ravel(),
                                    method="DOP853", rtol=1e-11, atol=1e-13)
    return np.linalg.det(num.Ba(u0, par, lam) + num.Bb(u1, par, lam) @ sol.y[:, -1].reshape(12, 12))


@pytest.mark.slow
def test_whirling_helix_sliding_end_is_symmetric_centring_is_not(nums):
    """b1 helix at B = 35, omega = 2, gamma = 0 (exact, rod.exact): with the sliding end
    the eigenvalues found lie on the imaginary axis; with the linearised centring
    condition (per:bc12) an eigenvalue has Re > 0 and no partner -conj(lambda)."""
    model, num = get_model("rod"), nums["rod"]
    h = exact.helix_at_B(1, 35.0, omega=2.0)
    par = lambda linbc: par_vector(model, B=h.B, omega=2.0, ENDBC=1, LINBC=linbc)
    D = lambda z: _helix_evans(num, h, par(2), z)
    root = _secant(D, 4.3j, 4.31j + 0.01, tol=1e-10)
    assert abs(root.real) < 1e-8 and abs(root.imag - 4.3455) < 1e-3
    D = lambda z: _helix_evans(num, h, par(1), z)
    root = _secant(D, 0.69 + 3.58j, 0.7 + 3.59j, tol=1e-10)
    assert root.real > 0.5
    partner = _secant(D, -root.conjugate(), -root.conjugate() * 1.001, tol=1e-10)
    assert abs(partner - (-root.conjugate())) > 0.1
