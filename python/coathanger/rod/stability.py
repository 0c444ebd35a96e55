"""Stability of the rod's equilibria from the direct spectrum.

* :func:`solution_on_branch` -- the rod solution on ``'straight'`` or ``'bN'`` at given parameters.
* :func:`spectrum_on_branch` -- its eigenvalues (what ``coathanger spectrum`` writes).
* :func:`point_spectrum` -- the spectrum of one solution, with a shift that is never an eigenvalue.
* :func:`representatives` -- one eigenvalue of each pair +-lambda (Re > 0, or Re = 0 and Im >= 0).
* :func:`connect_paths` -- eigenvalues connected point to point by an assignment on |lambda_a - lambda_b|.
* :func:`locate_special_points` -- where a representative leaves (or returns to) the imaginary
  axis, located by bisection in the parameter on the spectrum.

Last boundary conditions: the paper's own (LINBC = -1, i.e. as ENDBC): y(1) = 0 on the
straight rod (problem ``rod``, ENDBC = 0), the linearised centring condition (per:bc12)
on the helical branches (ENDBC = 1).
"""

from __future__ import annotations

import math
import re

import numpy as np

from ..runner import RunError, run
from . import driver

__all__ = ["BRANCH_PARAMS", "parse_branch", "solution_on_branch", "spectrum_on_branch",
           "point_spectrum", "representatives", "connect_paths", "locate_special_points",
           "continue_to", "AXIS_TOL"]

#: parameters of a spectrum beyond the statics' (they do not change the equilibrium)
BRANCH_PARAMS = driver.ROD_PARAMS + ("damping", "LINBC")
#: |Re lambda| <= AXIS_TOL (1 + |lambda|): on the imaginary axis.  The direct spectrum's
#: real parts of imaginary eigenvalues are below 1e-9 (docs/spectrum.md).
AXIS_TOL = 1e-7
#: shifts tried in turn: small, off both axes, so that none is an eigenvalue of the rod
_SHIFTS = (1.3e-3 + 0.7e-3j, -2.1e-3 + 1.7e-3j, 4.3e-2 + 3.1e-2j)
_PARNAMES = ("B", "omega", "T", "chi", "P", "R", "Gamma", "ENDBC", "damping", "LINBC")


def parse_branch(branch) -> int:
    """The number of a branch name.

    Parameters
    ----------
    branch : str
        'straight' or 'bN' (N = 1, 2, ...).

    Returns
    -------
    int
        0 for 'straight', N for 'bN'.

    Raises
    ------
    ValueError
        For any other name.
    """
    if branch == "straight":
        return 0
    m = re.fullmatch(r"b([1-9][0-9]*)", str(branch))
    if not m:
        raise ValueError(f"unknown branch {branch!r}: give 'straight' or 'bN' (N = 1, 2, ...)")
    return int(m.group(1))


def with_par(sol, **values):
    """A copy of ``sol`` with parameters changed that do not change the equilibrium.

    B on the straight rod; damping, LINBC everywhere.

    Parameters
    ----------
    sol : coathanger.results.Solution
        A solution of the rod.
    **values
        New values by parameter name.

    Returns
    -------
    coathanger.results.Solution
    """
    out = sol.copy()
    for k, v in values.items():
        out.par[_PARNAMES.index(k)] = float(v)
    return out


