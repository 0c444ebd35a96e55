"""Implicit time steps by Rothe's method (coathanger.dynamics, fortran/engine/time_stepping.f90).

The damped string w_tt + c w_t = w_ss, w(0) = w(1) = 0 (problems/wave.py)
against its exact standing waves, and against the exact solution of the
midpoint rule in time (a rotation by 2 atan(pi dt / 2) per step of the
sin(pi s) mode: the step BVP is solved exactly in s by a multiple of
sin(pi s), so what remains is the collocation's error in s).
"""

import numpy as np
import pytest

from coathanger.dynamics import StepFailure, TimeStepper, compile_step_model, fitted_eigenvalue, gauss_values
from coathanger.engine import node_coordinates
from coathanger.problems.wave import standing_wave, step_model


@pytest.fixture(scope="module")
def wave():
    m = step_model()
    return m, compile_step_model(m)


def _string(wave, ntst, ncol, c=0.0, **kw):
    """A stepper at t = 0 on the standing wave sin(pi s) at rest, and its node and Gauss coordinates."""
    m, prob = wave
    t = np.linspace(0.0, 1.0, ntst + 1)
    s = node_coordinates(t, ncol)
    w, ws, _ = standing_wave(s, 0.0, c)
    u = np.vstack([w, ws])
    ug, _, sg = gauss_values(t, ncol, u)
    _, _, wt = standing_wave(sg, 0.0, c)
    ts = TimeStepper(prob, t, ncol, m.par_vector(c=c), "dt", **kw)
    ts.set_state(u, np.stack([ug[0], wt]), np.zeros((2, 2)))
    return ts, s, sg


def _gauss_weights(t, ncol):
    """Gauss-Legendre weights of every interval (numpy's rule, independent of the engine's), (ncol, ntst)."""
    _, w = np.polynomial.legendre.leggauss(ncol)
    return 0.5 * w[:, None] * np.diff(t)[None, :]


def _order(h, err):
    return np.polyfit(np.log(h), np.log(err), 1)[0]


def test_gauss_points_are_gauss_legendre(wave):
    t = np.array([0.0, 0.3, 1.0])
    _, _, sg = gauss_values(t, 3, np.zeros((1, 7)))
    z, _ = np.polynomial.legendre.leggauss(3)
    expect = t[:-1][None, :] + 0.5 * (z[:, None] + 1) * np.diff(t)[None, :]
    assert np.allclose(sg, expect, rtol=0, atol=1e-15)


@pytest.mark.parametrize("c", [0.0, 0.7])
def test_order_two_in_dt(wave, c):
    # NTST = 16, NCOL = 4: the error in s (~1e-9) is far below the scheme's in t
    T = 0.75
    errs = []
    dts = [0.05, 0.025, 0.0125]
    for dt in dts:
        ts, s, sg = _string(wave, 16, 4, c)
        st = ts.advance(dt, int(round(T / dt)))
        assert st.halvings == 0 and st.substeps == int(round(T / dt))
        assert ts.time == pytest.approx(T, rel=1e-14)
        w, _, wt = standing_wave(sg, T, c)
        errs.append(max(np.max(abs(ts.data[0] - w)), np.max(abs(ts.data[1] - wt))))
    p = _order(dts, errs)
    assert 1.9 < p < 2.1, (errs, p)
    assert errs[-1] < 1e-3


@pytest.mark.parametrize("ncol", [2, 3])
def test_order_in_ntst(wave, ncol):
    dt, n = 0.05, 15
    theta = 2 * np.arctan(np.pi * dt / 2)
    a = np.cos(n * theta)
    ntsts = [4, 8, 16, 32]
    errs = []
    for ntst in ntsts:
        ts, s, sg = _string(wave, ntst, ncol)
        ts.advance(dt, n)
        errs.append(np.max(abs(ts.data[0] - a * np.sin(np.pi * sg))))
    # at the Gauss points (where the data live) the collocation's uniform order NCOL + 1
    p = _order(1.0 / np.array(ntsts), errs)
    assert p > ncol + 1 - 0.25, (errs, p)


