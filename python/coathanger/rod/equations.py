"""Plain numpy evaluation of the rod equations and coat hanger boundary conditions.

This module is an *independent* reference implementation used for checks (the
exact helical solutions of :mod:`coathanger.rod.exact`, scipy's ``solve_bvp``
cross-checks, and comparisons with the engine's generated model).  It is not
the engine's model: that one is generated symbolically elsewhere.

Everything is dimensionless (Section 3 of the paper) and follows
``/work/shared/notes/rod-model.md`` literally.

State order (fixed across the project)::

    x, y, z, F1, F2, F3, M1, M2, M3,
    d11, d12, d13, d21, d22, d23, d31, d32, d33

``F_i`` and ``M_i`` are components in the director basis; ``d_ij`` is component
``j`` of director ``d_i`` in the rotating frame ``{e1, e2, e3}``.

Parameters (order of :data:`PARAM_NAMES`)::

    B, omega, T, chi, P, R, Gamma   (defaults 0, 0, 0, 0, 1e-3, 1, 1/1.3)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = [
    "STATE_NAMES",
    "PARAM_NAMES",
    "DEFAULTS",
    "NDIM",
    "BC_NAMES",
    "params_dict",
    "curvatures",
    "rhs",
    "boundary_residual",
    "integral_centring",
    "integral_centring_integrand",
]

STATE_NAMES = (
    "x", "y", "z",
    "F1", "F2", "F3",
    "M1", "M2", "M3",
    "d11", "d12", "d13",
    "d21", "d22", "d23",
    "d31", "d32", "d33",
)
NDIM = len(STATE_NAMES)

PARAM_NAMES = ("B", "omega", "T", "chi", "P", "R", "Gamma")
DEFAULTS = {
    "B": 0.0,
    "omega": 0.0,
    "T": 0.0,
    "chi": 0.0,
    "P": 1e-3,
    "R": 1.0,
    "Gamma": 1.0 / 1.3,
}

#: Names of the 18 boundary conditions, in the order returned by
#: :func:`boundary_residual`.
BC_NAMES = (
    "d1(0).v0",            # (BC36)
    "d3(0).v0",            # (BC37)
    "M(0).v0",             # (BC38)
    "F(0).v0",             # (BC39)
    "F(0).e3-T",           # (BC40)
    "x(0).(v0 x e3)",      # (BC41)
    "|d1(0)|^2-1",         # (et:orthonorm)
    "|d2(0)|^2-1",
    "|d3(0)|^2-1",
    "d1(0).d2(0)",
    "d1(0).d3(0)",
    "d2(0).d3(0)",
    "d1(1).v1",            # (BC42)  = d12(1)
    "d3(1).v1",            # (BC43)  = d32(1)
    "M(1).v1",             # (BC44)
    "x(1).(v1 x e3)",      # (BC46)  = x(1)
    "z(1)-1",              # (BC47)
    "endbc",               # 0: y(1); 1: k1 y(1) - (1 - d33^2); 2: F(1).e2
)


def params_dict(params=None, **overrides) -> dict:
    """Normalise parameters to a dict with all of :data:`PARAM_NAMES`.

    ``params`` may be ``None``, a mapping (missing keys take :data:`DEFAULTS`)
    or a sequence in the order of :data:`PARAM_NAMES` (a shorter sequence is
    padded with the defaults).  Keyword arguments override.
    """
    out = dict(DEFAULTS)
    if params is None:
        pass
    elif isinstance(params, Mapping):
        unknown = set(params) - set(PARAM_NAMES)
        if unknown:
            raise KeyError(f"unknown rod parameter(s) {sorted(unknown)}; "
                           f"expected a subset of {PARAM_NAMES}")
        out.update({k: float(v) for k, v in params.items()})
    elif isinstance(params, (Sequence, np.ndarray)):
        vals = list(np.asarray(params, dtype=float).ravel())
        if len(vals) > len(PARAM_NAMES):
            raise ValueError(f"at most {len(PARAM_NAMES)} parameters "
                             f"{PARAM_NAMES}, got {len(vals)}")
        out.update(dict(zip(PARAM_NAMES, vals)))
    else:
        raise TypeError("params must be None, a mapping or a sequence")
    unknown = set(overrides) - set(PARAM_NAMES)
    if unknown:
        raise KeyError(f"unknown rod parameter(s) {sorted(unknown)}")
    out.update({k: float(v) for k, v in overrides.items()})
    return out


def curvatures(u, R=1.0, Gamma=1.0 / 1.3):
    """Curvatures (k1, k2, k3) from the moments (stat:constitutive)."""
    u = np.asarray(u, dtype=float)
    return u[6], u[7] / R, 2.0 * u[8] / (Gamma * (1.0 + R))


def rhs(u, B, omega=0.0, T=0.0, chi=0.0, P=1e-3, R=1.0, Gamma=1.0 / 1.3):
    """Right-hand side u' = f(u) of the quasi-stationary (whirling) rod equations.

    ``u`` has shape (18,) or (18, n) (columns are states); the result has the
    same shape.  ``T`` and ``chi`` do not enter the ODE (they act through the
    boundary conditions) and are accepted for a uniform signature.

    Component equations exactly as in rod-model.md / the paper's
    (stat:forces1-3), (stat:moments1-3), (stat:tangent), (stat:twist).
    """
    u = np.asarray(u, dtype=float)
    if u.shape[0] != NDIM:
        raise ValueError(f"state must have leading dimension {NDIM}, got shape {u.shape}")
    x, y, z, F1, F2, F3, M1, M2, M3 = u[0:9]
    d11, d12, d13, d21, d22, d23, d31, d32, d33 = u[9:18]
    k1 = M1
    k2 = M2 / R
    k3 = 2.0 * M3 / (Gamma * (1.0 + R))
    w2 = omega * omega

    dF1 = F2 * k3 - F3 * k2 - B * (d32 * d11 - d31 * d12) - w2 * (x * d11 + y * d12)
    dF2 = F3 * k1 - F1 * k3 - B * (d32 * d21 - d31 * d22) - w2 * (x * d21 + y * d22)
    dF3 = F1 * k2 - F2 * k1 - w2 * (x * d31 + y * d32)

    dM1 = k3 * M2 - M2 * M3 / R + F2 + P * w2 * d23 * (d22 * d11 - d21 * d12)
    dM2 = -k3 * M1 + M1 * M3 - F1 + P * R * w2 * d13 * (d21 * d12 - d11 * d22)
    dM3 = (M2 * M1 / R - M1 * M2
           + P * R * w2 * d13 * (d12 * d31 - d11 * d32)
           + P * w2 * d23 * (d22 * d31 - d21 * d32))

    # d1' = k3 d2 - k2 d3,  d2' = k1 d3 - k3 d1,  d3' = k2 d1 - k1 d2
    dd11 = k3 * d21 - k2 * d31
    dd12 = k3 * d22 - k2 * d32
    dd13 = k3 * d23 - k2 * d33
    dd21 = k1 * d31 - k3 * d11
    dd22 = k1 * d32 - k3 * d12
    dd23 = k1 * d33 - k3 * d13
    dd31 = k2 * d11 - k1 * d21
    dd32 = k2 * d12 - k1 * d22
    dd33 = k2 * d13 - k1 * d23

    return np.array([
        d31, d32, d33,
        dF1, dF2, dF3,
        dM1, dM2, dM3,
        dd11, dd12, dd13,
        dd21, dd22, dd23,
        dd31, dd32, dd33,
    ])


def _support_axes(chi):
    """v0 = e2 turned by -chi about e3 = (sin chi, cos chi, 0); v1 = e2."""
    v0 = np.array([np.sin(chi), np.cos(chi), 0.0])
    v1 = np.array([0.0, 1.0, 0.0])
    return v0, v1


def boundary_residual(u0, u1, params=None, endbc=1):
    """The 18 coat hanger boundary conditions, residual form (zero when satisfied).

    Parameters
    ----------
    u0, u1 : array (18,)
        States at s = 0 and s = 1.
    params : mapping, sequence or None
        Rod parameters (see :func:`params_dict`); only ``T`` and ``chi`` enter
        (``R``, ``Gamma`` would enter through k1 = M1, which does not depend
        on them).
    endbc : {0, 1, 2}
        The 18th condition (at s = 1):
        0 -> ``y(1) = 0`` (straight branch / pinned on the axis);
        1 -> ``k1(1) y(1) - (1 - d33(1)^2) = 0`` (centring (eq:BC45a)/(eq:radius)
        without the division, k1 = M1);
        2 -> ``F(1).e2 = 0`` (the original sliding condition (BC45)).

    For general chi: ``v1 = e2``, ``v0 = (sin chi, cos chi, 0)``; ``M.v`` means
    ``(sum_i M_i d_i).v`` and likewise for F.  Order: see :data:`BC_NAMES`.
    """
    p = params_dict(params)
    u0 = np.asarray(u0, dtype=float)
    u1 = np.asarray(u1, dtype=float)
    if u0.shape[0] != NDIM or u1.shape[0] != NDIM:
        raise ValueError("u0 and u1 must have leading dimension 18")
    T, chi = p["T"], p["chi"]
    v0, v1 = _support_axes(chi)
    # v0 x e3 = (cos chi, -sin chi, 0); v1 x e3 = e1
    w0 = np.array([np.cos(chi), -np.sin(chi), 0.0])

    def frame(u):
        return u[9:12], u[12:15], u[15:18]

    def dot(a, b):
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]

    a1, a2, a3 = frame(u0)
    F0 = u0[3:6]
    M0 = u0[6:9]
    # director components of vectors along v0 and e3
    dv0 = [dot(a1, v0), dot(a2, v0), dot(a3, v0)]
    de3 = [a1[2], a2[2], a3[2]]
    res = [
        dv0[0],
        dv0[2],
        M0[0] * dv0[0] + M0[1] * dv0[1] + M0[2] * dv0[2],
        F0[0] * dv0[0] + F0[1] * dv0[1] + F0[2] * dv0[2],
        F0[0] * de3[0] + F0[1] * de3[1] + F0[2] * de3[2] - T,
        dot(u0[0:3], w0),
        dot(a1, a1) - 1.0,
        dot(a2, a2) - 1.0,
        dot(a3, a3) - 1.0,
        dot(a1, a2),
        dot(a1, a3),
        dot(a2, a3),
    ]

    b1, b2, b3 = frame(u1)
    F1v = u1[3:6]
    M1v = u1[6:9]
    dv1 = [dot(b1, v1), dot(b2, v1), dot(b3, v1)]  # = d12, d22, d32 at s = 1
    res += [
        dv1[0],
        dv1[2],
        M1v[0] * dv1[0] + M1v[1] * dv1[1] + M1v[2] * dv1[2],
        u1[0],
        u1[2] - 1.0,
    ]
    if endbc == 0:
        last = u1[1]
    elif endbc == 1:
        k1 = u1[6]
        last = k1 * u1[1] - (1.0 - u1[17] ** 2)
    elif endbc == 2:
        last = F1v[0] * dv1[0] + F1v[1] * dv1[1] + F1v[2] * dv1[2]
    else:
        raise ValueError(f"endbc must be 0 (y(1)=0), 1 (centring) or 2 (F(1).e2=0), got {endbc!r}")
    res.append(last)
    return np.array(res)


def integral_centring_integrand(u):
    """Integrand of the alternative centring condition: ``y`` (so that ∫ y ds = 0)."""
    u = np.asarray(u, dtype=float)
    return u[1]


def integral_centring(u_nodes, weights):
    """Quadrature of the alternative centring condition ``∫_0^1 y ds``.

    ``u_nodes`` has shape (18, m) (states at quadrature nodes on [0, 1]) and
    ``weights`` shape (m,) (quadrature weights on [0, 1]).  Zero for a helix
    centred on e3 with chi = 0.
    """
    u_nodes = np.asarray(u_nodes, dtype=float)
    weights = np.asarray(weights, dtype=float)
    if u_nodes.ndim != 2 or u_nodes.shape[0] != NDIM:
        raise ValueError("u_nodes must have shape (18, m)")
    if weights.shape != (u_nodes.shape[1],):
        raise ValueError("weights must have shape (m,) matching u_nodes")
    return float(np.dot(u_nodes[1], weights))
