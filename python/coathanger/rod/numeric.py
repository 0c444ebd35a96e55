"""The rod model (coathanger.problems.rod) evaluated with numpy, vectorised over points.

Not a second definition: the sympy expressions of the model are lambdified,
so scipy cross-checks (solve_bvp, shooting) solve exactly the equations the
engine's generated Fortran solves. Parameters by name, defaults the model's.
"""

from __future__ import annotations

import threading

import numpy as np
import sympy

from ..problems import get_model

_CACHE = {}
_LOCK = threading.Lock()


def _functions(name):
    with _LOCK:     # threads of a sweep ask at once: lambdify once
        if name not in _CACHE:
            m = get_model(name)
            pars = [sym for _, sym in sorted(m.par_symbols)]
            f = sympy.lambdify(list(m.u) + pars, list(m.f), modules="numpy")
            bc = sympy.lambdify(list(m.u0) + list(m.u1) + pars, list(m.bc), modules="numpy")
            _CACHE[name] = (m, f, bc)
        return _CACHE[name]


def _stack(values, shape):
    return np.array([np.broadcast_to(np.asarray(v, dtype=float), shape) for v in values])


def rhs(u, problem="rod", **params):
    """u' = f(u) of the model, vectorised over points.

    Parameters
    ----------
    u : array_like, shape (ndim,) or (ndim, m)
        State(s) (ndim = 18 for the rod).
    problem : str, optional
        Built-in problem name.
    **params
        Parameters by name (B, omega, P, R, Gamma, ...); the others take the
        model's defaults.

    Returns
    -------
    ndarray, shape (ndim,) or (ndim, m)
    """
    m, f, _ = _functions(problem)
    u = np.asarray(u, dtype=float)
    return _stack(f(*u, *m.par_vector(**params)), u.shape[1:])


def boundary_residual(u0, u1, problem="rod", **params):
    """The model's boundary conditions at (u(0), u(1)).

    For ``rod`` the 18th condition is selected by ENDBC = 0, 1, 2.

    Parameters
    ----------
    u0, u1 : array_like, shape (ndim,) or (ndim, m)
        States at s = 0 and s = 1.
    problem : str, optional
        Built-in problem name.
    **params
        Parameters by name; the others take the model's defaults.

    Returns
    -------
    ndarray, shape (nbc,) or (nbc, m)
    """
    m, _, bc = _functions(problem)
    u0, u1 = np.asarray(u0, dtype=float), np.asarray(u1, dtype=float)
    return _stack(bc(*u0, *u1, *m.par_vector(**params)), u0.shape[1:])
