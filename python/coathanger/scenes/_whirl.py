"""What fig10, fig13 and fig14 share: b1 at fixed B continued in omega, its spectrum
with damping under the paper's last condition and under the physical sliding end.

With omega != 0 the paper's linearised centring condition (per:bc12) breaks the
lambda -> -conj(lambda) symmetry of the undamped gyroscopic problem
(docs/linearisation.md); the sliding end F(1).e2 = 0 (LINBC = 2) keeps it.  Every
stability statement with whirl depends on the choice, so each sweep is computed
with both and the JSON records both.
"""

from __future__ import annotations

import numpy as np

from coathanger import run
from coathanger.rod import linearisation as lin
from coathanger.rod import stability

from . import _stability

B_FIX = 35.0          #: the load of Figs 10, 12-14
OMEGA_MAX = 3.0       #: omega in [-OMEGA_MAX, OMEGA_MAX]
GAMMA = 0.05          #: Section 6.2's damping for Figs 13-14 and the Hopf point
#: the end conditions computed: the paper's default (as ENDBC: (per:bc12) on b1) and the physical one
CONDITIONS = ((lin.LINBC_AS_ENDBC, "paper: (per:bc12), LINBC = -1"),
              (lin.LINBC_SLIDE, "sliding end F(1).e2 = 0, LINBC = 2"))
#: eigenvalues computed per point with damping (nearest the shift, outside the disc
#: around -1/gamma that the core leaves out): enough to hold b1's four underdamped
#: pairs at B = 35, gamma = 0.05 (the fourth, |lambda| ~ 33, comes about 14th)
DAMPED_COUNT = 28
#: omega spacing of the spectra drawn (the Hopf points are located, not read off)
OMEGA_STEP = 0.15
#: eigenvalues computed per step of the location of a crossing (it is among the lowest)
CROSSING_COUNT = 12


def omega_solutions(params, consts, B_fix=B_FIX, omega_max=OMEGA_MAX):
    """b1 at B = B_fix (omega = 0) continued in omega both ways, every continuation point kept (NPR = 1).

    Parameters
    ----------
    params : mapping
        The rod's parameters.
    consts : mapping
        Engine constants.
    B_fix : float, optional
        The load.
    omega_max : float, optional
        omega runs over [-omega_max, omega_max].

    Returns
    -------
    omegas : ndarray, shape (npts,)
        omega at the solutions, increasing.
    solutions : list of Solution
        The solutions, in that order.
    """
    start = stability.solution_on_branch("b1", {**params, "B": B_fix, "omega": 0.0}, consts)
    sols = {0.0: start}
    for sign in (-1, +1):
        d = run(start, ICP=["omega"], RL0=-omega_max, RL1=omega_max, DS=sign * 0.05, DSMAX=0.1,
                NMX=400, ISP=0, ILP=0, THL={}, THU={}, NPR=1)
        sols.update({float(s.par[1]): s for s in d[0].solutions})
    omegas = np.array(sorted(sols))
    return omegas, [sols[w] for w in omegas]


def sample(omegas, step=OMEGA_STEP):
    """The continuation points nearest a uniform omega grid, where the spectra are drawn.

    omega = 0 and both ends are always kept.

    Parameters
    ----------
    omegas : array_like, shape (npts,)
        omega at the points, increasing.
    step : float, optional
        The grid's spacing.

    Returns
    -------
    list of int
        The indices, increasing.
    """
    omegas = np.asarray(omegas, float)
    grid = np.arange(np.ceil(omegas[0] / step), np.floor(omegas[-1] / step) + 1) * step
    idx = {int(np.argmin(np.abs(omegas - g))) for g in grid}
    idx |= {0, len(omegas) - 1, int(np.argmin(np.abs(omegas)))}
    return sorted(idx)


