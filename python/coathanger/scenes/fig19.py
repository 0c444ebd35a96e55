"""Fig. 19: R = 0.55, b1 against B: the eigenvalue pairs that stay on the imaginary axis.

The computation of fig18 (one definition: fig18.compute), drawn for the paths
that never leave the axis.
"""

from . import _scene, fig18

NAME = "fig19"
DESCRIPTION = "R = 0.55, b1 against B: the eigenvalue pairs that do not collide (imaginary parts)"

compute = fig18.compute


def draw(result, path):
    """Draw Fig. 19: the pairs of fig18's computation that stay on the imaginary axis.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    p = result["params"]
    fig18.draw_selected(result, path, False, (
        f"b1, R = {p['R']:g}, $\\omega$ = $\\gamma$ = 0: the pairs that stay on the imaginary axis\n"
        f"({', '.join(result['other_paths'])}; max |Re| of these below the axis tolerance)"))


if __name__ == "__main__":
    _scene.main(__import__(__name__))
