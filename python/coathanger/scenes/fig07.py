"""Fig. 7: the first five pairs of eigenvalues along the straight rod, B = 0 to past BP2.

The straight rod (x = s e3, F = -T e3, M = 0, d_i = e_i) is the same state for
every B, so one computed straight solution (problem ``rod``, y(1) = 0, the
paper's condition on the trivial branch) is used at every B of a grid with B
set on it.  At each B: the direct spectrum (coathanger.spectrum), the five
lowest pairs, connected into paths; where a pair's lambda^2 crosses 0 the
crossing is located by bisection in B and compared with (n pi)^3 sqrt(R)
(Section 5.1, eq. char_coat).
"""

import math

import numpy as np

from . import _scene, _stability

from coathanger.rod import stability

NAME = "fig07"
DESCRIPTION = "straight rod, B = 0 to past BP2: imaginary and real parts of the first five eigenvalue pairs"

NPOINTS = 61            #: B grid
PAST_BP2 = 1.2          #: the grid ends at 1.2 (2 pi)^3 sqrt(R)


def compute(settings):
    """The numbers of Fig. 7: the five lowest eigenvalue pairs along the straight rod.

    Parameters
    ----------
    settings : dict
        The --set values: rod parameters and engine constants; NPOINTS (the
        size of the B grid, default :data:`NPOINTS`) from Python only, as
        ``--set`` refuses it.

    Returns
    -------
    dict
        JSON-ready: 'params', the B grid and the paths of the pairs
        (``_stability.paths_json``), 'lambda_squared' per point, the largest
        relative imaginary part of lambda^2 and backward error, 'branch_points_exact'
        and 'special_points' (where lambda^2 crosses 0, with n, the exact B and the
        relative error).

    Raises
    ------
    ValueError
        If omega, T or chi is set (the figure is the static straight rod).
    """
    settings = dict(settings)
    npoints = int(settings.pop("NPOINTS", NPOINTS))
    params, consts = _scene.split(settings)
    if params["omega"] != 0.0 or params["T"] != 0.0 or params["chi"] != 0.0:
        raise ValueError("fig07 is the static straight rod of the paper: do not --set omega, T or chi")
    R = params["R"]
    exact_bp = [(n * math.pi) ** 3 * math.sqrt(R) for n in (1, 2)]
    B_end = PAST_BP2 * exact_bp[1]
    sol0 = stability.solution_on_branch("straight", {**params, "B": 0.0}, consts)
    Bs = np.linspace(0.0, B_end, npoints)
    sols = [stability.with_par(sol0, B=b) for b in Bs]
    rows, backward = _stability.spectra(sols)
    out = _stability.paths_json(Bs, rows, "B")
    special = stability.locate_special_points(
        Bs, rows, lambda b: stability.with_par(sol0, B=b), _stability.PAIRS, name="B",
        fixed=_stability.fixed_params({**params, "B": None}))
    _stability.name_special_paths(special, Bs, out["paths"], "B")
    for sp in special:
        n = int(np.argmin([abs(sp["B"] - e) for e in exact_bp])) + 1
        sp["n"] = n
        sp["B_exact"] = exact_bp[n - 1]
        sp["relative_error"] = (sp["B"] - exact_bp[n - 1]) / exact_bp[n - 1]
    lam2 = [[float((z * z).real) for z in r] for r in rows]
    return {"params": {**params, "ENDBC": 0.0, "LINBC": "as ENDBC (y(1) = 0)", "problem": "rod",
                       **{k: consts[k] for k in ("NTST", "NCOL")}},
            **out, "lambda_squared_max_relative_imag": float(max(abs((z * z).imag) / (1.0 + abs(z * z))
                                                          for r in rows for z in r)),
            "lambda_squared": lam2, "max_backward_error": backward,
            "branch_points_exact": exact_bp, "special_points": special}


def draw(result, path):
    """Draw Fig. 7: imaginary and real parts of the pairs against B.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    p = result["params"]
    sps = "; ".join(f"{s['type']}{s.get('n', '')} at B = {s['B']:.10g} (exact {s['B_exact']:.10g})"
                    for s in result["special_points"])
    _stability.draw_paths(result, path, "B", "B", title=(
        f"straight rod (R = {p['R']:g}, P = {p['P']:g}): first five pairs; {sps}"))


if __name__ == "__main__":
    _scene.main(__import__(__name__))
