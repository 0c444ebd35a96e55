"""Fig. 17: bifurcation diagram of the static anisotropic rod, R = 0.5512 (omega = 0).

The straight rod (problem ``rod``, ENDBC = 0: y(1) = 0) is continued in B
past its third branch point; the branch points are compared with
(char_coat) B_n = (n pi)^3 sqrt(R) and with the paper's printed values.
b1..b3 are switched onto with driver.helical_branch (pinned for a few
steps, then ENDBC = 1) over the same range of B/B_n as fig04's helices
(B_n/B_n^iso times the B at which the isotropic helix is within 1 % of
its limit radius).  These branches are not helices; how far they are is
measured along each branch:

* from the labelled profiles (NPR): the relative variation over s,
  (max - min)/mean, of the distance sqrt(x^2 + (y - ybar)^2) from the
  axis of the supports and of the total curvature kappa = sqrt(M1^2 +
  (M2/R)^2).  Both are exactly 0 on a centred helix.  ybar = int y ds:
  at omega = 0 a translation along e2 is a symmetry, fixed only by the
  (arbitrary, for non-helices) end condition ENDBC = 1; ybar removes it
  (on a centred helix int y ds = 0, so nothing changes there);
* from the point data (umax/umin, at every continuation point): the
  anisotropy 1 - min/max of the amplitudes of x and y (X = max|x|,
  Y = (max y - min y)/2) and of the curvature components (max|k1|,
  max|k2|), both 0 on a helix.

The linearisation about the straight rod has the mode x = -A sin(n pi s),
y = sqrt(R) A cos(n pi s) + const (an ellipse with axis ratio sqrt(R),
not a circle): at the branch point the point-data measures tend to
1 - sqrt(R) and the profile measures to (1 - sqrt(R)) / ((2/pi) E(1 - R))
(E the complete elliptic integral, parameter m).  The helix deviation is
therefore O(1) already at the branch point; it does not grow from zero.
"""

import math

import numpy as np

from . import _scene

from coathanger.rod import checks, driver, exact

NAME = "fig17"
DESCRIPTION = "anisotropic rod R = 0.5512 (omega = 0): branch points, b1..b3 and their distance from helices"

NBP = 3
R_PAPER = 0.5512
BP_PAPER = [23.058, 184.56, 622.55]         # Section 6.3, R = 0.5512
NPR = 3


def _mean(t, v):
    return float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t)) / (t[-1] - t[0]))


def _variation(t, v):
    return float((v.max() - v.min()) / _mean(t, v))


def profile_deviation(sol, R):
    """How far a labelled solution is from a centred helix, from its profile.

    Parameters
    ----------
    sol : Solution
        A rod solution.
    R : float
        The rod's bending stiffness ratio.

    Returns
    -------
    tuple of float
        The relative variations (max - min)/mean over s of the distance from the
        supports' axis (about ybar = int y ds), of the total curvature, and of
        the distance from e3.
    """
    t, u = np.asarray(sol.t, float), sol.u
    x, y = u[:, 0], u[:, 1]
    ybar = _mean(t, y)
    rad = np.hypot(x, y - ybar)
    kappa = np.hypot(u[:, 6], u[:, 7] / R)
    return _variation(t, rad), _variation(t, kappa), _variation(t, np.hypot(x, y))


def point_deviation(branch, R):
    """The amplitudes and their anisotropies at every point of a branch, from umax/umin.

    Parameters
    ----------
    branch : Branch
        A rod branch.
    R : float
        The rod's bending stiffness ratio.

    Returns
    -------
    X, Y : ndarray, shape (npoints,)
        max|x| and (max y - min y)/2.
    xy_anisotropy : ndarray, shape (npoints,)
        1 - min/max of (X, Y).
    curvature_anisotropy : ndarray, shape (npoints,)
        1 - min/max of (max|k1|, max|k2|).
    """
    mx, mn = branch.umax, branch.umin
    X = np.maximum(mx[:, 0], -mn[:, 0])
    Y = 0.5 * (mx[:, 1] - mn[:, 1])
    K1 = np.maximum(mx[:, 6], -mn[:, 6])
    K2 = np.maximum(mx[:, 7], -mn[:, 7]) / R
    aniso = lambda a, b: 1.0 - np.minimum(a, b) / np.maximum(a, b)
    return X, Y, aniso(X, Y), aniso(K1, K2)


