"""Two-parameter continuation of folds of BVPs (AUTO's ISW=2 at an LP, IPS=4).

At a fold of the branch G(u, p) = 0 of ``u' = f(u, p)``, ``b(u(0), u(1), p) = 0``,
``int q(u, p) ds = 0`` continued in PAR(ICP(1)) with the other free parameters
p_2..p_k (k = NBC + NINT - NDIM + 1), the tangent (v, pdot) has pdot_1 = 0: it is
a null vector of the linearisation in (u, p_2..p_k). The fold is continued as the
BVP in (u, v) ::

    u' = f(u, p)                         b(u(0), u(1), p) = 0      int q(u, p) ds = 0
    v' = f_u v + sum_j f_pj d_pj         b_u0 v(0) + b_u1 v(1)     int q_u v + sum_j q_pj d_pj ds = 0
                                           + sum_j b_pj d_pj = 0
                                                                    int v.v ds + sum_j d_pj^2 - 1 = 0

with the new parameters d_pj (the tangent's pdot_j, j = 2..k, named ``d_NAME``):
2 NDIM states, 2 NBC conditions, 2 NINT + 1 integrals and 2k free parameters:
p_1..p_k, one more parameter (the second of the fold run's ICP) and the k - 1
d_pj. :func:`fold_bvp_model` generates it from the Model with sympy (the
Jacobians the generated code already uses, :meth:`Model.jacobians`); the
engine solves it like any BVP. The start's v is the engine's tangent at the
LP (the null vector of the collocated, bordered Jacobian, stored with the
LP's solution), with its pdot_1 (zero to the location tolerance) dropped.
"""

from __future__ import annotations

import inspect
import os

import numpy as np
import sympy

from .codim2 import ExtendedRun
from .errors import RunError
from .memo import PerObject
from .symbolic import Model, symbols_for

__all__ = ["tangent_names", "direction_parname", "fold_bvp_model", "fold_locus",
           "fold_parameters", "oriented"]


def tangent_names(model: Model) -> list:
    """Names of the null vector's components: ``v_NAME`` for every state.

    Parameters
    ----------
    model : coathanger.symbolic.model.Model
        The base problem.

    Returns
    -------
    list of str, length ndim
    """
    return [f"v_{x}" for x in model.unames]


def direction_parname(name: str) -> str:
    """Name of the parameter holding the null vector's pdot of parameter ``name``.

    Parameters
    ----------
    name : str

    Returns
    -------
    str
        ``d_NAME``.
    """
    return f"d_{name}"


def oriented(v: np.ndarray) -> np.ndarray:
    """``v`` with its largest component (in modulus) positive: a fixed orientation.

    Parameters
    ----------
    v : array_like, any shape

    Returns
    -------
    ndarray, the shape of v
    """
    v = np.asarray(v, float)
    flat = v.ravel()
    return v if flat[np.argmax(abs(flat))] > 0 else -v


def check_lp_restart(start_sol, icp, what):
    """Refuse an ISW = 2 fold run from anything but an LP, or with fewer than two parameters.

    Parameters
    ----------
    start_sol : coathanger.results.Solution or None
        The restart solution.
    icp : sequence of int
        The run's ICP.
    what : str
        Qualifies the run in the message.

    Raises
    ------
    coathanger.errors.RunError
    """
    if start_sol is None or start_sol.ty_name != "LP":
        raise RunError(f"ISW = 2 {what} continues a fold: restart from an LP (IRS = its label; or from a BP for its locus), "
                       f"not {'a fresh start' if start_sol is None else start_sol.ty_name or 'a regular point'}")
    if len(icp) < 2:
        raise RunError(f"ISW = 2 continues a fold in two parameters: ICP = {list(icp)} names one")


