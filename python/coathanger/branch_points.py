"""Two-parameter continuation of branch points of BVPs (AUTO's ISW=2 at a BP, IPS=4).

A branch point of G(u, p) = 0 (``u' = f``, ``b = 0``, ``int q ds = 0``, with the
BP run's free parameters p_1..p_k, k = NBC + NINT - NDIM + 1) is where the row
space of [G_u G_p] loses rank: an adjoint psi = (w, psi_b, psi_q) (a function
and one multiplier per boundary and integral condition) with psi^T G_u = 0 and
psi^T G_pj = 0, j = 1..k. In one parameter family such points are not generic;
they persist in two parameters where a structure (a symmetry, a trivial branch
that exists for all parameters) makes psi^T G_p vanish identically.

Why not the fold system (coathanger.folds) started with the bifurcating
direction: at a BP psi^T annihilates every column of the block G = 0 of
(G, G_u v, |v| = 1), so its Jacobian has rank <= 2n where a regular curve
needs 2n + 1; the kernel gains the direction u -> u + alpha v (the bifurcating
direction), and Newton's bordered system is singular. It still runs where the
symmetric solution's antisymmetric components are exact zeros (the rod's
straight branch: roundoff never excites that direction), and fails where they
are roundoff (``tests/test_branch_points.py``: a swap symmetry a <-> b). The
fold system's d_pj (the tangent's components along p_2..p_k) do not help: the
bifurcating direction has no parameter component at all, and a d for p_1
would make the normalised null vector non-unique (the null space of
[G_u G_p1] is two-dimensional at a BP: the branch's tangent and v).

So, as AUTO-07p does for BVPs (F. Dercole's "non-generic" BP continuation),
the adjoint is continued with the point and a slack parameter b restores the
square structure::

    u' = f - b w                    b(u(0), u(1)) + b psi_b = 0       int q + b psi_q ds = 0
    w' = -f_u^T w + q_u^T psi_q     w(0) - b_u0^T psi_b = 0           int -w.f_pj + psi_q.q_pj ds + e_j = 0
                                    w(1) + b_u1^T psi_b = 0           int w.w ds + |psi_b|^2 + |psi_q|^2 - 1 = 0
                                    e_j - psi_b.b_pj = 0

(w' and the end conditions: psi^T G_u v = 0 for all v, by parts; e_j splits
psi^T G_pj = 0 into its boundary and integral parts). On a BP locus b = 0 and
e_j = 0 (in a Z2-symmetric problem exactly, by the equivariance of the
extended system); b != 0 means the point is not kept by such a structure, and
the run stops there with a RunError. 2 NDIM states, NBC + 2 NDIM + k
boundary and NINT + k + 1 integral conditions, free parameters: k + 1 of the
problem, the NBC + NINT multipliers, b and the k e_j.

The start's adjoint is computed independently of the engine, by shooting
along the BP's solution: w(s) is linear in (psi_b, psi_q), and the end and
psi^T G_p conditions give a (NDIM + k) x (NBC + NINT) matrix whose null
vector is (psi_b, psi_q); without one (its smallest singular value not small)
the point is not a branch point of that kind and ISW = 2 refuses it.
"""

from __future__ import annotations

import numpy as np
import sympy

from .codim2 import ExtendedRun
from .errors import RunError
from .symbolic import Model, symbols_for

__all__ = ["adjoint_names", "multiplier_names", "SLACK", "bp_bvp_model", "adjoint_at",
           "bp_locus", "SLACK_TOLERANCE", "NULL_TOLERANCE"]

#: name of the slack parameter b (zero on a BP locus)
SLACK = "bp_slack"
#: |b| beyond which the continued point is no longer a branch point (the run stops there)
SLACK_TOLERANCE = 1e-6
#: smallest/largest singular value of the start's adjoint matrix below which it has a null vector
NULL_TOLERANCE = 1e-5
#: the start adjoint's entries below this times its largest are roundoff of the shooting: set to 0
ROUNDOFF_ZERO = 1e-12


def adjoint_names(model: Model) -> list:
    """Names of the adjoint function's components: ``w_NAME`` for every state.

    Parameters
    ----------
    model : coathanger.symbolic.model.Model
        The base problem.

    Returns
    -------
    list of str, length ndim
    """
    return [f"w_{x}" for x in model.unames]