def continue_to(sol, name, target, *, ds=0.05, dsmax=0.2, nmx=400):
    """Continue a solution in one parameter to exactly a target (a UZ stop).

    The step's sign is chosen so that the parameter moves toward the target
    (along the stored direction when the solution was continued in that
    parameter); the same problem and its constants (NTST, NCOL, ...) are
    kept.

    Parameters
    ----------
    sol : Solution
        A rod solution carrying its problem.
    name : str
        The parameter, one of the rod's (B, omega, T, ...).
    target : float
        Its value to reach.
    ds, dsmax : float, optional
        The first (at most a third of the distance) and largest step.
    nmx : int, optional
        The largest number of steps.

    Returns
    -------
    Solution
        The UZ solution at the target (``sol`` itself when it is there
        already).

    Raises
    ------
    RunError
        If the continuation does not reach the target.
    """
    i = _PARNAMES.index(name)
    p0 = float(sol.par[i])
    if p0 == float(target):
        return sol
    toward = math.copysign(1.0, target - p0)
    if sol.pardot is not None and len(sol.icp) and sol.icp[0] == i + 1 and sol.pardot[0] != 0:
        toward *= math.copysign(1.0, sol.pardot[0])       # DS is along the stored direction
    lo, hi = sorted((p0, float(target)))
    span = hi - lo
    # a first step landing exactly on the target would give no sign change to detect
    step = min(ds, dsmax, span / 3.7)
    d = run(sol, ICP=[name], UZSTOP={name: [float(target)]}, DS=toward * step, DSMAX=dsmax,
            DSMIN=min(1e-6, 0.01 * step),
            NMX=nmx, RL0=lo - span - 1.0, RL1=hi + span + 1.0, ISP=0, ILP=0, NPR=0)
    # the target's UZ only: a solution carries its run's user points (UZR), which label
    # the start itself when it was one of them
    uz = [s for s in d[0].solutions if s.ty_name == "UZ"
          and abs(float(s.par[i]) - float(target)) <= 1e-9 * max(1.0, abs(float(target)))]
    if not uz:
        raise RunError(f"continuation in {name} from {p0:.10g} did not reach {target:.10g} "
                       f"(ended at {d[0].par[-1, i]:.10g}: {d.message or 'EP'})", d)
    return uz[0]


def helical_start(n, params, constants=None):
    """The branch point BP_n of the static straight rod, where the helical branch b_n starts.

    The straight rod is continued in B with omega = 0 (the branches are left in
    statics) and the parameters' T, chi, P, R, Gamma.

    Parameters
    ----------
    n : int
        The branch, >= 1.
    params : mapping
        The rod's parameters (those named above are used).
    constants : mapping, optional
        Engine constants for the run.

    Returns
    -------
    bp : Solution
        The BP solution.
    B : float
        Its B.

    Raises
    ------
    RunError
        If fewer than n branch points are found.
    """
    static = {k: params[k] for k in ("T", "chi", "P", "R", "Gamma") if k in params}
    straight = driver.straight_branch({**static, "B": 0.0, "omega": 0.0}, dict(constants or {}),
                                      nbp=n, problem="rod")
    if len(straight.branch_points) < n:
        raise RunError(f"the straight rod: only {len(straight.branch_points)} branch points found, "
                       f"b{n} needs BP{n}", straight.diagram)
    bp = straight.branch_points[n - 1]
    return bp, float(bp.par[0])


