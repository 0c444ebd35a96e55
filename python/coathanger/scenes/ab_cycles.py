"""AUTO-07p demo ab: its equilibria and the periodic orbits born at its Hopf points.

At one value of PAR(2) = B (default 17, where the family of equilibria has
two folds and two Hopf points, one sub- and one supercritical), as AUTO's
ab.auto: c.ab.1 (u = 0 continued in B to its UZ labels), c.ab.2 (the
equilibria in PAR(1) = Da from the UZ at B), then c.ab.3 (cycles, IPS=2)
from every HB of that family, AUTO's constants files unchanged. c.ab.3
stops at the period 1000: the cycles end near a homoclinic orbit. It has
ILP = 0 (AUTO's choice: near the homoclinic end Da is constant to ~1e-9
while the period grows, and a fold test there changes sign in that noise),
so folds of cycles are not located; the stability of every cycle is drawn
from its multipliers (the upper family loses it at the homoclinic end).

The figure: (a) max u1 against Da, equilibria and cycles, stable solid and
unstable dashed, HB and LP marked with l1 at each HB; (b) the period of the
cycles against Da (log scale), growing toward the homoclinic end.
"""

from __future__ import annotations

import numpy as np

from . import _scene
from ._families import complex_pairs, stability_runs
from .auto_demos import demo_constants

NAME = "ab_cycles"
DESCRIPTION = "AUTO demo ab: equilibria and cycles from every HB in (Da, max u1), stability, HB/LP, period"


def _b_value(text):
    value = float(text)
    if value not in (14.0, 15.0, 16.0, 17.0, 18.0):
        raise ValueError("expected one of c.ab.1's labelled values 14, 15, 16, 17, 18")
    return value


SETTINGS = {"B": _b_value}


def _family(name, branch, p2, periodic):
    stable = (branch.pt < 0).tolist()
    if periodic:
        # the first point, the Hopf point itself, carries no stability (AUTO's)
        stable[0] = None
    return {"name": name, "p1": branch.par[:, 0].tolist(), "p2": float(p2),
            "period": branch["PERIOD"].tolist() if periodic else [None] * len(branch),
            "max_u1": branch["MAX u1"].tolist(), "stable": stable}


def _row(branch, sol):
    return int(np.flatnonzero(branch.lab == sol.label)[0])


def _saddle_eigenvalues(eq, par):
    """The eigenvalues (stable, unstable) of the saddle of ``eq`` at the parameters
    ``par`` (where a family of cycles ends at its homoclinic orbit): Newton from the
    family's nearest saddle point. The period grows like -ln|Da - Da_hom| / lambda_u."""
    from coathanger import problem
    prob = problem("ab")
    saddle = [r for r in range(len(eq)) if np.prod(eq.eigenvalues[r].real) < 0
              and not np.any(eq.eigenvalues[r].imag)]
    r = min(saddle, key=lambda k: abs(eq.par[k, 0] - par[0]))
    u = np.array([eq.u0[r, 0], eq.u0[r, 1]])
    for _ in range(20):
        f, jac = prob.eval_func(u, np.asarray(par, float), ijac=1)
        u = u - np.linalg.solve(jac, f)
    lam = np.sort(np.linalg.eigvals(prob.eval_func(u, np.asarray(par, float), ijac=1)[1]).real)
    return [float(lam[0]), float(lam[1])]


def _homoclinic_end(eq, br):
    """The end of a family of cycles near its homoclinic orbit: Da and the period
    there, the saddle's eigenvalues, how many points resolve Da - Da_end (while
    it decreases; beyond, Da is constant to the continuation's accuracy), and,
    if those reach the period 50, the slope dT / d ln|Da - Da_end| fitted over
    the resolved points with T >= 20 against the saddle's -1 / min(lambda_u,
    |lambda_s|) (the weaker rate governs the time spent near the saddle)."""
    da, period = br.par[:, 0], br["PERIOD"]
    lam = _saddle_eigenvalues(eq, br.par[-1, :3])
    dist = np.abs(da - da[-1])
    resolved = 1
    while resolved < len(dist) - 1 and dist[resolved] < dist[resolved - 1]:
        resolved += 1
    end = {"p1": float(da[-1]), "period": float(period[-1]), "saddle_eigenvalues": lam,
           "resolved_points": resolved}
    if period[resolved - 1] >= 50:
        sel = np.flatnonzero(period[:resolved] >= 20)
        end["log_law"] = {"slope_fitted": float(np.polyfit(np.log(dist[sel]), period[sel], 1)[0]),
                          "slope_saddle": -1.0 / min(lam[1], -lam[0])}
    return end


