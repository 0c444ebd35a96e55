"""The rod written out once more, for tests only: an independent numpy transcription.

This is the ONE test-side transcription of the rod (the package's only
definition is the sympy model coathanger.problems.rod, from which the engine's
Fortran is generated and which anything in the package evaluates through
Model.eval_f / eval_bc). It is written from the paper's vector equations, not
from the component forms of rod-model.md or problems/rod.py, so that
comparing the two checks the component algebra:

* (eq:lmomentum)-(eq:twist2) with the dotted terms zero, in the frame
  rotating with the supports (omega = omega e3, magnetic field along k = e3):

      F' + B d3 x e3 = omega x (omega x x),
      M' + d3 x F    = P [R (omega.d1)(d1 x omega) + (omega.d2)(d2 x omega)],
      x' = d3,   d_i' = kappa x d_i,

  with (eq:constitutive) at gamma = 0, M = k1 d1 + R k2 d2 + Gamma (1+R)/2 k3 d3.
  F and M are stored by their director components V_i = V.d_i, whose
  derivative is V_i' = V'.d_i + V.(kappa x d_i) = (V')_i - (kappa x V)_i
  (components in the right-handed orthonormal director basis);
* the coat hanger conditions (eq:BC36)-(eq:BC47) and (eq:et:orthonorm) with
  v0 = e2 turned by -chi about e3 = (sin chi, cos chi, 0), v1 = e2, and the
  18th condition in one of its three forms (0: y(1) = 0; 1: the centring
  (eq:BC45a)/(eq:radius) without the division, k1 y(1) = 1 - d33(1)^2;
  2: the sliding (eq:BC45), F(1).v1 = 0), in the paper's order with the
  18th condition last.

State order (the project's): x, y, z, F1, F2, F3, M1, M2, M3, d11..d13, d21..d23,
d31..d33, with d_ij the e_j component of d_i.
"""

import numpy as np

E3 = np.array([0.0, 0.0, 1.0])
GAMMA = 1.0 / 1.3


def _unpack(u):
    x = u[0:3]
    D = u[9:18].reshape(3, 3)       # rows d1, d2, d3 in {e1, e2, e3}
    return x, u[3:6], u[6:9], D


def curvatures(Md, R=1.0, Gamma=GAMMA):
    """(k1, k2, k3) from the director components of M, inverting (eq:constitutive)."""
    return np.array([Md[0], Md[1] / R, 2.0 * Md[2] / (Gamma * (1.0 + R))])


def rhs(u, B, omega=0.0, P=1e-3, R=1.0, Gamma=GAMMA):
    """u' for the state u, shape (18,) or (18, m) (columns are points)."""
    u = np.asarray(u, dtype=float)
    c = u.reshape(18, -1)
    m = c.shape[1]
    x, Fd, Md = c[0:3], c[3:6], c[6:9]
    D = c[9:18].reshape(3, 3, m)                        # D[i, j, k] = d_i . e_j at point k
    kd = curvatures(Md, R, Gamma)
    F = np.einsum("ijk,ik->jk", D, Fd)                  # lab-frame F and curvature vector
    kap = np.einsum("ijk,ik->jk", D, kd)
    w = np.broadcast_to((omega * E3)[:, None], (3, m))
    cross = lambda a, b: np.cross(a, b, axis=0)
    dF = -B * cross(D[2], np.broadcast_to(E3[:, None], (3, m))) + cross(w, cross(w, x))
    dM = -cross(D[2], F) + P * (R * np.sum(w * D[0], axis=0) * cross(D[0], w)
                                + np.sum(w * D[1], axis=0) * cross(D[1], w))
    out = np.empty_like(c)
    out[0:3] = D[2]
    out[3:6] = np.einsum("ijk,jk->ik", D, dF) - cross(kd, Fd)
    out[6:9] = np.einsum("ijk,jk->ik", D, dM) - cross(kd, Md)
    out[9:18] = np.array([cross(kap, D[i]) for i in range(3)]).reshape(9, m)
    return out.reshape(u.shape)


def boundary_residual(u0, u1, T=0.0, chi=0.0, endbc=1):
    """The 18 coat hanger conditions at (u(0), u(1)), zero when satisfied."""
    v0 = np.array([np.sin(chi), np.cos(chi), 0.0])
    v1 = np.array([0.0, 1.0, 0.0])
    x0, Fd0, Md0, D0 = _unpack(np.asarray(u0, dtype=float))
    x1, Fd1, Md1, D1 = _unpack(np.asarray(u1, dtype=float))
    F0, M0, F1, M1 = D0.T @ Fd0, D0.T @ Md0, D1.T @ Fd1, D1.T @ Md1
    if endbc == 0:
        last = x1 @ v1
    elif endbc == 1:
        last = Md1[0] * (x1 @ v1) - (1.0 - (D1[2] @ E3) ** 2)
    elif endbc == 2:
        last = F1 @ v1
    else:
        raise ValueError(f"endbc must be 0, 1 or 2, got {endbc!r}")
    return np.array([
        D0[0] @ v0, D0[2] @ v0, M0 @ v0, F0 @ v0, F0 @ E3 - T, x0 @ np.cross(v0, E3),
        D0[0] @ D0[0] - 1, D0[1] @ D0[1] - 1, D0[2] @ D0[2] - 1,
        D0[0] @ D0[1], D0[0] @ D0[2], D0[1] @ D0[2],
        D1[0] @ v1, D1[2] @ v1, M1 @ v1, x1 @ np.cross(v1, E3), x1 @ E3 - 1.0, last])


def integral_centring(u_nodes, weights):
    """Quadrature sum_j w_j y(s_j) of the alternative centring condition int_0^1 y ds."""
    return float(np.dot(np.asarray(u_nodes)[1], np.asarray(weights)))
