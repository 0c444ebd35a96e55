"""Two-parameter continuation of folds and Hopf points of equilibria (AUTO's IPS=1, ISW=2).

The fold of F(u, p) = 0 (restart at an LP) is continued as the extended system

    F(u, p) = 0,   F_u(u, p) v = 0,   <v, v> - 1 = 0

in (u, v, PAR(ICP(1)), PAR(ICP(2))): 2 NDIM + 1 equations, 2 NDIM + 2
unknowns. The Hopf point (restart at an HB) as

    F = 0,   F_u v_r + w v_i = 0,   F_u v_i - w v_r = 0,   <c, v_r> = 1,   <c, v_i> = 0

in (u, v_r, v_i, w, PAR(ICP(1)), PAR(ICP(2))): the eigenvector v_r + i v_i of
F_u for the eigenvalue i w, normalised against the fixed real vector c (the
start's v_r, kept in parameter slots after the model's: linear conditions,
so the normalisation never degenerates); 3 NDIM + 2 equations, 3 NDIM + 3
unknowns.  Each is generated from the model (sympy: F_u symbolically) as the
BVP u' = 0, ... on [0, 1] with its conditions at s = 0 (two free
parameters), which the engine solves exactly like any BVP; the equilibrium is
the first NDIM components, w (the Hopf frequency) the last state.
"""

from __future__ import annotations

import numpy as np
import sympy

from .codim2 import ExtendedRun
from .engine import ALGEBRAIC_NCOL, ALGEBRAIC_NTST
from .errors import RunError
from .symbolic import Model


def fold_model(model: Model) -> Model:
    """The extended system of a fold of ``model``'s equilibria (see the module).

    Parameters
    ----------
    model : Model
        A model of u' = f(u, p) without boundary or integral conditions.

    Returns
    -------
    Model
        ``NAME_lp``: the states u then v (named ``v_`` + each state's name),
        2 NDIM of them with u' = 0; its 2 NDIM + 1 conditions at s = 0 are
        F = 0, F_u v = 0, <v, v> = 1; the parameters, their names and
        defaults are ``model``'s.
    """
    n = model.ndim
    vnames = [f"v_{x}" for x in model.unames]
    jac = sympy.Matrix(model.f).jacobian(list(model.u))

    def bc(u0, u1, p):
        at0 = {model.u[i]: getattr(u0, model.unames[i]) for i in range(n)}
        v = sympy.Matrix([getattr(u0, x) for x in vnames])
        f = [e.xreplace(at0) for e in model.f]
        fv = list(jac.xreplace(at0) * v)
        return f + fv + [sum(x ** 2 for x in v) - 1]

    return Model(
        f"{model.name}_lp",
        unames=list(model.unames) + vnames,
        parnames=model.parnames,
        npar=model.npar,
        f=[0] * (2 * n),
        bc=bc,
        start=[0] * (2 * n),
        defaults=_defaults(model),
        doc=f"folds of the equilibria of {model.name} (two-parameter continuation)",
    )


def _defaults(model):
    return dict(zip(model.parnames.values(), model.defaults[[k - 1 for k in model.parnames]]))


def hopf_model(model: Model) -> Model:
    """The extended system of a Hopf point of ``model``'s equilibria (see the module).

    Parameters
    ----------
    model : Model
        A model of u' = f(u, p) without boundary or integral conditions.

    Returns
    -------
    Model
        ``NAME_hb``: the states u, v_r (``vr_`` + each state's name), v_i
        (``vi_`` + ...) and ``omega_hopf``, 3 NDIM + 1 of them with u' = 0;
        its 3 NDIM + 2 conditions at s = 0 are those of the module; its
        parameters are ``model``'s and then c in NDIM more slots, named
        ``hopf_c1``, ``hopf_c2``, ....

    Raises
    ------
    ValueError
        If ``model`` already names a parameter ``hopf_cK`` (K <= NDIM) or a
        state ``omega_hopf``.
    """
    n = model.ndim
    vr, vi = [f"vr_{x}" for x in model.unames], [f"vi_{x}" for x in model.unames]
    w = "omega_hopf"
    cslots = {model.npar + k + 1: f"hopf_c{k + 1}" for k in range(n)}
    if set(cslots.values()) & set(model.parnames.values()) or w in model.unames:
        raise ValueError(f"model {model.name!r}: names {sorted(cslots.values())} or {w!r} are taken; "
                         "the Hopf system needs them")
    jac = sympy.Matrix(model.f).jacobian(list(model.u))

    def bc(u0, u1, p):
        at0 = {model.u[i]: getattr(u0, model.unames[i]) for i in range(n)}
        a = sympy.Matrix([getattr(u0, x) for x in vr])
        b = sympy.Matrix([getattr(u0, x) for x in vi])
        c = sympy.Matrix([getattr(p, x) for x in cslots.values()])
        om = getattr(u0, w)
        ju = jac.xreplace(at0)
        f = [e.xreplace(at0) for e in model.f]
        return f + list(ju * a + om * b) + list(ju * b - om * a) + [c.dot(a) - 1, c.dot(b)]

    return Model(
        f"{model.name}_hb",
        unames=list(model.unames) + vr + vi + [w],
        parnames={**model.parnames, **cslots},
        npar=model.npar + n,
        f=[0] * (3 * n + 1),
        bc=bc,
        start=[0] * (3 * n + 1),
        defaults=_defaults(model),
        doc=f"Hopf points of the equilibria of {model.name} (two-parameter continuation)",
    )


