"""Folds, period doublings and torus bifurcations of periodic orbits in two
parameters (AUTO's ISW=2 at an LP, PD or TR of an IPS=2 run).

Each is continued as a periodic problem of its own, generated from the
symbolic model: the orbit u (the first NDIM components: u' = T f(u, p),
u(0) = u(1), the engine's phase condition against the last orbit) and an
eigenfunction of the linearised orbit, with T = PAR(11)::

    LP   v' = T (f_u v + b f)      v(0) = v(1)       int v.f ds = 0,  int v.v ds + b^2 = PAR(13)
    PD   v' = T f_u v              v(0) = -v(1)      int v.v ds = PAR(13)
    TR   v' = T f_u v              v(1) = cos(th) v(0) - sin(th) w(0)
         w' = T f_u w              w(1) = sin(th) v(0) + cos(th) w(0)
                                   int v.w_old - w.v_old ds = 0,  int v.v + w.w ds = PAR(13)

with th = PAR(12) (AUTO's torus angle), b = PAR(14) = dT / T (the fold's
tangent in the period), (v_old, w_old) the last accepted step's. The fold's
``int v.f = 0`` picks one eigenfunction of the family v + c f (against the
current orbit's f: an LP's orbit is no equilibrium). The torus' condition
picks one of the rotations (v + iw) exp(i phi) as AUTO's does, against the
last step (the engine's reference, Model.uref): a condition against f, such
as int f.w = 0, degenerates where the orbit shrinks to an equilibrium (f ->
0; tor's TR locus passes such a zero-Hopf point, AUTO's c.tor.5), and any
condition int q(u, v, w) ds without reference is blind there to the
rotation that is a time shift of v + iw. The engine solves these as IPS=2
problems with conditions of their own (NBC < NDIM: the first NDIM - NBC
components are the orbit, fortran/engine/api.f90).

As AUTO, ``run(tr, ISW=2, ICP=[1, 2, 11])`` at the special point first
generates starting data: five steps with PAR(ICP(2)) fixed in which the
eigenfunction's norm PAR(13) grows (ICP = [PAR(ICP(1)), 11, (12), 13, (14)],
ILP = ISP = 0), ending in an EP; a restart from a point of such a run
(``run(r4, ...)``) continues the locus with PAR(13) fixed and free
parameters ICP + [11] + [12 (TR) | 14 (LP)] as AUTO completes them. The
start's eigenfunction is computed here (the monodromy from the variational
equation along the orbit, scipy), not grown from zero as AUTO's.
"""

from __future__ import annotations

import copy

import numpy as np
import sympy

from .codim2 import ExtendedRun
from .errors import RunError
from .symbolic import Model, symbols_for
from .symbolic.model import reference_symbols

__all__ = ["cycle_locus_model", "cycle_locus", "CYCLE_KINDS", "THETA_SLOT", "NORM_SLOT",
           "DPERIOD_SLOT"]

#: The special points of periodic orbits continued with ISW = 2.
CYCLE_KINDS = ("LP", "PD", "TR")
#: AUTO's slot of the torus angle; the eigenfunction's norm; the fold's dT/T.
THETA_SLOT, NORM_SLOT, DPERIOD_SLOT = 12, 13, 14
#: Steps of the run that generates the starting data (AUTO's NMX = 5).
START_STEPS = 5


