r"""Independent reference for periodic orbits: shooting with the variational equations.

Written from the mathematics alone (no part of the project's engine or its
Python runner was read), so that it can check them. numpy/scipy only.

Problem
-------
An autonomous ODE u' = f(u, p), u in R^n, p a parameter vector, with its
Jacobian f_u = jac(u, p) (both Python callables returning arrays of shapes
(n,) and (n, n)). A periodic orbit is (x_0, T) with phi_T(x_0) = x_0,
T > 0, phi the flow.

Multiple shooting with K segments of length T/K: unknowns x_0 .. x_{K-1}
(the orbit at t_k = k T / K), T, and in continuation one parameter
p[ipar]. Equations

    phi_{T/K}(x_k) - x_{(k+1) mod K} = 0,      k = 0 .. K-1,
    (x_0 - u_ref) . f(u_ref) = 0                (Poincare phase condition),

plus one linear row in continuation (pseudo-arclength) or at a Hopf start
(the amplitude along the Hopf eigenvector). Newton's matrix uses the segment
matrices Phi_k = d phi_{T/K} / d x (x_k), from the variational equations
Phi' = f_u Phi, Phi(0) = I, integrated with the orbit; d phi / dT =
f(phi) / K; d phi / d p[ipar] from w' = f_u w + f_p, w(0) = 0, where f_p is
a central difference of f in p[ipar]. That difference only shapes Newton's
matrix (its rate), never the residual, so it does not limit the accuracy of
the solution. Integration: scipy's DOP853, rtol = atol = 1e-13 by default.

Floquet multipliers
-------------------
Eigenvalues of the monodromy M = Phi_{K-1} ... Phi_0. Forming M and calling
eigvals loses a multiplier once it is below about 1e-13 relative to the
largest (rounding in the product and in the eigensolver is absolute in
||M||). `periodic_qr_eigenvalues` never forms M: an orthogonal iteration
on the cyclic product (Phi_k Q_k = Q_{k+1} R_k, Q_K fed back as Q_0) gives
Q_0^T M Q_0 = (Q_0^T Q_K) R_{K-1} ... R_0, block upper triangular at
convergence; a 1x1 block's eigenvalue is a product of R diagonals (relatively
accurate, summed as logarithms), a block of multipliers of equal or close
modulus (a complex pair, +-mu) is the eigenvalue problem of the product of
its diagonal blocks. The trivial multiplier is deflated first, per factor:
in the basis [f(x_k)/|f(x_k)|, complement] each Phi_k is block upper
triangular up to its integration error, so the trivial multiplier (index 0,
its distance from 1 an accuracy check) is a product of scalars and the
others come from the periodic QR of the deflated (n-1) x (n-1) factors.
Every error is then relative to one factor's scale, so K segments with
moderate ||Phi_k|| resolve multipliers spanning many decades; single
shooting (K = 1) does not.

Special points on a branch (test functions, with mu_1 .. mu_{n-1} the
nontrivial multipliers): LP, dp/ds of the unit tangent; PD, Re prod (mu_i
+ 1); TR, Re prod_{i<j} (mu_i mu_j - 1), kept only where the pair at the zero
is complex with modulus 1; BP (a nontrivial multiplier through +1 while p
keeps its direction), Re prod (mu_i - 1). Each zero is located by Illinois
regula falsi in the arclength along the previous tangent, every trial point
corrected by Newton.
"""

from dataclasses import dataclass, field

import numpy as np
import scipy.integrate as si
import scipy.linalg as sla

EVENT_KINDS = ("LP", "PD", "TR", "BP")


class ConvergenceError(RuntimeError):
    """Newton's iteration did not converge."""


@dataclass
class Orbit:
    """A periodic orbit sampled at the starts of K shooting segments.

    Attributes
    ----------
    x : ndarray, shape (K, n)
        The orbit at t_k = k T / K, k = 0 .. K-1.
    T : float
        The period.
    p : ndarray, shape (npar,)
        The parameters.
    residual : float
        Max-norm of the shooting residual at the stored point.
    """

    x: np.ndarray
    T: float
    p: np.ndarray
    residual: float = np.nan

    @property
    def u0(self):
        """The orbit at t = 0, shape (n,)."""
        return self.x[0]


@dataclass
class BranchPoint:
    """A point of a branch: the orbit, its unit tangent, its multipliers."""

    orbit: Orbit
    tangent: np.ndarray
    multipliers: np.ndarray
    segment_matrices: list = field(repr=False, default_factory=list)


@dataclass
class SpecialPoint:
    """A located special point: kind in EVENT_KINDS, the branch point there."""

    kind: str
    point: BranchPoint


@dataclass
class Branch:
    """Output of `continue_orbits`: regular points and located special points.

    failed lists (kind, base point, h, message) for sign changes whose
    location did not converge.
    """

    points: list
    special: list
    ipar: int
    failed: list = field(default_factory=list)


