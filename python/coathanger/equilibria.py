"""Two-parameter continuation of folds of equilibria (AUTO's IPS=1, ISW=2 at an LP).

The fold of F(u, p) = 0 is continued as the extended system

    F(u, p) = 0,   F_u(u, p) v = 0,   <v, v> - 1 = 0

in (u, v, PAR(ICP(1)), PAR(ICP(2))): 2 NDIM + 1 equations, 2 NDIM + 2
unknowns. It is generated from the model (sympy: F_u symbolically) as the BVP
u' = 0, v' = 0 on [0, 1] with those 2 NDIM + 1 conditions at s = 0 (NBC =
2 NDIM + 1, two free parameters), which the engine solves exactly like any
BVP; the equilibrium is the first NDIM components.
"""

from __future__ import annotations

import numpy as np
import sympy

from .symbolic import Model


def fold_model(model: Model) -> Model:
    """The extended system of a fold of ``model``'s equilibria (see the module)."""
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
        defaults=dict(zip(model.parnames.values(), model.defaults[[k - 1 for k in model.parnames]])),
        doc=f"folds of the equilibria of {model.name} (two-parameter continuation)",
    )


def null_vector(problem, u, par) -> np.ndarray:
    """The unit null vector of F_u at a fold (its smallest singular direction)."""
    _, dfdu = problem.eval_func(np.asarray(u, float), np.asarray(par, float), ijac=1)
    _, _, vt = np.linalg.svd(np.asarray(dfdu, float))
    v = vt[-1]
    return v if v[np.argmax(abs(v))] > 0 else -v


def continue_fold(problem, start_sol, consts, *, strict=False):
    """``run(lp, ISW=2, ICP=[a, b])`` for equilibria: the fold continued in
    PAR(a), PAR(b) through :func:`fold_model`. The branch's solutions hold
    (u, v) on the embedding's mesh."""
    from .compile import compile_problem
    from .results import Solution
    from .runner import ALGEBRAIC_NCOL, ALGEBRAIC_NTST, RunError, run

    if start_sol is None or start_sol.ty_name != "LP":
        raise RunError("ISW = 2 for equilibria continues a fold: restart from an LP (IRS = its label), "
                       f"not {'a fresh start' if start_sol is None else start_sol.ty_name or 'a regular point'}")
    if len(consts["ICP"]) < 2:
        raise RunError(f"ISW = 2 continues a fold in two parameters: ICP = {consts['ICP']} names one")
    extended = compile_problem(fold_model(problem.model))
    u = np.asarray(start_sol.u, float)[0]
    par = np.asarray(start_sol.par, float)
    v = null_vector(problem, u, par)
    nodes = ALGEBRAIC_NTST * ALGEBRAIC_NCOL + 1
    start = Solution(label=start_sol.label, ty=start_sol.ty, pt=start_sol.pt, branch=start_sol.branch,
                     ntst=ALGEBRAIC_NTST, ncol=ALGEBRAIC_NCOL,
                     t=np.linspace(0.0, 1.0, nodes), u=np.tile(np.concatenate([u, v]), (nodes, 1)),
                     par=par, icp=list(consts["ICP"][:2]), parnames=start_sol.parnames)
    start.problem = extended
    start.max_label = start_sol.max_label
    c = consts.copy()
    for key in ("NDIM", "NBC", "NINT", "IPS", "IRS", "THU", "U", "unames"):
        if key in c:
            del c[key]
    c["ISW"] = 1
    c["NTST"], c["NCOL"], c["IAD"] = ALGEBRAIC_NTST, ALGEBRAIC_NCOL, 0
    return run(start, c=c, strict=strict)
