"""Scene ab_cycles: AUTO demo ab's equilibria and the cycles from its Hopf points."""

import importlib
import json

import numpy as np
import pytest

TYPES = {"HB", "LP", "PD", "TR", "BP"}


@pytest.fixture(scope="module")
def scene():
    mod = importlib.import_module("coathanger.scenes.ab_cycles")
    # the JSON as written: what a reader of the file gets
    return mod, json.loads(json.dumps(mod.compute({}), default=float))


def family(res, name):
    return next(f for f in res["families"] if f["name"] == name)


def test_json_layout(scene):
    _, res = scene
    assert res["B"] == 17.0
    assert len(res["families"]) == 3          # the equilibria, cycles from each of the two HBs
    for f in res["families"]:
        n = len(f["p1"])
        assert n > 10 and len(f["period"]) == len(f["max_u1"]) == len(f["stable"]) == n, f["name"]
        assert f["p2"] == 17.0 and isinstance(f["name"], str)
    for sp in res["special_points"]:
        assert sp["type"] in TYPES
        assert isinstance(sp["p1"], float)
        assert all(len(m) == 2 for m in sp["multipliers"])
    kinds = sorted(sp["type"] for sp in res["special_points"])
    assert kinds == ["HB", "HB", "LP", "LP"]


def test_marked_points_lie_on_their_families(scene):
    """Every HB and LP is a point of its family of equilibria, and each HB the
    first point of a family of cycles, with its period 2 pi / w."""
    _, res = scene
    cycles = [f for f in res["families"] if f["period"][0] is not None]
    for sp in res["special_points"]:
        f = family(res, sp["family"])
        d = np.hypot(np.asarray(f["p1"]) - sp["p1"], np.asarray(f["max_u1"]) - sp["max_u1"])
        assert d.min() < 1e-12, sp
        if sp["type"] == "HB":
            start = [c for c in cycles if c["p1"][0] == sp["p1"]]
            assert len(start) == 1
            assert start[0]["period"][0] == pytest.approx(sp["period"], rel=1e-10)
            assert start[0]["max_u1"][0] == pytest.approx(sp["max_u1"], rel=1e-12)
            # the orbit of zero amplitude: both multipliers 1 (Re lambda ~ EPSS-located 0)
            np.testing.assert_allclose([m[0] for m in sp["multipliers"]], 1.0, atol=1e-5)


def test_l1_and_the_stability_of_the_cycles(scene):
    """The lower HB subcritical (its cycles unstable), the upper supercritical
    (stable cycles near it), as l1's sign says."""
    _, res = scene
    for sp in (x for x in res["special_points"] if x["type"] == "HB"):
        c = next(f for f in res["families"] if f["period"][0] is not None and f["p1"][0] == sp["p1"])
        near = c["stable"][1:20]
        assert all(s is (sp["l1"] < 0) for s in near), (sp["l1"], near)
    assert sorted(np.sign([x["l1"] for x in res["special_points"] if x["type"] == "HB"])) == [-1, 1]


def test_period_grows_to_the_homoclinic_end(scene):
    """c.ab.3 stops at the period 1000; over the points that resolve Da - Da_end
    the lower family's period follows the saddle's logarithmic law (an
    asymptotic law: over T in [20, 120] its corrections bias the fitted slope
    by a few percent, so 5 %)."""
    _, res = scene
    laws = 0
    for f in (x for x in res["families"] if x["period"][0] is not None):
        end = f["end"]
        assert end["period"] == pytest.approx(1000.0, rel=1e-12) == max(f["period"])
        lam_s, lam_u = end["saddle_eigenvalues"]
        assert lam_s < 0 < lam_u
        if "log_law" in end:
            laws += 1
            assert end["log_law"]["slope_fitted"] == pytest.approx(end["log_law"]["slope_saddle"], rel=0.05)
    assert laws >= 1


def test_draw(scene, tmp_path):
    mod, res = scene
    path = tmp_path / "ab_cycles.png"
    mod.draw(res, path)
    assert path.stat().st_size > 10000
