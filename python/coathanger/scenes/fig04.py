"""Fig. 4: bifurcation diagram of the isotropic rod, r/L against B.

The straight rod from B = 0 past its sixth branch point (with twisted
supports, chi /= 0, its seventh, so that b0 -- n = 0, which buckles too --
joins b1..b6), the branch points located and matched to the n of the exact
values (buckling) of Appendix B, and branches b_n continued until r/L is
within 1 % of 1/|n pi + chi|, every point checked against the exact
(twisted) helices of Appendix B and drawn over them. For chi /= 0 the last
condition at s = 1 is the sliding condition F(1).e2 = 0 (see
coathanger.rod.driver). Deviations (a branch point off or missing, a branch
that ended before its stop, a branch off the exact helices) are warnings,
also listed under "warnings" in the JSON.
"""

import math
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from . import _scene

from coathanger.rod import checks, driver, exact

NAME = "fig04"
DESCRIPTION = "isotropic rod: straight branch, six branch points, helical branches b1..b6 (r/L vs B)"

NBP = 6
FRACTION = 0.99       # branches stop at r = FRACTION / |n pi + chi|
# Steps on the helical branches (arclength in the driver's natural units, a
# branch is about 8 long): every point is a converged collocation solution
# checked against the exact helix, so the step only has to keep Newton
# converging on the right branch. The step grows while Newton needs at most
# ITNW/2 iterations; the chord iterations to EPSU = 1e-10 take 5-6 at any
# step (each about a tenth of a factorisation), so ITNW = 12 lets the step
# reach 1.6: 12 steps per branch (17 at ITNW 9, DSMAX 0.8; 38 at the
# driver's 0.02..0.2), errors unchanged (docs/performance.md, section 8).
STEPS = {"DS": 0.3, "DSMAX": 1.6, "ITNW": 12}
# The mesh of a helical branch: its error depends on NTST / Omega (Omega =
# n pi + chi turns per length; b6's error at NTST 24 is b4's at 16), so each
# branch gets NTST = HELIX_NTST_PER_PI |Omega| / pi intervals (at least
# HELIX_NTST_MIN) of NCOL = HELIX_NCOL points: profile error ~1.2e-10 on
# every branch (NCOL 6 needs ~7 per pi for the same, at more cost), r within
# 1e-12. The straight branch keeps the driver's mesh (its BPs are within
# 4e-12). An NTST or NCOL given with --set applies to every run instead.
HELIX_NTST_PER_PI = 5.0
HELIX_NTST_MIN = 4
HELIX_NCOL = 7
# Leaving a pinned BP (chi = omega = 0) before the centring: one step of 0.1
# instead of the driver's two of 0.05 (the same distance, one factorisation
# less), and the centring done by the branch run's own start (two fewer).
LEAVE = (1, 0.1)


def helix_mesh(n, chi, settings):
    """NTST, NCOL of helical branch n: scaled with Omega unless --set gives either.

    Parameters
    ----------
    n : int
        Branch number (Omega = n pi + chi).
    chi : float
        Twist of the supports.
    settings : dict
        The scene's --set values.

    Returns
    -------
    dict
        ``{"NTST": ..., "NCOL": ...}``, or {} when settings give NTST or NCOL
        (then they apply to every run).
    """
    if "NTST" in settings or "NCOL" in settings:
        return {}
    ntst = max(HELIX_NTST_MIN, math.ceil(HELIX_NTST_PER_PI * abs(n * math.pi + chi) / math.pi - 1e-9))
    return {"NTST": ntst, "NCOL": HELIX_NCOL}


