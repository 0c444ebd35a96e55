"""Generate periodic_reference.json: special points of AUTO-07p's demos ab, lor, tor.

Run from tests/:  python -m reference.periodic_reference_data [ab] [lor] [tor]
(only the named demos are recomputed; the others are kept from the file).

Every value is computed by periodic_shooting (multiple shooting with the
variational equations, DOP853). A branch is continued at rtol = atol =
1e-11; each reported point is then relocated twice from the located one:
at rtol = atol = 1e-13 with K segments (the value written) and at 1e-12
with 2K segments; `accuracy` is the largest difference between the two (in
the parameter, the period and the multipliers, absolute, relative for
|mu| > 1). Runs follow the demos' .auto scripts and constants files.
"""

import json
import os
import pathlib
import sys
import tempfile

import numpy as np
import scipy.integrate as si
from scipy.optimize import brentq

from . import periodic_models as pm
from . import periodic_shooting as ps

OUT = pathlib.Path(__file__).with_name("periodic_reference.json")
CONT = 1e-11
FINE, CHECK = 1e-13, 1e-12


def _mu_list(mu):
    return [[float(z.real), float(z.imag)] for z in mu]


def _row(f, jac, kind, family, point, ipar, names, segments, *, test=None, how=""):
    """Relocate, measure, and estimate the accuracy of one special point (None if that fails)."""
    try:
        return _relocated_row(f, jac, kind, family, point, ipar, names, segments, test, how)
    except (ps.ConvergenceError, ValueError) as err:
        print(f"  {kind} near {names[ipar]} = {point.orbit.p[ipar]:.10g} not relocated: {err}",
              flush=True)
        return None


def _relocated_row(f, jac, kind, family, point, ipar, names, segments, test, how):
    key = test if test is not None else kind
    fine = ps.refine(f, jac, point, key, ipar, segments=segments, rtol=FINE, atol=FINE)
    check = ps.refine(f, jac, point, key, ipar, segments=2 * segments, rtol=CHECK, atol=CHECK)
    mf, mc = _sorted(fine.multipliers), _sorted(check.multipliers)
    scale = np.maximum(1.0, np.abs(mf))
    acc = {"parameter": abs(fine.orbit.p[ipar] - check.orbit.p[ipar]),
           "period": abs(fine.orbit.T - check.orbit.T),
           "multipliers": float(np.max(np.abs(mf - mc) / scale))}
    meas = ps.orbit_measures(f, fine.orbit, rtol=FINE, atol=FINE)
    log_det = _liouville(f, jac, fine.orbit)
    extra = {"liouville_log_det": log_det,
             "liouville_difference": float(abs(np.sum(np.log(np.abs(mf))) - log_det))}
    return extra | {
        "type": kind, "family": family,
        "par": {nm: float(v) for nm, v in zip(names, fine.orbit.p)},
        "continued": names[ipar],
        "period": float(fine.orbit.T),
        "u0": [float(v) for v in fine.orbit.u0],
        "multipliers": _mu_list(mf),
        "trivial_multiplier_error": float(abs(mf[0] - 1)),
        "l2_norm": meas["l2_norm"], "max": meas["max"], "min": meas["min"],
        "accuracy": float(max(acc.values())), "accuracy_parts": acc,
        "segments": segments, "how": how,
    }


def _sorted(mu):
    """Trivial first, then by decreasing modulus, conjugates with Im > 0 first."""
    rest = sorted(mu[1:], key=lambda z: (-round(abs(z), 10), -z.imag))
    return np.array([mu[0]] + rest)


def _hopf_row(f, jac, family, u, p, omega, names, ipar, how, p_check):
    lam = np.linalg.eigvals(jac(u, p))
    T = 2 * np.pi / omega
    crit = np.argmin(np.abs(lam - 1j * omega))
    others = [lam[i] for i in range(lam.size) if i != crit and abs(lam[i] + 1j * omega) > 1e-6]
    mu = np.array([1.0, 1.0] + [np.exp(z * T) for z in others], dtype=complex)
    return {"type": "HB", "family": family, "par": {nm: float(v) for nm, v in zip(names, p)},
            "continued": names[ipar], "period": float(T), "omega": float(omega),
            "u": [float(v) for v in u], "eigenvalues": _mu_list(lam),
            "multipliers": _mu_list(mu), "trivial_multiplier_error": 0.0,
            "accuracy": float(abs(p[ipar] - p_check)), "how": how}


