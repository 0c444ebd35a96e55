"""Past the Hopf point of the whirling rod: b1 at B = 35, gamma = 0.05, simulated in time.

The paper leaves open what happens past the Hopf point of b1 (its
Conclusion). For each reading of the centring row (the curvature, kappa1^t,
LINBC = ENDBC = 1; the moment, M1^t, LINBC = ENDBC = 3; docs/results.md) the
Hopf point omega_H is located on the branch by the secant method on the
rightmost Re lambda of the direct spectrum (stability.point_spectrum along a
continuation in omega), and the rod is simulated
(coathanger.rod.time_step, implicit midpoint) from the helix plus its
rightmost mode at several omega = omega_H + delta, and at one omega below
omega_H.

Measured: the perturbation's size A(t) = max_s |x(s, t) - x_helix(s)| (Gauss
points), its envelope E (the maximum of A over each period 2 pi / Im lambda),
the saturated amplitude (the mean of E over its first stretch of
SAT_PERIODS periods flat to SAT_TOL, else its flattest, with its relative spread there: past the Hopf the
envelope settles on the cycle's amplitude and, for the larger offsets,
leaves it later, docs/dynamics.md), its last value, and a Landau fit d ln E/dt = sigma - l E^2 over the periods after
the first: l > 0 is a supercritical Hopf with E -> sqrt(sigma / l), l < 0 a
subcritical one (fitted over the approach to the plateau). Then log E_sat against log delta, fitted by a line: its
slope is the exponent (1/2 for a supercritical Hopf). Below omega_H the
fitted eigenvalue of the trajectory is compared with the spectrum's.

A run counts as saturated when it completed and that spread is below SAT_TOL; the exponent is fitted
over the saturated runs only.

The default is the small quick run (``quick=1``: three offsets 0.05, 0.1,
0.2, t_end 100; minutes). The full run of docs/dynamics.md ("Past the Hopf
point") is ``--set quick=0`` (six offsets 0.025 to 0.6, t_end 300).
Both: NTST 16, NCOL 6, dt 0.05, start amplitude 0.08. Every setting can be changed: ``offsets`` (comma-separated
deltas), ``t_end``, ``dt``, ``amplitude`` (the start's max |x|), ``readings``
(``kappa1,M1``), ``below`` (the offset below omega_H), NTST, NCOL.
"""

from __future__ import annotations

import math

import numpy as np

from . import _scene

NAME = "dyn_hopf"
DESCRIPTION = "b1 (B = 35, gamma = 0.05) simulated past its Hopf point: amplitude vs time, saturated amplitude vs omega - omega_H"

B_FIX = 35.0
GAMMA = 0.05
#: the two readings of the centring row: name -> LINBC (= the dynamic ENDBC)
READINGS = {"kappa1": 1, "M1": 3}
#: secant starts for omega_H (docs/results.md locates it at 2.4283 and 1.7887)
HOPF_GUESS = {"kappa1": (2.4, 2.5), "M1": (1.75, 1.85)}

QUICK = {"NTST": 16, "NCOL": 6, "dt": 0.05, "offsets": (0.05, 0.1, 0.2), "t_end": 100.0,
         "amplitude": 0.08, "below": 0.2, "t_below": 10.0}
FULL = {"NTST": 16, "NCOL": 6, "dt": 0.05, "offsets": (0.025, 0.05, 0.1, 0.2, 0.4, 0.6),
        "t_end": 300.0, "amplitude": 0.08, "below": 0.2, "t_below": 20.0}
#: saturated: the envelope's spread (relative) over SAT_PERIODS periods is below this
SAT_TOL = 0.005
#: the periods over which saturation is judged
SAT_PERIODS = 10


def _floats(text):
    vals = tuple(float(x) for x in str(text).split(",") if x.strip())
    if not vals or not all(math.isfinite(v) for v in vals):
        raise ValueError("expected comma-separated finite numbers")
    return vals


def _readings(text):
    names = tuple(x.strip() for x in str(text).split(",") if x.strip())
    bad = [n for n in names if n not in READINGS]
    if not names or bad:
        raise ValueError(f"expected names among {', '.join(READINGS)}")
    return names


def _positive(text):
    v = float(text)
    if not (math.isfinite(v) and v > 0):
        raise ValueError("expected a positive number")
    return v


SETTINGS = {"quick": lambda t: bool(int(t)), "offsets": _floats, "readings": _readings,
            "t_end": _positive, "dt": _positive, "amplitude": _positive, "below": _positive,
            "t_below": _positive}


