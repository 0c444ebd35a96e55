"""Fig. 15: loci of Hopf points on b1 in (omega, B) for gamma = 0, 0.01, 0.025, 0.05.

Each locus is continued on the extended system rod_eig42 (lam_r = 0; omega, B,
lam_i free) from the Hopf point of the direct spectrum on the exact b1 helix at
B = 35 (:func:`coathanger.rod.loci.hopf_locus`), in both directions until the
Hopf frequency lam_i reaches 0 (or B = 120).  At one end b1's amplitude vanishes and the
Hopf point meets the primary pitchfork, B = B_1(omega) (formula (B), dashed):
the dots.  The other end (gamma > 0) is a point of b1 where the pair meets at
lam = 0 away from the pitchfork (an open circle).  With gamma = 0 the locus is
omega = 0 exactly (there every pair of b1 crosses the axis, Re lam odd in
omega); rod_eig42's Newton does not converge there, so it is drawn from the
direct spectrum's check at seven loads (:func:`coathanger.rod.loci.undamped_locus`).  b1 is stable below a locus (between it and B_1) and unstable above.

Two panels, two last conditions: the default (per:bc12) as printed (kappa1^t,
LINBC = -1, ``loci``) and the centring row in M1^t (LINBC = 3,
``loci_centre_M1``), which puts the Hopf point at B = 35, gamma = 0.05 at
omega = 1.789, the paper's "about 1.75", and is the one whose loci reach
negative omega as the paper says.  Drawing both doubles the cost (a locus is
a few hundred Newton steps on a 42-dimensional BVP, about a minute of CPU
each; the scene is some ten of them), but the figure reads like the paper's
only with the variant, and the default is what the rest of coathanger
computes (the charts draw ``loci``).  ``--set LINBC=3`` computes only the
variant.  Loci start from every Hopf point of b1 found at B = 35 and 31.5 over
omega in [-3, 4] (loci.hopf_loci).  The paper's comparison point (omega ~ 1.75
at B = 35, gamma = 0.05) is the star.
"""

import numpy as np

from . import _scene

from coathanger.rod import exact, loci
from coathanger.rod import linearisation as lin

NAME = "fig15"
DESCRIPTION = "Hopf loci on b1 in (omega, B) for gamma = 0, 0.01, 0.025, 0.05 (rod_eig42, lam_r = 0)"

GAMMAS = (0.0, 0.01, 0.025, 0.05)   #: the paper's dampings, left to right
B_START = 35.0                      #: each locus starts at the Hopf point of b1 at this load
UNDAMPED_B = (32.0, 35.0, 45.0, 60.0, 80.0, 100.0, 120.0)   #: gamma = 0: checked at these B
NAMES = {lin.LINBC_AS_ENDBC: "(per:bc12) as printed, kappa1^t (default)",
         lin.LINBC_CENTRE_M1: "(per:bc12) in M1^t = (1 + gamma lam) m1 (LINBC = 3)"}
#: the same names as plot titles (matplotlib's mathtext)
TITLES = {lin.LINBC_AS_ENDBC: r"(per:bc12) as printed, $\kappa_1^t$ (default)",
          lin.LINBC_CENTRE_M1: r"(per:bc12) in $M_1^t = (1 + \gamma\lambda)\, m_1$ (LINBC = 3)"}
PAPER = {"omega": 1.75, "B": 35.0, "gamma": 0.05, "where": "Section 6.2: 'around omega = 1.75'"}