# ---------------------------------------------------------------------------
# Flow and variational equations


def _check_period(T):
    if not np.isfinite(T) or T <= 0:
        raise ValueError(f"period T must be finite and > 0, got {T!r}")


def flow(f, jac, u0, t, p, *, ipar=None, rtol=1e-13, atol=1e-13, max_evals=200000):
    """Flow, its state derivative and (optionally) its parameter derivative.

    Parameters
    ----------
    f, jac : callable
        f(u, p) -> (n,), jac(u, p) -> (n, n).
    u0 : array_like, shape (n,)
    t : float
        Integration time (> 0).
    p : array_like, shape (npar,)
    ipar : int or None
        Index into p of the parameter whose derivative is wanted.
    rtol, atol : float
        DOP853 tolerances.
    max_evals : int
        ConvergenceError beyond this many right-hand-side evaluations (a
        Newton iterate far from the orbit can leave toward a blow-up).

    Returns
    -------
    u : ndarray, shape (n,)
        phi_t(u0).
    Phi : ndarray, shape (n, n)
        d phi_t / d u0.
    dp : ndarray, shape (n,) or None
        d phi_t / d p[ipar] (None when ipar is None).
    """
    u0 = np.asarray(u0, dtype=float)
    p = np.asarray(p, dtype=float)
    n = u0.size
    if ipar is not None:
        h = 1e-6 * (1.0 + abs(p[ipar]))
        pp, pm = p.copy(), p.copy()
        pp[ipar] += h
        pm[ipar] -= h

    calls = [0]

    def rhs(_t, y):
        calls[0] += 1
        if calls[0] > max_evals:
            raise ConvergenceError(f"integration needs more than {max_evals} evaluations")
        u = y[:n]
        a = np.asarray(jac(u, p), dtype=float)
        parts = [np.asarray(f(u, p), dtype=float), (a @ y[n:n + n * n].reshape(n, n)).ravel()]
        if ipar is not None:
            fp = (np.asarray(f(u, pp)) - np.asarray(f(u, pm))) / (2 * h)
            parts.append(a @ y[n + n * n:] + fp)
        return np.concatenate(parts)

    y0 = [u0, np.eye(n).ravel()] + ([np.zeros(n)] if ipar is not None else [])
    sol = si.solve_ivp(rhs, (0.0, float(t)), np.concatenate(y0), method="DOP853",
                       rtol=rtol, atol=atol)
    if not sol.success:
        raise ConvergenceError(f"integration failed: {sol.message}")
    y = sol.y[:, -1]
    return y[:n], y[n:n + n * n].reshape(n, n), (y[n + n * n:] if ipar is not None else None)


# ---------------------------------------------------------------------------
# Periodic QR for the multipliers


def periodic_qr_eigenvalues(mats, *, max_sweeps=600, tol=1e-13):
    """Eigenvalues of mats[K-1] @ ... @ mats[0] without forming the product.

    Parameters
    ----------
    mats : sequence of K arrays, shape (n, n)
    max_sweeps : int
        Upper bound on the orthogonal-iteration sweeps over the cycle.
    tol : float
        Lower-triangle entries of Q_0^T Q_K above tol join two Schur
        vectors into one block (equal or close moduli).

    Returns
    -------
    mu : ndarray, shape (n,), complex
        The eigenvalues by decreasing modulus.
    log_abs : ndarray, shape (n,)
        log |mu|, from sums of logarithms (exact where mu itself under- or
        overflows).
    """
    mats = [np.asarray(m, dtype=float) for m in mats]
    n = mats[0].shape[0]
    if any(m.shape != (n, n) for m in mats):
        raise ValueError("periodic_qr_eigenvalues: all matrices must be square of one size")
    if n == 0:
        return np.zeros(0, dtype=complex), np.zeros(0)
    q0, previous = np.eye(n), None
    for sweep in range(max_sweeps):
        q, rs = q0, []
        for m in mats:
            q, r = np.linalg.qr(m @ q)
            s = np.where(np.diag(r) < 0, -1.0, 1.0)
            q, r = q * s, r * s[:, None]
            rs.append(r)
        z = q0.T @ q
        if sweep % 20 == 19 or sweep == max_sweeps - 1:
            blocks = _blocks(z, tol)
            mu, log_abs = _block_eigenvalues(z, rs, blocks)
            if np.max(np.abs(np.tril(z, -1)), initial=0.0) < 1e-15:
                break
            if previous is not None and previous[0] == blocks and np.allclose(
                    previous[1], mu, rtol=1e-15, atol=0):
                break
            previous = (blocks, mu)
        q0 = q
    return mu, log_abs


def _blocks(z, tol):
    """Contiguous index blocks coupled by lower-triangle entries of z above tol."""
    n = z.shape[0]
    blocks, start, end = [], 0, 0
    for i in range(n):
        below = np.nonzero(np.abs(z[i + 1:, i]) > tol)[0]
        if below.size:
            end = max(end, i + 1 + below[-1])
        if i == end:
            blocks.append((start, end + 1))
            start = end = i + 1
    return blocks


