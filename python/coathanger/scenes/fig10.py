"""Fig. 10: the helix radius r/L on b1 at B = 35 against the whirl rate omega.

b1 is left from the first branch point of the static straight rod (omega = 0,
problem ``rod``: pinned, then centred with k1 y(1) = 1 - d33^2, ENDBC = 1)
and followed to B slightly above 35, with a user point at B = 35 exactly.
That solution is continued in omega (ICP = ['omega'], B fixed) up to
omega = +3 and, separately, down to omega = -3.  The centring condition is
exact for centred helices with whirl too, so 'rod' with ENDBC = 1 stays
valid off the straight rod; the computed radius is checked against
Appendix B (exact.helix_at_B(1, 35, omega=w)), which depends on omega^2
only.  The Hopf points (gamma = 0.05, the paper's omega ~ 1.75) are computed
from the spectrum along the same omega continuation (scenes/_whirl.py, as
fig13/fig14), with the paper's last condition (per:bc12) and with the
physical sliding end (LINBC = 2).
"""


import numpy as np

from . import _scene, _whirl

from coathanger import run
from coathanger.rod import checks, driver, exact

NAME = "fig10"
DESCRIPTION = "isotropic rod, b1 at B = 35: helix radius r/L against omega (continuation in omega)"

B_FIX = 35.0          #: the load of the figure
OMEGA_MAX = 3.0       #: omega is continued over [-OMEGA_MAX, OMEGA_MAX]
HOPF_PAPER = 1.75     #: Section 6.2: Hopf point on b1 at B = 35 for gamma = 0.05


