"""AUTO-07p demo ``lor``: the Lorenz equations (periodic orbits, IPS=2).

    f1 = PAR(3) (u2 - u1)
    f2 = PAR(1) u1 - u2 - u1 u3
    f3 = u1 u2 - PAR(2) u3

PAR(1) = r (the Rayleigh number), PAR(2) = b, PAR(3) = sigma, at AUTO's
values r = 280, b = 8/3, sigma = 10, where the demo starts its periodic
orbit from a data file (dat=, columns t, u1, u2, u3) and follows its period
doublings.  No boundary or integral conditions (NBC = NINT = 0).
"""

def model():
    """The Model of the problem (see the module's description).

    Returns
    -------
    coathanger.symbolic.model.Model
        'lor': the Lorenz equations in (x, y, z), parameters r, b, sigma at AUTO's
        start, u = 0.
    """
    from ..symbolic import Model
    return Model(
        "lor",
        unames=["x", "y", "z"],
        parnames=["r", "b", "sigma"],
        f=lambda u, p: [p.sigma * (u.y - u.x),
                        p.r * u.x - u.y - u.x * u.z,
                        u.x * u.y - p.b * u.z],
        start=[0, 0, 0],
        defaults={"r": 280.0, "b": 8.0 / 3.0, "sigma": 10.0},
        doc="the Lorenz equations (AUTO-07p demo lor), periodic orbits from a data file",
    )


#: AUTO's parameters of the demo's starting orbit (r, b, sigma).
START_PAR = (280.0, 8.0 / 3.0, 10.0)


def starting_orbit(npoints: int = 117, rtol: float = 1e-12):
    """The stable periodic orbit at AUTO's starting parameters, one period
    from the section z = 219 (crossed upwards), for the demo's data file:
    integrated (scipy's DOP853) onto the attractor, then closed by Newton's
    method on (x, y, T) with the section fixing z.

    Parameters
    ----------
    npoints : int
        Rows of the result (equally spaced in t, the last one the first's
        return).
    rtol : float
        The integrator's relative and absolute tolerance.

    Returns
    -------
    t : ndarray, shape (npoints,)
        0 .. T, T = 0.4345... the period.
    u : ndarray, shape (npoints, 3)
        (x, y, z) at those times.
    """
    import numpy as np
    from scipy.integrate import solve_ivp
    from scipy.optimize import fsolve

    r, b, sigma = START_PAR
    zc = 219.0

    def f(t, u):
        return [sigma * (u[1] - u[0]), r * u[0] - u[1] - u[0] * u[2], u[0] * u[1] - b * u[2]]

    def upward(t, u):
        return u[2] - zc
    upward.direction = 1
    # onto the attractor, then the first two upward crossings of the section
    onto = solve_ivp(f, (0.0, 20.0), [-4.0, -24.0, zc], rtol=1e-10, atol=1e-10, method="DOP853")
    cross = solve_ivp(f, (0.0, 2.0), onto.y[:, -1], rtol=rtol, atol=rtol, method="DOP853", events=upward)
    (t1, t2), x0 = cross.t_events[0][:2], cross.y_events[0][0]

    def gap(z):
        end = solve_ivp(f, (0.0, z[2]), [z[0], z[1], zc], rtol=rtol, atol=rtol, method="DOP853").y[:, -1]
        return end - [z[0], z[1], zc]
    x, y, period = fsolve(gap, [x0[0], x0[1], t2 - t1], xtol=1e-13)
    t = np.linspace(0.0, period, npoints)
    orbit = solve_ivp(f, (0.0, period), [x, y, zc], rtol=rtol, atol=rtol, method="DOP853", t_eval=t)
    return t, orbit.y.T.copy()


def write_starting_orbit(path, npoints: int = 117) -> None:
    """Write :func:`starting_orbit` as a data file (columns t, x, y, z; AUTO's
    ``dat=`` layout, as the demo's lor.dat), atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The file (replaced; written first to ``path + ".tmp"``).
    npoints : int
        Rows of the file.
    """
    import os
    t, u = starting_orbit(npoints)
    tmp = os.fspath(path) + ".tmp"
    with open(tmp, "w") as fh:
        for ti, ui in zip(t, u):
            fh.write(" ".join(f"{v: .16e}" for v in (ti, *ui)) + "\n")
    os.replace(tmp, path)


#: the built-in problems this module defines (coathanger.problems.BUILTIN)
MODELS = {"lor": model}
