"""Stability chart (beyond the paper): b1 at R = 1 in (omega, B), coloured by max Re lambda.

Each cell above the first buckling curve B_1(omega) (Appendix B, formula (B)) is
the exact whirling helix of b1 at (omega, B) (coathanger.rod.charts.helix_solution:
no continuation), with damping gamma (default 0.05, --set damping=...), and its
six eigenvalues nearest 3i from the direct spectrum (the paper's end conditions,
LINBC = -1); one task per cell, run as a sweep (a process pool; --set workers=N,
executor=thread|serial, dask=ADDRESS|local).  The boundary drawn is the 0 contour
of max Re lambda.  With --set loci=out/fig15.json the Hopf loci of the same gamma
are drawn over it and every sign change is checked against them
(coathanger.rod.charts.check_boundary); otherwise the known Hopf point
(docs/results.md Section 6.2: B = 35, gamma = 0.05, omega = 2.4282671517).
"""

from . import _chart, _scene

from coathanger.rod import charts

NAME = "chart_omega_B"
DESCRIPTION = "stability chart of b1 (R = 1) in (omega, B): max Re lambda of the exact helices, gamma = 0.05"

#: docs/results.md Section 6.2 (LINBC default: (per:bc12) with kappa1^t = m1)
HOPF_B35 = 2.4282671517
GAMMA = 0.05
SETTINGS = {"omega_min": _chart.number, "omega_max": _chart.number, "n_omega": _chart.count,
            "B_min": _chart.number, "B_max": _chart.number, "n_B": _chart.count,
            **_chart.COMMON_SETTINGS}
#: 13 x 11 cells (omega every 0.25, B every 5): about 150 spectra of 0.15 s
GRID = {"omega_min": 0.0, "omega_max": 3.0, "n_omega": 13, "B_min": 30.0, "B_max": 80.0, "n_B": 11}


def compute(settings):
    """The stability chart of b1 (R = 1) in (omega, B), on the exact whirling helices.

    Parameters
    ----------
    settings : dict
        The --set values: the grid (omega_min, omega_max, n_omega, B_min,
        B_max, n_B), the sweep's keys, loci (a fig15.json), damping (default
        :data:`GAMMA`), the other rod parameters and engine constants.

    Returns
    -------
    dict
        JSON-ready: 'params' (with the grid and where it ran), 'chart'
        (:func:`coathanger.rod.charts.chart_omega_B`), for the default rod and
        damping 'known_points', and with loci 'loci' and 'check'.

    Raises
    ------
    ValueError
        If omega or B is set, R is not 1, a grid key is invalid, or the loci
        file has no locus of this damping.
    """
    own, rest = _chart.pop_own(settings, SETTINGS)
    params, consts = _scene.split(rest, {"damping": GAMMA})
    for key in ("omega", "B"):
        if key in rest:
            raise ValueError(f"{NAME}: {key} is a grid axis: set {key}_min, {key}_max, n_{key}")
    if params["R"] != 1.0:
        raise ValueError(f"{NAME}: the exact helices need R = 1 (got R = {params['R']:g}); "
                         "chart_R_B charts R != 1")
    g = {**GRID, **{k: v for k, v in own.items() if k in GRID}}
    omega = _chart.grid(g["omega_min"], g["omega_max"], g["n_omega"], "omega")
    B = _chart.grid(g["B_min"], g["B_max"], g["n_B"], "B")
    rod = {k: params[k] for k in ("T", "chi", "P", "Gamma", "LINBC")}
    loci = None
    if "loci" in own:        # read before the computation: a bad file is refused at once
        loci = [c for c in charts.read_loci(own["loci"], "omega_B") if c["gamma"] == params["damping"]]
        if not loci:
            raise ValueError(f"{NAME}: {own['loci']} has no locus for gamma = {params['damping']:g}")
    with _chart.executor_for(own) as (executor, workers, how):
        chart = charts.chart_omega_B(omega, B, params["damping"], params=rod, ntst=consts["NTST"],
                                     ncol=consts["NCOL"], executor=executor, workers=workers)
    default_rod = all(rod[k] == _scene.DEFAULT_PARAMS[k] for k in rod)
    known = ([(f"Hopf, B = 35 (docs/results.md): omega = {HOPF_B35}", (HOPF_B35, 35.0), "x")]
             if default_rod and params["damping"] == GAMMA else None)
    return _chart.result(params, g, how, chart, known, loci)


def draw(result, path):
    """Draw the chart: max Re lambda in (omega, B) and its 0 contour.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    p = result["params"]
    title = _chart.chart_title(
        result, f"b1, R = 1, $\\gamma$ = {p['damping']:g}: max Re $\\lambda$ of the exact "
        "whirling helices", "Hopf locus")
    _chart.draw(result, path, title, boundary="max_re", xlabel="$\\omega$")


if __name__ == "__main__":
    _scene.main(__import__(__name__))
