"""The quasi-stationary whirling conducting rod (shared/notes/rod-model.md).

18 states, in this order::

    x, y, z, F1, F2, F3, M1, M2, M3, d11, d12, d13, d21, d22, d23, d31, d32, d33

(position in the rotating frame; force and moment in director components;
director components in {e1, e2, e3}).  Parameters (slot: name = default)::

    1: B = 0, 2: omega = 0, 3: T = 0, 4: chi = 0, 5: P = 0.001, 6: R = 1,
    7: Gamma = 1/1.3, 8: ENDBC = 0, 9: damping = 0, 10: LINBC = -1

damping (the paper's viscoelastic gamma; Fortran names are case-blind, so
not "gamma" beside "Gamma") and LINBC (the linearisation's last end
condition: negative = as ENDBC, else 0, 1, 2 as ENDBC's, 3 the centring
condition linearised in M1 instead of the curvature) do not enter the
statics; they are read by the linearisation (coathanger.rod.linearisation).

Curvatures: k1 = M1, k2 = M2/R, k3 = 2 M3/(Gamma (1+R)).  Lab-frame force and
moment: F = F1 d1 + F2 d2 + F3 d3, M = M1 d1 + M2 d2 + M3 d3.

Boundary conditions (problem ``rod``, NBC = 18, NINT = 0), with
v0 = (sin chi, cos chi, 0) and v1 = e2, in this order:

 s = 0:  1 d1.v0 = 0        2 d3.v0 = 0        3 M.v0 = 0       4 F.v0 = 0
         5 F.e3 - T = 0     6 x.(v0 x e3) = x cos chi - y sin chi = 0
         7-9 |d1|^2-1, |d2|^2-1, |d3|^2-1      10-12 d1.d2, d1.d3, d2.d3
 s = 1: 13 d12 = 0         14 d32 = 0         15 M.e2 = 0      16 x = 0
        17 z - 1 = 0        18 selected by PAR(8) = ENDBC:
             ENDBC = 0: y(1) = 0                        (straight branch)
             ENDBC = 1: k1 y - (1 - d33^2) = 0           (centring, no division)
             ENDBC = 2: F.e2 = 0                         (sliding)
        (thresholds 0.5 and 1.5; generated as nested Fortran ``merge``: for
        each fixed ENDBC the condition and its Jacobian are smooth in u.)

Problem ``rod_int`` (NBC = 17, NINT = 1): conditions 1-17 and the integral
condition int_0^1 y ds = 0 instead of the 18th (regular on the straight rod,
satisfied exactly by the centred helices).  ENDBC is kept as an unused slot so
that constants files interchange.

Starting solution: the straight twisted rod, exact for every B, omega, T, chi,
P, R, Gamma::

    x = y = 0, z = s, F = T e3 (F1 = F2 = 0, F3 = T), M1 = M2 = 0,
    M3 = Gamma (1+R) chi / 2  (twist k3 = chi),
    d1 = (cos phi, sin phi, 0), d2 = (-sin phi, cos phi, 0), d3 = e3,
    phi(s) = chi (s - 1)

(phi(0) = -chi makes d1.v0 = sin(phi + chi) = 0; phi(1) = 0 gives d12 = 0).
"""

import numpy as np

# sympy is imported where expressions are built, not here: running the
# built-in rod needs none (coathanger.problems).

UNAMES = ["x", "y", "z", "F1", "F2", "F3", "M1", "M2", "M3",
          "d11", "d12", "d13", "d21", "d22", "d23", "d31", "d32", "d33"]
PARNAMES = ["B", "omega", "T", "chi", "P", "R", "Gamma", "ENDBC", "damping", "LINBC"]
DEFAULTS = {"B": 0.0, "omega": 0.0, "T": 0.0, "chi": 0.0, "P": 0.001, "R": 1.0,
            "Gamma": 1.0 / 1.3, "ENDBC": 0.0, "damping": 0.0, "LINBC": -1.0}

#: ENDBC values selecting the 18th boundary condition of ``rod``
ENDBC_PIN, ENDBC_CENTRE, ENDBC_SLIDE = 0, 1, 2



def frame(u):
    """The directors d1, d2, d3 as column vectors of their e-frame components.

    Parameters
    ----------
    u : SymbolSet
        The state symbols (``u.d11`` ... ``u.d33``).

    Returns
    -------
    tuple of 3 sympy.Matrix, shape (3, 1)
    """
    import sympy
    d1 = sympy.Matrix([u.d11, u.d12, u.d13])
    d2 = sympy.Matrix([u.d21, u.d22, u.d23])
    d3 = sympy.Matrix([u.d31, u.d32, u.d33])
    return d1, d2, d3


