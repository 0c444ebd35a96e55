"""Stability chart (beyond the paper): b1 at omega = gamma = 0 in (R, B), coloured by max Re lambda.

For each R of the grid, b1 is continued in B from BP1 = pi^3 sqrt(R) ((char_coat);
the statics with the centring condition, as fig18) with user points at
B = pi^3 sqrt(R) + dB (dB geometric: the Hamiltonian-Hopf points crowd near BP1),
and the spectrum at each (the six lowest pairs, one eigenvalue of each +-lambda).
One task per R, run as a sweep (--set workers=N, executor=thread|serial,
dask=ADDRESS|local).  Stable cells have every eigenvalue on the imaginary axis
(to rounding); the boundary drawn is the 1/2 contour of the unstable indicator.
With --set loci=out/fig20.json the Hamiltonian-Hopf loci are drawn and every
sign change is checked against them; otherwise the known HH points on b1 at
R = 0.553 (docs/results.md Section 6.3: B = 23.2589 and 54.7984).
"""

from . import _chart, _scene

from coathanger.rod import charts

NAME = "chart_R_B"
DESCRIPTION = "stability chart of b1 (omega = gamma = 0) in (R, B): max Re lambda, continuation per R"

#: docs/results.md Section 6.3: HH points of the lowest pairs on b1 at R = 0.553
HH_R0553 = (23.2589, 54.7984)
SETTINGS = {"R_min": _chart.number, "R_max": _chart.number, "n_R": _chart.count,
            "dB_min": _chart.number, "dB_max": _chart.number, "n_dB": _chart.count,
            "pairs": _chart.count, **_chart.COMMON_SETTINGS}
#: 7 columns R = 0.353 ... 0.953 (through 0.553, where the known points are) x 10 B values
GRID = {"R_min": 0.353, "R_max": 0.953, "n_R": 7, "dB_min": 0.05, "dB_max": 45.0, "n_dB": 10}


def compute(settings):
    """The stability chart of b1 (omega = gamma = 0) in (R, B).

    Parameters
    ----------
    settings : dict
        The --set values: the grid (R_min, R_max, n_R, dB_min, dB_max, n_dB),
        pairs, the sweep's keys (workers, executor, dask), loci (a fig20.json),
        P, Gamma, LINBC and engine constants.

    Returns
    -------
    dict
        JSON-ready: 'params' (with the grid and where it ran), 'chart'
        (:func:`coathanger.rod.charts.chart_R_B`), for the default rod
        'known_points' (the known HH points checked against the chart), and with
        loci 'loci' and 'check' (every sign change against them).

    Raises
    ------
    ValueError
        If omega, damping, B, R, T or chi is set, a grid key is invalid, or
        the loci file cannot be read.
    """
    own, rest = _chart.pop_own(settings, SETTINGS)
    for key in ("omega", "damping", "B", "R", "T", "chi"):
        if key in rest:
            raise ValueError(f"{NAME}: do not --set {key} (omega = gamma = T = chi = 0; R and B "
                             "are the grid: R_min, R_max, n_R, dB_min, dB_max, n_dB)")
    params, consts = _scene.split(rest)
    g = {**GRID, **{k: v for k, v in own.items() if k in GRID}}
    R = _chart.grid(g["R_min"], g["R_max"], g["n_R"], "R")
    dB = _chart.grid(g["dB_min"], g["dB_max"], g["n_dB"], "dB", geometric=True)
    rod = {k: params[k] for k in ("P", "Gamma", "LINBC")}
    constants = {k: v for k, v in consts.items() if k in _scene.CONSTANT_KEYS}
    loci = charts.read_loci(own["loci"], "R_B") if "loci" in own else None   # refused before computing
    with _chart.executor_for(own) as (executor, workers, how):
        chart = charts.chart_R_B(R, dB, params=rod, constants=constants,
                                 pairs=own.get("pairs", charts.PAIRS), executor=executor, workers=workers)
    known = ([(f"HH at R = 0.553 (docs/results.md): B = {b}", (0.553, b), "y") for b in HH_R0553]
             if all(rod[k] == _scene.DEFAULT_PARAMS[k] for k in rod) else None)
    return _chart.result(params, g, how, chart, known, loci)


def draw(result, path):
    """Draw the chart: max Re lambda in (R, B) and (R, dB), the unstable boundary.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    title = _chart.chart_title(result, f"b1, $\\omega$ = $\\gamma$ = 0: max Re $\\lambda$ (the "
                         f"{result['chart']['pairs']} lowest pairs)", "HH loci")
    _chart.draw(result, path, title, boundary="indicator", xlabel="R",
                panels=(("B", "linear"), ("dB", "log")))


if __name__ == "__main__":
    _scene.main(__import__(__name__))
