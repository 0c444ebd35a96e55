"""Twisted supports (chi != 0) and the scene checks (issue 6, defects 4 and 5).

* Appendix B's twisted helices, Omega = n pi + chi, nu = -n pi, and their
  load-angle relation B(theta) (coathanger.rod.exact.helix_B), checked
  independently: the helix is rebuilt here from the paper's (angles),
  (shape), (forces) and (M_3) with B unknown, inserted into the test-only
  transcription of the nonlinear equations (rod_reference.py), and the B
  that makes the residual vanish is solved for.
* The engine with chi != 0 (sliding end condition F(1).e2 = 0): the straight
  rod's branch points for every n (n = 0 included) and the helical branches
  point by point against the exact helices.
* coathanger.rod.checks: branch points matched to n by the exact values
  (compression and whirl reorder them), warnings for what is off or missing,
  and the fig04 scene with chi != 0, T = -40 and NTST = 1.
"""

import math
import warnings

import numpy as np
import pytest

import rod_reference as ref
from coathanger import run
from coathanger.rod import checks, driver, exact

PI = math.pi
GAMMA = 1.0 / 1.3


# ------------------------------------------------------------ Appendix B, independently

def appendix_b_helix(s, n, theta, B, chi, T, omega, P, Gamma=GAMMA):
    """The helix of Appendix B at load B, written from the paper's formulas (R = 1, phi(0) = 0)."""
    Om, nu = n * PI + chi, -n * PI                      # (omega)
    psi, phi = PI / 2 - chi + Om * s, nu * s            # psi(0) = pi/2 - chi - phi(0)
    ct, st = math.cos(theta), math.sin(theta)
    cps, sps, cph, sph = np.cos(psi), np.sin(psi), np.cos(phi), np.sin(phi)
    d1 = [sph * cps + cph * ct * sps, sph * sps - cph * ct * cps, cph * st]      # (angles)
    d2 = [cph * cps - sph * ct * sps, cph * sps + sph * ct * cps, -sph * st]
    d3 = [-st * sps, st * cps, ct + 0 * s]
    D = np.array([d1, d2, d3])                          # D[i, j] = d_i . e_j
    r = st / Om                                         # (shape)
    X = np.array([r * cps, r * sps, 1 + (s - 1) * ct])
    A = B * r + omega ** 2 * r / Om                     # (forces), dimensionless
    F = np.array([-A * sps, A * cps, T + 0 * s])
    k1, k2, k3 = Om * st * cph, -Om * st * sph, nu + Om * ct + 0 * s   # (curvs), (M_3)
    Fd = np.einsum("ijm,jm->im", D, F)
    Md = np.array([k1, k2, Gamma * k3])                 # (eq:constitutive), R = 1
    return np.concatenate([X, Fd, Md, D.reshape(9, -1)])


def solve_for_B(n, theta, chi, T, omega, P):
    """B that makes Appendix B's helix solve the nonlinear ODE, and the residual there.

    The residual u' - f(u, B) is affine in B (u depends on B through the force
    amplitude): least squares from two loads; u' exactly (to rounding) by the
    complex step, the helix being analytic in s."""
    s = np.linspace(0.0, 1.0, 33)
    h = 1e-20

    def residual(B):
        u = appendix_b_helix(s, n, theta, B, chi, T, omega, P)
        du = appendix_b_helix(s + 1j * h, n, theta, B, chi, T, omega, P).imag / h
        return (du - ref.rhs(u, B, omega, P)).ravel()

    r0, r1 = residual(0.0), residual(1.0) - residual(0.0)
    B = -float(r0 @ r1) / float(r1 @ r1)
    return B, float(np.abs(residual(B)).max()), appendix_b_helix(s, n, theta, B, chi, T, omega, P)


@pytest.mark.parametrize("n", [-2, -1, 0, 1, 2, 4])
@pytest.mark.parametrize("chi,T,omega,P", [(0.3, 0.0, 0.0, 1e-3), (1.0, 0.0, 0.0, 1e-3),
                                           (-0.7, 3.0, 1.5, 1e-2), (0.3, -5.0, 2.0, 1e-3)])