def compute(settings):
    """The numbers of AUTO's demo ab: equilibria and the cycles of every Hopf point.

    Parameters
    ----------
    settings : dict
        The --set values: B (one of c.ab.1's labelled values 14..18, default 17).

    Returns
    -------
    dict
        JSON-ready: 'problem', 'B', 'constants' (the files run), 'families' (per
        family: name, Da, B, period, max u1, stability per point; cycles also their
        homoclinic 'end'), 'special_points' (HB and LP with their eigenvalues; an HB
        also its period, multipliers and l1).
    """
    from coathanger import run
    b_value = settings.get("B", 17.0)
    start = run("ab", c=demo_constants("ab.1"))
    uz = next(s for s in start.solutions if abs(s.par[1] - b_value) < 1e-6)
    equilibria = run(uz, c=demo_constants("ab.2"))
    eq = equilibria.branches[0]
    families = [_family(f"equilibria, B = {b_value:g}", eq, b_value, periodic=False)]
    special = []
    for sol in equilibria.solutions:
        if sol.ty_name not in ("HB", "LP"):
            continue
        lam = eq.eigenvalues[_row(eq, sol)]
        point = {"type": sol.ty_name, "family": families[0]["name"], "label": sol.label,
                 "p1": float(sol.par[0]), "p2": float(sol.par[1]), "max_u1": float(sol.u[0, 0]),
                 "eigenvalues": complex_pairs(lam)}
        if sol.ty_name == "HB":
            # the orbit of zero amplitude: period 2 pi / w, multipliers exp(lambda T)
            period = 2 * np.pi / float(np.max(lam.imag))
            point.update(period=period, multipliers=complex_pairs(np.exp(lam * period)), l1=sol.lyapunov)
        else:
            point.update(period=None, multipliers=[])
        special.append(point)
    for hb in equilibria("HB"):
        br = run(hb, c=demo_constants("ab.3")).branches[0]
        fam = _family(f"cycles from HB {hb.label} (Da = {hb.par[0]:.5f})", br, b_value, periodic=True)
        fam["end"] = _homoclinic_end(eq, br)
        families.append(fam)
    return {"problem": "ab", "B": b_value, "constants": ["c.ab.1", "c.ab.2", "c.ab.3"],
            "families": families, "special_points": special}


def _draw_families(ax, result, y_key, x_of=None, rows=None):
    colours = ["k", "C0", "C3", "C2"]
    for k, fam in enumerate(result["families"]):
        periodic = fam["period"][0] is not None
        if y_key == "period" and not periodic:
            continue
        x = fam["p1"] if x_of is None else x_of(fam)
        n = len(x) if rows is None else rows(fam)
        label = fam["name"]
        for xs, ys, st in stability_runs(x[:n], fam[y_key][:n], fam["stable"][:n]):
            ax.plot(xs, ys, "-" if st else "--", color=colours[k % len(colours)], lw=1.5 if st else 1.1,
                    label=label)
            label = None


def _draw_points(ax, result, annotate):
    seen = set()
    for sp in result["special_points"]:
        marker = {"HB": "s", "LP": "^"}[sp["type"]]
        ax.plot(sp["p1"], sp["max_u1"], marker, mfc="k", mec="k", ms=6, zorder=5,
                label=None if sp["type"] in seen else sp["type"])
        seen.add(sp["type"])
        if sp["type"] == "HB" and annotate:
            left = sp["l1"] > 0      # the lower one, beside the inset
            ax.annotate(f"l1 = {sp['l1']:.3g}\n({'sub' if sp['l1'] > 0 else 'super'}critical)",
                        (sp["p1"], sp["max_u1"]), xytext=(-62 if left else 8, -24),
                        textcoords="offset points", fontsize=8)


