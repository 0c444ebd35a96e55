"""The damped string w_tt + c w_t = w_ss, w(0) = w(1) = 0: a PDE with exact solutions for the time stepper.

One implicit-midpoint step (coathanger.dynamics) as a BVP in s. With W, V
the midpoint values of w and v = w_t, the midpoint rule
w(t+dt) - w(t) = dt V and v(t+dt) - v(t) = dt (W_ss - c V) give

    W' = Q,   Q' = 2 (V - v_old) / dt + c V,   V = 2 (W - w_old) / dt,

w_old, v_old the data (w and v at t); the data at t + dt are 2W - w_old and
2V - v_old.
"""

from __future__ import annotations

import numpy as np

__all__ = ["step_model", "standing_wave"]


def step_model():
    """The step model (states W, Q; data w_old, v_old; parameters dt, c).

    Returns
    -------
    coathanger.symbolic.model.Model
        ``wave_step``: the module's equations, W = 0 at s = 0 and s = 1,
        the data's update; defaults dt = 0.01, c = 0.
    """
    from ..symbolic.model import Model

    def velocity(u, p, d):
        return 2 * (u.W - d.w_old) / p.dt

    def f(u, p, d):
        V = velocity(u, p, d)
        return [u.Q, 2 * (V - d.v_old) / p.dt + p.c * V]

    def update(u, p, d):
        return [2 * u.W - d.w_old, 2 * velocity(u, p, d) - d.v_old]

    return Model("wave_step", unames=["W", "Q"], datanames=["w_old", "v_old"], parnames=["dt", "c"],
                 f=f, bc=lambda u0, u1, p, d0, d1: [u0.W, u1.W], update=update,
                 defaults={"dt": 0.01, "c": 0.0},
                 doc="one implicit midpoint step of the damped string w_tt + c w_t = w_ss")


def standing_wave(s, t, c=0.0, mode=1):
    """The exact standing wave with w_t(s, 0) = 0.

    w = exp(-c t / 2) sin(k s) (cos(W t) + c / (2 W) sin(W t)),  k = mode pi,
    W = sqrt(k^2 - c^2 / 4) (c < 2k: underdamped).

    Parameters
    ----------
    s : array_like, any shape
        Points in [0, 1].
    t : float
        The time.
    c : float
        The damping, 0 <= c < 2 k (c >= 2 k gives nan).
    mode : int
        The mode number (k = mode pi).

    Returns
    -------
    w, w_s, w_t : ndarray, shape of ``s``
        The displacement and its derivatives in s and t at ``(s, t)``.
    """
    k = mode * np.pi
    om = np.sqrt(k * k - c * c / 4)
    e = np.exp(-c * t / 2)
    a = e * (np.cos(om * t) + c / (2 * om) * np.sin(om * t))
    # d/dt of a: -e (k^2 / W) sin(W t)
    adot = -e * (k * k / om) * np.sin(om * t)
    s = np.asarray(s, dtype=float)
    return a * np.sin(k * s), a * k * np.cos(k * s), adot * np.sin(k * s)