def linear_mode_limits(R):
    """The limits of the deviation measures at the branch point (the linear mode, axis ratio sqrt(R)).

    Parameters
    ----------
    R : float
        The rod's bending stiffness ratio.

    Returns
    -------
    point_data : float
        1 - sqrt(R).
    profiles : float
        (1 - sqrt(R)) / ((2/pi) E(1 - R)), E the complete elliptic integral.
    """
    from scipy.special import ellipe
    q = math.sqrt(R)
    return 1.0 - q, (1.0 - q) / (2.0 / math.pi * float(ellipe(1.0 - R)))


def compute(settings):
    """The numbers of Fig. 17: the static anisotropic rod's branch points, b1..b3 and their distance from helices.

    Parameters
    ----------
    settings : dict
        The --set values: rod parameters (R default :data:`R_PAPER`), engine
        constants (NPR: the labelled profiles).

    Returns
    -------
    dict
        JSON-ready: 'params', 'branch_points' (computed, the paper's at its R,
        formula, relative errors), 'warnings', 'branches' (per b_n: B, max|x|, the
        y half-width, points, how it ended), 'helix_deviation' (per b_n: the
        profile measures at the labelled points and the point-data measures at
        every point), 'linear_mode_limit', 'straight'.

    Raises
    ------
    ValueError
        If omega, T or chi is set, or the parameters are invalid.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    params, consts = _scene.split(settings, scene_params={"R": R_PAPER})
    R = params["R"]
    if params["omega"] != 0.0 or params["T"] != 0.0 or params["chi"] != 0.0:
        raise ValueError("fig17 is the static untwisted rod: omega = T = chi = 0")
    checks.validate(params, NAME)
    report = checks.Report(NAME)
    npr = int(consts.pop("NPR", NPR))
    straight, matched = checks.checked_straight_branch(params, consts, NBP, report)
    bps = [float(bp.par[0]) for bp in straight.branch_points]
    formula = [m["B_exact"] for m in matched]
    iso = {k: params[k] for k in ("T", "omega", "chi", "P", "Gamma")}
    branches, deviation = [], []
    for bp, m in zip(straight.branch_points, matched):
        n = m["n"]
        b_stop = math.sqrt(R) * driver.stop_for_radius(n, 0.99, **iso, R=1.0)
        d = driver.helical_branch(bp, n, B_stop=b_stop, constants={**consts, "NPR": npr})
        b = d[0]
        end = checks.check_branch_end(b, f"b{n}", report, B_stop=b_stop)
        X, Y, xy_an, k_an = point_deviation(b, R)
        # the branch's first point (a restart, so not labelled) is the start solution
        sols = [d.start_solution] + list(b.solutions)
        prof = np.array([profile_deviation(s, R) for s in sols])
        branches.append({"n": n, "B": b.par[:, 0].tolist(), "r": X.tolist(), "r_measure": "max|x|",
                         "y_halfwidth": Y.tolist(), "points": len(b), "end": b.message or "EP",
                         "B_stop": b_stop, "stop_reached": end["stop_reached"]})
        deviation.append({
            "n": n, "B": [float(s.par[0]) for s in sols],
            "radius_variation": prof[:, 0].tolist(), "curvature_variation": prof[:, 1].tolist(),
            "radius_variation_about_e3": prof[:, 2].tolist(),
            "labels": [int(s.label) for s in sols],
            "points": {"B": b.par[:, 0].tolist(), "xy_anisotropy": xy_an.tolist(),
                       "curvature_anisotropy": k_an.tolist()},
        })
    lim_point, lim_profile = linear_mode_limits(R)
    return {
        "params": {**params, "ENDBC_straight": 0.0, "ENDBC_branches": 1.0, "NPR": npr,
                   **{k: consts[k] for k in ("NTST", "NCOL", "EPSL", "EPSU", "EPSS")}},
        "branch_points": bps,
        "branch_points_paper": BP_PAPER if R == R_PAPER else None,
        "branch_points_formula": formula,
        "branch_point_rel_error": [m["rel_error"] for m in matched],
        "warnings": report.warnings,
        "branches": branches,
        "helix_deviation": deviation,
        "linear_mode_limit": {"point_data": lim_point, "profiles": lim_profile},
        "straight": {"B": straight.diagram[0].par[:, 0].tolist()},
    }


def draw(result, path):
    """Draw Fig. 17: the bifurcation diagram and the distance from helices along b1..b3.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    plt = _scene.pyplot()
    p = result["params"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.8))
    bmax = max(max(b["B"]) for b in result["branches"])
    ax.plot([0, bmax], [0, 0], "k-", lw=1.2)
    for b in result["branches"]:
        c = f"C{b['n'] - 1}"
        ax.plot(b["B"], b["r"], "-", color=c, lw=1.3, label=f"b{b['n']}: max|x|")
        ax.plot(b["B"], b["y_halfwidth"], "--", color=c, lw=1.1,
                label=f"b{b['n']}: (max y - min y)/2")
    ax.plot(result["branch_points"], [0] * len(result["branch_points"]), "o", color="C3", ms=5,
            label="BP: " + ", ".join(f"{x:.3f}" for x in result["branch_points"]))
    if result.get("branch_points_paper"):
        ax.plot(result["branch_points_paper"], [0] * 3, "x", color="k", ms=7,
                label="paper: " + ", ".join(f"{x:g}" for x in result["branch_points_paper"]))
    ax.set_xscale("symlog", linthresh=100)
    ax.set_xlim(0, bmax * 1.05)
    ax.set_xlabel("B")
    ax.set_ylabel("amplitude / L")
    ax.set_title("R = %g, $\\omega$ = 0: amplitudes of b1..b3 (equal, = r, on a helix)" % p["R"], fontsize=10)
    ax.legend(fontsize=7, loc="upper right", ncol=1)

    lim = result["linear_mode_limit"]
    for d in result["helix_deviation"]:
        c = f"C{d['n'] - 1}"
        pts = d["points"]
        bx.plot(pts["B"], pts["curvature_anisotropy"], "-", color=c, lw=1.1)
        bx.plot(pts["B"], pts["xy_anisotropy"], "--", color=c, lw=1.1)
        bx.plot(d["B"], d["curvature_variation"], "s", color=c, ms=4, mfc="none")
        bx.plot(d["B"], d["radius_variation"], "o", color=c, ms=4)
    bx.axhline(lim["profiles"], color="0.45", lw=0.9, ls=":")
    bx.axhline(lim["point_data"], color="0.45", lw=0.9, ls="-.")
    # legend for the measures (colours = branches as on the left)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color="k", marker="o", ls="none", ms=4,
                      label="profiles: (max-min)/mean of $\\sqrt{x^2+(y-\\bar y)^2}$"),
               Line2D([], [], color="k", marker="s", mfc="none", ls="none", ms=4,
                      label="profiles: (max-min)/mean of $\\kappa$"),
               Line2D([], [], color="k", ls="--", label="points: 1 - min/max of (max|x|, y half-width)"),
               Line2D([], [], color="k", ls="-",
                      label="points: 1 - min/max of (max|k$_1$|, max|k$_2$|)"),
               Line2D([], [], color="0.45", ls=":",
                      label="linear mode at BP, profiles: %.4f" % lim["profiles"]),
               Line2D([], [], color="0.45", ls="-.",
                      label="linear mode at BP, points: 1 - $\\sqrt{R}$ = %.4f" % lim["point_data"])]
    handles += [Line2D([], [], color=f"C{d['n'] - 1}", lw=3, label=f"b{d['n']}")
                for d in result["helix_deviation"]]
    bx.legend(handles=handles, fontsize=7, loc="upper center", ncol=2)
    bx.set_xscale("log")
    bx.set_ylim(0, 0.47)
    bx.set_xlabel("B")
    bx.set_ylabel("deviation from a helix (0 on a helix)")
    bx.set_title("distance from a helix along b1..b3", fontsize=10)
    _scene.save_figure(fig, path)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