def cycle_locus_model(model: Model, kind: str) -> Model:
    """The extended periodic problem of an LP, PD or TR of ``model``'s cycles.

    Parameters
    ----------
    model : coathanger.symbolic.model.Model
        The base problem (no boundary or integral conditions, at most 10 parameters).
    kind : {"LP", "PD", "TR"}

    Returns
    -------
    coathanger.symbolic.model.Model
        ``NAME_KINDc``: 2 ndim states (LP, PD) or 3 ndim (TR), ndim boundary
        conditions (2 ndim for TR), the integral conditions of the module's
        table; attribute ``cycle_locus`` = (kind, ndim).

    Raises
    ------
    ValueError
        An unknown kind, or the model uses a slot from 11 on.
    """
    if kind not in CYCLE_KINDS:
        raise ValueError(f"unknown kind of cycle locus {kind!r} (expected one of {CYCLE_KINDS})")
    n = model.ndim
    if max(model.parslots, default=0) >= 11:
        raise ValueError(f"model {model.name!r} names a parameter slot >= 11: periodic orbits keep "
                         "PAR(11) for the period (and PAR(12..14) for the loci of cycles)")
    vnames = [f"v_{x}" for x in model.unames]
    wnames = [f"w_{x}" for x in model.unames] if kind == "TR" else []
    unames = list(model.unames) + vnames + wnames
    parnames = dict(model.parslots)
    parnames[11] = "PERIOD"
    parnames[NORM_SLOT] = "norm"
    if kind == "TR":
        parnames[THETA_SLOT] = "theta"
    if kind == "LP":
        parnames[DPERIOD_SLOT] = "d_period"
    u, u0, u1, p, _ = symbols_for(unames, parnames)
    col = lambda ss, names: sympy.Matrix([ss[x] for x in names])  # noqa: E731
    v, v0, v1 = (col(s, vnames) for s in (u, u0, u1))
    f = sympy.Matrix(model.f)
    fu = model.jacobians()["dfdu"]
    norm = p["norm"]
    if kind == "LP":
        b = p["d_period"]
        rhs = list(f) + list(fu * v + b * f)
        bc = list(v0 - v1)
        ic = [v.dot(f), v.dot(v) + b ** 2 - norm]
    elif kind == "PD":
        rhs = list(f) + list(fu * v)
        bc = list(v0 + v1)
        ic = [v.dot(v) - norm]
    else:
        w, w0, w1 = (col(s, wnames) for s in (u, u0, u1))
        th = p["theta"]
        rhs = list(f) + list(fu * v) + list(fu * w)
        bc = list(v1 - sympy.cos(th) * v0 + sympy.sin(th) * w0) + \
            list(w1 - sympy.cos(th) * w0 - sympy.sin(th) * v0)
        # the rotation against the last solution's (v, w), not against f:
        # f vanishes where the orbit shrinks to an equilibrium (tor's zero-Hopf)
        ref = reference_symbols(unames)
        vr, wr = (col(ref, names) for names in (vnames, wnames))
        ic = [v.dot(wr) - w.dot(vr), v.dot(v) + w.dot(w) - norm]
    defaults = dict(zip(model.parslots.values(), model.defaults[[k - 1 for k in model.parslots]]))
    ext = Model(f"{model.name}_{kind.lower()}c", unames=unames, parnames=parnames, f=rhs, bc=bc, ic=ic,
                defaults=defaults, npar=max(parnames),
                doc=f"{kind} of the periodic orbits of {model.name} (two-parameter continuation, ISW = 2)")
    ext.cycle_locus = (kind, n)
    return ext


def _build(model, args):
    return cycle_locus_model(model, args[0])


def extended_problem(model: Model, kind: str):
    """The compiled :func:`cycle_locus_model`, made once per model and kind.

    Parameters
    ----------
    model : coathanger.symbolic.model.Model
    kind : {"LP", "PD", "TR"}

    Returns
    -------
    coathanger.compile.CompiledProblem
    """
    from .folds import compiled_extension
    prob = compiled_extension(model, _build, (kind,), "cycle", (cycle_locus_model, _build))
    prob.cycle_locus = (kind, model.ndim)
    return prob


def _orbit_function(sol):
    """u(t) on [0, 1] from the collocation polynomials of ``sol`` (Lagrange
    on each interval's NCOL + 1 nodes)."""
    mesh = np.asarray(sol.mesh, float)
    u = np.asarray(sol.u, float)
    ncol = int(sol.ncol)
    xi = np.linspace(0.0, 1.0, ncol + 1)

    def at(t):
        j = int(np.clip(np.searchsorted(mesh, t, side="right") - 1, 0, len(mesh) - 2))
        z = (t - mesh[j]) / (mesh[j + 1] - mesh[j])
        basis = np.array([np.prod([(z - xi[m]) / (xi[k] - xi[m]) for m in range(ncol + 1) if m != k])
                          for k in range(ncol + 1)])
        return basis @ u[j * ncol:(j + 1) * ncol + 1]
    return at


def fundamental_matrices(problem, sol):
    """The fundamental matrix Phi(t) of v' = T f_u(u(t)) v, Phi(0) = I, at
    the orbit's nodes (scipy's DOP853, rtol 1e-11), Phi(1) the monodromy.

    Parameters
    ----------
    problem : coathanger.compile.CompiledProblem
        The base problem.
    sol : coathanger.results.Solution
        A periodic orbit: ``t`` (nnodes,), ``u`` (nnodes, ndim), PAR(11) = T.

    Returns
    -------
    ndarray, shape (nnodes, ndim, ndim)
    """
    from scipy.integrate import solve_ivp
    n = problem.ndim
    par = np.asarray(sol.par, float)
    period = par[10]
    base_par = par[:problem.npar]
    orbit = _orbit_function(sol)

    def rhs(t, y):
        _, a = problem.eval_func(orbit(t), base_par, ijac=1)
        return (period * np.asarray(a, float) @ y.reshape(n, n)).ravel()
    t = np.asarray(sol.t, float)
    res = solve_ivp(rhs, (0.0, 1.0), np.eye(n).ravel(), method="DOP853", t_eval=t, rtol=1e-11, atol=1e-13)
    if not res.success:
        raise RuntimeError(f"the variational equation along the orbit: {res.message}")
    return res.y.T.reshape(len(t), n, n)


