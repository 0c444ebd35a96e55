"""The rod's O(delta) linearisation about quasi-stationary (whirling) solutions.

Public, stable names (other modules build on them):

* :func:`linearisation` ``(problem="rod")`` -> :class:`~coathanger.symbolic.Linearisation`
  for the built-in problem ``"rod"`` or ``"rod_int"`` (or their Model).
* :data:`VNAMES`: the 12 perturbation components, in this order::

      xt, yt, zt          x^t, the position perturbation, e-frame components
      alpha1..alpha3      the rotation d_i = d_i^0 + delta alpha x d_i^0, d^0 components
      Ft1..Ft3            F_i^t, perturbation of the force's director components
      m1..m3              m_i = M_i^t / (1 + damping lambda) = K_i kappa_i^t

* :func:`state_perturbation` ``(u, p, v, lam)``: the 18 components of
  delta u (x, F, M, d_ij perturbations) for a perturbation v: the map used by
  the derivation, exposed for checks and for the extended eigenvalue systems.
* :data:`LINBC_AS_ENDBC`, :data:`LINBC_PIN`, :data:`LINBC_CENTRE`, :data:`LINBC_SLIDE`,
  :data:`LINBC_CENTRE_M1`: values of the parameter LINBC that selects the last
  boundary condition (LINBC_CENTRE_M1: the centring row linearised in the moment,
  M1^t = (1 + damping lambda) m1, the statics' k1 = M1; it reproduces the
  paper's Hopf point, docs/results.md).

The system is E(lambda) v' = L(lambda) v with E = diag(1 (9 times),
1 + damping lambda (3 times)); its 12 boundary conditions (``rod``) or 11 and
the integral condition int y^t ds = 0 (``rod_int``).  Derivation, final
system, options and the comparison with the paper: docs/linearisation.md.

How it is derived (nothing transcribed): the time-dependent PDE
(eq:lmomentum)-(eq:constitutive) is written on the 18 states of
:mod:`coathanger.problems.rod` as

    u_s = rod.rhs(u, p, k=kappa) + inertia(u_t, u_tt)

(rod.rhs with the curvature kappa as its own argument; the inertia terms ---
translational, rotary, Coriolis --- vanish on quasi-stationary solutions and
are the only part not in rod.rhs), with the viscoelastic law
M_i = K_i (kappa_i + damping kappa_i_t).  The state is perturbed
(x = x^0 + delta x^t, d_i = d_i^0 + delta alpha x d_i^0, F_i = F_i^0 + delta F_i^t,
kappa_i = kappa_i^0 + delta kappa_i^t), expanded to O(delta) with sympy,
e^{lambda t} inserted, and the O(1) equation u^0' = f(u^0) used for the
base state's derivatives.  The nine director rows reduce to the three rows for
alpha' by projection on d^0; the boundary conditions are rod.py's own,
perturbed the same way (the six orthonormality conditions drop out
identically: the perturbation is orthonormal by construction).
"""

from __future__ import annotations

import threading
from types import SimpleNamespace

import sympy

from ..problems import rod
from ..problems.instances import shared
from ..symbolic import Linearisation, Model

__all__ = ["VNAMES", "linearisation", "state_perturbation",
           "LINBC_AS_ENDBC", "LINBC_PIN", "LINBC_CENTRE", "LINBC_SLIDE", "LINBC_CENTRE_M1"]

VNAMES = ("xt", "yt", "zt", "alpha1", "alpha2", "alpha3",
          "Ft1", "Ft2", "Ft3", "m1", "m2", "m3")

#: LINBC values: the last condition at s = 1 of the linearised ``rod``
LINBC_AS_ENDBC, LINBC_PIN, LINBC_CENTRE, LINBC_SLIDE = -1, rod.ENDBC_PIN, rod.ENDBC_CENTRE, rod.ENDBC_SLIDE
#: the centring condition with the statics' k1 = M1 perturbed (M1^t = (1 + damping lam) m1)
LINBC_CENTRE_M1 = 3

