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
to the LP. The locus is continued both ways from there on ``rod_eig30q``
(the same equations, v_i normalised by int v_i.v_i ds = nu_i, which cannot
vanish: rod_eig30's linear measure passes 0 on H12 and H56, where those runs
stop; the LP is located again on rod_eig30q from the homotopy's solution
rescaled). A locus ends where the HH meets the pitchfork B = pi^3 sqrt(R)
(b1's amplitude -> 0), where the fold system is singular: the end is
extrapolated, to lam_i = 0 from points pinned at small lam_i where the pair
goes to 0 (H12), in b1's amplitude where it stays at a finite frequency
(H56); or it runs into the origin (R, B) -> (0, 0) along B ~ c pi^3 sqrt(R),
c != 1 (H12's second end) (:func:`half_locus`).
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

__all__ = ["SEEDS", "SYSTEMS", "Seed", "to_quadratic", "hh_point", "locus", "compute_loci", "pitchfork_B", "amplitude"]

#: R of the paper's Figs 18-20
R_PAPER = 0.55


@dataclass(frozen=True)
class Seed:
    """Where a HH point at R = 0.55 is approached from.

    Attributes
    ----------
    name : str
        The locus it belongs to (H_ij: the i-th and j-th eigenvalue along the axis).
    B : float
        A load on b1 beside the HH point.
    lam_i : float
        The eigenvalue (imaginary part) expected there.
    direction : {+1, -1}
        Which way B goes to the collision.
    """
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
    """B = (n pi)^3 sqrt(R): the n-th pitchfork of the straight rod (char_coat).

    Parameters
    ----------
    R : float or array_like, shape (m,)
        Stiffness ratio(s).
    n : int, optional
        Branch number.

    Returns
    -------
    float or ndarray, shape (m,)
    """
    return (n * math.pi) ** 3 * np.sqrt(R)


def amplitude(sol) -> float:
    """b1's size: max |x| + max |y| of the base part (0 on the straight rod).

    Parameters
    ----------
    sol : coathanger.results.Solution
        A solution of ``rod`` or of an eigen system over it.

    Returns
    -------
    float
    """
    u = np.asarray(sol.u, float)
    return float(np.max(np.abs(u[:, 0])) + np.max(np.abs(u[:, 1])))


def b1_solutions(R, Bs, constants=None):
    """b1 at R (from BP1, the centring statics) at the given loads (UZ points).

    Parameters
    ----------
    R : float
        Stiffness ratio.
    Bs : sequence of float
        Loads above BP1.
    constants : dict, optional
        AUTO constants over the driver's defaults.

    Returns
    -------
    B1 : float
        The computed branch point BP1.
    solutions : list of coathanger.results.Solution
        b1 at each load, in the order of Bs.
    """
    params = {**driver.DEFAULT_PARAMS, "R": R}
    consts = {**driver.DEFAULT_CONSTANTS, **(constants or {})}
    bp, B1 = stability.helical_start(1, params, consts)
    d = driver.helical_branch(bp, 1, B_stop=max(Bs) + 1.0, constants={**consts, "UZR": {"B": list(Bs)}})
    sols = {round(float(s.par[0]), 9): s for s in d[0].solutions if s.ty_name == "UZ"}
    return B1, [sols[round(float(b), 9)] for b in Bs]


#: the eigen systems a locus can be continued on: the homotopy's rod_eig30 (linear
#: measure nu_i = int w.v_i ds, which passes 0 on H12) and rod_eig30q (nu_i =
#: int v_i.v_i ds, no zero: the default)
LINEAR, QUADRATIC = "rod_eig30", "rod_eig30q"
SYSTEMS = (LINEAR, QUADRATIC)

#: rod states before v_i (12 components) in the eigen systems
N_ROD, N_EIGEN = 18, 12


def _check_system(system):
    if system not in SYSTEMS:
        raise ValueError(f"hh_loci: system {system!r} is not one of {SYSTEMS}")


def to_quadratic(sol):
    """A rod_eig30 solution as one of rod_eig30q (v_i scaled to int v_i.v_i ds = 1).

    Parameters
    ----------
    sol : coathanger.results.Solution
        A solution of rod_eig30.

    Returns
    -------
    coathanger.results.Solution
    """
    from ..symbolic.eigensystem import quadratic_start
    return quadratic_start(sol, N_ROD, N_EIGEN)


def hh_point(h, base, seed: Seed, B_min, system=QUADRATIC):
    """The HH point: the LP in B (lam_i free) reached from b1 at seed.B.

    The eigenfunction comes from the homotopy (rod_eig30), rescaled for
    rod_eig30q (:func:`to_quadratic`).

    Parameters
    ----------
    h : coathanger.stability.homotopy.EigenHomotopy
        The rod's homotopy.
    base : coathanger.results.Solution
        b1 at seed.B.
    seed : Seed
    B_min : float
        Lower bound of B of the run (above BP1).
    system : {'rod_eig30', 'rod_eig30q'}, optional
        The eigen system (:data:`LINEAR`, :data:`QUADRATIC`).

    Returns
    -------
    lp : coathanger.results.Solution
        The fold.
    seconds : float

    Raises
    ------
    RuntimeError
        No eigenvalue near the seed's, or no fold in B.
    """
    _check_system(system)
    t0 = time.perf_counter()
    slot = h.slots["lam_i"] - 1
    _, bps = h.branch_points(base, seed.lam_i + 0.6, lam_i_min=max(seed.lam_i - 0.9, 0.0))
    if not bps:
        raise RuntimeError(f"{seed.name}: no eigenvalue near {seed.lam_i} i at B = {seed.B}")
    bp = min(bps, key=lambda s: abs(s.par[slot] - seed.lam_i))
    grown = h.grow_imaginary(bp).solution
    if system == QUADRATIC:
        grown = to_quadratic(grown)
    d = run(grown, problem=system, ICP=["B", "lam_i"], ILP=1, ISP=0, DS=0.002 * seed.direction,
            DSMAX=0.05, DSMIN=1e-6, NMX=400, STOP=["LP1"], RL0=B_min, RL1=2 * seed.B + 10.0)
    lps = [s for s in d[0].solutions if s.ty_name == "LP"]
    if not lps:
        raise RuntimeError(f"{seed.name}: no fold in B from B = {seed.B} ({d.message})")
    return lps[0], time.perf_counter() - t0


def locus(lp, ds, **constants):
    """The fold ``lp`` continued in (B, R) (lam_i free), one way.

    Parameters
    ----------
    lp : coathanger.results.Solution
        A fold of an eigen system (:func:`hh_point`).
    ds : float
        First step; its sign is the direction.
    **constants
        AUTO constants over :data:`LOCUS_CONSTANTS`.

    Returns
    -------
    coathanger.results.BifurcationDiagram
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run(lp, ISW=2, ICP=["B", "R"], **{**LOCUS_CONSTANTS, "DS": ds, **constants})


@dataclass
class Locus:
    """One HH locus in (R, B).

    Attributes
    ----------
    name : str
        H_ij.
    R, B, lam_i, amplitude : list of float
        The points, in order along the locus (amplitude: b1's, :func:`amplitude`).
    ends : list of [float, float]
        (R, B) of its ends on the pitchfork.
    end_details : list of dict
        Their fits (:func:`half_locus`).
    stops : list of dict
        Its other ends: the origin, or a stop where rod_eig30's measure crosses 0.
    seeds : list of [float, float]
        (R, B) of the HH points at the start R it passes.
    crossings : list of [float, float, float]
        (R, B, lam_i) where it crosses the start R.
    points : int
        Continuation steps taken.
    seconds : float
        Time taken by the engine.
    solutions : list of coathanger.results.Solution
        The engine's solutions, in order.
    """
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
        """The locus as plain lists and numbers (without the solutions).

        Returns
        -------
        dict
            The attributes but ``solutions``, and ``seconds_per_point``.
        """
        return {"name": self.name, "R": self.R, "B": self.B, "lam_i": self.lam_i,
                "amplitude": self.amplitude, "ends": self.ends, "end_details": self.end_details,
                "stops": self.stops, "seeds": self.seeds, "crossings": self.crossings, "points": self.points, "seconds": self.seconds,
                "seconds_per_point": self.seconds / max(self.points, 1)}


#: the locus runs go in pieces of PIECE_NMX steps, rescaled in between (_rescaled)
PIECE_NMX, MAX_PIECES = 60, 20


def _rescaled(sol, system=LINEAR):
    """A locus solution with the eigenfunction v_i scaled to max |v_i| = 1 (nu_i
    with it: the system is linear in v_i) and the null vector's eigen part
    with it, (v, d_lam_i) renormalised: the same point of the locus. On
    rod_eig30q v_i keeps its norm (int v_i.v_i ds = nu_i fixed): only the null
    vector is renormalised."""
    from ..results import Solution, auto_l2norm
    names = {v: k for k, v in sol.parnames.items()}
    u, par = np.array(sol.u, float), np.array(sol.par, float)
    n = N_ROD                                # rod states; then v_i (12), then the null vector (30)
    c = 1.0 / np.max(np.abs(u[:, n:n + N_EIGEN])) if system == LINEAR else 1.0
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


def half_locus(lp, ds, R_marks=(), system=LINEAR, **constants):
    """The locus from ``lp`` one way, up to its end on the pitchfork.

    Towards the pitchfork the colliding pair moves to lam = 0 (the HH meets
    the pitchfork's zero eigenvalue) and the fold system becomes singular
    there, so the end is not computed directly: the run stops at
    lam_i = END_APPROACH, then lam_i is made the continuation parameter and
    pinned at END_PINS (UZ points; Newton with lam_i fixed); B and R are
    smooth in lam_i^2 there, and the end is the polynomial through the pins in
    lam_i^2 at 0 (degree len(pins) - 1; the degree-one-lower fit through the
    smallest pins gives the extrapolation's error estimate). A pair that meets
    the pitchfork at a finite frequency (H56) is stopped where b1's amplitude
    is small instead, the end fitted in the amplitude (:func:`amplitude_end`).
    Where the pins' fit puts R at 0 with b1's amplitude finite, the end is the
    origin (kind "origin", :func:`origin_limits`: H12's second end).

    The measures nu = int exp(z)(x^t + y^t + alpha_3) of rod_eig30 are a fixed
    functional: where the colliding eigenfunction's measure crosses 0 the fold
    system (nu_i fixed) has no solution and the run is stopped there (below
    MEASURE_FLOOR after a rescaling): end dict with kind "measure_zero", not
    an end of the locus (rod_eig30q's measure int v_i.v_i ds has no zero: no
    such stop).

    Parameters
    ----------
    lp : coathanger.results.Solution
        A fold of the eigen system ``system``.
    ds : float
        First step; its sign is the direction.
    R_marks : sequence of float, optional
        R values with UZ points.
    system : {'rod_eig30', 'rod_eig30q'}, optional
        The eigen system of ``lp``.
    **constants
        AUTO constants over :data:`LOCUS_CONSTANTS`.

    Returns
    -------
    solutions : list of coathanger.results.Solution
        In order along the locus.
    end : dict or None
        The end: kind "pitchfork", "origin", "lam_i_zero_off_pitchfork" or
        "measure_zero", with its (R, B) and the fit's details.
    points : int
        Continuation steps taken.
    seconds : float
        Time taken by the engine.
    """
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
        k = _first_dip(sols)
        if k is not None:
            # b1's amplitude -> 0 with the pair at a finite frequency (H56): the
            # HH meets the pitchfork (the extended system is singular there; the
            # large steps step across it onto the locus' other side)
            approach, n, sec = _approach(sols, k, system, constants)
            end = amplitude_end(approach) if approach is not None else None
            return approach or sols[:k + 1], end, points + n, seconds + sec
        if last.ty_name != "EP" or last.pardot is None:
            return sols, None, points, seconds
        # the eigenfunction (its measure nu_i fixed) grows along the locus and with
        # it the eigen part of the null vector, so that the steps shrink: rescale
        start = _rescaled(last, system)
        ratio = abs(start.parameter("nu_i"))          # nu(v_i) / max |v_i| there
        if system == LINEAR and ratio < MEASURE_FLOOR:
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
    end = {"kind": "pitchfork", "approach": "lam_i", "pins": [[float(x.parameter("lam_i")), float(x.parameter("R")), float(x.parameter("B")),
                     amplitude(x)] for x in pins]}
    for name in ("R", "B"):
        y = np.array([x.parameter(name) for x in pins])
        full = float(np.polyval(np.polyfit(li2, y, len(pins) - 1), 0.0))
        low = float(np.polyval(np.polyfit(li2[-(len(pins) - 1):], y[-(len(pins) - 1):], len(pins) - 2), 0.0))
        end[name], end[f"{name}_error"] = full, abs(full - low)
    amp = np.array([amplitude(x) for x in pins])
    end["amplitude"] = float(np.polyval(np.polyfit(li2, amp, len(pins) - 1), 0.0))
    end["kind"] = end_kind(end)
    if end["kind"] != "pitchfork" and end["R"] < ORIGIN_R:
        # R ~ lam_i^2 and B ~ lam_i there: the fits in lam_i^2 give R -> 0 and a
        # meaningless B; the end is the origin, approached along B ~ c pi^3 sqrt(R)
        end.update(origin_limits(end["pins"]), kind="origin", R_fit=end["R"], B_fit=end["B"],
                   R=0.0, B=0.0)
    return sols, end, points, seconds


#: a pitchfork end at finite frequency: b1's amplitude dips below FIT_AMPLITUDE
#: with lam_i above FINITE_LAM (_first_dip), the rerun gets below END_AMPLITUDE
#: (_approach); the end is fitted through the points below FIT_AMPLITUDE (amplitude_end)
END_AMPLITUDE, FINITE_LAM, FIT_AMPLITUDE = 0.01, 5.0, 0.05


def _first_dip(sols):
    """Index of the first local minimum of b1's amplitude below FIT_AMPLITUDE
    with the pair at a finite frequency (lam_i > FINITE_LAM), or None."""
    amps = [amplitude(x) for x in sols]
    for i in range(1, len(sols)):
        nxt = amps[i + 1] if i + 1 < len(sols) else np.inf
        if amps[i] < FIT_AMPLITUDE and amps[i] < amps[i - 1] and amps[i] <= nxt \
                and sols[i].parameter("lam_i") > FINITE_LAM:
            return i
    return None


def _approach(sols, k, system, constants):
    """The half locus ``sols`` up to its pitchfork end (the amplitude's dip at
    index k), its last stretch rerun in small steps (DSMAX = APPROACH_DSMAX)
    from the last point with amplitude above FIT_AMPLITUDE, the way the
    amplitude decreases: the points up to where it stops decreasing, dense
    enough for the fit (amplitude_end); None if no rerun gets below
    END_AMPLITUDE. Returns (solutions or None, points, seconds)."""
    amps = [amplitude(x) for x in sols]
    j = max([i for i in range(k) if amps[i] > FIT_AMPLITUDE], default=0)
    start = _rescaled(sols[j], system)
    points, seconds = 0, 0.0
    sign = float(np.copysign(1.0, sols[j].pardot[0]))
    for direction in (sign, -sign):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            d = run(start, **{**LOCUS_CONSTANTS, "ISW": 1, "ICP": list(sols[j].icp),
                              "NMX": APPROACH_NMX, "DS": 0.1 * APPROACH_DSMAX * direction,
                              "DSMAX": APPROACH_DSMAX, **constants})
        points, seconds = points + len(d[0]), seconds + d[0].stats.seconds
        fine = d[0].solutions
        fa = [amplitude(x) for x in fine]
        m = 0
        while m + 1 < len(fa) and fa[m + 1] < fa[m]:
            m += 1
        if fa[m] < END_AMPLITUDE:
            return sols[:j] + fine[:m + 1], points, seconds
    return None, points, seconds


#: the rerun of the last stretch to a pitchfork end at finite frequency (_approach)
APPROACH_DSMAX, APPROACH_NMX = 0.1, 40


def amplitude_end(sols):
    """The end on the pitchfork of a half locus whose pair stays at a finite frequency (H56).

    There b1 meets the straight rod (a BP of the base problem, where the fold
    system is singular: the small steps only crawl up to it). Near it the HH
    occurs at b1's amplitude eps ~ |R - R_end|: R, B, lam_i are smooth in the
    amplitude (B - pi^3 sqrt(R) ~ eps^2: the locus touches the pitchfork), so
    each is the least-squares polynomial (degree <= 4) in the amplitude
    through the points below FIT_AMPLITUDE (thinned to 1 % spacing), at 0; the
    fit one degree lower gives the error estimate. Whether it lies on
    B = pi^3 sqrt(R) is the check.

    Parameters
    ----------
    sols : list of coathanger.results.Solution
        The half locus up to its end.

    Returns
    -------
    dict or None
        Kind "pitchfork", ``R``, ``B``, ``lam_i`` and their ``*_error``,
        ``points_fitted``, ``amplitude_range``; None with fewer than 4 points
        to fit.
    """
    kept = []
    for x in sorted((x for x in sols if amplitude(x) < FIT_AMPLITUDE), key=amplitude):
        if not kept or amplitude(x) > 1.01 * amplitude(kept[-1]):
            kept.append(x)
    if len(kept) < 4:
        return None
    a = np.array([amplitude(x) for x in kept])
    deg = min(4, len(kept) - 2)
    end = {"kind": "pitchfork", "approach": "amplitude", "points_fitted": len(kept),
           "amplitude_range": [float(a[0]), float(a[-1])], "amplitude": 0.0}
    for name in ("R", "B", "lam_i"):
        y = np.array([x.parameter(name) for x in kept])
        full = float(np.polyval(np.polyfit(a, y, deg), 0.0))
        low = float(np.polyval(np.polyfit(a, y, deg - 1), 0.0))
        end[name], end[f"{name}_error"] = full, abs(full - low)
    return end


def origin_limits(pins):
    """The limits at an end with R -> 0 (H12's second).

    B / (pi^3 sqrt R), lam_i / sqrt R and b1's amplitude * sqrt R at the pins
    (lam_i fixed), each extrapolated to R = 0 by the polynomial (degree 2) in
    R through them: the locus runs into (R, B) = (0, 0) along
    B ~ c pi^3 sqrt(R) (c != 1: not on the pitchfork).

    Parameters
    ----------
    pins : list of (float, float, float, float)
        (lam_i, R, B, amplitude) of the pinned points, at least 3.

    Returns
    -------
    dict
        ``B_over_pitchfork_at_R0``, ``lam_i_over_sqrtR_at_R0``,
        ``amplitude_sqrtR_at_R0``.
    """
    R = np.array([p[1] for p in pins])
    out = {}
    for key, y in (("B_over_pitchfork", [p[2] / pitchfork_B(p[1]) for p in pins]),
                   ("lam_i_over_sqrtR", [p[0] / math.sqrt(p[1]) for p in pins]),
                   ("amplitude_sqrtR", [p[3] * math.sqrt(p[1]) for p in pins])):
        out[f"{key}_at_R0"] = float(np.polyval(np.polyfit(R, np.array(y), 2), 0.0))
    return out


def end_kind(end):
    """The kind of an end extrapolated to lam_i = 0.

    'pitchfork' where b1's amplitude, extrapolated to lam_i = 0 like R and B,
    vanishes (below AMPLITUDE_FLOOR times its largest value at the pins); else
    'lam_i_zero_off_pitchfork': the pair reaches lam = 0 on a finite b1 (H12's
    second half, which runs to R -> 0: :func:`half_locus` makes it "origin").

    Parameters
    ----------
    end : dict
        With ``amplitude`` (extrapolated) and ``pins`` (see :func:`origin_limits`).

    Returns
    -------
    str
    """
    top = max(p[3] for p in end["pins"])
    return "pitchfork" if abs(end["amplitude"]) < AMPLITUDE_FLOOR * top else "lam_i_zero_off_pitchfork"


#: the amplitude at an end on the pitchfork, relative to the pins' (end_kind)
AMPLITUDE_FLOOR = 1e-3

#: an off-pitchfork end whose R extrapolates below this is at the origin (origin_limits)
ORIGIN_R = 1e-6


def compute_loci(R=R_PAPER, seeds=SEEDS, constants=None, system=QUADRATIC):
    """Every locus through the HH points of ``seeds`` at R.

    A seed whose HH point already lies on a computed locus (the locus passes
    its (R, B) to 1e-6) is not continued again.

    Parameters
    ----------
    R : float, optional
        Stiffness ratio of the seeds.
    seeds : sequence of Seed, optional
    constants : dict, optional
        AUTO constants of the homotopy.
    system : {'rod_eig30', 'rod_eig30q'}, optional
        The eigen system the loci are continued on (default rod_eig30q).

    Returns
    -------
    dict
        ``branch_point`` (BP1 at R), ``hh_points`` (one dict per seed: name,
        R, B, lam_i, seconds), ``loci`` (list of :class:`Locus`).

    Raises
    ------
    ValueError
        An unknown system.
    RuntimeError
        A seed's HH point was not found.
    """
    _check_system(system)
    B1, bases = b1_solutions(R, [s.B for s in seeds])
    B_min_run = B1 + 1e-4
    h = rod_homotopy(constants)
    slot = h.slots["lam_i"] - 1
    hh = []
    for seed, base in zip(seeds, bases):
        lp, sec = hh_point(h, base, seed, B_min_run, system)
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
        for at, ds in (("first", -LOCUS_CONSTANTS["DS"]), ("last", LOCUS_CONSTANTS["DS"])):
            sols, end, n, sec = half_locus(p["solution"], ds, R_marks=[R], system=system)
            halves.append(sols)
            lo.points += n
            lo.seconds += sec
            if end is not None:
                end["at"] = at             # the end of the ordered points it closes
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
