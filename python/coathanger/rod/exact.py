"""Exact results for the coat hanger rod (Appendix B and Sections 5.1-5.2), dimensionless.

A test oracle and a source of curves for the figures.  Derivations and every
disagreement with the printed paper are in ``docs/rod-exact.md``.

Conventions (as in the model coathanger.problems.rod): state order
``x, y, z, F1, F2, F3, M1, M2, M3, d11, ..., d33``; F and M in director
components; ``v1 = e2``, ``v0 = (sin chi, cos chi, 0)``; on the straight rod
``F = +T e3`` (the paper's (trivial_sol) prints ``-T e3``, a sign typo).

Helices (isotropic rod, R = 1).  With Euler angles (angles) of Appendix B,
theta constant, psi = psi0 + Omega s, phi = phi0 + nu s::

    Omega = n pi + chi,   nu = -n pi,   phi0 in {0, pi},   psi0 = pi/2 - chi - phi0
    r = sin(theta)/Omega,  kappa = |Omega| sin(theta),  kappa3 = nu + Omega cos(theta)
    B(theta) = (1 - Gamma) Omega^3 + (Gamma n pi Omega^2 + T Omega)/cos(theta)
               - omega^2/Omega + P omega^2 Omega

which for chi = 0 is (n pi)^3 ((1-Gamma) + Gamma/cos theta) + n pi T/cos theta
- omega^2/(n pi) + n pi omega^2 P, and at theta = 0 the buckling formula
(buckling) in dimensionless form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..problems.rod import DEFAULTS as _ROD_DEFAULTS

__all__ = [
    "GAMMA_DEFAULT",
    "branch_point",
    "helix_B",
    "Helix",
    "helix",
    "helix_at_B",
    "helix_at_curvature",
    "radius",
    "straight_state",
    "x_bending_frequencies",
    "torsion_frequencies",
    "y_bending_frequencies",
    "y_bending_characteristic",
]

# The defaults are the model's (coathanger.problems.rod, the one definition of the rod).
GAMMA_DEFAULT = _ROD_DEFAULTS["Gamma"]
P_DEFAULT = _ROD_DEFAULTS["P"]
PI = math.pi


# ---------------------------------------------------------------------------
# buckling loads
# ---------------------------------------------------------------------------

def _check_n(n, chi):
    if int(n) != n:
        raise ValueError(f"branch number n must be an integer, got {n!r}")
    n = int(n)
    if n == 0 and chi == 0:
        raise ValueError("n = 0 gives a helical branch only for chi != 0 "
                         "(with chi = 0 it is the straight rod itself)")
    return n


def branch_point(n, T=0.0, omega=0.0, chi=0.0, P=P_DEFAULT, R=1.0, Gamma=GAMMA_DEFAULT):
    """Critical load B_n of the straight rod (pitchfork to helical branch n).

    * ``chi = omega = T = 0``: (char_coat) ``B_n = (n pi)^3 sqrt(R)`` (any R).
    * otherwise (R = 1 only): dimensionless (buckling), with Omega = n pi + chi::

          B_n = Omega^3 - Gamma chi Omega^2 + T Omega - omega^2/Omega + omega^2 P Omega

      (for chi = 0 this is (B): (n pi)^3 + n pi T - omega^2/(n pi) + n pi omega^2 P).
      It holds for every integer n (n = 0 and negative n included when chi != 0),
      with the sliding end condition F(1).e2 = 0 (or, for chi = 0, any centring
      condition regular on the straight rod) -- see docs/rod-exact.md.

    Parameters
    ----------
    n : int
        Branch number.
    T : float, optional
        End tension (dimensionless).
    omega : float, optional
        Whirling speed.
    chi : float, optional
        Rotation of the supports (twist); 0 for untwisted supports.
    P : float, optional
        Rotary inertia parameter (default the model's).
    R : float, optional
        Bending stiffness ratio; the exact helices need R = 1.
    Gamma : float, optional
        Torsional stiffness parameter (default the model's).

    Returns
    -------
    float
        The load B_n.

    Raises
    ------
    ValueError
        n not an integer, n = 0 with chi = 0, Omega = 0, or R != 1 with any of
        T, omega, chi non-zero (no formula is known).
    """
    n = _check_n(n, chi)
    if R != 1.0:
        if T == 0 and omega == 0 and chi == 0:
            return (n * PI) ** 3 * math.sqrt(R)
        raise ValueError(
            "no closed-form branch point is known for an anisotropic rod (R != 1) "
            f"with T, omega or chi non-zero (got R={R}, T={T}, omega={omega}, chi={chi}); "
            "only B_n = (n pi)^3 sqrt(R) for T = omega = chi = 0 (char_coat)")
    Om = n * PI + chi
    if Om == 0:
        raise ValueError("Omega = n pi + chi = 0: no helical branch")
    return (Om ** 3 - Gamma * chi * Om ** 2 + T * Om
            - omega ** 2 / Om + omega ** 2 * P * Om)


def _coefficients(n, T, omega, chi, P, Gamma):
    """B(theta) = a + b / cos(theta)."""
    Om = n * PI + chi
    a = (1.0 - Gamma) * Om ** 3 - omega ** 2 / Om + P * omega ** 2 * Om
    b = Gamma * n * PI * Om ** 2 + T * Om
    return a, b


def helix_B(n, theta, T=0.0, omega=0.0, chi=0.0, P=P_DEFAULT, R=1.0, Gamma=GAMMA_DEFAULT):
    """Load B(theta) on helical branch n, from (equil_eq).

    ``B = (1-Gamma) Omega^3 + (Gamma n pi Omega^2 + T Omega)/cos(theta)
    - omega^2/Omega + P omega^2 Omega``, Omega = n pi + chi.

    Parameters
    ----------
    n : int
        Branch number.
    theta : float or array_like, shape (m,)
        Helix angle(s).
    T : float, optional
        End tension (dimensionless).
    omega : float, optional
        Whirling speed.
    chi : float, optional
        Rotation of the supports (twist); 0 for untwisted supports.
    P : float, optional
        Rotary inertia parameter (default the model's).
    R : float, optional
        Bending stiffness ratio; the exact helices need R = 1.
    Gamma : float, optional
        Torsional stiffness parameter (default the model's).

    Returns
    -------
    float or ndarray, shape (m,)
        B at each theta.

    Raises
    ------
    ValueError
        R != 1, or n invalid (see :func:`branch_point`).
    """
    _require_isotropic(R)
    n = _check_n(n, chi)
    a, b = _coefficients(n, T, omega, chi, P, Gamma)
    return a + b / np.cos(theta)


def _require_isotropic(R):
    if R != 1.0:
        raise ValueError(
            f"exact helices exist only for the isotropic rod R = 1 (got R={R}); "
            "Appendix B: for R != 1 the M3 balance forces phi = 0 or pi, hence nu = 0 "
            "and n = 0, Omega = chi")


# ---------------------------------------------------------------------------
# helices
# ---------------------------------------------------------------------------

def _frame(theta, psi, phi):
    """Directors (angles) and their partial derivatives w.r.t. psi and phi.

    Returns d (3, 3, m), d_psi (3, 3, m), d_phi (3, 3, m) with d[i, j] = d_{i+1, j+1}.
    """
    ct, st = math.cos(theta), math.sin(theta)
    cps, sps = np.cos(psi), np.sin(psi)
    cph, sph = np.cos(phi), np.sin(phi)
    z = np.zeros_like(psi)
    d1 = np.array([sph * cps + cph * ct * sps, sph * sps - cph * ct * cps, cph * st + z])
    d2 = np.array([cph * cps - sph * ct * sps, cph * sps + sph * ct * cps, -sph * st + z])
    d3 = np.array([-st * sps, st * cps, ct + z])
    d1_psi = np.array([-sph * sps + cph * ct * cps, sph * cps + cph * ct * sps, z])
    d2_psi = np.array([-cph * sps - sph * ct * cps, cph * cps - sph * ct * sps, z])
    d3_psi = np.array([-st * cps, -st * sps, z])
    d = np.array([d1, d2, d3])
    d_psi = np.array([d1_psi, d2_psi, d3_psi])
    d_phi = np.array([d2, -d1, np.zeros_like(d3)])   # d1_phi = d2, d2_phi = -d1
    return d, d_psi, d_phi


@dataclass(frozen=True)
class Helix:
    """Exact helical solution on branch n (isotropic rod R = 1).

    All quantities are dimensionless. Made by :func:`helix`, :func:`helix_at_B`
    or :func:`helix_at_curvature`.

    Attributes
    ----------
    n, theta, T, omega, chi, P, R, Gamma, sign : the inputs (sign = +1: phi(0) = 0,
        sign = -1: phi(0) = pi; the two halves of the pitchfork)
    Omega : psi' = n pi + chi (right-handed for Omega > 0)
    nu : phi' = -n pi
    psi0, phi0 : Euler angles at s = 0
    B : load on the branch at this theta
    r : sin(theta)/Omega, the axial radius of the helix (signed by handedness)
    kappa : total curvature |Omega| sin(theta) (kappa r = sin^2 theta for Omega > 0)
    kappa3 : twist nu + Omega cos(theta)
    M3 : Gamma (1+R)/2 kappa3 (constant)
    torque : end torque M(0).e3 = Omega sin^2 theta + M3 cos theta (constant along s)
    y1 : y(1), the signed slide r_1 of (eq:radius) = (1 - cos^2 theta)/kappa1(1)
    force_amplitude : A in F = (-A sin psi, A cos psi, T), A = (B + omega^2/Omega) r
    """

    n: int
    theta: float
    T: float
    omega: float
    chi: float
    P: float
    R: float
    Gamma: float
    sign: int
    Omega: float
    nu: float
    psi0: float
    phi0: float
    B: float
    r: float
    kappa: float
    kappa3: float
    M3: float
    torque: float
    y1: float
    force_amplitude: float

    # -- profiles ---------------------------------------------------------
    def angles(self, s):
        """Euler angles psi(s) = psi0 + Omega s and phi(s) = phi0 + nu s.

        Parameters
        ----------
        s : float or array_like, shape (m,)
            Arclength(s) in [0, 1].

        Returns
        -------
        psi, phi : float or ndarray, shape (m,)
        """
        s = np.asarray(s, dtype=float)
        return self.psi0 + self.Omega * s, self.phi0 + self.nu * s

    def state(self, s):
        """Full 18-component solution u(s).

        Parameters
        ----------
        s : float or array_like, shape (m,)
            Arclength(s) in [0, 1].

        Returns
        -------
        ndarray, shape (18, m)
            ``x, y, z, F1, F2, F3, M1, M2, M3, d11, ..., d33`` at each s.
        """
        return self._eval(s)[0]

    def solution(self, par, ntst, ncol, **header):
        """The helix at the collocation nodes of a uniform mesh, as a Solution of ``rod``.

        Parameters
        ----------
        par : array_like, shape (npar,)
            The parameters, in the rod's PARNAMES order.
        ntst, ncol : int
            Mesh intervals and collocation nodes per interval.
        **header
            Solution fields (label, ty, pt, problem); label, ty, pt default to 0.

        Returns
        -------
        coathanger.results.Solution
            ``u`` of shape (ntst * ncol + 1, 18).
        """
        from ..engine import node_coordinates
        from ..problems import rod as rod_model
        from ..results import Solution
        t = node_coordinates(np.linspace(0.0, 1.0, int(ntst) + 1), int(ncol))
        fields = {"label": 0, "ty": 0, "pt": 0, **header}
        return Solution(branch=1, ntst=int(ntst), ncol=int(ncol), t=t, u=self.state(t).T.copy(),
                        par=np.asarray(par, float), unames=dict(enumerate(rod_model.UNAMES, 1)),
                        parnames=dict(enumerate(rod_model.PARNAMES, 1)), **fields)

    def derivative(self, s):
        """Analytic derivative u'(s) of :meth:`state`.

        Parameters
        ----------
        s : float or array_like, shape (m,)
            Arclength(s) in [0, 1].

        Returns
        -------
        ndarray, shape (18, m)
        """
        return self._eval(s)[1]

    def _eval(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        psi, phi = self.angles(s)
        th = self.theta
        ct, st = math.cos(th), math.sin(th)
        Om, nu, A, r = self.Omega, self.nu, self.force_amplitude, self.r
        d, d_psi, d_phi = _frame(th, psi, phi)
        dd = Om * d_psi + nu * d_phi
        cps, sps = np.cos(psi), np.sin(psi)
        cph, sph = np.cos(phi), np.sin(phi)

        X = np.array([r * cps, r * sps, 1.0 + (s - 1.0) * ct])
        dX = d[2]
        Fv = np.array([-A * sps, A * cps, self.T + 0 * s])
        dFv = np.array([-A * Om * cps, -A * Om * sps, 0 * s])
        F = np.einsum("jm,ijm->im", Fv, d)
        dF = np.einsum("jm,ijm->im", dFv, d) + np.einsum("jm,ijm->im", Fv, dd)
        k1 = Om * st * cph
        k2 = -Om * st * sph
        M = np.array([k1, self.R * k2, self.M3 + 0 * s])
        dM = np.array([-Om * st * sph * nu, -self.R * Om * st * cph * nu, 0 * s])

        u = np.concatenate([X, F, M, d.reshape(9, -1)])
        du = np.concatenate([dX, dF, dM, dd.reshape(9, -1)])
        return u, du

    def curvature_components(self, s):
        """Curvatures (kappa1, kappa2, kappa3)(s) from (curvs).

        Parameters
        ----------
        s : float or array_like, shape (m,)
            Arclength(s) in [0, 1].

        Returns
        -------
        kappa1, kappa2, kappa3 : ndarray, shape (m,)
        """
        psi, phi = self.angles(s)
        st = math.sin(self.theta)
        return (self.Omega * st * np.cos(phi), -self.Omega * st * np.sin(phi),
                self.kappa3 + 0 * np.asarray(s, dtype=float))


def helix(n, theta, T=0.0, omega=0.0, chi=0.0, P=P_DEFAULT, R=1.0, Gamma=GAMMA_DEFAULT, sign=+1):
    """Exact helix on branch n with helix angle theta (d3.e3 = cos theta), R = 1.

    Parameters
    ----------
    n : int
        Branch number.
    theta : float
        Helix angle in [0, pi/2); theta = 0 is the (twisted, for chi != 0)
        straight rod at the branch point.
    T : float, optional
        End tension (dimensionless).
    omega : float, optional
        Whirling speed.
    chi : float, optional
        Rotation of the supports (twist); 0 for untwisted supports.
    P : float, optional
        Rotary inertia parameter (default the model's).
    R : float, optional
        Bending stiffness ratio; the exact helices need R = 1.
    Gamma : float, optional
        Torsional stiffness parameter (default the model's).
    sign : {+1, -1}, optional
        +1 for phi(0) = 0, -1 for phi(0) = pi (the two halves of the pitchfork).

    Returns
    -------
    Helix

    Raises
    ------
    ValueError
        theta outside [0, pi/2), sign not +-1, R != 1, or n invalid.
    """
    _require_isotropic(R)
    n = _check_n(n, chi)
    theta = float(theta)
    if not (0.0 <= theta < PI / 2):
        raise ValueError(f"helix angle theta must lie in [0, pi/2), got {theta}")
    if sign not in (1, -1):
        raise ValueError(f"sign must be +1 (phi(0)=0) or -1 (phi(0)=pi), got {sign!r}")
    Om = n * PI + chi
    nu = -n * PI
    phi0 = 0.0 if sign == 1 else PI
    psi0 = PI / 2 - chi - phi0
    ct, st = math.cos(theta), math.sin(theta)
    B = float(helix_B(n, theta, T, omega, chi, P, R, Gamma))
    r = st / Om
    kappa3 = nu + Om * ct
    M3 = Gamma * (1.0 + R) / 2.0 * kappa3
    torque = Om * st ** 2 + M3 * ct
    A = (B + omega ** 2 / Om) * r
    # y(1) = r sin(psi(1)), psi(1) = n pi + pi/2 - phi0
    y1 = r * math.sin(psi0 + Om)
    return Helix(n=n, theta=theta, T=float(T), omega=float(omega), chi=float(chi),
                 P=float(P), R=float(R), Gamma=float(Gamma), sign=int(sign),
                 Omega=Om, nu=nu, psi0=psi0, phi0=phi0, B=B, r=r,
                 kappa=abs(Om) * st, kappa3=kappa3, M3=M3, torque=torque,
                 y1=y1, force_amplitude=A)


def helix_at_B(n, B, T=0.0, omega=0.0, chi=0.0, P=P_DEFAULT, R=1.0, Gamma=GAMMA_DEFAULT, sign=+1):
    """Helix on branch n at load B (closed-form inversion of B(theta)).

    B(theta) = a + b/cos(theta), so cos(theta) = b/(B - a), which must lie in
    (0, 1].

    Parameters
    ----------
    n : int
        Branch number.
    B : float
        Load (magnetic field strength, dimensionless).
    T : float, optional
        End tension (dimensionless).
    omega : float, optional
        Whirling speed.
    chi : float, optional
        Rotation of the supports (twist); 0 for untwisted supports.
    P : float, optional
        Rotary inertia parameter (default the model's).
    R : float, optional
        Bending stiffness ratio; the exact helices need R = 1.
    Gamma : float, optional
        Torsional stiffness parameter (default the model's).
    sign : {+1, -1}, optional
        +1 for phi(0) = 0, -1 for phi(0) = pi (the two halves of the pitchfork).

    Returns
    -------
    Helix

    Raises
    ------
    ValueError
        B on the straight-rod side of the branch point (B < B_n when b > 0), a
        degenerate branch (b = 0), R != 1, or n invalid.
    """
    _require_isotropic(R)
    n = _check_n(n, chi)
    a, b = _coefficients(n, T, omega, chi, P, Gamma)
    Bn = a + b
    if b == 0:
        raise ValueError(f"branch {n} is degenerate (B(theta) = {a} for all theta)")
    c = b / (B - a) if B != a else math.inf
    if not (0.0 < c <= 1.0):
        side = "below" if b > 0 else "above"
        raise ValueError(
            f"no helix on branch n={n} at B={B}: B is {side} the branch point "
            f"B_{n} = {Bn:.6g} (B(theta) = {a:.6g} + {b:.6g}/cos(theta))")
    theta = math.acos(min(c, 1.0))
    return helix(n, theta, T, omega, chi, P, R, Gamma, sign)


def radius(n, B, T=0.0, omega=0.0, chi=0.0, P=P_DEFAULT, R=1.0, Gamma=GAMMA_DEFAULT):
    """Dimensionless helix radius r/L = sin(theta)/Omega on branch n at load B.

    Parameters
    ----------
    n : int
        Branch number.
    B : float
        Load.
    T : float, optional
        End tension (dimensionless).
    omega : float, optional
        Whirling speed.
    chi : float, optional
        Rotation of the supports (twist); 0 for untwisted supports.
    P : float, optional
        Rotary inertia parameter (default the model's).
    R : float, optional
        Bending stiffness ratio; the exact helices need R = 1.
    Gamma : float, optional
        Torsional stiffness parameter (default the model's).

    Returns
    -------
    float
        r/L, signed by the handedness of the helix.

    Raises
    ------
    ValueError
        B on the straight side of the branch point (see :func:`helix_at_B`).
    """
    return helix_at_B(n, B, T, omega, chi, P, R, Gamma).r


def helix_at_curvature(n, kappa, T=0.0, omega=0.0, chi=0.0, P=P_DEFAULT, R=1.0,
                       Gamma=GAMMA_DEFAULT, sign=+1):
    """Helix on branch n with total curvature kappa = |Omega| sin(theta) (Fig. 5).

    Parameters
    ----------
    n : int
        Branch number.
    kappa : float
        Total curvature, in [0, |n pi + chi|).
    T : float, optional
        End tension (dimensionless).
    omega : float, optional
        Whirling speed.
    chi : float, optional
        Rotation of the supports (twist); 0 for untwisted supports.
    P : float, optional
        Rotary inertia parameter (default the model's).
    R : float, optional
        Bending stiffness ratio; the exact helices need R = 1.
    Gamma : float, optional
        Torsional stiffness parameter (default the model's).
    sign : {+1, -1}, optional
        +1 for phi(0) = 0, -1 for phi(0) = pi (the two halves of the pitchfork).

    Returns
    -------
    Helix

    Raises
    ------
    ValueError
        kappa outside [0, |n pi + chi|), R != 1, or n invalid.
    """
    _require_isotropic(R)
    n = _check_n(n, chi)
    Om = abs(n * PI + chi)
    if not (0.0 <= kappa < Om):
        raise ValueError(f"curvature kappa={kappa} impossible on branch n={n}: "
                         f"kappa = |n pi + chi| sin(theta) < {Om:.6g}")
    return helix(n, math.asin(kappa / Om), T, omega, chi, P, R, Gamma, sign)


# ---------------------------------------------------------------------------
# straight rod
# ---------------------------------------------------------------------------

def straight_state(s, T=0.0, chi=0.0, omega=0.0, P=P_DEFAULT, R=1.0, Gamma=GAMMA_DEFAULT, B=0.0):
    """Straight (twisted for chi != 0) rod: a solution for every B and omega.

    x = y = 0, z = s, F = +T e3 (director components (0, 0, T)),
    M = (0, 0, Gamma (1+R)/2 chi) i.e. twist k3 = +chi, and directors
    d1 = (cos a, sin a, 0), d2 = (-sin a, cos a, 0), d3 = e3 with a = chi (s - 1),
    so that d2(0) = v0 = (sin chi, cos chi, 0) and d_i(1) = e_i.

    Parameters
    ----------
    s : float or array_like, shape (m,)
        Arclength(s) in [0, 1].
    T : float, optional
        End tension (dimensionless).
    omega : float, optional
        Whirling speed.
    chi : float, optional
        Rotation of the supports (twist); 0 for untwisted supports.
    P : float, optional
        Rotary inertia parameter (default the model's).
    R : float, optional
        Bending stiffness ratio; the exact helices need R = 1.
    Gamma : float, optional
        Torsional stiffness parameter (default the model's).
    B : float, optional
        Accepted, like omega and P, for a signature uniform with the helices;
        they do not change the straight rod.

    Returns
    -------
    ndarray, shape (18, m)
    """
    s = np.atleast_1d(np.asarray(s, dtype=float))
    zero = np.zeros_like(s)
    one = np.ones_like(s)
    a = chi * (s - 1.0)
    ca, sa = np.cos(a), np.sin(a)
    return np.array([
        zero, zero, s,
        zero, zero, T * one,
        zero, zero, Gamma * (1.0 + R) / 2.0 * chi * one,
        ca, sa, zero,
        -sa, ca, zero,
        zero, zero, one,
    ])


# ---------------------------------------------------------------------------
# spectrum of the unperturbed straight rod (Section 5.2), lambda = i mu
# ---------------------------------------------------------------------------

def x_bending_frequencies(nmax, P=P_DEFAULT, R=1.0):
    """Frequencies of x-bending of the straight rod (Section 5.2, sin a = 0).

    mu_n = n^2 pi^2 / sqrt(n^2 pi^2 P + 1/R), n = 1..nmax.

    Parameters
    ----------
    nmax : int
        Number of frequencies.
    P : float, optional
        Rotary inertia parameter.
    R : float, optional
        Bending stiffness ratio.

    Returns
    -------
    ndarray, shape (nmax,)
    """
    n = np.arange(1, int(nmax) + 1)
    return (n * PI) ** 2 / np.sqrt((n * PI) ** 2 * P + 1.0 / R)


def torsion_frequencies(nmax, P=P_DEFAULT, Gamma=GAMMA_DEFAULT):
    """Torsional frequencies of the straight rod, mu_n = n pi sqrt(Gamma/(2P)).

    Parameters
    ----------
    nmax : int
        Number of frequencies (n = 1..nmax); they do not depend on R.
    P : float, optional
        Rotary inertia parameter.
    Gamma : float, optional
        Torsional stiffness parameter.

    Returns
    -------
    ndarray, shape (nmax,)
    """
    n = np.arange(1, int(nmax) + 1)
    return n * PI * math.sqrt(Gamma / (2.0 * P))


def _alpha_beta(mu, P):
    """alpha, beta of Section 5.2 from mu and P (for the y equation, R does not enter)."""
    mu = float(mu)
    root = math.sqrt(mu ** 4 * P ** 2 + 4.0 * mu ** 2)
    alpha = math.sqrt(0.5 * mu ** 2 * P + 0.5 * root)
    beta = math.sqrt(max(0.5 * root - 0.5 * mu ** 2 * P, 0.0))
    return alpha, beta


def y_bending_characteristic(mu, P=P_DEFAULT):
    """Characteristic function of y-bending, divided by cosh(beta) > 0.

    (beta cos alpha sinh beta + alpha sin alpha cosh beta) / cosh beta: the same
    roots, without overflow.

    Parameters
    ----------
    mu : float
        Frequency (lambda = i mu).
    P : float, optional
        Rotary inertia parameter.

    Returns
    -------
    float
    """
    alpha, beta = _alpha_beta(mu, P)
    return beta * math.cos(alpha) * math.tanh(beta) + alpha * math.sin(alpha)


def y_bending_frequencies(nmax, P=P_DEFAULT):
    """First nmax positive roots mu of beta cos(alpha) sinh(beta) + alpha sin(alpha) cosh(beta) = 0.

    alpha, beta are the paper's functions of mu and P.  Brackets come from a
    scan uniform in alpha (step pi/16; mu(alpha) = alpha^2/sqrt(1 + P alpha^2) is
    increasing, and alpha beta = mu), each root then by brentq in mu.

    Parameters
    ----------
    nmax : int
        Number of roots.
    P : float, optional
        Rotary inertia parameter.

    Returns
    -------
    ndarray, shape (nmax,)
        The roots, increasing.

    Raises
    ------
    RuntimeError
        The scan passed alpha = 1e6 without finding nmax roots.
    """
    from scipy.optimize import brentq   # here: ~1 s of start-up, and the build's problem generator has no scipy
    nmax = int(nmax)
    roots = []
    step = PI / 16
    al_lo = step
    mu_of = lambda al: al * al / math.sqrt(1.0 + P * al * al)
    f_lo = y_bending_characteristic(mu_of(al_lo), P)
    while len(roots) < nmax:
        al_hi = al_lo + step
        mu_lo, mu_hi = mu_of(al_lo), mu_of(al_hi)
        f_hi = y_bending_characteristic(mu_hi, P)
        if f_lo == 0.0:
            roots.append(mu_lo)
        elif f_lo * f_hi < 0.0:
            roots.append(brentq(y_bending_characteristic, mu_lo, mu_hi, args=(P,),
                                xtol=1e-14, rtol=4 * np.finfo(float).eps, maxiter=200))
        al_lo, f_lo = al_hi, f_hi
        if al_lo > 1e6:  # pragma: no cover - safety net
            raise RuntimeError("y-bending root scan did not find enough roots")
    return np.array(roots[:nmax])