def compute(settings):
    """The numbers of Fig. 15: the Hopf loci of b1 in (omega, B) for each damping.

    Parameters
    ----------
    settings : dict
        The --set values; only LINBC may differ from the defaults.

    Returns
    -------
    dict
        JSON-ready: 'LINBC', 'LINBC_name', 'loci' (:func:`locus_entry` per
        locus, :func:`undamped` for gamma = 0), with the default condition also
        'LINBC_centre_M1' and 'loci_centre_M1'; 'paper', 'problem', 'NTST', 'NCOL',
        'scan' (the loads and whirl rates the Hopf points are searched at).

    Raises
    ------
    ValueError
        If a rod parameter other than LINBC is set.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    params, _ = _scene.split(settings)
    fixed = {k: params[k] for k in ("T", "chi", "P", "R", "Gamma")}
    if fixed != {k: _scene.DEFAULT_PARAMS[k] for k in fixed} or params["omega"] or params["B"]:
        raise ValueError("fig15: the loci are computed for the default rod (R = 1, T = chi = 0, "
                         "P = 0.001, Gamma = 1/1.3); only LINBC may be --set")
    linbc = float(settings.get("LINBC", lin.LINBC_AS_ENDBC))
    out = {"LINBC": linbc, "LINBC_name": NAMES.get(linbc, f"LINBC = {linbc:g}"),
           "loci": loci_of(linbc)}
    if linbc != lin.LINBC_CENTRE_M1:
        out["LINBC_centre_M1"] = float(lin.LINBC_CENTRE_M1)
        out["loci_centre_M1"] = loci_of(float(lin.LINBC_CENTRE_M1))
    return {**out, "paper": PAPER, "problem": loci.PROBLEM, "NTST": loci.NTST, "NCOL": loci.NCOL,
            "scan": {"B": list(loci.SCAN_B), "omega": list(loci.SCAN_OMEGA)}}


def loci_of(linbc):
    """The loci of every damping for one last condition.

    Parameters
    ----------
    linbc : float
        The last condition (LINBC).

    Returns
    -------
    list of dict
        :func:`undamped` first, then :func:`locus_entry` of every locus of each
        gamma > 0 in :data:`GAMMAS`.
    """
    out = [undamped(linbc)]
    for g in GAMMAS[1:]:
        out.extend(locus_entry(L, linbc) for L in loci.hopf_loci(g, linbc))
    return out


def locus_entry(L, linbc):
    """fig15.json's entry of a Hopf locus.

    Parameters
    ----------
    L : HopfLocus
        A locus of :func:`coathanger.rod.loci.hopf_loci`.
    linbc : float
        Its last condition.

    Returns
    -------
    dict
        'gamma', 'LINBC', the points ('omega', 'B', 'lam_i', 'theta'), its ends
        by kind ('ends' on the pitchfork, 'zero_ends', 'unlocated_ends',
        'end_B1_rel_error', 'end_kinds', 'closed'), 'start', 'points',
        'seconds', 'method'.
    """
    return {"gamma": L.gamma, "LINBC": linbc, "omega": L.omega.tolist(), "B": L.B.tolist(),
            "lam_i": L.lam_i.tolist(), "theta": L.theta.tolist(),
            "ends": [[e.omega, e.B] for e in L.ends if e.kind == "pitchfork"],
            "zero_ends": [[e.omega, e.B] for e in L.ends if e.kind == "zero"],
            "unlocated_ends": [[e.omega, e.B, e.theta] for e in L.ends if e.kind == "mirror"],
            "end_B1_rel_error": [e.rel_B_error for e in L.ends if e.kind == "pitchfork"],
            "end_kinds": [e.kind for e in L.ends], "closed": not L.ends,
            "start": {"omega": L.start[0], "B": L.start[1], "lam_i": L.start[2].imag},
            "points": L.points, "seconds": L.seconds, "method": "rod_eig42 continuation"}


def undamped(linbc):
    """The locus at gamma = 0: omega = 0 from the pitchfork B_1(0) = pi^3 up.

    It is checked on the direct spectrum at :data:`UNDAMPED_B`
    (:func:`coathanger.rod.loci.undamped_locus`): the lowest pair on the axis at
    omega = 0, Re lam crossing 0 there with non-zero slope.

    Parameters
    ----------
    linbc : float
        The last condition.

    Returns
    -------
    dict
        The entry, as :func:`locus_entry`'s keys where they apply, plus
        're_at_omega0' and 'dre_domega' at each load.

    Raises
    ------
    RuntimeError
        If omega = 0 is not a Hopf locus there (Re lam not 0 to 1e-8, or a slope
        that is not positive).
    """
    u = loci.undamped_locus(UNDAMPED_B, linbc=linbc)
    if np.max(np.abs(u["re0"])) > 1e-8 or np.min(u["slope"]) <= 0:
        raise RuntimeError(f"fig15: gamma = 0, omega = 0 is not a Hopf locus here: Re lam = "
                           f"{u['re0']}, dRe lam/domega = {u['slope']}")
    B1 = exact.branch_point(1, omega=0.0)
    return {"gamma": 0.0, "LINBC": linbc, "omega": [0.0] * (len(UNDAMPED_B) + 1), "B": [B1] + list(UNDAMPED_B),
            "lam_i": [0.0] + u["lam_i"].tolist(), "ends": [[0.0, B1]], "zero_ends": [],
            "end_B1_rel_error": [0.0], "re_at_omega0": u["re0"].tolist(),
            "dre_domega": u["slope"].tolist(),
            "method": "direct spectrum on omega = 0 (b1 starts at B_1(0) = pi^3)"}


def draw(result, path):
    """Draw Fig. 15: the loci in (omega, B) over B_1(omega), one panel per last condition.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    plt = _scene.pyplot()
    sets = [(result["loci"], "-", TITLES.get(result["LINBC"], result["LINBC_name"]))]
    if "loci_centre_M1" in result:
        sets.append((result["loci_centre_M1"], "--", TITLES[lin.LINBC_CENTRE_M1]))
    fig, axes = plt.subplots(1, len(sets), figsize=(6.0 * len(sets), 4.8), squeeze=False)
    allL = [L for ls, _, _ in sets for L in ls]
    allw = np.concatenate([np.asarray(L["omega"]) for L in allL])
    lo, hi = min(-1.0, allw.min() - 0.3), allw.max() + 0.3
    w = np.linspace(lo, hi, 400)
    B1 = [exact.branch_point(1, omega=x) for x in w]
    top = 80.0
    for ax, (ls, style, name) in zip(axes[0], sets):
        ax.plot(w, B1, "--", color="0.4", lw=1.0, label="$B_1(\\omega)$ (formula (B))")
        seen = set()
        for L in ls:
            k = GAMMAS.index(L["gamma"])
            col = f"C{k}"
            lab = None if L["gamma"] in seen else f"$\\gamma$ = {L['gamma']:g}"
            seen.add(L["gamma"])
            ax.plot(L["omega"], L["B"], "-", color=col, lw=1.6, label=lab)
            for e in L["ends"]:
                ax.plot([e[0]], [e[1]], "o", color=col, mec="k", ms=6, zorder=5)
            for e in L["zero_ends"]:
                ax.plot([e[0]], [e[1]], "o", mfc="white", mec=col, ms=6, zorder=5)
            for e in L.get("unlocated_ends", []):
                ax.plot([e[0]], [e[1]], "x", color=col, ms=7, mew=2, zorder=5)
        p = result["paper"]
        ax.plot([p["omega"]], [p["B"]], "*", color="k", ms=9, zorder=6,
                label=f"paper: Hopf at $\\omega$ ≈ {p['omega']:g}, B = {p['B']:g}, "
                      f"$\\gamma$ = {p['gamma']:g}")
        ax.set_xlabel("$\\omega$")
        ax.set_ylabel("B")
        ax.set_xlim(lo, hi)
        ax.set_ylim(min(B1) - 1.0, top)
        ax.set_title(f"Hopf loci on b1: {name}\ndots: Hopf meets the pitchfork; "
                     "open: pair meets at 0 on b1; x: at the pitchfork, not located", fontsize=8.5)
        ax.legend(fontsize=7.5, loc="lower right")
        ax.grid(alpha=0.3)
    _scene.save_figure(fig, path)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