def _block_eigenvalues(z, rs, blocks):
    mu, log_abs = [], []
    for a, b in blocks:
        if b - a == 1:
            d = np.array([r[a, a] for r in rs])
            la = np.sum(np.log(np.abs(d))) + np.log(abs(z[a, a]))
            sign = np.sign(z[a, a]) * np.prod(np.sign(d))
            mu.append(complex(sign * np.exp(la)))
            log_abs.append(la)
            continue
        prod, scale = np.eye(b - a), 0.0
        for r in rs:
            prod = r[a:b, a:b] @ prod
            s = np.linalg.norm(prod)
            prod, scale = prod / s, scale + np.log(s)
        ev = np.linalg.eigvals(z[a:b, a:b] @ prod)
        ev = ev[np.argsort(-np.abs(ev), kind="stable")]
        mu.extend(ev * np.exp(scale))
        log_abs.extend(np.log(np.abs(ev)) + scale)
    return np.array(mu, dtype=complex), np.array(log_abs)


# ---------------------------------------------------------------------------
# Shooting system and Newton


def _pack(orbit, ipar):
    z = [orbit.x.ravel(), [orbit.T]]
    if ipar is not None:
        z.append([orbit.p[ipar]])
    return np.concatenate(z)


def _unpack(z, shape, p, ipar):
    k, n = shape
    pv = np.array(p, dtype=float)
    if ipar is not None:
        pv[ipar] = z[k * n + 1]
    return z[:k * n].reshape(k, n), z[k * n], pv


def _shooting(f, jac, x, T, p, ipar, rtol, atol):
    """Residual (Kn,), its Jacobian (Kn, Kn+1[+1]) and the segment matrices."""
    _check_period(T)
    k, n = x.shape
    g = np.empty(k * n)
    a = np.zeros((k * n, k * n + 1 + (ipar is not None)))
    phis = []
    for j in range(k):
        end, phi, dp = flow(f, jac, x[j], T / k, p, ipar=ipar, rtol=rtol, atol=atol)
        rows = slice(j * n, (j + 1) * n)
        nxt = (j + 1) % k
        g[rows] = end - x[nxt]
        a[rows, j * n:(j + 1) * n] += phi
        a[rows, nxt * n:(nxt + 1) * n] -= np.eye(n)
        a[rows, k * n] = np.asarray(f(end, p)) / k
        if ipar is not None:
            a[rows, k * n + 1] = dp
        phis.append(phi)
    return g, a, phis


def _phase_row(f, u_ref, p, size):
    fr = np.asarray(f(u_ref, p), dtype=float)
    c = np.zeros(size)
    c[:fr.size] = fr
    return c, float(fr @ u_ref)


def _correct(f, jac, orbit, ipar, rows, *, rtol, atol, tol=1e-11, max_iter=15):
    """Newton on shooting + linear rows (C z = d); returns (orbit, Jacobian, Phis, iters).

    rows: list of (c, d). The returned Jacobian and segment matrices are
    evaluated at the returned point.
    """
    shape = orbit.x.shape
    z = _pack(orbit, ipar)
    c = np.array([r[0] for r in rows])
    d = np.array([r[1] for r in rows])
    last = np.inf
    for it in range(1, max_iter + 1):
        x, T, pv = _unpack(z, shape, orbit.p, ipar)
        g, a, _ = _shooting(f, jac, x, T, pv, ipar, rtol, atol)
        dz = np.linalg.solve(np.vstack([a, c]), -np.concatenate([g, c @ z - d]))
        z = z + dz
        step, scale = np.max(np.abs(dz)), 1.0 + np.max(np.abs(z))
        if not np.all(np.isfinite(z)) or (it > 2 and step > 4 * last and step > 1e-3 * scale):
            raise ConvergenceError(f"Newton diverges (step {step:.3e} after {last:.3e})")
        # converged, or stalled at the integration's noise floor (no longer halving)
        if step <= tol * scale or (step <= np.sqrt(tol) * scale and step > 0.5 * last):
            x, T, pv = _unpack(z, shape, orbit.p, ipar)
            g, a, phis = _shooting(f, jac, x, T, pv, ipar, rtol, atol)
            return Orbit(x.copy(), float(T), pv, float(np.max(np.abs(g)))), a, phis, it
        last = step
    raise ConvergenceError(f"Newton did not converge in {max_iter} iterations "
                           f"(last step {np.max(np.abs(dz)):.3e})")


def _initial_segments(f, jac, u_guess, T, p, segments, rtol, atol):
    x = [np.asarray(u_guess, dtype=float)]
    for _ in range(segments - 1):
        x.append(flow(f, jac, x[-1], T / segments, p, rtol=rtol, atol=atol)[0])
    return np.array(x)