def solution_on_branch(branch, params, constants=None):
    """The rod solution on a branch at given parameters.

    straight: the straight rod (problem ``rod``, y(1) = 0) at the parameters.
    bN: from BP_N of the static straight rod along b_N to exactly the given B
    (UZ stop), then by continuation in omega to the given omega if non-zero.
    ``damping`` and ``LINBC`` are set on the result (they do not change it).

    Parameters
    ----------
    branch : str
        'straight' or 'bN'.
    params : mapping of str to float
        Any of :data:`BRANCH_PARAMS`; the others take the driver's defaults
        (damping 0, LINBC -1).
    constants : mapping, optional
        Engine constants overriding the driver's defaults.

    Returns
    -------
    Solution
        The solution, carrying its problem.

    Raises
    ------
    ValueError
        If the branch or a parameter is unknown, a value is not a finite
        number, R or Gamma is not positive, P is negative, or B lies at or below
        BP_N.
    RunError
        If a continuation fails.
    """
    n = parse_branch(branch)
    p = {**driver.DEFAULT_PARAMS, "damping": 0.0, "LINBC": -1.0, **params}
    unknown = sorted(set(p) - set(BRANCH_PARAMS))
    if unknown:
        raise ValueError(f"unknown parameter(s) {', '.join(unknown)}; known: {', '.join(BRANCH_PARAMS)}")
    for k, v in p.items():
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise ValueError(f"parameter {k} must be a finite number, got {v!r}")
    if p["R"] <= 0 or p["Gamma"] <= 0 or p["P"] < 0:
        raise ValueError(f"need R > 0, Gamma > 0, P >= 0 (got R={p['R']}, Gamma={p['Gamma']}, P={p['P']})")
    consts = {**driver.DEFAULT_CONSTANTS, **(constants or {})}
    extra = {"damping": p["damping"], "LINBC": p["LINBC"]}
    statics = {k: p[k] for k in driver.ROD_PARAMS}
    if n == 0:
        d = run("rod", PAR=driver.rod_parameters(statics, ENDBC=0.0), ICP=["B"], NMX=1, ISP=0, ILP=0,
                **{k: v for k, v in consts.items() if k in ("NTST", "NCOL", "EPSL", "EPSU", "EPSS",
                                                            "ITNW", "NWTN", "IAD")})
        if not d[0].solutions:
            raise RunError(f"the straight rod: no solution ({d.message})", d)
        return with_par(d[0].solutions[0], **extra)
    bp, B_n = helical_start(n, p, consts)
    B = float(p["B"])
    if not B > B_n:
        raise ValueError(f"B = {B:g} lies at or below BP{n} = {B_n:.10g}: b{n} starts there "
                         f"(give B > {B_n:.6g})")
    d = driver.helical_branch(bp, n, B_stop=B + 0.05 * (B - B_n) + 1e-3,
                              constants={**consts, "UZR": {"B": [B]}})
    uz = [s for s in d[0].solutions if s.ty_name == "UZ"]
    if not uz:
        raise RunError(f"b{n} did not reach B = {B:g} (ended at B = {d[0].par[-1, 0]:.10g}: "
                       f"{d.message or 'EP'})", d)
    sol = uz[0]
    if p["omega"] != 0.0:
        sol = continue_to(sol, "omega", p["omega"], ds=0.05, dsmax=0.1)
    return with_par(sol, **extra)


def point_spectrum(sol, count, *, estimate=False, refine=True, shifts=None, eigenfunctions=False):
    """The eigenvalues of a solution nearest the first shift that is not an eigenvalue.

    The shift is a small complex number, not 0: at a branch point 0 is an
    eigenvalue and P(0) is singular; the next shift is tried if P(shift) is
    singular.

    Parameters
    ----------
    sol : Solution
        A rod solution carrying its problem.
    count : int
        How many eigenvalues.
    estimate, refine, eigenfunctions : bool, optional
        As for :func:`coathanger.spectrum`.
    shifts : sequence of complex, optional
        The shifts to try, in turn (by default three small ones off both axes).

    Returns
    -------
    Spectrum
        The spectrum.

    Raises
    ------
    ValueError
        If ``shifts`` is empty.
    SingularShiftError
        If every shift is an eigenvalue.
    SpectrumError
        If the spectrum cannot be computed.
    """
    import coathanger
    from ..spectral import SingularShiftError
    shifts = _SHIFTS if shifts is None else list(shifts)
    if not shifts:
        raise ValueError("point_spectrum: shifts is empty (give at least one shift, or None for the defaults)")
    last = None
    for shift in shifts:
        try:
            return coathanger.spectrum(sol, count=count, shift=shift, estimate=estimate, refine=refine,
                                       eigenfunctions=eigenfunctions)
        except SingularShiftError as exc:
            last = exc
    raise last


def on_axis(lam):
    """Whether eigenvalues lie on the imaginary axis: |Re lambda| <= AXIS_TOL (1 + |lambda|).

    Parameters
    ----------
    lam : array_like, complex
        The eigenvalues, any shape.

    Returns
    -------
    ndarray of bool
        The test, of ``lam``'s shape.
    """
    lam = np.asarray(lam)
    return np.abs(lam.real) <= AXIS_TOL * (1.0 + np.abs(lam))


