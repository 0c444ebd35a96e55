"""Fig. 6: 3D views of two helices on branch b6 (three full turns).

The straight rod up to its sixth branch point BP6, the helical branch b6
continued from it to 3.05 BP6 with UZR labels at B = 1.2 BP6 and 3 BP6, and
the two labelled solutions drawn in 3D over the exact helices of Appendix B
(exact.helix_at_B on the same pitchfork half), with the largest distance
|x - x_exact| over all nodes.
"""

import math

import numpy as np

from . import _scene

from coathanger.rod import checks, driver, exact

NAME = "fig06"
DESCRIPTION = "3D views of two helices on branch b6 (three full turns), with the exact helices"

N = 6
FACTORS = (1.2, 3.0)      # the two shapes, at B = factor * BP6
B_STOP_FACTOR = 3.05


def compute(settings):
    """The numbers of Fig. 6: two helices on b6 at 1.2 and 3 BP6.

    Parameters
    ----------
    settings : dict
        The --set values (``_scene.parse_settings``): rod parameters and engine
        constants; what is not given takes coathanger.rod.driver's defaults.

    Returns
    -------
    dict
        JSON-ready: 'params', 'branch_points' (computed, exact, relative
        errors, n), 'branches' (b6's B and r), 'branch_point_b6', 'end' (how b6
        ended), 'shapes' (per helix: B, kappa, r, the number of turns, the profile
        s, x, y, z and its largest deviation from the exact helix, None for
        R != 1), 'max_deviation', 'warnings'.

    Raises
    ------
    ValueError
        If the parameters are invalid or twisted, or BP6 is not positive.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    params, consts = _scene.split(settings)
    checks.validate(params, NAME)
    checks.refuse_twist(params, NAME)
    report = checks.Report(NAME)
    keep = checks.exact_params(params)
    straight, matched = checks.checked_straight_branch(params, consts, N, report)
    bps = [float(bp.par[0]) for bp in straight.branch_points]
    at = [k for k, m in enumerate(matched) if m["n"] == N]
    if not at:
        raise RuntimeError(f"{NAME}: no branch point of b{N} among the computed ones "
                           f"(n = {[m['n'] for m in matched]}); warnings: {report.warnings}")
    bp = straight.branch_points[at[0]]
    B_n = float(bp.par[0])
    if not B_n > 0:
        raise ValueError(f"{NAME}: BP{N} = {B_n:.6g} is not positive; the shapes are at 1.2 and 3 BP{N}")
    targets = [f * B_n for f in FACTORS]
    d = driver.helical_branch(bp, N, B_stop=B_STOP_FACTOR * B_n,
                              constants={**consts, "UZR": {"B": targets}})
    b = d[0]
    end = checks.check_branch_end(b, f"b{N}", report, B_stop=B_STOP_FACTOR * B_n)
    uz = [s for s in b.solutions if s.ty_name == "UZ"]
    if len(uz) != len(targets):
        raise RuntimeError(f"b{N}: expected UZ points at B = {targets}, got "
                           f"{[float(s.par[0]) for s in uz]} (branch to B = {b.par[-1, 0]:.6g})")
    shapes = [_shape(s, params["R"], keep) for s in uz]
    devs = [sh["max_deviation"] for sh in shapes if sh["max_deviation"] is not None]
    return {"params": {**params, **{k: consts[k] for k in ("NTST", "NCOL", "EPSL", "EPSU", "EPSS")}},
            "branch_points": bps,
            "branches": [{"n": N, "B": b.par[:, 0].tolist(), "r": driver.radius(b).tolist()}],
            "branch_point_n": [m["n"] for m in matched],
            "branch_points_exact": [m["B_exact"] for m in matched],
            "branch_point_rel_error": [m["rel_error"] for m in matched],
            "branch_point_b6": B_n, "end": end, "shapes": shapes, "max_deviation": max(devs) if devs else None,
            "warnings": report.warnings}


def _shape(sol, R, keep):
    u, t = sol.u, np.asarray(sol.t)
    B = float(sol.par[0])
    az = np.unwrap(np.arctan2(u[:, 1], u[:, 0]))
    out = {"n": N, "B": B, "kappa": float(np.hypot(u[0, 6], u[0, 7] / R)),
           "r": driver.solution_radius(sol), "label": int(sol.label),
           "turns": float((az[-1] - az[0]) / (2 * math.pi)),
           "s": t.tolist(), "x": u[:, 0].tolist(), "y": u[:, 1].tolist(), "z": u[:, 2].tolist(),
           "max_deviation": None, "max_deviation_state": None}
    try:
        # The same pitchfork half: y(0) = +r for phi(0) = 0, -r for phi(0) = pi.
        h = exact.helix_at_B(N, B, sign=1 if u[0, 1] >= 0 else -1, **keep)
    except ValueError:   # R != 1: no exact helix
        return out
    e = h.state(t).T
    out["max_deviation"] = float(np.max(np.linalg.norm(u[:, :3] - e[:, :3], axis=1)))
    out["max_deviation_state"] = float(np.max(np.abs(u - e)))
    out["kappa_exact"], out["r_exact"] = float(h.kappa), float(h.r)
    return out


def draw(result, path):
    """Draw Fig. 6: the two helices in 3D over the exact ones.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    plt = _scene.pyplot()
    p = result["params"]
    keep = {k: p[k] for k in ("T", "omega", "chi", "P", "R", "Gamma")}
    shapes = result["shapes"]
    fig = plt.figure(figsize=(9, 6.2), layout="constrained")
    lim = 1.1 * max(max(np.abs(sh["x"]).max(), np.abs(sh["y"]).max()) for sh in shapes)
    for i, sh in enumerate(shapes):
        ax = fig.add_subplot(1, len(shapes), i + 1, projection="3d")
        if sh.get("max_deviation") is not None:
            h = exact.helix_at_B(N, sh["B"], sign=1 if sh["y"][0] >= 0 else -1, **keep)
            e = h.state(np.linspace(0.0, 1.0, 600))
            ax.plot(e[0], e[1], e[2], "-", color="0.6", lw=5, alpha=0.35, label="exact (App. B)")
        ax.plot(sh["x"], sh["y"], sh["z"], "-", color=f"C{i}", lw=1.5, label="computed")
        ax.plot([0, 0], [0, 0], [0, 1], ":", color="0.4", lw=0.8)          # the e3 axis
        ax.scatter([sh["x"][0], sh["x"][-1]], [sh["y"][0], sh["y"][-1]], [sh["z"][0], sh["z"][-1]],
                   color="k", s=10, depthshade=False)
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_zlim(0.0, 1.0)
        ax.set_box_aspect((1, 1, 1.7))
        ax.view_init(elev=18, azim=-60)
        ax.set_xlabel("x / L", fontsize=8, labelpad=2)
        ax.set_ylabel("y / L", fontsize=8, labelpad=2)
        ax.set_zlabel("z / L", fontsize=8, labelpad=0)
        ax.tick_params(labelsize=7, pad=0)
        dev = sh.get("max_deviation")
        dev = f"\nmax |x - x$_{{exact}}$| = {dev:.1e}" if dev is not None else ""
        ax.set_title(f"B = {sh['B']:.1f} ({sh['B'] / result['branch_point_b6']:.3g} BP6), "
                     f"r/L = {abs(sh['r']):.4f}\nturns: {sh['turns']:.6f}{dev}", fontsize=9)
        if i == 0:
            fig.legend(loc="outside lower center", ncol=2, fontsize=8.5, frameon=False)
    fig.suptitle(f"two helices on branch b6 (BP6 = {result['branch_point_b6']:.2f}); "
                 "x, y scale enlarged relative to z", fontsize=10)
    _scene.save_figure(fig, path, tight=False)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
