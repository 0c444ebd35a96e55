r"""Independent reference spectra of exact helices (and the straight rod) from the full PDE.

Test-only, numpy/scipy, written from the paper's nonlinear dynamic equations
(eqs lmomentum, amomentum, tangent, twist2, constitutive with gamma = 0) and
Appendix B, without the paper's Appendix A matrices or the project's code:
the linear operator is obtained numerically, by complex-step
differentiation of the nonlinear residual at each collocation point.

State (18, as in the notes): u = (x, y, z, F1, F2, F3, M1, M2, M3, d1, d2, d3),
F_i, M_i director components, d_i components on the rotating {e1, e2, e3}.
The PDE is written as the first-order system u' = f(u, u_t, u_tt):
    x' = d3, d_i' = kappa x d_i, kappa = M1 d1 + (M2/R) d2 + 2 M3/(Gamma(1+R)) d3,
    F_vec' = -B d3 x e3 + x_tt + 2 w x x_t + w x (w x x),
    M_vec' = -d3 x F_vec + P [R (d1 x d1_tt + 2 d1 x (w x d1_t) + (w.d1)(d1 x w))
                               + (d2 x d2_tt + 2 d2 x (w x d2_t) + (w.d2)(d2 x w))],
    F_i' = (F_vec' - kappa x F_vec).d_i, likewise M_i',
with w = omega e3. About a steady state u0(s), u = u0 + v exp(lambda t):
    v' = (J0 + lambda J1 + lambda^2 J2) v,  J_k = d f / d(d^k u / dt^k) at (u0, 0, 0).
Perturbations of the directors off the orthonormal set cannot occur: the
ODE keeps d_i.d_j constant in s exactly and the six orthonormality
conditions at s = 0 fix it, for every lambda.

Boundary conditions: the coat hanger ones (chi = 0, v0 = v1 = e2), the
18 of the notes, linearised by complex step as well. The last one at s = 1
is `end`:
  "centre": M1 y - (1 - d33^2) = 0 (eq. BC45a/radius without the division),
            the paper's condition on helical branches (its (per:bc12) is the
            linearisation). Degenerate on the straight rod.
  "pin":    y(1) held at its base value (y(1) = 0 on the straight rod: the
            paper's choice on the trivial branch).
  "slide":  F(1).e2 = 0, the original (BC45). With omega = 0 the rigid
            translation along e2 gives a double eigenvalue 0.

Base states: the straight rod (theta = 0) and the exact helices of Appendix B
(R = 1): Euler angles theta constant, psi = n pi s + psi0, phi = -n pi s + phi0,
phi0 = 0 (or pi), psi0 = pi/2 - phi0, r = sin(theta)/(n pi), and B(theta) of
the notes; the tests check that the residual and the BCs vanish on them.

Checks (tests/test_reference_spectrum.py)
-----------------------------------------
On the straight rod (pin or slide, any B, T, omega) this 18-component
linearisation reproduces rod_spectrum.py's beam reduction (torsion
included), which also checks the derivation there (no gyroscopic rotary
terms). On the twisted straight rod (kappa3 = pi, s-dependent directors) it
reproduces a separately derived beam reduction with the twisting-moment
coupling. The exact helices satisfy f and the 18 BCs to rounding; with
omega = gamma = 0 every lambda^2 comes out real (the problem is
conservative), b1 is stable and b2 has a real pair, as Section 6.1 says.
(A first version had d/ds with the wrong sign, which mirrors s -> 1 - s:
invisible for constant coefficients, it made the helix spectra
non-self-adjoint. The differentiation matrix now has its own test.)
"""

import numpy as np

from . import collocation as col

GAMMA_DEFAULT = 1.0 / 1.3
ENDS = ("centre", "pin", "slide")
E2 = np.array([0.0, 1.0, 0.0])
E3 = np.array([0.0, 0.0, 1.0])


def _dot(a, b):
    return np.sum(a * b, axis=-1)


def _split(u):
    return (u[..., 0:3], u[..., 3:6], u[..., 6:9], u[..., 9:12], u[..., 12:15], u[..., 15:18])