def fold_bvp_model(model: Model, moving=()) -> Model:
    """The extended BVP of a fold of ``model`` (see the module's description).

    Parameters
    ----------
    model : coathanger.symbolic.model.Model
        The base problem.
    moving : sequence of int, optional
        Slots (1-based) of the free parameters other than the fold's own
        PAR(ICP(1)) whose null-vector components d_p enter; they get the new
        slots model.npar + 1, ... in this order.

    Returns
    -------
    coathanger.symbolic.model.Model
        ``NAME_lp``: 2 ndim states, 2 nbc conditions, 2 nint + 1 integrals.

    Raises
    ------
    ValueError
        A moving slot without a parameter name.
    """
    vnames = tangent_names(model)
    unames = list(model.unames) + vnames
    parnames = dict(model.parslots)
    dslot = {}
    for k, slot in enumerate(moving):
        if slot not in model.parslots:
            raise ValueError(f"model {model.name!r}: free parameter PAR({slot}) has no name")
        dslot[slot] = model.npar + 1 + k
        parnames[dslot[slot]] = direction_parname(model.parslots[slot])
    u, u0, u1, p, _ = symbols_for(unames, parnames)
    col = lambda ss: sympy.Matrix([ss[x] for x in vnames])  # noqa: E731
    v, v0, v1 = col(u), col(u0), col(u1)
    d = {slot: p[parnames[new]] for slot, new in dslot.items()}
    J = model.jacobians()

    def par_part(m):
        out = sympy.zeros(m.rows, 1)
        for slot, dp in d.items():
            out += m[:, slot - 1] * dp
        return out

    f = list(model.f) + list(J["dfdu"] * v + par_part(J["dfdp"]))
    bc = list(model.bc) + list(J["dbdu0"] * v0 + J["dbdu1"] * v1 + par_part(J["dbdp"]))
    norm = sum((x ** 2 for x in v), sympy.S.Zero) + sum((x ** 2 for x in d.values()), sympy.S.Zero) - 1
    ic = list(model.ic) + list(J["didu"] * v + par_part(J["didp"])) + [norm]
    return Model(f"{model.name}_lp", unames=unames, parnames=parnames, f=f, bc=bc, ic=ic,
                 defaults=list(model.defaults) + [0.0] * len(dslot),
                 npar=model.npar + len(dslot),
                 doc=f"folds of {model.name} (two-parameter continuation, ISW = 2)")


def fold_parameters(nfpar, lp_icp, icp, point="an LP", run="fold"):
    """The free parameters of the fold run and the moving slots.

    AUTO's ICP lists k + 1 parameters: two are enough here, the LP run's other
    free parameters are appended. (The same for a BP's locus,
    :mod:`coathanger.branch_points`: ``point`` and ``run`` name it.)

    Parameters
    ----------
    nfpar : int
        Free parameters of the base problem (k = NBC + NINT - NDIM + 1).
    lp_icp : sequence of int
        The LP run's free parameters (its first is the fold's).
    icp : sequence of int
        The fold run's ICP.
    point, run : str, optional
        The special point and the run, for the message.

    Returns
    -------
    free : list of int, length nfpar + 1
        The fold run's free parameters.
    moving : list of int, length nfpar - 1
        The LP run's free parameters but the first.

    Raises
    ------
    coathanger.errors.RunError
        ICP and the LP run's parameters do not give nfpar + 1 parameters.
    """
    lp_icp = [int(i) for i in lp_icp[:nfpar]]
    free = []
    for i in list(icp) + lp_icp:
        if int(i) not in free:
            free.append(int(i))
    if len(free) != nfpar + 1:
        raise RunError(f"ISW = 2 at {point} of a BVP with {nfpar} free parameters {lp_icp} needs "
                       f"{nfpar + 1} in the {run} run: ICP = {list(icp)} gives {free[:nfpar + 2]}")
    return free, lp_icp[1:]


#: Model -> {(builder, its arguments): the compiled extended problem}
_EXTENDED = PerObject()


def _definition_key(model: Model, moving, functions=None) -> str:
    """A hash of what an extended module is generated from: the model's
    equations and names, the builder's arguments (``moving``) and the
    generators' own source (``functions``: the fold's by default)."""
    import hashlib
    from pathlib import Path
    from .symbolic import fortran, model as model_module
    h = hashlib.sha256()
    for part in (model.name, model.unames, model.parslots, model.npar, tuple(moving),
                 model.f, model.bc, model.ic):
        h.update(sympy.srepr(part).encode() if isinstance(part, tuple) and part and
                 isinstance(part[0], sympy.Basic) else repr(part).encode())
        h.update(b"\0")
    for module in (fortran, model_module):
        h.update(Path(module.__file__).read_bytes())
    for fn in functions or (fold_bvp_model, tangent_names, direction_parname):
        h.update(inspect.getsource(fn).encode())
    return h.hexdigest()[:20]


def compiled_extension(model: Model, build, args, prefix, functions):
    """``build(model, args)`` compiled, once per model, builder and args.

    Generating its module differentiates the model twice (the rod's 60-dim
    fold system: minutes), so the generated source is kept in the compile
    cache as ``PREFIX_NAME-HASH.f90``, HASH of its definition (the model, args
    and the source of ``functions``); the Model itself is rebuilt (seconds)
    and the shared object comes from the compile cache.

    Parameters
    ----------
    model : coathanger.symbolic.model.Model
        The base problem.
    build : callable
        ``build(model, args)`` returns the extended Model.
    args : tuple
        Its arguments.
    prefix : str
        Prefix of the cached source's name.
    functions : sequence of callable
        The generators whose source enters the hash.

    Returns
    -------
    coathanger.compile.CompiledProblem
    """
    return _EXTENDED.get(model, lambda: _compile_extension(model, build, args, prefix, functions),
                         key=(build, tuple(args)))


