"""One implicit-midpoint time step of the rod PDE, as a model with data (docs/dynamics.md).

The PDE in the rotating frame is the linearisation's (docs/linearisation.md)::

    u_s = rod.rhs(u, p, k=kappa) + inertia(u_t, u_tt),   M_i = K_i (kappa_i + damping kappa_i_t)

with rod.rhs, rod.py's boundary conditions and the linearisation's inertia
terms (translational, rotary, Coriolis) used as they are. The step's 24
unknowns (UNAMES) are rod.py's 18 states at the midpoint t + dt/2, the
velocity V at t + dt (``vn1..vn3``) and the impulse J of its projection
(``j1..j3``). The data, at each Gauss point and at the ends, are the values at t of

    xo, yo, zo       the position X
    vx, vy, vz       its velocity X_t
    do11 .. do33     the directors d_i
    wo1, wo2, wo3    the angular velocity w (e-frame): d_i_t = w x d_i
    ds11 .. ds33     the directors' s-derivatives (the old curvature is read from them)

The midpoint rule gives the rates at t + dt/2 from the unknowns:
X_t = 2 (X - Xo)/dt, X_tt = 2 (X_t - V)/dt; d_i_t = 2 (d_i - do_i)/dt,
d_i_tt = 2 (d_i_t - wo x do_i)/dt; kappa = (M/K + c ko)/(1 + c) with
c = 2 damping/dt (the Kelvin-Voigt law at the midpoint), ko the curvature
of the old directors. The rates at t + dt are the midpoint rule's
V* = 2 X_t - Vo, W* = 2 w_mid - wo (w_mid = 1/2 sum_i d_i x d_i_t)
projected, in the kinetic metric, on fields compatible with the directors
d3n = 2 d3 - do3 at t + dt:

    V' = W x d3n,   J' = (V* - V)/P,   W = W* + I'^-1 (J x d3n)   (I = P I' = P diag(1, R, 1 + R))

J is P^-1 times the force impulse that removes the incompatible part, the
end conditions the velocity forms of the kinematic ones and J's natural
ones. The other data at t + dt are 2 (midpoint) - (old), the directors'
s-derivatives 2 f_d(U) - ds (those of the nodal 2 U - u(t)).

Parameters: rod.py's (slots 1-10), 11 ``dt`` and 12 ``inertia`` (1; 0
drops every time-derivative term, so that one "step" is a Newton solve of
the statics on the stepper's mesh: a start exactly at rest in the
discretisation). P > 0 is required. The last end condition is ENDBC's
(rod.py: 0 pin y(1) = 0, 1 centring with the curvature kappa_1 of
(eq:radius), 2 sliding), and 3 the centring condition with rod.py's statics
form k1 = M1 (as LINBC 3).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from ..problems import rod

__all__ = ["DATANAMES", "UNAMES", "RATENAMES", "PARNAMES", "step_model", "ENDBC_CENTRE_M1", "rest_data", "mode_start", "at_rest", "with_rates"]

DATANAMES = (["xo", "yo", "zo", "vx", "vy", "vz"]
             + [f"do{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
             + ["wo1", "wo2", "wo3"]
             + [f"ds{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)])
#: the step's states: rod.py's 18 at the midpoint, the velocity at t + dt and the impulse of its projection
RATENAMES = ["vn1", "vn2", "vn3", "j1", "j2", "j3"]
UNAMES = list(rod.UNAMES) + RATENAMES
PARNAMES = rod.PARNAMES + ["dt", "inertia"]
#: ENDBC value of the centring condition written with k1 = M1
ENDBC_CENTRE_M1 = 3
NROD = len(rod.UNAMES)


def _vec(xs):
    import sympy
    return sympy.Matrix(list(xs))


def _midpoint_rates(u, p, d):
    """(X_t, X_tt, [d_i], [d_i_t], [d_i_tt], kappa) at the midpoint from the unknowns and data."""
    dt = p.dt
    X = _vec([u.x, u.y, u.z])
    Xo, Vo = _vec(d[0:3]), _vec(d[3:6])
    frame = list(rod.frame(u))
    do = [_vec(d[6 + 3 * i: 9 + 3 * i]) for i in range(3)]
    wo = _vec(d[15:18])
    Xt = 2 * (X - Xo) / dt
    Xtt = 2 * (Xt - Vo) / dt
    dts = [2 * (frame[i] - do[i]) / dt for i in range(3)]
    dtts = [2 * (dts[i] - wo.cross(do[i])) / dt for i in range(3)]
    kappa = _curvature(u.M1, u.M2, u.M3, _old_curvature(d), p)
    return Xt, Xtt, frame, dts, dtts, kappa


def _old_curvature(d):
    """The curvatures of the directors at t from their s-derivatives: kappa_1 = (d2'.d3 - d3'.d2)/2, ..."""
    do = [_vec(d[6 + 3 * i: 9 + 3 * i]) for i in range(3)]
    ds = [_vec(d[18 + 3 * i: 21 + 3 * i]) for i in range(3)]
    return [(ds[(i + 1) % 3].dot(do[(i + 2) % 3]) - ds[(i + 2) % 3].dot(do[(i + 1) % 3])) / 2 for i in range(3)]


def _curvature(M1, M2, M3, ko, p):
    """The midpoint curvatures from the Kelvin-Voigt law (no rate term when inertia = 0)."""
    K = rod.stiffnesses(p)
    c = 2 * p.damping * p.inertia / p.dt
    return [(M / Ki + c * k) / (1 + c) for M, Ki, k in zip((M1, M2, M3), K, ko)]


def _new_rates(u, p, d):
    """The rates at t + dt: (V*, V, W, d3 at t + dt, impulse J), e-frame 3-vectors.

    V* = 2 X_t - Vo and W* = 2 W_mid - Wo are the midpoint rule's; the
    state V and W = W* + I'^-1 (J x d3n) are their projection on compatible
    fields V' = W x d3n, J (the force impulse over P, J' = (V* - V)/P) its
    multiplier. P I' = P diag(1, R, 1 + R) is the rotary inertia in the
    midpoint frame. With inertia = 0 every rate is zero.
    """
    Xt, _, frame, dts, _, _ = _midpoint_rates(u, p, d)
    Vs = p.inertia * (2 * Xt - _vec(d[3:6]))
    wmid = sum((frame[i].cross(dts[i]) for i in range(3)), _vec([0, 0, 0])) / 2
    Ws = p.inertia * (2 * wmid - _vec(d[15:18]))
    d3n = 2 * frame[2] - _vec(d[12:15])
    J = _vec([u.j1, u.j2, u.j3])
    torque = J.cross(d3n)
    inv = (1, 1 / p.R, 1 / (1 + p.R))
    W = Ws + sum((inv[i] * frame[i].dot(torque) * frame[i] for i in range(3)), _vec([0, 0, 0]))
    return Vs, _vec([u.vn1, u.vn2, u.vn3]), W, d3n, J


def _f(u, p, d):
    from .linearisation import inertia
    Xt, Xtt, frame, dts, dtts, kappa = _midpoint_rates(u, p, d)
    force, moment = inertia(p, Xt, Xtt, frame, dts, dtts)
    f = list(rod.rhs(u, p, k=kappa))
    for k in range(3):
        f[3 + k] += p.inertia * frame[k].dot(force)
        f[6 + k] += p.inertia * frame[k].dot(moment)
    Vs, V, W, d3n, _ = _new_rates(u, p, d)
    return f + list(W.cross(d3n)) + list((Vs - V) / p.P)


def _rate_bcs(u0, u1, p, d0, d1):
    """The projection's 6 end conditions: the velocity forms of the kinematic ones, the impulse's natural ones.

    s = 0 moves along v0 and e3 (F.v0 = 0, F.e3 = T): V.(v0 x e3) = 0, J.v0 = J.e3 = 0.
    s = 1: V.e1 = V.e3 = 0; the pin V.e2 = 0, else (sliding, centring) J.e2 = 0.
    """
    import sympy
    _, V0, _, _, J0 = _new_rates(u0, p, d0)
    _, V1, _, _, J1 = _new_rates(u1, p, d1)
    v0 = _vec([sympy.sin(p.chi), sympy.cos(p.chi), 0])
    e3 = _vec([0, 0, 1])
    half = sympy.Rational(1, 2)
    return [V0.dot(v0.cross(e3)), J0.dot(v0), J0.dot(e3), V1[0], V1[2],
            sympy.Piecewise((V1[1], p.ENDBC < half), (J1[1], True))]


def _bc(u0, u1, p, d0, d1):
    import sympy
    k1 = _curvature(u1.M1, u1.M2, u1.M3, _old_curvature(d1), p)[0]
    forms = [rod.end_condition(u1, p, e, k1=k1) for e in (rod.ENDBC_PIN, rod.ENDBC_CENTRE, rod.ENDBC_SLIDE)]
    forms.append(rod.end_condition(u1, p, rod.ENDBC_CENTRE))
    half = sympy.Rational(1, 2)
    sel = sympy.Piecewise((forms[0], p.ENDBC < half), (forms[1], p.ENDBC < 3 * half),
                          (forms[2], p.ENDBC < 5 * half), (forms[3], True))
    return rod.common_bcs(u0, u1, p) + [sel] + _rate_bcs(u0, u1, p, d0, d1)


def _update(u, p, d):
    Xt, _, frame, dts, _, kappa = _midpoint_rates(u, p, d)
    _, V, W, _, _ = _new_rates(u, p, d)
    X = [u.x, u.y, u.z]
    new = [2 * X[i] - d[i] for i in range(3)] + list(V)
    new += [2 * frame[i][j] - d[6 + 3 * i + j] for i in range(3) for j in range(3)]
    new += list(W)
    # s-derivatives of the directors at t + dt: those of 2 U - u(t), U' = f(U) at the Gauss points
    f = rod.rhs(u, p, k=kappa)
    new += [2 * f[9 + k] - d[18 + k] for k in range(9)]
    return new


def step_model():
    """The rod's time-step model (24 states UNAMES, 27 data DATANAMES, parameters PARNAMES).

    Returns
    -------
    coathanger.symbolic.model.Model
        ``rod_step``: the module's step, 24 boundary conditions; defaults
        rod.py's, dt = 0.01 and inertia = 1.  Compile it with
        :func:`coathanger.dynamics.compile_step_model`.
    """
    from ..symbolic import Model
    return Model("rod_step", unames=UNAMES, datanames=DATANAMES, parnames=PARNAMES,
                 f=_f, bc=_bc, update=_update,
                 defaults={**rod.DEFAULTS, "dt": 0.01, "inertia": 1.0},
                 doc="one implicit midpoint step of the whirling rod PDE (rotating frame, Kelvin-Voigt damping)")


def _director_derivatives(d, kappa):
    """d_i' = k x d_i (k = sum kappa_i d_i): (9, ...) from directors d (9, ...) and curvatures (3, ...)."""
    d1, d2, d3 = d[0:3], d[3:6], d[6:9]
    k1, k2, k3 = kappa
    return np.concatenate([k3 * d2 - k2 * d3, k1 * d3 - k3 * d1, k2 * d1 - k1 * d2])