def draw(result, path):
    """Draw the demo: (a) max u1 against Da, (b) the period toward the homoclinic ends.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    plt = _scene.pyplot()
    fig, (ax, axp) = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": [1.3, 1]})
    _draw_families(ax, result, "max_u1")
    _draw_points(ax, result, annotate=True)
    cyc = [f for f in result["families"] if f["period"][0] is not None]
    ax.plot([], [], "k-", lw=1.5, label="stable")
    ax.plot([], [], "k--", lw=1.1, label="unstable")
    ax.set_xlabel("Da = PAR(1)")
    ax.set_ylabel("max u1")
    ax.set_title(f"(a) AUTO demo ab, B = {result['B']:g}: equilibria and cycles (c.ab.1-3)", fontsize=10)
    # where the folds, the lower Hopf point and both homoclinic ends crowd together
    ends = [f["end"]["p1"] for f in cyc]
    near = [sp["p1"] for sp in result["special_points"] if sp["p1"] < 1.1 * max(ends)] + ends
    lo, hi = min(near), max(near)
    pad = 0.15 * (hi - lo)
    inset = ax.inset_axes([0.56, 0.07, 0.42, 0.6])
    _draw_families(inset, result, "max_u1")
    _draw_points(inset, result, annotate=False)
    for k, fam in enumerate(cyc):
        for a in (ax, inset):
            a.plot(fam["end"]["p1"], fam["max_u1"][-1], "x", color="k", ms=6, zorder=6,
                   label="end (period 1000)" if (a is ax and k == 0) else None)
    inset.set_xlim(lo - pad, hi + pad)
    inset.set_ylim(0.25, 1.05)
    inset.tick_params(labelsize=7)
    inset.set_title("near the folds and the homoclinic ends", fontsize=7.5)
    ax.indicate_inset_zoom(inset, edgecolor="0.5")
    ax.legend(fontsize=7.5, loc="upper left")
    # the period against the distance from the family's end, over the points that
    # resolve it: the logarithmic law of a homoclinic approach
    _draw_families(axp, result, "period", x_of=lambda f: np.abs(np.asarray(f["p1"]) - f["end"]["p1"]),
                   rows=lambda f: f["end"]["resolved_points"])
    for k, fam in enumerate(cyc):
        law = fam["end"].get("log_law")
        if law is None:
            continue
        n = fam["end"]["resolved_points"]
        dist = np.abs(np.asarray(fam["p1"][:n]) - fam["end"]["p1"])
        per = np.asarray(fam["period"][:n])
        k = int(np.argmin(np.abs(per - 60.0)))     # anchored inside the fitted range (T >= 20)
        x0, t0 = dist[k], per[k]
        xs = np.logspace(np.log10(dist[-1]), np.log10(dist[per >= 20][0]), 10)
        axp.plot(xs, t0 + law["slope_saddle"] * np.log(xs / x0), ":", color="0.3", lw=1.2,
                 label=f"saddle's rate: dT/d ln|Da - Da_end| = {law['slope_saddle']:.3g} "
                       f"(fitted {law['slope_fitted']:.3g})")
    for sp in result["special_points"]:
        if sp["type"] == "HB":
            fam = next(f for f in cyc if f["p1"][0] == sp["p1"])
            axp.plot(abs(sp["p1"] - fam["end"]["p1"]), sp["period"], "s", mfc="k", mec="k", ms=5)
    axp.set_xscale("log")
    top = max(f["period"][f["end"]["resolved_points"] - 1] for f in cyc)
    axp.set_ylim(0, 1.1 * top)
    axp.set_xlabel("|Da - Da_end| (Da_end: the family's end, period 1000)")
    axp.set_ylabel("period")
    axp.set_title("(b) period toward the homoclinic end (while Da - Da_end is resolved)", fontsize=10)
    axp.legend(fontsize=7.5, loc="upper left")
    fig.subplots_adjust(left=0.055, right=0.99, bottom=0.1, top=0.93, wspace=0.17)
    _scene.save_figure(fig, path, tight=False)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
