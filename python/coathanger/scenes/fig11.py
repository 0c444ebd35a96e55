"""Fig. 11: bifurcation diagram of the whirling isotropic rod, r/L against B at omega = 2.

The straight rod is continued in B with problem ``rod_int`` (the integral
centring int_0^1 y ds = 0, regular on the straight rod and exact on centred
helices; the pin y(1) = 0 would move the branch points to 28.43, 246.80,
836.36, see docs/rod-exact.md).  Its first three branch points are compared
with the paper (29.75, 247.44, 836.80) and formula (B) (29.7456, 247.4387,
836.7828), and b1..b3 are followed until r/L is within 1 % of 1/(n pi),
drawn over the exact helices of Appendix B.
"""

import math

import numpy as np

from . import _scene

from coathanger.rod import checks, driver, exact

NAME = "fig11"
DESCRIPTION = "whirling isotropic rod (omega = 2): straight branch, three branch points, b1..b3 (r/L vs B)"

NBP = 3
BP_PAPER = [29.75, 247.44, 836.80]          # Section 6.2 (valid for omega = 2, R = 1 only)
KEEP = ("T", "omega", "chi", "P", "R", "Gamma")


def _exact_radius(n, B, keep):
    """Exact |r| at B on branch n; 0 on the straight side of the branch point."""
    try:
        return abs(exact.radius(n, B, **keep))
    except ValueError:
        return 0.0


def compute(settings):
    """The numbers of Fig. 11: the whirling rod's straight branch, three branch points and b1..b3.

    Parameters
    ----------
    settings : dict
        The --set values (``_scene.parse_settings``): rod parameters and engine
        constants; what is not given takes coathanger.rod.driver's defaults.

    Returns
    -------
    dict
        JSON-ready: 'params', 'branch_points' (computed, the paper's for its
        parameters, exact, n, relative errors), 'warnings', 'branches' (per b_n: B,
        r, the exact r, the largest radius error and relative error in B, the
        points and how it ended, the helix errors), 'max_radius_error',
        'straight'.

    Raises
    ------
    ValueError
        If the parameters are invalid, anisotropic or twisted.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    params, consts = _scene.split(settings, scene_params={"omega": 2.0})
    checks.validate(params, NAME, isotropic=True)
    checks.refuse_twist(params, NAME)
    report = checks.Report(NAME)
    keep = {k: params[k] for k in KEEP}
    straight, matched = checks.checked_straight_branch(params, consts, NBP, report)
    bps = [float(bp.par[0]) for bp in straight.branch_points]
    exact_bps = [m["B_exact"] for m in matched]
    branches = []
    for bp, m in zip(straight.branch_points, matched):
        n = m["n"]
        b_stop = driver.stop_for_radius(n, 0.99, **keep)
        b = driver.helical_branch(bp, n, B_stop=b_stop, constants=dict(consts))[0]
        end = checks.check_branch_end(b, f"b{n}", report, B_stop=b_stop)
        B = b.par[:, 0]
        r = np.abs(driver.radius(b))
        r_ex = np.array([_exact_radius(n, x, keep) for x in B])
        # The first point is the branch point itself (the straight rod, r = 0):
        # there dr/dB is infinite, so its radius error only measures the
        # ~1e-10 error in B_n.  It is left out of the radius error and covered
        # by the (well-conditioned) error in B at the computed radius.
        B_at_r = exact.helix_B(n, np.arcsin(np.minimum(r * abs(n * math.pi), 1.0)), **keep)
        branches.append({
            "n": n, "B": B.tolist(), "r": r.tolist(), "r_exact": r_ex.tolist(),
            "max_radius_error": float(np.abs(r - r_ex)[1:].max()),
            "max_B_error_rel": float(np.max(np.abs(B_at_r - B) / B)),
            "points": len(b), "end": b.message or "EP", "B_stop": b_stop,
            "stop_reached": end["stop_reached"],
        })
        branches[-1].update({"helix_" + k: v for k, v in
                             checks.helix_errors(b, n, params, f"b{n}", report).items()})
    return {
        "params": {**params, "problem": straight.diagram[0].solutions[0].problem.name,
                   **{k: consts[k] for k in ("NTST", "NCOL", "EPSL", "EPSU", "EPSS")}},
        "branch_points": bps,
        "branch_points_paper": BP_PAPER if (params["omega"] == 2.0 and params["R"] == 1.0
                                            and params["T"] == 0.0 and params["chi"] == 0.0) else None,
        "branch_points_exact": exact_bps,
        "branch_point_n": [m["n"] for m in matched],
        "branch_point_rel_error": [m["rel_error"] for m in matched],
        "warnings": report.warnings,
        "branches": branches,
        "max_radius_error": max(b["max_radius_error"] for b in branches),
        "straight": {"B": straight.diagram[0].par[:, 0].tolist()},
    }


def draw(result, path):
    """Draw Fig. 11: r/L against B over the exact helices, with the branch points.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    plt = _scene.pyplot()
    p = result["params"]
    keep = {k: p[k] for k in KEEP}
    fig, ax = plt.subplots(figsize=(7, 4.6))
    bmax = max(max(b["B"]) for b in result["branches"])
    ax.plot([0, bmax], [0, 0], "k-", lw=1.2)
    for i, b in enumerate(result["branches"]):
        n = b["n"]
        th = np.linspace(0.0, math.asin(0.995), 300)
        ax.plot(exact.helix_B(n, th, **keep), np.sin(th) / abs(n * math.pi), "-", color="0.75", lw=4,
                label="exact helices (App. B)" if i == 0 else None)
        ax.plot(b["B"], b["r"], ".-", color=f"C{i}", lw=1.1, ms=2.5,
                label=f"b{n}  (max |r - r$_{{ex}}$| = {b['max_radius_error']:.0e})")
        ax.axhline(1 / abs(n * math.pi), color="0.85", lw=0.6, ls=":")
    ax.plot(result["branch_points"], [0] * len(result["branch_points"]), "o", color="C3", ms=5,
            label="BP: " + ", ".join(f"{x:.4f}" for x in result["branch_points"]))
    if result.get("branch_points_paper"):
        ax.plot(result["branch_points_paper"], [0] * len(result["branch_points_paper"]), "x",
                color="k", ms=7, label="paper: " + ", ".join(f"{x:.2f}" for x in result["branch_points_paper"]))
    ax.set_xscale("symlog", linthresh=100)
    ax.set_xlim(0, bmax * 1.05)
    ax.set_xlabel("B")
    ax.set_ylabel("r / L")
    ax.set_title("whirling rod, $\\omega$ = %g, R = %g (problem %s, $\\int y\\,ds = 0$)"
                 % (p["omega"], p["R"], p["problem"]), fontsize=10)
    ax.legend(fontsize=7.5, loc="upper right")
    _scene.save_figure(fig, path)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
