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


def _assert_marked_on_named_paths(values, paths, special, name):
    """Each special point names the paths it belongs to (``sp["paths"]``), and sits on
    each of them: (a) the path is right of the imaginary axis on one side of the point
    only (the grid points around it), i.e. the event happens to it there, except at a
    grid point itself (omega = 0's lambda = 0, where the paths are already split); (b)
    the marker's |Im| and Re lie within the range the drawn segment between those grid
    points spans, widened by 1% of the panel's range (the curve is drawn as straight
    segments between grid points; the event lies between two of them)."""
    values = np.asarray(values, float)
    by_name = {p["name"]: p for p in paths}
    span = {part: np.ptp(np.concatenate([np.abs(p["im"]) if part == "im" else p["re"] for p in paths]))
            for part in ("im", "re")}
    for sp in special:
        at, (re_, im_) = sp[name], sp["lambda"]
        i = int(np.clip(np.searchsorted(values, at) - 1, 0, len(values) - 2))
        assert values[i] <= at <= values[i + 1], (at, values[i:i + 2])
        assert sp["paths"], sp
        for pname in sp["paths"]:
            p = by_name[pname]
            right = [complex(p["re"][j], p["im"][j]) for j in (i, i + 1)]
            right = [z.real > 0 and not stability.on_axis(z) for z in right]
            assert right[0] != right[1] or at in values, (sp, pname, right)
            for part, v in (("im", im_), ("re", re_)):
                seg = np.abs(p["im"][i:i + 2]) if part == "im" else np.asarray(p["re"][i:i + 2])
                slack = 0.01 * span[part]
                assert seg.min() - slack <= v <= seg.max() + slack, (sp, pname, part, seg)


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


def test_fig18_marks_each_collision_on_the_pairs_that_collide(aniso):
    """23.302 and 23.648 are collisions of pairs 6-7, while pairs 1-2 are off the axis
    (a quartet since 23.189): they are marked on the pairs 6-7 panels only (were on the
    pairs 1-2 panels, at pair 1-2's eigenvalue)."""
    assert len(aniso["special_points"]) == 4
    _assert_marked_on_named_paths(aniso["B"], aniso["paths"], aniso["special_points"], "B")
    colliding = [(j, p) for j, p in enumerate(aniso["paths"]) if p["collides"]]
    groups = [colliding[i:i + 2] for i in range(0, len(colliding), 2)]   # as draw_selected
    marks = {tuple(p["name"] for _, p in g): [sp["B"] for sp in fig18.marked(aniso, g)] for g in groups}
    hh = [sp["B"] for sp in aniso["special_points"]]
    assert marks == {("pair 1", "pair 2"): [hh[0], hh[3]], ("pair 6", "pair 7"): [hh[1], hh[2]]}, marks
    # pairs 6-7 near i 63 where they collide; pairs 1-2 near i 2.2 there
    assert all(abs(sp["lambda"][1] - 63.0) < 1.0 for sp in aniso["special_points"][1:3])


@pytest.mark.slow
def test_fig13_marks_each_point_on_its_path_and_no_path_jumps(whirl):
    assert [len(c["special_points"]) > 0 for c in whirl["conditions"]] == [True, True]
    for c in whirl["conditions"]:
        _assert_marked_on_named_paths(whirl["omega"], c["paths"], c["special_points"], "omega")
        for p in c["paths"]:
            if p["name"] != "rightmost real":   # that one is a choice at each point, not a path
                im = np.asarray(p["im"])
                assert np.all(np.abs(np.diff(im)) < 0.1 * im[1:] + 1.0), (c["name"], p["name"], im)


def test_fig13_keeps_a_pair_whose_arnoldi_conjugate_is_inaccurate(monkeypatch):
    """At omega = 0 with the sliding end, lambda = 0 lies next to the shift and the
    Arnoldi values far from it lose accuracy: pair 3 (-19.08 + 26.29i) misses its
    conjugate by 0.7 of the pairing tolerance here, by more on another CPU, and was
    then dropped as spurious: its path joined the zero eigenvalue (a spike from 26 to
    0).  Here the lower member is moved by 3 tolerances in the unrefined spectrum
    only (as another machine's rounding could): the pair is kept from the refined one."""
    params = {"B": 35.0, "omega": 0.0, "damping": 0.05, "LINBC": 2.0}
    sol = stability.solution_on_branch("b1", params)
    real_spectrum = stability.point_spectrum
    near = -19.08 - 26.29j

    def spectrum(s, count, **kw):
        sp = real_spectrum(s, count, **kw)
        if not kw.get("refine", True):
            lam = sp.eigenvalues.copy()
            j = int(np.argmin(np.abs(lam - near)))
            assert abs(lam[j] - near) < 0.05
            lam[j] += 3e-6 * (1.0 + abs(lam[j])) * 1j
            sp.eigenvalues = lam
        return sp
    monkeypatch.setattr(stability, "point_spectrum", spectrum)
    (row,), _ = _whirl.damped_rows([sol])
    cplx = np.sort(row[row.imag > 1.0].imag)
    # the four underdamped pairs (3.52, 13.57, 15.59, 26.29), then the rightmost real (0)
    assert len(cplx) == 4 and abs(cplx[-1] - 26.29) < 0.01, row
    assert abs(row[-1]) < 1e-6, row
