"""AUTO-07p demo ``bvp``: a nonlinear ODE eigenvalue problem (same numbering as demos/bvp).

    u1' = u2,   u2' = -(PAR(1) pi)^2 u1 + u1^2,
    u1(0) = u1(1) = 0,   int_0^1 (u1 - PAR(2)) ds = 0,

starting from u = 0, PAR(1) = PAR(2) = 0.  The trivial branch (ICP = [1, 2])
has branch points at PAR(1) = 1, 2, 3, ...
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
        "bvp",
        unames=["u1", "u2"],
        parnames=["lambda", "mean"],
        f=lambda u, p: [u.u2, -(p["lambda"] * sympy.pi) ** 2 * u.u1 + u.u1 ** 2],
        bc=lambda u0, u1, p: [u0.u1, u1.u1],
        ic=lambda u, p: [u.u1 - p.mean],
        start=[0, 0],
        defaults={"lambda": 0.0, "mean": 0.0},
        doc="nonlinear ODE eigenvalue problem (AUTO-07p demo bvp)",
    )


#: the built-in problems this module defines (coathanger.problems.BUILTIN)
MODELS = {"bvp": model}
