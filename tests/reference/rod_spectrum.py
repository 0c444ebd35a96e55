r"""Independent reference spectra of the straight coat-hanger rod (test-only).

Written from the paper (Sections 2-5, Appendix B) and notes/rod-model.md only,
without reading the project's linearisation or spectrum code, so that it can
check them. numpy/scipy only.

Conventions
-----------
Dimensionless variables of the paper (Section 3): time in units of
1/omega_c, s in [0, 1]. Perturbations go as exp(lambda t) in the frame
rotating with the supports at rate omega about e3. Returned eigenvalues are
complex lambda with Im(lambda) >= 0 (the spectrum of the real problem is
closed under conjugation; of a conjugate pair only the member with
Im > 0 is returned, real eigenvalues are all returned), sorted by |lambda|
(ties by Re lambda). Undamped stable modes are lambda = i mu, mu > 0.

Linearisation about the straight rod (derivation)
-------------------------------------------------
Base state (chi = 0): x = s e3, d_i = e_i, M = 0, F = +T e3 (tension T > 0;
the paper's (trivial_sol) prints -T e3, which contradicts its BC
F(0).e3 = T, see the notes). Perturb d_i = e_i + alpha x e_i, x = s e3 + u,
F = T e3 + f, M = m, all perturbations as components on {e1, e2, e3}.

Kinematics: u' = alpha x e3 = (alpha2, -alpha1, 0), so x' = alpha2,
y' = -alpha1, z' = 0 (inextensible: z = 0 by z(1) = 0). Curvature:
kappa = alpha' (kappa^0 = 0), so kappa1 = -y'', kappa2 = x'', kappa3 = alpha3'.
Constitutive (Kelvin-Voigt, eq. constitutive): m = ((1 + gamma d/dt) kappa1,
R (1 + gamma d/dt) kappa2, Gamma (1+R)/2 (1 + gamma d/dt) kappa3). The
kappa_i are director components, so d/dt is the same in either frame.

Linear momentum (eq. lmomentum), rotating frame: d3 x e3 = (y', -x', 0),
omega x u_t = omega (-y_t, x_t, 0), omega x (omega x u) = -omega^2 (x, y, 0):
    f1' + B y' = x_tt - 2 omega y_t - omega^2 x,
    f2' - B x' = y_tt + 2 omega x_t - omega^2 y,     f3' = z_tt = 0.
Angular momentum (eq. amomentum): d3 x F = e3 x f + T (alpha x e3) x e3
= (-f2 + T y', f1 - T x', 0) + O(delta^2). The rotary-inertia side, with
d1 = e1 + alpha3 e2 - alpha2 e3 and d2 = e2 - alpha3 e1 + alpha1 e3:
d1 x d1_tt = (0, alpha2_tt, alpha3_tt), d2 x d2_tt = (alpha1_tt, 0,
alpha3_tt); the gyroscopic terms 2 d_i x (omega x d_i_t) are O(delta^2)
(omega x d1_t = -omega alpha3_t e1 is parallel to d1 to first order; likewise
d2); (omega.d1)(d1 x omega) = omega^2 alpha2 e2, (omega.d2)(d2 x omega) =
omega^2 alpha1 e1. (Cross-check: the inertial angular momentum of a
section, P(Omega + Omega3 d3) for R = 1, gives the same: its Coriolis and
spin parts cancel.) Hence
    m1' - f2 + T y' = P (alpha1_tt + omega^2 alpha1),
    m2' + f1 - T x' = P R (alpha2_tt + omega^2 alpha2),
    m3' = P (1 + R) alpha3_tt.
Eliminate f1 = P R (x'_tt + omega^2 x') - R (1 + gamma d_t) x''' + T x',
f2 = -(1 + gamma d_t) y''' + T y' + P (y'_tt + omega^2 y') and insert
exp(lambda t):
    R (1 + gamma lambda) x'''' - T x'' - P R (lambda^2 + omega^2) x''
        + (lambda^2 - omega^2) x - B y' - 2 omega lambda y = 0,
    (1 + gamma lambda) y'''' - T y'' - P (lambda^2 + omega^2) y''
        + (lambda^2 - omega^2) y + B x' + 2 omega lambda x = 0,
    (Gamma/2) (1 + gamma lambda) alpha3'' - P lambda^2 alpha3 = 0.
For omega = T = gamma = 0 the bending pair divided through is (lin_eqs) of
Section 5.1; torsion decouples for all B, T, omega (and R drops out of it).
Static helices u = x + i y = exp(i k s) (R = 1) need
B = k^3 + (T + P omega^2) k - omega^2 / k: formula (B) at k = n pi.

Boundary conditions (coat hanger, v0 = v1 = e2, linearised; the paper's (BCs)):
x(0) = 0 (x.e1 = 0), m.e2 = 0 -> x''(0) = x''(1) = 0, d3.e2 = 0 -> y'(0) =
y'(1) = 0, F(0).e2 = 0 -> y'''(0) = 0 (given y'(0) = 0), x(1) = 0,
d1.e2 = 0 -> alpha3(0) = alpha3(1) = 0. The last condition at s = 1 is
`end`:
  "pin":   y(1) = 0, the paper's choice on the straight branch (Section 6.1).
  "slide": F(1).e2 = 0 -> y'''(1) = 0, the original (BC45). For omega = 0
           it leaves the rigid translation along e2 as a double eigenvalue 0;
           for omega != 0 its static buckling loads are formula (B)'s.
With omega != 0 the pin moves the buckling loads off formula (B) (the
centred helix does not have y(1) = 0 and centrifugal forces feel the shift).

Discretisation: Chebyshev rectangular collocation (chebyshev.py), the
quadratic eigenvalue problem lambda^2 M + lambda C + K solved in companion
form by scipy.linalg.eig after scaling lambda (Fan, Lin & Van Dooren 2004).
"""

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq

