"""Drivers for the rod of the paper: the straight branch, its branch points,
and the helical branches switched onto from them.

The straight rod carries the end condition y(1) = 0 (ENDBC = 0), since the
centring condition k1 y(1) = 1 - d33(1)^2 is 0/0 there. A helical branch is
left from the branch point with y(1) = 0 for a few steps, then restarted
with the centring condition (ENDBC = 1), exactly as Section 6.1 of the paper
does. With whirl (omega /= 0) the pin y(1) = 0 is felt by centrifugal forces
and moves the branch points (28.43 instead of 29.75 at omega = 2), so whirling
rods use ``rod_int``, whose last condition is the integral centring
int_0^1 y ds = 0: regular on the straight rod and exact on centred helices.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..runner import RunError, run
from . import exact

ROD_PARAMS = ("B", "omega", "T", "chi", "P", "R", "Gamma")
DEFAULT_PARAMS = {"B": 0.0, "omega": 0.0, "T": 0.0, "chi": 0.0, "P": 1.0e-3, "R": 1.0,
                  "Gamma": 1.0 / 1.3}
#: Discretisation and tolerances of the scenes (accuracy: see docs/results.md).
DEFAULT_CONSTANTS = {"NTST": 16, "NCOL": 6, "IAD": 0, "EPSL": 1e-10, "EPSU": 1e-10,
                     "EPSS": 1e-8, "ITNW": 9, "NWTN": 1}


def radius(branch) -> np.ndarray:
    """Helix radius r/L at every point: the distance of x(0) from the e3 axis,
    signed by y(0) (a centred helix starts at x = 0, y = r)."""
    x0, y0 = branch.u0[:, 0], branch.u0[:, 1]
    return np.sign(y0) * np.hypot(x0, y0)


def solution_radius(sol) -> float:
    return float(np.sign(sol.u[0, 1]) * np.hypot(sol.u[0, 0], sol.u[0, 1]))


def problem_for(params) -> str:
    """'rod' (the paper's pinned-then-centred end) unless whirl needs 'rod_int'."""
    return "rod_int" if params.get("omega", 0.0) != 0.0 else "rod"


def _par(params, **extra):
    p = dict(DEFAULT_PARAMS)
    p.update({k: v for k, v in params.items() if k in ROD_PARAMS})
    p.update(extra)
    return p


@dataclass
class StraightBranch:
    diagram: object
    branch_points: list = field(default_factory=list)   # Solution objects, in order


def straight_branch(params, constants=None, *, B_max=None, nbp=6, problem=None) -> StraightBranch:
    """Continue the straight rod in B from params['B'] and locate nbp branch points."""
    constants = {**DEFAULT_CONSTANTS, **(constants or {})}
    problem = problem or problem_for(params)
    if B_max is None:
        try:
            keep = {k: params[k] for k in ("T", "omega", "chi", "P", "R", "Gamma") if k in params}
            top = max(exact.branch_point(n, **keep) for n in range(nbp - 1, nbp + 1))
        except ValueError:  # R /= 1 with T, omega or chi: no formula
            top = (nbp * math.pi) ** 3 * math.sqrt(params.get("R", 1.0))
        B_max = 1.08 * abs(top) + 50.0
    extra = {"ENDBC": 0.0} if problem == "rod" else {}
    own = dict(ICP=["B"], PAR=_par(params, **extra), ISP=2, ILP=0, STOP=[f"BP{nbp}"],
               RL1=B_max, DS=1.0, DSMAX=constants.pop("DSMAX_STRAIGHT", 150.0), NMX=2000)
    d = run(problem, **_merged(own, {k: v for k, v in constants.items() if k != "DSMAX"}))
    if not len(d[0]):
        raise RunError(f"the straight rod: no point computed: {d.message}", d)
    return StraightBranch(d, [s for s in d[0].solutions if s.ty_name == "BP"])


def helical_branch(bp, n, *, B_stop, constants=None, problem=None, direction=1, nmx=400):
    """The helical branch b_n from its branch point ``bp`` up to B = B_stop.

    Returns the diagram of the centred part (the short pinned run that leaves
    the straight rod is not a centred helix and is left out); for 'rod' its
    first point, the first centred helix, is ``d.start_solution``."""
    constants = {**DEFAULT_CONSTANTS, **(constants or {})}
    problem = problem or (bp.problem.name if bp.problem is not None else "rod")
    B_n = abs(bp.par[0])
    # Arclength in natural units: B and the forces (~ B r) scaled by B_n,
    # moments (~ curvature) by n pi, so a step is a fraction of the branch.
    thl = {"B": 1.0 / B_n ** 2}
    thu = {"F1": 1.0 / B_n ** 2, "F2": 1.0 / B_n ** 2, "F3": 1.0 / B_n ** 2,
           "M1": 1.0 / (n * math.pi) ** 2, "M2": 1.0 / (n * math.pi) ** 2,
           "M3": 1.0 / (n * math.pi) ** 2}
    dsmax = constants.pop("DSMAX", 0.2)
    # A given DS / NMX is the step / length of the branch itself; the short
    # runs leaving the BP and centring the helix keep their own.
    ds = constants.pop("DS", 0.02)
    ds = math.copysign(min(abs(ds), dsmax), ds)    # one DS for all runs of a scene: within DSMAX here
    common = _merged(dict(THL=thl, THU=thu, ISP=0, ILP=0, NMX=constants.pop("NMX", nmx)), constants)
    if problem == "rod":
        # Far enough from the straight rod that the centring condition is
        # well conditioned (it degenerates as the amplitude goes to zero).
        leave = run(bp, ISW=-1, DS=direction * 0.05, DSMAX=0.05, **(common | {"NMX": 3}))
        # Centre it at the same B (one corrected point, kept as its EP), then
        # continue the centred branch from there along its own tangent.
        _check(leave, f"leaving BP{n} with y(1) = 0")
        centred = run(leave[0].solutions[-1], PAR={"ENDBC": 1.0}, ICP=["B"], DS=0.02,
                      DSMAX=dsmax, **(common | {"NMX": 1}))
        _check(centred, f"centring the helix next to BP{n}")
        start = centred[0].solutions[-1]
        d = run(start, RL1=B_stop, DS=ds, DSMAX=dsmax, **common)
        d.start_solution = start
    else:
        d = run(bp, ISW=-1, ICP=["B"], RL1=B_stop, DS=direction * ds, DSMAX=dsmax, **common)
    return d


def _merged(own, given):
    """The driver's run keywords with the caller's constants on top (THL and
    THU merged entry by entry): one value per key, never two."""
    out = dict(own)
    for k, v in given.items():
        out[k] = {**out[k], **v} if k in ("THL", "THU") and k in out and isinstance(v, dict) else v
    return out


def _check(diagram, what):
    if diagram.status != 0 or not diagram[0].solutions:
        raise RunError(f"{what}: {diagram.message or 'no solution'}", diagram)


def stop_for_radius(n, fraction=0.99, **params) -> float:
    """B at which the exact helix of branch n reaches r = fraction/(n pi)."""
    keep = {k: v for k, v in params.items() if k in ("T", "omega", "chi", "P", "R", "Gamma")}
    return float(exact.helix_B(n, math.asin(fraction), **keep))
