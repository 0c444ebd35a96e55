"""Extended eigenvalue BVPs of a linearisation: the paper's 3-step homotopy (Section 5.3).

From a base :class:`~coathanger.symbolic.Model` (n states) and its
:class:`~coathanger.symbolic.Linearisation` ``E(lam) v' = L(lam) v`` (nlin
components), two ordinary BVP Models are built, as AUTO users build them:

* **imaginary system** (n + nlin states): the base problem and the imaginary
  part v_i of the eigenfunction for lam = i lam_i.  Only the lam-even terms
  enter (E0 - lam_i^2 E2, ...): it is the eigenvalue problem exactly where the
  lam-odd coefficients (E1, L1, Ba1, Bb1, Q1: damping, Coriolis) vanish on the
  base solution; :func:`odd_terms_size` checks that.  Free parameters lam_i and
  nu_i (NBC + NINT - NDIM + 1 = 2): v_i = 0 is a solution for every lam_i, and
  the eigenvalues are its branch points in lam_i (step 1); switching grows the
  eigenfunction while nu_i = int w.v_i ds moves and lam_i stays (step 2).
* **complex system** (n + 2 nlin states): base, v_i, v_r (v_i first: the
  imaginary system's solution with zeros appended solves it at lam_r = 0, so
  an AUTO restart that pads with zeros works as in the paper), the complex
  equations split into real and imaginary parts with lam = lam_r + i lam_i,
  v' solved for (a Model is explicit, u' = f).  Integral conditions
  int w.v_r ds = nu_r and int w.v_i ds = nu_i; three free parameters.  Step 3:
  nu_i fixed, nu_r, lam_r, lam_i free (only the complex scaling of v moves);
  tracing: nu_r, nu_i fixed, a system parameter, lam_r, lam_i free.

Parameters: the base model's slots, then lam_r, lam_i, nu_r, nu_i in the next
four slots (the same slots in both systems; the imaginary one leaves lam_r and
nu_r unnamed).  The measure's weight w(u, par) (nlin expressions in the base
state) must not be orthogonal to the eigenfunctions wanted: a constant weight
is orthogonal to every sin(n pi s), cos(n pi s) with n even, so give a weight
that varies along s (e.g. exp of a base state that grows with s).
"""

from __future__ import annotations

import numpy as np
import sympy

from .model import Model, symbols_for

__all__ = ["EIGEN_PARNAMES", "MEASURES", "eigen_slots", "imaginary_system", "complex_system",
           "odd_terms_size", "append_zero_columns", "quadratic_start"]

#: names of the eigenvalue and measure parameters, in slot order after the base's
EIGEN_PARNAMES = ("lam_r", "lam_i", "nu_r", "nu_i")


def eigen_slots(base):
    """The slots of lam_r, lam_i, nu_r, nu_i for a base model (the next four).

    Parameters
    ----------
    base : coathanger.symbolic.model.Model

    Returns
    -------
    dict {str: int}
        1-based slots.
    """
    return {n: base.npar + 1 + k for k, n in enumerate(EIGEN_PARNAMES)}


def _as_list(spec, *args):
    if callable(spec):
        spec = spec(*args)
    return list(spec)


def _complex_poly(mats, lr, li):
    """Real and imaginary parts of M0 + lam M1 + lam^2 M2 at lam = lr + i li."""
    m0, m1, m2 = mats
    re = m0 + lr * m1 + (lr ** 2 - li ** 2) * m2
    im = li * m1 + 2 * lr * li * m2
    return re, im


def _solve_for_derivative(E, rhs, what):
    """v' = E^{-1} rhs symbolically (E constant in v, possibly dependent on base state)."""
    if E == sympy.eye(E.shape[0]):
        return list(rhs)
    try:
        sol = E.LUsolve(sympy.Matrix(rhs))
    except (ValueError, ZeroDivisionError) as exc:
        raise ValueError(f"{what}: E(lambda) is singular, cannot solve for v' ({exc})") from None
    return [sympy.simplify(e) if e.count_ops() < 200 else e for e in sol]


def _weight(lin, weight):
    base = lin.model
    if weight is None:
        w = [sympy.S.One] * lin.nlin
    else:
        w = [sympy.sympify(e) for e in _as_list(weight, base.u, base.p)]
    if len(w) != lin.nlin:
        raise ValueError(f"eigen system of {lin.name!r}: the measure weight has {len(w)} "
                         f"entries, expected nlin = {lin.nlin}")
    return w


