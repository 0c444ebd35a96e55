#!/usr/bin/env python3
"""The rod in time: simulated time per wall second against frequency error, coathanger and PyElastica.

The straight rod under tension T (B = omega = chi = gamma = 0, R = 1, the
paper's P = 0.001, Gamma = 1/1.3, pinned end), started along one mode with a
small amplitude; its frequency is fitted from the trajectory and compared with
the closed forms of Section 5.2 with the tension term (docs/rod-model notes):

* ``bending``: the lowest x-bending mode (pinned-pinned, sin(pi s)),
  mu^2 = (k^4 + T k^2) / (1 + P k^2), k = pi (a Rayleigh beam: rotary inertia P);
* ``torsion``: the lowest torsion mode (both ends' rotation about e3 held),
  mu = pi sqrt(Gamma / (2 P)), independent of T.

Both tools' trajectories go through the same estimator (:func:`fit_frequency`):
a least-squares fit of one damped sinusoid plus a constant to the samples
(all nodes, reduced to their two leading SVD components), started from a
two-term linear prediction. It measures the trajectory's own frequency, time
discretisation included (for coathanger's midpoint rule (2/dt) atan(mu dt/2)).

coathanger (``coathanger.simulate``): dt and NTST vary (NCOL fixed); the mode
is the direct spectrum's eigenfunction, its index found by matching the
spectrum to the closed form. PyElastica (optional, ``pip install
pyelastica`` or the ``bench`` extra): its Cosserat rod is extensible and
shearable, so the rod is given the same nondimensional bending stiffness,
line density and rotary inertia (L = rho A = E I = 1, radius 2 sqrt(P),
G = Gamma E / 2), its shear and stretch stiffnesses multiplied by ``stiff``
(1 = the physical rod) to approach the Kirchhoff limit, and the tension set as
an intrinsic axial strain (``rest_sigma``) so the rod is at rest, straight,
between its two pinned end nodes. The bending error then has a floor of about
k^2 E I / (2 stiff alpha G A) from shear (the Timoshenko correction, 1.3e-2 /
stiff here) that no mesh removes; torsion does not see it. The torsion rod's
end elements are clamped, so its length is n/(n-1) (the clamped span between
end-element centres is 1). Position Verlet at dt = cfl * 2 / omega_max (an
estimate of the highest frequency: axial, shear and rotational waves).

Timings: the wall seconds of the whole call (coathanger: branch solution and
spectrum included; PyElastica: rod set-up, its numba compilation excluded by a
warm-up run), the minimum of --repeat; "sim/s" is simulated time per wall
second of the stepping alone (coathanger: the call minus a one-step call).
"floor" (bending) is the Timoshenko estimate of the shear error,
k^6 / (2 S11 (k^4 + T k^2)) with S11 the rod's shear stiffness. The summary
gives, per mode and tool, the cheapest run whose error is below --target (1e-4).

    python benchmarks/rod_dynamics_vs_pyelastica.py --quick
    python benchmarks/rod_dynamics_vs_pyelastica.py --repeat 3 --json out/rod_dynamics.json
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import busy_fraction, write_json  # noqa: E402

MODES = ("bending", "torsion")
P_DEFAULT, GAMMA_DEFAULT = 0.001, 1.0 / 1.3


def exact_frequency(mode, T=0.0, P=P_DEFAULT, Gamma=GAMMA_DEFAULT):
    """The lowest frequency mu (lambda = i mu) of the straight rod, R = 1, under tension T."""
    k = math.pi
    if mode == "bending":
        return math.sqrt((k ** 4 + T * k ** 2) / (1.0 + P * k ** 2))
    if mode == "torsion":
        return k * math.sqrt(Gamma / (2.0 * P))
    raise ValueError(f"mode {mode!r}: expected one of {MODES}")


def fit_frequency(t, q):
    """Fit one damped sinusoid (plus a constant) to uniformly sampled trajectories.

    Parameters
    ----------
    t : array (n,)
        Sample times, uniformly spaced.
    q : array (n, m)
        The samples of m channels (e.g. a coordinate at every node).

    Returns
    -------
    complex
        lambda = sigma + i mu of q ~ c + Re(a e^{lambda t}), mu >= 0.
    """
    from scipy.optimize import least_squares
    t = np.asarray(t, float)
    q = np.asarray(q, float).reshape(len(t), -1)
    h = t[1] - t[0]
    if len(t) < 8 or not np.allclose(np.diff(t), h, rtol=1e-9, atol=0.0):
        raise ValueError("fit_frequency: needs at least 8 uniformly spaced samples")
    y = q - q.mean(axis=0)
    U, S, _ = np.linalg.svd(y, full_matrices=False)
    if not S[0] > 0:
        raise ValueError("fit_frequency: the trajectory does not move")
    keep = max(1, int(np.sum(S[:2] > 1e-6 * S[0])))
    y = U[:, :keep] * (S[:keep] / S[0])
    # start: y_{n+1} = a y_n + b y_{n-1} - c0 (all channels), its roots are the multipliers
    A = np.concatenate([np.stack([y[1:-1, j], y[:-2, j], np.ones(len(t) - 2)], axis=1) for j in range(keep)])
    rhs = np.concatenate([y[2:, j] for j in range(keep)])
    a, b, _ = np.linalg.lstsq(A, rhs, rcond=None)[0]
    rho = np.roots([1.0, -a, -b]).astype(complex)
    lam0 = np.log(rho[np.argmax(rho.imag)]) / h
    t0 = t - t[0]

    def residual(x):
        e = np.exp(x[0] * t0)
        basis = np.stack([e * np.cos(x[1] * t0), e * np.sin(x[1] * t0), np.ones_like(t0)], axis=1)
        coef = np.linalg.lstsq(basis, y, rcond=None)[0]
        return (basis @ coef - y).ravel()

    scale = max(abs(lam0), 1.0 / (t0[-1] or 1.0))
    sol = least_squares(residual, [lam0.real, abs(lam0.imag)], x_scale=[scale, scale],
                        xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return complex(sol.x[0], abs(sol.x[1]))


# ---------------------------------------------------------------- coathanger

_COATHANGER_CHANNEL = {"bending": 0, "torsion": 10}     # x, d12 among rod.py's 18 states
_MODE_INDEX = {}


def _coathanger_call(mode, T, dt, ntst, ncol, t_end, perturb, amplitude):
    import coathanger
    return coathanger.simulate("straight", {"T": T}, perturb=perturb, amplitude=amplitude,
                               t_end=t_end, dt=dt, constants={"NTST": ntst, "NCOL": ncol})


def coathanger_mode_index(mode, T, ntst, ncol, dt, tol=1e-6, kmax=10):
    """The K of ``coathanger.simulate(perturb=K)`` whose eigenvalue is the closed form's i mu."""
    key = (mode, T, ntst, ncol)
    if key not in _MODE_INDEX:
        mu = exact_frequency(mode, T)
        for K in range(1, kmax + 1):
            sim = _coathanger_call(mode, T, dt, ntst, ncol, 3 * dt, K, 1e-9)
            lam = complex(*sim.summary["linear_fit"]["spectrum"])
            if abs(lam - 1j * mu) < tol * mu:
                _MODE_INDEX[key] = K
                break
        else:
            raise RuntimeError(f"no eigenvalue within {tol:g} of {mu}i among the first {kmax} (NTST {ntst})")
    return _MODE_INDEX[key]