def _weights(sol):
    """Node quadrature weights of the engine (Newton-Cotes per interval), shape (nnodes,)."""
    from .results import newton_cotes_weights
    mesh = np.asarray(sol.mesh, float)
    ncol = int(sol.ncol)
    w = np.zeros(len(sol.t))
    wk = newton_cotes_weights(ncol)
    for j in range(len(mesh) - 1):
        w[j * ncol:(j + 1) * ncol + 1] += (mesh[j + 1] - mesh[j]) * wk
    return w


def eigenfunction(problem, sol, kind):
    """The start's eigenfunction at a PD (multiplier -1) or TR (e^{i theta}).

    Parameters
    ----------
    problem : coathanger.compile.CompiledProblem
    sol : coathanger.results.Solution
        The PD or TR orbit.
    kind : {"PD", "TR"}

    Returns
    -------
    z : ndarray, shape (nnodes, ndim), real (PD) or complex (TR)
        Phi(t) z0, z0 the monodromy's eigenvector; for TR rotated so that
        int f.Im z ds = 0.
    mu : complex
        The multiplier.
    """
    phi = fundamental_matrices(problem, sol)
    lam, vec = np.linalg.eig(phi[-1])
    if kind == "PD":
        k = int(np.argmin(abs(lam + 1.0)))
        z = phi @ vec[:, k].real
        return z, lam[k]
    upper = [k for k in range(len(lam)) if lam[k].imag > 1e-8 * max(1.0, abs(lam[k]))]
    if not upper:
        raise ValueError(f"the monodromy has no complex multiplier (multipliers {np.round(lam, 6)})")
    k = min(upper, key=lambda j: abs(abs(lam[j]) - 1.0))
    z = phi @ vec[:, k]
    par = np.asarray(sol.par, float)[:problem.npar]
    fz = np.array([np.asarray(problem.eval_func(ui, par, ijac=0), float) @ zi
                   for ui, zi in zip(np.asarray(sol.u, float), z)])
    c = _weights(sol) @ fz
    return z * np.conj(c) / abs(c), lam[k]


def _norm2(sol, *parts):
    w = _weights(sol)
    return float(sum(w @ np.sum(np.abs(x) ** 2, axis=1) for x in parts))


def _start_solution(problem, sol, kind, extended):
    """The extended start at the special point ``sol`` and the start run's
    free parameters (with the tangent along the growing norm)."""
    from .results import Solution
    n = problem.ndim
    u = np.asarray(sol.u, float)
    par = np.zeros(extended.npar)
    p = np.asarray(sol.par, float)[:min(len(sol.par), 11)]
    par[:len(p)] = p
    p1 = int(sol.icp[0])
    if kind == "LP":
        if sol.udot is None or sol.pardot is None:
            raise RunError(f"ISW = 2 at LP {sol.label} of periodic orbits: the solution has no tangent "
                           "(a restart from a file without one); continue to the LP again to get it")
        icp_run = [int(i) for i in sol.icp[:2]]
        if 11 not in icp_run:
            raise RunError(f"ISW = 2 at LP {sol.label}: its run had free parameters {icp_run}, without "
                           "the period PAR(11) (a fold of cycles of fixed period is not supported)")
        v = np.asarray(sol.udot, float)
        b = float(np.asarray(sol.pardot, float)[icp_run.index(11)]) / par[10]
        fu = np.array([np.asarray(problem.eval_func(ui, par[:problem.npar], ijac=0), float) for ui in u])
        w = _weights(sol)
        v = v - (w @ np.sum(v * fu, axis=1)) / (w @ np.sum(fu * fu, axis=1)) * fu
        scale = np.sqrt(_norm2(sol, v) + b * b)
        v, b = v / scale, b / scale
        state = np.hstack([u, v])
        par[DPERIOD_SLOT - 1] = b
        icp = [p1, 11, DPERIOD_SLOT, NORM_SLOT]
        pardot = np.array([0.0, 0.0, b, 2.0])
    else:
        try:
            z, mu = eigenfunction(problem, sol, kind)
        except (ValueError, RuntimeError) as exc:
            raise RunError(f"ISW = 2 at {kind} {sol.label}: {exc}") from None
        if kind == "PD":
            z = z / np.sqrt(_norm2(sol, z))
            state = np.hstack([u, z])
            icp = [p1, 11, NORM_SLOT]
            pardot = np.array([0.0, 0.0, 2.0])
        else:
            z = z / np.sqrt(_norm2(sol, z.real, z.imag))
            state = np.hstack([u, z.real, z.imag])
            par[THETA_SLOT - 1] = float(np.angle(mu))
            icp = [p1, 11, THETA_SLOT, NORM_SLOT]
            pardot = np.array([0.0, 0.0, 0.0, 2.0])
    par[NORM_SLOT - 1] = 1.0
    udot = np.hstack([np.zeros_like(u), state[:, n:]])
    start = Solution(label=sol.label, ty=sol.ty, pt=sol.pt, branch=sol.branch, ntst=sol.ntst, ncol=sol.ncol,
                     t=sol.t, u=state, par=par, icp=icp, udot=udot, pardot=pardot,
                     unames=dict(enumerate(extended.unames, 1)), parnames=dict(extended.parnames))
    start.ips = 2
    start.problem = extended
    start.max_label = sol.max_label
    return start


