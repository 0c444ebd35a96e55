"""Fig. 20: Hamiltonian-Hopf loci of b1 in (R, B) at omega = gamma = 0.

Each HH point of b1 at R = 0.55 (fig18) is a fold in B of the curve (B, lam_i)
of an imaginary eigenvalue; the fold is continued in (B, R) (ISW = 2,
coathanger.folds) both ways on ``rod_eig30q`` (the eigenfunction normalised
by int v_i.v_i ds, which cannot vanish) until it meets the pitchfork
B = pi^3 sqrt(R), where b1's amplitude vanishes (coathanger.rod.hh_loci), or
runs into the origin (H12's second end, along B ~ 1.354 pi^3 sqrt(R)).
Loci through several HH points at R = 0.55 are one curve, drawn once: H12
(23.19 and 54.69) and H56 (23.30 and 23.65, both ends at one pitchfork
point). The pitchfork curves (n pi)^3 sqrt(R) are dotted; b1 is unstable
between a locus and the pitchfork curve (shaded). Ends on the pitchfork are
dots, the origin end a square (docs/loci.md). ``--set seeds=0,1`` runs H12
only.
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

#: the HH points started from by default (indices into hh_loci.SEEDS): all four
DEFAULT_SEEDS = tuple(range(len(hh_loci.SEEDS)))


def compute(settings):
    """The numbers of Fig. 20: the Hamiltonian-Hopf loci of b1 in (R, B).

    Parameters
    ----------
    settings : dict
        The --set values: R (the start, default hh_loci.R_PAPER), engine
        constants and seeds (indices into hh_loci.SEEDS, default all).

    Returns
    -------
    dict
        JSON-ready: 'params' (the start R, the problem, the seeds), 'branch_point',
        'hh_points' (at the start R), 'loci' (each locus' points, ends and stops),
        'ends_vs_pitchfork' (B / (pi^3 sqrt(R)) - 1 at each end).

    Raises
    ------
    ValueError
        If omega or damping is set, or seeds is malformed.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    settings = dict(settings)
    seeds = tuple(hh_loci.SEEDS[i] for i in settings.pop("seeds", DEFAULT_SEEDS))
    params, consts = _scene.split(settings, {"R": hh_loci.R_PAPER})
    if params["omega"] != 0.0 or params["damping"] != 0.0:
        raise ValueError(f"{NAME} is the paper's stationary undamped rod: do not --set omega or damping")
    result = hh_loci.compute_loci(params["R"], seeds=seeds, system=hh_loci.QUADRATIC)
    loci = [lo.as_json() for lo in result["loci"]]
    return {"params": {"R_start": params["R"], "omega": 0.0, "damping": 0.0, "problem": hh_loci.QUADRATIC,
                       "ENDBC": 1.0, "LINBC": "as ENDBC",
                       "seeds": [[x.name, x.B, x.lam_i] for x in seeds]},
            "branch_point": result["branch_point"], "hh_points": result["hh_points"], "loci": loci,
            "ends_vs_pitchfork": [[B / hh_loci.pitchfork_B(R) - 1 for R, B in lo["ends"]] for lo in loci]}


def _closed(lo):
    """The locus' points with its origin end (if any) added at its side."""
    R, B = list(lo["R"]), list(lo["B"])
    for st in lo.get("stops", []):
        if st["kind"] == "origin":
            R, B = ([0.0] + R, [0.0] + B) if st.get("at") == "first" else (R + [0.0], B + [0.0])
    return np.asarray(R, float), np.asarray(B, float)


def draw(result, path):
    """Draw Fig. 20: the loci over the pitchfork curves, the unstable regions shaded.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    plt = _scene.pyplot()
    from matplotlib.patches import Polygon

    fig, ax = plt.subplots(figsize=(5.6, 4.6))
    loci = result["loci"]
    curves = [_closed(lo) for lo in loci]
    Rs = np.concatenate([c[0] for c in curves])
    Bs = np.concatenate([c[1] for c in curves])
    r_lo, r_hi = max(0.0, Rs.min() - 0.05), min(1.0, Rs.max() + 0.05)
    rr = np.linspace(r_lo, r_hi, 300)
    b_top = Bs.max() * 1.1
    for n in (1, 2):
        b = hh_loci.pitchfork_B(rr, n)
        if b.min() < b_top:
            ax.plot(rr, b, ":", color="k", lw=1.2, label="pitchfork $(n\\pi)^3\\sqrt{R}$" if n == 1 else None)
    colours = {name: f"C{k}" for k, name in enumerate(dict.fromkeys(lo["name"] for lo in loci))}
    labelled = set()
    for lo, (R, B) in zip(loci, curves):
        col = colours[lo["name"]]
        ends = np.asarray(lo["ends"], float).reshape(-1, 2)
        origin = any(st["kind"] == "origin" for st in lo.get("stops", []))
        # the unstable region: between the locus and the pitchfork curve joining its ends
        if len(ends) + origin == 2:
            rp = np.linspace(R[-1], R[0], 100)
            poly = np.vstack([np.column_stack([R, B]), np.column_stack([rp, hh_loci.pitchfork_B(rp)])])
            ax.add_patch(Polygon(poly, closed=True, facecolor=col, alpha=0.18, edgecolor="none"))
        ax.plot(R, B, "-", color=col, lw=1.4,
                label=None if lo["name"] in labelled else f"$H_{{{lo['name'][1:]}}}$")
        labelled.add(lo["name"])
        ax.plot(ends[:, 0], ends[:, 1], "o", color=col, ms=5)
        for st in lo.get("stops", []):
            if st["kind"] == "origin":
                ax.plot(0.0, 0.0, "s", mfc="none", color=col, ms=6, mew=1.4)
            elif st["kind"] == "measure_zero":      # only on rod_eig30 (the linear measure)
                ax.plot(st["R"], st["B"], "x", color=col, ms=7, mew=1.6)
            else:
                ax.plot(st["R"], st["B"], "s", mfc="none", color=col, ms=6, mew=1.4)
    for p in result["hh_points"]:
        ax.plot(p["R"], p["B"], ".", color="k", ms=3)
    ax.axvline(result["params"]["R_start"], color="0.6", lw=0.7, ls="--")
    ax.set_xlim(r_lo, r_hi)
    ax.set_ylim(0.0 if r_lo == 0.0 else 0.9 * min(Bs.min(), hh_loci.pitchfork_B(r_lo)), b_top)
    ax.set_xlabel("$R$")
    ax.set_ylabel("$B$")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(f"Hamiltonian-Hopf loci of b1, $\\omega$ = $\\gamma$ = 0\n"
                 f"(started at R = {result['params']['R_start']:g}, dashed; unstable: shaded)\n"
                 f"dots: ends on the pitchfork; square: end at the origin",
                 fontsize=9)
    ax.grid(alpha=0.3)
    _scene.save_figure(fig, path)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
