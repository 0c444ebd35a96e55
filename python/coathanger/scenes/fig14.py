"""Fig. 14: b1 at B = 35, gamma = 0.05: real parts of the first five eigenvalues against omega.

The computation of fig13 (one definition: fig13.compute), drawn as real parts;
the Hopf point is where the first real part becomes positive.
"""

from . import _scene, _whirl, fig13

NAME = "fig14"
DESCRIPTION = "b1 at B = 35, gamma = 0.05: real parts of the first five eigenvalues against omega"

compute = fig13.compute


def draw(result, path):
    """Draw Fig. 14: the real parts of fig13's computation, one panel per last condition.

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    _whirl.draw_conditions(result, path, "re", fig13.title(result, "real parts"))


if __name__ == "__main__":
    _scene.main(__import__(__name__))
