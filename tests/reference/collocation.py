"""Polynomial eigenvalue problems of first-order linear BVPs by Chebyshev collocation.

Problem: find lambda and w(s) (m components, s in [0, 1]) with
    sum_k lambda^k E_k(s) w'(s) = sum_k lambda^k L_k(s) w(s),   k = 0, 1, 2,
    G0 w(0) + G1 w(1) = 0    (m rows, independent of lambda).
A first-order system needs only the first-derivative matrix, whose rounding
error grows like n^2 rather than the n^8 of a fourth-order collocation (which
lost the y-bending family to ~1e-7 at n = 48 in this module's first version).

Discretisation: w_j held at the n + 1 second-kind points; each equation
collocated at the n first-kind points (rectangular collocation, see
chebyshev.py); m boundary rows. The square matrices of
K + lambda C + lambda^2 M are returned, and `quadratic_eigenvalues` solves
them in companion form.
"""

import numpy as np
import scipy.linalg as sla

from . import chebyshev as cheb


def assemble(e_coeffs, l_coeffs, g0, g1, n):
    """K, C, M for E(lambda) w' = L(lambda) w with BCs g0 w(0) + g1 w(1) = 0.

    e_coeffs, l_coeffs: lists (index = power of lambda, length <= 3) of
    callables s -> array (len(s), m, m), or of constant (m, m) arrays, or None.
    g0, g1: (m, m) arrays. Unknowns ordered component-major: w_j(s_0..s_n).
    """
    g0, g1 = np.atleast_2d(g0), np.atleast_2d(g1)
    m = g0.shape[1]
    if g0.shape != (m, m) or g1.shape != (m, m):
        raise ValueError(f"boundary matrices must be ({m}, {m}), got {g0.shape} and {g1.shape}")
    sc = cheb.first_kind_points(n)
    q = cheb.interpolation_matrix(n, sc)
    qd = q @ cheb.differentiation_matrix(n)

    def values(coef):
        if coef is None:
            return np.zeros((n, m, m))
        if callable(coef):
            v = np.asarray(coef(sc))
        else:
            v = np.broadcast_to(np.asarray(coef), (n, m, m))
        if v.shape != (n, m, m):
            raise ValueError(f"coefficient has shape {v.shape}, expected ({n}, {m}, {m})")
        return v

    blocks = []
    for power in range(3):
        e = values(e_coeffs[power] if power < len(e_coeffs) else None)
        l = values(l_coeffs[power] if power < len(l_coeffs) else None)
        # row block i, column block j: diag(E_ij(s_k)) QD - diag(L_ij(s_k)) Q
        a = np.einsum("kij,kl->ikjl", e, qd) - np.einsum("kij,kl->ikjl", l, q)
        blocks.append(a.reshape(m * n, m * (n + 1)))
    bc = np.zeros((m, m * (n + 1)))
    for j in range(m):
        bc[:, j * (n + 1)] = g0[:, j]
        bc[:, j * (n + 1) + n] = g1[:, j]
    zero = np.zeros_like(bc)
    K = np.vstack([blocks[0], bc])
    C = np.vstack([blocks[1], zero])
    M = np.vstack([blocks[2], zero])
    return K, C, M


def quadratic_eigenvalues(K, C, M, vectors=False):
    """Finite eigenvalues of (K + lambda C + lambda^2 M) v = 0 via the companion pencil.

    Rows are scaled to unit norm (harmless for the eigenvalues; QZ's backward
    error is then relative row by row) and lambda = sigma nu with
    sigma = sqrt(|K| / |M|) balances the coefficients (Fan, Lin & Van Dooren
    2004). Infinite eigenvalues (boundary rows carry no inertia) are dropped.
    With vectors=True also returns the matching v (columns).
    """
    rows = np.linalg.norm(np.hstack([K, C, M]), axis=1)
    K, C, M = K / rows[:, None], C / rows[:, None], M / rows[:, None]
    nk, nm = np.linalg.norm(K), np.linalg.norm(M)
    sigma = np.sqrt(nk / nm) if nm > 0 else 1.0
    k, c, m = K, C * sigma, M * sigma ** 2
    size = K.shape[0]
    eye, zero = np.eye(size), np.zeros((size, size))
    a = np.block([[zero, eye], [-k, -c]])
    b = np.block([[eye, zero], [zero, m]])
    if vectors:
        (alpha, beta), v = sla.eig(a, b, homogeneous_eigvals=True)
    else:
        alpha, beta = sla.eig(a, b, right=False, homogeneous_eigvals=True)
    finite = np.abs(beta) > 1e-13 * np.abs(alpha)
    lam = sigma * alpha[finite] / beta[finite]
    return (lam, v[:size, finite]) if vectors else lam


def modulus_order(lams, rtol=1e-9):
    """Indices sorting by |lambda|; moduli equal to rtol (e.g. a real pair +-a) ordered by Re, then Im."""
    lams = np.asarray(lams, dtype=complex)
    order = list(np.argsort(np.abs(lams), kind="stable"))
    out, k = [], 0
    while k < len(order):
        j = k + 1
        base = abs(lams[order[k]])
        while j < len(order) and abs(lams[order[j]]) - base <= rtol * max(1.0, base):
            j += 1
        out += sorted(order[k:j], key=lambda i: (lams[i].real, lams[i].imag))
        k = j
    return np.array(out, dtype=int)


def select_upper(lams, count, rtol=1e-9):
    """Im >= 0 members sorted by |lambda| (modulus_order), near-real ones made real; the first `count`."""
    lams = np.asarray(lams, dtype=complex)
    near_real = np.abs(lams.imag) <= rtol * np.maximum(1.0, np.abs(lams))
    lams = np.where(near_real, lams.real + 0j, lams)
    keep = lams[(lams.imag > 0) | near_real]
    if keep.size < count:
        raise ValueError(f"only {keep.size} eigenvalues found, {count} asked: raise n")
    return keep[modulus_order(keep)[:count]]