from . import collocation as col

GAMMA_DEFAULT = 1.0 / 1.3  # 2G/E for Poisson 0.3
ENDS = ("pin", "slide")


# ---------------------------------------------------------------------------
# 1. Closed forms of Section 5.2 (T = gamma = omega = B = 0)
# ---------------------------------------------------------------------------

def x_bending_mu(n, P, R):
    """x-bending frequencies mu_n = n^2 pi^2 / sqrt(n^2 pi^2 P + 1/R) (sin a = 0)."""
    n = np.asarray(n, dtype=float)
    return (n * np.pi) ** 2 / np.sqrt((n * np.pi) ** 2 * P + 1.0 / R)


def torsion_mu(n, P, Gamma):
    """Torsional frequencies mu_n = n pi sqrt(Gamma / (2 P))."""
    return np.asarray(n, dtype=float) * np.pi * np.sqrt(Gamma / (2.0 * P))


def _y_characteristic(alpha, P):
    """(beta cos alpha sinh beta + alpha sin alpha cosh beta) / cosh beta at given alpha.

    With lambda = i mu the y equation has wavenumbers +-alpha, +-i beta with
    alpha^2 - beta^2 = mu^2 P and alpha beta = mu, hence
    mu = alpha^2 / sqrt(1 + P alpha^2), beta = alpha / sqrt(1 + P alpha^2):
    alpha parametrises mu monotonically. Dividing by cosh beta avoids overflow
    and keeps the zeros.
    """
    beta = alpha / np.sqrt(1.0 + P * alpha * alpha)
    return beta * np.cos(alpha) * np.tanh(beta) + alpha * np.sin(alpha)


def y_bending_mu(count, P):
    """The first `count` roots mu of beta cos alpha sinh beta + alpha sin alpha cosh beta = 0.

    Bracketed on a grid in alpha fine against the root spacing (~pi), then
    brentq to machine precision in alpha. The root alpha = 0 (mu = 0) is not
    an eigenvalue (y = 0 there) and is excluded.
    """
    roots = []
    step = 0.01
    a0 = 1e-3
    f0 = _y_characteristic(a0, P)
    while len(roots) < count:
        a1 = a0 + step
        f1 = _y_characteristic(a1, P)
        if f0 == 0.0:
            roots.append(a0)
        elif f0 * f1 < 0.0:
            roots.append(brentq(_y_characteristic, a0, a1, args=(P,), xtol=1e-15, rtol=1e-15, maxiter=200))
        a0, f0 = a1, f1
    alpha = np.array(roots[:count])
    return alpha ** 2 / np.sqrt(1.0 + P * alpha ** 2)


def unperturbed_eigenvalues(P=0.001, R=1.0, Gamma=GAMMA_DEFAULT, count=10):
    """Lowest `count` eigenvalues lambda = i mu of the unperturbed straight rod (Section 5.2).

    The three families (x-bending, y-bending, torsion) merged and sorted by mu.
    Returns (lambdas, families) with families[k] in {"x", "y", "torsion"}.
    """
    if count < 1:
        raise ValueError(f"count must be >= 1, got {count}")
    n = np.arange(1, count + 1)
    mu = np.concatenate([x_bending_mu(n, P, R), y_bending_mu(count, P), torsion_mu(n, P, Gamma)])
    fam = np.array(["x"] * count + ["y"] * count + ["torsion"] * count)
    order = np.argsort(mu, kind="stable")[:count]
    return 1j * mu[order], fam[order]