def _located(branch, kind, p_away=None, ipar=0):
    pts = [s.point for s in branch.special if s.kind == kind]
    if p_away is not None:  # a pitchfork's vertex is not a fold
        pts = [q for q in pts if abs(q.orbit.p[ipar] - p_away) > 1e-6]
    return pts


# ---------------------------------------------------------------------------


AB_NAMES = ["PAR(1)", "PAR(2)", "PAR(3)"]


def ab_hopf_points():
    """HB points met by c.ab.2 (p1 from 0 to UZSTOP 0.25) from each labelled point of c.ab.1.

    c.ab.1 continues p2 from 8 (p1 = 0, u = 0) with UZR at p2 = 14 .. 17 and
    UZSTOP at 18. On the equilibrium curve, parametrised by s = u2:
    u1 = (1 + p3) s / p2, p1 = u1 e^{-s} / (1 - u1), trace f_u = -1 / (1 - u1)
    - (1 + p3) + p2 u1. The run from p1 = 0 stops where p1 first exceeds 0.25.
    """
    p3 = 3.0
    out = []
    for p2 in (8.0, 14.0, 15.0, 16.0, 17.0, 18.0):
        s = np.linspace(1e-9, p2 / (1 + p3) * (1 - 1e-9), 200001)
        u1 = (1 + p3) * s / p2
        p1 = u1 * np.exp(-s) / (1 - u1)
        s_stop = s[np.argmax(p1 > 0.25)]

        def trace(si, p2=p2):
            v = (1 + p3) * si / p2
            return -1 / (1 - v) - (1 + p3) + p2 * v

        tr = trace(s)
        for i in np.nonzero(np.sign(tr[1:]) != np.sign(tr[:-1]))[0]:
            if s[i] > s_stop:
                continue
            s0 = brentq(trace, s[i], s[i + 1], xtol=1e-15, rtol=1e-15)
            v = (1 + p3) * s0 / p2
            out.append((p2, np.array([v, s0]), v * np.exp(-s0) / (1 - v)))
    return out


def ab_demo():
    rows = []
    f, jac = pm.ab_f, pm.ab_jac
    k = 8
    for p2, u_guess, p1_closed in ab_hopf_points():
        family = f"ab: cycles from the HB at PAR(2) = {p2:g} (c.ab.3)"
        u, p, om, v = ps.hopf_point(f, jac, u_guess, [p1_closed, p2, 3.0], 0)
        rows.append(_hopf_row(f, jac, family, u, p, om, AB_NAMES, 0,
                              "Newton on the extended Hopf system; accuracy: against the "
                              "closed-form trace = 0 on the equilibrium curve", p1_closed))
        print(f"ab HB p2={p2:g}: p1={p[0]:.12f} T={2 * np.pi / om:.10f}", flush=True)
        T_hb = 2 * np.pi / om
        targets = [t for t in (2.0, 5.0, 10.0, 20.0, 50.0, 100.0) if t > 1.05 * T_hb][:2]
        orb = ps.orbit_from_hopf(f, jac, u, p, 0, om, v, 0.01, segments=k, rtol=CONT, atol=CONT)
        st = ps.start_point(f, jac, orb, 0, rtol=CONT, atol=CONT)
        if (orb.u0 - u) @ st.tangent[:2] < 0:
            st.tangent = -st.tangent
        br = ps.continue_orbits(f, jac, st, 0, ds=0.02, ds_max=0.25, steps=80, p_range=(0, 0.25),
                                T_max=1.02 * targets[-1], events=("LP",), min_cos=0.5,
                                rtol=CONT, atol=CONT)
        for q in _located(br, "LP"):
            rows.append(_row(f, jac, "LP", family, q, 0, AB_NAMES, k,
                             how="fold of cycles: zero of dp/ds (Illinois in arclength)"))
        periods = np.array([q.orbit.T for q in br.points])
        for target in targets:
            i = np.nonzero(periods >= target)[0]
            if i.size == 0:
                print(f"  period {target} not reached (max {periods.max():.4g})", flush=True)
                continue
            base = br.points[i[0] - 1]

            def test(q, target=target):
                return q.orbit.T - target

            h = ps.distance(br.points[i[0]].orbit, base.orbit, 0)
            q = ps.locate(f, jac, base, test, 0.0, h * 1.01, 0, rtol=CONT, atol=CONT)
            rows.append(_row(f, jac, "UZ", family, q, 0, AB_NAMES, k, test=test,
                             how=f"the orbit of period PAR(11) = {target:g} on the family"))
        last, before = br.points[-1], br.points[-2]
        if last.orbit.p[0] > 0.25 >= before.orbit.p[0]:
            # where c.ab.3 stops (UZSTOP PAR(1) = 0.25)
            h = ps.distance(last.orbit, before.orbit, 0)
            q = ps.locate(f, jac, before, _p1_at(0.25), 0.0, h * 1.01, 0, rtol=CONT, atol=CONT)
            rows.append(_row(f, jac, "UZ", family, q, 0, AB_NAMES, k, test=_p1_at(0.25),
                             how="the orbit at PAR(1) = 0.25 (c.ab.3's UZSTOP) on the family"))
        print(f"  {len(br.points)} points, T up to {periods.max():.4g}, "
              f"PAR(1) in [{min(q.orbit.p[0] for q in br.points):.6g}, "
              f"{max(q.orbit.p[0] for q in br.points):.6g}]", flush=True)
    return {"equations": "u1' = -u1 + p1 (1 - u1) exp(u2), u2' = -u2 + p1 p2 (1 - u1) exp(u2) - p3 u2",
            "runs": "ab.auto: c.ab.1 (PAR(2) from 8), c.ab.2 (PAR(1) from 0 at each label), "
                    "c.ab.3 (IPS=2, ICP=[1, 11]) from every HB; UZSTOP PAR(1) = 0.25, PAR(11) = 1000",
            "points": rows}