def rest_data(u, par):
    """Data (27, ...) of a rod at rest in the rotating frame with states u (18, ...).

    Positions and directors from u, zero rates, the directors' s-derivatives
    k x d_i with the statics' curvatures M/K (their values at the Gauss
    points of a collocation solution).

    Parameters
    ----------
    u : array (18, ...) or (24, ...)
        rod.py's states (rows past 18 are ignored), at any set of points:
        e.g. (18, ncol, ntst) at the Gauss points, (18, 2) at the ends.
    par : array (npar,)
        Parameters (PARNAMES; R and Gamma are read, for the stiffnesses K).

    Returns
    -------
    array (27, ...)
        The data in the order of DATANAMES, at the points of ``u``.
    """
    u = np.asarray(u, dtype=float)
    p = SimpleNamespace(R=float(par[PARNAMES.index("R")]), Gamma=float(par[PARNAMES.index("Gamma")]))
    K = np.array([float(k) for k in rod.stiffnesses(p)]).reshape((3,) + (1,) * (u.ndim - 1))
    zeros = np.zeros_like(u[0:3])
    return np.concatenate([u[0:3], zeros, u[9:18], zeros, _director_derivatives(u[9:18], u[6:9] / K)])


def _perturbation_function():
    """numpy function (u (18, n), par (npar,), v (12, n) complex, lam) -> delta u (18, n) complex."""
    import sympy
    from .linearisation import state_perturbation
    m = step_model()
    v = sympy.symbols("v0:12")
    lam = sympy.Symbol("lam")
    du = state_perturbation(m.u, m.p, list(v), lam)
    pars = [m.p[m.parslots[k]] for k in sorted(m.parslots)]
    return sympy.lambdify([list(m.u)[:NROD], pars, list(v), lam], du, modules="numpy")


