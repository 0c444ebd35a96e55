"""What the stability scenes (fig07, fig08, fig09, fig12) share.

Along a branch: the spectrum at every computed point (the k lowest pairs, one
eigenvalue of each pair +-lambda: coathanger.rod.stability.representatives),
connected point to point into paths by an assignment on |lambda_a - lambda_b|,
and the special points (a pair leaving or returning to the imaginary axis)
located by bisection in the parameter on the spectrum.
"""

from __future__ import annotations

import numpy as np

from coathanger.rod import stability

PAIRS = 5          #: the paper's "first five pairs"


def spectra(solutions, k=PAIRS, symmetric=True):
    """The k lowest representatives at each solution, and the largest backward error.

    The spectra are computed without refinement and without the
    NTST/2 estimate.

    Parameters
    ----------
    solutions : sequence of Solution
        Rod solutions.
    k : int, optional
        The representatives per point.
    symmetric : bool, optional
        As for :func:`coathanger.rod.stability.representatives`.

    Returns
    -------
    rows : list of ndarray, each shape (k,), complex
        The representatives at each solution.
    backward : float
        The largest backward error seen.
    """
    rows, backward, _ = spectra_and_verdicts(solutions, k, symmetric)
    return rows, backward


def spectra_and_verdicts(solutions, k=PAIRS, symmetric=True):
    """As :func:`spectra`, and each point's stability verdict.

    Parameters
    ----------
    solutions : sequence of Solution
        Rod solutions.
    k : int, optional
        The representatives per point.
    symmetric : bool, optional
        As for :func:`coathanger.rod.stability.representatives`.

    Returns
    -------
    rows : list of ndarray, each shape (k,), complex
        The representatives at each solution.
    backward : float
        The largest backward error seen.
    verdicts : list of str
        Spectrum.verdict at each point ('stable', 'unstable', 'undecided',
        from the rightmost search beyond the k pairs).
    """
    rows, backward, verdicts = [], 0.0, []
    for sol in solutions:
        reps, sp = stability.lowest_pairs(sol, k, symmetric=symmetric, refine=False)
        rows.append(reps)
        verdicts.append(sp.verdict)
        backward = max(backward, float(np.max(sp.backward)))
    return rows, backward, verdicts


def nearest_solution_continuer(values, solutions, name):
    """A function giving the solution at any parameter value, from the nearest computed one.

    Parameters
    ----------
    values : array_like, shape (npts,)
        The parameter at the computed solutions.
    solutions : sequence of Solution
        The computed solutions.
    name : str
        The parameter.

    Returns
    -------
    callable
        ``solution_at(p)``: the computed solution nearest p continued in
        ``name`` to exactly p (:func:`coathanger.rod.stability.continue_to`).
    """
    values = np.asarray(values, float)

    def solution_at(p):
        i = int(np.argmin(np.abs(values - p)))
        return stability.continue_to(solutions[i], name, p, ds=0.02, dsmax=0.1)
    return solution_at


def paths_json(values, rows, name):
    """The plotted numbers: the parameter and, per path, Re and Im of its eigenvalue.

    Parameters
    ----------
    values : array_like, shape (npts,)
        The parameter at the points.
    rows : sequence of ndarray, each shape (k,), complex
        The representatives at each point, connected into paths here.
    name : str
        The parameter's key in the result.

    Returns
    -------
    dict
        ``name`` (the values), 'paths' (per path: 'name', 're', 'im', npts
        each), 'max_re', 'paths_note'.
    """
    paths = stability.connect_paths(rows)
    return {name: [float(v) for v in values],
            "paths": [{"name": f"pair {j + 1}", "re": paths[:, j].real.tolist(),
                       "im": paths[:, j].imag.tolist()} for j in range(paths.shape[1])],
            "max_re": float(np.max(paths.real)),
            "paths_note": "one eigenvalue of each pair +-lambda (Re > 0, or Re = 0 and Im >= 0; "
                          "where omega or damping is non-zero: the eigenvalues with Im >= 0), "
                          "the k lowest by |lambda| at each point, connected point to point by "
                          "scipy.optimize.linear_sum_assignment on |lambda_a - lambda_b|"}


def _right_of_axis(path, i):
    lam = complex(path["re"][i], path["im"][i])
    return bool(lam.real > 0 and not stability.on_axis(lam))


