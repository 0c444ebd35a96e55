"""Fig. 9: the first five pairs along b2: imaginary and positive real parts.

b2 is left from the computed BP2 of the static straight rod and centred as the
statics do (coathanger.rod.driver.helical_branch); the spectrum (linearised
centring condition (per:bc12)) at every continuation point (NPR = 1).  The
paper finds b2 unstable.
"""

import math

import numpy as np

from . import _scene, _stability
from .fig08 import helical_rows

from coathanger.rod import stability

NAME = "fig09"
DESCRIPTION = "b2: imaginary and positive real parts of the first five eigenvalue pairs"

B_END = 600.0     #: b2 is followed from BP2 = 248 to this B


def compute(settings):
    """The numbers of Fig. 9: the five lowest pairs along b2.

    Parameters
    ----------
    settings : dict
        The --set values: rod parameters (B: where b2 ends, default
        :data:`B_END`) and engine constants.

    Returns
    -------
    dict
        JSON-ready: 'params', the B values and paths, 'branch_point' and the
        exact one, 'unstable_pairs' (off-axis pairs per point), 'unstable_b2',
        'verdicts_b2', 'max_backward_error', 'special_points'.

    Raises
    ------
    ValueError
        If omega, T or chi is set.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    params, consts = _scene.split(settings)
    if params["omega"] != 0.0 or params["T"] != 0.0 or params["chi"] != 0.0:
        raise ValueError(f"{NAME} is the static rod of the paper: do not --set omega, T or chi")
    B_end = float(params["B"]) if params["B"] else B_END
    Bh, sols, rows, B_2, backward, verdicts = helical_rows(2, params, consts, B_end)
    out = _stability.paths_json(Bh, rows, "B")
    special = stability.locate_special_points(Bh, rows, _stability.nearest_solution_continuer(Bh, sols, "B"),
                                              _stability.PAIRS, name="B",
                                              fixed=_stability.fixed_params({**params, "B": None}))
    _stability.name_special_paths(special, Bh, out["paths"], "B")
    n_unstable = [int(np.count_nonzero(~stability.on_axis(r))) for r in rows]
    return {"params": {**params, "problem": "rod", "ENDBC": 1.0, "LINBC": "as ENDBC",
                       **{k: consts[k] for k in ("NTST", "NCOL")}},
            **out, "branch_point": B_2, "branch_points_exact": [(2 * math.pi) ** 3 * math.sqrt(params["R"])],
            "unstable_pairs": n_unstable,
            # unstable at a point where a pair is off the axis or the rightmost search found one
            "unstable_b2": bool(all(n > 0 or v == "unstable" for n, v in zip(n_unstable, verdicts))),
            "verdicts_b2": {v: verdicts.count(v) for v in ("stable", "unstable", "undecided")},
            "max_backward_error": backward, "special_points": special}


def draw(result, path):
    """Draw Fig. 9: imaginary and positive real parts of the pairs against B.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    p = result["params"]
    _stability.draw_paths(result, path, "B", "B", positive_re=True, title=(
        f"b2 from BP2 = {result['branch_point']:.6g} (R = {p['R']:g}): unstable pairs along b2: "
        f"{min(result['unstable_pairs'])} to {max(result['unstable_pairs'])}"))


if __name__ == "__main__":
    _scene.main(__import__(__name__))
