"""Rod of the coat hanger paper: exact results, drivers and checks.

The rod itself is defined once, by the sympy model coathanger.problems.rod.

* :mod:`coathanger.rod.exact` -- Appendix B helices, buckling loads, straight-rod spectrum.
* :mod:`coathanger.rod.numeric` -- the model lambdified (numpy, vectorised) for scipy checks.
* :mod:`coathanger.rod.driver` -- straight branch, branch points, helical branches.
* :mod:`coathanger.rod.checks` -- computed diagrams against the exact results.

``exact`` and ``numeric`` do not import the compiled engine.
"""

from . import exact
from .exact import (
    Helix, branch_point, helix_B, helix, helix_at_B, helix_at_curvature, radius,
    straight_state, x_bending_frequencies, torsion_frequencies, y_bending_frequencies,
)

__all__ = [
    "exact",
    "Helix", "branch_point", "helix_B", "helix", "helix_at_B", "helix_at_curvature",
    "radius", "straight_state", "x_bending_frequencies", "torsion_frequencies",
    "y_bending_frequencies",
]