def find_orbit(f, jac, u_guess, T_guess, p, *, segments=1, rtol=1e-13, atol=1e-13,
               tol=1e-11, max_iter=20):
    """Periodic orbit at fixed parameters by Newton on (multiple) shooting.

    Parameters
    ----------
    f, jac : callable
        f(u, p) -> (n,), jac(u, p) -> (n, n).
    u_guess : array_like, shape (n,) or (segments, n)
        A point near the orbit (the other segment starts are then found by
        integrating from it), or all segment starts.
    T_guess : float
        The period's guess (> 0).
    p : array_like, shape (npar,)
    segments : int
        K, the number of shooting segments.
    rtol, atol : float
        Integration tolerances.
    tol : float
        Newton stops when its step is below tol (1 + max |z|).
    max_iter : int

    Returns
    -------
    Orbit
        Its phase fixed by (x_0 - u_ref) . f(u_ref) = 0, u_ref the first row
        of the guess.
    """
    _check_period(T_guess)
    p = np.asarray(p, dtype=float)
    u_guess = np.asarray(u_guess, dtype=float)
    if u_guess.ndim == 1:
        x = _initial_segments(f, jac, u_guess, T_guess, p, segments, rtol, atol)
    else:
        x = u_guess
        if x.shape[0] != segments:
            raise ValueError(f"u_guess has {x.shape[0]} rows, expected segments={segments}")
    guess = Orbit(x, float(T_guess), p)
    row = _phase_row(f, x[0], p, x.size + 1)
    orb, _, _, _ = _correct(f, jac, guess, None, [row], rtol=rtol, atol=atol, tol=tol,
                            max_iter=max_iter)
    return orb


def floquet(f, jac, orbit, *, rtol=1e-13, atol=1e-13, segment_matrices=None):
    """Floquet multipliers of an orbit by the periodic QR of its segment matrices.

    Parameters
    ----------
    f, jac : callable
    orbit : Orbit
    rtol, atol : float
        Integration tolerances (unused when segment_matrices is given).
    segment_matrices : list of K arrays (n, n), optional
        Phi_k, if already integrated.

    Returns
    -------
    ndarray, shape (n,), complex
        mu[0] is the trivial multiplier (exactly 1 for an exact orbit; its
        distance from 1 measures the accuracy), then the others by
        decreasing modulus.
    """
    if segment_matrices is None:
        k = orbit.x.shape[0]
        segment_matrices = [flow(f, jac, xk, orbit.T / k, orbit.p, rtol=rtol, atol=atol)[1]
                            for xk in orbit.x]
    return _multipliers(f, orbit, segment_matrices)


def _multipliers(f, orbit, phis):
    """Trivial multiplier, then the periodic QR of the deflated segment matrices.

    In the basis [f_k / |f_k|, P_k] at node k (P_k an orthonormal complement,
    f_k = f(x_k)), Phi_k is [[alpha_k, b_k], [c_k, D_k]] with c_k = 0 up to
    the integration error (Phi_k f_k = f_{k+1} on the orbit). Dropping c_k
    is a perturbation of Phi_k of that size, never amplified by the other
    factors (holding f_0 as a Schur vector of the product would be: its
    drift grows with the largest multiplier). The trivial multiplier is
    prod alpha_k; the others are the eigenvalues of prod D_k.
    """
    k = len(phis)
    bases = []
    for xk in orbit.x:
        fk = np.asarray(f(xk, orbit.p), dtype=float)
        if not np.any(fk):
            raise ValueError("floquet: f vanishes at a node (an equilibrium, not an orbit)")
        b, r = np.linalg.qr(np.column_stack([fk, np.eye(fk.size)]))
        bases.append(b * np.where(np.diag(r)[0] < 0, -1.0, 1.0))
    alpha, deflated = [], []
    for j, phi in enumerate(phis):
        blk = bases[(j + 1) % k].T @ phi @ bases[j]
        alpha.append(blk[0, 0])
        deflated.append(blk[1:, 1:])
    rest = periodic_qr_eigenvalues(deflated)[0]
    return np.concatenate([[np.prod(alpha)], rest]).astype(complex)


def monodromy(segment_matrices):
    """The product Phi_{K-1} ... Phi_0, shape (n, n) (loses small multipliers, see module doc)."""
    m = np.eye(segment_matrices[0].shape[0])
    for phi in segment_matrices:
        m = phi @ m
    return m


# ---------------------------------------------------------------------------
# Equilibria and Hopf points