def damped_rows(solutions, k=_stability.PAIRS, count=DAMPED_COUNT):
    """With damping: per point the underdamped pairs, then the rightmost real eigenvalues, k in all.

    The underdamped pairs (Im > 0, by |lambda|, at most k - 1) come first:
    Kelvin-Voigt damping leaves b1 at B = 35, gamma = 0.05 four of them; the
    fifth undamped pair is overdamped (two real eigenvalues); the rest of the
    spectrum is real, accumulating at -1/gamma. Ordering all by |lambda|
    would put the accumulation point's eigenvalues (|lambda| ~ 20) before the
    third and fourth pairs.

    Parameters
    ----------
    solutions : sequence of Solution
        Rod solutions with damping.
    k : int, optional
        The eigenvalues per point.
    count : int, optional
        The eigenvalues computed per point.

    Returns
    -------
    rows : list of ndarray, each shape (k,), complex
        The eigenvalues at each point.
    backward : float
        The largest backward error.

    Raises
    ------
    RuntimeError
        If fewer than k are found at a point.
    """
    rows, backward = [], 0.0
    for sol in solutions:
        sp = stability.point_spectrum(sol, count, refine=False)
        cplx, doubtful = underdamped(sp.eigenvalues, k - 1)
        if doubtful:
            # Arnoldi values far from the shift are good to ~1e-6 relative only, less
            # next to an eigenvalue at the shift (the sliding end's lambda = 0 at
            # omega = 0): a genuine pair may miss its conjugate by more than the
            # tolerance.  Newton-refined values (rounding level) settle it.
            sp = stability.point_spectrum(sol, count, refine=True)
            cplx, _ = underdamped(sp.eigenvalues, k - 1)
        lam = np.asarray(sp.eigenvalues)
        tol = 1e-6 * (1.0 + np.abs(lam))
        real = lam[np.abs(lam.imag) <= tol].real
        real = np.sort(real)[::-1][:k - len(cplx)]
        row = np.concatenate([cplx, real.astype(complex)])
        if len(row) < k:
            raise RuntimeError(f"only {len(row)} eigenvalues with Im >= 0 among {len(lam)} (wanted {k})")
        rows.append(row)
        backward = max(backward, float(np.max(sp.backward)))
    return rows, backward


def underdamped(lam, n):
    """The eigenvalues with Im > 0 whose conjugate is among ``lam``, by |lambda|.

    The problem is real: a complex eigenvalue without its conjugate (within
    1e-6 relative) is a spurious Ritz value or one computed inaccurately.

    Parameters
    ----------
    lam : array_like, shape (m,), complex
        The eigenvalues.
    n : int
        At most this many.

    Returns
    -------
    pairs : ndarray, shape (<= n,), complex
        The upper members of the pairs.
    doubtful : bool
        Whether one without its conjugate came before the n-th.
    """
    lam = np.asarray(lam, complex)
    tol = 1e-6 * (1.0 + np.abs(lam))
    upper = np.flatnonzero(lam.imag > tol)
    upper = upper[np.argsort(np.abs(lam[upper]), kind="stable")]
    paired = np.array([np.min(np.abs(lam - np.conj(lam[j]))) <= tol[j] for j in upper], bool)
    kept = upper[paired][:n]
    reach = np.abs(lam[kept[-1]]) if len(kept) == n else np.inf
    doubtful = bool(np.any(~paired & (np.abs(lam[upper]) <= reach)))
    return lam[kept], doubtful


def _crossing_re(sol, near):
    """Re of the eigenvalue of ``sol`` nearest ``near`` (Newton-refined), and that eigenvalue."""
    lam = stability.point_spectrum(sol, CROSSING_COUNT, refine=True).eigenvalues
    z = lam[np.argmin(np.abs(lam - near))]
    return float(z.real), complex(z.real, abs(z.imag))


