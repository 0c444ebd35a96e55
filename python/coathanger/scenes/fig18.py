"""Fig. 18: R = 0.55, b1 against B: the eigenvalue pairs that collide (Hamiltonian-Hopf).

b1 of the anisotropic rod (omega = gamma = 0, R = 0.55; --set R=...) from BP1
(computed, pi^3 sqrt(R)) along B to B_END with user points on a grid (fine near
BP1, where the collisions are close together); the spectrum at each point with
the paper's last condition ((per:bc12); with omega = 0 it keeps the Hamiltonian
symmetry), one eigenvalue of each pair (Re > 0, or Im >= 0 on the axis), the
K_PAIRS lowest connected point to point.  HH points (two imaginary pairs meet and
leave the axis, or return to it) located by bisection in B on the number of
off-axis pairs.  A path collides if it leaves the axis anywhere; fig19 draws the
others (same computation: fig18.compute).
"""

import math

import numpy as np

from . import _scene, _stability

from coathanger.rod import driver, stability

NAME = "fig18"
DESCRIPTION = "R = 0.55, b1 against B: the eigenvalue pairs that collide (Hamiltonian-Hopf)"

R_PAPER = 0.55          #: Section 6.3, Figs 18-19
B_END = 60.0            #: past the paper's last HH (54.79)
K_PAIRS = 8             #: the paper's seventh pair and one more
#: the paper's HH values (Section 6.3), for comparison only
HH_PAPER = (23.26, 23.39, 23.76, 54.79)


def b_grid(B_1, B_end):
    """The user points along b1: every 0.04 up to BP1 + 1.5 (three collisions there), then every 1.

    Parameters
    ----------
    B_1 : float
        BP1's B.
    B_end : float
        The last load.

    Returns
    -------
    list of float
        The loads, increasing.
    """
    fine = np.arange(B_1 + 0.01, B_1 + 1.5, 0.04)
    coarse = np.arange(math.ceil(B_1 + 1.5), B_end + 1e-9, 1.0)
    return [float(b) for b in np.concatenate([fine, coarse])]