def _newton_fd(res, z, *, tol=1e-14, max_iter=30, h=1e-7):
    """Newton with a central-difference Jacobian (the residual is exact)."""
    for _ in range(max_iter):
        r = res(z)
        jm = np.empty((r.size, z.size))
        for i in range(z.size):
            e = np.zeros(z.size)
            e[i] = h * (1.0 + abs(z[i]))
            jm[:, i] = (res(z + e) - res(z - e)) / (2 * e[i])
        dz = np.linalg.solve(jm, -r)
        z = z + dz
        if np.max(np.abs(dz)) <= tol * (1.0 + np.max(np.abs(z))):
            return z
    raise ConvergenceError("Newton (finite-difference Jacobian) did not converge")


def hopf_point(f, jac, u_guess, p, ipar, *, omega_guess=None):
    """Hopf point of u' = f(u, p) in p[ipar], by Newton on the extended system.

    Unknowns u, p[ipar], omega, v = v_r + i v_i; equations f = 0,
    jac v = i omega v, and the normalisation l . v = 1 with l the guess's
    eigenvector (conjugated).

    Parameters
    ----------
    f, jac : callable
    u_guess : array_like, shape (n,)
    p : array_like, shape (npar,)
        Parameters, p[ipar] being the guess.
    ipar : int
    omega_guess : float, optional
        Picks the guess's eigenvalue pair (default: the pair nearest the
        imaginary axis).

    Returns
    -------
    u : ndarray, shape (n,)
    p : ndarray, shape (npar,)
    omega : float
        Im of the critical eigenvalue (> 0).
    v : ndarray, shape (n,), complex
        Eigenvector, jac v = i omega v.
    """
    u = np.asarray(u_guess, dtype=float)
    p = np.asarray(p, dtype=float).copy()
    n = u.size
    lam, vec = np.linalg.eig(jac(u, p))
    cand = np.nonzero(lam.imag > 1e-12)[0]
    if cand.size == 0:
        raise ValueError("hopf_point: the Jacobian at the guess has no complex pair")
    if omega_guess is None:
        i = cand[np.argmin(np.abs(lam[cand].real))]
    else:
        i = cand[np.argmin(np.abs(lam[cand].imag - omega_guess))]
    v0 = vec[:, i] / vec[np.argmax(np.abs(vec[:, i])), i]
    ell = np.conj(v0)

    def res(z):
        uu, pv, om = z[:n], p.copy(), z[n + 1]
        pv[ipar] = z[n]
        v = z[n + 2:2 * n + 2] + 1j * z[2 * n + 2:]
        a = jac(uu, pv)
        r = a @ v - 1j * om * v
        nv = ell @ v - 1.0
        return np.concatenate([f(uu, pv), r.real, r.imag, [nv.real, nv.imag]])

    z = _newton_fd(res, np.concatenate([u, [p[ipar], lam[i].imag], v0.real, v0.imag]))
    p[ipar] = z[n]
    return z[:n], p, float(z[n + 1]), z[n + 2:2 * n + 2] + 1j * z[2 * n + 2:]


def orbit_from_hopf(f, jac, u_hopf, p, ipar, omega, v, amplitude, *, segments=1,
                    rtol=1e-13, atol=1e-13):
    """The small orbit near a Hopf point, at a given amplitude, p[ipar] free.

    Guess u_H + a (Re v cos 2 pi t/T - Im v sin 2 pi t/T), T = 2 pi / omega,
    with v rotated so that Re v is orthogonal to Im v and scaled to |Re v| =
    1. Newton on shooting, the phase condition and (x_0 - u_H) . Re v = a.

    Parameters
    ----------
    f, jac : callable
    u_hopf : array_like, shape (n,)
    p : array_like, shape (npar,)
    ipar : int
    omega : float
    v : array_like, shape (n,), complex
        Hopf eigenvector.
    amplitude : float
    segments : int

    Returns
    -------
    Orbit
    """
    u_hopf = np.asarray(u_hopf, dtype=float)
    v = np.asarray(v, dtype=complex)
    # rotate v by exp(i theta) so that Re v . Im v = 0 (tan 2 theta = 2 b.c / (|c|^2 - |b|^2))
    b, c = v.real, v.imag
    theta = 0.5 * np.arctan2(-2 * (b @ c), (b @ b) - (c @ c))
    v = v * np.exp(1j * theta)
    v = v / np.linalg.norm(v.real)
    T = 2 * np.pi / omega
    t = np.arange(segments) / segments * 2 * np.pi
    x = u_hopf + amplitude * (np.outer(np.cos(t), v.real) - np.outer(np.sin(t), v.imag))
    guess = Orbit(x, T, np.asarray(p, dtype=float))
    size = x.size + 2
    phase = _phase_row(f, x[0], guess.p, size)
    amp = np.zeros(size)
    amp[:u_hopf.size] = v.real
    orb, _, _, _ = _correct(f, jac, guess, ipar, [phase, (amp, amplitude + v.real @ u_hopf)],
                            rtol=rtol, atol=atol)
    return orb


# ---------------------------------------------------------------------------
# Continuation and special points


