"""The rod in time from a solution on a branch: ``coathanger.simulate`` (docs/dynamics.md).

The start is the rod on ``branch`` ('straight' or 'bN') at ``params``
(coathanger.rod.stability.solution_on_branch), put exactly at rest on its
mesh, plus ``amplitude`` times the K-th eigenfunction of its direct spectrum
(rightmost first). Steps of the implicit midpoint rule (coathanger.dynamics,
coathanger.rod.time_step) run to ``t_end``; Ctrl-C (KeyboardInterrupt) stops
between two steps and keeps what was computed. With ``out`` the run is
written atomically to ``out/simulation.npz`` (the states) and
``out/simulation.json`` (the summary).
"""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["simulate", "Simulation"]


@dataclass
class Simulation:
    """A computed trajectory.

    Attributes
    ----------
    times : array (nsaved,)
    states : array (nsaved, nnodes, 18)
        rod.py's states at the nodes: positions and directors at each time,
        forces and moments at the step's midpoint (docs/dynamics.md).
    s : array (nnodes,)
        The node coordinates.
    summary : dict
        What ``simulation.json`` holds: params, branch, perturbation,
        status ('completed', 'interrupted' or the failure), linear_fit, counts.
    """
    times: np.ndarray
    states: np.ndarray
    s: np.ndarray
    summary: dict = field(default_factory=dict)


def _number(name, value, positive=False):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value):
        raise ValueError(f"simulate: {name} = {value!r} must be a finite number")
    if positive and not value > 0:
        raise ValueError(f"simulate: {name} = {value!r} must be > 0")
    return float(value)


def _write_atomically(out, sim):
    os.makedirs(out, exist_ok=True)
    targets = [os.path.join(out, "simulation.npz"), os.path.join(out, "simulation.json")]
    tmps = []
    try:
        for path in targets:
            fd, tmp = tempfile.mkstemp(prefix=".simulation.", suffix=os.path.splitext(path)[1], dir=out)
            os.close(fd)
            tmps.append(tmp)
        with open(tmps[0], "wb") as f:
            np.savez_compressed(f, t=sim.times, u=sim.states, s=sim.s)
        with open(tmps[1], "w") as f:
            json.dump(sim.summary, f, indent=1)
        for tmp, path in zip(tmps, targets):
            os.replace(tmp, path)
    finally:
        for tmp in tmps:
            if os.path.exists(tmp):
                os.unlink(tmp)
    return targets


