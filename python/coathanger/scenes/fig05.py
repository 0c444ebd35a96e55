"""Fig. 5: e1-e3 and e2-e3 projections of the helical modes b1..b4 at constant curvature.

The caption's "kappa = 8" is impossible on b1 (kappa = n pi sin(theta) < pi
there); it is read as kappa^2 = 8, i.e. kappa = 2 sqrt(2), which reproduces
the caption's B values to within 0.5 % (docs/rod-exact.md, item 2).

For n = 1..4: the straight rod's BP_n, the helical branch b_n continued a
little past the exact load at kappa = 2 sqrt(2) (Appendix B, used only as the
stopping value), then the point where the computed curvature
kappa(0) = sqrt(M1^2 + (M2/R)^2) equals 2 sqrt(2), found by UZR restarts in
B: a first guess interpolated along the computed points, then secant steps
until |kappa - 2 sqrt(2)| < 1e-10. The labelled solution there is drawn.
"""

import math

import numpy as np

from . import _scene

import coathanger
from coathanger.rod import checks, driver, exact

NAME = "fig05"
DESCRIPTION = "x-z and y-z projections of the helical modes b1..b4 at curvature kappa^2 = 8"

KAPPA = 2.0 * math.sqrt(2.0)          # the caption's kappa = 8 read as kappa^2 = 8
CAPTION_B = [61.68, 270.69, 868.72, 2024.70]
KAPPA_TOL = 1e-10                     # secant target; 1e-8 is required
MAX_SECANT = 12