def hopf_eigenvector(problem, u, par):
    """The eigenvector at a Hopf point: F_u (v_r + i v_i) = i w (v_r + i v_i), w > 0.

    The eigenvalue is that with Im > 0 nearest the imaginary axis. Its
    eigenvector v (numpy's, or i v when v's real part is nearly 0) gives
    c = Re v / |Re v|^2, and v is scaled so that <c, v_r> = 1, <c, v_i> = 0.

    Parameters
    ----------
    problem : CompiledProblem
        The problem (its ``eval_func``).
    u : array_like, shape (ndim,)
        The equilibrium.
    par : array_like, shape (npar,)
        The parameters.

    Returns
    -------
    w : float
        The frequency, > 0.
    v_r, v_i : ndarray, shape (ndim,)
        The real and imaginary parts of the eigenvector.
    c : ndarray, shape (ndim,)
        The normalising vector.

    Raises
    ------
    ValueError
        If F_u has no eigenvalue with Im > 0.
    """
    _, dfdu = problem.eval_func(np.asarray(u, float), np.asarray(par, float), ijac=1)
    lam, vec = np.linalg.eig(np.asarray(dfdu, float))
    pairs = [k for k in range(len(lam)) if lam[k].imag > 0]
    if not pairs:
        raise ValueError("no complex pair of F_u at this point: not a Hopf point")
    k = min(pairs, key=lambda j: abs(lam[j].real))
    v = vec[:, k]
    c = v.real / np.dot(v.real, v.real) if np.linalg.norm(v.real) > 1e-8 * np.linalg.norm(v) else None
    if c is None:                       # a purely imaginary representative: rotate by i
        v = 1j * v
        c = v.real / np.dot(v.real, v.real)
    v = v / np.dot(c, v)                # <c, v> = 1 + 0i
    return float(lam[k].imag), v.real, v.imag, c


def null_vector(problem, u, par) -> np.ndarray:
    """The unit null vector of F_u at a fold (its smallest singular direction).

    Parameters
    ----------
    problem : CompiledProblem
        The problem (its ``eval_func``).
    u : array_like, shape (ndim,)
        The equilibrium.
    par : array_like, shape (npar,)
        The parameters.

    Returns
    -------
    ndarray, shape (ndim,)
        The right singular vector of F_u's smallest singular value, of unit
        length, its largest component (in magnitude) positive.
    """
    _, dfdu = problem.eval_func(np.asarray(u, float), np.asarray(par, float), ijac=1)
    _, _, vt = np.linalg.svd(np.asarray(dfdu, float))
    v = vt[-1]
    return v if v[np.argmax(abs(v))] > 0 else -v


def special_point_locus(request):
    """The run of ``run(sol, ISW=2, ICP=[a, b])`` for equilibria: the fold (sol an LP) or the
    Hopf point (sol an HB) continued in PAR(a), PAR(b) through :func:`fold_model`
    or :func:`hopf_model`. The run's solutions hold the extended state on the
    embedding's mesh; a Hopf locus' par holds c after the model's slots.

    Parameters
    ----------
    request : coathanger.codim2.Request
        The base problem, the LP or HB and the run's constants.

    Returns
    -------
    coathanger.codim2.ExtendedRun

    Raises
    ------
    coathanger.errors.RunError
        Not an LP or HB, ICP with fewer than two parameters, or no complex
        pair of F_u at an HB.
    """
    from .compile import compile_problem
    from .results import Solution
    problem, start_sol, consts = request.problem, request.point, request.constants

    kind = None if start_sol is None else start_sol.ty_name
    if kind not in ("LP", "HB"):
        raise RunError("ISW = 2 for equilibria continues a fold or a Hopf point: restart from an LP or "
                       f"an HB (IRS = its label), not {'a fresh start' if start_sol is None else kind or 'a regular point'}")
    if len(consts["ICP"]) < 2:
        raise RunError(f"ISW = 2 continues {'a fold' if kind == 'LP' else 'a Hopf point'} in two "
                       f"parameters: ICP = {consts['ICP']} names one")
    u = np.asarray(start_sol.u, float)[0]
    par = np.asarray(start_sol.par, float)
    if kind == "LP":
        extended = compile_problem(fold_model(problem.model))
        state = np.concatenate([u, null_vector(problem, u, par)])
    else:
        extended = compile_problem(hopf_model(problem.model))
        try:
            w, vr, vi, c = hopf_eigenvector(problem, u, par)
        except ValueError as e:
            raise RunError(f"ISW = 2 at HB label {start_sol.label}: {e}") from None
        state = np.concatenate([u, vr, vi, [w]])
        par = np.concatenate([par[:problem.model.npar], c])
    nodes = ALGEBRAIC_NTST * ALGEBRAIC_NCOL + 1
    start = Solution(label=start_sol.label, ty=start_sol.ty, pt=start_sol.pt, branch=start_sol.branch,
                     ntst=ALGEBRAIC_NTST, ncol=ALGEBRAIC_NCOL,
                     t=np.linspace(0.0, 1.0, nodes), u=np.tile(state, (nodes, 1)),
                     par=par, icp=list(consts["ICP"][:2]), parnames=extended.parnames)
    start.problem = extended
    start.max_label = start_sol.max_label
    c = consts.copy()
    for key in ("NDIM", "NBC", "NINT", "IPS", "IRS", "THU", "U", "unames"):
        if key in c:
            del c[key]
    if kind == "HB" and "NPAR" in c:        # the file's NPAR counts the model's slots, not c's
        c["NPAR"] = max(int(c["NPAR"]), extended.npar)
    c["ISW"] = 1
    c["NTST"], c["NCOL"], c["IAD"] = ALGEBRAIC_NTST, ALGEBRAIC_NCOL, 0
    return ExtendedRun(extended, start, c)