_E3 = sympy.Matrix([0, 0, 1])


def _cross(a, b):
    return sympy.Matrix(a).cross(sympy.Matrix(b))


def _frame_rows(u):
    return [sympy.Matrix([u.d11, u.d12, u.d13]), sympy.Matrix([u.d21, u.d22, u.d23]),
            sympy.Matrix([u.d31, u.d32, u.d33])]


def _perturbed(u, p, xt, alpha, Ft, kt, Mt, delta):
    """The perturbed rod state as a namespace with rod.py's attribute names.

    xt (e-frame), alpha, Ft, kt (curvature perturbation), Mt (moment
    component perturbation): sequences of 3 expressions.  Returns
    (state namespace, curvatures kappa, the perturbed frame).
    """
    d0 = _frame_rows(u)
    alpha_e = sum((alpha[j] * d0[j] for j in range(3)), sympy.zeros(3, 1))
    d = [d0[i] + delta * _cross(alpha_e, d0[i]) for i in range(3)]
    vals = {"x": u.x + delta * xt[0], "y": u.y + delta * xt[1], "z": u.z + delta * xt[2]}
    for i in range(3):
        vals[f"F{i + 1}"] = getattr(u, f"F{i + 1}") + delta * Ft[i]
        vals[f"M{i + 1}"] = getattr(u, f"M{i + 1}") + delta * Mt[i]
        for j in range(3):
            vals[f"d{i + 1}{j + 1}"] = d[i][j]
    k0 = rod.curvatures(u, p)
    kappa = [k0[i] + delta * kt[i] for i in range(3)]
    return SimpleNamespace(**vals), kappa, d


def _v_symbols(suffix=""):
    return [sympy.Symbol(n + suffix, real=True) for n in VNAMES]


def state_perturbation(u, p, v, lam):
    """The first-order perturbation delta u of the rod's 18 states for a perturbation v.

    M's perturbation is (1 + damping lambda) m; the directors' is
    (sum_j alpha_j d_j) x d_i.

    Parameters
    ----------
    u, p : namespace
        The rod model's symbols (or any namespace with their attribute names).
    v : sequence of 12 sympy expressions
        The perturbation, in the order of :data:`VNAMES`.
    lam : sympy.Expr
        lambda.

    Returns
    -------
    list of sympy.Expr
        18 expressions, in the state order of :mod:`coathanger.problems.rod`.
    """
    delta = sympy.Symbol("delta")
    pert, _, _ = _perturbed_end(u, p, v, lam, delta)
    return _first_order([getattr(pert, n) for n in rod.UNAMES], delta)


def inertia(p, X_t, X_tt, d, d_t, d_tt):
    """The time-derivative terms of (eq:lmomentum) and (eq:amomentum), e-frame.

    Force: x_tt + 2 omega x x_t.  Moment: P [R (d1 x d1_tt + 2 d1 x (omega x d1_t))
    + (d2 x d2_tt + 2 d2 x (omega x d2_t))].  The centrifugal terms are in rod.rhs.

    Parameters
    ----------
    p : SymbolSet
        The parameter symbols (``p.omega``, ``p.P``, ``p.R``).
    X_t, X_tt : sympy.Matrix, shape (3, 1)
        First and second time derivatives of the centreline.
    d : sequence of 2 sympy.Matrix, shape (3, 1)
        The directors d1, d2.
    d_t, d_tt : sequence of 2 sympy.Matrix, shape (3, 1)
        Their first and second time derivatives.

    Returns
    -------
    force, moment : sympy.Matrix, shape (3, 1)
        The inertial force and moment per unit length, e-frame components.
    """
    w = p.omega * _E3
    force = X_tt + 2 * _cross(w, X_t)
    moment = p.P * (p.R * (_cross(d[0], d_tt[0]) + 2 * _cross(d[0], _cross(w, d_t[0])))
                    + _cross(d[1], d_tt[1]) + 2 * _cross(d[1], _cross(w, d_t[1])))
    return force, moment