def run_coathanger(mode, T=10.0, dt=0.005, ntst=8, ncol=4, periods=2.0, amplitude=1e-5, repeat=1):
    """One coathanger run: fitted frequency, its error against the closed form, wall seconds."""
    mu = exact_frequency(mode, T)
    t_end = math.ceil(periods * 2 * math.pi / mu / dt - 1e-9) * dt      # whole steps: uniform samples
    K = coathanger_mode_index(mode, T, ntst, ncol, dt)
    walls, setups = [], []
    for _ in range(repeat):
        w0 = time.perf_counter()
        sim = _coathanger_call(mode, T, dt, ntst, ncol, t_end, K, amplitude)
        walls.append(time.perf_counter() - w0)
        w0 = time.perf_counter()
        _coathanger_call(mode, T, dt, ntst, ncol, dt, K, amplitude)
        setups.append(time.perf_counter() - w0)
    if sim.summary["status"] != "completed":
        raise RuntimeError(f"coathanger: {sim.summary['status']}")
    lam = fit_frequency(sim.times, sim.states[:, :, _COATHANGER_CHANNEL[mode]])
    wall, setup = min(walls), min(setups)
    steps = sim.summary["steps"]
    return {"tool": "coathanger", "mode": mode, "T": T, "NTST": ntst, "NCOL": ncol, "dt": dt,
            "steps": steps, "t_end": t_end, "mu_exact": mu, "mu": lam.imag, "sigma": lam.real,
            "error": abs(lam.imag - mu) / mu, "wall": wall, "setup": setup, "stepping": wall - setup,
            # the stepping's rate, when it stands out of the set-up's noise
            "sim_per_wall": (t_end - dt) / (wall - setup) if wall - setup > 0.05 * setup else None,
            "midpoint_mu": 2.0 / dt * math.atan(mu * dt / 2.0)}


