"""Toy linearisations with exact spectra, for checking eigenvalue methods.

Base model ``toybase``: one state sigma = s (sigma' = 1, sigma(0) = 0), and the
parameters of both toys.  Its solution is the same for every parameter, so a
continuation in a parameter moves only the eigenvalue.

* :func:`beam`: pinned-pinned beam with rotary inertia P and Kelvin-Voigt
  damping eta, ``(1 + eta lam) w'''' - lam^2 P w'' + lam^2 w = 0`` as the
  first-order system E(lam) v' = L(lam) v with v = (w, w', w'', w''') and
  E = diag(1, 1, 1, 1 + eta lam) (lam-dependent E: damping enters like the
  rod's viscoelastic law).  With w = sin(k s), k = n pi:
  ``(1 + eta lam) k^4 + lam^2 (P k^2 + 1) = 0``.
* :func:`strings`: two strings in a frame rotating at Omega (Coriolis
  2 Omega, centrifugal Omega^2), damping gamma, stiffness ratio c2 of the
  second one: ``u_tt + 2 gamma u_t - 2 Omega v_t - Omega^2 u = u''``,
  ``v_tt + 2 gamma v_t + 2 Omega u_t - Omega^2 v = c2 v''``, fixed ends; v =
  (u, u', v, v') and E = diag(1, 1, 1, c2).  With sin(k s) in both:
  ``(lam^2 + 2 gamma lam - Omega^2 + k^2)(lam^2 + 2 gamma lam - Omega^2 + c2 k^2)
  + 4 Omega^2 lam^2 = 0``.  Undamped it is gyroscopic: lam = 0 at Omega = k
  (and sqrt(c2) k), divergence in between, restabilised above.

The exact eigenvalues below solve these characteristic polynomials (numpy
roots), independently of any BVP code.
"""

import numpy as np
import sympy

from ..symbolic import Linearisation, Model

PARNAMES = ["P", "eta", "Omega", "gamma", "c2"]
DEFAULTS = {"P": 0.01, "eta": 0.0, "Omega": 0.0, "gamma": 0.0, "c2": 2.0}


def base_model():
    """The base model ``toybase``: sigma = s on [0, 1], with both toys' parameters.

    Returns
    -------
    Model
        One state sigma (sigma' = 1, sigma(0) = 0), parameters
        :data:`PARNAMES` with :data:`DEFAULTS`.
    """
    return Model("toybase", unames=["sigma"], parnames=PARNAMES,
                 f=lambda u, p: [1], bc=lambda u0, u1, p: [u0.sigma],
                 start=lambda s, p: [s], defaults=DEFAULTS,
                 doc="sigma = s: a base state for toy linearisations")


def weight(u, p, nlin):
    """The measure weight of the toys' eigen-systems: exp(sigma) on components 0 and 2.

    Components 0 and 2 are u and v of the strings, w and w'' of the beam; the
    others get none. int exp(s) sin(n pi s) ds is never 0, whereas exp(s) on w
    and w' together would integrate (exp(s) w)' to 0.

    Parameters
    ----------
    u : state
        The base model's symbolic state (``u.sigma``).
    p : parameters
        Its symbolic parameters (unused).
    nlin : int
        The number of perturbation variables (4).

    Returns
    -------
    list of sympy.Expr
        nlin weights.
    """
    e = sympy.exp(u.sigma)
    return [e, 0, e, 0][:nlin]


def beam(base=None):
    """The pinned-pinned beam with rotary inertia P and Kelvin-Voigt damping eta.

    ``(1 + eta lam) w'''' - lam^2 P w'' + lam^2 w = 0`` as E(lam) v' = L(lam) v,
    v = (w, w', w'', w'''), E = diag(1, 1, 1, 1 + eta lam); w = w'' = 0 at both
    ends.

    Parameters
    ----------
    base : Model, optional
        The base model (default :func:`base_model`).

    Returns
    -------
    Linearisation
        ``toybeam``; its exact eigenvalues are :func:`beam_eigenvalues`.
    """
    m = base or base_model()
    P, eta = m.p.P, m.p.eta
    z = sympy.zeros(4, 4)
    L0 = sympy.Matrix([[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0]])
    L2 = z.copy()
    L2[3, 0], L2[3, 2] = -1, P
    E1 = z.copy()
    E1[3, 3] = eta
    Ba = sympy.Matrix([[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 0], [0, 0, 0, 0]])
    Bb = sympy.Matrix([[0, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0]])
    return Linearisation(m, ["w", "w1", "w2", "w3"], E=[sympy.eye(4), E1], L=[L0, z, L2],
                         Ba=[Ba], Bb=[Bb], name="toybeam",
                         doc="pinned beam, rotary inertia P, Kelvin-Voigt damping eta")