def _energy(ts, ncol):
    """E = 1/2 sum over Gauss points of weight (v^2 + w_s^2), w_s the derivative of the nodal w."""
    wg = _gauss_weights(ts.t, ncol)
    _, dw, _ = gauss_values(ts.t, ncol, ts.u[0:1])
    return 0.5 * np.sum(wg * (ts.data[1] ** 2 + dw[0] ** 2))


def test_energy_conserved_to_roundoff(wave):
    # The midpoint rule keeps every quadratic invariant of a linear system;
    # for the collocation in s that invariant is the Gauss-quadrature
    # energy above (docs/dynamics.md derives it). Each step rounds values of
    # size sqrt(E) with a relative error ~ eps times the step BVP's
    # condition (~1e2 here: 4/dt^2 against 1/h^2); 100 steps, margin 10.
    ncol, nsteps = 4, 100
    ts, _, _ = _string(wave, 16, ncol)
    e0 = _energy(ts, ncol)
    energies, vmax = [e0], 0.0
    for _ in range(nsteps):
        ts.advance(0.05)
        energies.append(_energy(ts, ncol))
        vmax = max(vmax, abs(ts.data[1]).max())
    drift = np.max(abs(np.array(energies) - e0))
    assert drift < 10 * nsteps * 1e2 * np.finfo(float).eps * e0, drift
    # not a trivially constant quantity: the motion moved it between v and w_s
    assert vmax > 3.0


def test_damped_energy_balance(wave):
    # E(t+dt) - E(t) = -c dt sum weight V^2, V the midpoint velocity: exact for the scheme
    ncol, c, dt = 3, 0.7, 0.04
    ts, _, _ = _string(wave, 12, ncol, c)
    wg = _gauss_weights(ts.t, ncol)
    e = _energy(ts, ncol)
    worst = 0.0
    for _ in range(50):
        v_old = ts.data[1].copy()
        ts.advance(dt)
        e_new = _energy(ts, ncol)
        vmid = 0.5 * (v_old + ts.data[1])
        loss = c * dt * np.sum(wg * vmid ** 2)
        assert e_new < e
        worst = max(worst, abs(e_new - e + loss))
        e = e_new
    assert worst < 10 * 1e2 * np.finfo(float).eps * _energy(_string(wave, 12, ncol, c)[0], ncol), worst


def test_newton_failure_halves_and_reports(wave):
    # itmax = 1: a correction is never confirmed small, so every attempt fails
    ts, _, _ = _string(wave, 8, 3, itmax=1, max_halvings=3)
    u0 = ts.u.copy()
    with pytest.raises(StepFailure, match="failed after 3 halvings") as exc:
        ts.advance(0.05, 4)
    assert exc.value.time == 0.0 and ts.time == 0.0
    assert np.array_equal(ts.u, u0)


def test_failure_keeps_the_steps_done(wave):
    ts, _, _ = _string(wave, 8, 3)
    ts.advance(0.05, 3)
    u3 = ts.u.copy()
    ts.itmax = 1
    with pytest.raises(StepFailure) as exc:
        ts.advance(0.05, 2)
    assert exc.value.time == pytest.approx(0.15, rel=1e-14)
    assert np.array_equal(ts.u, u3)