# ---------------------------------------------------------------- PyElastica

def have_pyelastica():
    try:
        import elastica  # noqa: F401
    except ImportError:
        return False
    return True


def _pyelastica_rod(mode, T, n, stiff, amplitude, P=P_DEFAULT, Gamma=GAMMA_DEFAULT):
    """The nondimensional rod (L = rho A = E I = 1) in PyElastica, started along the mode."""
    import elastica as ea

    class Sim(ea.BaseSystemCollection, ea.Constraints):
        pass

    radius = 2.0 * math.sqrt(P)                        # I / A = radius^2 / 4 = P
    area = math.pi * radius ** 2
    inertia = area ** 2 / (4 * math.pi)
    E = 1.0 / inertia
    length = 1.0 if mode == "bending" else n / (n - 1.0)
    rod = ea.CosseratRod.straight_rod(n, np.zeros(3), np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]),
                                      length, radius, 1.0 / area, youngs_modulus=E,
                                      shear_modulus=Gamma * E / 2.0)
    rod.shear_matrix[...] *= stiff
    rod.rest_sigma[2, :] = -T / rod.shear_matrix[2, 2, :]      # tension T at rest, straight
    if mode == "bending":
        z = rod.position_collection[2].copy()
        rod.position_collection[0] = amplitude * np.sin(math.pi * z / length)
        d = np.diff(rod.position_collection, axis=1)
        th = np.arctan2(d[0], d[2])                    # d3 along each element: no shear strain
        Q = np.zeros((3, 3, n))
        Q[0, 0], Q[0, 2] = np.cos(th), -np.sin(th)
        Q[1, 1] = 1.0
        Q[2, 0], Q[2, 2] = np.sin(th), np.cos(th)
        selector = np.array([True, False, True])       # hinges about e2, as the paper's ends
    else:
        phi = amplitude * np.sin(math.pi * np.arange(n) / (n - 1.0))
        Q = np.zeros((3, 3, n))
        Q[0, 0], Q[0, 1] = np.cos(phi), np.sin(phi)
        Q[1, 0], Q[1, 1] = -np.sin(phi), np.cos(phi)
        Q[2, 2] = 1.0
        selector = np.array([True, True, True])
    rod.director_collection[...] = Q
    sim = Sim()
    sim.append(rod)
    sim.constrain(rod).using(ea.GeneralConstraint, constrained_position_idx=(0, -1),
                             constrained_director_idx=(0, -1),
                             translational_constraint_selector=np.array([True, True, True]),
                             rotational_constraint_selector=selector)
    sim.finalize()
    dx = length / n
    S, Bm = rod.shear_matrix[:, :, 0], rod.bend_matrix[:, :, 0]
    rhoA, rhoI = 1.0, P
    omega_max = math.sqrt(max(4 * S[2, 2] / (rhoA * dx ** 2), 4 * S[0, 0] / (rhoA * dx ** 2),
                              S[0, 0] / rhoI + 4 * Bm[0, 0] / (rhoI * dx ** 2),
                              4 * Bm[2, 2] / (2 * rhoI * dx ** 2)))
    return sim, rod, omega_max


