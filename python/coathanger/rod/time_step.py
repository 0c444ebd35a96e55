"""One implicit-midpoint time step of the rod PDE, as a model with data (docs/dynamics.md).

The PDE in the rotating frame is the linearisation's (docs/linearisation.md)::

    u_s = rod.rhs(u, p, k=kappa) + inertia(u_t, u_tt),   M_i = K_i (kappa_i + damping kappa_i_t)

with rod.rhs, rod.py's boundary conditions and the linearisation's inertia
terms (translational, rotary, Coriolis) used as they are. The step's
unknowns are rod.py's 18 states at the midpoint t + dt/2; the data, at each
Gauss point and at the ends, are the values at t of

    xo, yo, zo       the position X
    vx, vy, vz       its velocity X_t
    do11 .. do33     the directors d_i
    wo1, wo2, wo3    the angular velocity w (e-frame): d_i_t = w x d_i
    ko1, ko2, ko3    the curvatures kappa

The midpoint rule gives the rates at t + dt/2 from the unknowns:
X_t = 2 (X - Xo)/dt, X_tt = 2 (X_t - V)/dt; d_i_t = 2 (d_i - do_i)/dt,
d_i_tt = 2 (d_i_t - wo x do_i)/dt; kappa = (M/K + c ko)/(1 + c) with
c = 2 damping/dt (the Kelvin-Voigt law at the midpoint). The data at
t + dt are 2 (midpoint) - (old) of each, the angular velocity's midpoint
value being w = 1/2 sum_i d_i x d_i_t. (Carrying the three components of w
rather than the nine of d_i_t leaves the rates no components off the
rotations, which nothing would hold in place.)

Parameters: rod.py's (slots 1-10), 11 ``dt`` and 12 ``inertia`` (1; 0
drops every time-derivative term, so that one "step" is a Newton solve of
the statics on the stepper's mesh: a start exactly at rest in the
discretisation). The last end condition is ENDBC's (rod.py: 0 pin y(1) = 0,
1 centring with the curvature kappa_1 of (eq:radius), 2 sliding), and 3 the
centring condition with rod.py's statics form k1 = M1 (as LINBC 3).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from ..problems import rod

__all__ = ["DATANAMES", "PARNAMES", "step_model", "ENDBC_CENTRE_M1", "rest_data", "mode_start", "at_rest"]

DATANAMES = (["xo", "yo", "zo", "vx", "vy", "vz"]
             + [f"do{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
             + ["wo1", "wo2", "wo3"]
             + ["ko1", "ko2", "ko3"])
PARNAMES = rod.PARNAMES + ["dt", "inertia"]
#: ENDBC value of the centring condition written with k1 = M1
ENDBC_CENTRE_M1 = 3


def _vec(xs):
    import sympy
    return sympy.Matrix(list(xs))


def _midpoint_rates(u, p, d):
    """(X_t, X_tt, [d_i], [d_i_t], [d_i_tt], kappa) at the midpoint from the unknowns and data."""
    dt = p.dt
    X = _vec([u.x, u.y, u.z])
    Xo, Vo = _vec(d[0:3]), _vec(d[3:6])
    frame = list(rod._frame(u))
    do = [_vec(d[6 + 3 * i: 9 + 3 * i]) for i in range(3)]
    wo = _vec(d[15:18])
    Xt = 2 * (X - Xo) / dt
    Xtt = 2 * (Xt - Vo) / dt
    dts = [2 * (frame[i] - do[i]) / dt for i in range(3)]
    dtts = [2 * (dts[i] - wo.cross(do[i])) / dt for i in range(3)]
    kappa = _curvature(u.M1, u.M2, u.M3, d[18:21], p)
    return Xt, Xtt, frame, dts, dtts, kappa


def _curvature(M1, M2, M3, ko, p):
    """The midpoint curvatures from the Kelvin-Voigt law (no rate term when inertia = 0)."""
    K = rod.stiffnesses(p)
    c = 2 * p.damping * p.inertia / p.dt
    return [(M / Ki + c * k) / (1 + c) for M, Ki, k in zip((M1, M2, M3), K, ko)]


def _f(u, p, d):
    from .linearisation import _inertia
    Xt, Xtt, frame, dts, dtts, kappa = _midpoint_rates(u, p, d)
    force, moment = _inertia(p, Xt, Xtt, frame, dts, dtts)
    f = list(rod.rhs(u, p, k=kappa))
    for k in range(3):
        f[3 + k] += p.inertia * frame[k].dot(force)
        f[6 + k] += p.inertia * frame[k].dot(moment)
    return f


def _bc(u0, u1, p, d0, d1):
    import sympy
    k1 = _curvature(u1.M1, u1.M2, u1.M3, [d1.ko1, d1.ko2, d1.ko3], p)[0]
    forms = [rod.end_condition(u1, p, e, k1=k1) for e in (rod.ENDBC_PIN, rod.ENDBC_CENTRE, rod.ENDBC_SLIDE)]
    forms.append(rod.end_condition(u1, p, rod.ENDBC_CENTRE))
    half = sympy.Rational(1, 2)
    sel = sympy.Piecewise((forms[0], p.ENDBC < half), (forms[1], p.ENDBC < 3 * half),
                          (forms[2], p.ENDBC < 5 * half), (forms[3], True))
    return rod._common_bcs(u0, u1, p) + [sel]


def _update(u, p, d):
    Xt, _, frame, dts, _, kappa = _midpoint_rates(u, p, d)
    X = [u.x, u.y, u.z]
    new = [2 * X[i] - d[i] for i in range(3)] + [2 * Xt[i] - d[3 + i] for i in range(3)]
    new += [2 * frame[i][j] - d[6 + 3 * i + j] for i in range(3) for j in range(3)]
    w = sum((frame[i].cross(dts[i]) for i in range(3)), _vec([0, 0, 0])) / 2
    new += [2 * w[j] - d[15 + j] for j in range(3)]
    new += [2 * kappa[i] - d[18 + i] for i in range(3)]
    return new


def step_model():
    """The rod's time-step model (18 states, 21 data, parameters PARNAMES)."""
    from ..symbolic import Model
    return Model("rod_step", unames=rod.UNAMES, datanames=DATANAMES, parnames=PARNAMES,
                 f=_f, bc=_bc, update=_update,
                 defaults={**rod.DEFAULTS, "dt": 0.01, "inertia": 1.0},
                 doc="one implicit midpoint step of the whirling rod PDE (rotating frame, Kelvin-Voigt damping)")