def representatives(lam, symmetric=True):
    """One eigenvalue of each pair +-lambda, sorted by |lambda|.

    For undamped (Hamiltonian) problems the spectrum is symmetric under
    lambda -> -lambda and lambda -> conj(lambda): the representative is the
    member with Re > 0, or on the imaginary axis the one with Im >= 0, so an
    unstable pair shows as its Re > 0 member. Without that symmetry (omega or
    damping non-zero: lambda enters linearly and -lambda need not be an
    eigenvalue) the half Im >= 0 is kept instead (conjugate pairs: the problem
    is real), real eigenvalues once each.

    Parameters
    ----------
    lam : array_like, shape (n,), complex
        The eigenvalues.
    symmetric : bool, optional
        Whether the spectrum has the +-lambda symmetry.

    Returns
    -------
    ndarray, shape (m,), complex
        The representatives, m <= n.
    """
    lam = np.asarray(lam, complex)
    if not symmetric:
        out = lam[lam.imag >= -AXIS_TOL * (1.0 + np.abs(lam))]
        return out[np.argsort(np.abs(out), kind="stable")]
    ax = on_axis(lam)
    keep = (ax & (lam.imag >= -AXIS_TOL * (1.0 + np.abs(lam)))) | (~ax & (lam.real > 0))
    out = lam[keep]
    return out[np.argsort(np.abs(out), kind="stable")]


def is_symmetric(sol):
    """Whether lambda enters only as lambda^2 (no Coriolis, no damping).

    Parameters
    ----------
    sol : Solution
        A rod solution (its parameters omega and damping are read).

    Returns
    -------
    bool
        True when omega = damping = 0.
    """
    return float(sol.par[1]) == 0.0 and float(sol.par[8]) == 0.0


def lowest_pairs(sol, k, symmetric=None, **kw):
    """The k representatives nearest 0 of a solution's spectrum.

    They are taken from its 2k + 6 eigenvalues nearest the shift (see
    :func:`point_spectrum`).

    Parameters
    ----------
    sol : Solution
        A rod solution.
    k : int
        How many.
    symmetric : bool, optional
        As for :func:`representatives` (default :func:`is_symmetric` of
        ``sol``).
    **kw
        Passed to :func:`point_spectrum`.

    Returns
    -------
    reps : ndarray, shape (k,), complex
        The representatives, by |lambda|.
    spectrum : Spectrum
        The spectrum they come from.

    Raises
    ------
    RuntimeError
        If fewer than k are found.
    """
    sp = point_spectrum(sol, 2 * k + 6, **kw)
    reps = representatives(sp.eigenvalues, is_symmetric(sol) if symmetric is None else symmetric)
    if len(reps) < k:
        raise RuntimeError(f"only {len(reps)} eigenvalue pairs found among {len(sp)} (wanted {k})")
    return reps[:k], sp


def connect_paths(rows):
    """Eigenvalues connected point to point into paths.

    Each point's eigenvalues are assigned to the previous point's by
    ``scipy.optimize.linear_sum_assignment`` on |lambda_a - lambda_b|.

    Parameters
    ----------
    rows : sequence of array_like, each shape (k_i,), complex
        The eigenvalues at each point.

    Returns
    -------
    ndarray, shape (npts, k), complex
        Column j is path j; k = min k_i (the first point's first k start the
        paths).
    """
    from scipy.optimize import linear_sum_assignment
    rows = [np.asarray(r, complex) for r in rows]
    k = min(len(r) for r in rows)
    out = np.empty((len(rows), k), complex)
    out[0] = rows[0][:k]
    for i in range(1, len(rows)):
        cand = rows[i]
        cost = np.abs(out[i - 1][:, None] - cand[None, :])
        ri, ci = linear_sum_assignment(cost)
        out[i, ri] = cand[ci]
    return out


def n_off_axis(reps):
    """How many eigenvalues lie right of the imaginary axis.

    Representatives have none on the left in the symmetric case.

    Parameters
    ----------
    reps : array_like, shape (k,)
        Complex eigenvalues.

    Returns
    -------
    int
    """
    reps = np.asarray(reps)
    return int(np.count_nonzero(~on_axis(reps) & (reps.real > 0)))