def locus_parameters(kind, icp):
    """The free parameters of a locus run from the user's ICP, completed as
    AUTO's: the period PAR(11), then PAR(12) (TR) or PAR(14) (LP) until
    there are 3 (PD) or 4 (LP, TR).

    Parameters
    ----------
    kind : {"LP", "PD", "TR"}
    icp : sequence of int

    Returns
    -------
    list of int
    """
    need = 3 if kind == "PD" else 4
    free = []
    for i in list(icp) + [11, THETA_SLOT if kind == "TR" else DPERIOD_SLOT]:
        i = int(i)
        if i not in free and len(free) < need and not (kind == "PD" and i == THETA_SLOT):
            free.append(i)
    return free


def cycle_locus(request):
    """The run of ``run(sol, ISW=2, ICP=[a, b, 11])`` for periodic orbits (IPS=2).

    At an LP, PD or TR: the five-step run that generates the starting data
    (see the module). At a point of such a run or of a locus (``cycle_locus``
    set on it, ``locus_of`` its kind: the registry's key): the locus
    continued in ICP (completed by :func:`locus_parameters`).

    Parameters
    ----------
    request : coathanger.codim2.Request
        The base problem, the point and the run's constants.

    Returns
    -------
    coathanger.codim2.ExtendedRun
        Its solutions are of the extended problem, (u, v) or (u, v, w), and
        are marked for restarts (``check``, which refuses nothing).

    Raises
    ------
    coathanger.errors.RunError
        The start is not an LP, PD or TR of periodic orbits nor a locus point,
        ICP names too few parameters, or an LP without its tangent.
    """
    problem, start_sol, consts = request.problem, request.point, request.constants
    prev = getattr(start_sol, "cycle_locus", None)
    icp_user = [int(i) for i in consts["ICP"]]
    c = consts.copy()
    for key in ("NDIM", "NBC", "NINT", "NPAR", "IRS", "THU", "U", "unames", "parnames"):
        if key in c:
            del c[key]
    c["ISW"] = 1
    if prev is not None:
        kind, extended = prev[0], start_sol.problem
        start = copy.copy(start_sol)
        del start.cycle_locus       # the extended run itself is no restart of a locus
        icp = locus_parameters(kind, icp_user)
        if len(icp) < (3 if kind == "PD" else 4) or len(set(icp_user[:2])) < 2:
            raise RunError(f"ISW = 2 continues the {kind} locus of cycles in two parameters: ICP = "
                           f"{icp_user} names fewer")
    else:
        kind = None if start_sol is None else start_sol.ty_name
        if start_sol is not None and start_sol.ndim != problem.ndim:
            raise RunError(f"ISW = 2 at label {start_sol.label} ({kind}): it has NDIM = {start_sol.ndim}, "
                           f"problem {problem.name!r} NDIM = {problem.ndim}: a point of a locus of cycles "
                           "read from a file? Loci restart from the solutions of their run (in memory)")
        if start_sol is None or start_sol.ips != 2 or kind not in CYCLE_KINDS:
            what = "a fresh start" if start_sol is None else \
                f"label {start_sol.label}, {kind or 'a regular point'}" + \
                ("" if start_sol.ips == 2 else f" of IPS = {start_sol.ips}")
            raise RunError(f"ISW = 2 for periodic orbits (IPS = 2) continues an LP, PD or TR of cycles "
                           f"in two parameters (or a point of such a locus): restart from one (IRS = its "
                           f"label), not {what}")
        if len(icp_user) < 2 or icp_user[1] in (icp_user[0], 11):
            raise RunError(f"ISW = 2 at {kind} {start_sol.label}: ICP = {icp_user} must name two "
                           "parameters of the problem before the period, e.g. ICP = [1, 2, 11]")
        extended = extended_problem(problem.model, kind)
        start = _start_solution(problem, start_sol, kind, extended)
        icp = start.icp
        c["NMX"], c["ILP"], c["ISP"], c["PAR"] = START_STEPS, 0, 0, {}
    c["ICP"] = icp

    def mark(diagram):
        # restarts go on with the base problem and this run's constants as given (ISW = 2)
        for sol in diagram.solutions:
            sol.cycle_locus = (kind, problem.ndim, problem)
            sol.locus_of = kind
            sol.constants = consts
    return ExtendedRun(extended, start, c, mark)
