"""Scenes fig10 (r against omega on b1 at B = 35), fig11 (omega = 2) and fig17 (R = 0.5512).

fig10 and fig11 against Appendix B (exact helices with whirl) and formula (B);
fig17 against (char_coat) B_n = (n pi)^3 sqrt(R), with its helix-deviation
measures checked to be O(1) for R = 0.5512 (equal to the linear-mode value
at the branch point) and zero for the isotropic rod.
"""

import importlib
import importlib.util
import math
import os

import numpy as np
import pytest

from coathanger.rod import driver, exact

DEMOS = os.path.join(os.path.dirname(__file__), os.pardir, "demos")


def _scene_module(name):
    # the scenes are the package coathanger.scenes
    return importlib.import_module(f"coathanger.scenes.{name}")


@pytest.fixture(scope="module")
def fig10():
    # the radius part: the Hopf points (the spectrum along omega) are tested in
    # tests/test_stability_scenes2.py
    return _scene_module("fig10").compute_radius({})


@pytest.fixture(scope="module")
def fig11():
    return _scene_module("fig11").compute({})


@pytest.fixture(scope="module")
def fig17():
    mod = _scene_module("fig17")
    return mod, mod.compute({})


# --- fig10 -----------------------------------------------------------------

def test_fig10_radius_against_omega_is_exact(fig10):
    w, r = np.array(fig10["omega"]), np.array(fig10["r"])
    assert w.min() == pytest.approx(-3.0, abs=1e-9) and w.max() == pytest.approx(3.0, abs=1e-9)
    assert np.all(np.diff(w) > 0)
    r_ex = np.array([exact.helix_at_B(1, 35.0, omega=x).r for x in w])
    assert np.max(np.abs(r - r_ex)) < 1e-8
    assert fig10["max_error"] < 1e-8
    # the start: b1 at B = 35 without whirl, and r depends on omega^2 (increases with |omega|)
    assert fig10["r_at_B_omega0"] == pytest.approx(exact.radius(1, 35.0), abs=1e-10)
    i0 = int(np.argmin(np.abs(w)))
    assert r[i0] == pytest.approx(r.min(), abs=1e-12)
    assert np.interp(2.0, w, r) == pytest.approx(np.interp(2.0, -w[::-1], r[::-1]), abs=1e-6)
    assert fig10["hopf_paper"] == {"omega": 1.75, "gamma": 0.05}


# --- fig11 -----------------------------------------------------------------

def test_fig11_branch_points_match_formula_B(fig11):
    assert fig11["params"]["problem"] == "rod_int"
    assert fig11["params"]["omega"] == 2.0
    for n, (bp, ex) in enumerate(zip(fig11["branch_points"], fig11["branch_points_exact"]), 1):
        formula = n ** 3 * math.pi ** 3 - 4.0 / (n * math.pi) + n * math.pi * 4.0 * 1e-3
        assert ex == pytest.approx(formula, rel=1e-14)
        assert abs(bp / formula - 1) < 1e-8
    # the paper's first two agree to its digits, the third is 0.017 off (docs/rod-exact.md)
    paper = fig11["branch_points_paper"]
    assert [round(b, 2) for b in fig11["branch_points"][:2]] == paper[:2]
    assert fig11["branch_points"][2] == pytest.approx(836.7828, abs=1e-4)
    assert paper[2] - fig11["branch_points"][2] == pytest.approx(0.017, abs=1e-3)


def test_fig11_radius_along_branches_is_exact(fig11):
    assert [b["n"] for b in fig11["branches"]] == [1, 2, 3]
    for b in fig11["branches"]:
        n, B, r = b["n"], np.array(b["B"]), np.array(b["r"])
        keep = dict(omega=2.0)
        # first point: the branch point itself (straight rod, dr/dB infinite there)
        assert r[0] < 1e-12
        r_ex = np.array([exact.radius(n, x, **keep) for x in B[1:]])
        assert np.max(np.abs(np.abs(r_ex) - r[1:])) < 1e-8
        assert b["max_radius_error"] < 1e-8 and b["max_B_error_rel"] < 1e-8
        # followed until r is within 1 % of the large-B limit 1/(n pi)
        assert r[-1] * n * math.pi == pytest.approx(0.99, abs=1e-6)
        assert b["end"] == "EP"


# --- fig17 -----------------------------------------------------------------