def locate_crossings(omegas, rows, solution_at, fixed, *, rtol=1e-11, max_steps=30):
    """With damping: where an eigenvalue crosses Re = 0 between consecutive points.

    Located by Illinois false position on Re lambda of the crossing eigenvalue
    (smooth in omega), not on the count, whose on-axis tolerance would bias the
    point by AXIS_TOL / (dRe/domega). HB if the crossing eigenvalue is complex,
    BP if real. A change next to omega = 0 where lambda = 0 is an eigenvalue
    (the sliding end's rigid translation) is that point: omega = 0, not
    bisected.

    Parameters
    ----------
    omegas : array_like, shape (npts,)
        omega at the points.
    rows : sequence of ndarray, each shape (k,), complex
        :func:`damped_rows`'s eigenvalues at each point.
    solution_at : callable
        ``solution_at(omega)`` -> a Solution there.
    fixed : mapping
        B, damping and R, reported with each point.
    rtol : float, optional
        The bracket's final width relative to max(1, |omega|).
    max_steps : int, optional
        The largest number of steps.

    Returns
    -------
    list of dict
        Per crossing: 'type', 'B', 'omega', 'gamma', 'R', 'lambda' ([Re, |Im|]),
        'direction', 'located', 'tolerance', 'steps'.
    """
    found = []
    omegas = np.asarray(omegas, float)
    at_zero = [i for i, (w, r) in enumerate(zip(omegas, rows)) if w == 0.0 and np.min(np.abs(r)) < 1e-6]
    for i in range(len(omegas) - 1):
        na, nb = (stability.n_off_axis(rows[j]) for j in (i, i + 1))
        if na == nb:
            continue
        direction = "leaves the axis" if nb > na else "returns to the axis"
        if i in at_zero or i + 1 in at_zero:
            if not any(sp["omega"] == 0.0 and sp["type"] == "BP" for sp in found):
                found.append({"type": "BP", "B": fixed.get("B"), "omega": 0.0, "gamma": fixed.get("damping"),
                              "R": fixed.get("R"), "lambda": [0.0, 0.0], "direction": "at omega = 0",
                              "located": "omega = 0: lambda = 0 is an eigenvalue there", "tolerance": 0.0,
                              "steps": 0})
            continue
        # the crossing eigenvalue: right of the axis on one side only, its match on the other
        more, fewer = (rows[i + 1], rows[i]) if nb > na else (rows[i], rows[i + 1])
        new, old = stability.changed_pair(more, fewer)
        za, zb = (old, new) if nb > na else (new, old)
        a, b, fa, fb = float(omegas[i]), float(omegas[i + 1]), float(za.real), float(zb.real)
        near, side, steps = 0.5 * (za + zb), 0, 0
        w, z, last = a, za, abs(b - a)
        while abs(b - a) > rtol * max(1.0, abs(a)) and steps < max_steps:
            w, w_prev = (a * fb - b * fa) / (fb - fa), w
            last = abs(w - w_prev)
            f, z = _crossing_re(solution_at(w), near)
            near, steps = z, steps + 1
            if f == 0.0:
                a = b = w
                break
            if (f < 0) == (fa < 0):
                a, fa = w, f
                if side == -1:
                    fb *= 0.5          # Illinois: the stale end's value halved
                side = -1
            else:
                b, fb = w, f
                if side == +1:
                    fa *= 0.5
                side = +1
            if abs(f) <= 1e-13 * (1.0 + abs(z)) or last <= rtol * max(1.0, abs(w)):
                break
        kind = "BP" if abs(z.imag) <= 1e-6 * (1.0 + abs(z)) else "HB"
        found.append({"type": kind, "B": fixed.get("B"), "omega": float(w), "gamma": fixed.get("damping"),
                      "R": fixed.get("R"), "lambda": [float(z.real), float(abs(z.imag))],
                      "direction": direction, "located": "Illinois false position on Re lambda",
                      "tolerance": min(abs(b - a), last), "steps": steps})
    return found


def conditions_for(params):
    """The last conditions to compute: the one asked for (default the paper's), then the sliding end.

    Parameters
    ----------
    params : mapping
        The rod's parameters (LINBC).

    Returns
    -------
    list of tuple
        (LINBC, its name), one or two.
    """
    first = float(params["LINBC"])
    out = [(first, dict(CONDITIONS).get(first, f"LINBC = {first:g}"))]
    if first != lin.LINBC_SLIDE:
        out.append((float(lin.LINBC_SLIDE), dict(CONDITIONS)[lin.LINBC_SLIDE]))
    return out


