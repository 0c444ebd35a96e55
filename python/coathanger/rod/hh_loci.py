"""Hamiltonian-Hopf loci of b1 in (R, B) at omega = gamma = 0 (paper Section 6.3, Fig. 20).

With omega = gamma = 0 the rod's eigenvalue problem keeps only lam-even terms,
so ``rod_eig30`` (the 18 rod states and the imaginary part v_i of the
eigenfunction at lam = i lam_i, its measure nu_i = int w.v_i ds fixed) is the
eigenvalue problem exactly. Continued in B with lam_i free, it follows one
imaginary eigenvalue; where two of them collide and leave the axis (a
Hamiltonian-Hopf point) the two curves lam_i(B) join in a fold in B. So a HH
point is an LP of that run, and its locus in (R, B) is the fold continued with
ICP = [B, R] (lam_i free; ISW = 2, :mod:`coathanger.folds`).

Start points: b1 (continued from BP1 with the centring statics) at a load
beside each HH point at R = 0.55 (:data:`SEEDS`); the 30-dim solution there
from the homotopy's steps 1-2 (the BP of the imaginary system nearest the
expected eigenvalue, its eigenfunction grown to nu_i = 1); then the run in B
to the LP. The locus, continued both ways from there, ends where the HH
meets the pitchfork B = pi^3 sqrt(R) (b1's amplitude -> 0): there the
colliding pair reaches lam = 0 and the fold system is singular, so the end is
extrapolated to lam_i = 0 from points pinned at small lam_i (:func:`half_locus`).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import driver, stability
from .eigen_homotopy import rod_homotopy
from ..runner import run

__all__ = ["SEEDS", "Seed", "hh_point", "locus", "compute_loci", "pitchfork_B", "amplitude"]

#: R of the paper's Figs 18-20
R_PAPER = 0.55


@dataclass(frozen=True)
class Seed:
    """Where a HH point at R = 0.55 is approached from: a load on b1 beside it,
    the eigenvalue expected there, which way B goes to the collision, and the
    locus it belongs to (H_ij: the i-th and j-th eigenvalue along the axis)."""
    name: str
    B: float
    lam_i: float
    direction: int


#: the four HH points of b1 at R = 0.55 (tests/stability_points.py, fig18:
#: 23.1889, 23.3016, 23.6476, 54.6904), each approached from the stable side
SEEDS = (Seed("H12", 23.1, 2.0, +1), Seed("H12", 56.0, 6.2, -1),
         Seed("H56", 23.25, 63.0, +1), Seed("H56", 23.7, 63.3, -1))

#: the locus runs (arclength in B, R, lam_i and the 60 components)
LOCUS_CONSTANTS = {"ILP": 0, "ISP": 0, "STOP": [], "NMX": 600, "NPR": 1, "DS": 0.05, "DSMAX": 5.0,
                   "DSMIN": 1e-7, "EPSL": 1e-11, "EPSU": 1e-11}


def pitchfork_B(R, n=1):
    """B = (n pi)^3 sqrt(R): the n-th pitchfork of the straight rod (char_coat)."""
    return (n * math.pi) ** 3 * np.sqrt(R)


def amplitude(sol) -> float:
    """b1's size: max |x| + max |y| of the base part (0 on the straight rod)."""
    u = np.asarray(sol.u, float)
    return float(np.max(np.abs(u[:, 0])) + np.max(np.abs(u[:, 1])))


def b1_solutions(R, Bs, constants=None):
    """b1 at R (from BP1, the centring statics) at the loads Bs (UZ points)."""
    params = {**driver.DEFAULT_PARAMS, "R": R}
    consts = {**driver.DEFAULT_CONSTANTS, **(constants or {})}
    bp, B1 = stability.helical_start(1, params, consts)
    d = driver.helical_branch(bp, 1, B_stop=max(Bs) + 1.0, constants={**consts, "UZR": {"B": list(Bs)}})
    sols = {round(float(s.par[0]), 9): s for s in d[0].solutions if s.ty_name == "UZ"}
    return B1, [sols[round(float(b), 9)] for b in Bs]