def changed_pair(more, fewer):
    """The eigenvalue that left the imaginary axis at an event, on both sides.

    The two sides are matched by an assignment on distance: a pair right of
    the axis on both sides (an earlier collision's quartet) is matched to
    itself and is not the one that changed, however close the changed one is
    to its partner.

    Parameters
    ----------
    more : array_like, shape (k,), complex
        The representatives on the side with more pairs right of the axis.
    fewer : array_like, shape (k,), complex
        Those on the other side.

    Returns
    -------
    new : complex
        The eigenvalue of ``more`` right of the axis whose partner in ``fewer``
        is not.
    old : complex
        That partner, on the axis.

    Raises
    ------
    RuntimeError
        If no eigenvalue leaves the axis between the two.
    """
    from scipy.optimize import linear_sum_assignment
    more, fewer = np.asarray(more, complex), np.asarray(fewer, complex)
    ri, ci = linear_sum_assignment(np.abs(more[:, None] - fewer[None, :]))
    right = lambda z: bool(not on_axis(z) and z.real > 0)
    cands = [(abs(more[r] - fewer[c]), r, c) for r, c in zip(ri, ci) if right(more[r]) and not right(fewer[c])]
    if not cands:
        raise RuntimeError(f"no eigenvalue leaves the axis between {fewer} and {more}")
    _, r, c = min(cands)
    return more[r], fewer[c]


def locate_special_points(values, reps_rows, solution_at, k, *, name="B", rtol=1e-10,
                          fixed=None, max_steps=60, symmetric=True):
    """Special points between consecutive points whose number of off-axis pairs differs.

    Each is located by bisection in the parameter ``name`` on the spectrum
    (among the k lowest representatives). In the symmetric case a sign change
    of lambda^2 of the pair nearest 0 is a BP, and that sign is bisected (it is
    smooth in the parameter, whereas the defective double zero eigenvalue blurs
    the on-axis test to ~sqrt(eps)).

    Parameters
    ----------
    values : array_like, shape (npts,)
        The parameter at the points, in order.
    reps_rows : sequence of ndarray, each shape (k,), complex
        The representatives at each point (:func:`lowest_pairs`).
    solution_at : callable
        ``solution_at(value)`` -> a Solution at that parameter value.
    k : int
        How many representatives to compare.
    name : str, optional
        The parameter's name (the key of the located value).
    rtol : float, optional
        The bracket's final width relative to max(1, |value|).
    fixed : mapping, optional
        The other parameters, reported with each point.
    max_steps : int, optional
        The largest number of bisection steps.
    symmetric : bool, optional
        As for :func:`representatives`.

    Returns
    -------
    list of dict
        One per located point: 'type' (BP: the pair passes through 0; HH: two
        imaginary pairs collide and leave the axis, undamped; HB: a pair crosses
        Re = 0, damped), 'B', 'omega', 'gamma', 'R' (None when not among
        ``fixed`` or ``name``), 'lambda' ([Re, |Im|] of the pair at the located
        point), 'direction', 'located' ('spectrum bisection'), 'tolerance' (the
        bracket's final width) and 'bisection_steps'.

    Raises
    ------
    RuntimeError
        If too few pairs are found at a bisection point, or no eigenvalue is
        seen to leave the axis.
    """
    found = []
    fixed = dict(fixed or {})
    for i in range(len(values) - 1):
        a, b = float(values[i]), float(values[i + 1])
        na, nb = n_off_axis(reps_rows[i]), n_off_axis(reps_rows[i + 1])
        if na == nb:
            continue
        lo_val, hi_val, lo_n = a, b, na
        reps_lo, reps_h = reps_rows[i], reps_rows[i + 1]
        if symmetric:
            za, zb = (r[np.argmin(np.abs(r))] for r in (reps_lo, reps_h))
            if ((za * za).real < 0) != ((zb * zb).real < 0):
                # lambda^2 of the pair nearest 0 changes sign: a pair through 0 (BP).  Its
                # sign is bisected (smooth in the parameter), not the on-axis test, which
                # the defective double zero eigenvalue blurs (computed to ~sqrt(eps))
                at, lam, width, steps = _bisect_lambda_squared(a, b, solution_at, k, rtol, max_steps)
                sp = {**fixed, name: at}
                found.append({"type": "BP", "B": sp.get("B"), "omega": sp.get("omega"),
                              "gamma": sp.get("damping"), "R": sp.get("R"),
                              "lambda": [float(abs(lam.real)), float(abs(lam.imag))],
                              "direction": "leaves the axis" if nb > na else "returns to the axis",
                              "located": "spectrum bisection", "bisected": "sign of lambda^2",
                              "tolerance": width, "bisection_steps": steps})
                continue
        steps = 0
        while abs(hi_val - lo_val) > rtol * max(1.0, abs(lo_val)) and steps < max_steps:
            mid = 0.5 * (lo_val + hi_val)
            reps_mid, _ = lowest_pairs(solution_at(mid), k, symmetric=symmetric, refine=False)
            if n_off_axis(reps_mid) == lo_n:
                lo_val, reps_lo = mid, reps_mid
            else:
                hi_val, reps_h = mid, reps_mid
            steps += 1
        at = 0.5 * (lo_val + hi_val)
        more, fewer = (reps_h, reps_lo) if n_off_axis(reps_h) > n_off_axis(reps_lo) else (reps_lo, reps_h)
        new, lam = changed_pair(more, fewer)
        lam = 0.5 * (lam + new)
        # symmetric: two imaginary pairs collide and leave the axis; otherwise a
        # pair crosses Re = 0 (Hopf), or a real one crosses 0
        kind = "HH" if symmetric else ("BP" if abs(new.imag) <= 1e-6 * (1.0 + abs(new)) else "HB")
        sp = {**fixed, name: at}
        found.append({"type": kind, "B": sp.get("B"), "omega": sp.get("omega"),
                      "gamma": sp.get("damping"), "R": sp.get("R"),
                      "lambda": [float(lam.real), float(abs(lam.imag))],
                      "direction": "leaves the axis" if nb > na else "returns to the axis",
                      "located": "spectrum bisection", "tolerance": abs(hi_val - lo_val),
                      "bisection_steps": steps})
    return found