def _pyelastica_once(mode, T, n, stiff, periods, cfl, amplitude, samples_per_period=40):
    import elastica as ea
    mu = exact_frequency(mode, T)
    t_end = periods * 2 * math.pi / mu
    w0 = time.perf_counter()
    sim, rod, omega_max = _pyelastica_rod(mode, T, n, stiff, amplitude)
    dt = cfl * 2.0 / omega_max
    every = max(1, int(round(2 * math.pi / mu / samples_per_period / dt)))
    nsteps = int(math.ceil(t_end / (every * dt))) * every
    stepper = ea.PositionVerlet()

    def sample():
        return rod.position_collection[0].copy() if mode == "bending" else rod.director_collection[0, 1].copy()
    ts, qs = [0.0], [sample()]
    t = 0.0
    w1 = time.perf_counter()
    for i in range(1, nsteps + 1):
        t = stepper.step(sim, t, dt)
        if i % every == 0:
            q = sample()
            if not np.all(np.isfinite(q)) or np.max(abs(q)) > 100 * amplitude:
                return {"unstable": True, "dt": dt, "steps": i}
            ts.append(i * dt)
            qs.append(q)
    w2 = time.perf_counter()
    return {"t": np.array(ts), "q": np.array(qs), "dt": dt, "steps": nsteps, "t_end": nsteps * dt,
            "wall": w2 - w0, "stepping": w2 - w1, "shear_stiffness": float(rod.shear_matrix[0, 0, 0])}


def run_pyelastica(mode, T=10.0, n=50, stiff=100.0, periods=2.0, cfl=0.5, amplitude=1e-5, repeat=1):
    """One PyElastica run: fitted frequency, its error against the closed form, wall seconds."""
    mu = exact_frequency(mode, T)
    runs = [_pyelastica_once(mode, T, n, stiff, periods, cfl, amplitude) for _ in range(repeat)]
    row = {"tool": "pyelastica", "mode": mode, "T": T, "n_elem": n, "stiff": stiff, "cfl": cfl,
           "dt": runs[0]["dt"], "steps": runs[0]["steps"], "mu_exact": mu}
    if runs[0].get("unstable"):
        row.update(unstable=True, error=None, wall=None)
        return row
    lam = fit_frequency(runs[0]["t"], runs[0]["q"])
    wall = min(r["wall"] for r in runs)
    if mode == "bending":
        # Timoshenko: k^4 E I -> k^4 E I / (1 + k^2 E I / S11) lowers mu by about this
        k = math.pi
        row["shear_floor"] = 0.5 * k ** 6 / (runs[0]["shear_stiffness"] * (k ** 4 + T * k ** 2))
    row.update(t_end=runs[0]["t_end"], mu=lam.imag, sigma=lam.real, error=abs(lam.imag - mu) / mu,
               wall=wall, stepping=min(r["stepping"] for r in runs),
               sim_per_wall=runs[0]["t_end"] / min(r["stepping"] for r in runs))
    return row


def warm_up_pyelastica():
    """Compile PyElastica's numba kernels once (not timed with the runs)."""
    w0 = time.perf_counter()
    for mode in MODES:
        _pyelastica_once(mode, 1.0, 8, 1.0, 0.05, 0.5, 1e-5)
    return time.perf_counter() - w0


# ---------------------------------------------------------------- tables