def _start(base, extra):
    """Base starting solution with ``extra`` zero components appended."""
    if base.start is None:
        return None
    if base.numeric_start:
        def start(s, par, _f=base.start):
            u = np.asarray(_f(s, par[:base.npar]), dtype=float)
            return np.hstack([u, np.zeros((u.shape[0], extra))])
        return start
    return list(base.start) + [0] * extra


def _defaults(base):
    """Base defaults by slot; the eigen slots are 0."""
    return list(base.defaults) + [0.0] * len(EIGEN_PARNAMES)


def _names(lin, suffix):
    return [f"{v}_{suffix}" for v in lin.vnames]


#: the measures of v_i that imaginary_system can fix (its ``measure``)
MEASURES = ("linear", "quadratic")


def imaginary_system(lin, *, weight=None, name=None, measure="linear"):
    """The (n + nlin)-dimensional system for lam = i lam_i (see the module's description).

    States: the base states, then ``V_i`` for every component V of the
    linearisation.  BCs: the base ones, then the linear ones.  Integral
    conditions: the base ones, the linear ones, then the measure.

    Parameters
    ----------
    lin : coathanger.symbolic.linear.Linearisation
        The linearisation of the base model (n states, nlin components).
    weight : list of expressions, or callable ``weight(u, p)``, optional
        The measure's weight w (nlin expressions in the base state and
        parameters); default constant 1 (which misses even modes: see the
        module's description).
    name : str, optional
        The model's name (default ``NAME_eigN``, N its number of states).
    measure : {'linear', 'quadratic'}, optional
        'linear': int w.v_i ds - nu_i (the homotopy's: v_i = 0 solves it at
        nu_i = 0 and the eigenvalues are BPs); 'quadratic': int v_i.v_i ds -
        nu_i (``weight`` unused), which vanishes only at v_i = 0: a
        normalisation of an eigenfunction that no family of eigenfunctions
        crosses, where the linear one fails where w.v_i integrates to 0
        (docs/loci.md). Its eigenvalues are no BPs of v_i = 0 (nu_i is
        quadratic in the amplitude): start it from a linear-measure solution
        rescaled (:func:`quadratic_start`).

    Returns
    -------
    coathanger.symbolic.model.Model

    Raises
    ------
    ValueError
        An unknown measure, a weight of the wrong length, or E(lam) singular.
    """
    if measure not in MEASURES:
        raise ValueError(f"imaginary_system: measure {measure!r} is not one of {MEASURES}")
    base = lin.model
    slots = eigen_slots(base)
    vnames = _names(lin, "i")
    unames = list(base.unames) + vnames
    parnames = dict(base.parslots)
    parnames[slots["lam_i"]] = "lam_i"
    parnames[slots["nu_i"]] = "nu_i"
    name = name or f"{lin.name}_eig{len(unames)}"
    w = _weight(lin, weight)
    # symbols of the new model, made before it exists: same names, same symbols
    u, u0, u1, p, _ = symbols_for(unames, parnames)
    v = sympy.Matrix([u[n] for n in vnames])
    v0 = sympy.Matrix([u0[n] for n in vnames])
    v1 = sympy.Matrix([u1[n] for n in vnames])
    li = p.lam_i
    even = lambda mats: mats[0] - li ** 2 * mats[2]  # noqa: E731  (lam^2 = -lam_i^2)
    E, L = even(lin.E), even(lin.L)
    f = list(base.f) + _solve_for_derivative(E, L * v, f"system {name!r}")
    bc = list(base.bc) + list(even(lin.Ba) * v0 + even(lin.Bb) * v1)
    if measure == "linear":
        nu = sum((wk * vk for wk, vk in zip(w, v)), sympy.S.Zero) - p.nu_i
    else:
        nu = sum((vk ** 2 for vk in v), sympy.S.Zero) - p.nu_i
    ic = list(base.ic) + list(even(lin.Q) * v) + [nu]
    return Model(name, unames=unames, parnames=parnames, f=f, bc=bc, ic=ic,
                 start=_start(base, lin.nlin), defaults=_defaults(base),
                 npar=base.npar + len(EIGEN_PARNAMES),
                 start_par=base.start_par, numeric_start=base.numeric_start,
                 doc=f"{base.name} + imaginary part of its eigenfunction, lam = i lam_i "
                     f"(lam-odd terms omitted); " + ("eigenvalues are BPs in lam_i" if measure == "linear"
                                                      else "normalised by int v_i.v_i ds = nu_i"))