def compute(settings):
    """The numbers of Figs. 18 and 19: the K_PAIRS lowest pairs along b1 of the anisotropic rod, and its HH points.

    Parameters
    ----------
    settings : dict
        The --set values: rod parameters (R default :data:`R_PAPER`; B: the
        last load, default :data:`B_END`) and engine constants.

    Returns
    -------
    dict
        JSON-ready: 'params', the B values and paths (each with 'collides'),
        'branch_point' and the exact one, 'colliding_paths', 'other_paths',
        'hh_paper', 'max_backward_error', 'special_points'.

    Raises
    ------
    ValueError
        If omega or damping is set.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    params, consts = _scene.split(settings, {"R": R_PAPER})
    if params["omega"] != 0.0 or params["damping"] != 0.0:
        raise ValueError(f"{NAME} is the paper's stationary undamped rod: do not --set omega or damping")
    B_end = float(params["B"]) if params["B"] else B_END
    bp, B_1 = stability.helical_start(1, params, consts)
    grid = b_grid(B_1, B_end)
    d = driver.helical_branch(bp, 1, B_stop=B_end + 0.5, constants={**consts, "UZR": {"B": grid}})
    sols = {float(s.par[0]): s for s in d[0].solutions if s.ty_name == "UZ"}
    Bs = np.array(sorted(sols))
    sols = [stability.with_par(sols[b], LINBC=params["LINBC"]) for b in Bs]
    rows, backward = _stability.spectra(sols, k=K_PAIRS)
    # a quartet +-a +-ib has two representatives a +- ib: folded to a + i|b| so that the
    # point-to-point assignment does not pair a conjugate with another path
    rows = [r.real + 1j * np.abs(r.imag) for r in rows]
    out = _stability.paths_json(Bs, rows, "B")
    continuer = _stability.nearest_solution_continuer(Bs, sols, "B")
    special = stability.locate_special_points(
        Bs, rows, lambda b: stability.with_par(continuer(b), LINBC=params["LINBC"]), K_PAIRS,
        name="B", fixed=_stability.fixed_params({**params, "B": None}))
    _stability.name_special_paths(special, Bs, out["paths"], "B")
    for p in out["paths"]:
        re_ = np.asarray(p["re"])
        lam = np.hypot(re_, p["im"])
        p["collides"] = bool(np.any(np.abs(re_) > stability.AXIS_TOL * (1 + lam)))
    return {"params": {**params, "B_end": B_end, "problem": "rod", "ENDBC": 1.0,
                       **{k: consts[k] for k in ("NTST", "NCOL")}},
            **out, "branch_point": B_1, "branch_points_exact": [math.pi ** 3 * math.sqrt(params["R"])],
            "colliding_paths": [p["name"] for p in out["paths"] if p["collides"]],
            "other_paths": [p["name"] for p in out["paths"] if not p["collides"]],
            "hh_paper": list(HH_PAPER), "max_backward_error": backward, "special_points": special}


def marked(result, group):
    """The special points drawn in a group of panels: those of its pairs.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    group : list of tuple
        (index, path) of the paths drawn there.

    Returns
    -------
    list of dict
        The special points that name one of those paths.
    """
    names = {p["name"] for _, p in group}
    return [sp for sp in result["special_points"] if names & set(sp["paths"])]


def draw_selected(result, path, collides, title):
    """Draw the colliding paths (|Im| and Re) or the others (Im).

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file.
    collides : bool
        Which paths.
    title : str
        The figure's title.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    B = np.asarray(result["B"], float)
    x = B - result["branch_point"]          # log scale: the collisions crowd near BP1
    paths = [(j, p) for j, p in enumerate(result["paths"]) if p["collides"] == collides]
    panels = ("im", "re") if collides else ("im",)
    groups = [paths[i:i + 2] for i in range(0, len(paths), 2)] if collides else [paths]
    fig, axes = plt.subplots(len(groups), len(panels), figsize=(5.4 * len(panels), 3.8 * len(groups)),
                             squeeze=False)
    for row, group in zip(axes, groups):
        for ax, part in zip(row, panels):
            for j, p in group:
                y = np.abs(p["im"]) if part == "im" else np.asarray(p["re"])
                ax.plot(x, y, ".-", color=f"C{j}", lw=1.2, ms=2.5, label=p["name"])
            for n, sp in enumerate(marked(result, group) if collides else ()):
                v = sp["lambda"][1] if part == "im" else sp["lambda"][0]
                xs = sp["B"] - result["branch_point"]
                ax.plot([xs], [v], "o", mfc="none", mec="k", ms=7)
                ax.annotate(f"{sp['type']} {sp['B']:.5g}", (xs, v), textcoords="offset points",
                            xytext=(4, 6 if n % 2 == 0 else -13), fontsize=7.5)   # neighbours apart
            ax.set_xscale("log")
            ax.set_xlabel(f"B - BP1 (log scale; BP1 = {result['branch_point']:.6g})")
            ax.set_ylabel("|Im $\\lambda$|" if part == "im" else "Re $\\lambda$ (Re $\\geq$ 0 member)")
            ax.legend(fontsize=7.5, loc="best")
            ax.grid(alpha=0.3, which="both")
    fig.suptitle(title, fontsize=9.5)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def draw(result, path):
    """Draw Fig. 18: the pairs that collide, with the HH points.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    p = result["params"]
    hh = ", ".join(f"{sp['B']:.5g}" for sp in result["special_points"] if sp["type"] == "HH")
    draw_selected(result, path, True, (
        f"b1, R = {p['R']:g}, $\\omega$ = $\\gamma$ = 0: the pairs that collide (BP1 = {result['branch_point']:.6g})\n"
        f"HH at B = {hh or 'none'} (paper: 23.26, 23.39, 23.76, 54.79)"))


if __name__ == "__main__":
    _scene.main(__import__(__name__))
