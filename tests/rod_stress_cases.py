"""Stress runs of the rod (the issue's list), each checked against Appendix B.

Cases (every function returns a dict of numbers; tests/test_rod_stress.py
asserts on them, benchmarks/rod_stress.py runs and prints them; here, beside
the tests, since the tests never import benchmarks/):

* ``b6_far``: b6 continued to B = 10 x BP6 (r -> 1/(6 pi)).
* ``whirl``: b1 at B = 35 continued in omega from 0 to 20 (r -> 1/pi), with
  the paper's centring condition (problem ``rod``, ENDBC = 1) and with the
  integral centring (``rod_int``); and the straight rod continued in omega at
  B = 0 (whirl alone buckles it at omega^2 = pi^4/(1 - pi^2 P)) and B = 35.
* ``whirl_bp``: the branch point that ``rod``/ENDBC = 1 flags on b1 in omega
  near omega = 6.70 -- checked by an independent shooting computation of the
  linearised BVP along the exact helix (scipy solve_ivp) and by solve_bvp
  solutions on the second branch (non-centred rods); where coathanger puts it
  for several DSMAX/NWTN.
* ``anisotropy``: straight branches at R = 0.1 .. 1: BP_n = (n pi)^3 sqrt(R).
* ``tension``: the straight rod at B = 0 continued in T (down to -100 and up
  to 100): compression buckles it at T = -(n pi)^2, a *double* root (the n and
  -n helical modes coincide at B = 0, checked by the shooting matrix's two
  vanishing singular values), invisible to a determinant test; at B = 1 the
  pair splits into T = (B - (n pi)^3)/(n pi) and -(B + (n pi)^3)/(n pi);
  straight branches in B at T = -5 and 20 against formula (B).
* ``tolerances``: the whole fig04 with EPSL = EPSU = 1e-10 .. 1e-14.
* ``ntst``: b1 at NTST = 5 .. 400, NCOL = 4 and 6 (accuracy and engine time).
* ``errors``: impossible requests (NCOL = 9, ISW = -1 at a non-BP label).
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import math
import time
import warnings

import numpy as np

from coathanger.rod import driver, exact
from coathanger.runner import run

PI = math.pi
KEEP = ("T", "omega", "chi", "P", "R", "Gamma")
P_DEFAULT = driver.DEFAULT_PARAMS["P"]


def consts(**over):
    return {**driver.DEFAULT_CONSTANTS, **over}


# ---------------------------------------------------------------------------
# checks
# ---------------------------------------------------------------------------

def branch_check(n, B, r, **params):
    """Distances of a computed branch from the exact helices.

    Returns {'err': max | |r| - r_n(B) | (same n), 'other': min over the
    neighbouring n' = n-1, n+1 (where defined) and over the straight rod of
    the smallest distance of any point to that curve}. A silent jump shows as
    err large and other small."""
    B = np.asarray(B, float)
    r = np.abs(np.asarray(r, float))
    ex = np.array([exact.radius(n, float(b), **params) for b in B])
    err = np.abs(r - ex)
    other = [float(np.min(r))]          # the straight rod, r = 0
    for m in (n - 1, n + 1):
        if m < 1:
            continue
        d = []
        for b, x in zip(B, r):
            try:
                d.append(abs(x - exact.radius(m, float(b), **params)))
            except ValueError:          # no helix m at this B
                continue
        if d:
            other.append(float(min(d)))
    return {"err": float(err.max()), "argmax": int(err.argmax()), "other": float(min(other)),
            "points": int(len(B))}


def _warned(fn, *a, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = fn(*a, **kw)
    return out, [str(w.message) for w in caught]


def _t():
    return time.perf_counter()


# ---------------------------------------------------------------------------
# cases
# ---------------------------------------------------------------------------

def straight(nbp=6, **over):
    params = dict(driver.DEFAULT_PARAMS)
    params.update({k: v for k, v in over.items() if k in driver.ROD_PARAMS})
    c = consts(**{k: v for k, v in over.items() if k not in driver.ROD_PARAMS})
    return driver.straight_branch(params, dict(c), nbp=nbp)


def fig04_same_n(st=None, constants=None):
    """Every point of b1..b6 (fig04's stop values) against the helix of the same n."""
    c = consts(**(constants or {}))
    st = st or straight(6, **(constants or {}))
    out = {}
    for n, bp in enumerate(st.branch_points, 1):
        d = driver.helical_branch(bp, n, B_stop=driver.stop_for_radius(n), constants=dict(c))
        b = d[0]
        out[n] = branch_check(n, b.par[:, 0], driver.radius(b))
        out[n].update(end=b.ty_names[-1], B_end=float(b.par[-1, 0]), seconds=b.stats.seconds)
    return out


def b6_far(st=None, factor=10.0):
    st = st or straight(6)
    bp6 = st.branch_points[5]
    t0 = _t()
    d, warned = _warned(driver.helical_branch, bp6, 6, B_stop=factor * float(bp6.par[0]))
    b = d[0]
    r = np.abs(driver.radius(b))
    chk = branch_check(6, b.par[:, 0], r)
    return {"BP6": float(bp6.par[0]), "B_end": float(b.par[-1, 0]), "end": b.ty_names[-1],
            "B_end_over_BP6": float(b.par[-1, 0] / bp6.par[0]), "r_end_times_6pi": float(r[-1] * 6 * PI),
            "r_end_exact_times_6pi": float(exact.radius(6, float(b.par[-1, 0])) * 6 * PI),
            "steps": b.stats.steps, "engine": b.stats.seconds, "wall": _t() - t0, "warnings": warned,
            **chk}


def b1_at(B=35.0, constants=None):
    c = consts(**(constants or {}))
    st = straight(1, **(constants or {}))
    d = driver.helical_branch(st.branch_points[0], 1, B_stop=B, constants=dict(c))
    return d[0].solutions[-1]


def whirl(wmax=20.0, B=35.0, s35=None):
    """b1 at B in omega (rod/ENDBC=1 and rod_int), and straight rods in omega."""
    s35 = s35 or b1_at(B)
    out = {"B": B, "start_r_err": abs(driver.solution_radius(s35) - exact.radius(1, B))}
    c = consts()
    for name, extra in (("rod", {}), ("rod_int", {"problem": "rod_int", "NBC": 17, "NINT": 1})):
        t0 = _t()
        e, warned = _warned(run, s35, ICP=["omega"], RL1=wmax, DS=0.05, DSMAX=1.0, NMX=500, ISP=2,
                            ILP=1, STOP=[], THL={}, THU={}, **extra, **c)
        b = e[0]
        om = b.par[:, 1]
        r = np.abs(driver.radius(b))
        ex = np.array([exact.radius(1, B, omega=float(w)) for w in om])
        # A located BP sits where the Jacobian is singular: its Newton
        # correction floors at roundoff, so it is measured on its own.
        at_bp = b.ty == 6
        err_bp = float(np.abs(r - ex)[at_bp].max()) if at_bp.any() else 0.0
        out[name] = {"err": float(np.abs(r - ex)[~at_bp].max()), "err_at_bp": err_bp,
                     "omega_end": float(om[-1]),
                     "end": b.ty_names[-1], "r_end_times_pi": float(r[-1] * PI),
                     "exact_r_end_times_pi": float(ex[-1] * PI),
                     "B_drift": float(np.abs(b.par[:, 0] - B).max()),
                     "bps": [float(s.par[1]) for s in b.solutions if s.ty_name == "BP"],
                     "lps": [float(s.par[1]) for s in b.solutions if s.ty_name == "LP"],
                     "steps": b.stats.steps, "engine": b.stats.seconds, "wall": _t() - t0,
                     "warnings": warned}
    # the straight rod in omega
    for Bs in (0.0, B):
        for prob, extra in (("rod_int", {}), ("rod", {"PAR": {"B": Bs, "ENDBC": 0.0}})):
            kw = {"PAR": {"B": Bs}} if prob == "rod_int" else {}
            kw.update(extra)
            e, warned = _warned(run, prob, ICP=["omega"], RL1=45.0, DS=0.1, DSMAX=0.5, NMX=2000, ISP=2,
                                ILP=0, **kw, **c)
            b = e[0]
            formula = {}
            for n in (1, -1, 2, -2):
                # B_n(omega) = Om^3 - omega^2/Om + omega^2 P Om = Bs, Om = n pi
                Om = n * PI
                a, q = Om ** 3 - Bs, 1.0 / Om - P_DEFAULT * Om
                w2 = a / q
                if w2 > 0 and math.sqrt(w2) <= 45.0:
                    formula[n] = math.sqrt(w2)
            out[f"straight_{prob}_B{Bs:g}"] = {
                "bps": [float(s.par[1]) for s in b.solutions if s.ty_name == "BP"],
                "formula": formula, "end": b.ty_names[-1], "omega_end": float(b.par[-1, 1])}
    return out


# -- the BP on b1 in omega (rod, ENDBC = 1) ---------------------------------

def _jac(fun, u, h=1e-7):
    J = np.zeros((18, 18))
    for j in range(18):
        e = np.zeros(18)
        e[j] = h
        J[:, j] = (fun(u + e) - fun(u - e)) / (2 * h)
    return J


def shooting_matrix(B, omega, endbc=1, n=1, T=0.0, straight_rod=False, with_kernel=False):
    """Jacobian of the 18 boundary conditions w.r.t. u(0) along an exact solution
    (the linearised BVP by shooting: Ba + Bb Phi(1), Phi' = f_u Phi), with the
    model's equations lambdified (coathanger.rod.numeric); endbc 'int' uses
    int_0^1 y ds as the 18th row. Central differences, rtol 1e-11."""
    from scipy.integrate import solve_ivp
    from coathanger.rod import numeric as eq
    p = {"B": B, "omega": omega, "T": T}
    if straight_rod:
        state = lambda s: exact.straight_state(np.atleast_1d(s), T=T)   # noqa: E731
    else:
        H = exact.helix_at_B(n, B, omega=omega, T=T)
        state = H.state

    def rhs(s, Y):
        u = state(s)[:, 0]
        Phi = Y[:324].reshape(18, 18)
        dPhi = _jac(lambda v: eq.rhs(v, B=B, omega=omega), u) @ Phi
        return np.concatenate([dPhi.ravel(), Phi[1]])

    sol = solve_ivp(rhs, (0.0, 1.0), np.concatenate([np.eye(18).ravel(), np.zeros(18)]),
                    rtol=1e-11, atol=1e-13, dense_output=with_kernel)
    Phi1 = sol.y[:324, -1].reshape(18, 18)
    u0, u1 = state(0.0)[:, 0], state(1.0)[:, 0]
    e = 0 if endbc == "int" else endbc
    Ja = _jac(lambda v: eq.boundary_residual(v, u1, ENDBC=e, **p), u0)
    Jb = _jac(lambda v: eq.boundary_residual(u0, v, ENDBC=e, **p), u1)
    M = Ja + Jb @ Phi1
    if endbc == "int":
        M[17] = sol.y[324:, -1]
    return (M, sol) if with_kernel else M


def whirl_bp(B=35.0, s35=None, second_branch=True):
    """Where the centring form's linearisation along b1 is singular, and what coathanger reports."""
    from scipy.optimize import brentq
    out = {"B": B}
    det = lambda w: float(np.linalg.det(shooting_matrix(B, w, 1)))   # noqa: E731
    sv = {}
    for w in (6.0, 6.704, 8.0):
        row = {}
        for e in (0, 1, 2, "int"):
            s = np.linalg.svd(shooting_matrix(B, w, e), compute_uv=False)
            row[str(e)] = float(s[-1] / s[0])
        sv[w] = row
    out["relative_smallest_sv"] = sv
    w_star = brentq(det, 6.6, 6.8, xtol=1e-12)
    out["omega_star_shooting"] = w_star
    if second_branch:
        # the other branch: non-centred solutions of rod/ENDBC=1 near omega*
        from scipy.integrate import solve_bvp
        from coathanger.rod import numeric as eq
        M, sol = shooting_matrix(B, w_star, 1, with_kernel=True)
        v0 = np.linalg.svd(M)[2][-1]
        s = np.linspace(0.0, 1.0, 101)
        V = np.array([sol.sol(x)[:324].reshape(18, 18) @ v0 for x in s]).T
        V /= np.abs(V[1]).max()
        out["kernel_int_dy"] = float(np.trapezoid(V[1], s))
        found = []
        for dw in (-0.02, 0.02):
            w = w_star + dw
            for eps in (-0.01, -0.003, -0.001, 0.001, 0.003, 0.01):
                y = exact.helix_at_B(1, B, omega=w).state(s) + eps * V
                r = solve_bvp(lambda x, u, w=w: eq.rhs(u, B=B, omega=w),
                              lambda a, b, w=w: eq.boundary_residual(a, b, B=B, omega=w, ENDBC=1),
                              s, y, tol=1e-8, max_nodes=20000)
                int_y = float(np.trapezoid(r.y[1], r.x))
                if r.status == 0 and abs(int_y) > 1e-5:     # not the centred helix
                    found.append({"omega": w, "eps": eps, "status": int(r.status), "int_y": int_y,
                                  "r0": float(math.hypot(r.y[0, 0], r.y[1, 0])),
                                  "r_helix": float(exact.radius(1, B, omega=w)),
                                  "F_e2_1": float(eq.boundary_residual(r.y[:, 0], r.y[:, -1],
                                                                       B=B, omega=w, ENDBC=2)[-1])})
                    break
        out["second_branch"] = found
    # coathanger: where it is located, for several step sizes, and a switch there
    s35 = s35 or b1_at(B)
    located = []
    out["switch"] = {}
    for weights in ("unit", "helical"):
        for nwtn in (1, 9):
            for dsmax in (1.0, 0.1):
                w_kw = {"THL": {}, "THU": {}} if weights == "unit" else {}   # "helical": inherited from b1
                e, _ = _warned(run, s35, ICP=["omega"], RL1=8.0, DS=0.05, DSMAX=dsmax, NMX=2000, ISP=2,
                               ILP=0, STOP=[], **w_kw, **consts(NWTN=nwtn))
                bps = [s for s in e[0].solutions if s.ty_name == "BP"]
                located.append({"weights": weights, "NWTN": nwtn, "DSMAX": dsmax,
                                "omega_bp": [float(x.par[1]) for x in bps]})
                if nwtn == 1 and dsmax == 1.0 and bps:
                    f, _ = _warned(run, bps[0], ISW=-1, DS=0.02, DSMAX=0.1, NMX=20, ISP=0, STOP=[])
                    b = f[0]
                    om = b.par[:, 1]
                    r = np.abs(driver.radius(b))
                    ex = np.array([exact.radius(1, B, omega=float(w)) for w in om])
                    out["switch"][weights] = {
                        "omega_bp": float(bps[0].par[1]), "omega_end": float(om[-1]),
                        "err_vs_helix": float(np.abs(r - ex).max()),
                        "max_abs_y0_plus_y1": float(np.abs(b.u0[:, 1] + b.u1[:, 1]).max())}
    out["coathanger_located"] = located
    return out


def anisotropy(Rs=(0.1, 0.25, 0.5, 0.5512, 0.75, 1.0), nbp=3):
    out = {}
    for R in Rs:
        t0 = _t()
        st, warned = _warned(straight, nbp, R=R)
        bps = [float(s.par[0]) for s in st.branch_points]
        out[R] = {"bps": bps, "rel_err": [abs(b / ((n * PI) ** 3 * math.sqrt(R)) - 1) for n, b in enumerate(bps, 1)],
                  "found": len(bps), "wall": _t() - t0, "warnings": warned}
    return out


def _t_run(B, ds, limit, dsmax=2.0, nmx=2000):
    kw = {"RL0": limit} if ds < 0 else {"RL1": limit}
    e, warned = _warned(run, "rod", ICP=["T"], PAR={"B": B, "ENDBC": 0.0}, ISP=2, ILP=0, DS=ds,
                        DSMAX=dsmax, NMX=nmx, **kw, **consts())
    b = e[0]
    return {"bps": [float(s.par[2]) for s in b.solutions if s.ty_name == "BP"], "end": b.ty_names[-1],
            "T_end": float(b.par[-1, 2]), "steps": b.stats.steps, "engine": b.stats.seconds,
            "warnings": warned}


def tension(split=True):
    out = {"B0_down": _t_run(0.0, -0.5, -100.0), "B0_up": _t_run(0.0, 0.5, 100.0)}
    out["euler"] = {n: -(n * PI) ** 2 for n in (1, 2, 3)}
    out["formula_at_euler"] = {n: exact.branch_point(n, T=-(n * PI) ** 2) for n in (1, 2, 3)}
    out["formula_minus_n_at_euler"] = {n: exact.branch_point(-n, T=-(n * PI) ** 2) for n in (1, 2, 3)}
    ks = {}
    for n in (1, 2):
        s = np.linalg.svd(shooting_matrix(0.0, 0.0, 0, T=-(n * PI) ** 2, straight_rod=True), compute_uv=False)
        ks[n] = [float(x) for x in s[-3:] / s[0]]
    out["B0_smallest_sv_at_euler"] = ks
    if split:
        B = 1.0
        r = _t_run(B, -0.05, -45.0, dsmax=0.05)
        pred = sorted([(B - (n * PI) ** 3) / (n * PI) for n in (1, 2)]
                      + [-(B + (n * PI) ** 3) / (n * PI) for n in (1, 2)], reverse=True)
        r["predicted"] = pred
        r["err"] = [abs(a - b) for a, b in zip(r["bps"], pred)] if len(r["bps"]) == len(pred) else None
        out["B1_dsmax0.05"] = r
        out["B1_dsmax2"] = _t_run(B, -0.05, -45.0, dsmax=2.0)
    for T in (-5.0, 20.0):
        bmax = max(driver.DEFAULT_PARAMS["B"], 0) + 1.08 * exact.branch_point(3, T=T) + 50.0
        params = {**driver.DEFAULT_PARAMS, "T": T}
        st, warned = _warned(driver.straight_branch, params, consts(), nbp=3, B_max=bmax)
        bps = [float(s.par[0]) for s in st.branch_points]
        default_max = 1.08 * (3 * PI) ** 3 + 50.0
        out[f"B_at_T{T:g}"] = {"bps": bps, "formula": [exact.branch_point(n, T=T) for n in (1, 2, 3)],
                              "rel_err": [abs(b / exact.branch_point(n, T=T) - 1) for n, b in enumerate(bps, 1)],
                              "driver_default_B_max": default_max}
    return out


def tolerances(eps_list=(1e-10, 1e-12, 1e-13, 1e-14), ntst=16, ncol=6):
    out = {}
    for eps in eps_list:
        c = consts(EPSL=eps, EPSU=eps, NTST=ntst, NCOL=ncol)
        t0 = _t()
        row = {"branches": {}, "messages": []}
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            st = driver.straight_branch(dict(driver.DEFAULT_PARAMS), dict(c), nbp=6)
            s0 = st.diagram[0]
            row["straight"] = {"end": s0.ty_names[-1], "bps": len(st.branch_points), "steps": s0.stats.steps,
                               "message": s0.message}
            engine, steps = s0.stats.seconds, s0.stats.steps
            for n, bp in enumerate(st.branch_points, 1):
                try:
                    d = driver.helical_branch(bp, n, B_stop=driver.stop_for_radius(n), constants=dict(c))
                except Exception as exc:     # the driver gave up (e.g. no centred start point)
                    row["branches"][n] = {"points": 0, "message": f"{type(exc).__name__}: {exc}"}
                    continue
                b = d[0]
                engine += b.stats.seconds
                steps += b.stats.steps
                if len(b) == 0:
                    row["branches"][n] = {"points": 0, "message": b.message}
                    continue
                chk = branch_check(n, b.par[:, 0], driver.radius(b))
                row["branches"][n] = {"points": len(b), "end": b.ty_names[-1], "err": chk["err"],
                                      "reached": bool(abs(b.par[-1, 0] / driver.stop_for_radius(n) - 1) < 1e-9),
                                      "message": b.message}
        row["messages"] = sorted({str(w.message) for w in caught})
        row.update(engine=engine, wall=_t() - t0, steps=steps,
                   complete=len(st.branch_points) == 6 and all(
                       x.get("reached", False) for x in row["branches"].values()) and len(row["branches"]) == 6,
                   max_err=max((x["err"] for x in row["branches"].values() if "err" in x), default=None))
        out[eps] = row
    return out


def ntst_scan(ntsts=(5, 10, 20, 40, 80, 160, 200, 400), ncols=(4, 6)):
    out = []
    for ncol in ncols:
        for ntst in ntsts:
            c = consts(NTST=ntst, NCOL=ncol)
            st = driver.straight_branch(dict(driver.DEFAULT_PARAMS), dict(c), nbp=1)
            bp = st.branch_points[0]
            d = driver.helical_branch(bp, 1, B_stop=driver.stop_for_radius(1), constants=dict(c))
            b = d[0]
            chk = branch_check(1, b.par[:, 0], driver.radius(b))
            out.append({"NTST": ntst, "NCOL": ncol, "r_err": chk["err"], "bp_err": abs(bp.par[0] / PI ** 3 - 1),
                        "engine_b1": b.stats.seconds, "engine_straight": st.diagram[0].stats.seconds,
                        "points": len(b), "end": b.ty_names[-1]})
    return out


def errors():
    """Impossible requests: the exception type and message."""
    from coathanger.constants import ConstantsError
    from coathanger.runner import RunError
    out = {}
    try:
        run("rod", ICP=["B"], NCOL=9, NMX=3, DSMAX=1.0)
        out["NCOL=9"] = None
    except ConstantsError as exc:
        out["NCOL=9"] = {"type": type(exc).__name__, "key": getattr(exc, "key", None), "message": str(exc)}
    d = run("rod", ICP=["B"], NMX=5, DS=1.0, DSMAX=10.0, NPR=2, ISP=2)
    sol = d[0].solutions[-1]
    try:
        run(sol, ISW=-1)
        out["ISW=-1 at non-BP"] = None
    except RunError as exc:
        out["ISW=-1 at non-BP"] = {"type": type(exc).__name__, "label": sol.label, "ty": sol.ty_name,
                                   "message": str(exc)}
    return out