def test_bad_input(wave):
    m, prob = wave
    ts, _, _ = _string(wave, 8, 3)
    with pytest.raises(ValueError, match="dt"):
        ts.advance(0.0)
    with pytest.raises(ValueError, match="dt"):
        ts.advance(float("nan"))
    with pytest.raises(ValueError, match="data has shape"):
        ts.set_state(ts.u, np.zeros((2, 3, 7)), np.zeros((2, 2)))
    bad = TimeStepper(prob, [0.0, 0.6, 0.5, 1.0], 3, m.par_vector(), "dt")
    bad.set_state(np.zeros((2, 10)), np.zeros((2, 3, 3)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="mesh must increase"):
        bad.advance(0.1)
    with pytest.raises(ValueError, match="unknown parameter"):
        TimeStepper(prob, [0.0, 1.0], 3, m.par_vector(), "tau")


def test_model_with_data_checks():
    from coathanger.symbolic import Model, generate_fortran
    from coathanger.symbolic.fortran_dynamic import generate_fortran_dynamic
    m = step_model()
    with pytest.raises(ValueError, match="generate_fortran_dynamic"):
        generate_fortran(m)
    with pytest.raises(ValueError, match="eval"):
        m.eval_f([0, 0])
    src = generate_fortran_dynamic(m)
    assert "wave_step_dfunc" in src and "wave_step_dupdate" in src
    with pytest.raises(ValueError, match="update has 1 components"):
        Model("x", ["a"], datanames=["b", "c"], parnames=["p"], f=lambda u, p, d: [d.b],
              bc=lambda u0, u1, p, d0, d1: [u0.a], update=lambda u, p, d: [u.a])
    with pytest.raises(ValueError, match="undeclared"):
        Model("x", ["a"], parnames=["p"], f=["b"], bc=["a(0)"])
    with pytest.raises(ValueError, match="update needs declared datanames"):
        Model("x", ["a"], parnames=["p"], f=["a"], bc=["a(0)"], update=["a"])
    # data names in strings: at points in f, at the ends in bc
    m2 = Model("y", ["a"], datanames=["b"], parnames=["p"], f=["a + b"], bc=["a(0) - b(0)"], update=["2*a - b"])
    assert m2.bc[0] == m2.u0.a - m2.d0.b and m2.f[0] == m2.u.a + m2.d.b


# ---------------------------------------------------------------- the rod

@pytest.fixture(scope="module")
def rod_step():
    from coathanger.rod.time_step import step_model
    m = step_model()
    return m, compile_step_model(m)


def _rod_at_rest(rod_step, u, mesh, ncol, par):
    from coathanger.rod.time_step import at_rest
    return at_rest(rod_step[1], mesh, ncol, u, par)


def test_rod_step_is_the_statics_without_inertia(rod_step):
    # the generated step's f and bc at inertia = 0 are rod.py's statics, through the stepper:
    # from the exact helix (an exact solution of the statics) Newton moves only by the
    # collocation's error
    from coathanger.rod import exact
    m, _ = rod_step
    mesh = np.linspace(0.0, 1.0, 17)
    s = node_coordinates(mesh, 6)
    u = exact.helix_at_B(1, 35.0, omega=1.0).state(s)
    par = m.par_vector(B=35.0, omega=1.0, damping=0.05, ENDBC=1.0, dt=0.05)
    _, rest, _ = _rod_at_rest(rod_step, u, mesh, 6, par)
    assert np.max(abs(rest - u)) < 1e-10


def _helix_stays(rod_step, omega, t_end, dt=0.05):
    from coathanger.rod import exact
    m, _ = rod_step
    mesh = np.linspace(0.0, 1.0, 17)
    u = exact.helix_at_B(1, 35.0, omega=omega).state(node_coordinates(mesh, 6))
    par = m.par_vector(B=35.0, omega=omega, damping=0.05, ENDBC=1.0, dt=dt)
    ts, rest, _ = _rod_at_rest(rod_step, u, mesh, 6, par)
    d0 = ts.data.copy()
    config, rates = 0.0, 0.0
    for _ in range(int(round(t_end / dt / 20))):
        ts.advance(dt, 20)
        # positions and directors (nodes and Gauss points); velocities, angular velocities
        config = max(config, np.max(abs(ts.u[0:3] - rest[0:3])), np.max(abs(ts.u[9:18] - rest[9:18])),
                     np.max(abs(ts.data[0:3] - d0[0:3])), np.max(abs(ts.data[6:15] - d0[6:15])))
        rates = max(rates, np.max(abs(ts.data[3:6])), np.max(abs(ts.data[15:18])))
    assert ts.time == pytest.approx(t_end, rel=1e-12)
    return config, rates


@pytest.mark.parametrize("omega", [0.0, 1.0])
def test_b1_helix_is_a_steady_state(rod_step, omega):
    # b1 at B = 35, damping 0.05 (stable at omega = 0 and 1): at rest and whirling
    config, rates = _helix_stays(rod_step, omega, 5.0)
    assert config < 1e-9 and rates < 1e-9, (config, rates)


@pytest.mark.slow
@pytest.mark.parametrize("omega", [0.0, 1.0])
def test_b1_helix_shape_long(rod_step, omega):
    config, _ = _helix_stays(rod_step, omega, 100.0)
    assert config < 1e-9, config


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the angular-velocity data drift (2.5e-8 by t = 100, the velocity "
                   "2e-10): undamped high modes near rho = -1 collect roundoff (docs/dynamics.md, Known limits)")
def test_b1_helix_rates_long(rod_step):
    _, rates = _helix_stays(rod_step, 1.0, 100.0)
    assert rates < 1e-9, rates


@pytest.mark.parametrize("B,which", [(0.0, 0), (20.0, 0), (20.0, 1)])
def test_straight_rod_mode_has_its_eigenvalue(rod_step, B, which):
    # A 1e-6 perturbation along an eigenvector of the direct spectrum (undamped
    # straight rod, pin end) oscillates with its eigenvalue: the trajectory's
    # multiplier per step, mapped back through the midpoint rule (exact for the
    # linear phase), against the spectrum to 1e-5 relative.
    import stability_points as sp
    from coathanger.rod.time_step import mode_start
    m, prob = rod_step
    ntst, ncol, dt = 16, 6, 0.02
    sol = sp.straight_solution(ntst, ncol, B=B)
    spec = sp.spectrum(sol, "paper", count=8, shift=0.0, eigenfunctions=True)
    up = [k for k in np.argsort(abs(spec.eigenvalues)) if spec.eigenvalues[k].imag > 1e-6]
    k = up[which]
    lam = spec.eigenvalues[k]
    assert abs(lam.real) < 1e-10 * abs(lam)       # undamped: on the axis
    mesh = np.linspace(0.0, 1.0, ntst + 1)
    u = np.asarray(sol.u).T
    v = spec.eigenfunctions[k].T
    v = v / np.max(abs(v[0:3]))
    ug, _, _ = gauss_values(mesh, ncol, u)
    vg = gauss_values(mesh, ncol, v.real)[0] + 1j * gauss_values(mesh, ncol, v.imag)[0]
    par = m.par_vector(B=B, ENDBC=0.0, dt=dt)
    ts = TimeStepper(prob, mesh, ncol, par, "dt")
    ts.set_state(*mode_start(u, ug, par, v, vg, lam, 1e-6))
    q = [ts.data[0:3] - ug[0:3]]
    for _ in range(int(round(1.5 * 2 * np.pi / abs(lam) / dt))):
        ts.advance(dt)
        q.append(ts.data[0:3] - ug[0:3])
    q = np.array(q).reshape(len(q), -1)
    assert 0.5e-6 < np.max(abs(q)) < 2e-6
    fitted = fitted_eigenvalue(q, dt)
    assert abs(fitted - lam) < 1e-5 * abs(lam), (fitted, lam)


# ---------------------------------------------------------------- simulate

def test_simulate_cli_fits_the_spectrum(tmp_path):
    import json
    from coathanger.cli import main
    out = tmp_path / "run"
    code = main(["simulate", "--branch", "straight", "--set", "B=20", "--perturb", "1",
                 "--t-end", "1.6", "--dt", "0.02", "--save-every", "10", "--quiet", "--out", str(out)])
    assert code == 0
    summary = json.loads((out / "simulation.json").read_text())
    assert summary["status"] == "completed" and summary["t_reached"] == pytest.approx(1.6, rel=1e-12)
    assert summary["params"]["B"] == 20.0
    fit = complex(*summary["linear_fit"]["lambda"])
    lam = complex(*summary["linear_fit"]["spectrum"])
    assert abs(fit - lam) < 1e-5 * abs(lam)
    with np.load(out / "simulation.npz") as z:
        assert z["u"].shape == (9, z["s"].size, 18) and z["t"][-1] == pytest.approx(1.6, rel=1e-12)
    assert not [p for p in out.iterdir() if p.name.startswith(".")]     # no temporaries left


@pytest.mark.parametrize("kw,match", [({"dt": 0.0}, "dt"), ({"dt": -1.0}, "dt"),
                                      ({"t_end": -1.0}, "past"), ({"perturb": 0}, "perturb"),
                                      ({"amplitude": float("nan")}, "amplitude"),
                                      ({"save_every": 0}, "save_every")])
def test_simulate_bad_input(kw, match):
    import coathanger
    with pytest.raises(ValueError, match=match):
        coathanger.simulate("straight", {"B": 20.0}, **kw)


def test_simulate_bad_branch():
    import coathanger
    with pytest.raises(ValueError, match="branch"):
        coathanger.simulate("b0x", {})


@pytest.mark.slow
@pytest.mark.parametrize("omega", [1.0, 3.0])
def test_damped_whirling_b1_mode_has_its_eigenvalue(omega):
    # b1 at B = 35, damping 0.05, centring end: stable at omega = 1, past the Hopf at
    # omega = 3; the rightmost mode decays or grows with the spectrum's eigenvalue
    import coathanger
    sim = coathanger.simulate("b1", {"B": 35.0, "omega": omega, "damping": 0.05}, perturb=1,
                              amplitude=1e-6, t_end=3.0, dt=0.01)
    fit = complex(*sim.summary["linear_fit"]["lambda"])
    lam = complex(*sim.summary["linear_fit"]["spectrum"])
    assert (lam.real > 0) == (omega > 2.5)
    assert abs(fit - lam) < 1e-5 * abs(lam), (fit, lam)


def test_sliding_end_whirling_straight_rod_grows_with_its_eigenvalue():
    # omega = 2, B = 20, the sliding end F(1).e2 = 0: the rightmost eigenvalue is real
    # (the end drifts off the axis); the trajectory grows at that rate
    import coathanger
    sim = coathanger.simulate("straight", {"B": 20.0, "omega": 2.0, "LINBC": 2.0}, perturb=1,
                              amplitude=1e-6, t_end=1.0, dt=0.02)
    lam = complex(*sim.summary["linear_fit"]["spectrum"])
    fit = complex(*sim.summary["linear_fit"]["lambda"])
    assert lam.real > 1.0 and abs(lam.imag) < 1e-9
    assert abs(fit - lam) < 1e-5 * abs(lam), (fit, lam)


def test_fitted_eigenvalue_of_exact_sequences():
    # samples of exact midpoint-rule modes: rho = (1 + lam dt/2) / (1 - lam dt/2) per step
    dt, n = 0.1, np.arange(40)
    for lam in (0.3 + 2.0j, -0.5 + 1.0j):
        z = ((1 + lam * dt / 2) / (1 - lam * dt / 2)) ** n * np.exp(0.4j)
        q = np.stack([z.real, 2 * z.real + 0.5 * z.imag], axis=1)
        assert abs(fitted_eigenvalue(q, dt) - lam) < 1e-10 * abs(lam)
    for lam in (0.7, -1.2):
        r = ((1 + lam * dt / 2) / (1 - lam * dt / 2)) ** n
        assert abs(fitted_eigenvalue(np.stack([r, -3 * r], axis=1), dt) - lam) < 1e-10 * abs(lam)


def _midpoint_energy(ts, x_old, d_old, mesh, ncol, par, dt):
    """Kinetic (translation, rotation) and bending energy at the step's midpoint, by Gauss
    quadrature: rates from the positions and directors at both ends of the step."""
    wg = _gauss_weights(mesh, ncol)
    d = ts.data
    P, R, G = par[4], par[5], par[6]
    v = (d[0:3] - x_old) / dt
    r1, r2 = (d[6:9] - d_old[0:3]) / dt, (d[9:12] - d_old[3:6]) / dt
    M = gauss_values(mesh, ncol, ts.umid[6:9])[0]
    K = np.array([1.0, R, G * (1 + R) / 2])[:, None, None]
    e = 0.5 * np.sum(v ** 2, axis=0) + 0.5 * P * (R * np.sum(r1 ** 2, axis=0) + np.sum(r2 ** 2, axis=0)) \
        + 0.5 * np.sum(M ** 2 / K, axis=0)
    return np.sum(wg * e)


@pytest.mark.slow
def test_undamped_straight_rod_energy_to_order_two(rod_step):
    # B = omega = T = damping = 0, pin end (conservative): a mode of amplitude 5e-3;
    # the midpoint energy's relative change over 1.2 time units should fall ~4x when dt halves
    import stability_points as sp
    from coathanger.rod.time_step import at_rest, mode_start
    m, prob = rod_step
    ntst, ncol = 16, 4
    mesh = np.linspace(0.0, 1.0, ntst + 1)
    sol = sp.straight_solution(ntst, ncol, B=0.0)
    spec = sp.spectrum(sol, "paper", count=8, shift=0.0, eigenfunctions=True)
    k = [k for k in np.argsort(abs(spec.eigenvalues)) if spec.eigenvalues[k].imag > 1e-6][0]
    lam, v = spec.eigenvalues[k], spec.eigenfunctions[k].T
    v = v / np.max(abs(v[0:3]))
    vg = gauss_values(mesh, ncol, v.real)[0] + 1j * gauss_values(mesh, ncol, v.imag)[0]
    changes = []
    for dt in (0.02, 0.01):
        par = m.par_vector(ENDBC=0.0, dt=dt)
        ts, rest, ug = at_rest(prob, mesh, ncol, np.asarray(sol.u).T, par)
        ts.set_state(*mode_start(rest, ug, par, v, vg, lam, 5e-3))
        energies = []
        for _ in range(int(round(1.2 / dt))):
            x_old, d_old = ts.data[0:3].copy(), ts.data[6:12].copy()
            ts.advance(dt)
            energies.append(_midpoint_energy(ts, x_old, d_old, mesh, ncol, par, dt))
        energies = np.array(energies)
        changes.append(np.max(abs(energies - energies[0])) / energies[0])
    assert changes[1] < 0.3 * changes[0], changes


# ---------------------------------------------------------------- energy balance of the rod

def _rod_energy(ts, par):
    """H = int 1/2 |v|^2 + 1/2 w.I w + 1/2 sum K_i kappa_i^2 ds - B A + T z(0) at the data's time.

    By Gauss quadrature of the data: velocity v, angular velocity w (I = P diag(1, R, 1 + R) in
    the director frame), curvatures from the directors and their s-derivatives; A = 1/2 int
    e3.(x x x') ds (x' = d3) the area whose rate B A' is the magnetic load's power
    (docs/dynamics.md derives H and which end conditions keep it).
    """
    from coathanger.rod.time_step import PARNAMES
    P, R, G, B, T = (par[PARNAMES.index(n)] for n in ("P", "R", "Gamma", "B", "T"))
    d = ts.data
    wg = _gauss_weights(ts.t, ts.ncol)
    D = [d[6:9], d[9:12], d[12:15]]
    S = [d[18:21], d[21:24], d[24:27]]
    kappa = [0.5 * (np.sum(S[(i + 1) % 3] * D[(i + 2) % 3], 0) - np.sum(S[(i + 2) % 3] * D[(i + 1) % 3], 0))
             for i in range(3)]
    K = (1.0, R, G * (1 + R) / 2)
    wb = [np.sum(d[15:18] * Di, 0) for Di in D]
    inertia = (P, P * R, P * (1 + R))
    e = 0.5 * np.sum(d[3:6] ** 2, 0) + 0.5 * sum(inertia[i] * wb[i] ** 2 + K[i] * kappa[i] ** 2 for i in range(3))
    area = 0.5 * (d[0] * d[13] - d[1] * d[12])
    return float(np.sum(wg * (e - B * area)) + T * ts.data_ends[2, 0])


def _rod_dissipation(ts, par, kappa_old, dt):
    """gamma int sum K_i kappa_t_i^2 at the last step's midpoint, kappa_t = 2 (kappa_mid - kappa_old)/dt."""
    from coathanger.rod.time_step import PARNAMES
    R, G, gam = (par[PARNAMES.index(n)] for n in ("R", "Gamma", "damping"))
    K = np.array([1.0, R, G * (1 + R) / 2])[:, None, None]
    c = 2 * gam / dt
    Mg = gauss_values(ts.t, ts.ncol, ts.umid)[0][6:9]
    kmid = (Mg / K + c * kappa_old) / (1 + c)
    kt = 2 * (kmid - kappa_old) / dt
    return float(gam * np.sum(_gauss_weights(ts.t, ts.ncol) * np.sum(K * kt ** 2, 0)))


def _data_curvature(ts):
    d = ts.data
    D = [d[6:9], d[9:12], d[12:15]]
    S = [d[18:21], d[21:24], d[24:27]]
    return np.array([0.5 * (np.sum(S[(i + 1) % 3] * D[(i + 2) % 3], 0) - np.sum(S[(i + 2) % 3] * D[(i + 1) % 3], 0))
                     for i in range(3)])


def _straight_rod_run(rod_step, dt, t_end, amplitude, ntst=16, ncol=4, **params):
    """A mode of the straight rod (pin end) started with amplitude; energies and dissipations per step."""
    import stability_points as sp
    from coathanger.rod.time_step import at_rest, mode_start
    m, prob = rod_step
    mesh = np.linspace(0.0, 1.0, ntst + 1)
    sol = sp.straight_solution(ntst, ncol, **{k: v for k, v in params.items() if k != "damping"})
    spec = sp.spectrum(sol, "paper", count=8, shift=0.0, eigenfunctions=True)
    k = [k for k in np.argsort(abs(spec.eigenvalues)) if spec.eigenvalues[k].imag > 1e-6][0]
    lam, v = spec.eigenvalues[k], spec.eigenfunctions[k].T
    v = v / np.max(abs(v[0:3]))
    vg = gauss_values(mesh, ncol, v.real)[0] + 1j * gauss_values(mesh, ncol, v.imag)[0]
    par = m.par_vector(ENDBC=0.0, dt=dt, **params)
    ts, rest, ug = at_rest(prob, mesh, ncol, np.asarray(sol.u).T, par)
    h_rest = _rod_energy(ts, par)
    ts.set_state(*mode_start(rest, ug, par, v, vg, lam, amplitude))
    energies, losses = [_rod_energy(ts, par) - h_rest], []
    for _ in range(int(round(t_end / dt))):
        kappa_old = _data_curvature(ts)
        ts.advance(dt)
        energies.append(_rod_energy(ts, par) - h_rest)
        losses.append(dt * _rod_dissipation(ts, par, kappa_old, dt))
    return np.array(energies), np.array(losses)


def _energy_change(energies):
    return np.max(abs(energies - energies[0])) / energies[0]


def test_rod_energy_conserved_to_order_two_short(rod_step):
    # undamped, omega = B = 0, tension T = 2 (its potential T z(0)), pin end: conservative; the
    # discrete energy H (by quadrature of the data) moves by O(dt^2): a quarter per halving
    changes = [_energy_change(_straight_rod_run(rod_step, dt, 0.6, 5e-3, T=2.0)[0]) for dt in (0.04, 0.02)]
    assert changes[1] < 0.3 * changes[0] and changes[1] < 1e-3, changes


@pytest.mark.slow
@pytest.mark.parametrize("params", [{}, {"T": 2.0}])
def test_rod_energy_conserved_to_order_two(rod_step, params):
    dts = np.array([0.04, 0.02, 0.01])
    changes = [_energy_change(_straight_rod_run(rod_step, dt, 1.2, 5e-3, **params)[0]) for dt in dts]
    order = _order(dts, changes)
    assert 1.8 < order < 2.3, (changes, order)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="with the magnetic load (B = 20) H moves by 1.8e-6 relative at "
                   "amplitude 5e-3, the same at every dt and NTST (docs/dynamics.md, Known limits)")