def _lowest_lambda_squared(sol, k):
    reps, _ = lowest_pairs(sol, k, refine=False)
    z = reps[np.argmin(np.abs(reps))]
    return z, float((z * z).real)


def _bisect_lambda_squared(a, b, solution_at, k, rtol, max_steps):
    """(p, lambda, bracket width, steps): where lambda^2 of the pair nearest 0 changes sign in [a, b]."""
    fa = _lowest_lambda_squared(solution_at(a), k)[1]
    lo, hi, steps = a, b, 0
    z = 0j
    while abs(hi - lo) > rtol * max(1.0, abs(lo)) and steps < max_steps:
        mid = 0.5 * (lo + hi)
        z, fm = _lowest_lambda_squared(solution_at(mid), k)
        if (fm < 0) == (fa < 0):
            lo = mid
        else:
            hi = mid
        steps += 1
    return 0.5 * (lo + hi), z, abs(hi - lo), steps


def spectrum_on_branch(branch, params, count=10, constants=None):
    """What ``coathanger spectrum`` writes: the spectrum of the rod on a branch.

    Parameters
    ----------
    branch : str
        'straight' or 'bN'.
    params : mapping of str to float
        As for :func:`solution_on_branch`.
    count : int, optional
        How many eigenvalues with Im >= 0, nearest the origin.
    constants : mapping, optional
        Engine constants.

    Returns
    -------
    dict
        'params' (all parameters, the problem, NTST, NCOL), 'branch',
        'eigenvalues' ([[re, im], ...], the ``count`` with Im >= 0 nearest the
        origin, by |lambda|), 'estimate' (for each, the distance to the nearest
        eigenvalue on the mesh with every interval halved; None when the
        refined mesh did not converge), 'backward', the stability verdict:
        'verdict' ('stable', 'unstable', 'undecided'), 'why' (undecided),
        'rightmost' (the known eigenvalue of largest real part, reported or
        found by the rightmost search), 'max_re' (its real part; None when
        undecided), 'checked' (the discs searched), 'rejected' (spurious Ritz
        values left out), 'warnings' and 'shift'.

    Raises
    ------
    ValueError
        If ``count`` is not a positive integer, or the branch or parameters are
        invalid.
    RuntimeError
        If fewer than ``count`` eigenvalues are found and none was rejected.
    SpectrumError
        If the spectrum cannot be computed.
    """
    from ..spectral import SpectrumError
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"count must be a positive integer, got {count!r}")
    n = parse_branch(branch)
    sol = solution_on_branch(branch, params, constants)
    warnings = []
    # Im >= 0 halves the spectrum (real problems: conjugate pairs); real eigenvalues count once.
    try:
        sp = point_spectrum(sol, 2 * count + 4, estimate=True)
    except SpectrumError as exc:
        if "refined mesh" not in str(exc):
            raise
        warnings.append(f"no convergence estimate: {exc}")
        sp = point_spectrum(sol, 2 * count + 4, estimate=False)
    lam = sp.eigenvalues
    keep = np.nonzero(lam.imag >= -AXIS_TOL * (1.0 + np.abs(lam)))[0]
    keep = keep[np.argsort(np.abs(lam[keep]), kind="stable")][:count]
    if len(keep) < count:
        if not len(sp.rejected):
            raise RuntimeError(f"only {len(keep)} eigenvalues with Im >= 0 among {len(lam)} computed")
        warnings.append(f"only {len(keep)} eigenvalues with Im >= 0: {len(sp.rejected)} spurious Ritz "
                        f"values were left out")
    if sp.verdict == "undecided":
        warnings.append(f"stability undecided: {sp.check['why']}")
    par = {nm: float(sol.par[i]) for i, nm in enumerate(_PARNAMES)}
    top = sp.rightmost
    return {"params": {**par, "problem": sol.problem.name if sol.problem is not None else "rod",
                       "NTST": int(sol.ntst), "NCOL": int(sol.ncol)},
            "branch": branch if n else "straight",
            "eigenvalues": [[float(z.real), float(z.imag)] for z in lam[keep]],
            "estimate": [float(e) for e in sp.estimate[keep]] if sp.estimate is not None else None,
            "backward": [float(e) for e in sp.backward[keep]],
            "verdict": sp.verdict, "why": sp.check["why"],
            "rightmost": None if top is None else [top.real, top.imag],
            "max_re": None if sp.verdict == "undecided" or top is None else float(top.real),
            "checked": {k: sp.check[k] for k in ("radius", "poles", "reach")},
            "rejected": [[float(z.real), float(z.imag)] for z in sp.rejected],
            "warnings": warnings,
            "shift": [sp.shift.real, sp.shift.imag]}