def complex_system(lin, *, weight=None, name=None):
    """The (n + 2 nlin)-dimensional system for lam = lam_r + i lam_i (see the module's description).

    States: base, ``V_i`` for every V, then ``V_r``.  BCs: base, the real
    parts of the linear ones, their imaginary parts.  Integral conditions:
    base, real parts and imaginary parts of the linear ones, then
    int w.v_r ds - nu_r and int w.v_i ds - nu_i.

    Parameters
    ----------
    lin : coathanger.symbolic.linear.Linearisation
        The linearisation of the base model (n states, nlin components).
    weight : list of expressions, or callable ``weight(u, p)``, optional
        The measure's weight w (nlin expressions in the base state and
        parameters); default constant 1 (which misses even modes: see the
        module's description).
    name : str, optional
        The model's name.

    Returns
    -------
    coathanger.symbolic.model.Model

    Raises
    ------
    ValueError
        A weight of the wrong length, or E(lam) singular.
    """
    base = lin.model
    slots = eigen_slots(base)
    rnames, inames = _names(lin, "r"), _names(lin, "i")
    unames = list(base.unames) + inames + rnames
    parnames = dict(base.parslots)
    parnames.update({slots[n]: n for n in EIGEN_PARNAMES})
    name = name or f"{lin.name}_eig{len(unames)}"
    w = _weight(lin, weight)
    u, u0, u1, p, _ = symbols_for(unames, parnames)
    col = lambda ss, names: sympy.Matrix([ss[n] for n in names])  # noqa: E731
    vr, vi = col(u, rnames), col(u, inames)
    vr0, vi0, vr1, vi1 = col(u0, rnames), col(u0, inames), col(u1, rnames), col(u1, inames)
    lr, li = p.lam_r, p.lam_i
    (Er, Ei), (Lr, Li) = _complex_poly(lin.E, lr, li), _complex_poly(lin.L, lr, li)
    rhs_r, rhs_i = Lr * vr - Li * vi, Li * vr + Lr * vi
    if Ei.is_zero_matrix:
        f_r = _solve_for_derivative(Er, rhs_r, f"system {name!r}")
        f_i = _solve_for_derivative(Er, rhs_i, f"system {name!r}")
    elif Er.is_diagonal() and Ei.is_diagonal():
        # (er + i ei)(vr' + i vi') = rr + i ri, component by component
        f_r, f_i = [], []
        for k in range(lin.nlin):
            er, ei, rr, ri = Er[k, k], Ei[k, k], rhs_r[k], rhs_i[k]
            if ei == 0:
                f_r.append(rr / er)
                f_i.append(ri / er)
            else:
                den = er ** 2 + ei ** 2
                f_r.append((er * rr + ei * ri) / den)
                f_i.append((er * ri - ei * rr) / den)
    else:
        big = sympy.BlockMatrix([[Er, -Ei], [Ei, Er]]).as_explicit()
        f_v = _solve_for_derivative(big, list(rhs_r) + list(rhs_i), f"system {name!r}")
        f_r, f_i = f_v[:lin.nlin], f_v[lin.nlin:]
    (Bar, Bai), (Bbr, Bbi) = _complex_poly(lin.Ba, lr, li), _complex_poly(lin.Bb, lr, li)
    bc_r = Bar * vr0 - Bai * vi0 + Bbr * vr1 - Bbi * vi1
    bc_i = Bai * vr0 + Bar * vi0 + Bbi * vr1 + Bbr * vi1
    Qr, Qi = _complex_poly(lin.Q, lr, li)
    q_r, q_i = Qr * vr - Qi * vi, Qi * vr + Qr * vi
    meas = lambda vv, nu: sum((wk * vk for wk, vk in zip(w, vv)), sympy.S.Zero) - nu  # noqa: E731
    return Model(name, unames=unames, parnames=parnames,
                 f=list(base.f) + list(f_i) + list(f_r),
                 bc=list(base.bc) + list(bc_r) + list(bc_i),
                 ic=list(base.ic) + list(q_r) + list(q_i) + [meas(vr, p.nu_r), meas(vi, p.nu_i)],
                 start=_start(base, 2 * lin.nlin), defaults=_defaults(base),
                 npar=base.npar + len(EIGEN_PARNAMES),
                 start_par=base.start_par, numeric_start=base.numeric_start,
                 doc=f"{base.name} + real and imaginary parts of its eigenfunction, "
                     f"lam = lam_r + i lam_i")


