"""Checks of computed rod diagrams against the exact results, shared by the scenes.

A scene computes branch points and helical branches; here they are compared
with Appendix B and (buckling) where a formula exists:

* :func:`expected_branch_points` -- the first ``count`` exact branch points
  above a load, over every integer n (with compression or whirl, n < 0 and
  the order of the n change: T = -40 puts B_{-2}, B_{-1} before B_3);
* :func:`match_branch_points` -- each computed BP matched to the n of the
  nearest exact value, with warnings for a BP that is off or missing;
* :func:`check_branch_end` -- a warning when a branch ended before its stop
  (NMX, MX, a bound);
* :func:`helix_errors` -- every point of a helical branch against the exact
  twisted helix of Appendix B with the same helix angle.

Every warning is issued as a :class:`SceneWarning` and kept in a
:class:`Report`, whose ``warnings`` list the scene writes into its JSON.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from . import exact

#: the parameters the exact formulas take
EXACT_KEYS = ("T", "omega", "chi", "P", "R", "Gamma")
#: relative error above which a computed branch point is reported as off
BP_TOL = 1e-6
#: error (state, scaled by max(1, |u|); B relative) above which a helical branch is reported
HELIX_TOL = 1e-5
#: relative distance within which a branch ended "at" its stop in B
STOP_TOL = 1e-6


class SceneWarning(UserWarning):
    """A scene's result disagrees with an exact value or is incomplete."""


class Report:
    """The warnings of one scene computation (each also issued as a SceneWarning).

    Parameters
    ----------
    scene : str
        The scene's name, prefixed to each warning issued.

    Attributes
    ----------
    warnings : list of str
        The warnings, in order (the scene writes them into its JSON).
    """

    def __init__(self, scene):
        self.scene = scene
        self.warnings = []

    def warn(self, text):
        """Keep ``text`` and issue it as a :class:`SceneWarning`.

        Parameters
        ----------
        text : str
        """
        self.warnings.append(text)
        warnings.warn(f"{self.scene}: {text}", SceneWarning, stacklevel=3)


def exact_params(params):
    """The parameters of ``params`` the exact formulas take, as floats.

    Parameters
    ----------
    params : dict

    Returns
    -------
    dict
        Those of :data:`EXACT_KEYS` present in params.
    """
    return {k: float(params[k]) for k in EXACT_KEYS if k in params}


def validate(params, scene, *, isotropic=False):
    """Refuse parameters no rod scene can compute.

    Parameters
    ----------
    params : dict
        The rod's parameters by name.
    scene : str
        The scene's name, for the message.
    isotropic : bool, optional
        Require R = 1 (scenes drawn over the exact helices).

    Raises
    ------
    ValueError
        A parameter not a finite number, R or Gamma <= 0, P < 0, or R != 1
        when ``isotropic``; the message names the key.
    """
    for k, v in params.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{scene}: parameter {k} = {v!r} must be a finite number")
    for k in ("R", "Gamma"):
        if k in params and not params[k] > 0:
            raise ValueError(f"{scene}: {k} = {params[k]} must be > 0 (a stiffness ratio)")
    if "P" in params and params["P"] < 0:
        raise ValueError(f"{scene}: P = {params['P']} must be >= 0 (rotary inertia)")
    if isotropic and params.get("R", 1.0) != 1.0:
        raise ValueError(f"{scene}: the exact helices it is drawn over need the isotropic rod "
                         f"R = 1 (got R = {params['R']}); fig17 is the anisotropic rod")


def expected_branch_points(params, B_lo, count):
    """The first ``count`` exact branch points with B_n > B_lo, by B.

    All integers n are considered (n = 0 only for chi != 0).

    Parameters
    ----------
    params : dict
        The rod's parameters by name.
    B_lo : float
        Lower bound of the loads.
    count : int
        Number of branch points.

    Returns
    -------
    list of (int, float) or None
        (n, B_n) in increasing B; None when no formula is known (R != 1 with T,
        omega or chi non-zero).
    """
    keep = exact_params(params)
    chi = keep.get("chi", 0.0)
    try:
        exact.branch_point(1, **keep)
    except ValueError:
        return None
    found = []
    # B_n ~ (n pi)^3 for |n| large: once both B_{+-n} pass the count-th value, stop.
    nmax = 1
    while True:
        cand = []
        for n in range(-nmax, nmax + 1):
            if n == 0 and chi == 0.0 or (n * math.pi + chi) == 0.0:
                continue
            B = exact.branch_point(n, **keep)
            if B > B_lo:
                cand.append((B, n))
        cand.sort()
        found = cand[:count]
        edge = min(exact.branch_point(nmax, **keep), exact.branch_point(-nmax, **keep)
                   if (-nmax * math.pi + chi) != 0.0 else math.inf)
        if len(found) == count and edge > found[-1][0] and nmax > count:
            break
        nmax += 1
        if nmax > 10 * count + 50:
            break
    return [(n, B) for B, n in found]