def stiffnesses(p):
    """Bending and torsional stiffnesses K: M_i = K_i kappa_i (statics).

    Parameters
    ----------
    p : SymbolSet
        The parameters by name.

    Returns
    -------
    K1, K2, K3 : sympy.Expr
        1, R and Gamma (1 + R) / 2.
    """
    import sympy
    return sympy.Integer(1), p.R, p.Gamma * (1 + p.R) / 2


def curvatures(u, p):
    """The curvatures of the director frame from the statics constitutive law.

    Parameters
    ----------
    u : SymbolSet
        The state symbols (``u.M1``, ``u.M2``, ``u.M3``: the moments).
    p : SymbolSet
        The parameter symbols.

    Returns
    -------
    tuple of 3 sympy.Expr
        (k1, k2, k3) = (M1/K1, M2/K2, M3/K3), the stiffnesses of :func:`stiffnesses`.
    """
    K1, K2, K3 = stiffnesses(p)
    return u.M1 / K1, u.M2 / K2, u.M3 / K3


def rhs(u, p, k=None):
    """Right-hand side of the quasi-stationary rod equations (rod-model.md).

    Parameters
    ----------
    u : SymbolSet
        The states by name (``u.x``, ``u.F1``, ...).
    p : SymbolSet
        The parameters by name (``p.B``, ``p.R``, ...).
    k : (sympy.Expr, sympy.Expr, sympy.Expr), optional
        The curvatures (k1, k2, k3) of the director frame, default the statics
        constitutive law; the linearisation passes the dynamic curvatures (with
        damping, kappa and M/K differ).

    Returns
    -------
    list of sympy.Expr, length 18
        u' in the order of :data:`UNAMES`.
    """
    k1, k2, k3 = curvatures(u, p) if k is None else k
    B, w2, P, R = p.B, p.omega ** 2, p.P, p.R
    x, y = u.x, u.y
    F1, F2, F3, M1, M2, M3 = u.F1, u.F2, u.F3, u.M1, u.M2, u.M3
    d11, d12, d13, d21, d22, d23, d31, d32, d33 = (u.d11, u.d12, u.d13, u.d21, u.d22, u.d23,
                                                   u.d31, u.d32, u.d33)
    d1, d2, d3 = frame(u)
    dd1 = k3 * d2 - k2 * d3
    dd2 = k1 * d3 - k3 * d1
    dd3 = k2 * d1 - k1 * d2
    return [
        d31, d32, d33,
        F2 * k3 - F3 * k2 - B * (d32 * d11 - d31 * d12) - w2 * (x * d11 + y * d12),
        F3 * k1 - F1 * k3 - B * (d32 * d21 - d31 * d22) - w2 * (x * d21 + y * d22),
        F1 * k2 - F2 * k1 - w2 * (x * d31 + y * d32),
        k3 * M2 - k2 * M3 + F2 + P * w2 * d23 * (d22 * d11 - d21 * d12),
        -k3 * M1 + k1 * M3 - F1 + P * R * w2 * d13 * (d21 * d12 - d11 * d22),
        k2 * M1 - k1 * M2 + P * R * w2 * d13 * (d12 * d31 - d11 * d32)
        + P * w2 * d23 * (d22 * d31 - d21 * d32),
        *dd1, *dd2, *dd3,
    ]


def common_bcs(u0, u1, p):
    """The 17 boundary conditions shared by ``rod`` and ``rod_int``.

    Parameters
    ----------
    u0, u1 : SymbolSet
        The state symbols at s = 0 and s = 1.
    p : SymbolSet
        The parameter symbols.

    Returns
    -------
    list of sympy.Expr, length 17
        Residuals, zero when the conditions hold.
    """
    import sympy
    chi, T = p.chi, p.T
    v0 = sympy.Matrix([sympy.sin(chi), sympy.cos(chi), 0])
    e2 = sympy.Matrix([0, 1, 0])
    e3 = sympy.Matrix([0, 0, 1])
    a1, a2, a3 = frame(u0)
    b1, b2, b3 = frame(u1)
    F0 = u0.F1 * a1 + u0.F2 * a2 + u0.F3 * a3
    M0 = u0.M1 * a1 + u0.M2 * a2 + u0.M3 * a3
    M1 = u1.M1 * b1 + u1.M2 * b2 + u1.M3 * b3
    X0 = sympy.Matrix([u0.x, u0.y, u0.z])
    return [
        a1.dot(v0), a3.dot(v0), M0.dot(v0), F0.dot(v0), F0.dot(e3) - T,
        X0.dot(v0.cross(e3)),
        a1.dot(a1) - 1, a2.dot(a2) - 1, a3.dot(a3) - 1,
        a1.dot(a2), a1.dot(a3), a2.dot(a3),
        u1.d12, u1.d32, M1.dot(e2), u1.x, u1.z - 1,
    ]


