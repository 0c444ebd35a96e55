"""Rod of the coat hanger paper: plain-numpy equations and exact results.

* :mod:`coathanger.rod.equations` -- numpy RHS and boundary conditions (independent checks).
* :mod:`coathanger.rod.exact` -- Appendix B helices, buckling loads, straight-rod spectrum.

Neither imports the compiled engine.
"""

from . import equations, exact
from .equations import (
    STATE_NAMES, PARAM_NAMES, DEFAULTS, BC_NAMES,
    rhs, boundary_residual, integral_centring, curvatures, params_dict,
)
from .exact import (
    Helix, branch_point, helix_B, helix, helix_at_B, helix_at_curvature, radius,
    straight_state, x_bending_frequencies, torsion_frequencies, y_bending_frequencies,
)

__all__ = [
    "equations", "exact",
    "STATE_NAMES", "PARAM_NAMES", "DEFAULTS", "BC_NAMES",
    "rhs", "boundary_residual", "integral_centring", "curvatures", "params_dict",
    "Helix", "branch_point", "helix_B", "helix", "helix_at_B", "helix_at_curvature",
    "radius", "straight_state", "x_bending_frequencies", "torsion_frequencies",
    "y_bending_frequencies",
]