def test_twisted_B_theta_from_the_equations(n, chi, T, omega, P):
    for theta in (0.2, 0.8, 1.3):
        B, res, u = solve_for_B(n, theta, chi, T, omega, P)
        scale = max(1.0, abs(B))
        # the helix solves the nonlinear ODE at that B (to rounding) ...
        assert res < 1e-12 * scale * max(1.0, abs(n * PI + chi)), (theta, res)
        # ... which is exact.helix_B, and exact.helix is the same state
        assert abs(B - exact.helix_B(n, theta, T, omega, chi, P)) < 1e-12 * scale, theta
        h = exact.helix(n, theta, T=T, omega=omega, chi=chi, P=P)
        s = np.linspace(0, 1, 33)
        assert np.max(np.abs(h.state(s) - appendix_b_helix(s, n, theta, h.B, chi, T, omega, P))) < 1e-12 * scale
        # and the coat hanger conditions hold with the sliding end (and the centring form)
        for endbc in (1, 2):
            assert np.max(np.abs(ref.boundary_residual(u[:, 0], u[:, -1], T, chi, endbc))) < 1e-11 * scale
        # the radius-load relation inverted: r(B(theta)) = sin(theta)/Omega
        if n != 0 or T != 0.0:
            Bx = exact.helix_B(n, theta, T, omega, chi, P)
            assert abs(exact.radius(n, Bx, T, omega, chi, P) - math.sin(theta) / (n * PI + chi)) < 1e-12


def test_n0_branch_is_vertical_without_end_force():
    """n = 0, T = 0: B(theta) = (1-Gamma) chi^3 - omega^2/chi + P omega^2 chi for every theta."""
    for chi, omega in ((0.3, 0.0), (1.0, 2.0)):
        B0 = (1 - GAMMA) * chi ** 3 - omega ** 2 / chi + 1e-3 * omega ** 2 * chi
        th = np.linspace(0.0, 1.5, 7)
        assert np.max(np.abs(exact.helix_B(0, th, omega=omega, chi=chi) - B0)) < 1e-14
        assert abs(exact.branch_point(0, omega=omega, chi=chi) - B0) < 1e-14
        with pytest.raises(ValueError, match="degenerate"):
            exact.helix_at_B(0, B0, omega=omega, chi=chi)


# ------------------------------------------------------------ the engine with chi != 0

@pytest.mark.parametrize("params,B_lo", [({"chi": 0.3, "T": 2.0}, 0.0),
                                         ({"chi": -0.7, "omega": 1.5, "T": -2.0}, -20.0)])
def test_twisted_straight_rod_branch_points(params, B_lo):
    params = {**driver.DEFAULT_PARAMS, **params, "B": B_lo}
    expected = checks.expected_branch_points(params, B_lo, 4)
    if params["chi"] == 0.3:
        assert [n for n, _ in expected] == [0, 1, 2, 3]
    sb = driver.straight_branch(params, nbp=4, B_max=1.1 * expected[-1][1] + 10)
    report = checks.Report("test")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = checks.match_branch_points([bp.par[0] for bp in sb.branch_points], expected, report)
    assert [x["n"] for x in m] == [n for n, _ in expected]
    # located to the event tolerance EPSS = 1e-8 of driver.DEFAULT_CONSTANTS
    assert max(x["rel_error"] for x in m) < driver.DEFAULT_CONSTANTS["EPSS"]
    assert all(float(bp.par[7]) == 2.0 for bp in sb.branch_points)      # the sliding end


