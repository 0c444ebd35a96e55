"""A taut string whirling at rate Omega: a built-in test of the spectrum (exact eigenvalues).

The base problem only carries the arc length (x' = 1, x(0) = 0: x = s);
the linearisation is the gyroscopic string with a destabilising stiffness
mu, transverse displacements (p, q) in the rotating frame::

    p'' = lambda^2 p - 2 Omega lambda q - mu p
    q'' = lambda^2 q + 2 Omega lambda p - mu q,     p = q = 0 at s = 0, 1,

as a first-order system in (p, p', q, q').  With z = p +- i q and
z = sin(n pi s) the eigenvalues are the roots of
lambda^2 +- 2 i Omega lambda + n^2 pi^2 - mu = 0 (:func:`exact_eigenvalues`).
Undamped and gyroscopic: the spectrum is symmetric under lambda -> -conj(lambda);
mu > Omega^2 + pi^2 makes the first pair complex (unstable).
"""

import numpy as np

# sympy is imported where a model is built, not here (coathanger.problems).


def model():
    """The base problem: the arc length only (x' = 1, x(0) = 0).

    Returns
    -------
    coathanger.symbolic.model.Model
    """
    from ..symbolic import Model
    return Model(
        "gyrostring",
        unames=["x"],
        parnames=["Omega", "mu"],
        f=lambda u, p: [1],
        bc=lambda u0, u1, p: [u0.x],
        start=lambda s, p: [s],
        defaults={"Omega": 0.0, "mu": 0.0},
        doc="arc length only; its linearisation is a whirling string (spectrum tests)",
    )


def linearisation(m):
    """The whirling string's E v' = L(lambda) v with Dirichlet ends (see the module's description).

    Parameters
    ----------
    m : coathanger.symbolic.model.Model
        The base problem (:func:`model`).

    Returns
    -------
    coathanger.symbolic.linear.Linearisation
        Components p, p', q, q'.
    """
    import sympy

    from ..symbolic import Linearisation
    W, mu = m.p.Omega, m.p.mu
    Z = sympy.zeros(4, 4)
    L0 = sympy.Matrix([[0, 1, 0, 0], [-mu, 0, 0, 0], [0, 0, 0, 1], [0, 0, -mu, 0]])
    L1 = sympy.Matrix([[0, 0, 0, 0], [0, 0, -2 * W, 0], [0, 0, 0, 0], [2 * W, 0, 0, 0]])
    L2 = sympy.Matrix([[0, 0, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 1, 0]])
    Ba = sympy.Matrix([[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 0], [0, 0, 0, 0]])
    Bb = sympy.Matrix([[0, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0]])
    return Linearisation(m, ["p", "dp", "q", "dq"], E=[sympy.eye(4)], L=[L0, L1, L2],
                         Ba=[Ba], Bb=[Bb], doc="whirling string, Dirichlet ends")


def exact_eigenvalues(Omega, mu, nmax):
    """All eigenvalues for modes n = 1..nmax, from the quadratic.

    Parameters
    ----------
    Omega : float
        Whirling rate.
    mu : float
        Destabilising stiffness.
    nmax : int
        Number of modes.

    Returns
    -------
    ndarray, shape (4 nmax,)
        Complex; for each mode the two roots of each sign of +- 2 i Omega lambda.
    """
    out = []
    for n in range(1, nmax + 1):
        k2 = (n * np.pi) ** 2
        for sgn in (1.0, -1.0):
            # lambda^2 + 2 i sgn Omega lambda + (k2 - mu) = 0
            disc = np.sqrt(complex(-(Omega ** 2) - (k2 - mu)))
            out += [-1j * sgn * Omega + disc, -1j * sgn * Omega - disc]
    return np.array(out)


#: the built-in problems this module defines (coathanger.problems.BUILTIN) and their
#: linearisations (coathanger.problems.LINEARISATIONS)
MODELS = {"gyrostring": model}
LINEARISATIONS = {"gyrostring": linearisation}