def _floats(s, kind=float):
    return [kind(x) for x in s.split(",") if x.strip()]


def _print_coathanger(rows):
    print(f"{'mode':8s} {'NTST':>4s} {'NCOL':>4s} {'dt':>9s} {'steps':>6s} {'mu fitted':>17s} "
          f"{'rel error':>9s} {'order':>5s} {'sigma':>9s} {'wall s':>7s} {'setup s':>7s} {'sim/s':>8s}")
    prev = {}
    for r in rows:
        key = (r["mode"], r["NTST"], r["NCOL"])
        order = ""
        if key in prev and prev[key]["error"] > 0 and r["error"] > 0:
            order = f"{math.log(prev[key]['error'] / r['error']) / math.log(prev[key]['dt'] / r['dt']):5.2f}"
        prev[key] = r
        print(f"{r['mode']:8s} {r['NTST']:4d} {r['NCOL']:4d} {r['dt']:9.3g} {r['steps']:6d} {r['mu']:17.12f} "
              f"{r['error']:9.2e} {order:>5s} {r['sigma']:9.1e} {r['wall']:7.2f} {r['setup']:7.2f} "
              + (f"{r['sim_per_wall']:8.3g}" if r["sim_per_wall"] is not None else f"{'-':>8s}"))


def _print_pyelastica(rows):
    print(f"{'mode':8s} {'n':>4s} {'stiff':>6s} {'dt':>9s} {'steps':>8s} {'mu fitted':>17s} "
          f"{'rel error':>9s} {'floor':>8s} {'sigma':>9s} {'wall s':>7s} {'sim/s':>8s}")
    for r in rows:
        if r.get("unstable"):
            print(f"{r['mode']:8s} {r['n_elem']:4d} {r['stiff']:6g} {r['dt']:9.3g} {r['steps']:8d}  unstable")
            continue
        floor = f"{r['shear_floor']:8.1e}" if "shear_floor" in r else f"{'-':>8s}"
        print(f"{r['mode']:8s} {r['n_elem']:4d} {r['stiff']:6g} {r['dt']:9.3g} {r['steps']:8d} {r['mu']:17.12f} "
              f"{r['error']:9.2e} {floor} {r['sigma']:9.1e} {r['wall']:7.2f} {r['sim_per_wall']:8.3g}")


