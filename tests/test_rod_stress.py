"""Stress tests of the rod against Appendix B (the cases of rod_stress_cases.py, beside this file).

Default part (well under 30 s): fig04's six helical branches each stay on the
exact helix of their own n (no silent branch jump), b6 to 10 x BP6, the
straight rod's BPs for R < 1 and T != 0, b1 continued in omega, the double
root of compression at B = 0, a tight Newton tolerance, and clear errors for
impossible requests. Heavy runs are marked slow (``pytest -m slow``).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import rod_stress_cases as rs  # noqa: E402

from coathanger.constants import ConstantsError  # noqa: E402
from coathanger.rod import driver, exact  # noqa: E402
from coathanger.runner import RunError, run  # noqa: E402

PI = math.pi
#: where the linearised rod/ENDBC=1 BVP along the exact b1 helix at B = 35 is
#: singular: rod_stress_cases.whirl_bp()'s independent shooting computation
OMEGA_STAR = 6.7040473


@pytest.fixture(scope="module")
def straight6():
    with warnings.catch_warnings():
        warnings.simplefilter("error")      # no MX on the straight rod
        return rs.straight(6)


@pytest.fixture(scope="module")
def b1_at_35():
    return rs.b1_at(35.0)


# ---------------------------------------------------------------- no silent jumps

def test_fig04_branches_stay_on_the_helix_of_their_own_n(straight6):
    assert len(straight6.branch_points) == 6
    res = rs.fig04_same_n(straight6)
    assert sorted(res) == [1, 2, 3, 4, 5, 6]
    for n, r in res.items():
        assert r["end"] == "EP", (n, r)
        assert r["B_end"] == pytest.approx(driver.stop_for_radius(n), rel=1e-10)
        # every point within 1e-7 of r_n(B) (NTST=16, NCOL=6 gives ~1e-9) ...
        assert r["err"] < 1e-7, (n, r)
        # ... and the curves it could have jumped to are far away
        assert r["other"] > 1e-3, (n, r)


def test_branch_check_sees_a_jump():
    B = np.linspace(300.0, 1000.0, 20)
    r2 = np.array([exact.radius(2, b) for b in B])
    r1 = np.array([exact.radius(1, b) for b in B])
    assert rs.branch_check(2, B, r2)["err"] < 1e-14
    jumped = np.where(B > 600, r1, r2)           # b2 that wanders onto b1
    chk = rs.branch_check(2, B, jumped)
    assert chk["err"] > 1e-2 and chk["other"] < 1e-14


def test_b6_to_ten_times_its_branch_point(straight6):
    r = rs.b6_far(straight6)
    assert r["end"] == "EP" and not r["warnings"]
    assert r["B_end_over_BP6"] == pytest.approx(10.0, rel=1e-12)
    assert r["err"] < 1e-7
    assert r["r_end_times_6pi"] == pytest.approx(r["r_end_exact_times_6pi"], abs=1e-7)
    assert r["r_end_times_6pi"] > 0.996          # r -> 1/(6 pi)


# ---------------------------------------------------------------- straight rod: R, T

@pytest.mark.parametrize("R", [0.1, 0.5512, 1.0])
def test_branch_points_scale_with_sqrt_R(R):
    st = rs.straight(3, R=R)
    bps = [float(s.par[0]) for s in st.branch_points]
    assert len(bps) == 3
    for n, b in enumerate(bps, 1):
        assert b == pytest.approx((n * PI) ** 3 * math.sqrt(R), rel=1e-8)


@pytest.mark.parametrize("T", [-5.0, 20.0])
def test_branch_points_with_end_force(T):
    bmax = 1.08 * exact.branch_point(3, T=T) + 50.0
    st = driver.straight_branch({**driver.DEFAULT_PARAMS, "T": T}, rs.consts(), nbp=3, B_max=bmax)
    bps = [float(s.par[0]) for s in st.branch_points]
    assert len(bps) == 3
    for n, b in enumerate(bps, 1):
        assert b == pytest.approx(exact.branch_point(n, T=T), rel=1e-8)


def test_compression_at_B0_is_a_double_root():
    """T = -(n pi)^2 at B = 0: the n and -n helical modes coincide (2-D kernel),
    the determinant does not change sign, and no BP is reported."""
    for n in (1, 2, 3):
        assert exact.branch_point(n, T=-(n * PI) ** 2) == pytest.approx(0.0, abs=1e-9)
        assert exact.branch_point(-n, T=-(n * PI) ** 2) == pytest.approx(0.0, abs=1e-9)
    down = rs._t_run(0.0, -0.5, -100.0)
    assert down["end"] == "EP" and down["T_end"] == pytest.approx(-100.0)
    assert down["bps"] == []
    s = np.linalg.svd(rs.shooting_matrix(0.0, 0.0, 0, T=-PI ** 2, straight_rod=True), compute_uv=False)
    s = s / s[0]
    assert s[-1] < 1e-10 and s[-2] < 1e-10 and s[-3] > 1e-4


@pytest.mark.slow
def test_compression_split_by_a_small_field():
    """At B = 1 the double roots split into (B - (n pi)^3)/(n pi) and -(B + (n pi)^3)/(n pi);
    found with small steps, missed (two sign changes in one step) with DSMAX = 2."""
    r = rs.tension(split=True)
    x = r["B1_dsmax0.05"]
    assert len(x["bps"]) == 4
    assert max(x["err"]) < 1e-8
    assert r["B1_dsmax2"]["bps"] == []
    assert r["B0_up"]["bps"] == []


# ---------------------------------------------------------------- whirl

def test_b1_in_omega_tends_to_one_over_pi(b1_at_35):
    r = rs.whirl(20.0, s35=b1_at_35)
    for k in ("rod", "rod_int"):
        x = r[k]
        assert x["end"] == "EP" and x["omega_end"] == pytest.approx(20.0)
        assert x["err"] < 1e-9, (k, x)
        # The branch point itself: its Jacobian is singular, so the point is fixed
        # along the null direction only by quadratic terms, to ~sqrt(roundoff /
        # curvature), and Newton stalls there; the engine accepts a stalled
        # correction below 1e4 EPSU (continuation.f90, newton). That acceptance
        # is the bound (seen: 3e-9 .. 3e-7 on three CPUs, with the steps before).
        assert x["err_at_bp"] < 1e4 * rs.consts()["EPSU"], (k, x)
        assert x["B_drift"] < 1e-9
        assert x["r_end_times_pi"] == pytest.approx(x["exact_r_end_times_pi"], abs=1e-9)
        assert x["r_end_times_pi"] > 0.98
    # the integral centring is regular along the whole helix ...
    assert r["rod_int"]["bps"] == []
    # ... the centring form k1 y = 1 - d33^2 is singular once, near OMEGA_STAR (see below)
    assert len(r["rod"]["bps"]) == 1 and abs(r["rod"]["bps"][0] - OMEGA_STAR) < 1e-2
    # straight rod at B = 35 (rod_int): the left-handed modes n = -1, -2 and n = 2 of formula (B)
    st = r["straight_rod_int_B35"]
    assert len(st["bps"]) == 3
    for got, want in zip(st["bps"], sorted(st["formula"].values())):
        assert got == pytest.approx(want, rel=1e-8)
    # B = 0: whirl alone buckles the straight rod at omega^2 = pi^4/(1 - pi^2 P), a double
    # root (n = +-1) that rod_int cannot see; the pin y(1) = 0 of rod splits it
    w1 = math.sqrt(PI ** 4 / (1 - PI ** 2 * driver.DEFAULT_PARAMS["P"]))
    assert r["straight_rod_int_B0"]["bps"] == []
    assert any(abs(w - w1) < 1e-8 for w in r["straight_rod_B0"]["bps"])


def test_bp_on_b1_in_omega_is_located_accurately(b1_at_35):
    e = run(b1_at_35, ICP=["omega"], RL1=8.0, DS=0.05, DSMAX=1.0, NMX=500, ISP=2, ILP=0, STOP=[],
            **rs.consts())
    bps = [float(s.par[1]) for s in e[0].solutions if s.ty_name == "BP"]
    assert len(bps) == 1
    assert bps[0] == pytest.approx(OMEGA_STAR, abs=1e-5)


@pytest.mark.slow
def test_whirl_bp_is_a_real_bifurcation_of_the_centring_form(b1_at_35):
    r = rs.whirl_bp(s35=b1_at_35)
    assert r["omega_star_shooting"] == pytest.approx(OMEGA_STAR, abs=1e-6)
    sv = r["relative_smallest_sv"][6.704]
    assert sv["1"] < 1e-7 and min(sv["0"], sv["2"], sv["int"]) > 1e-5
    # the second branch: non-centred rods (int y != 0) on both sides of omega*
    assert len(r["second_branch"]) == 2
    a, b = r["second_branch"]
    assert a["int_y"] * b["int_y"] < 0 and min(abs(a["int_y"]), abs(b["int_y"])) > 1e-4


# ---------------------------------------------------------------- tolerances, NTST

def test_b1_with_epsl_epsu_1e12():
    c = rs.consts(EPSL=1e-12, EPSU=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        st = driver.straight_branch(dict(driver.DEFAULT_PARAMS), dict(c), nbp=1)
        d = driver.helical_branch(st.branch_points[0], 1, B_stop=driver.stop_for_radius(1), constants=dict(c))
    b = d[0]
    assert b.ty_names[-1] == "EP"
    assert rs.branch_check(1, b.par[:, 0], driver.radius(b))["err"] < 1e-11


@pytest.mark.slow
def test_tolerance_floor():
    r = rs.tolerances((1e-12, 1e-14))
    assert r[1e-12]["complete"] and r[1e-12]["max_err"] < 1e-8
    # below the floor the restart onto the centred branch fails, and says why
    bad = r[1e-14]
    assert not bad["complete"]
    assert any("did not converge" in m for m in bad["messages"]), bad["messages"]


@pytest.mark.slow
def test_ntst_5_to_400():
    rows = rs.ntst_scan(ntsts=(5, 10, 40, 400), ncols=(6,))
    err = {x["NTST"]: x["r_err"] for x in rows}
    assert err[5] < 1e-10 and err[10] < 1e-12 and err[400] < 1e-10
    assert all(x["end"] == "EP" for x in rows)
    t = {x["NTST"]: x["engine_b1"] for x in rows}
    assert t[400] > t[10]


# ---------------------------------------------------------------- clear errors

def test_ncol_9_is_refused_naming_ncol():
    with pytest.raises(ConstantsError, match="NCOL") as info:
        run("rod", ICP=["B"], NCOL=9, NMX=3, DSMAX=1.0)
    assert info.value.key == "NCOL"


def test_branch_switch_at_a_regular_label_is_refused():
    d = run("rod", ICP=["B"], NMX=5, DS=1.0, DSMAX=10.0, NPR=2, ISP=2)
    regular = [s for s in d[0].solutions if s.ty_name != "BP"]
    assert regular
    with pytest.raises(RunError, match="BP"):
        run(regular[-1], ISW=-1)


def test_helix_oracle_refuses_the_straight_side():
    with pytest.raises(ValueError, match="branch point"):
        exact.radius(2, 100.0)