def _p1_at(value):
    def test(q):
        return q.orbit.p[0] - value
    return test


def _liouville(f, jac, orbit):
    """int_0^T trace f_u dt = log |prod mu| (det of the monodromy): independent of the QR."""
    n = orbit.u0.size

    def rhs(_t, y):
        return np.concatenate([f(y[:n], orbit.p), [np.trace(jac(y[:n], orbit.p))]])

    sol = si.solve_ivp(rhs, (0, orbit.T), np.concatenate([orbit.u0, [0.0]]), method="DOP853",
                       rtol=FINE, atol=FINE)
    return float(sol.y[n, -1])


# ---------------------------------------------------------------------------

LOR_NAMES = ["PAR(1)", "PAR(2)", "PAR(3)"]


def lor_demo(dat_path):
    """c.lor.1 from lor.dat (rho = 280) down to UZSTOP rho = 200, PD switching (c.lor.2, c.lor.3)."""
    f, jac = pm.lor_f, pm.lor_jac
    d = np.loadtxt(dat_path)
    T0, u0 = d[-1, 0] - d[0, 0], d[0, 1:]
    p = np.array([280.0, 8.0 / 3.0, 10.0])
    k = 2
    orb = ps.find_orbit(f, jac, u0, T0, p, segments=k, rtol=CONT, atol=CONT)
    st = ps.start_point(f, jac, orb, 0, direction=-1, rtol=CONT, atol=CONT)
    rows = []
    for level, name in enumerate(["c.lor.1: the family through lor.dat",
                                  "c.lor.2: the period-doubled family from PD1",
                                  "c.lor.3: the period-doubled family from PD2"]):
        br = ps.continue_orbits(f, jac, st, 0, ds=1.0 if level == 0 else 0.2, ds_max=5, steps=120,
                                p_range=(200, 281), events=("PD",), rtol=CONT, atol=CONT)
        pds = _located(br, "PD")
        print(f"lor level {level}: {len(br.points)} points, PD at "
              f"{[round(q.orbit.p[0], 8) for q in pds]}", flush=True)
        for q in pds:
            rows.append(_row(f, jac, "PD", name, q, 0, LOR_NAMES, k,
                             how="multiplier -1: zero of Re prod(mu_i + 1) (Illinois in arclength)"))
        if not pds or level == 2:
            break
        st = ps.period_doubled_start(f, jac, pds[0], 0, rtol=CONT, atol=CONT)
        k *= 2
    return {"equations": "x' = PAR(3) (y - x), y' = PAR(1) x - y - x z, z' = x y - PAR(2) z",
            "runs": "lor.auto: c.lor.1 from lor.dat (PAR(1) = 280 down to UZSTOP 200), c.lor.2 "
                    "(ISW=-1 at PD1), c.lor.3 (ISW=-1 at PD2); PAR(2) = 8/3, PAR(3) = 10",
            "points": rows}


# ---------------------------------------------------------------------------