# ---------------------------------------------------------------------------
# 2. Straight rod with B, T, omega, gamma: collocation
# ---------------------------------------------------------------------------

def _check_params(P, R, Gamma, gamma, end, n):
    if end not in ENDS:
        raise ValueError(f"end must be one of {ENDS}, got {end!r}")
    if not (P > 0 and R > 0 and Gamma > 0):
        raise ValueError(f"P, R, Gamma must be positive, got P={P}, R={R}, Gamma={Gamma}")
    if gamma < 0:
        raise ValueError(f"gamma must be >= 0, got {gamma}")
    if n < 8:
        raise ValueError(f"n must be >= 8, got {n}")


def bending_system(B, T=0.0, omega=0.0, P=0.001, R=1.0, gamma=0.0, end="pin"):
    """E_k, L_k, G0, G1 of the bending pair as a first-order system (collocation.assemble).

    w = (x, x1, x2, x3, y, y1, y2, y3) with x1 = x', ..., and the rows
    R (1 + gamma l) x3' = T x2 + P R (l^2 + w^2) x2 - (l^2 - w^2) x + B y1 + 2 w l y,
    (1 + gamma l) y3' = T y2 + P (l^2 + w^2) y2 - (l^2 - w^2) y - B x1 - 2 w l x.
    """
    e0 = np.diag([1.0, 1.0, 1.0, R, 1.0, 1.0, 1.0, 1.0])
    e1 = gamma * np.diag([0.0, 0.0, 0.0, R, 0.0, 0.0, 0.0, 1.0])
    l0, l1, l2 = np.zeros((8, 8)), np.zeros((8, 8)), np.zeros((8, 8))
    for j in (0, 1, 2, 4, 5, 6):
        l0[j, j + 1] = 1.0
    l0[3, 2], l0[3, 0], l0[3, 5] = T + P * R * omega ** 2, omega ** 2, B
    l0[7, 6], l0[7, 4], l0[7, 1] = T + P * omega ** 2, omega ** 2, -B
    l1[3, 4], l1[7, 0] = 2.0 * omega, -2.0 * omega
    l2[3, 2], l2[3, 0] = P * R, -1.0
    l2[7, 6], l2[7, 4] = P, -1.0
    # rows: x(0), x2(0), y1(0), y3(0) | x(1), x2(1), y1(1), and y(1) (pin) or y3(1) (slide)
    g0, g1 = np.zeros((8, 8)), np.zeros((8, 8))
    for r, j in enumerate((0, 2, 5, 7)):
        g0[r, j] = 1.0
    for r, j in enumerate((0, 2, 5, 4 if end == "pin" else 7)):
        g1[4 + r, j] = 1.0
    return [e0, e1], [l0, l1, l2], g0, g1


def bending_matrices(B, T=0.0, omega=0.0, P=0.001, R=1.0, gamma=0.0, end="pin", n=48):
    """K, C, M (K + lambda C + lambda^2 M) of the collocated bending pair."""
    _check_params(P, R, 1.0, gamma, end, n)
    e, l, g0, g1 = bending_system(B, T, omega, P, R, gamma, end)
    return col.assemble(e, l, g0, g1, n)


def torsion_matrices(P=0.001, Gamma=GAMMA_DEFAULT, gamma=0.0, n=48):
    """K, C, M of (Gamma/2)(1 + gamma l) a'' = P l^2 a, a(0) = a(1) = 0, w = (a, a')."""
    e = [np.diag([1.0, 0.5 * Gamma]), np.diag([0.0, 0.5 * Gamma * gamma])]
    l = [np.array([[0.0, 1.0], [0.0, 0.0]]), None, np.array([[0.0, 0.0], [P, 0.0]])]
    g0 = np.array([[1.0, 0.0], [0.0, 0.0]])
    g1 = np.array([[0.0, 0.0], [1.0, 0.0]])
    return col.assemble(e, l, g0, g1, n)


def torsion_exact(count, P=0.001, Gamma=GAMMA_DEFAULT, gamma=0.0):
    """Roots (Im >= 0) of P lambda^2 + (Gamma/2) k^2 (1 + gamma lambda) = 0 for k = n pi, n = 1..count.

    Both roots of an overdamped (real) pair are returned, the upper one of a complex pair.
    """
    out = []
    for k in np.pi * np.arange(1, count + 1):
        b, c = 0.5 * Gamma * gamma * k * k, 0.5 * Gamma * k * k
        disc = complex(b * b - 4 * P * c)
        roots = [(-b + np.sqrt(disc)) / (2 * P), (-b - np.sqrt(disc)) / (2 * P)]
        out += roots if disc.real >= 0 else [r for r in roots if r.imag > 0]
    return np.array(out)