def simulate(branch="straight", params=None, *, perturb=1, amplitude=1e-6, t_end=10.0, dt=0.02,
             save_every=1, constants=None, out=None, progress=False) -> Simulation:
    """Simulate the rod from a branch solution plus a mode of its direct spectrum.

    Parameters
    ----------
    branch : str
        'straight' or 'bN'.
    params : dict
        Rod parameters (B, omega, T, chi, P, R, Gamma, damping, LINBC). The
        dynamic end condition is LINBC's when it is 0-3, else the branch's
        (straight: the pin y(1) = 0; bN: the centring condition).
    perturb : int or None
        K: the K-th eigenvalue with Im >= 0 of the start's direct spectrum,
        rightmost first (1-based); None: no perturbation.
    amplitude, t_end, dt : float
        The perturbation's size (max |x| of the mode; of a mode that leaves the
        centreline in place, such as torsion, max |d_ij|), the final time, the step.
    save_every : int
        Keep every this many steps.
    constants : dict
        NTST, NCOL, ... for the branch solution (its mesh is the stepper's).
    out : str or None
        Directory for simulation.npz and simulation.json (written atomically).
    progress : bool
        A line on stderr every 10 % of the run.

    Returns
    -------
    Simulation
    """
    from .dynamics import StepFailure, compile_step_model, fitted_eigenvalue, gauss_values
    from .rod import stability
    from .rod import time_step as rts
    params = dict(params or {})
    amplitude = _number("amplitude", amplitude)
    t_end = _number("t_end", t_end)
    if not t_end > 0:
        raise ValueError(f"simulate: t_end = {t_end!r} lies in the past (the start is t = 0)")
    dt = _number("dt", dt, positive=True)
    if isinstance(save_every, bool) or not isinstance(save_every, (int, np.integer)) or save_every < 1:
        raise ValueError(f"simulate: save_every = {save_every!r} must be a positive integer")
    if perturb is not None and (isinstance(perturb, bool) or not isinstance(perturb, (int, np.integer))
                                or perturb < 1):
        raise ValueError(f"simulate: perturb = {perturb!r} must be a positive integer (the K-th eigenvalue) or None")
    stability.parse_branch(branch)
    t0 = time.perf_counter()
    sol = stability.solution_on_branch(branch, params, constants)
    ncol, ntst = int(sol.ncol), int(sol.ntst)
    s = np.asarray(sol.t, float)
    mesh = s[::ncol]
    u = np.asarray(sol.u, float).T.copy()
    model = rts.step_model()
    par = model.par_vector()
    par[:len(sol.par)] = np.asarray(sol.par, float)
    linbc = par[rts.PARNAMES.index("LINBC")]
    if linbc >= 0:
        par[rts.PARNAMES.index("ENDBC")] = linbc
    par[rts.PARNAMES.index("dt")] = dt
    problem = compile_step_model(model)
    ts, rest, ug = rts.at_rest(problem, mesh, ncol, u, par)

    lam, by_directors = None, False
    if perturb is not None and amplitude != 0.0:
        sp = stability.point_spectrum(sol, max(12, 2 * perturb + 6), eigenfunctions=True)
        keep = [k for k in range(len(sp.eigenvalues))
                if sp.eigenvalues[k].imag >= -stability.AXIS_TOL * (1 + abs(sp.eigenvalues[k]))]
        def rightmost(k):
            z = sp.eigenvalues[k]
            re = z.real if abs(z.real) > 1e-8 * (1 + abs(z)) else 0.0   # on the axis: by |lambda|
            return -re, abs(z)
        keep.sort(key=rightmost)
        if perturb > len(keep):
            raise ValueError(f"simulate: perturb = {perturb}: only {len(keep)} eigenvalues with Im >= 0 "
                             "were computed")
        k = keep[perturb - 1]
        lam = complex(sp.eigenvalues[k])
        v = np.asarray(sp.eigenfunctions[k]).T
        size = np.max(np.abs(v[0:3]))
        # a mode that leaves the centreline in place (torsion of the straight rod) is sized
        # by its directors: its positions are roundoff
        by_directors = size <= 1e-8 * np.max(np.abs(v[9:18]))
        v = v / (np.max(np.abs(v[9:18])) if by_directors else size)
        vg = gauss_values(mesh, ncol, v.real)[0] + 1j * gauss_values(mesh, ncol, v.imag)[0]
        ts.set_state(*rts.mode_start(rest, ug, par, v, vg, lam, amplitude, mesh=mesh))

    nsteps = max(1, int(math.ceil(t_end / dt - 1e-9)))

    def perturbation():
        if by_directors:
            return (ts.u[9:18] - rest[9:18]).ravel()
        return (ts.data[0:3] - ug[0:3]).ravel()
    times, states, q = [0.0], [ts.u[:18].T.copy()], [perturbation()]
    status, halvings, newton = "completed", 0, 0
    try:
        for n in range(1, nsteps + 1):
            h = min(dt, t_end - ts.time)
            if h <= 1e-12 * dt:
                break
            st = ts.advance(h)
            halvings = max(halvings, st.halvings)
            newton += st.newton
            if st.halvings:
                print(f"simulate: t = {ts.time:.6g}: {st.message}", file=sys.stderr)
            q.append(perturbation())
            if n % save_every == 0 or n == nsteps:
                state = ts.u[:18].copy()      # rod.py's states (the rates are in ts.data)
                state[3:9] = ts.umid[3:9]      # forces and moments: at the midpoint
                times.append(ts.time)
                states.append(state.T.copy())
            if progress and n % max(1, nsteps // 10) == 0:
                print(f"simulate: t = {ts.time:.6g} of {t_end:g} ({time.perf_counter() - t0:.1f} s)",
                      file=sys.stderr)
    except KeyboardInterrupt:
        status = "interrupted"
    except StepFailure as exc:
        status = f"failed: {exc}"

    fit = None
    if lam is not None:
        qa = np.array(q)
        # the linear phase: while the perturbation is within 100 times its start
        size = np.max(np.abs(qa), axis=1)
        end = int(np.argmax(size > 100 * max(size[0], 1e-300))) or len(qa)
        if end >= 3:
            f = fitted_eigenvalue(qa[:end], dt)
            fit = {"lambda": [f.real, f.imag], "spectrum": [lam.real, lam.imag],
                   "samples": end}
    summary = {
        "params": {nm: float(par[i]) for i, nm in enumerate(rts.PARNAMES)},
        "branch": branch, "NTST": ntst, "NCOL": ncol,
        "perturb": perturb, "amplitude": amplitude, "dt": dt, "t_end": t_end,
        "t_reached": float(ts.time), "status": status, "steps": len(q) - 1,
        "max_halvings": halvings, "newton": newton,
        "linear_fit": fit, "seconds": time.perf_counter() - t0,
    }
    sim = Simulation(np.array(times), np.array(states), s, summary)
    if out is not None:
        _write_atomically(out, sim)
    return sim