def _tangent(a, phase_c, previous):
    """Unit null vector of [a; phase_c], oriented along `previous`."""
    _, _, vt = np.linalg.svd(np.vstack([a, phase_c]))
    t = vt[-1]
    return t if t @ previous >= 0 else -t


def _test_values(point):
    mu = point.multipliers[1:]
    tr = np.prod([mu[i] * mu[j] - 1 for i in range(mu.size) for j in range(i + 1, mu.size)])
    return {"LP": point.tangent[-1], "PD": np.prod(mu + 1).real,
            "TR": complex(tr).real, "BP": np.prod(mu - 1).real}


def _step(f, jac, base, h, ipar, rtol, atol):
    """Corrected point at pseudo-arclength h from base along base.tangent."""
    o = base.orbit
    z0 = _pack(o, ipar)
    shape = o.x.shape
    x, T, pv = _unpack(z0 + h * base.tangent, shape, o.p, ipar)
    phase = _phase_row(f, o.u0, o.p, z0.size)
    orb, a, phis, it = _correct(f, jac, Orbit(x, T, pv), ipar,
                                [phase, (base.tangent, base.tangent @ z0 + h)],
                                rtol=rtol, atol=atol)
    # tangent with its own phase row (delta x_0 orthogonal to f(x_0)), so that
    # tangents along the branch are comparable
    t = _tangent(a, _phase_row(f, orb.u0, orb.p, z0.size)[0], base.tangent)
    mu = _multipliers(f, orb, phis)
    return BranchPoint(orb, t, mu, phis), it


def start_point(f, jac, orbit, ipar, *, direction=1.0, tangent=None, rtol=1e-13, atol=1e-13):
    """A branch point at an orbit: its tangent (p[ipar] growing if direction > 0) and multipliers.

    Parameters
    ----------
    f, jac : callable
    orbit : Orbit
        A converged orbit.
    ipar : int
    direction : float
        Sign of dp/ds of the tangent, unless `tangent` is given.
    tangent : array_like, shape (K n + 2,), optional
        Initial direction (e.g. across a branch point), normalised here.

    Returns
    -------
    BranchPoint
    """
    g, a, phis = _shooting(f, jac, orbit.x, orbit.T, orbit.p, ipar, rtol, atol)
    size = orbit.x.size + 2
    phase = _phase_row(f, orbit.u0, orbit.p, size)
    if tangent is None:
        e = np.zeros(size)
        e[-1] = np.sign(direction) or 1.0
        t = _tangent(a, phase[0], e)
    else:
        t = np.asarray(tangent, dtype=float) / np.linalg.norm(tangent)
    mu = _multipliers(f, orbit, phis)
    return BranchPoint(orbit, t, mu, phis)


def locate(f, jac, base, kind, h_a, h_b, ipar, *, rtol=1e-13, atol=1e-13, h_tol=1e-13,
           max_iter=60):
    """Zero of a test function between arclengths h_a and h_b from `base`.

    Parameters
    ----------
    f, jac : callable
    base : BranchPoint
        Its orbit and tangent define the pseudo-arclength steps.
    kind : str or callable
        One of EVENT_KINDS, or a function of a BranchPoint returning a
        float (e.g. lambda q: q.orbit.p[0] - 0.15 for a given parameter).
    h_a, h_b : float
        Arclengths bracketing a sign change of the test function.
    ipar : int

    Returns
    -------
    BranchPoint
        The corrected point at the zero (Illinois regula falsi in h, stopped
        when the bracket is below h_tol (1 + |h_b - h_a|) or the test value
        is exactly 0).
    """
    test = kind if callable(kind) else (lambda q: _test_values(q)[kind])

    def value(h):
        pt, _ = _step(f, jac, base, h, ipar, rtol, atol) if h != 0 else (base, 0)
        return pt, test(pt)

    pa, fa = value(h_a)
    pb, fb = value(h_b)
    if np.sign(fa) == np.sign(fb):
        raise ValueError(f"locate: no sign change of {kind} between h={h_a} and h={h_b}")
    width = h_tol * (1.0 + abs(h_b - h_a))
    side = 0
    best = pa if abs(fa) < abs(fb) else pb
    for _ in range(max_iter):
        if abs(h_b - h_a) <= width:
            break
        h = h_b - fb * (h_b - h_a) / (fb - fa)
        if not (min(h_a, h_b) < h < max(h_a, h_b)):
            h = 0.5 * (h_a + h_b)
        pt, fh = value(h)
        best = pt
        if fh == 0:
            break
        if np.sign(fh) == np.sign(fb):
            h_b, fb = h, fh
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            h_a, fa = h, fh
            if side == 1:
                fb *= 0.5
            side = 1
    return best


def _classify(kind, point):
    """Whether a located zero is a genuine special point of this kind."""
    mu = point.multipliers[1:]
    if kind == "TR":
        cplx = mu[np.abs(mu.imag) > 1e-8]
        return cplx.size > 0 and np.min(np.abs(np.abs(cplx) - 1)) < 1e-6
    if kind == "PD":
        return np.min(np.abs(mu + 1)) < 1e-6
    return True