def odd_terms_size(lin, t, u, par):
    """The size of the lam-odd coefficients on a base solution.

    The imaginary system is the eigenvalue problem only where this is 0.

    Parameters
    ----------
    lin : coathanger.symbolic.linear.Linearisation
        The linearisation of the base model (n states, nlin components).
    t : array_like, shape (nnodes,)
        The nodes (unused but for the shape of u).
    u : array_like, shape (nnodes, n)
        The base solution at the nodes.
    par : array_like, shape (npar,)
        Its parameters.

    Returns
    -------
    float
        max |entry| of E1, L1, Q1 at the nodes and of Ba1, Bb1 at the ends.
    """
    base = lin.model
    pars = [base.p[n] for n in base.parslots.values()]
    pvals = [float(par[k - 1]) for k in base.parslots]
    u = np.asarray(u, dtype=float)
    out = 0.0
    for mats in (lin.E, lin.L, lin.Q):
        m = mats[1]
        if m.is_zero_matrix or 0 in m.shape:
            continue
        fn = sympy.lambdify(list(base.u) + pars, m, modules="numpy")
        for row in u:
            out = max(out, float(np.max(np.abs(np.asarray(fn(*row, *pvals), dtype=float)))))
    for mats, ends, row in ((lin.Ba, base.u0, u[0]), (lin.Bb, base.u1, u[-1])):
        m = mats[1]
        if m.is_zero_matrix or 0 in m.shape:
            continue
        fn = sympy.lambdify(list(ends) + pars, m, modules="numpy")
        out = max(out, float(np.max(np.abs(np.asarray(fn(*row, *pvals), dtype=float)))))
    return out


def quadratic_start(sol, nbase, nlin):
    """A linear-measure imaginary-system solution as one of the quadratic-measure system.

    The same point: v_i scaled to int v_i.v_i ds = 1 (Newton-Cotes on the
    stored nodes, as AUTO's L2-norm; the first Newton step of a run absorbs the
    difference to the engine's Gauss quadrature) and nu_i = 1. No tangent: a
    run from it starts fresh; its constants are ``sol``'s (same dimensions).

    Parameters
    ----------
    sol : coathanger.results.Solution
        A solution of the imaginary system with the linear measure
        (``u`` of shape (nnodes, nbase + nlin)).
    nbase : int
        Number of base states.
    nlin : int
        Number of components of v_i.

    Returns
    -------
    coathanger.results.Solution
    """
    from ..results import Solution, auto_l2norm
    slot = {v: k for k, v in sol.parnames.items()}["nu_i"]
    u, par = np.array(sol.u, float), np.array(sol.par, float)
    v = u[:, nbase:nbase + nlin]
    u[:, nbase:nbase + nlin] = v / auto_l2norm(sol.t, v, sol.ncol)
    par[slot - 1] = 1.0
    out = Solution(label=sol.label, ty=sol.ty, pt=sol.pt, branch=sol.branch, ntst=sol.ntst,
                   ncol=sol.ncol, t=sol.t, u=u, par=par, icp=list(sol.icp),
                   unames=dict(sol.unames), parnames=dict(sol.parnames))
    out.constants, out.max_label = sol.constants, sol.max_label
    return out


def append_zero_columns(u, k):
    """Node values with k zero components appended.

    Base -> imaginary system (k = nlin), imaginary -> complex system
    (k = nlin, v_r = 0).

    Parameters
    ----------
    u : array_like, shape (nnodes, m)
    k : int

    Returns
    -------
    ndarray, shape (nnodes, m + k)
    """
    u = np.asarray(u, dtype=float)
    return np.hstack([u, np.zeros((u.shape[0], k))])