def _spectrum_right(sol, count=12):
    """The rightmost eigenvalue (Im >= 0) and its eigenfunction (12, nnodes)."""
    from coathanger.rod import stability
    sp = stability.point_spectrum(sol, count, eigenfunctions=True)
    lam = np.asarray(sp.eigenvalues)
    keep = [k for k in range(len(lam)) if lam[k].imag >= -stability.AXIS_TOL * (1 + abs(lam[k]))]
    k = max(keep, key=lambda j: lam[j].real)
    return complex(lam[k]), np.asarray(sp.eigenfunctions[k]).T


def _at(base, omega, linbc):
    from coathanger.rod import stability
    sol = stability.continue_to(base, "omega", float(omega), ds=0.05, dsmax=0.1)
    return stability.with_par(sol, damping=GAMMA, LINBC=float(linbc))


def locate_hopf(base, linbc, guess, rtol=1e-9, max_steps=12):
    """omega_H: Re lambda_rightmost(omega) = 0 by the secant method from two guesses.

    Returns (omega_H, lambda there, steps).
    """
    a, b = guess
    fa = _spectrum_right(_at(base, a, linbc))[0].real
    fb = _spectrum_right(_at(base, b, linbc))[0].real
    lam = None
    for step in range(1, max_steps + 1):
        c = b - fb * (b - a) / (fb - fa)
        lam = _spectrum_right(_at(base, c, linbc))[0]
        a, fa, b, fb = b, fb, c, lam.real
        if abs(b - a) <= rtol * abs(b):
            return b, lam, step
    raise RuntimeError(f"the Hopf point was not located in {max_steps} secant steps "
                       f"(last omega = {b:.12g}, Re lambda = {fb:.3g})")


def trajectory(sol, linbc, amplitude, t_end, dt):
    """Simulate sol plus amplitude x its rightmost mode; the perturbation's size per step.

    Returns a dict: t (n+1,), A (n+1,) = max over the Gauss points of
    |x - x_rest|, lambda (the spectrum's), fit (the eigenvalue fitted from the
    first samples while A < 100 A(0); None with fewer than 3), status.
    """
    from coathanger.dynamics import StepFailure, compile_step_model, fitted_eigenvalue, gauss_values
    from coathanger.rod import time_step as rts
    ncol, ntst = int(sol.ncol), int(sol.ntst)
    s = np.asarray(sol.t, float)
    mesh = s[::ncol]
    u = np.asarray(sol.u, float).T.copy()
    model = rts.step_model()
    par = model.par_vector()
    par[:len(sol.par)] = np.asarray(sol.par, float)
    par[rts.PARNAMES.index("ENDBC")] = float(linbc)
    par[rts.PARNAMES.index("dt")] = dt
    problem = compile_step_model(model)
    ts, rest, ug = rts.at_rest(problem, mesh, ncol, u, par)
    lam, v = _spectrum_right(sol)
    v = v / np.max(np.abs(v[0:3]))
    vg = gauss_values(mesh, ncol, v.real)[0] + 1j * gauss_values(mesh, ncol, v.imag)[0]
    ts.set_state(*rts.mode_start(rest, ug, par, v, vg, lam, amplitude, mesh=mesh))

    def dx():
        return ts.data[0:3] - ug[0:3]
    q, A, t = [dx().ravel()], [float(np.max(np.linalg.norm(dx(), axis=0)))], [0.0]
    nsteps = int(math.ceil(t_end / dt - 1e-9))
    status = "completed"
    try:
        for _ in range(nsteps):
            ts.advance(dt)
            d = dx()
            A.append(float(np.max(np.linalg.norm(d, axis=0))))
            t.append(float(ts.time))
            if A[-1] < 100 * A[0] and len(q) == len(A) - 1:
                q.append(d.ravel())
            if not math.isfinite(A[-1]):
                status = "diverged"
                break
    except StepFailure as exc:
        status = f"failed: {exc}"
    fit = fitted_eigenvalue(np.array(q), dt) if len(q) >= 3 else None
    return {"t": np.array(t), "A": np.array(A), "lambda": lam, "fit": fit, "status": status}