_PERTURBATION = []


def _rotate(d, a):
    """Directors d (9, n) turned by the rotation vector a (3, n) (Rodrigues)."""
    theta = np.linalg.norm(a, axis=0)
    n = np.divide(a, theta, out=np.zeros_like(a), where=theta > 0)
    c, sn = np.cos(theta), np.sin(theta)
    out = []
    for i in range(3):
        di = d[3 * i: 3 * i + 3]
        out.append(di * c + np.cross(n.T, di.T).T * sn + n * np.sum(n * di, axis=0) * (1 - c))
    return np.concatenate(out)


def _integrate(mesh, ncol, d3):
    """Nodal x (3, nnodes) with x(0) = 0 whose derivative interpolates d3 at the Gauss points.

    d3 (3, nnodes) is nodal; on each interval x is the polynomial of degree
    NCOL with x' = d3 at the NCOL Gauss points, as a collocation solution of
    x' = d3 is: the positions and directors are then compatible at the Gauss
    points, where the step's data live.
    """
    from ..dynamics import gauss_values
    d3g, _, sg = gauss_values(mesh, ncol, d3)
    h = np.diff(mesh)
    z = (sg[:, 0] - mesh[0]) / h[0]
    # Q[m, k] = int_0^(m/ncol) l_k, l_k the Lagrange basis on the Gauss points z
    C = np.linalg.inv(np.vander(z, ncol, increasing=True))
    tau = np.arange(ncol + 1) / ncol
    powers = np.array([tau ** (j + 1) / (j + 1) for j in range(ncol)])
    Q = powers.T @ C
    x = np.zeros((3, d3.shape[1]))
    for j in range(mesh.size - 1):
        base = j * ncol
        x[:, base + 1: base + ncol + 1] = x[:, [base]] + h[j] * (d3g[:, :, j] @ Q[1:].T)
    return x