def sweep(params, consts, B_fix=B_FIX, omega_max=OMEGA_MAX, k=_stability.PAIRS, paths=True):
    """The spectrum along omega for each last condition, and the special points.

    Parameters
    ----------
    params : mapping
        The rod's parameters (damping, LINBC).
    consts : mapping
        Engine constants.
    B_fix : float, optional
        The load.
    omega_max : float, optional
        omega runs over [-omega_max, omega_max].
    k : int, optional
        The eigenvalues per point.
    paths : bool, optional
        Whether to include the paths of the eigenvalues.

    Returns
    -------
    dict
        'omega' (the sampled points), 'conditions' (per LINBC: 'name',
        'special_points', 'stable_at_omega0', 'unstable_omega' and, with paths,
        the paths), 'special_points' (all, each tagged with its LINBC),
        'max_backward_error'.
    """
    gamma = float(params["damping"])
    all_omegas, all_sols = omega_solutions(params, consts, B_fix, omega_max)
    keep = sample(all_omegas)
    omegas, sols = all_omegas[keep], [all_sols[i] for i in keep]
    conds, special_all, backward = [], [], 0.0
    for linbc, label in conditions_for(params):
        at = [stability.with_par(s, damping=gamma, LINBC=linbc) for s in sols]
        # omega != 0: lambda enters linearly, the eigenvalues with Im >= 0 are the paths
        if gamma > 0:
            rows, back = damped_rows(at, k)
        else:
            rows, back = _stability.spectra(at, k=k, symmetric=False)
        backward = max(backward, back)
        continuer = _stability.nearest_solution_continuer(all_omegas, all_sols, "omega")
        solution_at = lambda w, lb=linbc: stability.with_par(continuer(w), damping=gamma, LINBC=lb)
        fixed = _stability.fixed_params({**params, "B": B_fix, "omega": None})
        if gamma > 0:
            special = locate_crossings(omegas, rows, solution_at, fixed)
        else:
            special = stability.locate_special_points(omegas, rows, solution_at, k, name="omega",
                                                      fixed=fixed, symmetric=False)
        for sp in special:
            sp["LINBC"] = linbc
        special_all += special
        entry = {"LINBC": linbc, "name": label, "special_points": special,
                 "stable_at_omega0": bool(np.all(rows[int(np.argmin(np.abs(omegas)))].real
                                                 <= stability.AXIS_TOL)),
                 "unstable_omega": [float(w) for w, r in zip(omegas, rows)
                                    if np.any(r.real > stability.AXIS_TOL * (1 + np.abs(r)))]}
        if paths:
            entry.update(_stability.paths_json(omegas, rows, "omega"))
            del entry["omega"]
            if gamma > 0:
                for p in entry["paths"]:
                    if np.max(np.abs(p["im"])) <= 1e-6 * (1.0 + np.max(np.abs(p["re"]))):
                        p["name"] = "rightmost real"
                entry["paths_note"] = (
                    "with damping: at each point the underdamped pairs (Im > 0, by |lambda|, at "
                    f"most {k - 1}) and then the real eigenvalues with the largest real parts, {k} "
                    f"in all, from the {DAMPED_COUNT} eigenvalues nearest the origin outside the "
                    "disc |lambda + 1/gamma| < 0.1/gamma (the accumulation point, left out by "
                    "the core); connected point to point by scipy.optimize.linear_sum_assignment")
            _stability.name_special_paths(special, omegas, entry["paths"], "omega")
        conds.append(entry)
    return {"omega": [float(w) for w in omegas], "conditions": conds,
            "special_points": special_all, "max_backward_error": backward}


def hopf_points(result):
    """The HB points of each last condition.

    Parameters
    ----------
    result : dict
        What :func:`sweep` returns.

    Returns
    -------
    dict of float to list of dict
        {LINBC: its HB points}.
    """
    return {c["LINBC"]: [sp for sp in c["special_points"] if sp["type"] == "HB"]
            for c in result["conditions"]}


def draw_conditions(result, path, part, title):
    """Draw one panel per last condition: Im or Re of every path against omega, special points marked.

    Parameters
    ----------
    result : dict
        What :func:`sweep` returns, with paths.
    path : str or os.PathLike
        The image file.
    part : {'im', 're'}
        What is drawn.
    title : str
        The figure's title.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    w = np.asarray(result["omega"], float)
    conds = result["conditions"]
    fig, axes = plt.subplots(1, len(conds), figsize=(5.4 * len(conds), 4.5), squeeze=False)
    for ax, c in zip(axes[0], conds):
        for j, p in enumerate(c["paths"]):
            ax.plot(w, p[part], "-", color=f"C{j}", lw=1.3, label=p["name"])
        for sp in c["special_points"]:
            y = sp["lambda"][1 if part == "im" else 0]
            ax.plot([sp["omega"]], [y], "o", mfc="none", mec="k", ms=7)
            ax.annotate(f"{sp['type']} $\\omega$ = {sp['omega']:.5g}", (sp["omega"], y),
                        textcoords="offset points", xytext=(4, 6), fontsize=7.5)
        if part == "re":
            ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_title(c["name"], fontsize=9)
        ax.set_xlabel("$\\omega$")
        ax.set_ylabel("Im $\\lambda$ (Im $\\geq$ 0)" if part == "im" else "Re $\\lambda$")
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7.5, loc="best")
    fig.suptitle(title, fontsize=9.5)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