def continue_orbits(f, jac, start, ipar, *, ds, steps, ds_min=1e-6, ds_max=None,
                    p_range=(-np.inf, np.inf), T_max=np.inf, events=EVENT_KINDS,
                    min_cos=0.95, rtol=1e-13, atol=1e-13):
    """Pseudo-arclength continuation of periodic orbits in p[ipar].

    Parameters
    ----------
    f, jac : callable
    start : BranchPoint
        From `start_point` (its tangent gives the direction).
    ipar : int
    ds : float
        First step (> 0; the direction is the tangent's).
    steps : int
        Maximum number of steps.
    ds_min, ds_max : float
        Step bounds; a step is halved on Newton failure, grown by 1.5 after
        a fast convergence.
    p_range : (float, float)
        Stop once p[ipar] leaves it.
    T_max : float
        Stop once the period exceeds it.
    events : sequence of str
        Test functions to monitor (subset of EVENT_KINDS).
    min_cos : float
        A step is halved when the cosine between the old and new tangents
        is below this (the corrector would otherwise jump across folds).

    Returns
    -------
    Branch
        Arclength metric: Euclidean in (x_0 .. x_{K-1}, T, p[ipar]).
    """
    ds_max = ds_max or 10 * abs(ds)
    h = abs(ds)
    pts, special, failed = [start], [], []
    for _ in range(steps):
        base = pts[-1]
        try:
            new, it = _step(f, jac, base, h, ipar, rtol, atol)
            # a sharp turn of the tangent: the corrector may have jumped across a fold
            if new.tangent @ base.tangent < min_cos and h > ds_min:
                raise ConvergenceError("tangent turned too far")
        except (ConvergenceError, np.linalg.LinAlgError, ValueError):
            h *= 0.5
            if h < ds_min:
                break
            continue
        ta, tb = _test_values(base), _test_values(new)
        lp = False
        for kind in events:
            if kind == "BP" and lp:
                continue
            if np.sign(ta[kind]) != np.sign(tb[kind]) and ta[kind] != 0:
                try:
                    at = locate(f, jac, base, kind, 0.0, h, ipar, rtol=rtol, atol=atol)
                except ConvergenceError as err:
                    failed.append((kind, base, h, str(err)))
                    continue
                if kind == "BP":
                    # the null space is 2-D there: keep the branch's own direction
                    at.tangent = _project_on_null(f, jac, at, ipar, base.tangent, 2, rtol, atol)
                if _classify(kind, at) and not any(
                        sp.kind == kind and _same_point(sp.point, at) for sp in special):
                    special.append(SpecialPoint(kind, at))
                    lp = lp or kind == "LP"
        pts.append(new)
        pv, T = new.orbit.p[ipar], new.orbit.T
        if not (p_range[0] <= pv <= p_range[1]) or T > T_max:
            break
        if it <= 4:
            h = min(1.5 * h, ds_max)
    special.sort(key=lambda s: _arclength_index(pts, s))
    return Branch(pts, special, ipar, failed)


def distance(a, b, ipar):
    """Euclidean distance of two orbits (same K) in the unknowns (x_0 .. x_{K-1}, T, p[ipar])."""
    return float(np.linalg.norm(_pack(a, ipar) - _pack(b, ipar)))


def _same_point(a, b, tol=1e-8):
    """Two branch points at the same orbit (a zero found again from its other side)."""
    return (a.orbit.x.shape == b.orbit.x.shape
            and np.max(np.abs(_pack(a.orbit, None) - _pack(b.orbit, None))) < tol
            and np.max(np.abs(a.orbit.p - b.orbit.p)) < tol)


def _arclength_index(pts, sp):
    """Position of a special point along the branch (for ordering)."""
    z = _pack(sp.point.orbit, None)
    d = [np.linalg.norm(_pack(p.orbit, None) - z) if p.orbit.x.shape == sp.point.orbit.x.shape
         else np.inf for p in pts]
    return int(np.argmin(d))


def _null_space(f, jac, point, ipar, dim, rtol, atol):
    o = point.orbit
    _, a, _ = _shooting(f, jac, o.x, o.T, o.p, ipar, rtol, atol)
    phase = _phase_row(f, o.u0, o.p, o.x.size + 2)
    return np.linalg.svd(np.vstack([a, phase[0]]))[2][-dim:]


def _project_on_null(f, jac, point, ipar, v, dim, rtol, atol):
    null = _null_space(f, jac, point, ipar, dim, rtol, atol)
    w = null.T @ (null @ v)
    return w / np.linalg.norm(w)