def test_rod_energy_with_magnetic_load_to_order_two(rod_step):
    changes = [_energy_change(_straight_rod_run(rod_step, dt, 0.6, 5e-3, B=20.0)[0]) for dt in (0.04, 0.02)]
    assert changes[1] < 0.3 * changes[0], changes


def test_damped_rod_energy_decays_by_the_dissipation(rod_step):
    # damping 0.02, T = 2, pin end: H decreases at every step, and each step's decrease is dt
    # times the dissipation gamma int sum K_i kappa_t_i^2 at the midpoint up to O(dt^3) (a
    # second-order scheme's local error): an eighth per halving of dt
    residuals = []
    for dt in (0.04, 0.02):
        energies, losses = _straight_rod_run(rod_step, dt, 0.6, 5e-3, T=2.0, damping=0.02)
        drops = -np.diff(energies)
        assert np.all(drops > 0), drops
        assert energies[0] - energies[-1] > 0.1 * energies[0]      # not a trivially small loss
        residuals.append(np.max(abs(drops - losses)))
        total = abs(np.sum(drops - losses)) / np.sum(losses)
    assert residuals[1] < 0.15 * residuals[0], residuals
    assert total < 1e-3, total


def test_magnetic_load_has_the_area_potential(rod_step):
    # the load B d3 x e3 on the midpoint directors does, over each step, the work
    # int f . (x(t+dt) - x(t)) = B (A(t+dt) - A(t)), A = 1/2 int e3.(x x x') (x' = d3 in the data):
    # exact for the scheme (the ends move along lines through the axis: no boundary term)
    import stability_points as sp
    from coathanger.rod.time_step import at_rest, mode_start
    m, prob = rod_step
    ntst, ncol, dt, B = 16, 4, 0.02, 20.0
    mesh = np.linspace(0.0, 1.0, ntst + 1)
    sol = sp.straight_solution(ntst, ncol, B=B)
    spec = sp.spectrum(sol, "paper", count=8, shift=0.0, eigenfunctions=True)
    k = [k for k in np.argsort(abs(spec.eigenvalues)) if spec.eigenvalues[k].imag > 1e-6][0]
    lam, v = spec.eigenvalues[k], spec.eigenfunctions[k].T
    v = v / np.max(abs(v[0:3]))
    vg = gauss_values(mesh, ncol, v.real)[0] + 1j * gauss_values(mesh, ncol, v.imag)[0]
    par = m.par_vector(ENDBC=0.0, dt=dt, B=B)
    ts, rest, ug = at_rest(prob, mesh, ncol, np.asarray(sol.u).T, par)
    ts.set_state(*mode_start(rest, ug, par, v, vg, lam, 5e-3))
    wg = _gauss_weights(mesh, ncol)

    def area(d):
        return np.sum(wg * 0.5 * (d[0] * d[13] - d[1] * d[12]))

    worst, largest = 0.0, 0.0
    for _ in range(30):
        x0, a0 = ts.data[0:3].copy(), area(ts.data)
        ts.advance(dt)
        d3 = gauss_values(mesh, ncol, ts.umid)[0][15:18]
        f = B * np.stack([d3[1], -d3[0], np.zeros_like(d3[0])])
        work = np.sum(wg * np.sum(f * (ts.data[0:3] - x0), axis=0))
        worst = max(worst, abs(work - B * (area(ts.data) - a0)))
        largest = max(largest, abs(work))
    # roundoff of sums of ~100 products of size B |x| |d3| ~ 20 * 5e-3
    assert largest > 1e-7 and worst < 1e3 * np.finfo(float).eps * B * 5e-3, (worst, largest)