def _derive_equations(model, lam, v, dv):
    """Rows of E(lam) dv - L(lam) v = 0: a list of 12 expressions linear in v, dv."""
    u, p = model.u, model.p
    s, t, delta = sympy.symbols("s t delta", real=True)
    K = rod.stiffnesses(p)
    # time-dependent perturbation fields; kt is kappa^t (m = K kappa^t after e^{lam t})
    fields = [sympy.Function(n)(s, t) for n in
              ("Xt1", "Xt2", "Xt3", "A1", "A2", "A3", "Ft1_", "Ft2_", "Ft3_", "Kt1", "Kt2", "Kt3")]
    xt, alpha, Ft, kt = fields[0:3], fields[3:6], fields[6:9], fields[9:12]
    Mt = [K[i] * (kt[i] + p.damping * sympy.diff(kt[i], t)) for i in range(3)]   # (eq:constitutive)
    pert, kappa, d = _perturbed(u, p, xt, alpha, Ft, kt, Mt, delta)

    f0 = rod.rhs(u, p)                      # the O(1) equations: u0' = f(u0)

    def d_ds(e):
        e = sympy.sympify(e)
        return sympy.diff(e, s) + sum(sympy.diff(e, ui) * fi for ui, fi in zip(u, f0))

    state = [sympy.sympify(getattr(pert, n)) for n in rod.UNAMES]
    X = sympy.Matrix(state[0:3])
    force_in, moment_in = inertia(p, sympy.diff(X, t), sympy.diff(X, t, 2), d,
                                   [sympy.diff(di, t) for di in d], [sympy.diff(di, t, 2) for di in d])
    g = [0] * 18
    for k in range(3):
        g[3 + k] = d[k].dot(force_in)
        g[6 + k] = d[k].dot(moment_in)
    rhs = rod.rhs(pert, p, k=kappa)
    residual = [d_ds(state[i]) - rhs[i] - g[i] for i in range(18)]

    zeroth = [sympy.expand(r.xreplace({delta: 0})) for r in residual]
    if any(z != 0 for z in zeroth):
        raise AssertionError("the O(1) part of the rod PDE is not rod.rhs")
    first = [sympy.diff(r, delta).xreplace({delta: 0}) for r in residual]

    # insert e^{lam t}: fields -> w(s) e^{lam t}, then drop the common factor
    wfun = [sympy.Function(f"w{j}")(s) for j in range(12)]
    expo = sympy.exp(lam * t)
    subs_fields = {fields[j]: wfun[j] * expo for j in range(12)}
    # m = K kappa^t: the unknowns are v = (xt, alpha, Ft, m)
    scale = [1] * 9 + [1 / K[i] for i in range(3)]
    to_v = {}
    for j in range(12):
        to_v[sympy.Derivative(wfun[j], s)] = scale[j] * dv[j]
        to_v[wfun[j]] = scale[j] * v[j]
    rows18 = []
    for e in first:
        e = e.xreplace(subs_fields).doit()
        e = sympy.expand(sympy.powsimp(sympy.expand(e / expo)))
        e = e.xreplace(to_v)      # Derivative(w, s) is matched whole, before w itself
        if e.has(t) or e.atoms(sympy.Derivative) or e.atoms(sympy.Function):
            raise AssertionError(f"e^(lambda t) did not factor out of a row: {e}")
        rows18.append(sympy.expand(e))

    rows = rows18[0:9]
    # director rows -> alpha': rho_k = 1/2 sum_ij eps_ijk d_j^0 . r_i, a scalar built from
    # d^0 by dot and cross products only (no e-frame vector), hence equal on SO(3) to
    # its value at d_i^0 = e_i (tests/test_rod_linearisation.py checks this numerically).
    d0 = _frame_rows(u)
    r = [sympy.Matrix(rows18[9 + 3 * i: 12 + 3 * i]) for i in range(3)]
    at_identity = {getattr(u, f"d{i + 1}{j + 1}"): (1 if i == j else 0) for i in range(3) for j in range(3)}
    alpha_rows = []
    for k in range(3):
        rho = 0
        for i in range(3):
            for j in range(3):
                e = sympy.LeviCivita(i, j, k)
                if e:
                    rho += sympy.Rational(e, 2) * d0[j].dot(r[i])
        alpha_rows.append(sympy.expand(sympy.expand(rho).xreplace(at_identity)))
    return rows[0:3] + alpha_rows + rows[3:9], rows18