def envelope(t, A, period):
    """The maximum of A over each whole period: (centres (m,), maxima (m,)).

    The maximum is the vertex of the parabola through the largest sample and
    its neighbours: the largest sample alone jitters by O((Im lambda dt)^2)
    from period to period.
    """
    nper = int((t[-1] - t[0]) / period + 1e-9)
    tc, E = [], []
    for k in range(nper):
        idx = np.nonzero((t >= t[0] + k * period - 1e-12) & (t < t[0] + (k + 1) * period - 1e-12))[0]
        if not len(idx):
            continue
        j = idx[np.argmax(A[idx])]
        peak = float(A[j])
        if 0 < j < len(A) - 1:
            a, b, c = A[j - 1], A[j], A[j + 1]
            den = a - 2 * b + c
            if den < 0:
                peak = float(b - (c - a) ** 2 / (8 * den))
        tc.append(t[0] + (k + 0.5) * period)
        E.append(peak)
    return np.array(tc), np.array(E)


def landau_fit(tc, E, skip=2):
    """sigma, l of d ln E/dt = sigma - l E^2 (least squares over the periods after ``skip``)."""
    if len(E) < skip + 3:
        return None, None
    g = np.diff(np.log(E)) / np.diff(tc)
    e2 = (0.5 * (E[1:] + E[:-1])) ** 2
    g, e2 = g[skip:], e2[skip:]
    M = np.stack([np.ones_like(e2), -e2], axis=1)
    (sigma, ell), *_ = np.linalg.lstsq(M, g, rcond=None)
    return float(sigma), float(ell)


def plateau(E, width=SAT_PERIODS, skip=2, tol=None):
    """The first stretch of ``width`` periods (after ``skip``) flat to ``tol``, else the flattest.

    The first, not the flattest: past the Hopf the envelope can leave the
    cycle's plateau later for another flat stretch (docs/dynamics.md).
    Returns (its mean, its relative spread (max - min) / mean, its first
    index); (nan, inf, -1) when the run is shorter.
    """
    tol = SAT_TOL if tol is None else tol
    best = (math.nan, math.inf, -1)
    for i in range(skip, len(E) - width + 1):
        w = E[i:i + width]
        spread = float((w.max() - w.min()) / w.mean())
        if spread < tol:
            return float(w.mean()), spread, i
        if spread < best[1]:
            best = (float(w.mean()), spread, i)
    return best


def _config(settings):
    quick = settings.get("quick", True)
    cfg = dict(QUICK if quick else FULL)
    for k in ("NTST", "NCOL", "dt", "offsets", "t_end", "amplitude", "below", "t_below"):
        if k in settings:
            cfg[k] = settings[k]
    cfg["readings"] = tuple(settings.get("readings", tuple(READINGS)))
    cfg["quick"] = bool(quick)
    return cfg