def compute(settings):
    """The numbers of Fig. 5: b1..b4 at total curvature kappa(0) = 2 sqrt(2).

    Parameters
    ----------
    settings : dict
        The --set values (``_scene.parse_settings``): rod parameters and engine
        constants; what is not given takes coathanger.rod.driver's defaults.

    Returns
    -------
    dict
        JSON-ready: 'params', 'kappa_target', 'branch_points' (computed,
        exact, relative errors, n), 'branches' (B and r per point of each b_n, and
        how it ended), 'shapes' (per branch: B, kappa, the exact B and the relative
        error, r, the secant trials, the profile s, x, y, z and its largest
        deviation from the exact helix), 'caption_B', 'warnings'.

    Raises
    ------
    ValueError
        If the parameters are invalid or twisted (checks.validate,
        checks.refuse_twist).
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    params, consts = _scene.split(settings)
    checks.validate(params, NAME)
    checks.refuse_twist(params, NAME)
    report = checks.Report(NAME)
    nbp = 4
    keep = checks.exact_params(params)
    straight, matched = checks.checked_straight_branch(params, consts, nbp, report)
    bps, branches, shapes = [], [], []
    for bp, m in zip(straight.branch_points, matched):
        n = m["n"]
        B_n = float(bp.par[0])
        bps.append(B_n)
        B_exact = _exact_B(n, keep)
        # Only the stopping value comes from Appendix B (no formula: go far).
        # 2 % beyond the exact load, on the side the branch goes (B falls on it for some T, omega)
        b_stop = (B_exact + 0.02 * abs(B_exact) * math.copysign(1.0, B_exact - B_n)
                  if B_exact is not None else 3.0 * B_n)
        d = driver.helical_branch(bp, n, B_stop=b_stop, constants=dict(consts))
        b = d[0]
        entry = {"n": n, "B": b.par[:, 0].tolist(), "r": driver.radius(b).tolist()}
        entry.update(checks.check_branch_end(b, f"b{n}", report, B_stop=b_stop))
        branches.append(entry)
        sol, trials = _at_curvature(b, KAPPA, params["R"])
        shapes.append(_shape(n, sol, params["R"], keep, B_exact, trials))
    return {"params": {**params, **{k: consts[k] for k in ("NTST", "NCOL", "EPSL", "EPSU", "EPSS")}},
            "kappa_target": KAPPA, "branch_points": bps,
            "branch_point_n": [m["n"] for m in matched],
            "branch_points_exact": [m["B_exact"] for m in matched],
            "branch_point_rel_error": [m["rel_error"] for m in matched],
            "branches": branches, "shapes": shapes, "caption_B": CAPTION_B,
            "warnings": report.warnings}


def _exact_B(n, keep):
    try:
        return float(exact.helix_at_curvature(n, KAPPA, **keep).B)
    except ValueError:   # R != 1: no exact helices
        return None


def kappa_of(u0, R):
    """The total curvature sqrt(k1^2 + k2^2) at s = 0 from the moments (k1 = M1, k2 = M2/R).

    Parameters
    ----------
    u0 : array_like, shape (..., 18)
        Rod states at s = 0 (M1, M2 are components 6 and 7).
    R : float
        The rod's bending stiffness ratio.

    Returns
    -------
    ndarray, shape (...)
        The curvature.
    """
    u0 = np.asarray(u0)
    return np.hypot(u0[..., 6], u0[..., 7] / R)


def _at_curvature(branch, kappa, R):
    """The labelled solution of ``branch`` where kappa(0) = kappa, and the (B, kappa) trials."""
    k = kappa_of(branch.u0, R)
    B = branch.par[:, 0]
    if not (k.min() < kappa < k.max()):
        raise RuntimeError(f"branch {branch.number}: kappa runs over [{k.min():.4g}, {k.max():.4g}], "
                           f"which does not contain {kappa:.6g}; continue it further")
    # B(kappa) through the (up to) four computed points nearest kappa: guess and slope.
    near = np.argsort(np.abs(k - kappa))[:4]
    poly = np.polyfit(k[near] - kappa, B[near], len(near) - 1)
    B1, slope = float(poly[-1]), float(poly[-2])
    start = branch.solutions[-1]           # the end point, beyond the target
    s1 = _uz(start, B1)
    k1 = float(kappa_of(s1.u[0], R))
    trials = [(B1, k1)]
    if abs(k1 - kappa) < KAPPA_TOL:
        return s1, trials
    B2 = B1 + slope * (kappa - k1)
    for _ in range(MAX_SECANT):
        s2 = _uz(start, B2)
        k2 = float(kappa_of(s2.u[0], R))
        trials.append((B2, k2))
        if abs(k2 - kappa) < KAPPA_TOL or k2 == k1:
            break
        B1, k1, B2 = B2, k2, B2 + (kappa - k2) * (B2 - B1) / (k2 - k1)
    if abs(k2 - kappa) >= 1e-8:
        raise RuntimeError(f"branch {branch.number}: kappa = {kappa:.10g} not reached "
                           f"(trials {trials})")
    return s2, trials


def _uz(start, B_target):
    """Continue from ``start`` to B = B_target and return the labelled UZ solution there."""
    B0 = float(start.par[0])
    tangent = 1.0 if start.pardot is None or start.pardot[0] >= 0 else -1.0
    ds = 0.02 * math.copysign(1.0, B_target - B0) * tangent
    lo, hi = sorted((B0, B_target))
    d = coathanger.run(start, ICP=["B"], UZSTOP={"B": [B_target]}, DS=ds, NMX=100,
                       RL0=lo - abs(hi - lo) - 1.0, RL1=hi + abs(hi - lo) + 1.0)
    uz = [s for s in d[0].solutions if s.ty_name == "UZ"]
    if not uz:
        raise RuntimeError(f"no UZ point at B = {B_target} from B = {B0} "
                           f"(branch went {d[0].par[0, 0]:.6g} .. {d[0].par[-1, 0]:.6g})")
    return uz[0]


def _shape(n, sol, R, keep, B_exact, trials):
    u = sol.u
    B = float(sol.par[0])
    out = {"n": n, "B": B, "kappa": float(kappa_of(u[0], R)), "B_exact": B_exact,
           "B_relative_error": None if B_exact is None else (B - B_exact) / B_exact,
           "r": driver.solution_radius(sol), "label": int(sol.label),
           "trials": [{"B": b, "kappa": kk} for b, kk in trials],
           "s": np.asarray(sol.t).tolist(), "x": u[:, 0].tolist(), "y": u[:, 1].tolist(),
           "z": u[:, 2].tolist()}
    if B_exact is not None:
        # The same pitchfork half: y(0) = +r for phi(0) = 0, -r for phi(0) = pi.
        sign = 1 if u[0, 1] >= 0 else -1
        h = exact.helix_at_curvature(n, KAPPA, sign=sign, **keep)
        e = h.state(np.asarray(sol.t)).T
        out["max_deviation"] = float(np.max(np.linalg.norm(u[:, :3] - e[:, :3], axis=1)))
        out["max_deviation_state"] = float(np.max(np.abs(u - e)))
    return out


def draw(result, path):
    """Draw Fig. 5: the four shapes in the e1-e3 and e2-e3 projections.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    plt = _scene.pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(8.5, 6.8), sharey=True, layout="constrained")
    caption = result.get("caption_B", [])
    for i, sh in enumerate(result["shapes"]):
        cap = f", paper {caption[i]:.2f}" if i < len(caption) else ""
        label = f"b{sh['n']}: B = {sh['B']:.2f}{cap}"
        for ax, key in zip(axes, ("x", "y")):
            ax.plot(sh[key], sh["z"], "-", color=f"C{i}", lw=1.6, label=label)
            ax.plot([sh[key][0], sh[key][-1]], [sh["z"][0], sh["z"][-1]], "o", color=f"C{i}", ms=3.5)
    for ax, key in zip(axes, ("x", "y")):
        ax.set_aspect("equal")
        ax.axvline(0.0, color="0.8", lw=0.6, zorder=0)
        ax.set_xlabel(f"{key} / L  (e$_{1 if key == 'x' else 2}$)")
        ax.set_xlim(-0.34, 0.34)
        ax.grid(alpha=0.25)
    axes[0].set_ylabel("z / L  (e$_3$)")
    axes[0].set_ylim(-0.02, 1.04)
    axes[0].set_title("e$_1$-e$_3$ projection", fontsize=10)
    axes[1].set_title("e$_2$-e$_3$ projection", fontsize=10)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=8.5, frameon=False)
    devs = [sh["max_deviation"] for sh in result["shapes"] if sh.get("max_deviation") is not None]
    dev = f"; max |x - x$_{{exact}}$| = {max(devs):.1e}" if devs else ""
    fig.suptitle("helical modes b1-b4 at constant curvature $\\kappa^2$ = 8 "
                 f"(caption's $\\kappa$ = 8){dev}", fontsize=10)
    _scene.save_figure(fig, path, tight=False)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