def name_special_paths(special, values, paths, name):
    """Give each special point the names of the paths it belongs to.

    Those are the paths right of the imaginary axis on one side of it only (at
    the grid points around its value): an HH's two colliding pairs, a Hopf's or
    a BP's crossing eigenvalue (of several, those nearest its lambda, within a
    factor 2). Where no path changes side, the path nearest its lambda there.

    Parameters
    ----------
    special : list of dict
        The special points (each gets 'paths').
    values : array_like, shape (npts,)
        The parameter at the grid points, increasing.
    paths : list of dict
        :func:`paths_json`'s paths.
    name : str
        The parameter's key in each special point.

    Returns
    -------
    list of dict
        ``special``, updated in place.
    """
    values = np.asarray(values, float)
    for sp in special:
        at = float(sp[name])
        i = int(np.clip(np.searchsorted(values, at) - 1, 0, len(values) - 2))
        lam = complex(*sp["lambda"])
        changed = [p for p in paths if _right_of_axis(p, i) != _right_of_axis(p, i + 1)]
        if changed:
            # several change side in one interval (fig12: four pairs return to the axis at
            # omega = 0): those nearest its lambda, within a factor 2 (a collision's two
            # pairs are equally near)
            dist = [min(abs(complex(p["re"][j], abs(p["im"][j])) - lam) for j in (i, i + 1))
                    for p in changed]
            named = [p["name"] for p, d in zip(changed, dist) if d <= 2.0 * min(dist) + 1e-9 * (1 + abs(lam))]
        else:
            j = int(np.argmin(np.abs(values - at)))
            named = [min(paths, key=lambda p: abs(complex(p["re"][j], abs(p["im"][j])) - lam))["name"]]
        sp["paths"] = named
    return special


def fixed_params(params):
    """The parameters reported with each special point.

    Parameters
    ----------
    params : mapping
        The rod's parameters.

    Returns
    -------
    dict
        'B', 'omega', 'damping' (0 when absent) and 'R'.
    """
    return {"B": params["B"], "omega": params["omega"], "damping": params.get("damping", 0.0),
            "R": params["R"]}


def draw_paths(result, path, name, label, *, panels=("im", "re"), title="", segments=None,
               positive_re=False):
    """Draw Im (and Re) of every path against the parameter, special points marked.

    Parameters
    ----------
    result : dict
        A scene's result: the parameter's values, 'paths', and optionally
        'special_points' and 'branch_points_exact'.
    path : str or os.PathLike
        The image file.
    name : str
        The parameter's key ('B' or 'omega').
    label : str
        Its axis label.
    panels : tuple of str, optional
        'im' and/or 're', one panel each.
    title : str, optional
        The figure's title.
    segments : list of tuple, optional
        [(start, stop, label)] index ranges drawn in different styles.
    positive_re : bool, optional
        Draw only the real parts right of the axis.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    x = np.asarray(result[name], float)
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4.4), squeeze=False)
    segments = segments or [(0, len(x), None)]
    for ax, part in zip(axes[0], panels):
        for j, p in enumerate(result["paths"]):
            y = np.asarray(p[part], float)
            if part == "re" and positive_re:
                lam = np.hypot(y, np.asarray(p["im"], float))
                y = np.where(y > stability.AXIS_TOL * (1.0 + lam), y, np.nan)   # on the axis: not drawn
            for s, (a, b, seg_label) in enumerate(segments):
                ax.plot(x[a:b], y[a:b], "-" if s == 0 else "--", color=f"C{j}", lw=1.3,
                        label=(p["name"] if s == 0 else None))
        for sp in result.get("special_points", []):
            xv = sp[{"B": "B", "omega": "omega"}[name]]
            yv = sp["lambda"][1 if part == "im" else 0]
            ax.plot([xv], [yv], "o", mfc="none", mec="k", ms=7)
            ax.annotate(f"{sp['type']} {xv:.6g}", (xv, yv), textcoords="offset points",
                        xytext=(4, 6), fontsize=7.5)
        for bp in result.get("branch_points_exact", []):
            ax.axvline(bp, color="0.6", ls=":", lw=1)
        ax.set_xlabel(label)
        ax.set_ylabel("Im $\\lambda$" if part == "im" else
                      ("Re $\\lambda$ > 0" if positive_re else "Re $\\lambda$"))
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7.5, loc="best")
    fig.suptitle(title, fontsize=9.5)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
