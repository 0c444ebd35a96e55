"""Fig. 20: Hamiltonian-Hopf loci of b1 in (R, B) at omega = gamma = 0.

Each HH point of b1 at R = 0.55 (fig18) is a fold in B of the curve (B, lam_i)
of an imaginary eigenvalue in ``rod_eig30``; the fold is continued in (B, R)
(ISW = 2, coathanger.folds) both ways until it meets the pitchfork
B = pi^3 sqrt(R), where b1's amplitude vanishes (coathanger.rod.hh_loci).
Loci through several HH points at R = 0.55 are one curve, drawn once. The
pitchfork curves (n pi)^3 sqrt(R) are dotted; b1 is unstable between a locus
and the pitchfork curve, shaded only for a locus with both ends computed.
A run that stops where the colliding eigenfunction's measure (rod_eig30's
normalisation) crosses 0 is marked with a cross, one where lam_i -> 0 with b1's
amplitude finite (off the pitchfork) with a square: stops, not ends
(docs/loci.md).

By default only H12's two HH points at R = 0.55 (23.19, 54.69; SEEDS 0, 1) are
started from: that run takes ~8 min on a shared 2-core machine. The H56 seeds
(``--set seeds=all``) were not run to completion (docs/loci.md "Not done").
"""

import math

import numpy as np

from . import _scene

from coathanger.rod import hh_loci

NAME = "fig20"
DESCRIPTION = "Hamiltonian-Hopf loci of b1 in (R, B), omega = gamma = 0, ending on B = pi^3 sqrt(R)"


def _seeds(text):
    """'all' or comma-separated indices into hh_loci.SEEDS."""
    if text.strip() == "all":
        return tuple(range(len(hh_loci.SEEDS)))
    try:
        idx = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise ValueError(f"give 'all' or indices 0..{len(hh_loci.SEEDS) - 1} into hh_loci.SEEDS") from None
    if not idx or any(not 0 <= i < len(hh_loci.SEEDS) for i in idx):
        raise ValueError(f"give 'all' or indices 0..{len(hh_loci.SEEDS) - 1} into hh_loci.SEEDS")
    return idx


SETTINGS = {"seeds": _seeds}

#: the HH points started from by default (indices into hh_loci.SEEDS): see the module docstring
DEFAULT_SEEDS = (0, 1)


def compute(settings):
    settings = dict(settings)
    seeds = tuple(hh_loci.SEEDS[i] for i in settings.pop("seeds", DEFAULT_SEEDS))
    params, consts = _scene.split(settings, {"R": hh_loci.R_PAPER})
    if params["omega"] != 0.0 or params["damping"] != 0.0:
        raise ValueError(f"{NAME} is the paper's stationary undamped rod: do not --set omega or damping")
    result = hh_loci.compute_loci(params["R"], seeds=seeds)
    loci = [lo.as_json() for lo in result["loci"]]
    return {"params": {"R_start": params["R"], "omega": 0.0, "damping": 0.0, "problem": "rod_eig30",
                       "ENDBC": 1.0, "LINBC": "as ENDBC",
                       "seeds": [[x.name, x.B, x.lam_i] for x in seeds]},
            "branch_point": result["branch_point"], "hh_points": result["hh_points"], "loci": loci,
            "ends_vs_pitchfork": [[B / hh_loci.pitchfork_B(R) - 1 for R, B in lo["ends"]] for lo in loci]}


def draw(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    fig, ax = plt.subplots(figsize=(5.6, 4.6))
    loci = result["loci"]
    Rs = np.concatenate([np.asarray(lo["R"], float) for lo in loci])
    Bs = np.concatenate([np.asarray(lo["B"], float) for lo in loci])
    r_lo, r_hi = max(0.0, Rs.min() - 0.05), min(1.0, Rs.max() + 0.05)
    rr = np.linspace(r_lo, r_hi, 300)
    b_top = Bs.max() * 1.1
    for n in (1, 2):
        b = hh_loci.pitchfork_B(rr, n)
        if b.min() < b_top:
            ax.plot(rr, b, ":", color="k", lw=1.2, label="pitchfork $(n\\pi)^3\\sqrt{R}$" if n == 1 else None)
    # pieces of one locus (started from different HH points, e.g. on either side of a
    # stop) share its colour and legend entry
    colours = {name: f"C{k}" for k, name in enumerate(dict.fromkeys(lo["name"] for lo in loci))}
    labelled = set()
    for lo in loci:
        R, B = np.asarray(lo["R"], float), np.asarray(lo["B"], float)
        col = colours[lo["name"]]
        ends = np.asarray(lo["ends"], float).reshape(-1, 2)
        # the unstable region: between the locus and the pitchfork curve joining its ends
        if len(ends) == 2:
            e = np.sort(ends[:, 0])
            rp = np.linspace(e[0], e[1], 100)
            poly = np.vstack([np.column_stack([R, B]), np.column_stack([rp, hh_loci.pitchfork_B(rp)])[::-1]
                              if R[-1] > R[0] else np.column_stack([rp, hh_loci.pitchfork_B(rp)])])
            ax.add_patch(Polygon(poly, closed=True, facecolor=col, alpha=0.18, edgecolor="none"))
        ax.plot(R, B, "-", color=col, lw=1.6,
                label=None if lo["name"] in labelled else f"$H_{{{lo['name'][1:]}}}$")
        labelled.add(lo["name"])
        ax.plot(ends[:, 0], ends[:, 1], "o", color=col, ms=5)
        # where a run stopped without reaching the pitchfork (the measure's zero)
        for st in lo.get("stops", []):
            if st["kind"] == "measure_zero":
                ax.plot(st["R"], st["B"], "x", color=col, ms=7, mew=1.6)
            else:               # lam_i -> 0 with b1's amplitude finite: not on the pitchfork
                ax.plot(st["R"], st["B"], "s", mfc="none", color=col, ms=6, mew=1.4)
    ax.axvline(result["params"]["R_start"], color="0.6", lw=0.7, ls="--")
    ax.set_xlim(r_lo, r_hi)
    ax.set_ylim(0.9 * min(Bs.min(), hh_loci.pitchfork_B(r_lo)), b_top)
    ax.set_xlabel("$R$")
    ax.set_ylabel("$B$")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(f"Hamiltonian-Hopf loci of b1, $\\omega$ = $\\gamma$ = 0\n"
                 f"(started at R = {result['params']['R_start']:g}, dashed)\n"
                 f"dots: ends on the pitchfork; crosses: runs stopped where $\\nu$ = 0;\n"
                 f"squares: $\\lambda_i \\to 0$ off the pitchfork (b1's amplitude finite)",
                 fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
