"""Scenes fig10 (Hopf computed), fig13/fig14 (b1 at B = 35, gamma = 0.05, against omega)
and fig18/fig19 (R = 0.55, b1 against B, Hamiltonian-Hopf points); issue 7, items 6-7.

The special points the scenes locate are checked here from spectra computed
afresh on either side of them (solutions obtained along another path: from BP1
straight to the point by solution_on_branch), not from the scenes' own brackets.
"""

import math

import numpy as np
import pytest

from coathanger.rod import stability
from coathanger.scenes import _whirl, fig13, fig18
import stability_points as points


def test_conditions_paper_default_then_sliding():
    conds = _whirl.conditions_for({"LINBC": -1.0})
    assert [c[0] for c in conds] == [-1.0, 2.0]
    assert [c[0] for c in _whirl.conditions_for({"LINBC": 2.0})] == [2.0]


def test_b_grid_fine_near_bp1():
    g = np.array(fig18.b_grid(22.995, 60.0))
    assert g[0] > 22.995 and g[-1] == pytest.approx(60.0)
    assert np.all(np.diff(g) > 0)
    # the three collisions near BP1 (paper: 23.26, 23.39, 23.76) get several points each
    assert np.count_nonzero((g > 23.2) & (g < 23.8)) >= 10


def _spectrum(branch, params, count=12):
    sol = stability.solution_on_branch(branch, params)
    return stability.point_spectrum(sol, count, refine=True).eigenvalues


@pytest.fixture(scope="module")
def whirl():
    return fig13.compute({})


@pytest.mark.slow
def test_fig13_json_and_hopf(whirl):
    w = np.array(whirl["omega"])
    assert w.min() == pytest.approx(-3.0) and w.max() == pytest.approx(3.0)
    assert [c["LINBC"] for c in whirl["conditions"]] == [-1.0, 2.0]
    for c in whirl["conditions"]:
        assert len(c["paths"]) == 5
        for p in c["paths"]:
            assert set(p) >= {"name", "re", "im"} and len(p["re"]) == len(w) == len(p["im"])
        for sp in c["special_points"]:
            assert set(sp) >= {"type", "B", "omega", "gamma", "R", "lambda", "LINBC"}
            assert sp["B"] == 35.0 and sp["gamma"] == 0.05
    # with damping, b1 at omega = 0 is stable (Section 6.2) under both conditions
    assert all(c["stable_at_omega0"] for c in whirl["conditions"])
    # the paper's condition: the first Hopf for omega > 0 (the paper: omega ~ 1.75)
    hb = [sp for sp in whirl["conditions"][0]["special_points"]
          if sp["type"] == "HB" and sp["omega"] > 0 and sp["direction"] == "leaves the axis"]
    assert hb, whirl["conditions"][0]["special_points"]
    first = min(hb, key=lambda sp: sp["omega"])
    # checked afresh: the rightmost eigenvalue of a complex pair crosses Re = 0 there
    delta = 1e-4
    params = {"B": 35.0, "damping": 0.05}
    below = _spectrum("b1", {**params, "omega": first["omega"] - delta})
    above = _spectrum("b1", {**params, "omega": first["omega"] + delta})
    assert np.max(below.real) < 0 < np.max(above.real)
    crossing = above[np.argmax(above.real)]
    assert abs(crossing.imag) > 0.1 and abs(abs(crossing.imag) - first["lambda"][1]) < 1e-2
    # located on Re lambda (not the on-axis count): the crossing of the exact helix's
    # spectrum found by a secant (tests/stability_points, another solution path)
    w_exact, lam = points.hopf_in_omega(35.0, 0.05, "paper", 2.3, 2.5)
    assert abs(first["omega"] - w_exact) < 1e-8 and abs(first["lambda"][0]) < 1e-10
    # with damping the paths are the four underdamped pairs and the rightmost real eigenvalue
    for c in whirl["conditions"]:
        im0 = [p["im"][int(np.argmin(np.abs(w)))] for p in c["paths"]]
        assert sum(v > 1.0 for v in im0) == 4 and min(im0) == 0.0, im0


@pytest.fixture(scope="module")
def aniso():
    return fig18.compute({})


@pytest.mark.slow
def test_fig18_hamiltonian_hopf_points(aniso):
    assert aniso["params"]["R"] == 0.55
    assert aniso["branch_point"] == pytest.approx(math.pi ** 3 * math.sqrt(0.55), rel=1e-8)
    hh = [sp for sp in aniso["special_points"] if sp["type"] == "HH"]
    # Section 6.3: two collisions, then two reverse ones (paper 23.26, 23.39 | 23.76, 54.79)
    assert [sp["direction"] for sp in hh] == ["leaves the axis"] * 2 + ["returns to the axis"] * 2
    assert len(aniso["colliding_paths"]) == 4 and len(aniso["other_paths"]) == 4
    for sp in hh:
        B, mu = sp["B"], sp["lambda"][1]
        d = 1e-4 * B
        on, off = ((B - d, B + d) if sp["direction"] == "leaves the axis" else (B + d, B - d))
        lam_on = _spectrum("b1", {"B": on, "R": 0.55}, 32)
        lam_off = _spectrum("b1", {"B": off, "R": 0.55}, 32)
        # on the stable side: two imaginary eigenvalues near i mu, close to each other
        near = lam_on[(np.abs(lam_on - 1j * mu) < 0.05 * mu + 0.5)]
        assert len(near) == 2 and np.all(stability.on_axis(near)), near
        gap = abs(near[0].imag - near[1].imag)
        # on the other side: a quartet +-a +-i b (real parts split +-), a > 0, |b| near mu
        q = lam_off[(np.abs(np.abs(lam_off.imag) - mu) < 0.05 * mu + 0.5) & (lam_off.imag > 0)]
        assert len(q) == 2 and not np.any(stability.on_axis(q)), q
        assert q[0].real == pytest.approx(-q[1].real, abs=1e-8) and abs(q[0].real) > 0
        assert q[0].imag == pytest.approx(q[1].imag, abs=1e-8)
        # both gaps are O(sqrt(d)) at a collision; far from one the gap would be O(1)
        assert gap < 0.1 * mu and abs(q[0].real) < 0.1 * mu


@pytest.mark.slow
def test_fig19_other_pairs_stay_imaginary(aniso):
    for p in aniso["paths"]:
        if p["name"] in aniso["other_paths"]:
            lam = np.array(p["re"]) + 1j * np.array(p["im"])
            assert np.all(stability.on_axis(lam))