def draw_spectrum(result, path):
    """Draw the eigenvalues of :func:`spectrum_on_branch` in the complex plane.

    Parameters
    ----------
    result : dict
        What :func:`spectrum_on_branch` returns.
    path : str or os.PathLike
        The image file (spectrum.png).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    lam = np.array(result["eigenvalues"], float).reshape(-1, 2)
    p = result["params"]
    fig, ax = plt.subplots(figsize=(5.6, 4.6))
    ax.axvline(0.0, color="0.7", lw=0.8, zorder=0)
    ax.axhline(0.0, color="0.7", lw=0.8, zorder=0)
    ax.plot(lam[:, 0], lam[:, 1], "o", color="C0", ms=5)
    for re_, im_ in lam:
        tiny = 1e-9 * (1.0 + math.hypot(re_, im_))
        text = (f"{im_:.4g}i" if abs(re_) < tiny else f"{re_:.4g}" if abs(im_) < tiny
                else f"{re_:.3g}{im_:+.3g}i")
        ax.annotate(text, (re_, im_),
                    textcoords="offset points", xytext=(6, -3), fontsize=7)
    top = result.get("rightmost")
    if top is not None and result.get("max_re") is not None and \
            not np.any(np.all(np.isclose(lam, [top[0], abs(top[1])], rtol=1e-12, atol=1e-12), axis=1)):
        ax.plot([top[0]], [abs(top[1])], "s", color="C3", ms=5, label="rightmost (search)")
        ax.legend(fontsize=7, loc="upper left")
    span = max(1e-3, np.abs(lam[:, 0]).max() if len(lam) else 0.0)
    ax.set_xlim(-1.5 * span, 2.5 * span)
    ax.set_xlabel("Re $\\lambda$")
    ax.set_ylabel("Im $\\lambda$")
    verdict = (f"max Re = {result['max_re']:.2g}, {result['verdict']}" if result.get("max_re") is not None
               else result.get("verdict", ""))
    ax.set_title(f"{result['branch']}: B = {p['B']:g}, $\\omega$ = {p['omega']:g}, T = {p['T']:g}, "
                 f"$\\gamma$ = {p['damping']:g}, R = {p['R']:g}  ({verdict})",
                 fontsize=8.5)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