def end_condition(u1, p, endbc, k1=None):
    """The three forms of the 18th condition at s = 1.

    Parameters
    ----------
    u1 : SymbolSet
        The states at s = 1.
    p : SymbolSet
        The parameters.
    endbc : {0, 1, 2}
        y(1) = 0, the centring k1 y - (1 - d33^2) = 0, or the sliding F.e2 = 0.
    k1 : sympy.Expr, optional
        The curvature about d1 in the centring form (eq:radius), default the
        statics law k1 = M1; the linearisation passes the dynamic curvature.

    Returns
    -------
    sympy.Expr
    """
    if k1 is None:
        k1 = curvatures(u1, p)[0]
    b1, b2, b3 = frame(u1)
    F1 = u1.F1 * b1 + u1.F2 * b2 + u1.F3 * b3
    return [u1.y, k1 * u1.y - (1 - u1.d33 ** 2), F1[1]][endbc]


def bcs(u0, u1, p):
    """The 18 boundary conditions of ``rod``, the last selected by ENDBC.

    Parameters
    ----------
    u0, u1 : SymbolSet
        The states at s = 0 and s = 1.
    p : SymbolSet
        The parameters.

    Returns
    -------
    list of sympy.Expr, length 18
    """
    import sympy
    half, three_halves = sympy.Rational(1, 2), sympy.Rational(3, 2)
    sel = sympy.Piecewise(
        (end_condition(u1, p, 0), p.ENDBC < half),
        (end_condition(u1, p, 1), p.ENDBC < three_halves),
        (end_condition(u1, p, 2), True),
    )
    return common_bcs(u0, u1, p) + [sel]


def centring_integrand(u, p):
    """Integrand of ``rod_int``'s centring condition int_0^1 y ds = 0.

    Parameters
    ----------
    u : SymbolSet
        The states by name (``u.x``, ``u.F1``, ...).
    p : SymbolSet
        The parameters by name (``p.B``, ``p.R``, ...).

    Returns
    -------
    list of sympy.Expr, length 1
    """
    return [u.y]


def straight_rod(s, p):
    """The straight twisted rod, symbolically: the starting solution.

    Parameters
    ----------
    s : sympy.Symbol
        Arclength.
    p : SymbolSet
        The parameters.

    Returns
    -------
    list of sympy.Expr, length 18
    """
    import sympy
    phi = p.chi * (s - 1)
    c, sn = sympy.cos(phi), sympy.sin(phi)
    return [0, 0, s, 0, 0, p.T, 0, 0, p.Gamma * (1 + p.R) * p.chi / 2,
            c, sn, 0, -sn, c, 0, 0, 0, 1]


def _trapz(t, v):
    t, v = np.asarray(t, dtype=float), np.asarray(v, dtype=float)
    return float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t)))


def helix_radius(sol):
    """Mean distance sqrt(x^2 + y^2) from the e3 axis (the radius r of a centred helix).

    Parameters
    ----------
    sol : coathanger.results.Solution
        A solution of the rod (``u`` of shape (nnodes, 18)).

    Returns
    -------
    float
    """
    r = np.hypot(sol.u[:, 0], sol.u[:, 1])
    t = np.asarray(sol.t, dtype=float)
    return _trapz(t, r) / (t[-1] - t[0])


MEASURES = {
    "helix_radius": helix_radius,
    "y1": lambda sol: float(sol.u[-1, 1]),
    "max_xy": lambda sol: float(np.hypot(sol.u[:, 0], sol.u[:, 1]).max()),
}


def _model(name, **own):
    """A Model of the rod's equations, start and measures; ``own``: its conditions and doc."""
    from ..symbolic import Model
    return Model(name, unames=UNAMES, parnames=PARNAMES, f=rhs, start=straight_rod, defaults=DEFAULTS,
                 measures=MEASURES, **own)


def model():
    """The Model of ``rod`` (18 boundary conditions, the last selected by ENDBC).

    Returns
    -------
    coathanger.symbolic.model.Model
    """
    return _model("rod", bc=bcs,
                  doc="quasi-stationary whirling rod, 18th BC selected by PAR(8)=ENDBC (0 y=0, 1 centring, 2 sliding)")


def model_int():
    """The Model of ``rod_int`` (17 boundary conditions and the integral centring).

    Returns
    -------
    coathanger.symbolic.model.Model
    """
    return _model("rod_int", bc=common_bcs, ic=centring_integrand,
                  doc="quasi-stationary whirling rod, centring by the integral condition int y ds = 0")


#: the built-in problems this module defines (coathanger.problems.BUILTIN)
MODELS = {"rod": model, "rod_int": model_int}