TOR_NAMES = ["PAR(1)", "PAR(2)", "PAR(3)", "PAR(4)", "PAR(5)", "PAR(6)"]
TOR_P = np.array([-0.9, 0.5, -0.6, 0.6, 0.328578, 0.933578])


def tor_hopf_check(p):
    """The HB of u = 0 from the characteristic polynomial: a1 a2 = a0 (brentq in PAR(1))."""
    def g(nu):
        q = p.copy()
        q[0] = nu
        a = pm.tor_jac(np.zeros(3), q)  # lambda^3 + a2 lambda^2 + a1 lambda + a0
        a2, a0 = -np.trace(a), -np.linalg.det(a)
        a1 = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0] + a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0] \
            + a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
        return a2 * a1 - a0
    return brentq(g, -0.7, -0.5, xtol=1e-16, rtol=1e-15)


def tor_demo():
    f, jac = pm.tor_f, pm.tor_jac
    k = 2
    rows = []
    u, p, om, v = ps.hopf_point(f, jac, np.zeros(3), np.r_[-0.6, TOR_P[1:]], 0)
    fam0 = "tor: the equilibrium u = 0 (c.tor.1)"
    rows.append(_hopf_row(f, jac, fam0, u, p, om, TOR_NAMES, 0,
                          "Newton on the extended Hopf system; accuracy: against a1 a2 = a0 of the "
                          "characteristic polynomial", tor_hopf_check(TOR_P)))
    orb = ps.orbit_from_hopf(f, jac, u, p, 0, om, v, 0.01, segments=k, rtol=CONT, atol=CONT)
    st = ps.start_point(f, jac, orb, 0, rtol=CONT, atol=CONT)
    if (orb.u0 - u) @ st.tangent[:3] < 0:
        st.tangent = -st.tangent
    fam1 = "tor: cycles from HB1 (run 2: IPS=2, ICP=[1, 11])"
    br = ps.continue_orbits(f, jac, st, 0, ds=0.01, ds_max=0.05, steps=40, events=("LP", "BP"),
                            min_cos=0.5, rtol=CONT, atol=CONT)
    for kind in ("LP", "BP"):
        for q in _located(br, kind):
            rows.append(_row(f, jac, kind, fam1, q, 0, TOR_NAMES, k,
                             how={"LP": "fold of cycles: zero of dp/ds",
                                  "BP": "symmetry-breaking branch point: a nontrivial multiplier "
                                        "through +1 (zero of Re prod(mu_i - 1)), dp/ds != 0"}[kind]))
    bp = _located(br, "BP")[0]
    w = ps.branch_switch_tangent(f, jac, bp, 0, rtol=CONT, atol=CONT)
    st2 = ps.start_point(f, jac, bp.orbit, 0, tangent=w, rtol=CONT, atol=CONT)
    fam2 = "tor: the family switched at BP1 (run 3: ISW=-1)"
    br2 = ps.continue_orbits(f, jac, st2, 0, ds=0.01, ds_max=0.05, steps=60,
                             events=("TR", "PD"), p_range=(-0.95, -0.35), min_cos=0.5,
                             rtol=CONT, atol=CONT)
    for kind in ("TR", "PD"):
        for q in _located(br2, kind):
            rows.append(_row(f, jac, kind, fam2, q, 0, TOR_NAMES, k,
                             how={"TR": "complex pair through |mu| = 1: zero of "
                                        "Re prod_{i<j}(mu_i mu_j - 1)",
                                  "PD": "multiplier -1"}[kind]))
    print(f"tor: {len(br.points)} + {len(br2.points)} points", flush=True)
    return {"equations": "x' = (-(b + n) x + b y - a3 x^3 + b3 (y - x)^3) / r, y' = b x - (b + g) y "
                         "- z - b3 (y - x)^3, z' = y; (n, b, g, r, a3, b3) = PAR(1..6)",
            "runs": "tor.auto: c.tor (PAR(1) from -0.9), run 2 from HB1 (IPS=2), run 3 from BP1 "
                    "(ISW=-1, NMX=90)",
            "points": rows}


# ---------------------------------------------------------------------------


def _write_atomic(path, data):
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(data, fh, indent=1)
        fh.write("\n")
    os.replace(tmp, path)