def multiplier_names(model: Model, free_names) -> tuple:
    """Names of the multipliers and of the e_j.

    Parameters
    ----------
    model : coathanger.symbolic.model.Model
        The base problem.
    free_names : sequence of str
        Names of the BP run's free parameters.

    Returns
    -------
    boundary : list of str, length nbc
        ``psib_i``.
    integral : list of str, length nint
        ``psiq_i``.
    split : list of str, length len(free_names)
        ``e_NAME``.
    """
    return ([f"psib_{i}" for i in range(1, model.nbc + 1)],
            [f"psiq_{i}" for i in range(1, model.nint + 1)],
            [f"e_{name}" for name in free_names])


def _slots(model: Model, free):
    """{new slot: name} of the parameters the extended system adds after the model's."""
    for slot in free:
        if slot not in model.parslots:
            raise ValueError(f"model {model.name!r}: free parameter PAR({slot}) has no name")
    bnames, qnames, enames = multiplier_names(model, [model.parslots[s] for s in free])
    names = bnames + qnames + [SLACK] + enames
    # Fortran names are case-blind
    taken = {x.lower() for x in list(model.parslots.values()) + list(model.unames)}
    clash = [n for n in names + adjoint_names(model) if n.lower() in taken]
    if clash:
        raise ValueError(f"model {model.name!r}: the BP system's names {clash} are taken by the model")
    return {model.npar + 1 + k: n for k, n in enumerate(names)}


def bp_bvp_model(model: Model, free=()) -> Model:
    """The extended BVP of a branch point of ``model`` (see the module's description).

    Parameters
    ----------
    model : coathanger.symbolic.model.Model
        The base problem.
    free : sequence of int, optional
        Slots (1-based) of the BP run's free parameters p_1..p_k, whose
        psi^T G_pj = 0 the system imposes. The new parameters (multipliers, b,
        e_j) take the slots model.npar + 1, ... in that order.

    Returns
    -------
    coathanger.symbolic.model.Model
        ``NAME_bp``: 2 ndim states.

    Raises
    ------
    ValueError
        A free slot without a name, or a name of the extended system taken by
        the model (Fortran names are case-blind).
    """
    free = [int(s) for s in free]
    wnames = adjoint_names(model)
    added = _slots(model, free)
    parnames = dict(model.parslots)
    parnames.update(added)
    u, u0, u1, p, _ = symbols_for(list(model.unames) + wnames, parnames)
    bnames, qnames, enames = multiplier_names(model, [model.parslots[s] for s in free])
    col = lambda ss, names: sympy.Matrix(len(names), 1, [ss[x] for x in names])  # noqa: E731
    w, w0, w1 = col(u, wnames), col(u0, wnames), col(u1, wnames)
    psi_b, psi_q = col(p, bnames), col(p, qnames)
    slack = p[SLACK]
    J = model.jacobians()
    f = sympy.Matrix(model.ndim, 1, list(model.f))
    bc = sympy.Matrix(model.nbc, 1, list(model.bc))
    ic = sympy.Matrix(model.nint, 1, list(model.ic))
    dot = lambda a, b: (a.T * b)[0, 0] if a.rows else sympy.S.Zero  # noqa: E731

    f_ext = list(f - slack * w) + list(-J["dfdu"].T * w + J["didu"].T * psi_q)
    bc_ext = (list(bc + slack * psi_b) + list(w0 - J["dbdu0"].T * psi_b)
              + list(w1 + J["dbdu1"].T * psi_b)
              + [p[e] - dot(psi_b, J["dbdp"][:, s - 1]) for s, e in zip(free, enames)])
    ic_ext = (list(ic + slack * psi_q)
              + [-dot(w, J["dfdp"][:, s - 1]) + dot(psi_q, J["didp"][:, s - 1]) + p[e]
                 for s, e in zip(free, enames)]
              + [dot(w, w) + dot(psi_b, psi_b) + dot(psi_q, psi_q) - 1])
    return Model(f"{model.name}_bp", unames=list(model.unames) + wnames, parnames=parnames,
                 f=f_ext, bc=bc_ext, ic=ic_ext, defaults=list(model.defaults) + [0.0] * len(added),
                 npar=model.npar + len(added),
                 doc=f"branch points of {model.name} (two-parameter continuation, ISW = 2)")