def compute(settings):
    """The scene's numbers.

    Parameters
    ----------
    settings : dict
        The --set values (SETTINGS; NTST, NCOL; rod parameters are fixed at
        B = 35, gamma = 0.05, the paper's defaults otherwise).

    Returns
    -------
    dict
        JSON-ready: 'config'; 'readings', one per reading of the centring row:
        name, LINBC, omega_H, lambda_H, 'below' (omega, lambda, fitted
        lambda, t, A) and 'runs' (per omega: omega, delta, lambda, t, A
        (subsampled), envelope t and E, E_sat (the plateau), its spread, where
        it starts, the last E, saturated, the Landau sigma, l and
        sqrt(sigma / l), status);
        and per reading the log-log fit over the saturated runs of E_sat
        against delta ('exponent', 'prefactor').
    """
    from coathanger.rod import stability
    cfg = _config(settings)
    consts = {"NTST": int(cfg["NTST"]), "NCOL": int(cfg["NCOL"])}
    out = []
    base = stability.solution_on_branch("b1", {"B": B_FIX, "omega": 1.0, "damping": GAMMA}, consts)
    for name in cfg["readings"]:
        linbc = READINGS[name]
        wH, lamH, steps = locate_hopf(base, linbc, HOPF_GUESS[name])
        hopf_base = _at(base, wH, linbc)
        wb = wH - cfg["below"]
        tr = trajectory(_at(hopf_base, wb, linbc), linbc, 1e-6, cfg["t_below"], cfg["dt"])
        below = {"omega": wb, "lambda": [tr["lambda"].real, tr["lambda"].imag],
                 "fit": None if tr["fit"] is None else [tr["fit"].real, tr["fit"].imag],
                 "t": tr["t"][::4].tolist(), "A": tr["A"][::4].tolist(), "status": tr["status"]}
        runs = []
        for delta in cfg["offsets"]:
            w = wH + delta
            tr = trajectory(_at(hopf_base, w, linbc), linbc, cfg["amplitude"], cfg["t_end"], cfg["dt"])
            period = 2 * math.pi / abs(tr["lambda"].imag)
            tc, E = envelope(tr["t"], tr["A"], period)
            Esat, change, first = plateau(E)
            # the approach to the plateau only: the envelope may leave it later
            n = first + SAT_PERIODS if first >= 0 else len(E)
            sigma, ell = landau_fit(tc[:n], E[:n])
            sub = max(1, len(tr["t"]) // 2000)
            ok = tr["status"] == "completed" and change < SAT_TOL
            runs.append({"omega": w, "delta": delta, "lambda": [tr["lambda"].real, tr["lambda"].imag],
                         "saturated": bool(ok), "t": tr["t"][::sub].tolist(), "A": tr["A"][::sub].tolist(),
                         "envelope_t": tc.tolist(), "envelope": E.tolist(), "E_sat": Esat,
                         "E_sat_spread": change, "plateau_t": float(tc[first]) if first >= 0 else None,
                         "E_end": float(E[-1]) if len(E) else None, "landau_sigma": sigma, "landau_l": ell,
                         "landau_E": math.sqrt(sigma / ell) if sigma and ell and sigma / ell > 0 else None,
                         "status": tr["status"]})
        sat = [r for r in runs if r["saturated"]]
        d = np.array([r["delta"] for r in sat])
        es = np.array([r["E_sat"] for r in sat])
        exponent = prefactor = None
        if len(d) >= 2:
            slope, icpt = np.polyfit(np.log(d), np.log(es), 1)
            exponent, prefactor = float(slope), float(np.exp(icpt))
        out.append({"name": name, "LINBC": linbc, "omega_H": wH, "lambda_H": [lamH.real, lamH.imag],
                    "secant_steps": steps, "below": below, "runs": runs,
                    "exponent": exponent, "prefactor": prefactor})
    cfg["offsets"] = list(cfg["offsets"])
    cfg["readings"] = list(cfg["readings"])
    return {"config": cfg, "B": B_FIX, "gamma": GAMMA, "readings": out}


def draw(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    reads = result["readings"]
    fig, axes = plt.subplots(2, len(reads), figsize=(6.2 * len(reads), 8.5), squeeze=False)
    for j, r in enumerate(reads):
        ax = axes[0, j]
        for run in r["runs"]:
            line, = ax.semilogy(run["t"], np.minimum(run["A"], 10.0), lw=0.5, alpha=0.6)
            ax.semilogy(run["envelope_t"], run["envelope"], "-", color=line.get_color(),
                        label=f"δ = {run['delta']:g}: " + (f"E_sat = {run['E_sat']:.4g}" if run["saturated"]
                                                             else ("not saturated" if run["status"] == "completed"
                                                                   else "step failed")))
        b = r["below"]
        ax.semilogy(b["t"], b["A"], "k-", lw=0.6, label=f"δ = {b['omega'] - r['omega_H']:+.2g} (decays)")
        ax.set_xlabel("t")
        ax.set_ylabel("max_s |x − x_helix|")
        ax.set_title(f"centring row in {r['name']}ᵗ: ω_H = {r['omega_H']:.6f}")
        ax.legend(fontsize=7)
        ax = axes[1, j]
        sat = [run for run in r["runs"] if run["saturated"]]
        d = np.array([run["delta"] for run in sat])
        es = np.array([run["E_sat"] for run in sat])
        ax.loglog(d, es, "o", label="saturated")
        other = [run for run in r["runs"] if not run["saturated"] and run["status"] == "completed"]
        if other:
            ax.loglog([run["delta"] for run in other], [run["E_sat"] for run in other], "o", mfc="none",
                      label="no plateau (flattest stretch)")
        for run in r["runs"]:
            if run["status"] != "completed":
                ax.axvline(run["delta"], color="r", ls="--", lw=0.8)
        if r["exponent"] is not None:
            dd = np.geomspace(d.min(), d.max(), 20)
            ax.loglog(dd, r["prefactor"] * dd ** r["exponent"], "-",
                      label=f"fit: {r['prefactor']:.3g} δ^{r['exponent']:.3f}")
            ax.loglog(dd, es[0] * (dd / d[0]) ** 0.5, ":", color="gray", label="slope 1/2")
        ax.set_xlabel("δ = ω − ω_H")
        ax.set_ylabel("saturated amplitude")
        ax.legend(fontsize=8)
    fig.suptitle(f"b1, B = {result['B']:g}, γ = {result['gamma']:g}: past the Hopf point")
    fig.tight_layout()
    fig.savefig(path, dpi=110, format="png")
    plt.close(fig)


def main(argv=None):
    _scene.main(__import__(__name__, fromlist=["NAME"]), argv)


if __name__ == "__main__":
    main()