def hh_point(h, base, seed: Seed, B_min):
    """The LP of rod_eig30 in B (lam_i free) reached from the b1 solution ``base``
    at seed.B: the HH point. Returns (LP solution, seconds)."""
    t0 = time.perf_counter()
    slot = h.slots["lam_i"] - 1
    _, bps = h.branch_points(base, seed.lam_i + 0.6, lam_i_min=max(seed.lam_i - 0.9, 0.0))
    if not bps:
        raise RuntimeError(f"{seed.name}: no eigenvalue near {seed.lam_i} i at B = {seed.B}")
    bp = min(bps, key=lambda s: abs(s.par[slot] - seed.lam_i))
    grown = h.grow_imaginary(bp).solution
    d = run(grown, ICP=["B", "lam_i"], ILP=1, ISP=0, DS=0.002 * seed.direction, DSMAX=0.05,
            DSMIN=1e-6, NMX=400, STOP=["LP1"], RL0=B_min, RL1=2 * seed.B + 10.0)
    lps = [s for s in d[0].solutions if s.ty_name == "LP"]
    if not lps:
        raise RuntimeError(f"{seed.name}: no fold in B from B = {seed.B} ({d.message})")
    return lps[0], time.perf_counter() - t0


def locus(lp, ds, **constants):
    """The fold ``lp`` continued in (B, R) (lam_i free), one way (sign of ds)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run(lp, ISW=2, ICP=["B", "R"], **{**LOCUS_CONSTANTS, "DS": ds, **constants})


@dataclass
class Locus:
    """One HH locus: its points (R, B, lam_i, b1's amplitude), its ends on the
    pitchfork, the HH points at the start R it passes, and the run statistics."""
    name: str
    R: list = field(default_factory=list)
    B: list = field(default_factory=list)
    lam_i: list = field(default_factory=list)
    amplitude: list = field(default_factory=list)
    ends: list = field(default_factory=list)
    end_details: list = field(default_factory=list)
    stops: list = field(default_factory=list)
    seeds: list = field(default_factory=list)
    crossings: list = field(default_factory=list)
    points: int = 0
    seconds: float = 0.0
    solutions: list = field(default_factory=list)

    def as_json(self):
        return {"name": self.name, "R": self.R, "B": self.B, "lam_i": self.lam_i,
                "amplitude": self.amplitude, "ends": self.ends, "end_details": self.end_details,
                "stops": self.stops, "seeds": self.seeds, "crossings": self.crossings, "points": self.points, "seconds": self.seconds,
                "seconds_per_point": self.seconds / max(self.points, 1)}


#: the locus runs go in pieces of PIECE_NMX steps, rescaled in between (_rescaled)
PIECE_NMX, MAX_PIECES = 150, 8


def _rescaled(sol):
    """A locus solution with the eigenfunction v_i scaled to max |v_i| = 1 (nu_i
    with it: the system is linear in v_i) and the null vector's eigen part
    with it, (v, d_lam_i) renormalised: the same point of the locus."""
    from ..results import Solution, auto_l2norm
    names = {v: k for k, v in sol.parnames.items()}
    u, par = np.array(sol.u, float), np.array(sol.par, float)
    n = 18                                   # rod states; then v_i (12), then the null vector (30)
    c = 1.0 / np.max(np.abs(u[:, n:n + 12]))
    u[:, n:n + 12] *= c
    u[:, n + 12 + n:] *= c                   # the null vector's v_i part
    par[names["nu_i"] - 1] *= c
    norm = math.hypot(auto_l2norm(sol.t, u[:, n + 12:], sol.ncol), par[names["d_lam_i"] - 1])
    u[:, n + 12:] /= norm
    par[names["d_lam_i"] - 1] /= norm
    out = Solution(label=sol.label, ty=sol.ty, pt=sol.pt, branch=sol.branch, ntst=sol.ntst,
                   ncol=sol.ncol, t=sol.t, u=u, par=par, icp=list(sol.icp),
                   unames=dict(sol.unames), parnames=dict(sol.parnames))
    out.problem, out.constants, out.max_label = sol.problem, sol.constants, sol.max_label
    return out


#: nu(v_i) / max |v_i| below which a locus run is stopped (half_locus): the
#: measure of the colliding eigenfunction crosses 0 there (0.12 at H12's start)
MEASURE_FLOOR = 1e-4

#: lam_i where a locus run stops near its end, and the values it is pinned at
#: there for the extrapolation to lam_i = 0 (the end; see half_locus)
END_APPROACH = 0.5
END_PINS = (0.45, 0.4, 0.35, 0.3, 0.25, 0.2)


def half_locus(lp, ds, R_marks=(), **constants):
    """The locus from ``lp`` one way, up to its end on the pitchfork.

    Towards the pitchfork the colliding pair moves to lam = 0 (the HH meets
    the pitchfork's zero eigenvalue) and the fold system becomes singular
    there, so the end is not computed directly: the run stops at
    lam_i = END_APPROACH, then lam_i is made the continuation parameter and
    pinned at END_PINS (UZ points; Newton with lam_i fixed); B and R are
    smooth in lam_i^2 there, and the end is the polynomial through the pins in
    lam_i^2 at 0 (degree len(pins) - 1; the degree-one-lower fit through the
    smallest pins gives the extrapolation's error estimate).

    The measures nu = int exp(z)(x^t + y^t + alpha_3) of rod_eig30 are a fixed
    functional: where the colliding eigenfunction's measure crosses 0 the fold
    system (nu_i fixed) has no solution and the run is stopped there (below
    MEASURE_FLOOR after a rescaling): end dict with kind "measure_zero", not
    an end of the locus.

    Returns (solutions in order, end dict (kind "pitchfork" or "measure_zero")
    or None, points, seconds)."""
    sols, points, seconds = [], 0, 0.0
    start, kw = lp, {"ISW": 2, "ICP": ["B", "R"], "DS": ds}
    for _ in range(MAX_PIECES):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            d = run(start, **{**LOCUS_CONSTANTS, "NMX": PIECE_NMX, "UZR": {"R": list(R_marks)},
                              "UZSTOP": {"lam_i": [END_APPROACH]}, **kw, **constants})
        br = d[0]
        sols.extend(br.solutions if not sols else br.solutions[1:])
        points, seconds = points + len(br), seconds + br.stats.seconds
        last = sols[-1]
        if last.ty_name == "UZ" and abs(last.parameter("lam_i") - END_APPROACH) < 1e-9:
            break
        if last.ty_name != "EP" or last.pardot is None:
            return sols, None, points, seconds
        # the eigenfunction (its measure nu_i fixed) grows along the locus and with
        # it the eigen part of the null vector, so that the steps shrink: rescale
        start = _rescaled(last)
        ratio = abs(start.parameter("nu_i"))          # nu(v_i) / max |v_i| there
        if ratio < MEASURE_FLOOR:
            # the colliding eigenfunction's measure crosses 0 here: with nu_i fixed
            # the fold system has no solution at that point and the pieces only
            # approach it (docs/loci.md): a stop of this normalisation, not an end
            return sols, {"kind": "measure_zero", "R": float(last.parameter("R")),
                          "B": float(last.parameter("B")), "lam_i": float(last.parameter("lam_i")),
                          "nu_ratio": ratio}, points, seconds
        kw = {"ISW": 1, "ICP": list(last.icp),
              "DS": float(np.copysign(LOCUS_CONSTANTS["DS"], last.pardot[0]))}
    else:
        return sols, None, points, seconds
    icp = list(last.icp)
    slot = {v: k for k, v in last.parnames.items()}["lam_i"]
    icp = [slot] + [i for i in icp if i != slot]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        dp = run(last, ICP=icp, ISW=1, **{**LOCUS_CONSTANTS, "DS": -0.02, "DSMAX": 0.05,
                                           "EPSL": 1e-10, "EPSU": 1e-10, "NMX": 200, **constants,
                                           "UZR": {"lam_i": list(END_PINS[:-1])},
                                           "UZSTOP": {"lam_i": [END_PINS[-1]]}})
    pins = [x for x in dp[0].solutions if x.ty_name == "UZ"]
    points += len(dp[0])
    seconds += dp[0].stats.seconds
    sols.extend(pins)
    if len(pins) < 4:
        return sols, None, points, seconds
    li2 = np.array([x.parameter("lam_i") ** 2 for x in pins])
    end = {"kind": "pitchfork", "pins": [[float(x.parameter("lam_i")), float(x.parameter("R")), float(x.parameter("B")),
                     amplitude(x)] for x in pins]}
    for name in ("R", "B"):
        y = np.array([x.parameter(name) for x in pins])
        full = float(np.polyval(np.polyfit(li2, y, len(pins) - 1), 0.0))
        low = float(np.polyval(np.polyfit(li2[-(len(pins) - 1):], y[-(len(pins) - 1):], len(pins) - 2), 0.0))
        end[name], end[f"{name}_error"] = full, abs(full - low)
    amp = np.array([amplitude(x) for x in pins])
    end["amplitude"] = float(np.polyval(np.polyfit(li2, amp, len(pins) - 1), 0.0))
    end["kind"] = end_kind(end)
    return sols, end, points, seconds


def end_kind(end):
    """'pitchfork' where b1's amplitude, extrapolated to lam_i = 0 like R and B,
    vanishes (below AMPLITUDE_FLOOR times its largest value at the pins); else
    'lam_i_zero_off_pitchfork': the pair reaches lam = 0 on a finite b1 (seen on
    H12 from (0.55, 54.69), which runs to R -> 0: not analysed)."""
    top = max(p[3] for p in end["pins"])
    return "pitchfork" if abs(end["amplitude"]) < AMPLITUDE_FLOOR * top else "lam_i_zero_off_pitchfork"


#: the amplitude at an end on the pitchfork, relative to the pins' (end_kind)
AMPLITUDE_FLOOR = 1e-3


def compute_loci(R=R_PAPER, seeds=SEEDS, constants=None):
    """Every locus through the HH points of ``seeds`` at R: {'loci': [...], 'hh_points': [...]}.

    A seed whose HH point already lies on a computed locus (the locus passes
    its (R, B) to 1e-6) is not continued again."""
    B1, bases = b1_solutions(R, [s.B for s in seeds])
    B_min_run = B1 + 1e-4
    h = rod_homotopy(constants)
    slot = h.slots["lam_i"] - 1
    hh = []
    for seed, base in zip(seeds, bases):
        lp, sec = hh_point(h, base, seed, B_min_run)
        hh.append({"name": seed.name, "R": float(lp.par[5]), "B": float(lp.par[0]),
                   "lam_i": float(lp.par[slot]), "seconds": sec, "solution": lp})
    loci = []
    for p in hh:
        on = next((lo for lo in loci if _passes(lo, p["R"], p["B"])), None)
        if on is not None:
            on.seeds.append([p["R"], p["B"]])
            continue
        lo = Locus(p["name"], seeds=[[p["R"], p["B"]]])
        halves = []
        for ds in (-LOCUS_CONSTANTS["DS"], LOCUS_CONSTANTS["DS"]):
            sols, end, n, sec = half_locus(p["solution"], ds, R_marks=[R])
            halves.append(sols)
            lo.points += n
            lo.seconds += sec
            if end is not None and end["kind"] == "pitchfork":
                lo.ends.append([end["R"], end["B"]])
                lo.end_details.append(end)
            elif end is not None:
                lo.stops.append(end)
        ordered = halves[0][::-1] + halves[1][1:]
        lo.solutions = ordered
        lo.R = [float(s.par[5]) for s in ordered]
        lo.B = [float(s.par[0]) for s in ordered]
        lo.lam_i = [float(s.par[slot]) for s in ordered]
        lo.amplitude = [amplitude(s) for s in ordered]
        # where the locus crosses the start R again (UZ points): the other HH points there
        lo.crossings = [[float(s.par[5]), float(s.par[0]), float(s.par[slot])]
                        for s in ordered if s.ty_name == "UZ" and abs(s.par[5] - R) <= 1e-9 * R]
        loci.append(lo)
    for p in hh:
        p.pop("solution")
    return {"branch_point": B1, "hh_points": hh, "loci": loci}


def _passes(lo, R, B, tol=1e-6):
    """Whether the locus crosses R (a UZ point) within tol (relative) of B."""
    return any(abs(r - R) <= tol * abs(R) and abs(b - B) <= tol * abs(B) for r, b, _ in lo.crossings)