def test_pin_excludes_the_twisted_helices():
    """With chi != 0, y(1) = 0 is a real pin: its branch points are not (buckling)'s."""
    d = run("rod", ICP=["B"], PAR={"chi": 0.3, "ENDBC": 0.0}, ISP=2, ILP=0, STOP=["BP2"], RL1=400,
            DS=1.0, DSMAX=50.0, NMX=500, **driver.DEFAULT_CONSTANTS)
    bps = [s.par[0] for s in d[0].solutions if s.ty_name == "BP"]
    assert bps
    formula = [exact.branch_point(n, chi=0.3) for n in range(0, 4)]
    for b in bps:
        assert min(abs(b - f) / max(1.0, abs(f)) for f in formula) > 1e-2, (b, formula)


@pytest.fixture(scope="module")
def twisted_straight():
    return driver.straight_branch({**driver.DEFAULT_PARAMS, "chi": 0.3}, nbp=3,
                                  B_max=1.1 * exact.branch_point(2, chi=0.3))


def test_twisted_helical_branches_point_by_point(twisted_straight):
    chi = 0.3
    for n, bp in enumerate(twisted_straight.branch_points):
        Om = n * PI + chi
        if n == 0:   # vertical branch: stopped by its radius
            d = driver.helical_branch(bp, 0, r_stop=0.9 / Om)
        else:
            d = driver.helical_branch(bp, n, B_stop=exact.helix_B(n, math.asin(0.9), chi=chi))
        b = d[0]
        assert b.ty_names[-1] == "EP" and d.status == 0 and len(b) > 15
        B, u0 = b.par[:, 0], b.u0
        r = np.abs(driver.radius(b))
        sin_th = np.hypot(u0[:, 15], u0[:, 16])          # |d3(0) x e3| = sin(theta)
        kappa = np.hypot(u0[:, 6], u0[:, 7])              # k1, k2 from M1, M2 (R = 1)
        # Appendix B's geometry at every point: r = sin(theta)/Omega, kappa = Omega sin(theta)
        assert np.max(np.abs(r * Om - sin_th)) < 1e-9
        assert np.max(np.abs(kappa - Om * sin_th)) < 1e-9 * Om
        if n == 0:
            # B(theta) constant: the whole branch at B_0; it ends just past r = 0.9/chi
            assert np.max(np.abs(B - exact.branch_point(0, chi=chi))) < 1e-12
            assert r[-1] >= 0.9 / Om > r[-2]
        else:
            # the radius at the same B (the branch point itself left out: dr/dB is infinite)
            r_ex = np.array([exact.radius(n, x, chi=chi) for x in B[1:]])
            assert np.max(np.abs(r[1:] - r_ex)) < 1e-8
            assert abs(B[-1] - exact.helix_B(n, math.asin(0.9), chi=chi)) < 1e-9 * B[-1]
        # the labelled end profile against the exact helix at its helix angle, all s
        sol = b.solutions[-1]
        th = math.atan2(math.hypot(sol.u[0, 15], sol.u[0, 16]), sol.u[0, 17])
        e = min((exact.helix(n, th, chi=chi, sign=sg).state(np.asarray(sol.t)).T for sg in (1, -1)),
                key=lambda e: np.abs(sol.u - e).max())
        assert np.max(np.abs(sol.u - e)) < 1e-8 * max(1.0, abs(sol.par[0]))
        # the shared check agrees and stays silent
        rep = checks.Report("test")
        errs = checks.helix_errors(b, n, {"chi": chi}, f"b{n}", rep)
        assert not rep.warnings and errs["max_state_error_s0"] < 1e-9


# ------------------------------------------------------------ checks

def test_branch_points_matched_to_n_by_value():
    base = dict(driver.DEFAULT_PARAMS)
    n_of = lambda **kw: [n for n, _ in checks.expected_branch_points({**base, **kw}, 0.0, 6)]
    assert n_of() == [1, 2, 3, 4, 5, 6]
    assert n_of(chi=0.3) == [0, 1, 2, 3, 4, 5]
    # compression past the first two buckling loads: B_1, B_2 < 0 < B_-2, B_-1
    assert n_of(T=-40.0) == [-2, -1, 3, 4, 5, 6]
    assert n_of(omega=50.0) == [-2, 3, -1, 4, 5, 6]
    assert checks.expected_branch_points({**base, "R": 0.5, "T": 1.0}, 0.0, 3) is None