# ----------------------------------------------------------------- the start

def _interpolant(t, u, ncol):
    """u(s) of a collocation solution (``t``: its mesh): the degree-ncol
    polynomial through each interval's nodes."""
    t = np.asarray(t, float)
    u = np.asarray(u, float)
    xi = np.arange(ncol + 1) / ncol
    # barycentric weights of equally spaced nodes
    wts = np.array([1.0 / np.prod([xi[j] - xi[m] for m in range(ncol + 1) if m != j])
                    for j in range(ncol + 1)])

    def at(s):
        j = min(max(int(np.searchsorted(t, s, side="right")) - 1, 0), len(t) - 2)
        x = (s - t[j]) / (t[j + 1] - t[j])
        block = u[j * ncol: j * ncol + ncol + 1]
        d = x - xi
        hit = np.nonzero(np.abs(d) < 1e-15)[0]
        if hit.size:
            return block[hit[0]].copy()
        c = wts / d
        return c @ block / c.sum()
    return at


def adjoint_at(problem, sol, free, *, rtol=1e-11):
    """The adjoint of ``sol`` by shooting, and how well it annihilates [G_u G_p].

    Parameters
    ----------
    problem : coathanger.compile.CompiledProblem
        The base problem (its compiled f, b, q and their Jacobians).
    sol : coathanger.results.Solution
        The BP.
    free : sequence of int
        Slots (1-based) of the BP run's free parameters.
    rtol : float, optional
        Relative tolerance of the integration.

    Returns
    -------
    w : ndarray, shape (nnodes, ndim)
        The adjoint function at the nodes.
    psi_b : ndarray, shape (nbc,)
    psi_q : ndarray, shape (nint,)
        Normalised with w to int w.w ds + |psi_b|^2 + |psi_q|^2 = 1.
    ratio : float
        Smallest over largest singular value of the shooting matrix (small at
        a branch point of this kind).

    Raises
    ------
    ArithmeticError
        The integration failed.
    """
    from scipy.integrate import solve_ivp
    from .results import auto_l2norm
    n, nbc, nint = problem.ndim, problem.nbc, problem.nint
    free = [int(s) - 1 for s in free]
    k, m = len(free), nbc + nint
    par = np.zeros(problem.npar)
    given = np.asarray(sol.par, float)[:problem.npar]
    par[:len(given)] = given
    u_of = _interpolant(sol.mesh, sol.u, sol.ncol)
    u0, u1 = np.asarray(sol.u[0], float), np.asarray(sol.u[-1], float)
    _, b0, b1, bp = problem.eval_bcnd(u0, u1, par, ijac=2)

    def rhs(s, z):
        us = u_of(s)
        _, A, fp = problem.eval_func(us, par, ijac=2)
        P = z[:n * m].reshape(n, m)
        dP = -A.T @ P
        if nint:
            _, qu, qp = problem.eval_icnd(us, par, ijac=2)
            dP[:, nbc:] += qu.T
        dK = fp[:, free].T @ P
        parts = [dP.ravel(), dK.ravel()]
        if nint:
            parts.append(qp[:, free].ravel())
        return np.concatenate(parts)

    P0 = np.zeros((n, m))
    P0[:, :nbc] = b0.T
    z0 = np.concatenate([P0.ravel(), np.zeros(k * m), np.zeros(nint * k)])
    nodes = np.asarray(sol.t, float)
    out = solve_ivp(rhs, (0.0, 1.0), z0, method="DOP853", rtol=rtol, atol=rtol * 1e-2, t_eval=nodes)
    if not out.success:
        raise ArithmeticError(f"integrating the adjoint along the solution failed: {out.message}")
    z1 = out.y[:, -1]
    P1 = z1[:n * m].reshape(n, m)
    K1 = z1[n * m:n * m + k * m].reshape(k, m)
    M = np.zeros((n + k, m))
    M[:n] = P1
    M[:n, :nbc] += b1.T
    M[n:] = -K1
    M[n:, :nbc] += bp[:, free].T
    if nint:
        M[n:, nbc:] += z1[n * m + k * m:].reshape(nint, k).T
    _, sv, vt = np.linalg.svd(M)
    null = vt[-1]
    ratio = float(sv[-1] / sv[0]) if sv[0] > 0 else 1.0
    w = np.stack([out.y[:n * m, i].reshape(n, m) @ null for i in range(len(nodes))])
    scale = np.sqrt(auto_l2norm(sol.t, w, sol.ncol) ** 2 + null @ null)
    return w / scale, null[:nbc] / scale, null[nbc:] / scale, ratio


