"""A linear BVP with a known smooth, non-polynomial exact solution.

For convergence-order tests.  With the third state u3 = s (u3' = 1, u3(0) = 0)
the system is autonomous::

    u1' = u2
    u2' = u1 + PAR(1) * g(u3),   g(s) = e^s (2 pi cos(pi s) - pi^2 sin(pi s))
    u3' = 1
    u1(0) = 0,  u1(1) = 0,  u3(0) = 0        (NBC = NDIM = 3, NINT = 0)

Exact solution (unique: u'' - u has no nontrivial Dirichlet solution)::

    u1 = a e^s sin(pi s),   u2 = a e^s (sin(pi s) + pi cos(pi s)),   u3 = s,

with a = PAR(1).  PAR(1) enters linearly, so a continuation in PAR(1) is a
straight line through exact solutions.  The starting solution is the exact
solution at the starting PAR(1) (default 0).
"""

import numpy as np

# sympy is imported where a model is built, not here (coathanger.problems).


def _g(s):
    import sympy
    pi = sympy.pi
    return sympy.exp(s) * (2 * pi * sympy.cos(pi * s) - pi ** 2 * sympy.sin(pi * s))


def exact(s, par):
    """The exact solution (see the module's description).

    Parameters
    ----------
    s : float or array_like, shape (m,)
        Points in [0, 1].
    par : array_like
        The parameter vector (PAR(1) = par[0]).

    Returns
    -------
    ndarray, shape (m, 3)
    """
    s = np.atleast_1d(np.asarray(s, dtype=float))
    a = float(np.atleast_1d(par)[0])
    es, sn, cs = np.exp(s), np.sin(np.pi * s), np.cos(np.pi * s)
    return np.column_stack([a * es * sn, a * es * (sn + np.pi * cs), s])


def model():
    """The Model of the problem (see the module's description).

    Returns
    -------
    coathanger.symbolic.model.Model
    """
    import sympy

    from ..symbolic import Model
    pi = sympy.pi
    return Model(
        "lin",
        unames=["u1", "u2", "u3"],
        parnames=["a"],
        f=lambda u, p: [u.u2, u.u1 + p.a * _g(u.u3), 1],
        bc=lambda u0, u1, p: [u0.u1, u1.u1, u0.u3],
        start=lambda s, p: [p.a * sympy.exp(s) * sympy.sin(pi * s),
                            p.a * sympy.exp(s) * (sympy.sin(pi * s) + pi * sympy.cos(pi * s)),
                            s],
        defaults={"a": 0.0},
        doc="linear BVP with exact solution u1 = PAR(1) exp(s) sin(pi s)",
        measures={"u1_mid": lambda sol: float(np.interp(0.5, sol.t, sol.u[:, 0]))},
    )


#: the built-in problems this module defines (coathanger.problems.BUILTIN)
MODELS = {"lin": model}