def compute(settings):
    """The numbers of Fig. 10: :func:`compute_radius` and the Hopf points of the spectrum.

    Parameters
    ----------
    settings : dict
        The --set values: rod parameters (B: the load, default :data:`B_FIX`;
        damping: for the Hopf points only) and engine constants.

    Returns
    -------
    dict
        What :func:`compute_radius` returns, plus 'gamma', 'special_points' (the
        Hopf points along the omega continuation, for both last conditions) and
        'stability' (per condition: LINBC, name, stable at omega = 0, the unstable
        omega).

    Raises
    ------
    ValueError
        If omega is set, or the parameters are invalid.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    out = compute_radius(settings)
    params, consts = _scene.split(settings)
    gamma = float(settings.get("damping", _whirl.GAMMA))   # damping: the Hopf points only
    stab = _whirl.sweep({**params, "B": out["params"]["B"], "damping": gamma}, consts,
                        out["params"]["B"], OMEGA_MAX, paths=False)
    return {**out, "gamma": gamma, "special_points": stab["special_points"],
            "stability": [{k: c[k] for k in ("LINBC", "name", "stable_at_omega0", "unstable_omega")}
                          for c in stab["conditions"]]}


def compute_radius(settings):
    """The continuation in omega of b1 at fixed B and its radius against Appendix B (no spectrum).

    Parameters
    ----------
    settings : dict
        The --set values: rod parameters (B: the load, default :data:`B_FIX`)
        and engine constants.

    Returns
    -------
    dict
        JSON-ready: 'params', the branch point (computed, exact, relative error),
        'b1_end', 'warnings', 'branches' (b1's B and r), 'omega', 'r' and 'r_exact'
        along the continuation, 'max_error', 'r_at_B_omega0', 'hopf_paper', 'ends'
        (how each leg ended).

    Raises
    ------
    ValueError
        If omega is set, the first branch point is not b1's, or B lies below
        it.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    params, consts = _scene.split(settings)
    B_fix = float(params["B"]) if params["B"] else B_FIX
    params["damping"] = 0.0
    params["B"] = 0.0                       # the straight branch starts at B = 0
    if params["omega"] != 0.0:
        raise ValueError("fig10 continues in omega from omega = 0; do not --set omega")
    checks.validate(params, NAME, isotropic=True)
    checks.refuse_twist(params, NAME)
    report = checks.Report(NAME)
    keep = {k: params[k] for k in ("T", "chi", "P", "R", "Gamma")}
    straight, matched = checks.checked_straight_branch(params, consts, 1, report)
    if matched[0]["n"] != 1:
        raise ValueError(f"{NAME}: the first branch point above B = 0 is B_{matched[0]['n']}, "
                         f"not b1's (T = {params['T']}); the figure is b1 at B = {B_fix}")
    bp = straight.branch_points[0]
    b_n = float(bp.par[0])
    if not b_n < B_fix:
        raise ValueError(f"B = {B_fix} lies below the first branch point {b_n:.6g}")
    b1 = driver.helical_branch(bp, 1, B_stop=B_fix + 1.0,
                               constants={**consts, "UZR": {"B": [B_fix]}})[0]
    end = checks.check_branch_end(b1, "b1", report, B_stop=B_fix + 1.0)
    uz = [s for s in b1.solutions if s.ty_name == "UZ"]
    if not uz:
        raise RuntimeError(f"b1 did not reach B = {B_fix} (ended: {b1.message or 'EP'})")
    start = uz[0]

    # omega continuation, both directions from omega = 0 (B fixed, ENDBC = 1 kept).
    dsmax = consts.get("DSMAX", 0.1)
    legs = []
    for sign in (-1, +1):
        d = run(start, ICP=["omega"], RL0=-OMEGA_MAX, RL1=OMEGA_MAX, DS=sign * 0.05,
                DSMAX=min(dsmax, 0.1), NMX=400, ISP=0, ILP=0, THL={}, THU={})
        legs.append(d[0])
        w_end = float(d[0].par[-1, 1])
        if abs(abs(w_end) - OMEGA_MAX) > 1e-6 * OMEGA_MAX:
            report.warn(f"the omega continuation ended at omega = {w_end:.8g} before "
                        f"{sign * OMEGA_MAX:g}: {d[0].message or d[0].ty_names[-1]}")
    neg, pos = legs
    omega = np.concatenate([neg.par[::-1, 1], pos.par[1:, 1]])
    r = np.abs(np.concatenate([driver.radius(neg)[::-1], driver.radius(pos)[1:]]))
    r_exact = np.array([exact.helix_at_B(1, B_fix, omega=w, **keep).r for w in omega])
    err = np.abs(r - r_exact)
    return {
        "params": {**params, "B": B_fix, "omega_range": [-OMEGA_MAX, OMEGA_MAX],
                   "ENDBC": 1.0, "problem": start.problem.name,
                   **{k: consts[k] for k in ("NTST", "NCOL", "EPSL", "EPSU", "EPSS")}},
        "branch_points": [b_n],
        "branch_points_exact": [matched[0]["B_exact"]],
        "branch_point_rel_error": [matched[0]["rel_error"]],
        "b1_end": end, "warnings": report.warnings,
        "branches": [{"n": 1, "B": b1.par[:, 0].tolist(), "r": np.abs(driver.radius(b1)).tolist()}],
        "omega": omega.tolist(), "r": r.tolist(), "r_exact": r_exact.tolist(),
        "max_error": float(err.max()),
        "r_at_B_omega0": abs(driver.solution_radius(start)),
        "hopf_paper": {"omega": HOPF_PAPER, "gamma": 0.05},
        "ends": [leg.message or "EP" for leg in legs],
    }


def draw(result, path):
    """Draw Fig. 10: r/L against omega over the exact helices, with the Hopf points.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    plt = _scene.pyplot()
    p = result["params"]
    keep = {k: p[k] for k in ("T", "chi", "P", "R", "Gamma")}
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    w = np.linspace(-OMEGA_MAX, OMEGA_MAX, 301)
    ax.plot(w, [exact.helix_at_B(1, p["B"], omega=x, **keep).r for x in w], "-", color="0.75",
            lw=4, label="exact helix (Appendix B)")
    ax.plot(result["omega"], result["r"], ".-", color="C0", lw=1.0, ms=3.5,
            label="continuation in $\\omega$")
    h = result["hopf_paper"]
    ax.axvline(h["omega"], color="0.5", ls=":", lw=1.0)
    ax.text(h["omega"] + 0.04, 0.03, f"paper's Hopf\n$\\omega$ ≈ {h['omega']:g}",
            transform=ax.get_xaxis_transform(), ha="left", va="bottom", fontsize=7.5, color="0.4")
    styles = {-1.0: ("o", "C3", "(per:bc12)"), 2.0: ("s", "C2", "sliding end")}
    for sp in result["special_points"]:
        mk, col, what = styles.get(sp["LINBC"], ("^", "C4", f"LINBC = {sp['LINBC']:g}"))
        r_h = exact.helix_at_B(1, p["B"], omega=sp["omega"], **keep).r
        ax.plot([sp["omega"]], [r_h], mk, mfc=col, mec="k", ms=7,
                label=f"{sp['type']} ({what}, $\\gamma$ = {result['gamma']:g}): $\\omega$ = {sp['omega']:.5g}")
    ax.set_xlabel("$\\omega$")
    ax.set_ylabel("r / L")
    ax.set_xlim(-OMEGA_MAX, OMEGA_MAX)
    ax.set_title("b1 at B = %g (R = %g, P = %g): max |r - r$_{exact}$| = %.1e"
                 % (p["B"], p["R"], p["P"], result["max_error"]), fontsize=10)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 0.83))
    ax.grid(alpha=0.3)
    _scene.save_figure(fig, path)


if __name__ == "__main__":
    _scene.main(__import__(__name__))