def check_bp_restart(start_sol, what):
    """Refuse an ISW = 2 branch-point run from anything but a BP.

    Parameters
    ----------
    start_sol : coathanger.results.Solution or None
        The restart solution.
    what : str
        Qualifies the run in the message.

    Raises
    ------
    coathanger.errors.RunError
    """
    if start_sol is None or start_sol.ty_name != "BP":
        raise RunError(f"ISW = 2 {what} continues a branch point: restart from a BP (IRS = its "
                       f"label), not {'a fresh start' if start_sol is None else start_sol.ty_name or 'a regular point'}")


def bp_parameters(nfpar, bp_icp, icp):
    """The free parameters of the locus run and the BP run's own.

    As for a fold (:func:`coathanger.folds.fold_parameters`), ICP names the
    locus's two (or AUTO's k + 1) and the BP run's other free parameters are
    appended.

    Parameters
    ----------
    nfpar : int
        Free parameters of the base problem.
    bp_icp : sequence of int
        The BP run's free parameters.
    icp : sequence of int
        The locus run's ICP.

    Returns
    -------
    free : list of int, length nfpar + 1
    bp_free : list of int, length nfpar

    Raises
    ------
    coathanger.errors.RunError
        ICP and the BP run's parameters do not give nfpar + 1 parameters.
    """
    from .folds import fold_parameters
    free, _ = fold_parameters(nfpar, bp_icp, icp, point="a BP", run="locus")
    return free, [int(i) for i in bp_icp[:nfpar]]


def bp_start(problem, start_sol, extended, free, bp_icp):
    """The extended problem's starting Solution at a BP.

    (u, w) on the BP's mesh, the multipliers from :func:`adjoint_at`, b = 0,
    e_j = psi_b.b_pj.

    Parameters
    ----------
    problem : coathanger.compile.CompiledProblem
        The base problem.
    start_sol : coathanger.results.Solution
        The BP.
    extended : coathanger.compile.CompiledProblem
        From :func:`extended_problem`.
    free : list of int
        The locus run's free parameters.
    bp_icp : list of int
        The BP run's free parameters.

    Returns
    -------
    coathanger.results.Solution
        ``u`` of shape (nnodes, 2 ndim).

    Raises
    ------
    coathanger.errors.RunError
        No adjoint null vector (relative singular value above NULL_TOLERANCE):
        not a branch point of this kind.
    """
    from .folds import oriented
    from .results import Solution
    w, psi_b, psi_q, ratio = adjoint_at(problem, start_sol, bp_icp)
    if not ratio < NULL_TOLERANCE:
        raise RunError(f"ISW = 2 at BP {start_sol.label}: no adjoint null vector (psi^T G_u = 0 and "
                       f"psi^T G_p = 0 to a relative {ratio:.2e}, above {NULL_TOLERANCE:g}): the point is "
                       "not a branch point of the continued problem's BVP at its parameters")
    x = oriented(np.concatenate([w.ravel(), psi_b, psi_q]))
    # Roundoff where the adjoint is zero (a symmetry's exact zeros) would
    # shrink quadratically under Newton into subnormal numbers, which make
    # every factorisation several times slower: start those at zero.
    x[np.abs(x) < ROUNDOFF_ZERO * np.max(np.abs(x))] = 0.0
    nw = w.size
    w, psi = x[:nw].reshape(w.shape), x[nw:]
    base = problem.npar
    par = np.zeros(extended.npar)
    given = np.asarray(start_sol.par, float)[:base]
    par[:len(given)] = given
    par[base:base + len(psi)] = psi
    _, _, _, bp = problem.eval_bcnd(np.asarray(start_sol.u[0], float), np.asarray(start_sol.u[-1], float),
                                    par[:base], ijac=2)
    e_slot = base + len(psi) + 1
    par[e_slot:e_slot + len(bp_icp)] = [psi[:problem.nbc] @ bp[:, s - 1] for s in bp_icp]
    added = list(range(base + 1, extended.npar + 1))
    sol = Solution(label=start_sol.label, ty=start_sol.ty, pt=start_sol.pt, branch=start_sol.branch,
                   ntst=start_sol.ntst, ncol=start_sol.ncol, t=start_sol.t,
                   u=np.hstack([np.asarray(start_sol.u, float), w]), par=par,
                   icp=list(free) + added,
                   unames=dict(enumerate(extended.unames, 1)), parnames=dict(extended.parnames))
    sol.problem = extended
    sol.max_label = start_sol.max_label
    return sol