def _perturbed_end(u_end, p, v_end, lam, delta):
    """The state perturbed by v e^{lam t} (the time factor dropped): M^t = (1 + damping lam) m."""
    K = rod.stiffnesses(p)
    xt, alpha, Ft, m = v_end[0:3], v_end[3:6], v_end[6:9], v_end[9:12]
    kt = [m[i] / K[i] for i in range(3)]
    Mt = [(1 + p.damping * lam) * m[i] for i in range(3)]
    return _perturbed(u_end, p, xt, alpha, Ft, kt, Mt, delta)


def _first_order(exprs, delta):
    return [sympy.expand(sympy.diff(sympy.sympify(e), delta).xreplace({delta: 0})) for e in exprs]


def _linear_bcs(model, lam, va, vb, with_end):
    """Linearised boundary conditions: (rows, end) with end the three forms or None."""
    p = model.p
    delta = sympy.Symbol("delta")
    pa, _, _ = _perturbed_end(model.u0, p, va, lam, delta)
    pb, kb, _ = _perturbed_end(model.u1, p, vb, lam, delta)
    common = _first_order(rod.common_bcs(pa, pb, p), delta)
    ortho = common[6:12]                    # |d_i|^2 - 1, d_i . d_j at s = 0
    if any(e != 0 for e in ortho):
        raise AssertionError("linearised orthonormality conditions do not vanish identically")
    rows = common[0:6] + common[12:17]
    end = None
    if with_end:
        # LINBC 0-2: the centring condition's k1 is the curvature kappa_1 (eq:radius);
        # LINBC 3: rod.py's default k1 = M1, perturbed in the moment (1 + damping lam) m1
        forms = [rod.end_condition(pb, p, e, k1=kb[0])
                 for e in (rod.ENDBC_PIN, rod.ENDBC_CENTRE, rod.ENDBC_SLIDE)]
        forms.append(rod.end_condition(pb, p, rod.ENDBC_CENTRE))
        end = [_first_order([f], delta)[0] for f in forms]
    return rows, end


def _coeff_matrices(rows, syms, lam, negate=False):
    """Coefficient matrices [C0, C1, C2] of lam**k of d rows / d syms."""
    n, m = len(rows), len(syms)
    out = [sympy.zeros(n, m) for _ in range(3)]
    for i, e in enumerate(rows):
        for j, x in enumerate(syms):
            c = sympy.expand(sympy.diff(e, x))
            if negate:
                c = -c
            poly = sympy.Poly(c, lam)
            if poly.degree() > 2:
                raise AssertionError(f"row {i}, {x}: degree {poly.degree()} in lambda")
            for k in range(3):
                out[k][i, j] = sympy.factor_terms(poly.coeff_monomial(lam ** k))
    return out


def _select(p, forms):
    """forms: LINBC = 0, 1, 2, 3.  LINBC < 0: as ENDBC (0, 1, 2, thresholds 1/2, 3/2 as
    rod.py); else by LINBC (thresholds 1/2, 3/2, 5/2)."""
    if all(f == forms[0] for f in forms):
        return forms[0]
    half, three_halves, five_halves = (sympy.Rational(k, 2) for k in (1, 3, 5))
    as_endbc = sympy.Piecewise((forms[0], p.ENDBC < half), (forms[1], p.ENDBC < three_halves),
                               (forms[2], True))
    by_linbc = sympy.Piecewise((forms[0], p.LINBC < half), (forms[1], p.LINBC < three_halves),
                               (forms[2], p.LINBC < five_halves), (forms[3], True))
    return sympy.Piecewise((as_endbc, p.LINBC < 0), (by_linbc, True))