def compute(settings):
    params, consts = _scene.split(settings)
    helix_consts = {**consts, **{k: v for k, v in STEPS.items() if k not in settings}}
    checks.validate(params, NAME, isotropic=True)
    report = checks.Report(NAME)
    keep = checks.exact_params(params)
    nbp = NBP + (params["chi"] != 0.0)
    straight, matched = checks.checked_straight_branch(params, consts, nbp, report, pieces=True)
    expected = checks.expected_branch_points(params, params["B"], nbp)
    jobs = []
    for bp, m in zip(straight.branch_points, matched):
        n = m["n"]
        a, b = _coefficients(n, keep)
        r_lim = FRACTION / abs(n * math.pi + params["chi"])
        # b = 0: B(theta) constant (n = 0, T = 0), the branch is stopped by its radius
        stop = ({"B_stop": driver.stop_for_radius(n, FRACTION, **keep)}
                if abs(b) > 1e-9 * max(1.0, abs(a)) else {"r_stop": r_lim})
        mesh = helix_mesh(n, params["chi"], settings)
        jobs.append((bp, n, r_lim, stop, mesh))
    # The helical branches are independent: computed in threads (the engine
    # releases the GIL; its calls overlap only with a thread-safe BLAS, see
    # engine.engine_calls), reported in order as if sequential.
    pool = ThreadPoolExecutor(max_workers=max(1, min(len(jobs), os.cpu_count() or 1)))
    try:
        futures = [pool.submit(driver.helical_branch, bp, n, constants={**helix_consts, **mesh},
                               leave=LEAVE, centre_in_branch=True, **stop)
                   for bp, n, _, stop, mesh in jobs]
        for future in futures:
            future.exception()
    finally:
        # On Ctrl-C the branches not yet started are dropped (the running ones end first).
        pool.shutdown(wait=True, cancel_futures=True)
    branches = []
    for (bp, n, r_lim, stop, mesh), future in zip(jobs, futures):
        name = f"b{n}"
        exc = future.exception()
        if exc is not None:   # reported, the other branches go on
            report.warn(f"{name} could not be computed: {exc}")
            continue
        d = future.result()
        br = d[0]
        r = driver.radius(br)
        entry = {"n": n, "B": br.par[:, 0].tolist(), "r": np.abs(r).tolist(), "r_limit": r_lim,
                 "NTST": mesh.get("NTST", consts["NTST"]), "NCOL": mesh.get("NCOL", consts["NCOL"]),
                 **stop}
        entry.update(checks.check_branch_end(br, name, report, radius=r, **stop))
        entry.update(checks.helix_errors(br, n, params, name, report))
        branches.append(entry)
    return {"params": {**params, **{k: consts[k] for k in ("NTST", "NCOL", "EPSL", "EPSU", "EPSS")},
                       "problem": driver.problem_for(params)},
            "branch_points": [m["B"] for m in matched],
            "branch_points_exact": [m["B_exact"] for m in matched],
            "branch_point_n": [m["n"] for m in matched],
            "branch_point_rel_error": [m["rel_error"] for m in matched],
            "expected_branch_points": [{"n": n, "B": B} for n, B in expected],
            "branches": branches,
            "max_state_error": max((b["max_state_error_s0"] for b in branches), default=None),
            "max_profile_error": max((b["max_profile_error"] for b in branches), default=None),
            "max_B_error_rel": max((b["max_B_error_rel"] for b in branches), default=None),
            "warnings": report.warnings,
            "straight": {"B": straight.diagram[0].par[:, 0].tolist()}}


def _coefficients(n, keep):
    """B(theta) = a + b / cos(theta) on branch n (Appendix B)."""
    B0, B1 = exact.helix_B(n, 0.0, **keep), exact.helix_B(n, math.pi / 3, **keep)
    return 2 * B0 - B1, B1 - B0


def draw(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter
    fig, ax = plt.subplots(figsize=(7, 4.5))
    p = result["params"]
    keep = checks.exact_params(p)
    Bs = [x for b in result["branches"] for x in b["B"]] + result["straight"]["B"]
    ax.plot([min(Bs), max(Bs)], [0, 0], "k-", lw=1.2)
    for i, b in enumerate(result["branches"]):
        n = b["n"]
        om = abs(n * math.pi + p["chi"])
        th = np.linspace(0.0, math.asin(0.995), 300)
        ax.plot(exact.helix_B(n, th, **keep) + 0 * th, np.sin(th) / om, "-", color="0.75", lw=3,
                label="exact helices (App. B)" if i == 0 else None)
        ax.plot(b["B"], b["r"], "-", lw=1.2, color=f"C{i % 10}", label=f"b{n}")
        ax.axhline(1 / om, color="0.85", lw=0.6, ls=":")
    ax.plot(result["branch_points"], [0] * len(result["branch_points"]), "o", color="k", ms=4,
            label="BP")
    # b0 (chi /= 0) grows to r = 1/|chi|: the axis shows the other branches, b0 leaves it
    lims = [1 / abs(b["n"] * math.pi + p["chi"]) for b in result["branches"] if b["n"] != 0]
    if lims and any(b["n"] == 0 for b in result["branches"]):
        top = 1.15 * max(lims)
        ax.set_ylim(-0.02 * top, top)
        b0 = next(b for b in result["branches"] if b["n"] == 0)
        ax.annotate(f"b0 up to r/L = {max(b0['r']):.3g}", (b0["B"][-1], top), xytext=(8, -14),
                    textcoords="offset points", fontsize=8)
    ax.set_xscale("symlog", linthresh=100)
    # No mathtext anywhere (plain tick labels, a Unicode title): its parser
    # costs ~0.2 s per process, a third of the drawing.
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
    ax.set_xlim(min(Bs), 1.1 * max(Bs))
    ax.set_xlabel("B")
    ax.set_ylabel("r / L")
    title = "coat hanger rod, \u03c9 = %g, \u03c7 = %g, T = %g: grey = exact helices (Appendix B)" % (
        p["omega"], p["chi"], p["T"])
    if result.get("warnings"):
        title += "\nWARNING: %d check(s) failed, see the JSON" % len(result["warnings"])
    ax.set_title(title, fontsize=9, color="C3" if result.get("warnings") else "k")
    ax.legend(fontsize=8, ncol=2)
    # Fixed margins (the labels are fixed): tight_layout's layout pass costs
    # as much again as the drawing's text.
    fig.subplots_adjust(left=0.095, right=0.985, bottom=0.11, top=0.88 if result.get("warnings") else 0.93)
    fig.savefig(path, dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