def extended_problem(model: Model, free):
    """The compiled :func:`bp_bvp_model`, cached as the fold's is.

    Parameters
    ----------
    model : coathanger.symbolic.model.Model
        The base problem.
    free : sequence of int
        See :func:`bp_bvp_model`.

    Returns
    -------
    coathanger.compile.CompiledProblem
    """
    from .folds import compiled_extension
    return compiled_extension(model, bp_bvp_model, tuple(free), "bp",
                              (bp_bvp_model, adjoint_names, multiplier_names, _slots))


def bp_locus(request):
    """The run of ``run(bp, ISW=2, ICP=[a, b])`` for a BVP: the branch point continued.

    Through :func:`bp_bvp_model`. PAR overrides in the constants move the
    point: its adjoint is computed where it is run.

    Parameters
    ----------
    request : coathanger.codim2.Request
        The base problem (with its symbolic model), the BP and the run's
        constants (ICP: the locus run's).

    Returns
    -------
    coathanger.codim2.ExtendedRun
        Its solutions hold (u, w), the multipliers, b and the e_j; its check
        raises :class:`~coathanger.errors.RunError` (with the diagram) where
        |b| reached SLACK_TOLERANCE (the points are no longer branch points).

    Raises
    ------
    coathanger.errors.RunError
        Not a BP, too few parameters, no symbolic model, or no adjoint null
        vector.
    """
    from .constants import free_parameter_count
    problem, start_sol, consts = request.problem, request.point, request.constants
    check_bp_restart(start_sol, "for a BVP")
    nfpar = free_parameter_count(4, problem.ndim, problem.nbc, problem.nint)
    free, bp_icp = bp_parameters(nfpar, start_sol.icp, consts["ICP"])
    if problem.model is None:
        raise RunError(f"ISW = 2 at a BP of {problem.name!r}: the problem has no symbolic model to "
                       "generate the BP system from")
    extended = extended_problem(problem.model, bp_icp)
    if consts["PAR"]:
        # PAR overrides move the point: its adjoint is looked for where it is run
        start_sol = start_sol.copy()
        start_sol.par = np.array(start_sol.par, float)
        for i, v in consts["PAR"].items():
            start_sol.par[int(i) - 1] = float(v)
    start = bp_start(problem, start_sol, extended, free, bp_icp)
    slack_slot = next(s for s, name in extended.parnames.items() if name == SLACK)
    c = consts.copy()
    for key in ("NDIM", "NBC", "NINT", "NPAR", "IRS", "THU", "U", "PAR", "unames", "parnames"):
        if key in c:
            del c[key]
    c["ISW"] = 1
    c["ICP"] = start.icp
    uzstop = {int(k): list(v) for k, v in dict(c["UZSTOP"]).items()}
    uzstop[slack_slot] = uzstop.get(slack_slot, []) + [-SLACK_TOLERANCE, SLACK_TOLERANCE]
    c["UZSTOP"] = uzstop

    def check(d):
        slack = d[0].par[:, slack_slot - 1]
        if len(slack) and np.max(np.abs(slack)) >= SLACK_TOLERANCE * (1 - 1e-9):
            at = int(np.argmax(np.abs(slack) >= SLACK_TOLERANCE * (1 - 1e-9)))
            raise RunError(f"ISW = 2 at BP {start_sol.label}: the slack b of the BP system reached "
                           f"{slack[at]:.3g} at point {at + 1}: the continued points are not branch points "
                           "(ISW = 2 at a BP needs a problem whose structure, e.g. a symmetry, keeps "
                           "them in two parameters; a generic BP needs three)", d)
    return ExtendedRun(extended, start, c, check)