def mode_start(u, ug, par, v, vg, lam, amplitude, mesh=None):
    """A start on the rod u plus amplitude Re(delta u e^{lam t}) at t = 0, for a mode v of the direct spectrum.

    The start is compatible (docs/dynamics.md): the directors are the base's
    turned by the mode's rotation (exactly orthonormal at the nodes), the
    positions integrate d3 as the collocation does, from the s = 0 end
    shifted along its free directions (v0, e3) so that the conditions at
    s = 1 hold; the rates and forces are the mode's to first order.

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
    mesh : array (ntst+1,), optional
        The mesh (default uniform; checked against u and ug).

    Returns
    -------
    u1 : array (24, nnodes)
        The step's states (UNAMES): rod.py's, the velocity, a zero impulse.
    data : array (27, ncol, ntst)
    data_ends : array (27, 2)
        Positions and directors (the Gauss values of u1's), velocities
        Re(amplitude lam delta x), the angular velocity
        1/2 sum_i d_i x Re(amplitude lam delta d_i), the directors' s-derivatives.
    """
    from ..dynamics import gauss_values
    if not _PERTURBATION:
        _PERTURBATION.append(_perturbation_function())
    f = _PERTURBATION[0]
    par = _check_par(par)
    u = np.asarray(u, dtype=float)[:NROD]
    ug = np.asarray(ug, dtype=float)[:NROD]
    ncol, ntst = ug.shape[1], ug.shape[2]
    mesh = np.linspace(0.0, 1.0, ntst + 1) if mesh is None else np.asarray(mesh, dtype=float)
    if mesh.shape != (ntst + 1,) or u.shape[1] != ntst * ncol + 1:
        raise ValueError(f"mode_start: u {u.shape}, ug {ug.shape} and the mesh {mesh.shape} do not match")
    if np.max(abs(gauss_values(mesh, ncol, u)[0] - ug)) > 1e-9 * (1 + np.max(abs(ug))):
        raise ValueError("mode_start: ug are not the Gauss values of u on this mesh (pass mesh)")

    def delta(base, vv):
        b = base.reshape(18, -1)
        w = np.asarray(vv, dtype=complex).reshape(12, -1)
        du = np.array([np.broadcast_to(np.asarray(x, dtype=complex), (b.shape[1],))
                       for x in f(list(b), list(par), list(w), complex(lam))])
        d0 = [b[9 + 3 * i: 12 + 3 * i] for i in range(3)]
        rates = [amplitude * (lam * du[9 + 3 * i: 12 + 3 * i]).real for i in range(3)]
        omega = 0.5 * sum(np.cross(d0[i].T, rates[i].T).T for i in range(3))
        turn = 0.5 * sum(np.cross(d0[i].T, amplitude * du[9 + 3 * i: 12 + 3 * i].real.T).T for i in range(3))
        return du, amplitude * (lam * du[0:3]).real, omega, turn

    du, velocity, _, turn = delta(u, v)
    d = _rotate(u[9:18], turn)
    x = _integrate(mesh, ncol, d[6:9])
    start = u[0:3, 0] + amplitude * du[0:3, 0].real
    chi = par[PARNAMES.index("chi")]
    v0, e3 = np.array([np.sin(chi), np.cos(chi), 0.0]), np.array([0.0, 0.0, 1.0])
    miss = start + x[:, -1] - (u[0:3, -1] + amplitude * du[0:3, -1].real)
    start = start - miss.dot(e3) * e3 - miss.dot(v0) * v0
    x = x + start[:, None]
    u1 = np.concatenate([x, u[3:9] + amplitude * du[3:9].real, d, velocity, np.zeros_like(velocity)])
    g, dg, _ = gauss_values(mesh, ncol, u1)
    _, vel_g, omega_g, _ = delta(ug, vg)
    data = np.concatenate([g[0:3], vel_g.reshape(3, ncol, ntst), g[9:18], omega_g.reshape(3, ncol, ntst),
                           dg[9:18]])
    ends = u[:, [0, -1]]
    du_e, vel_e, omega_e, _ = delta(ends, np.asarray(v)[:, [0, -1]])
    p = SimpleNamespace(R=float(par[PARNAMES.index("R")]), Gamma=float(par[PARNAMES.index("Gamma")]))
    K = np.array([float(k) for k in rod.stiffnesses(p)])[:, None]
    kappa_e = ends[6:9] / K + amplitude * (np.asarray(v)[9:12, [0, -1]] / K).real
    e = u1[:, [0, -1]]
    data_ends = np.concatenate([e[0:3], vel_e, e[9:18], omega_e, _director_derivatives(e[9:18], kappa_e)])
    return u1, data, data_ends


