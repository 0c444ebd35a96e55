"""Fig. 8: the first five pairs along the straight rod from B = 0 to BP1, then along b1.

Straight part: as fig07 (one straight solution, problem ``rod`` with y(1) = 0,
B set on a grid).  b1: left from the computed BP1 and centred as the statics do
(coathanger.rod.driver.helical_branch, the linearised centring condition
(per:bc12) in the spectrum), every continuation point kept (NPR = 1).  The paper
finds b1 stable: every real part zero.
"""

import math

import numpy as np

from . import _scene, _stability

from coathanger.rod import driver, stability

NAME = "fig08"
DESCRIPTION = "straight rod to BP1, then b1: imaginary parts of the first five eigenvalue pairs"

NSTRAIGHT = 21
B_END = 100.0           #: b1 is followed to this B (about 3 BP1)


def helical_rows(n, params, consts, B_end):
    """The spectra along a helical branch b_n from BP_n to B_end.

    Every continuation point is kept (NPR = 1); the start and each B appear
    once, in increasing B.

    Parameters
    ----------
    n : int
        The branch.
    params : mapping
        The rod's parameters.
    consts : mapping
        Engine constants.
    B_end : float
        Where b_n is stopped.

    Returns
    -------
    Bs : ndarray, shape (npts,)
        B at the points.
    sols : list of Solution
        The solutions.
    rows : list of ndarray, each shape (PAIRS,), complex
        The lowest representatives at each point.
    B_n : float
        BP_n's B.
    backward : float
        The largest backward error of the spectra.
    verdicts : list of str
        The stability verdict at each point.

    Raises
    ------
    RunError
        If b_n cannot be reached.
    """
    bp, B_n = stability.helical_start(n, params, consts)
    d = driver.helical_branch(bp, n, B_stop=B_end, constants={**consts, "NPR": 1})
    sols = [d.start_solution] + [s for s in d[0].solutions if s.pt != d.start_solution.pt
                                 or s.label != d.start_solution.label]
    sols = sorted({float(s.par[0]): s for s in sols}.items())
    Bs = np.array([b for b, _ in sols])
    sols = [s for _, s in sols]
    rows, backward, verdicts = _stability.spectra_and_verdicts(sols)
    return Bs, sols, rows, B_n, backward, verdicts


def compute(settings):
    """The numbers of Fig. 8: the five lowest pairs along the straight rod to BP1, then along b1.

    Parameters
    ----------
    settings : dict
        The --set values: rod parameters (B: where b1 ends, default
        :data:`B_END`) and engine constants.

    Returns
    -------
    dict
        JSON-ready: 'params', the B values and paths of both parts, 'segments'
        (the index ranges of 'straight' and 'b1'), 'branch_point', the exact one,
        'max_re_b1', 'stable_b1' (every pair on the axis and no verdict other than
        stable), 'verdicts_b1', 'max_backward_error', 'special_points' on b1.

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
    Bh, sols_h, rows_h, B_1, back_h, verdicts_h = helical_rows(1, params, consts, B_end)
    sol0 = stability.solution_on_branch("straight", {**params, "B": 0.0}, consts)
    # up to just below BP1: at BP1 itself 0 is a defective double eigenvalue
    Bs = np.linspace(0.0, B_1 * (1.0 - 1e-3), NSTRAIGHT)
    rows_s, back_s = _stability.spectra([stability.with_par(sol0, B=b) for b in Bs])
    B = np.concatenate([Bs, Bh])
    out = _stability.paths_json(B, rows_s + rows_h, "B")
    fixed = _stability.fixed_params({**params, "B": None})
    special = stability.locate_special_points(Bh, rows_h, _stability.nearest_solution_continuer(Bh, sols_h, "B"),
                                              _stability.PAIRS, name="B", fixed=fixed)
    return {"params": {**params, "problem": "rod", "ENDBC": "0 (straight), 1 (b1)",
                       "LINBC": "as ENDBC", **{k: consts[k] for k in ("NTST", "NCOL")}},
            **out, "segments": {"straight": [0, len(Bs)], "b1": [len(Bs), len(B)]},
            "branch_point": B_1, "branch_points_exact": [math.pi ** 3 * math.sqrt(params["R"])],
            "max_re_b1": float(max(np.max(np.abs(r.real)) for r in rows_h)),
            # stable: the five pairs on the axis and no eigenvalue right of it beyond them
            "stable_b1": bool(all(np.all(stability.on_axis(r)) for r in rows_h)
                              and all(v == "stable" for v in verdicts_h)),
            "verdicts_b1": {v: verdicts_h.count(v) for v in ("stable", "unstable", "undecided")},
            "max_backward_error": max(back_s, back_h), "special_points": special}


def draw(result, path):
    """Draw Fig. 8: imaginary parts of the pairs, straight part solid, b1 dashed.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    seg = result["segments"]
    p = result["params"]
    _stability.draw_paths(result, path, "B", "B", panels=("im",), segments=[
        (seg["straight"][0], seg["straight"][1], "straight"), (seg["b1"][0], seg["b1"][1], "b1")],
        title=(f"straight rod to BP1 = {result['branch_point']:.6g} (solid, y(1) = 0), then b1 (dashed, (per:bc12))\n"
               f"R = {p['R']:g}; max |Re $\\lambda$| on b1 = {result['max_re_b1']:.1e}"))


if __name__ == "__main__":
    _scene.main(__import__(__name__))