def _compile_extension(model, build, args, prefix, functions):
    """Generate (or read the cached source of) and compile one extended problem."""
    from .compile import cache_dir, compile_problem
    from .symbolic.fortran import generate_fortran
    extended = build(model, args)
    path = cache_dir() / f"{prefix}_{extended.name}-{_definition_key(model, args, functions)}.f90"
    if path.exists():
        source = path.read_text()
    else:
        source = generate_fortran(extended)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(source)
        os.replace(tmp, path)
    return compile_problem(extended, source=source)


def extended_problem(model: Model, moving):
    """The compiled :func:`fold_bvp_model`, made once per model and moving set.

    Parameters
    ----------
    model : coathanger.symbolic.model.Model
        The base problem.
    moving : sequence of int
        See :func:`fold_bvp_model`.

    Returns
    -------
    coathanger.compile.CompiledProblem
    """
    return compiled_extension(model, fold_bvp_model, tuple(moving), "fold",
                              (fold_bvp_model, tangent_names, direction_parname))


def fold_start(start_sol, extended, free, moving, nfpar):
    """The extended problem's starting Solution at an LP.

    (u, v) on the LP's mesh, v and the d_p from the stored tangent (pdot_1
    dropped), scaled to int v.v ds + sum d_p^2 = 1 with the engine's
    quadrature.

    Parameters
    ----------
    start_sol : coathanger.results.Solution
        The LP, with its tangent (``udot`` (nnodes, ndim), ``pardot``).
    extended : coathanger.compile.CompiledProblem
        From :func:`extended_problem`.
    free : list of int
        The fold run's free parameters (:func:`fold_parameters`).
    moving : list of int
        The moving slots.
    nfpar : int
        Free parameters of the base problem.

    Returns
    -------
    coathanger.results.Solution
        ``u`` of shape (nnodes, 2 ndim).

    Raises
    ------
    coathanger.errors.RunError
        The LP has no stored tangent.
    """
    from .results import Solution, auto_l2norm
    if start_sol.udot is None or start_sol.pardot is None:
        raise RunError(f"ISW = 2 at LP {start_sol.label}: the solution has no tangent (a restart "
                       "from a file without one); continue to the LP again to get it")
    lp_icp = [int(i) for i in start_sol.icp[:nfpar]]
    pdot = dict(zip(lp_icp, np.asarray(start_sol.pardot, float)[:nfpar]))
    v = np.asarray(start_sol.udot, float)
    dp = np.array([pdot[slot] for slot in moving])
    scale = np.sqrt(auto_l2norm(start_sol.t, v, start_sol.ncol) ** 2 + dp @ dp)
    x = oriented(np.concatenate([v.ravel(), dp]) / scale)
    v, dp = x[:v.size].reshape(v.shape), x[v.size:]
    base_npar = extended.npar - len(moving)
    par = np.zeros(extended.npar)
    base_par = np.asarray(start_sol.par, float)[:base_npar]
    par[:len(base_par)] = base_par
    par[base_npar:] = dp
    sol = Solution(label=start_sol.label, ty=start_sol.ty, pt=start_sol.pt, branch=start_sol.branch,
                   ntst=start_sol.ntst, ncol=start_sol.ncol, t=start_sol.t,
                   u=np.hstack([np.asarray(start_sol.u, float), v]), par=par,
                   icp=list(free) + [base_npar + 1 + k for k in range(len(moving))],
                   unames=dict(enumerate(extended.unames, 1)), parnames=dict(extended.parnames))
    sol.problem = extended
    sol.max_label = start_sol.max_label
    return sol


def fold_locus(request):
    """The run of ``run(lp, ISW=2, ICP=[a, b])`` for a BVP: the fold continued.

    Through :func:`fold_bvp_model`, the LP run's other free parameters free
    too.

    Parameters
    ----------
    request : coathanger.codim2.Request
        The base problem, the LP and the run's constants (ICP: the fold
        run's).

    Returns
    -------
    coathanger.codim2.ExtendedRun
        Its solutions hold (u, v) and the d_p of the extended problem.

    Raises
    ------
    coathanger.errors.RunError
        Not an LP, too few parameters, or no stored tangent.
    """
    from .constants import free_parameter_count
    problem, start_sol, consts = request.problem, request.point, request.constants
    check_lp_restart(start_sol, consts["ICP"], "for a BVP")
    nfpar = free_parameter_count(4, problem.ndim, problem.nbc, problem.nint)
    free, moving = fold_parameters(nfpar, start_sol.icp, consts["ICP"])
    extended = extended_problem(problem.model, moving)
    start = fold_start(start_sol, extended, free, moving, nfpar)
    c = consts.copy()
    for key in ("NDIM", "NBC", "NINT", "NPAR", "IRS", "THU", "U", "unames", "parnames"):
        if key in c:
            del c[key]
    c["ISW"] = 1
    c["ICP"] = start.icp
    return ExtendedRun(extended, start, c)
