"""Drivers for the rod of the paper: the straight branch, its branch points,
and the helical branches switched onto from them.

Which 18th boundary condition at s = 1 (:func:`end_conditions`):

* chi = 0, omega = 0 (problem ``rod``): the straight rod carries y(1) = 0
  (ENDBC = 0), since the centring condition k1 y(1) = 1 - d33(1)^2 is 0/0
  there. A helical branch is left from the branch point with y(1) = 0 for a
  few steps, then restarted with the centring condition (ENDBC = 1), exactly
  as Section 6.1 of the paper does.
* chi = 0, omega /= 0 (``rod_int``): the pin y(1) = 0 is felt by centrifugal
  forces and moves the branch points (28.43 instead of 29.75 at omega = 2),
  so the last condition is the integral centring int_0^1 y ds = 0: regular on
  the straight rod and exact on centred helices.
* chi /= 0 (``rod``, ENDBC = 2 throughout): the sliding condition F(1).e2 = 0
  of the paper. The two ends' in-plane conditions act along different
  directions and fix both translations, so the sliding condition is regular
  on the straight rod and holds on every twisted helix, while y(1) = 0 would
  be a real pin excluding the helices and int y ds = 0 is not satisfied by
  them (it is sign r sin(chi)/Omega).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..problems import rod as rod_model
from ..runner import RunError, run
from . import exact

#: The rod's physical parameters (the model's, without the ENDBC selector) and defaults.
ROD_PARAMS = tuple(k for k in rod_model.PARNAMES if k != "ENDBC")
DEFAULT_PARAMS = {k: rod_model.DEFAULTS[k] for k in ROD_PARAMS}
#: Discretisation and tolerances of the scenes (accuracy: see docs/results.md).
DEFAULT_CONSTANTS = {"NTST": 16, "NCOL": 6, "IAD": 0, "EPSL": 1e-10, "EPSU": 1e-10,
                     "EPSS": 1e-8, "ITNW": 9, "NWTN": 1}
#: The parameters the exact formulas take (all but B).
EXACT_KEYS = ("T", "omega", "chi", "P", "R", "Gamma")


def radius(branch) -> np.ndarray:
    """Helix radius r/L at every point of a branch.

    The distance of x(0) from the e3 axis, signed by y(0) (a centred helix
    starts at x = 0, y = r).

    Parameters
    ----------
    branch : coathanger.results.Branch
        A branch of the rod (its ``u0``, shape (npoints, 18)).

    Returns
    -------
    ndarray, shape (npoints,)
    """
    x0, y0 = branch.u0[:, 0], branch.u0[:, 1]
    return np.sign(y0) * np.hypot(x0, y0)


def solution_radius(sol) -> float:
    """Helix radius r/L of one solution, as :func:`radius` reads it.

    Parameters
    ----------
    sol : coathanger.results.Solution
        A solution of the rod (its ``u``, shape (nnodes, 18)).

    Returns
    -------
    float
    """
    return float(np.sign(sol.u[0, 1]) * np.hypot(sol.u[0, 0], sol.u[0, 1]))


def end_conditions(params):
    """The problem and the 18th boundary condition for these parameters.

    Parameters
    ----------
    params : dict
        The rod's parameters by name (B, T, omega, chi, P, R, Gamma); missing
        ones take the model's defaults.

    Returns
    -------
    problem : {'rod', 'rod_int'}
    endbc_straight, endbc_helix : float or None
        ENDBC on the straight rod and on the helices; None for ``rod_int``
        (which has no ENDBC).
    """
    if params.get("chi", 0.0) != 0.0:
        return "rod", float(rod_model.ENDBC_SLIDE), float(rod_model.ENDBC_SLIDE)
    if params.get("omega", 0.0) != 0.0:
        return "rod_int", None, None
    return "rod", float(rod_model.ENDBC_PIN), float(rod_model.ENDBC_CENTRE)


def problem_for(params) -> str:
    """'rod' unless whirl without twist needs 'rod_int' (see :func:`end_conditions`).

    Parameters
    ----------
    params : dict
        The rod's parameters by name (B, T, omega, chi, P, R, Gamma); missing
        ones take the model's defaults.

    Returns
    -------
    str
    """
    return end_conditions(params)[0]


def rod_parameters(params, **extra):
    """The rod's parameters by name: the defaults, the rod's entries of ``params``, then ``extra``.

    Parameters
    ----------
    params : dict
        Settings; entries that are not rod parameters (:data:`ROD_PARAMS`) are left out.
    **extra
        Parameters set last.

    Returns
    -------
    dict of str to float
    """
    p = dict(DEFAULT_PARAMS)
    p.update({k: v for k, v in params.items() if k in ROD_PARAMS})
    p.update(extra)
    return p


@dataclass
class StraightBranch:
    """The straight rod continued in B, with its branch points.

    Attributes
    ----------
    diagram : coathanger.results.BifurcationDiagram
        The run.
    branch_points : list of coathanger.results.Solution
        The located branch points, in order along the branch.
    """
    diagram: object
    branch_points: list = field(default_factory=list)   # Solution objects, in order


def straight_branch(params, constants=None, *, B_max=None, nbp=6, problem=None) -> StraightBranch:
    """Continue the straight rod in B from params['B'] and locate nbp branch points.

    Parameters
    ----------
    params : dict
        The rod's parameters by name (B, T, omega, chi, P, R, Gamma); missing
        ones take the model's defaults.
    constants : dict, optional
        AUTO constants over :data:`DEFAULT_CONSTANTS` (``DSMAX_STRAIGHT``: the
        largest step on this branch).
    B_max : float, optional
        Upper bound of B; by default a little beyond the exact (nbp+1)-th
        branch point.
    nbp : int, optional
        Number of branch points: the run stops at the nbp-th.
    problem : str, optional
        The problem; by default :func:`problem_for` of params.

    Returns
    -------
    StraightBranch

    Raises
    ------
    coathanger.runner.RunError
        No point was computed.
    """
    constants = {**DEFAULT_CONSTANTS, **(constants or {})}
    default_problem, endbc, _ = end_conditions(params)
    problem = problem or default_problem
    if B_max is None:
        try:
            keep = {k: params[k] for k in EXACT_KEYS if k in params}
            top = max(exact.branch_point(n, **keep) for n in range(nbp - 1, nbp + 1))
        except ValueError:  # R /= 1 with T, omega or chi: no formula
            top = (nbp * math.pi) ** 3 * math.sqrt(params.get("R", 1.0))
        B_max = 1.08 * abs(top) + 50.0
    extra = {"ENDBC": endbc} if problem == "rod" else {}
    own = dict(ICP=["B"], PAR=rod_parameters(params, **extra), ISP=2, ILP=0, STOP=[f"BP{nbp}"],
               RL1=B_max, DS=1.0, DSMAX=constants.pop("DSMAX_STRAIGHT", 150.0), NMX=2000)
    d = run(problem, **_merged(own, {k: v for k, v in constants.items() if k != "DSMAX"}))
    if not len(d[0]):
        raise RunError(f"the straight rod: no point computed: {d.message}", d)
    return StraightBranch(d, [s for s in d[0].solutions if s.ty_name == "BP"])


def step_pieces(B0, expected, B_max, fraction=0.5, merge=2.0):
    """Pieces of the straight branch with their own largest step, from the expected BPs.

    Two branch points inside one step cancel in the determinant's sign, so a
    step must stay below the gap to the next BP; the gaps grow (as n^2 for
    B_n ~ (n pi)^3), so a single DSMAX below the first gap wastes steps
    further on. A piece ends halfway between two expected BPs, and its
    steps are at most ``fraction`` of the smallest gap next to a BP inside
    it; neighbouring gaps within a factor ``merge`` share a piece.

    Parameters
    ----------
    B0 : float
        Start of the branch.
    expected : list of float
        The expected branch points above B0, increasing.
    B_max : float
        End of the last piece.
    fraction : float, optional
        Largest step as a fraction of the smallest gap.
    merge : float, optional
        Gaps within this factor of the piece's smallest share the piece.

    Returns
    -------
    list of (float, float)
        (end B, DSMAX) per piece, in order.
    """
    bs = [b for b in expected if b > B0]
    if len(bs) < 2:
        return [(B_max, math.inf)]
    gaps = [b - a for a, b in zip(bs, bs[1:])]
    pieces, smallest = [], gaps[0]
    for k, gap in enumerate(gaps):
        end = 0.5 * (bs[k] + bs[k + 1])
        if end >= B_max:
            break
        if gap > merge * smallest:
            # BP k+1 starts a new piece: the old one ends halfway before it
            pieces.append((end, fraction * smallest))
            smallest = gap
        else:
            smallest = min(smallest, gap)
    pieces.append((B_max, fraction * smallest))
    return pieces


def straight_branch_pieces(params, constants=None, *, pieces, nbp=6, problem=None) -> StraightBranch:
    """:func:`straight_branch` as consecutive runs, each with its own largest step.

    Each piece restarts at the end (EP at its bound) of the one before and
    starts with its largest step (the straight rod is solved exactly by the
    predictor); the pieces are joined into one branch.

    Parameters
    ----------
    params : dict
        As :func:`straight_branch`.
    constants : dict, optional
        As :func:`straight_branch` (``DSMAX_STRAIGHT`` is replaced by the pieces').
    nbp : int, optional
        As :func:`straight_branch`.
    problem : str, optional
        As :func:`straight_branch`.
    pieces : list of (float, float)
        (end B, largest step in B) per piece (:func:`step_pieces`); the last
        end is B_max. The step in arclength is scaled by sqrt(THL of B); a
        DS given in the constants caps each piece's first step.

    Returns
    -------
    StraightBranch

    Raises
    ------
    coathanger.runner.RunError
        A piece computed no point.
    """
    constants = {**DEFAULT_CONSTANTS, **(constants or {})}
    constants.pop("DSMAX_STRAIGHT", None)
    # Steps are arclength, at least sqrt(THL_B) |dB|: a bound on dB is one on
    # the arclength scaled by that weight.
    thl = constants.get("THL") or {}
    scale = math.sqrt(float(thl.get("B", thl.get(1, 1.0)))) if isinstance(thl, dict) else 1.0
    pieces = [(end, scale * dsmax) for end, dsmax in pieces]
    given_ds = abs(constants["DS"]) if "DS" in constants else math.inf
    end, dsmax = pieces[0]
    first = straight_branch(params, {**constants, "DSMAX_STRAIGHT": dsmax, "DS": min(dsmax, given_ds)},
                            B_max=end, nbp=nbp, problem=problem)
    d, parts = first.diagram, [first.diagram[0]]
    found = len(first.branch_points)
    keep = {k: v for k, v in constants.items() if k not in ("DSMAX", "DS")}
    for end, dsmax in pieces[1:]:
        b = parts[-1]
        if found >= nbp or d.status != 0 or not b.solutions or b.ty_names[-1] != "EP":
            break
        d = run(b.solutions[-1], **_merged(dict(DS=min(dsmax, given_ds), DSMAX=dsmax, RL1=end, NMX=2000,
                                                 STOP=[f"BP{nbp - found}"]), keep))
        if not len(d[0]):
            raise RunError(f"the straight rod: no point computed after B = {b.par[-1, 0]:g}: "
                           f"{d.message}", d)
        parts.append(d[0])
        found += sum(1 for s in d[0].solutions if s.ty_name == "BP")
    joined = _join(parts)
    d.branches[0] = joined
    d.status, d.message = joined.status, joined.message
    return StraightBranch(d, [s for s in joined.solutions if s.ty_name == "BP"])


def helical_branch(bp, n, *, B_stop=None, r_stop=None, constants=None, problem=None,
                   direction=1, nmx=400, leave=(2, 0.05), centre_in_branch=False):
    """The helical branch b_n from its branch point ``bp`` up to B = B_stop.

    n is the branch's number in Appendix B (Omega = n pi + chi), used for the
    arclength scales. B may increase or decrease along the branch: the stop
    B_stop is the bound on its side, the other bound lies as far beyond B_n.
    A branch on which B does not move (n = 0 with T = 0: B(theta) is constant)
    is stopped at the radius |r| >= r_stop instead: it is continued in pieces
    of a few steps, joined into one branch that ends (EP) at the first point
    past r_stop.

    Parameters
    ----------
    bp : coathanger.results.Solution
        The branch point on the straight rod.
    n : int
        Branch number.
    B_stop, r_stop : float, optional
        The stop: exactly one of them.
    constants : dict, optional
        AUTO constants over :data:`DEFAULT_CONSTANTS`; DS and NMX are those of
        the branch itself.
    problem : str, optional
        The problem; by default that of ``bp``.
    direction : {1, -1}, optional
        Side of the pitchfork taken when leaving a pinned straight rod.
    nmx : int, optional
        Largest number of points.
    leave : (int, float), optional
        Steps and their length (the driver's arclength) of the pinned run
        leaving the straight rod (chi = omega = 0), before the centring.
    centre_in_branch : bool, optional
        Centre the helix by the branch run's own starting Newton (at fixed B,
        ENDBC changed) instead of a separate one-point run: two
        factorisations fewer; ``d.start_solution`` is then None.

    Returns
    -------
    coathanger.results.BifurcationDiagram
        The centred part (the short pinned run that leaves the straight rod is
        not a centred helix and is left out); for the pinned start
        (chi = omega = 0) its first point, the first centred helix, is
        ``d.start_solution``.

    Raises
    ------
    ValueError
        Neither or both of B_stop and r_stop given.
    coathanger.runner.RunError
        Leaving the branch point or centring the helix failed.
    """
    if (B_stop is None) == (r_stop is None):
        raise ValueError("helical_branch: give exactly one of B_stop and r_stop")
    constants = {**DEFAULT_CONSTANTS, **(constants or {})}
    chi = float(bp.par[3])
    problem = problem or (bp.problem.name if bp.problem is not None else "rod")
    pinned = problem == "rod" and float(bp.par[7]) == rod_model.ENDBC_PIN
    B_n = float(bp.par[0])
    # Arclength in natural units: B and the forces (~ B r) scaled by B_n (or by
    # the branch's extent in B when that is much larger, as for B_n near 0),
    # moments (~ curvature) by Omega = n pi + chi, so a step is a fraction of the branch.
    extent = 0.0 if B_stop is None else 0.2 * abs(B_stop - B_n)
    b_scale = max(abs(B_n), extent, 1.0)
    m_scale = max(abs(n * math.pi + chi), 0.1)
    thl = {"B": 1.0 / b_scale ** 2}
    thu = {"F1": 1.0 / b_scale ** 2, "F2": 1.0 / b_scale ** 2, "F3": 1.0 / b_scale ** 2,
           "M1": 1.0 / m_scale ** 2, "M2": 1.0 / m_scale ** 2, "M3": 1.0 / m_scale ** 2}
    if B_stop is not None:
        far = B_stop - B_n
        bounds = {"RL0": min(B_stop, B_n - far), "RL1": max(B_stop, B_n - far)}
    else:
        bounds = {"RL0": B_n - 1e3 * b_scale, "RL1": B_n + 1e3 * b_scale}
    dsmax = constants.pop("DSMAX", 0.2)
    # A given DS / NMX is the step / length of the branch itself; the short
    # runs leaving the BP and centring the helix keep their own.
    ds = constants.pop("DS", 0.02)
    ds = math.copysign(min(abs(ds), dsmax), ds)    # one DS for all runs of a scene: within DSMAX here
    nmx = constants.pop("NMX", nmx)
    common = _merged(dict(THL=thl, THU=thu, ISP=0, ILP=0, NMX=nmx, **bounds), constants)
    if pinned:
        # Far enough from the straight rod that the centring condition is
        # well conditioned (it degenerates as the amplitude goes to zero).
        steps, length = leave
        leave = run(bp, ISW=-1, DS=direction * length, DSMAX=length, **(common | {"NMX": steps + 1}))
        _check(leave, f"leaving BP{n} with y(1) = 0")
    if pinned and centre_in_branch:
        # A new ENDBC: the branch run starts with Newton at fixed B and is
        # oriented to increasing B, as the separate centring run below.
        start = leave[0].solutions[-1]
        first = dict(PAR={"ENDBC": float(rod_model.ENDBC_CENTRE)}, ICP=["B"], DS=ds)
    elif pinned:
        # Centre it at the same B (one corrected point, kept as its EP), then
        # continue the centred branch from there along its own tangent.
        centred = run(leave[0].solutions[-1], PAR={"ENDBC": float(rod_model.ENDBC_CENTRE)},
                      ICP=["B"], DS=0.02, DSMAX=dsmax, **(common | {"NMX": 1}))
        _check(centred, f"centring the helix next to BP{n}")
        start = centred[0].solutions[-1]
        first = dict(DS=ds)
    else:
        start, first = bp, dict(ISW=-1, ICP=["B"], DS=direction * ds)
    if B_stop is not None:
        d = run(start, DS=first.pop("DS"), DSMAX=dsmax, **first, **common)
    else:
        d = _run_to_radius(start, r_stop, first, dsmax, common, nmx)
    if pinned and not centre_in_branch:
        d.start_solution = start
    return d


def _merged(own, given):
    """The driver's run keywords with the caller's constants on top (THL and
    THU merged entry by entry): one value per key, never two."""
    out = dict(own)
    for k, v in given.items():
        out[k] = {**out[k], **v} if k in ("THL", "THU") and k in out and isinstance(v, dict) else v
    return out


#: points per piece of a branch continued to a radius
_PIECE = 20


def _run_to_radius(start, r_stop, first, dsmax, common, nmx):
    """Continue from ``start`` in pieces of _PIECE steps until |r| >= r_stop (or nmx points).

    The piece that passes r_stop is run again from its start up to the first
    point past r_stop, so that the branch ends there with a labelled EP."""
    pieces, kw = [], dict(first)
    while True:
        piece_start, piece_kw = start, dict(kw)
        d = run(start, DS=kw.pop("DS", 0.02), DSMAX=dsmax, **kw, **(common | {"NMX": _PIECE}))
        b = d[0]
        past = np.nonzero(np.abs(radius(b)) >= r_stop)[0]
        if past.size:
            d = run(piece_start, DS=piece_kw.pop("DS", 0.02), DSMAX=dsmax, **piece_kw,
                    **(common | {"NMX": int(past[0]) + 1}))
            pieces.append(d[0])
            break
        pieces.append(b)
        npts = sum(len(p) for p in pieces) - (len(pieces) - 1)
        if d.status != 0 or len(b) < _PIECE or npts >= nmx or not b.solutions:
            break
        start, kw = b.solutions[-1], {}   # later pieces restart along the stored direction
    joined = _join(pieces)
    d.branches[0] = joined
    d.status, d.message = joined.status, joined.message
    return d


def _join(pieces):
    """One branch from pieces that each restart at the previous one's last point."""
    if len(pieces) == 1:
        return pieces[0]
    first = pieces[0]
    rows = lambda name: np.concatenate([getattr(first, name)] +
                                       [getattr(p, name)[1:] for p in pieces[1:]])
    ty, lab = rows("ty"), rows("lab")
    # the inner pieces' EPs are ordinary points of the joined branch
    ends = np.cumsum([len(p) - (k > 0) for k, p in enumerate(pieces)])[:-1] - 1
    ty[ends], lab[ends] = 0, 0
    keep = set(int(x) for x in lab if x)
    sols = [s for p in pieces for s in p.solutions if int(s.label) in keep]
    joined = type(first)(number=first.number, icp=first.icp, ty=ty, lab=lab, par=rows("par"),
                         l2norm=rows("l2norm"), umax=rows("umax"), umin=rows("umin"),
                         u0=rows("u0"), u1=rows("u1"), solutions=sols, constants=first.constants,
                         parnames=first.parnames, unames=first.unames)
    joined.status, joined.message = pieces[-1].status, pieces[-1].message
    return joined


def _check(diagram, what):
    if diagram.status != 0 or not diagram[0].solutions:
        raise RunError(f"{what}: {diagram.message or 'no solution'}", diagram)


def stop_for_radius(n, fraction=0.99, **params) -> float:
    """B at which the exact helix of branch n reaches r = fraction/|n pi + chi|.

    Parameters
    ----------
    n : int
        Branch number.
    fraction : float, optional
        sin(theta) at the stop, in [0, 1).
    **params
        The rod's parameters (those :func:`coathanger.rod.exact.helix_B` takes are used).

    Returns
    -------
    float
    """
    keep = {k: v for k, v in params.items() if k in EXACT_KEYS}
    return float(exact.helix_B(n, math.asin(fraction), **keep))
