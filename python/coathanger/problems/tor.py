"""AUTO-07p demo ``tor``: a torus bifurcation in an electronic oscillator.

    f1 = (-(PAR(2) + PAR(1)) x + PAR(2) y - PAR(5) x^3 + PAR(6) (y - x)^3) / PAR(4)
    f2 = PAR(2) x - (PAR(2) + PAR(3)) y - z - PAR(6) (y - x)^3
    f3 = y

PAR(1) = nu, PAR(2) = beta, PAR(3) = gamma, PAR(4) = r, PAR(5) = A3,
PAR(6) = B3, at AUTO's start (-0.9, 0.5, -0.6, 0.6, 0.328578, 0.933578)
with u = 0.  The demo: the equilibria in nu, the cycles from their Hopf
point, the branch point of cycles and the family switched there, on which a
torus bifurcation lies.  No boundary or integral conditions (NBC = NINT = 0).
"""


def model():
    """The Model of the problem (see the module's description).

    Returns
    -------
    coathanger.symbolic.model.Model
        'tor': states x, y, z and parameters nu, beta, gamma, r, A3, B3 at AUTO's
        start, u = 0.
    """
    from ..symbolic import Model
    return Model(
        "tor",
        unames=["x", "y", "z"],
        parnames=["nu", "beta", "gamma", "r", "A3", "B3"],
        f=lambda u, p: [(-(p.beta + p.nu) * u.x + p.beta * u.y - p.A3 * u.x ** 3
                         + p.B3 * (u.y - u.x) ** 3) / p.r,
                        p.beta * u.x - (p.beta + p.gamma) * u.y - u.z - p.B3 * (u.y - u.x) ** 3,
                        u.y],
        start=[0, 0, 0],
        defaults={"nu": -0.9, "beta": 0.5, "gamma": -0.6, "r": 0.6, "A3": 0.328578, "B3": 0.933578},
        doc="torus bifurcation in an electronic oscillator (AUTO-07p demo tor)",
    )


#: the built-in problems this module defines (coathanger.problems.BUILTIN)
MODELS = {"tor": model}