def branch_switch_tangent(f, jac, point, ipar, *, rtol=1e-13, atol=1e-13):
    """Direction across a branch point of cycles (a nontrivial multiplier 1).

    The null space of the shooting Jacobian (with the phase row) is 2-D at a
    branch point; the direction returned spans it with point.tangent (which
    `continue_orbits` sets to the old branch's direction there) and is
    orthogonal to it.

    Parameters
    ----------
    point : BranchPoint
        A located BP.

    Returns
    -------
    ndarray, shape (K n + 2,)
    """
    null = _null_space(f, jac, point, ipar, 2, rtol, atol)
    t = point.tangent
    cand = [w - (w @ t) * t for w in null]
    w = max(cand, key=np.linalg.norm)
    return w / np.linalg.norm(w)


def period_doubled_start(f, jac, point, ipar, *, rtol=1e-13, atol=1e-13):
    """Start of the period-doubled family at a located PD.

    The orbit run twice (2K segments, period 2T) and, as initial tangent,
    the eigenvector w of the multiplier -1 carried along the first lap
    (Phi_{k-1} .. Phi_0 w at node k) and, negated by M w = -w, along the
    second; dT = dp = 0 to first order.

    Parameters
    ----------
    point : BranchPoint
        A located PD.

    Returns
    -------
    BranchPoint
        Of the doubled orbit, with that tangent (continue_orbits then steps
        onto the doubled family).
    """
    o = point.orbit
    phis = point.segment_matrices
    lam, vec = np.linalg.eig(monodromy(phis))
    w = vec[:, np.argmin(np.abs(lam + 1))].real
    nodes = [w]
    for phi in phis[:-1]:
        nodes.append(phi @ nodes[-1])
    dx = np.concatenate([np.ravel(nodes), -np.ravel(nodes), [0.0, 0.0]])
    doubled = Orbit(np.vstack([o.x, o.x]), 2 * o.T, o.p.copy())
    return start_point(f, jac, doubled, ipar, tangent=dx, rtol=rtol, atol=atol)


def orbit_measures(f, orbit, *, rtol=1e-13, atol=1e-13):
    """Phase-independent measures of an orbit: AUTO's L2 norm, extrema of each component.

    Parameters
    ----------
    f : callable
    orbit : Orbit

    Returns
    -------
    dict
        "l2_norm": sqrt((1/T) int_0^T |u|^2 dt) (AUTO's L2-NORM of a
        periodic solution, time scaled to [0, 1]); "max", "min": lists of
        length n, each component's extremes (at the zeros of f_i, located by
        the integrator's event search on its dense output).
    """
    n = orbit.u0.size

    def rhs(_t, y):
        return np.concatenate([f(y[:n], orbit.p), [y[:n] @ y[:n]]])

    events = [lambda _t, y, i=i: f(y[:n], orbit.p)[i] for i in range(n)]
    sol = si.solve_ivp(rhs, (0.0, orbit.T), np.concatenate([orbit.u0, [0.0]]), method="DOP853",
                       rtol=rtol, atol=atol, events=events)
    if not sol.success:
        raise ConvergenceError(f"integration failed: {sol.message}")
    out = {"l2_norm": float(np.sqrt(sol.y[n, -1] / orbit.T)), "max": [], "min": []}
    for i in range(n):
        vals = np.concatenate([sol.y_events[i][:, i], [orbit.u0[i]]])
        out["max"].append(float(vals.max()))
        out["min"].append(float(vals.min()))
    return out


def resample(f, jac, orbit, segments, *, rtol=1e-13, atol=1e-13):
    """The same orbit with another number of segments (nodes integrated from x_0)."""
    x = _initial_segments(f, jac, orbit.u0, orbit.T, orbit.p, segments, rtol, atol)
    return Orbit(x, orbit.T, orbit.p.copy())


def refine(f, jac, point, kind, ipar, *, segments, rtol, atol, delta=1e-4):
    """Relocate a special point with other segments and tolerances (an accuracy estimate).

    The point is resampled to `segments` nodes, its tangent recomputed (at
    a BP: the null direction of largest dp), and the zero of `kind`
    searched again in arclength [-delta, delta] around it.

    Returns
    -------
    BranchPoint
    """
    o = resample(f, jac, point.orbit, segments, rtol=rtol, atol=atol)
    base = start_point(f, jac, o, ipar, direction=np.sign(point.tangent[-1]) or 1.0,
                       rtol=rtol, atol=atol)
    if kind == "BP":
        # 2-D null space: step along its direction of largest dp (the branch
        # through a symmetry-breaking pitchfork has dp/ds = 0 on the other)
        e = np.zeros(base.tangent.size)
        e[-1] = 1.0
        base.tangent = _project_on_null(f, jac, base, ipar, e, 2, rtol, atol)
    for _ in range(3):
        try:
            return locate(f, jac, base, kind, -delta, delta, ipar, rtol=rtol, atol=atol)
        except ValueError:  # no sign change yet: a flat test function
            delta *= 10
    raise ValueError(f"refine: no sign change of {kind} within arclength {delta / 10:g}")