def test_fig17_branch_points_match_char_coat(fig17):
    _, res = fig17
    R = res["params"]["R"]
    assert R == 0.5512
    for n, bp in enumerate(res["branch_points"], 1):
        assert abs(bp / ((n * math.pi) ** 3 * math.sqrt(R)) - 1) < 1e-8
    # the paper's printed values are 0.16-0.22 % higher (R ~ 0.553; docs/rod-exact.md)
    for bp, paper in zip(res["branch_points"], res["branch_points_paper"]):
        assert 1.5e-3 < paper / bp - 1 < 2.5e-3


def test_fig17_branches_are_not_helices(fig17):
    mod, res = fig17
    lim = res["linear_mode_limit"]
    assert lim["point_data"] == pytest.approx(1 - math.sqrt(0.5512), rel=1e-14)
    for d in res["helix_deviation"]:
        B = np.array(d["B"])
        assert len(B) >= 10 and np.all(np.diff(B) > 0)
        rad, kap = np.array(d["radius_variation"]), np.array(d["curvature_variation"])
        pts = d["points"]
        for v in (rad, kap, np.array(pts["xy_anisotropy"]), np.array(pts["curvature_anisotropy"])):
            assert np.all(v > 0.05)          # clearly nonzero everywhere (a helix gives < 1e-8)
        # at the branch point: the elliptic linear mode, axis ratio sqrt(R) (not a circle)
        assert rad[0] == pytest.approx(lim["profiles"], abs=2e-3)
        assert kap[0] == pytest.approx(lim["profiles"], abs=2e-3)
        assert pts["xy_anisotropy"][0] == pytest.approx(lim["point_data"], abs=2e-3)
        assert pts["curvature_anisotropy"][0] == pytest.approx(lim["point_data"], abs=2e-3)
        # away from it the shape changes: kappa's variation first grows, the radius' falls
        assert kap.max() > kap[0] + 0.02 and rad[-1] < 0.5 * rad[0]
    # branch n is branch 1 scaled by 1/n (omega = T = 0): same measures at the same B/B_n
    ends = [(d["radius_variation"][-1], d["curvature_variation"][-1]) for d in res["helix_deviation"]]
    for e in ends[1:]:
        assert e == pytest.approx(ends[0], abs=1e-6)


def test_fig17_measures_vanish_on_isotropic_helix(fig17):
    mod, _ = fig17
    params = {**driver.DEFAULT_PARAMS, "R": 1.0}
    consts = dict(driver.DEFAULT_CONSTANTS)
    bp = driver.straight_branch(params, dict(consts), nbp=1).branch_points[0]
    b = driver.helical_branch(bp, 1, B_stop=40.0, constants={**consts, "NPR": 1000})[0]
    sol = b.solutions[-1]
    assert sol.par[0] == pytest.approx(40.0)
    rad, kap, rad_e3 = mod.profile_deviation(sol, 1.0)
    assert max(rad, kap, rad_e3) < 1e-8
    X, Y, xy_an, k_an = mod.point_deviation(b, 1.0)
    assert np.max(xy_an) < 1e-8 and np.max(k_an) < 1e-8
    assert X[-1] == pytest.approx(exact.radius(1, 40.0), abs=1e-9)


# --- the shared checks (coathanger.rod.checks) ----------------------------------

def test_checks_silent_and_recorded(fig10, fig11, fig17):
    """Every branch point matched to its n and within 1e-8 of the formula, every branch
    at its stop, fig11's branches on the exact helices: no warnings in the JSON."""
    for res, ns in ((fig10, [1]), (fig11, [1, 2, 3]), (fig17[1], [1, 2, 3])):
        assert res["warnings"] == []
        assert [m for m in res.get("branch_point_n", ns)] == ns
        assert max(res["branch_point_rel_error"]) < 1e-8
    assert all(b["stop_reached"] for b in fig11["branches"] + fig17[1]["branches"])
    assert max(b["helix_max_state_error_s0"] for b in fig11["branches"]) < 1e-8


def test_scenes_refuse_what_they_cannot_compute():
    for name, settings, match in (("fig10", {"chi": 0.3}, "parallel supports"),
                                  ("fig11", {"R": 0.5}, "isotropic"),
                                  ("fig11", {"Gamma": 0.0}, "Gamma"),
                                  ("fig17", {"R": float("inf")}, "finite")):
        with pytest.raises(ValueError, match=match):
            _scene_module(name).compute(settings)