def test_match_warns_off_missing_and_double():
    expected = [(1, 31.0), (2, 248.0), (3, 837.0)]
    rep = checks.Report("t")
    with pytest.warns(checks.SceneWarning) as rec:
        m = checks.match_branch_points([31.0, 250.0, 251.0], expected, rep)
    assert [x["n"] for x in m] == [1, 2, 2]
    text = " | ".join(rep.warnings)
    assert "off the exact B_2" in text and "both match B_2" in text and "B_3 = 837 was not found" in text
    assert len(rec) == len(rep.warnings) == 4      # 250 off, 251 off, double, missing
    rep = checks.Report("t")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        checks.match_branch_points([31.0, 248.0, 837.0 * (1 + 1e-9)], expected, rep)
    assert rep.warnings == []


def test_branch_stopped_by_nmx_is_reported(twisted_straight):
    bp = twisted_straight.branch_points[1]
    stop = exact.helix_B(1, math.asin(0.9), chi=0.3)
    d = driver.helical_branch(bp, 1, B_stop=stop, nmx=5)
    rep = checks.Report("t")
    with pytest.warns(checks.SceneWarning, match="before its stop"):
        info = checks.check_branch_end(d[0], "b1", rep, B_stop=stop)
    assert not info["stop_reached"] and info["points"] == 5


def test_validate_refuses():
    for bad, key in (({"R": 0.0}, "R"), ({"Gamma": -1.0}, "Gamma"), ({"T": float("nan")}, "T"),
                     ({"P": -1e-3}, "P"), ({"R": 0.5}, "isotropic")):
        with pytest.raises(ValueError, match=key):
            checks.validate({**driver.DEFAULT_PARAMS, **bad}, "fig04", isotropic=True)


# ------------------------------------------------------------ the fig04 scene

def _fig04(**settings):
    from coathanger.scenes import fig04
    return fig04.compute(settings)


def test_fig04_twisted():
    with warnings.catch_warnings():
        warnings.simplefilter("error", checks.SceneWarning)
        res = _fig04(chi=0.3)
    assert res["warnings"] == []
    assert res["branch_point_n"] == [0, 1, 2, 3, 4, 5, 6]
    assert max(res["branch_point_rel_error"]) < driver.DEFAULT_CONSTANTS["EPSS"]
    for b in res["branches"]:
        assert b["stop_reached"] and b["end"] == "EP"
        assert b["r"][-1] >= 0.99 / abs(b["n"] * PI + 0.3) - 1e-8
    # discretisation error of NTST = 16, NCOL = 6: largest on b6 (three turns)
    assert res["max_state_error"] < 1e-7 and res["max_B_error_rel"] < 1e-7
    assert res["max_profile_error"] < 1e-6


def test_fig04_compression_matches_n_by_value():
    res = _fig04(T=-40.0)
    assert res["branch_point_n"] == [-2, -1, 3, 4, 5, 6]
    assert res["warnings"] == []
    assert all(b["stop_reached"] for b in res["branches"])


def test_fig04_coarse_mesh_warns():
    with pytest.warns(checks.SceneWarning):
        res = _fig04(NTST=1)
    text = " | ".join(res["warnings"])
    assert "was not found on the straight branch" in text       # the missing BPs
    assert "off the exact" in text
    assert len(res["branch_points"]) < 6


@pytest.mark.slow
@pytest.mark.parametrize("settings,ns", [({"chi": 1.0}, [0, 1, 2, 3, 4, 5, 6]),
                                         ({"omega": 50.0}, [-2, 3, -1, 4, 5, 6])])
def test_fig04_more_cases(settings, ns):
    res = _fig04(**settings)
    assert res["branch_point_n"] == ns and res["warnings"] == []
