"""AUTO-07p demo lor: the period-doubling cascade of the Lorenz equations' cycles.

As AUTO's lor.auto, with its constants files unchanged: c.lor.1 continues
the stable periodic orbit at r = 280 (b = 8/3, sigma = 10) from a data file
down to r = 200, through its period doubling PD1; c.lor.2 switches there
(ISW = -1) onto the doubled family, with its own PD2; c.lor.3 switches at
PD2, down to its PD3. The data file is this project's orbit
(``coathanger.problems.lor.starting_orbit``: integrated and closed by
Newton's method), not AUTO's lor.dat.

The figure: (a) max x against r, stable solid and unstable dashed, the PDs
marked; (b) the orbits at PD1, PD2 and PD3 in the (x, z) plane, periods T,
2T, 4T. The JSON adds the ratio (r_PD1 - r_PD2) / (r_PD2 - r_PD3), the first
estimate of Feigenbaum's delta = 4.669... (which the ratios approach only
along the cascade).
"""

from __future__ import annotations

import os
import tempfile

import numpy as np

from . import _scene
from ._families import complex_pairs, stability_runs
from .auto_demos import demo_constants

NAME = "lorenz_pd"
DESCRIPTION = "AUTO demo lor: the Lorenz cycles' period doublings PD1, PD2, PD3 (c.lor.1-3), max x vs r, orbits"

FEIGENBAUM_DELTA = 4.669201609102990


def compute(settings):
    """The numbers of AUTO's demo lor: the Lorenz cycles' period doublings PD1, PD2, PD3.

    Parameters
    ----------
    settings : dict
        Unused (the demo's constants files are run unchanged).

    Returns
    -------
    dict
        JSON-ready: 'problem', 'constants', 'families' (per period: r, period,
        max x, stability), 'special_points' (the PDs with their multipliers),
        'orbits' (the PD orbits' t, x, z), 'feigenbaum_ratio' (None with fewer than
        three PDs) and 'feigenbaum_delta'.
    """
    from coathanger import run
    from coathanger.problems.lor import write_starting_orbit
    with tempfile.TemporaryDirectory() as tmp:
        dat = os.path.join(tmp, "lor.dat")
        write_starting_orbit(dat)
        runs = [run("lor", c=demo_constants("lor.1"), dat=dat)]
    for k in (2, 3):
        runs.append(run(runs[-1]("PD")[0], c=demo_constants(f"lor.{k}")))
    families, special, orbits = [], [], []
    for k, diagram in enumerate(runs):
        b = diagram.branches[0]
        stable = (b.pt < 0).tolist()
        if k > 0:
            # the first point of a switched family is the doubled PD orbit: no stability claimed
            stable[0] = None
        name = f"period {2 ** k} (branch {b.number})"
        families.append({"name": name, "p1": b.par[:, 0].tolist(), "p2": float(b.par[0, 1]),
                         "period": b["PERIOD"].tolist(), "max_u1": b["MAX x"].tolist(),
                         "stable": stable})
        for sol in diagram("PD"):
            r = int(np.flatnonzero(b.lab == sol.label)[0])
            special.append({"type": "PD", "family": name, "label": sol.label,
                            "p1": float(sol.par[0]), "p2": float(sol.par[1]),
                            "period": float(sol.par[10]), "max_u1": float(b["MAX x"][r]),
                            "multipliers": complex_pairs(b.multipliers[r])})
            orbits.append({"family": name, "label": sol.label, "p1": float(sol.par[0]),
                           "period": float(sol.par[10]), "t": sol.t.tolist(),
                           "x": sol.u[:, 0].tolist(), "z": sol.u[:, 2].tolist()})
    r_pd = [sp["p1"] for sp in special]
    ratio = (r_pd[0] - r_pd[1]) / (r_pd[1] - r_pd[2]) if len(r_pd) >= 3 else None
    return {"problem": "lor", "constants": ["c.lor.1", "c.lor.2", "c.lor.3"],
            "families": families, "special_points": special, "orbits": orbits,
            "feigenbaum_ratio": ratio, "feigenbaum_delta": FEIGENBAUM_DELTA}


def draw(result, path):
    """Draw the demo: (a) max x against r with the PDs, (b) the orbits at the PDs.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    plt = _scene.pyplot()
    fig, (ax, axo) = plt.subplots(1, 2, figsize=(11.5, 4.8), gridspec_kw={"width_ratios": [1.2, 1]})
    colours = {f["name"]: f"C{k}" for k, f in enumerate(result["families"])}
    for f in result["families"]:
        label = f["name"]
        for xs, ys, st in stability_runs(f["p1"], f["max_u1"], f["stable"]):
            ax.plot(xs, ys, "-" if st else "--", color=colours[f["name"]], lw=1.6 if st else 1.1,
                    label=label)
            label = None
    for k, sp in enumerate(result["special_points"]):
        ax.plot(sp["p1"], sp["max_u1"], "o", mfc="w", mec="k", ms=7, zorder=5,
                label="PD (a multiplier -1)" if k == 0 else None)
        # PD2 and PD3 are close: their labels go to opposite sides
        offset = [(6, 8), (10, -30), (-62, 10)][k % 3]
        ax.annotate(f"PD{k + 1}\nr = {sp['p1']:.4f}", (sp["p1"], sp["max_u1"]), xytext=offset,
                    textcoords="offset points", fontsize=8)
    ax.plot([], [], "k-", lw=1.6, label="stable")
    ax.plot([], [], "k--", lw=1.1, label="unstable")
    ax.set_xlabel("r = PAR(1)")
    ax.set_ylabel("max x")
    title = "(a) AUTO demo lor (b = 8/3, \u03c3 = 10): c.lor.1-3"
    if result["feigenbaum_ratio"] is not None:
        title += "\n(r_PD1 \u2212 r_PD2)/(r_PD2 \u2212 r_PD3) = %.3f  (Feigenbaum's \u03b4 = %.3f)" % (
            result["feigenbaum_ratio"], result["feigenbaum_delta"])
    ax.set_title(title, fontsize=9.5)
    ax.legend(fontsize=8, loc="lower right")
    for k, o in enumerate(result["orbits"]):
        axo.plot(o["x"], o["z"], "-", color=colours[o["family"]], lw=1.0,
                 label=f"PD{k + 1}: r = {o['p1']:.3f}, T = {o['period']:.4f} ({o['family'].split(' (')[0]})")
    axo.set_xlabel("x")
    axo.set_ylabel("z")
    axo.set_title("(b) the orbits at the period doublings", fontsize=9.5)
    axo.legend(fontsize=7.5, loc="upper center")
    lo, hi = axo.get_ylim()
    axo.set_ylim(lo, hi + 0.25 * (hi - lo))
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.1, top=0.88, wspace=0.2)
    _scene.save_figure(fig, path, tight=False)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
