"""Fig. 4: bifurcation diagram of the isotropic rod, r/L against B (omega = 0).

The straight rod from B = 0 past the sixth branch point, the six branch
points located, and branches b1..b6 continued until r/L is within 1 % of
1/(n pi), drawn over the exact helices of Appendix B.
"""

import math

import numpy as np

from . import _scene

from coathanger.rod import driver, exact

NAME = "fig04"
DESCRIPTION = "isotropic rod: straight branch, six branch points, helical branches b1..b6 (r/L vs B)"


def compute(settings):
    params, consts = _scene.split(settings)
    nbp = 6
    straight = driver.straight_branch(params, dict(consts), nbp=nbp)
    keep = {k: params[k] for k in ("T", "omega", "chi", "P", "R", "Gamma")}
    branches, bps, exact_bps = [], [], []
    for n, bp in enumerate(straight.branch_points, start=1):
        bps.append(float(bp.par[0]))
        exact_bps.append(_exact_bp(n, keep))
        b_stop = driver.stop_for_radius(n, 0.99, **keep)
        d = driver.helical_branch(bp, n, B_stop=b_stop, constants=dict(consts))
        b = d[0]
        branches.append({"n": n, "B": b.par[:, 0].tolist(), "r": np.abs(driver.radius(b)).tolist(),
                         "points": len(b), "end": b.ty_names[-1] if hasattr(b, "ty_names") else ""})
    return {"params": {**params, **{k: consts[k] for k in ("NTST", "NCOL", "EPSL", "EPSU", "EPSS")}},
            "branch_points": bps, "branch_points_exact": exact_bps, "branches": branches,
            "straight": {"B": straight.diagram[0].par[:, 0].tolist()}}


def _exact_bp(n, keep):
    try:
        return exact.branch_point(n, **keep)
    except ValueError:
        return None


def draw(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    p = result["params"]
    keep = {k: p[k] for k in ("T", "omega", "chi", "P", "R", "Gamma")}
    bmax = max(max(b["B"]) for b in result["branches"])
    ax.plot([0, bmax], [0, 0], "k-", lw=1.2)
    for b in result["branches"]:
        n = b["n"]
        if p["R"] == 1.0 and p["chi"] == 0.0:
            th = np.linspace(1e-4, math.asin(0.995), 300)
            ax.plot(exact.helix_B(n, th, **keep), np.sin(th) / (n * math.pi), "-", color="0.75", lw=3)
        ax.plot(b["B"], b["r"], "-", lw=1.2, label=f"b{n}")
        ax.axhline(1 / (n * math.pi), color="0.85", lw=0.6, ls=":")
    ax.plot(result["branch_points"], [0] * len(result["branch_points"]), "o", color="k", ms=4,
            label="BP")
    ax.set_xscale("symlog", linthresh=100)
    ax.set_xlabel("B")
    ax.set_ylabel("r / L")
    ax.set_title("coat hanger rod, $\\omega$ = %g: grey = exact helices (Appendix B)" % p["omega"])
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