def rest_data(u, par):
    """Data (21, ...) of a rod at rest in the rotating frame with states u (18, ...).

    Positions and directors from u, zero rates, curvatures M/K (statics).
    """
    u = np.asarray(u, dtype=float)
    p = SimpleNamespace(R=float(par[PARNAMES.index("R")]), Gamma=float(par[PARNAMES.index("Gamma")]))
    K = np.array([float(k) for k in rod.stiffnesses(p)]).reshape((3,) + (1,) * (u.ndim - 1))
    zeros = np.zeros_like(u[0:3])
    return np.concatenate([u[0:3], zeros, u[9:18], zeros, u[6:9] / K])


def _perturbation_function():
    """numpy function (u (18, n), par (npar,), v (12, n) complex, lam) -> delta u (18, n) complex."""
    import sympy
    from .linearisation import state_perturbation
    m = step_model()
    v = sympy.symbols("v0:12")
    lam = sympy.Symbol("lam")
    du = state_perturbation(m.u, m.p, list(v), lam)
    pars = [m.p[m.parslots[k]] for k in sorted(m.parslots)]
    return sympy.lambdify([list(m.u), pars, list(v), lam], du, modules="numpy")


_PERTURBATION = []


def mode_start(u, ug, par, v, vg, lam, amplitude):
    """A start on the rod u plus amplitude Re(delta u e^{lam t}) at t = 0, for a mode v of the direct spectrum.

    Parameters
    ----------
    u : array (18, nnodes)
        The base state at the nodes (at rest in the rotating frame).
    ug : array (18, ncol, ntst)
        The base state at the Gauss points.
    par : array (npar,)
        Parameters (PARNAMES).
    v, vg : complex arrays (12, nnodes), (12, ncol, ntst)
        The eigenfunction (coathanger.rod.linearisation.VNAMES) at the nodes and Gauss points.
    lam : complex
        Its eigenvalue.
    amplitude : float

    Returns
    -------
    u1 : array (18, nnodes)
    data : array (21, ncol, ntst)
    data_ends : array (21, 2)
        The perturbed state and its data: positions and directors displaced,
        velocities Re(amplitude lam delta x), the angular velocity
        1/2 sum_i d_i x Re(amplitude lam delta d_i), curvatures M/K + Re(amplitude m/K).
    """
    if not _PERTURBATION:
        _PERTURBATION.append(_perturbation_function())
    f = _PERTURBATION[0]
    par = np.asarray(par, dtype=float)
    p = SimpleNamespace(R=float(par[PARNAMES.index("R")]), Gamma=float(par[PARNAMES.index("Gamma")]))
    K = np.array([float(k) for k in rod.stiffnesses(p)])

    def perturbed(base, vv):
        shape = base.shape[1:]
        b = base.reshape(18, -1)
        w = np.asarray(vv, dtype=complex).reshape(12, -1)
        du = np.array([np.broadcast_to(np.asarray(x, dtype=complex), (b.shape[1],))
                       for x in f(list(b), list(par), list(w), complex(lam))])
        state = b + amplitude * du.real
        d0 = [b[9 + 3 * i: 12 + 3 * i] for i in range(3)]
        rates = [amplitude * (lam * du[9 + 3 * i: 12 + 3 * i]).real for i in range(3)]
        omega = 0.5 * sum(np.cross(d0[i].T, rates[i].T).T for i in range(3))
        kappa = b[6:9] / K[:, None] + amplitude * (w[9:12] / K[:, None]).real
        data = np.concatenate([state[0:3], amplitude * (lam * du[0:3]).real, state[9:18], omega, kappa])
        return state.reshape((18,) + shape), data.reshape((21,) + shape)

    u1, _ = perturbed(np.asarray(u, float), v)
    _, data = perturbed(np.asarray(ug, float), vg)
    ends = np.asarray(u, float)[:, [0, -1]]
    _, data_ends = perturbed(ends, np.asarray(v)[:, [0, -1]])
    return u1, data, data_ends


def at_rest(problem, mesh, ncol, u, par):
    """A stepper at the discrete rest state nearest the rod u (18, nnodes).

    One step with inertia = 0 is the statics' Newton solve on this mesh and
    NCOL, so the start is at rest to Newton's tolerance in the discretisation.
    Returns (stepper, rest state (18, nnodes), rest state at the Gauss points
    (18, ncol, ntst)).
    """
    from ..dynamics import TimeStepper, gauss_values
    statics = TimeStepper(problem, mesh, ncol, par, "dt")
    statics.par[PARNAMES.index("inertia")] = 0.0
    ug, _, _ = gauss_values(mesh, ncol, u)
    statics.set_state(u, rest_data(ug, par), rest_data(np.asarray(u)[:, [0, -1]], par))
    statics.advance(float(par[PARNAMES.index("dt")]))
    rest = statics.umid.copy()
    ug, _, _ = gauss_values(mesh, ncol, rest)
    ts = TimeStepper(problem, mesh, ncol, par, "dt")
    ts.set_state(rest, rest_data(ug, par), rest_data(rest[:, [0, -1]], par))
    return ts, rest, ug
