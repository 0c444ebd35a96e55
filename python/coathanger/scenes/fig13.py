"""Fig. 13: b1 at B = 35, gamma = 0.05: imaginary parts of the first five eigenvalues against omega.

b1 at B = 35 (from BP1, centred, UZ stop) continued in omega to +-3 (B fixed,
ENDBC = 1, every point kept), the spectrum at each point with damping gamma =
0.05 (the paper's value; --set damping=...), the eigenvalues with Im >= 0 (lambda
enters linearly), connected point to point.  Two panels: the paper's last
condition (per:bc12) and the physical sliding end (LINBC = 2), whose spectra
differ with whirl (scenes/_whirl.py).  Hopf points (a complex pair crosses Re = 0)
located by bisection in omega on the spectrum; the real parts are fig14.
"""

from . import _scene, _whirl

NAME = "fig13"
DESCRIPTION = "b1 at B = 35, gamma = 0.05: imaginary parts of the first five eigenvalues against omega"


def compute(settings):
    """The numbers of Figs. 13 and 14: the five lowest eigenvalues on b1 at fixed B, damped, against omega.

    Parameters
    ----------
    settings : dict
        The --set values: rod parameters (B: the load; damping, default 0.05)
        and engine constants.

    Returns
    -------
    dict
        JSON-ready: 'params', what ``_whirl.sweep`` returns (per last
        condition: the paths and the Hopf points), 'hopf_paper'.

    Raises
    ------
    ValueError
        If omega is set.
    RuntimeError
        If a continuation does not reach what the figure needs (the message says
        where it ended).
    """
    params, consts = _scene.split(settings, {"damping": _whirl.GAMMA})
    B_fix = float(params["B"]) if params["B"] else _whirl.B_FIX
    if params["omega"] != 0.0:
        raise ValueError(f"{NAME} continues in omega from omega = 0; do not --set omega")
    out = _whirl.sweep(params, consts, B_fix)
    return {"params": {**params, "B": B_fix, "problem": "rod", "ENDBC": 1.0,
                       "omega_range": [-_whirl.OMEGA_MAX, _whirl.OMEGA_MAX],
                       **{k: consts[k] for k in ("NTST", "NCOL")}},
            **out, "hopf_paper": {"omega": 1.75, "gamma": 0.05}}


def title(result, what):
    """The figures' title: what is drawn and the Hopf points of each last condition.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    what : str
        'imaginary parts' or 'real parts'.

    Returns
    -------
    str
        Two lines.
    """
    p = result["params"]
    hb = "; ".join(f"{c['name'].split(',')[0]}: HB at omega = "
                   + (", ".join(f"{sp['omega']:.5g}" for sp in c["special_points"] if sp["type"] == "HB")
                      or "none")
                   for c in result["conditions"])
    return (f"b1 at B = {p['B']:g}, $\\gamma$ = {p['damping']:g}, R = {p['R']:g}: {what} against "
            f"$\\omega$ (paper: Hopf near $\\omega$ = 1.75)\n{hb}")


def draw(result, path):
    """Draw Fig. 13: the imaginary parts, one panel per last condition.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    _whirl.draw_conditions(result, path, "im", title(result, "imaginary parts"))


if __name__ == "__main__":
    _scene.main(__import__(__name__))
