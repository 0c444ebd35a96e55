"""AUTO-07p demo ``exp``: Bratu's equation (same equations and numbering as demos/exp).

    u1' = u2,   u2' = -PAR(1) exp(u1),   u1(0) = u1(1) = 0,

starting from u = 0 at PAR(1) = 0.  Names as in AUTO's ``c.exp``:
unames {1: 'u', 2: 'v'}, parnames {1: 'lambda'}.  The branch has a fold at
PAR(1) = 3.513830719125161.
"""

# sympy is imported where a model is built, not here (coathanger.problems).

#: PAR(1) at the fold of the solution branch (AUTO-07p demo exp)
FOLD_LAMBDA = 3.513830719125161


def model():
    """The Model of the problem (see the module's description).

    Returns
    -------
    coathanger.symbolic.model.Model
    """
    import sympy

    from ..symbolic import Model
    return Model(
        "exp",
        unames=["u", "v"],
        parnames=["lambda"],
        f=lambda u, p: [u.v, -p["lambda"] * sympy.exp(u.u)],
        bc=lambda u0, u1, p: [u0.u, u1.u],
        start=[0, 0],
        defaults={"lambda": 0.0},
        doc="Bratu's equation (AUTO-07p demo exp)",
        measures={"max_u": lambda sol: float(abs(sol.u[:, 0]).max())},
    )


#: the built-in problems this module defines (coathanger.problems.BUILTIN)
MODELS = {"exp": model}