#: model name -> (the Model, its Linearisation); (states, parameters) -> (E, L)
_CACHE = {}
_EQUATIONS = {}
_LOCK = threading.RLock()


def linearisation(problem="rod"):
    """The Linearisation of the rod about quasi-stationary solutions.

    ``rod``: 12 boundary conditions, the last one selected by PAR LINBC
    (negative: as ENDBC; 0 y^t(1) = 0, 1 linearised centring in kappa1^t, 2
    linearised sliding F(1).e2 = 0, 3 linearised centring in M1^t). ``rod_int``:
    11 boundary conditions and the integral condition int_0^1 y^t ds = 0. The
    equations are derived once (rod and rod_int share them) and the result is
    kept per model.

    Parameters
    ----------
    problem : str or Model, optional
        ``"rod"`` or ``"rod_int"``, or that Model.

    Returns
    -------
    Linearisation
        E(lambda) v' = L(lambda) v with the 12 variables :data:`VNAMES`.

    Raises
    ------
    ValueError
        If the problem is neither rod nor rod_int.
    """
    # a name: the shared instance (coathanger.problems.get_model's), so that caches agree
    model = shared(rod.MODELS[problem]) if problem in ("rod", "rod_int") else problem
    if not isinstance(model, Model) or model.name not in ("rod", "rod_int"):
        raise ValueError(f"linearisation: expected the problem 'rod' or 'rod_int', got {problem!r}")
    with _LOCK:     # the chart executor's threads ask at once: derive it once
        if model.name not in _CACHE or _CACHE[model.name][0] is not model:
            _CACHE[model.name] = (model, _derive_linearisation(model))
        return _CACHE[model.name][1]


def _derive_linearisation(model):
    """The Linearisation of the Model rod or rod_int (see :func:`linearisation`)."""
    lam = sympy.Symbol("lambda")
    v, dv = _v_symbols(), _v_symbols("_s")
    # rod and rod_int share the equations (same symbols): derive them once
    key = (tuple(model.u), tuple(model.p))
    if key not in _EQUATIONS:
        eqs, _ = _derive_equations(model, lam, v, dv)
        _EQUATIONS[key] = (_coeff_matrices(eqs, dv, lam), _coeff_matrices(eqs, v, lam, negate=True))
    E, L = _EQUATIONS[key]
    va, vb = _v_symbols("_0"), _v_symbols("_1")
    with_end = model.name == "rod"
    rows, end = _linear_bcs(model, lam, va, vb, with_end)
    Ba = _coeff_matrices(rows, va, lam)
    Bb = _coeff_matrices(rows, vb, lam)
    Q = None
    if with_end:
        ends = [_coeff_matrices([e], vb, lam) for e in end]
        Ba = [b.col_join(sympy.zeros(1, 12)) for b in Ba]
        Bb = [b.col_join(sympy.Matrix([[_select(model.p, [ends[f][k][0, j] for f in range(len(ends))])
                                         for j in range(12)]])) for k, b in enumerate(Bb)]
    else:
        delta = sympy.Symbol("delta")
        pint, _, _ = _perturbed_end(model.u, model.p, v, lam, delta)
        qrows = _first_order(rod.centring_integrand(pint, model.p), delta)
        Q = _coeff_matrices(qrows, v, lam)
    doc = ("rod linearised about a quasi-stationary solution; last BC by LINBC (<0 as ENDBC)"
           if with_end else "rod linearised about a quasi-stationary solution; int y^t ds = 0")
    return Linearisation(model, VNAMES, E, L, Ba, Bb, Q=Q, doc=doc)