def match_branch_points(found, expected, report):
    """Match computed BP loads to the exact ones.

    A BP whose nearest exact value is off by more than BP_TOL, two BPs on the
    same exact value, and exact values without a computed BP are reported.

    Parameters
    ----------
    found : sequence of float
        Computed branch point loads.
    expected : list of (int, float) or None
        From :func:`expected_branch_points`.
    report : Report
        Where deviations are reported.

    Returns
    -------
    list of dict
        One per computed BP: ``n`` (None if there is no formula), ``B``,
        ``B_exact``, ``rel_error``.
    """
    found = [float(b) for b in found]
    if expected is None:
        report.warn("no closed-form branch points for these parameters: "
                    f"{len(found)} computed branch points not checked")
        return [{"n": None, "B": b, "B_exact": None, "rel_error": None} for b in found]
    ex = np.array([B for _, B in expected])
    out, used = [], {}
    for k, b in enumerate(found):
        j = int(np.argmin(np.abs(ex - b))) if len(ex) else None
        if j is None:
            out.append({"n": None, "B": b, "B_exact": None, "rel_error": None})
            report.warn(f"BP at B = {b:.8g} is not an expected branch point")
            continue
        n, Bn = expected[j]
        rel = abs(b - Bn) / max(1.0, abs(Bn))
        out.append({"n": n, "B": b, "B_exact": Bn, "rel_error": rel})
        if rel > BP_TOL:
            report.warn(f"BP at B = {b:.10g} is off the exact B_{n} = {Bn:.10g} "
                        f"(relative error {rel:.2e} > {BP_TOL:g})")
        if j in used:
            report.warn(f"BPs at B = {found[used[j]]:.8g} and {b:.8g} both match B_{n} = {Bn:.8g}")
        used.setdefault(j, k)
    for j, (n, Bn) in enumerate(expected):
        if j not in used:
            report.warn(f"branch point B_{n} = {Bn:.8g} was not found on the straight branch")
    return out


def check_branch_end(branch, name, report, *, B_stop=None, r_stop=None, radius=None):
    """Report a branch that did not end at its stop (B = B_stop or |r| >= r_stop).

    Parameters
    ----------
    branch : coathanger.results.Branch
    name : str
        The branch's name, for the message.
    report : Report
        Where deviations are reported.
    B_stop : float, optional
        The stop in B; otherwise ``r_stop`` and ``radius``.
    r_stop : float, optional
        The stop in |r|.
    radius : array_like, shape (npoints,), optional
        r/L along the branch (with ``r_stop``).

    Returns
    -------
    dict
        ``end`` (type of the last point), ``points``, ``B_end``,
        ``stop_reached``, ``message``.
    """
    end = branch.ty_names[-1] if len(branch) else ""
    status = getattr(branch, "status", 0)
    message = getattr(branch, "message", "") or ""
    B_end = float(branch.par[-1, 0]) if len(branch) else math.nan
    if B_stop is not None:
        reached = abs(B_end - B_stop) <= STOP_TOL * max(1.0, abs(B_stop))
        goal = f"its stop B = {B_stop:.8g}"
    else:
        r_end = abs(float(radius[-1])) if len(branch) else 0.0
        reached = r_end >= r_stop
        goal = f"its stop |r| = {r_stop:.6g}"
    info = {"end": end or "none", "points": len(branch), "B_end": B_end,
            "stop_reached": bool(reached and status == 0), "message": message}
    if not info["stop_reached"]:
        why = message or (f"{end} after {len(branch)} points (NMX or a bound)" if end else "no points")
        report.warn(f"{name} ended at B = {B_end:.8g} before {goal}: {why}")
    return info


def _theta(u0):
    """Helix angle from the tangent d3(0) = (-sin th sin psi, sin th cos psi, cos th)."""
    return math.atan2(math.hypot(u0[15], u0[16]), u0[17])