def _check_par(par):
    par = np.asarray(par, dtype=float)
    if not par[PARNAMES.index("P")] > 0:
        raise ValueError(f"the rod's time step needs rotary inertia P > 0 (the rates' projection "
                         f"weighs angular velocities by it), got P = {par[PARNAMES.index('P')]!r}")
    return par


def with_rates(u, v=None):
    """The step's states from rod.py's, with a velocity and a zero impulse.

    Parameters
    ----------
    u : array (18, ...) or (24, ...)
        rod.py's states (rows past 18 are ignored).
    v : array (3, ...), optional
        The velocity at the same points (default zero).

    Returns
    -------
    array (24, ...)
        States in the order of UNAMES.
    """
    u = np.asarray(u, dtype=float)[:NROD]
    v = np.zeros_like(u[0:3]) if v is None else np.asarray(v, dtype=float)
    return np.concatenate([u, v, np.zeros_like(u[0:3])])


def at_rest(problem, mesh, ncol, u, par):
    """A stepper at the discrete rest state nearest the rod u (18 or 24, nnodes).

    One step with inertia = 0 is the statics' Newton solve on this mesh and
    NCOL, so the start is at rest to Newton's tolerance in the discretisation.

    Parameters
    ----------
    problem : StepProblem
        The compiled :func:`step_model`.
    mesh : array (ntst+1,)
        The mesh in s.
    ncol : int
        Collocation points per interval.
    u : array (18, nnodes) or (24, nnodes)
        The rod (rod.py's states; further rows are ignored), Newton's first
        guess, ``nnodes = ntst*ncol + 1``.
    par : array (npar,)
        Parameters (PARNAMES); the statics solve uses a copy with inertia 0,
        the stepper returned ``par`` as given.

    Returns
    -------
    stepper : TimeStepper
        At time 0 at the rest state, with zero rates and data from
        :func:`rest_data`.
    rest : array (18, nnodes)
        The rest state at the nodes.
    rest_gauss : array (18, ncol, ntst)
        The rest state at the Gauss points.

    Raises
    ------
    ValueError
        If P <= 0, or an array does not fit the mesh.
    StepFailure
        If the statics' Newton solve fails.
    """
    from ..dynamics import TimeStepper, gauss_values
    par = _check_par(par)
    u = with_rates(u)
    statics = TimeStepper(problem, mesh, ncol, par, "dt")
    statics.par[PARNAMES.index("inertia")] = 0.0
    ug, _, _ = gauss_values(mesh, ncol, u)
    statics.set_state(u, rest_data(ug, par), rest_data(u[:, [0, -1]], par))
    statics.advance(float(par[PARNAMES.index("dt")]))
    rest = with_rates(statics.umid)
    ug, _, _ = gauss_values(mesh, ncol, rest[:NROD])
    ts = TimeStepper(problem, mesh, ncol, par, "dt")
    ts.set_state(rest, rest_data(ug, par), rest_data(rest[:, [0, -1]], par))
    return ts, rest[:NROD], ug
