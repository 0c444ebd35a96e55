r"""ODE models for the periodic-orbit reference (test-only): f(u, p), jac(u, p).

Closed-form models
------------------
hopf: x' = mu x - w y - x r^2, y' = w x + mu y - y r^2 (p = [mu, w]).
    For mu > 0 the orbit r = sqrt(mu), T = 2 pi / w; the radial equation
    r' = mu r - r^3 decouples, so the nontrivial multiplier is
    exp(T d/dr (mu r - r^3)) = exp(-2 mu T).

bautin: r' = r (mu + 2 r^2 - r^4), theta' = w + c r^2 (p = [mu, w, c]).
    Orbits where mu + 2 rho - rho^2 = 0, rho = r^2 = 1 +- sqrt(1 + mu);
    the two meet in a fold of cycles at mu = -1, rho = 1, T = 2 pi / (w +
    c). The radial equation decouples from theta, so the nontrivial
    multiplier is exp(T g'(r)), g'(r) = mu + 6 rho - 5 rho^2 = 4 rho (1 -
    rho) on an orbit, T = 2 pi / (w + c rho). Hopf at mu = 0 (subcritical).

hopf_stiff: the hopf model in (x, y) and two decoupled linear directions
    z' = -a z, v' = b v (p = [mu, w, a, b]), seen through a fixed
    non-orthogonal change of variables u = S (x, y, z, v). Multipliers 1,
    exp(-2 mu T), exp(-a T), exp(b T) exactly.

AUTO-07p demos (equations as in its demos ab, lor, tor)
-------------------------------------------------------
ab: the A -> B reaction, p = [p1, p2, p3]:
    u1' = -u1 + p1 (1 - u1) e^{u2},
    u2' = -u2 + p1 p2 (1 - u1) e^{u2} - p3 u2.
lor: Lorenz, p = [rho, b, sigma] (AUTO's PAR(1..3)):
    x' = sigma (y - x), y' = rho x - y - x z, z' = x y - b z.
tor: an electronic oscillator, p = [nu, beta, gamma, r, a3, b3]:
    x' = (-(beta + nu) x + beta y - a3 x^3 + b3 (y - x)^3) / r,
    y' = beta x - (beta + gamma) y - z - b3 (y - x)^3,   z' = y.
"""

import numpy as np


def hopf_f(u, p):
    mu, w = p[0], p[1]
    x, y = u
    r2 = x * x + y * y
    return np.array([mu * x - w * y - x * r2, w * x + mu * y - y * r2])


def hopf_jac(u, p):
    mu, w = p[0], p[1]
    x, y = u
    r2 = x * x + y * y
    return np.array([[mu - r2 - 2 * x * x, -w - 2 * x * y],
                     [w - 2 * x * y, mu - r2 - 2 * y * y]])


def _bautin_parts(u, p):
    """x, y, rho = r^2, h = mu + 2 rho - rho^2, the angular speed, c."""
    x, y = u
    rho = x * x + y * y
    return x, y, rho, p[0] + 2 * rho - rho * rho, p[1] + p[2] * rho, p[2]


def bautin_f(u, p):
    x, y, _, h, om, _ = _bautin_parts(u, p)
    return np.array([x * h - om * y, y * h + om * x])


def bautin_jac(u, p):
    x, y, rho, h, om, c = _bautin_parts(u, p)
    dh = 2 - 2 * rho  # dh/drho
    return np.array([[h + 2 * x * x * dh - 2 * c * x * y, x * 2 * y * dh - om - 2 * c * y * y],
                     [y * 2 * x * dh + om + 2 * c * x * x, h + 2 * y * y * dh + 2 * c * x * y]])


def bautin_orbit(mu, w, c, outer):
    """Closed form: rho = r^2, period, nontrivial multiplier of the bautin orbit."""
    rho = 1 + np.sqrt(1 + mu) if outer else 1 - np.sqrt(1 + mu)
    T = 2 * np.pi / (w + c * rho)
    return rho, T, np.exp(4 * rho * (1 - rho) * T)


STIFF_S = np.array([[1.0, 0.3, -0.2, 0.5],
                    [-0.4, 1.0, 0.6, 0.1],
                    [0.2, -0.5, 1.0, 0.3],
                    [0.1, 0.7, -0.3, 1.0]])
_STIFF_SINV = np.linalg.inv(STIFF_S)


def hopf_stiff_f(u, p):
    q = _STIFF_SINV @ u
    g = np.concatenate([hopf_f(q[:2], p), [-p[2] * q[2], p[3] * q[3]]])
    return STIFF_S @ g


def hopf_stiff_jac(u, p):
    q = _STIFF_SINV @ u
    j = np.zeros((4, 4))
    j[:2, :2] = hopf_jac(q[:2], p)
    j[2, 2], j[3, 3] = -p[2], p[3]
    return STIFF_S @ j @ _STIFF_SINV


def ab_f(u, p):
    u1, u2 = u
    e = np.exp(u2)
    return np.array([-u1 + p[0] * (1 - u1) * e,
                     -u2 + p[0] * p[1] * (1 - u1) * e - p[2] * u2])


def ab_jac(u, p):
    u1, u2 = u
    e = np.exp(u2)
    return np.array([[-1 - p[0] * e, p[0] * (1 - u1) * e],
                     [-p[0] * p[1] * e, -1 + p[0] * p[1] * (1 - u1) * e - p[2]]])


def lor_f(u, p):
    x, y, z = u
    rho, b, sigma = p[0], p[1], p[2]
    return np.array([sigma * (y - x), rho * x - y - x * z, x * y - b * z])


def lor_jac(u, p):
    x, y, z = u
    rho, b, sigma = p[0], p[1], p[2]
    return np.array([[-sigma, sigma, 0.0], [rho - z, -1.0, -x], [y, x, -b]])


def tor_f(u, p):
    nu, be, ga, r, a3, b3 = p[:6]
    x, y, z = u
    d3 = b3 * (y - x) ** 3
    return np.array([(-(be + nu) * x + be * y - a3 * x ** 3 + d3) / r,
                     be * x - (be + ga) * y - z - d3, y])


def tor_jac(u, p):
    nu, be, ga, r, a3, b3 = p[:6]
    x, y, z = u
    d2 = 3 * b3 * (y - x) ** 2
    return np.array([[(-(be + nu) - 3 * a3 * x * x - d2) / r, (be + d2) / r, 0.0],
                     [be + d2, -(be + ga) - d2, -1.0],
                     [0.0, 1.0, 0.0]])