def rhs(u, ut, utt, B, omega=0.0, P=0.001, R=1.0, Gamma=GAMMA_DEFAULT):
    """f(u, u_t, u_tt) of u' = f: arrays (..., 18), complex allowed (no abs or conj)."""
    x, fc, mc, d1, d2, d3 = _split(u)
    xt, d1t, d2t = ut[..., 0:3], ut[..., 9:12], ut[..., 12:15]
    xtt, d1tt, d2tt = utt[..., 0:3], utt[..., 9:12], utt[..., 12:15]
    kc = (mc[..., 0], mc[..., 1] / R, 2.0 * mc[..., 2] / (Gamma * (1.0 + R)))
    kappa = kc[0][..., None] * d1 + kc[1][..., None] * d2 + kc[2][..., None] * d3
    F = fc[..., 0:1] * d1 + fc[..., 1:2] * d2 + fc[..., 2:3] * d3
    M = mc[..., 0:1] * d1 + mc[..., 1:2] * d2 + mc[..., 2:3] * d3
    w = omega * np.broadcast_to(E3, x.shape)
    dF = -B * np.cross(d3, np.broadcast_to(E3, x.shape)) + xtt + 2.0 * np.cross(w, xt) + np.cross(w, np.cross(w, x))

    def rotary(d, dt, dtt):
        return np.cross(d, dtt) + 2.0 * np.cross(d, np.cross(w, dt)) + _dot(w, d)[..., None] * np.cross(d, w)

    dM = -np.cross(d3, F) + P * (R * rotary(d1, d1t, d1tt) + rotary(d2, d2t, d2tt))
    gF, gM = dF - np.cross(kappa, F), dM - np.cross(kappa, M)
    out = [d3]
    out.append(np.stack([_dot(gF, d1), _dot(gF, d2), _dot(gF, d3)], axis=-1))
    out.append(np.stack([_dot(gM, d1), _dot(gM, d2), _dot(gM, d3)], axis=-1))
    out += [np.cross(kappa, d1), np.cross(kappa, d2), np.cross(kappa, d3)]
    return np.concatenate(out, axis=-1)


def boundary_residual(u0, u1, T=0.0, end="centre", y1_base=0.0):
    """The 18 coat-hanger conditions (chi = 0, v0 = v1 = e2); u0, u1 the states at s = 0, 1."""
    if end not in ENDS:
        raise ValueError(f"end must be one of {ENDS}, got {end!r}")

    def parts(u):
        x, fc, mc, d1, d2, d3 = _split(u)
        F = fc[0] * d1 + fc[1] * d2 + fc[2] * d3
        M = mc[0] * d1 + mc[1] * d2 + mc[2] * d3
        return x, F, M, mc, d1, d2, d3

    x, F, M, mc, d1, d2, d3 = parts(u0)
    r = [d1[1], d3[1], M[1], F[1], F[2] - T, x[0],
         _dot(d1, d1) - 1, _dot(d2, d2) - 1, _dot(d3, d3) - 1, _dot(d1, d2), _dot(d1, d3), _dot(d2, d3)]
    x, F, M, mc, d1, d2, d3 = parts(u1)
    r += [d1[1], d3[1], M[1], x[0], x[2] - 1.0]
    if end == "centre":
        r.append(mc[0] * x[1] - (1.0 - d3[2] ** 2))
    elif end == "pin":
        r.append(x[1] - y1_base)
    else:
        r.append(F[1])
    return np.array(r)


def helix_theta(B, n=1, T=0.0, omega=0.0, P=0.001, Gamma=GAMMA_DEFAULT):
    """Helix angle on branch n at load B (R = 1): B(theta) of the notes solved for cos(theta)."""
    k = n * np.pi
    c = (Gamma * k ** 3 + k * T) / (B - (1.0 - Gamma) * k ** 3 + omega ** 2 / k - k * omega ** 2 * P)
    if not 0.0 < c <= 1.0:
        raise ValueError(f"no helix on branch {n} at B={B} (cos theta = {c:.6g}); it starts at "
                         f"B = {k ** 3 + k * T - omega ** 2 / k + k * omega ** 2 * P:.6g}")
    return float(np.arccos(c))


def helix_state(s, theta, n=1, B=None, T=0.0, omega=0.0, phi0=0.0, Gamma=GAMMA_DEFAULT):
    """Exact helix of Appendix B (R = 1, chi = 0) at points s (complex s allowed): array (len(s), 18).

    theta = 0 gives the straight rod (then B is free; otherwise B enters only F).
    """
    s = np.asarray(s)
    k = n * np.pi
    psi, phi = k * s + (np.pi / 2 - phi0), -k * s + phi0
    st, ct = np.sin(theta), np.cos(theta)
    d1 = np.stack([np.sin(phi) * np.cos(psi) + np.cos(phi) * ct * np.sin(psi),
                   np.sin(phi) * np.sin(psi) - np.cos(phi) * ct * np.cos(psi),
                   np.cos(phi) * st * np.ones_like(psi)], axis=-1)
    d2 = np.stack([np.cos(phi) * np.cos(psi) - np.sin(phi) * ct * np.sin(psi),
                   np.cos(phi) * np.sin(psi) + np.sin(phi) * ct * np.cos(psi),
                   -np.sin(phi) * st * np.ones_like(psi)], axis=-1)
    d3 = np.stack([-st * np.sin(psi), st * np.cos(psi), ct * np.ones_like(psi)], axis=-1)
    r = st / k
    x = np.stack([r * np.cos(psi), r * np.sin(psi), 1.0 + (s - 1.0) * ct], axis=-1)
    Bv = 0.0 if B is None else B
    amp = Bv * r + r * omega ** 2 / k
    Fv = np.stack([-amp * np.sin(psi), amp * np.cos(psi), T * np.ones_like(psi)], axis=-1)
    kap = (k * st * np.cos(phi), -k * st * np.sin(phi), (-k + k * ct) * np.ones_like(psi))  # kappa3 = nu + Omega cos(theta)
    mc = np.stack([kap[0], kap[1], Gamma * kap[2]], axis=-1)  # R = 1: M3 = Gamma kappa3
    fc = np.stack([_dot(Fv, d1), _dot(Fv, d2), _dot(Fv, d3)], axis=-1)
    return np.concatenate([x, fc, mc, d1, d2, d3], axis=-1)