def cheapest(rows, mode, target):
    """The run of least wall time whose error is below target, or None."""
    ok = [r for r in rows if r["mode"] == mode and r.get("error") is not None and r["error"] < target]
    return min(ok, key=lambda r: r["wall"]) if ok else None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--modes", default="bending,torsion")
    ap.add_argument("--T", type=float, default=10.0, help="the tension (nondimensional)")
    ap.add_argument("--periods", type=float, default=2.0, help="simulated span, in periods of the mode")
    ap.add_argument("--steps-per-period", default="50,100,200,400",
                    help="coathanger's dt ladder: dt = period / m")
    ap.add_argument("--ntst", default="8,16")
    ap.add_argument("--ncol", type=int, default=4)
    ap.add_argument("--n-elem", default="25,50,100,200", help="PyElastica's element counts")
    ap.add_argument("--stiff", default="1,100,1000",
                    help="PyElastica's shear/stretch stiffness factors (1: the physical rod)")
    ap.add_argument("--cfl", type=float, default=0.5, help="PyElastica's dt as a fraction of 2/omega_max")
    ap.add_argument("--target", type=float, default=1e-4)
    ap.add_argument("--repeat", type=int, default=1, help="best of N wall times")
    ap.add_argument("--no-pyelastica", action="store_true")
    ap.add_argument("--quick", action="store_true", help="short ladders")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    if args.quick:       # shorter ladders, where not given
        for name, short in (("steps_per_period", "50,100,200"), ("ntst", "8"), ("n_elem", "25,50"),
                            ("stiff", "1,100")):
            if getattr(args, name) == ap.get_default(name):
                setattr(args, name, short)
    modes = [m for m in args.modes.split(",") if m]
    for m in modes:
        exact_frequency(m)
    if args.repeat < 1:
        ap.error("--repeat must be >= 1")

    out = {"load_before": os.getloadavg(), "busy_before": busy_fraction(), "args": vars(args),
           "coathanger": [], "pyelastica": []}
    print(f"load average {out['load_before'][0]:.2f} {out['load_before'][1]:.2f} {out['load_before'][2]:.2f}, "
          f"busy {100 * (out['busy_before'] or 0):.0f} %")
    print(f"straight rod, T = {args.T:g}, P = {P_DEFAULT:g}, Gamma = 1/1.3, R = 1; "
          + ", ".join(f"{m}: mu = {exact_frequency(m, args.T):.12f}" for m in modes))

    print("\ncoathanger.simulate (implicit midpoint rule, Rothe)")
    for mode in modes:
        period = 2 * math.pi / exact_frequency(mode, args.T)
        for ntst in _floats(args.ntst, int):
            for m in _floats(args.steps_per_period, int):
                r = run_coathanger(mode, args.T, period / m, ntst, args.ncol, args.periods, repeat=args.repeat)
                out["coathanger"].append(r)
        _print_coathanger([r for r in out["coathanger"] if r["mode"] == mode])

    if args.no_pyelastica:
        print("\nPyElastica: skipped (--no-pyelastica)")
    elif not have_pyelastica():
        print("\nPyElastica: skipped, not installed (pip install pyelastica, or the 'bench' extra)")
        out["pyelastica_skipped"] = "not installed"
    else:
        import elastica
        version = getattr(elastica, "__version__", None)
        if version is None:
            from importlib.metadata import version as _v
            version = _v("pyelastica")
        out["pyelastica_version"] = version
        out["pyelastica_warm_up"] = warm_up_pyelastica()
        print(f"\nPyElastica {version} (position Verlet, cfl {args.cfl:g}; numba warm-up "
              f"{out['pyelastica_warm_up']:.1f} s, not counted)")
        for mode in modes:
            for stiff in _floats(args.stiff):
                for n in _floats(args.n_elem, int):
                    out["pyelastica"].append(run_pyelastica(mode, args.T, n, stiff, args.periods, args.cfl,
                                                            repeat=args.repeat))
            _print_pyelastica([r for r in out["pyelastica"] if r["mode"] == mode])

    print(f"\nwall time to a relative frequency error below {args.target:g} (the cheapest run of the ladders)")
    out["summary"] = []
    for mode in modes:
        for tool in ("coathanger", "pyelastica"):
            best = cheapest(out[tool], mode, args.target)
            if best is None:
                errs = [r["error"] for r in out[tool] if r["mode"] == mode and r.get("error") is not None]
                print(f"  {mode:8s} {tool:11s} not reached" + (f" (best error {min(errs):.2e})" if errs else ""))
                out["summary"].append({"mode": mode, "tool": tool, "reached": False})
                continue
            cfg = (f"NTST {best['NTST']}, NCOL {best['NCOL']}, dt {best['dt']:.3g}" if tool == "coathanger"
                   else f"n {best['n_elem']}, stiff {best['stiff']:g}, dt {best['dt']:.3g}")
            print(f"  {mode:8s} {tool:11s} {best['wall']:7.2f} s (stepping {best['stepping']:.2f} s)  "
                  f"error {best['error']:.1e}  ({cfg}, {best['steps']} steps)")
            out["summary"].append({"mode": mode, "tool": tool, "reached": True, "wall": best["wall"],
                                   "error": best["error"], "run": best})

    out["load_after"], out["busy_after"] = os.getloadavg(), busy_fraction()
    print(f"\nload average after {out['load_after'][0]:.2f}, busy {100 * (out['busy_after'] or 0):.0f} %")
    if args.json:
        write_json(args.json, out)


if __name__ == "__main__":
    main()