def _physical(lams, gamma, accumulation_radius):
    """Drop the Kelvin-Voigt accumulation disc |gamma lambda + 1| < accumulation_radius."""
    if gamma > 0:
        lams = lams[np.abs(gamma * lams + 1.0) >= accumulation_radius]
    return lams


def straight_rod_eigenvalues(B, T=0.0, omega=0.0, P=0.001, R=1.0, Gamma=GAMMA_DEFAULT, gamma=0.0,
                             count=10, end="pin", n=48, families=False, accumulation_radius=0.1):
    """Lowest `count` eigenvalues of the straight rod (Im >= 0, sorted by |lambda|).

    Bending (x, y coupled by B and omega) and torsion, each collocated on
    n + 1 Chebyshev points (n = 48: ~1e-13 relative for the lowest ten at
    moderate B, see the tests). With families=True also returns labels
    "bending" / "torsion".

    Damping: with gamma > 0 every mode of wavenumber k has one root tending
    to -1/gamma as k -> infinity ((1 + gamma l) k^4 + l^2 (1 + P k^2) ~ 0),
    so -1/gamma is an accumulation point and "lowest by |lambda|" is not
    defined near it; the roots with |gamma lambda + 1| < accumulation_radius
    are left out (they are also the ones a finite n cannot resolve).
    """
    _check_params(P, R, Gamma, gamma, end, n)
    found = []
    for fam, mats in (("bending", bending_matrices(B, T, omega, P, R, gamma, end, n)),
                      ("torsion", torsion_matrices(P, Gamma, gamma, n))):
        lam = _physical(col.quadratic_eigenvalues(*mats), gamma, accumulation_radius)
        found.append((fam, col.select_upper(lam, count)))
    lam = np.concatenate([l for _, l in found])
    fam = np.concatenate([[f] * l.size for f, l in found])
    order = col.modulus_order(lam)[:count]
    return (lam[order], fam[order]) if families else lam[order]


def straight_rod_lambda_squared(B, T=0.0, P=0.001, R=1.0, count=10, end="pin", n=48):
    """omega = gamma = 0: the bending problem is linear in lambda^2; its lowest `count` values.

    Generalised eigenproblem K v = -lambda^2 M v, sorted by |lambda^2|. For
    the pin end the operator is self-adjoint with M > 0, so every value is
    real; a simple zero at the buckling loads (no square-root sensitivity).
    """
    _check_params(P, R, 1.0, 0.0, end, n)
    K, _, M = bending_matrices(B, T, 0.0, P, R, 0.0, end, n)
    rows = np.linalg.norm(np.hstack([K, M]), axis=1)
    mu = sla.eig(K / rows[:, None], -M / rows[:, None], right=False)
    mu = mu[np.isfinite(mu)]
    return mu[np.argsort(np.abs(mu))][:count]


def static_buckling_loads(T=0.0, omega=0.0, P=0.001, R=1.0, count=4, end="pin", n=48):
    """Positive B at which lambda = 0 is an eigenvalue: K(B) = K0 + B K1 singular.

    K is affine in B, so these are the eigenvalues of the pencil (K0, -K1).
    With end="slide" and omega = 0 the rigid translation along e2 makes K(B)
    singular for every B, and the question has no answer.
    """
    if end == "slide" and omega == 0:
        raise ValueError("end='slide' with omega=0: K(B) is singular for every B (translation along e2)")
    k0, _, _ = bending_matrices(0.0, T, omega, P, R, 0.0, end, n)
    k1 = bending_matrices(1.0, T, omega, P, R, 0.0, end, n)[0] - k0
    bs = sla.eig(k0, -k1, right=False)
    bs = bs[np.isfinite(bs)]
    bs = bs[(np.abs(bs.imag) < 1e-8 * np.abs(bs)) & (bs.real > 0)].real
    return np.sort(bs)[:count]


def formula_B(n, T=0.0, omega=0.0, P=0.001):
    """Formula (B) of Appendix B (R = 1, chi = 0): (n pi)^3 + n pi T - omega^2/(n pi) + n pi omega^2 P."""
    k = np.pi * np.asarray(n, dtype=float)
    return k ** 3 + k * T - omega ** 2 / k + k * omega ** 2 * P
