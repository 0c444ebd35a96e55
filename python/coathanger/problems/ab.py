"""AUTO-07p demo ``ab``: the reaction A -> B in a continuous stirred tank (equilibria, IPS=1).

    f1 = -u1 + PAR(1) (1 - u1) exp(u2)
    f2 = -u2 + PAR(1) PAR(2) (1 - u1) exp(u2) - PAR(3) u2

u1 the conversion, u2 the temperature; PAR(1) the Damkoehler number, PAR(2)
the heat of reaction, PAR(3) the heat transfer coefficient.  An algebraic
problem: no boundary or integral conditions (NBC = NINT = 0), solved with
IPS = 1.  The start is AUTO's: u = 0 at PAR = (0, 8, 3).
"""

# sympy is imported where a model is built, not here (coathanger.problems).


def model():
    """The Model of the problem (see the module's description).

    Returns
    -------
    coathanger.symbolic.model.Model
    """
    import sympy

    from ..symbolic import Model
    return Model(
        "ab",
        unames=["u1", "u2"],
        parnames=["Da", "B", "beta"],
        f=lambda u, p: [-u.u1 + p.Da * (1 - u.u1) * sympy.exp(u.u2),
                        -u.u2 + p.Da * p.B * (1 - u.u1) * sympy.exp(u.u2) - p.beta * u.u2],
        start=[0, 0],
        defaults={"Da": 0.0, "B": 8.0, "beta": 3.0},
        doc="reaction A -> B in a CSTR (AUTO-07p demo ab), equilibria",
    )


#: the built-in problems this module defines (coathanger.problems.BUILTIN)
MODELS = {"ab": model}