def table(data):
    lines = [f"{'demo':4} {'type':4} {'continued':9} {'value':>19} {'period':>17}  "
             f"{'accuracy':>8}  multipliers (nontrivial)"]
    for name, demo in data["demos"].items():
        for r in demo["points"]:
            mu = " ".join(f"{complex(*z):.10g}" for z in r["multipliers"][1:])
            lines.append(f"{name:4} {r['type']:4} {r['continued']:9} "
                         f"{r['par'][r['continued']]:19.14f} {r['period']:17.12f}  "
                         f"{r['accuracy']:8.1e}  {mu}")
    return "\n".join(lines)


def recheck_2d_multipliers(rows, f, jac, segments=128):
    """Multipliers of 2-D rows again with many segments, checked by Liouville.

    In 2-D the nontrivial multiplier is exp(int_0^T trace f_u dt) exactly;
    that integral, summed over the segments of the corrected orbit, is
    independent of the periodic QR. The stored multipliers become the QR's
    at `segments` segments and the multipliers' accuracy their relative
    difference from exp(integral) (a contraction of 1e-18 over 8 segments
    leaves ~1e-2 relative error in the QR's, which the absolute comparison of
    two runs does not see).
    """
    for r in rows:
        if r["type"] == "HB":
            continue
        p = np.array(list(r["par"].values()))
        guess = ps.resample(f, jac, ps.Orbit(np.array(r["u0"])[None], r["period"], p), segments)
        try:
            orb = ps.find_orbit(f, jac, guess.x, r["period"], p, segments=segments,
                                rtol=FINE, atol=FINE)
        except ps.ConvergenceError:  # singular at fixed p (an LP): keep, bound by Liouville
            r["accuracy_parts"]["multipliers"] = max(r["accuracy_parts"]["multipliers"],
                                                     r["liouville_difference"])
            r["accuracy"] = float(max(r["accuracy_parts"].values()))
            continue
        mu = _sorted(ps.floquet(f, jac, orb, rtol=FINE, atol=FINE))
        log_mu = sum(_liouville(f, jac, ps.Orbit(x[None], orb.T / segments, p)) for x in orb.x)
        rel = float(abs(mu[1].real / np.exp(log_mu) - 1))
        r["multipliers"] = _mu_list(mu)
        r["trivial_multiplier_error"] = float(abs(mu[0] - 1))
        r["segments"] = segments
        r["liouville_log_det"] = float(log_mu)
        r["liouville_difference"] = float(abs(np.log(abs(mu[1])) - log_mu))
        r["accuracy_parts"]["multipliers"] = rel
        r["accuracy_parts"]["period"] = max(r["accuracy_parts"]["period"], abs(orb.T - r["period"]))
        r["accuracy"] = float(max(r["accuracy_parts"].values()))
        r["u0"] = [float(v) for v in orb.u0]
        r["how"] += f"; multipliers: periodic QR with {segments} segments, accuracy against Liouville"


def main(argv):
    if argv == ["ab-recheck"]:
        data = json.loads(OUT.read_text())
        recheck_2d_multipliers(data["demos"]["ab"]["points"], pm.ab_f, pm.ab_jac)
        _write_atomic(OUT, data)
        print(table(data))
        return
    which = set(argv) or {"ab", "lor", "tor"}
    unknown = which - {"ab", "lor", "tor"}
    if unknown:
        raise SystemExit(f"unknown demo(s) {sorted(unknown)}: choose from ab, lor, tor")
    dat = os.environ.get("LOR_DAT")
    if "lor" in which and not dat:
        raise SystemExit("set LOR_DAT to the path of AUTO-07p's demos/lor/lor.dat")
    demos = {}
    if "tor" in which:
        demos["tor"] = tor_demo()
    if "lor" in which:
        demos["lor"] = lor_demo(dat)
    if "ab" in which:
        demos["ab"] = ab_demo()
        demos["ab"]["points"] = [r for r in demos["ab"]["points"] if r is not None]
        recheck_2d_multipliers(demos["ab"]["points"], pm.ab_f, pm.ab_jac)
    for demo in demos.values():
        demo["points"] = [r for r in demo["points"] if r is not None]
    # read just before writing, so that runs of different demos merge
    data = json.loads(OUT.read_text()) if OUT.exists() else {"demos": {}}
    data["description"] = __doc__
    data["method"] = ps.__doc__
    data["demos"].update(demos)
    data["demos"] = {k: data["demos"][k] for k in sorted(data["demos"])}
    _write_atomic(OUT, data)
    print(table(data))


if __name__ == "__main__":
    main(sys.argv[1:])