def strings(base=None):
    """Two strings in a frame rotating at Omega, damping gamma, stiffness ratio c2.

    ``u_tt + 2 gamma u_t - 2 Omega v_t - Omega^2 u = u''``,
    ``v_tt + 2 gamma v_t + 2 Omega u_t - Omega^2 v = c2 v''``, fixed ends, as
    E v' = L(lam) v with v = (u, u', v, v'), E = diag(1, 1, 1, c2).

    Parameters
    ----------
    base : Model, optional
        The base model (default :func:`base_model`).

    Returns
    -------
    Linearisation
        ``toystrings``; its exact eigenvalues are :func:`strings_eigenvalues`.
    """
    m = base or base_model()
    Om, g, c2 = m.p.Omega, m.p.gamma, m.p.c2
    # rows: u' = u1, u1' = (lam^2 + 2 g lam - Om^2) u - 2 Om lam v, v' = v1,
    #       c2 v1' = (lam^2 + 2 g lam - Om^2) v + 2 Om lam u
    L0 = sympy.Matrix([[0, 1, 0, 0], [-Om ** 2, 0, 0, 0], [0, 0, 0, 1], [0, 0, -Om ** 2, 0]])
    L1 = sympy.Matrix([[0, 0, 0, 0], [2 * g, 0, -2 * Om, 0], [0, 0, 0, 0], [2 * Om, 0, 2 * g, 0]])
    L2 = sympy.Matrix([[0, 0, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 1, 0]])
    E0 = sympy.diag(1, 1, 1, c2)
    Ba = sympy.Matrix([[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 0], [0, 0, 0, 0]])
    Bb = sympy.Matrix([[0, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0]])
    return Linearisation(m, ["u", "u1", "v", "v1"], E=[E0], L=[L0, L1, L2],
                         Ba=[Ba], Bb=[Bb], name="toystrings",
                         doc="two strings in a rotating frame (Coriolis, centrifugal), damping")


def beam_eigenvalues(n, P=0.01, eta=0.0):
    """The exact eigenvalues of the beam's mode n.

    The two roots lam of (1 + eta lam) k^4 + lam^2 (P k^2 + 1) = 0, k = n pi.

    Parameters
    ----------
    n : int
        The mode, >= 1.
    P : float, optional
        The rotary inertia.
    eta : float, optional
        The Kelvin-Voigt damping.

    Returns
    -------
    ndarray, shape (2,), complex (or real)
        The roots (numpy's ``roots``).
    """
    k = n * np.pi
    return np.roots([P * k ** 2 + 1.0, eta * k ** 4, k ** 4])


def strings_eigenvalues(n, Omega=0.0, gamma=0.0, c2=2.0):
    """The exact eigenvalues of the strings' mode n.

    The four roots lam of
    ``(q + k^2)(q + c2 k^2) + 4 Omega^2 lam^2 = 0``, q = lam^2 + 2 gamma lam -
    Omega^2, k = n pi.

    Parameters
    ----------
    n : int
        The mode, >= 1.
    Omega : float, optional
        The rotation rate.
    gamma : float, optional
        The damping.
    c2 : float, optional
        The second string's stiffness ratio.

    Returns
    -------
    ndarray, shape (4,), complex (or real)
        The roots.
    """
    k2 = (n * np.pi) ** 2
    q = np.poly1d([1.0, 2.0 * gamma, -Omega ** 2])   # lam^2 + 2 gamma lam - Omega^2
    poly = (q + k2) * (q + c2 * k2) + np.poly1d([4.0 * Omega ** 2, 0.0, 0.0])
    return poly.roots