def straight_state(s, T=0.0):
    """The straight rod x = s e3, F = T e3, M = 0, d_i = e_i."""
    s = np.asarray(s, dtype=float)
    u = np.zeros(s.shape + (18,))
    u[..., 2] = s
    u[..., 5] = T
    u[..., 9], u[..., 13], u[..., 17] = 1.0, 1.0, 1.0
    return u


def _jacobians(u0, B, omega, P, R, Gamma, h=1e-30):
    """J0, J1, J2 at the rows of u0 (npts, 18) by complex step (f is polynomial: exact to rounding)."""
    npts = u0.shape[0]
    zero = np.zeros((npts, 18), dtype=complex)
    base = u0.astype(complex)
    jac = np.zeros((3, npts, 18, 18))
    for j in range(18):
        step = zero.copy()
        step[:, j] = 1j * h
        args = [(base + step, zero, zero), (base, step, zero), (base, zero, step)]
        for k, (u, ut, utt) in enumerate(args):
            jac[k, :, :, j] = rhs(u, ut, utt, B, omega, P, R, Gamma).imag / h
    return jac


def _bc_jacobians(u0, u1, T, end, h=1e-30):
    g0, g1 = np.zeros((18, 18)), np.zeros((18, 18))
    y1 = u1[1]
    for j in range(18):
        e = np.zeros(18, dtype=complex)
        e[j] = 1j * h
        g0[:, j] = boundary_residual(u0 + e, u1.astype(complex), T, end, y1).imag / h
        g1[:, j] = boundary_residual(u0.astype(complex), u1 + e, T, end, y1).imag / h
    return g0, g1


def linear_matrices(state, B, T=0.0, omega=0.0, P=0.001, R=1.0, Gamma=GAMMA_DEFAULT, end="centre", n=40):
    """K, C, M of the collocated linearisation about the steady state `state(s) -> (len(s), 18)`."""
    if end not in ENDS:
        raise ValueError(f"end must be one of {ENDS}, got {end!r}")
    ends = state(np.array([0.0, 1.0]))
    g0, g1 = _bc_jacobians(ends[0], ends[1], T, end)

    def coef(k):
        return lambda s: _jacobians(state(s), B, omega, P, R, Gamma)[k]

    return col.assemble([np.eye(18)], [coef(0), coef(1), coef(2)], g0, g1, n)


def spectrum(state, B, T=0.0, omega=0.0, P=0.001, R=1.0, Gamma=GAMMA_DEFAULT, end="centre", n=40, count=8):
    """Lowest `count` eigenvalues (Im >= 0, sorted by |lambda|) about `state`."""
    lam = col.quadratic_eigenvalues(*linear_matrices(state, B, T, omega, P, R, Gamma, end, n))
    return col.select_upper(lam, count)


def helix_eigenvalues(B, branch=1, T=0.0, omega=0.0, P=0.001, Gamma=GAMMA_DEFAULT, end="centre", n=40,
                      count=8, phi0=0.0):
    """Lowest eigenvalues on helical branch `branch` (R = 1) at load B."""
    theta = helix_theta(B, branch, T, omega, P, Gamma)

    def state(s):
        return helix_state(s, theta, branch, B, T, omega, phi0, Gamma)

    return spectrum(state, B, T, omega, P, 1.0, Gamma, end, n, count)


def straight_eigenvalues(B, T=0.0, omega=0.0, P=0.001, R=1.0, Gamma=GAMMA_DEFAULT, end="pin", n=40, count=8):
    """Lowest eigenvalues of the straight rod from the full 18-component linearisation."""
    if end == "centre":
        raise ValueError("end='centre' is degenerate on the straight rod: use 'pin' or 'slide'")
    return spectrum(lambda s: straight_state(s, T), B, T, omega, P, R, Gamma, end, n, count)
