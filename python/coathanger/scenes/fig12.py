"""Fig. 12: the first five pairs on b1 at B = 35, gamma = 0, against omega.

b1 at B = 35 exactly (coathanger.rod.stability.solution_on_branch: from BP1,
centred, UZ stop), then continued in omega (B fixed, ENDBC = 1 kept, as fig10)
to +OMEGA_MAX and -OMEGA_MAX, every point kept (NPR = 1); the spectrum with the
linearised centring condition (per:bc12), gamma = 0.  Special points: a pair
leaving the imaginary axis, located by bisection in omega.
"""

import numpy as np

from . import _scene, _stability

from coathanger import run
from coathanger.rod import stability

NAME = "fig12"
DESCRIPTION = "b1 at B = 35, gamma = 0: imaginary and real parts of the first five pairs against omega"

B_FIX = 35.0
OMEGA_MAX = 3.0


def compute(settings):
    """The numbers of Fig. 12: the five lowest pairs on b1 at fixed B, undamped, against omega.

    Parameters
    ----------
    settings : dict
        The --set values: rod parameters (B: the load, default :data:`B_FIX`)
        and engine constants.

    Returns
    -------
    dict
        JSON-ready: 'params', the omega values and paths of the pairs,
        'max_abs_re_per_point', 'max_backward_error', 'special_points' (pairs
        leaving the imaginary axis, bisected in omega).

    Raises
    ------
    ValueError
        If omega is set.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    params, consts = _scene.split(settings)
    B_fix = float(params["B"]) if params["B"] else B_FIX
    if params["omega"] != 0.0:
        raise ValueError(f"{NAME} continues in omega from omega = 0; do not --set omega")
    start = stability.solution_on_branch("b1", {**params, "B": B_fix}, consts)
    legs = []
    for sign in (-1, +1):
        d = run(start, ICP=["omega"], RL0=-OMEGA_MAX, RL1=OMEGA_MAX, DS=sign * 0.05, DSMAX=0.1,
                NMX=400, ISP=0, ILP=0, THL={}, THU={}, NPR=1)
        legs.append([s for s in d[0].solutions])
    sols = {float(s.par[1]): s for leg in legs for s in leg}
    sols[0.0] = start
    omegas = np.array(sorted(sols))
    sols = [sols[w] for w in omegas]
    # omega != 0: the Coriolis term makes the pencil linear in lambda; the spectrum is
    # symmetric under conjugation only (and under lambda -> -conj(lambda) only for a
    # Hamiltonian problem, which the linearised centring condition need not give)
    rows, backward = _stability.spectra(sols, symmetric=False)
    out = _stability.paths_json(omegas, rows, "omega")
    special = stability.locate_special_points(
        omegas, rows, _stability.nearest_solution_continuer(omegas, sols, "omega"), _stability.PAIRS,
        name="omega", fixed=_stability.fixed_params({**params, "B": B_fix, "omega": None}), symmetric=False)
    _stability.name_special_paths(special, omegas, out["paths"], "omega")
    # the test of a Hamiltonian (undamped gyroscopic) spectrum: lambda -> -conj(lambda)
    asym = [float(np.max(np.abs(r.real))) for r in rows]
    return {"max_abs_re_per_point": asym, "params": {**params, "B": B_fix, "problem": "rod", "ENDBC": 1.0, "LINBC": "as ENDBC",
                       "omega_range": [-OMEGA_MAX, OMEGA_MAX], **{k: consts[k] for k in ("NTST", "NCOL")}},
            **out, "max_backward_error": backward, "special_points": special}


def draw(result, path):
    """Draw Fig. 12: imaginary and real parts of the pairs against omega.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    p = result["params"]
    _stability.draw_paths(result, path, "omega", "$\\omega$", title=(
        f"b1 at B = {p['B']:g}, $\\gamma$ = 0 (R = {p['R']:g}): first five pairs against $\\omega$"))


if __name__ == "__main__":
    _scene.main(__import__(__name__))
