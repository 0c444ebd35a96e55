"""A model's linearisation about its solutions, as a polynomial eigenvalue problem.

About a solution u(s) of a :class:`~coathanger.symbolic.Model`, perturbations
v(s) e^{lambda t} (nlin components) satisfy::

    E(lambda) v'(s) = L(lambda) v(s),                       s in [0, 1]
    Ba(lambda) v(0) + Bb(lambda) v(1) = 0                    (nlin - nq rows)
    int_0^1 Q(lambda) v ds = 0                               (nq rows)

with every matrix a polynomial in lambda of degree at most 2::

    E(lambda) = E[0] + lambda E[1] + lambda**2 E[2]   (and so L, Ba, Bb, Q)

E[k], L[k], Q[k] are sympy matrices in the base model's state symbols
``model.u`` and parameters ``model.p``; Ba[k] in ``model.u0`` and ``model.p``;
Bb[k] in ``model.u1`` and ``model.p``.  Missing degrees are zero matrices.
E(lambda) must be regular for the lambda of interest (E[0] is usually the
identity).  This is the contract between a problem's linearisation (for the
rod: :mod:`coathanger.rod.linearisation`) and the engine's spectrum and
extended eigenvalue systems: nothing else about a problem reaches them.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy

__all__ = ["Linearisation", "MAX_DEGREE"]

#: highest power of lambda a linearisation may contain
MAX_DEGREE = 2


def _coefficients(model_name, what, mats, rows, cols, allowed):
    """Normalise one polynomial coefficient list to MAX_DEGREE+1 sympy matrices."""
    if mats is None:
        mats = []
    if isinstance(mats, (sympy.MatrixBase,)) or not isinstance(mats, Sequence):
        raise ValueError(f"linearisation of {model_name!r}: {what} must be a list of matrices "
                         f"(coefficients of lambda**0, lambda**1, ...)")
    if len(mats) > MAX_DEGREE + 1:
        raise ValueError(f"linearisation of {model_name!r}: {what} has {len(mats)} coefficients; "
                         f"at most degree {MAX_DEGREE} in lambda is supported")
    out = []
    for k in range(MAX_DEGREE + 1):
        m = mats[k] if k < len(mats) and mats[k] is not None else sympy.zeros(rows, cols)
        m = sympy.Matrix(m)
        if m.shape != (rows, cols):
            raise ValueError(f"linearisation of {model_name!r}: {what}[{k}] is {m.shape[0]}x{m.shape[1]}, "
                             f"expected {rows}x{cols}")
        free = m.free_symbols - allowed
        if free:
            names = ", ".join(sorted(str(x) for x in free))
            raise ValueError(f"linearisation of {model_name!r}: {what}[{k}] uses symbols that are "
                             f"not allowed there: {names}")
        if any(e.has(sympy.I) or e.has(sympy.zoo) or e.has(sympy.nan) for e in m):
            raise ValueError(f"linearisation of {model_name!r}: {what}[{k}] is not real "
                             "(contains I, zoo or nan)")
        out.append(m)
    return tuple(out)


class Linearisation:
    """E(lambda) v' = L(lambda) v with boundary and integral conditions (module docstring).

    Parameters
    ----------
    model : Model
        The base problem whose solutions are linearised about.
    vnames : list of str
        Names of the perturbation components (nlin of them).
    E, L : list of nlin x nlin matrices, degrees 0.. (at most 2)
    Ba, Bb : list of (nlin - nq) x nlin matrices
    Q : list of nq x nlin matrices (optional; nq = 0 by default)
    name : str
        Name of the generated routines (default ``model.name``).
    doc : str
        One-line description.
    """

    def __init__(self, model, vnames, E, L, Ba, Bb, Q=None, name=None, doc=""):
        self.model = model
        self.vnames = tuple(vnames)
        self.nlin = len(self.vnames)
        if self.nlin == 0:
            raise ValueError(f"linearisation of {model.name!r}: no perturbation components")
        if len(set(self.vnames)) != self.nlin:
            raise ValueError(f"linearisation of {model.name!r}: repeated names in vnames")
        self.name = name or model.name
        if name is not None:
            from .model import MAX_MODEL_NAME, FORTRAN_NAME
            if not isinstance(name, str) or not FORTRAN_NAME.match(name) or len(name) > MAX_MODEL_NAME:
                raise ValueError(f"linearisation name {name!r}: a Fortran identifier of at most "
                                 f"{MAX_MODEL_NAME} characters (letter first, then letters, digits or _)")
        self.doc = doc
        n = self.nlin
        pars = set(model.p)
        inner = set(model.u) | pars
        q0 = [] if Q is None else Q
        nq = sympy.Matrix(q0[0]).shape[0] if len(q0) else 0
        self.nq = nq
        self.nbc = n - nq
        self.E = _coefficients(model.name, "E", E, n, n, inner)
        self.L = _coefficients(model.name, "L", L, n, n, inner)
        self.Ba = _coefficients(model.name, "Ba", Ba, self.nbc, n, set(model.u0) | pars)
        self.Bb = _coefficients(model.name, "Bb", Bb, self.nbc, n, set(model.u1) | pars)
        self.Q = _coefficients(model.name, "Q", q0, nq, n, inner)
        self.degree = max((k for k in range(MAX_DEGREE + 1)
                           if any(not m[k].is_zero_matrix for m in (self.E, self.L, self.Ba, self.Bb, self.Q))),
                          default=0)

    def __repr__(self):
        return (f"Linearisation({self.name!r}, nlin={self.nlin}, nbc={self.nbc}, nq={self.nq}, "
                f"degree={self.degree})")