def helix_errors(branch, n, params, name, report, *, tol=HELIX_TOL):
    """Every point of a helical branch against the exact helix of Appendix B.

    For each continuation point the helix angle theta is read off the
    tangent d3(0) (well conditioned also near theta = 0); the exact helix of
    branch n with that theta (the closer of the two pitchfork halves) gives
    B(theta) and the state u(0), and for the labelled solutions the whole
    profile u(s).

    Parameters
    ----------
    branch : coathanger.results.Branch
        A helical branch of the rod.
    n : int
        Its branch number.
    params : dict
        The rod's parameters by name.
    name : str
        The branch's name, for the message.
    report : Report
        Where deviations are reported.
    tol : float, optional
        Largest error not reported.

    Returns
    -------
    dict
        ``max_state_error_s0`` (scaled by max(1, max|u|)), ``max_B_error_rel``,
        ``max_profile_error``, ``profiles_checked``.
    """
    keep = exact_params(params)
    st_err, B_err, prof_err = 0.0, 0.0, 0.0
    for B, u0 in zip(branch.par[:, 0], branch.u0):
        th = _theta(u0)
        if th >= math.pi / 2:
            report.warn(f"{name}: helix angle {th:.6g} >= pi/2 at B = {B:.8g}")
            continue
        errs = []
        for sign in (1, -1):
            e = exact.helix(n, th, sign=sign, **keep).state([0.0])[:, 0]
            errs.append(np.max(np.abs(u0 - e)) / max(1.0, np.max(np.abs(e))))
        st_err = max(st_err, min(errs))
        Bx = exact.helix(n, th, **keep).B
        B_err = max(B_err, abs(B - Bx) / max(1.0, abs(Bx)))
    for sol in branch.solutions:
        u = np.asarray(sol.u)
        th = _theta(u[0])
        if th >= math.pi / 2:
            continue
        t = np.asarray(sol.t, dtype=float)
        errs = []
        for sign in (1, -1):
            e = exact.helix(n, th, sign=sign, **keep).state(t).T
            errs.append(np.max(np.abs(u - e)) / max(1.0, np.max(np.abs(e))))
        prof_err = max(prof_err, min(errs))
    out = {"max_state_error_s0": st_err, "max_B_error_rel": B_err,
           "max_profile_error": prof_err, "profiles_checked": len(branch.solutions)}
    worst = max(st_err, B_err, prof_err)
    if worst > tol:
        report.warn(f"{name} is off the exact helices of Appendix B: state error {st_err:.2e}, "
                    f"B error {B_err:.2e}, profile error {prof_err:.2e} (> {tol:g})")
    return out


def checked_straight_branch(params, constants, nbp, report, *, pieces=False):
    """The straight branch up to its nbp-th branch point, each BP matched to its n.

    Without a formula the BPs are numbered 1, 2, ... in order of B (reported
    as unchecked).

    Parameters
    ----------
    params : dict
        The rod's parameters by name.
    constants : dict
        AUTO constants (see :func:`coathanger.rod.driver.straight_branch`).
    nbp : int
        Number of branch points.
    report : Report
        Where deviations are reported.
    pieces : bool, optional
        Steps growing with the expected BPs' gaps
        (:func:`coathanger.rod.driver.step_pieces`) when their values are known.

    Returns
    -------
    straight : coathanger.rod.driver.StraightBranch
    matches : list of dict
        One per computed BP (``n``, ``B``, ``B_exact``, ``rel_error``).
    """
    from . import driver
    expected = expected_branch_points(params, params.get("B", 0.0), nbp)
    B_max = None
    if expected is not None and expected:
        top, B0 = expected[-1][1], params.get("B", 0.0)
        B_max = 1.08 * top + 0.05 * (top - B0) + 1.0
    if pieces and B_max is not None:
        # (the gap after the last BP too: no step may cross it and the next)
        ahead = expected_branch_points(params, params.get("B", 0.0), nbp + 1)
        plan = driver.step_pieces(params.get("B", 0.0), [B for _, B in ahead], B_max)
        straight = driver.straight_branch_pieces(params, dict(constants), pieces=plan, nbp=nbp)
    else:
        straight = driver.straight_branch(params, dict(constants), nbp=nbp, B_max=B_max)
    matched = match_branch_points([bp.par[0] for bp in straight.branch_points], expected, report)
    if expected is None:
        for k, m in enumerate(matched, start=1):
            m["n"] = k
    return straight, matched


def refuse_twist(params, scene):
    """Refuse twisted supports in a scene drawn for parallel ones (chi = 0).

    Parameters
    ----------
    params : dict
    scene : str
        The scene's name, for the message.

    Raises
    ------
    ValueError
        chi != 0 (twisted supports are fig04's).
    """
    if params.get("chi", 0.0) != 0.0:
        raise ValueError(f"{scene} is drawn for parallel supports (chi = 0); twisted supports "
                         f"(chi = {params['chi']}) are computed by fig04")
