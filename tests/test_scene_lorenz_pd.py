"""Scene lorenz_pd: AUTO demo lor's period doublings (c.lor.1-3)."""

import importlib
import json

import numpy as np
import pytest


@pytest.fixture(scope="module")
def scene():
    mod = importlib.import_module("coathanger.scenes.lorenz_pd")
    return mod, json.loads(json.dumps(mod.compute({}), default=float))


def test_json_layout(scene):
    _, res = scene
    assert [f["name"].split(" (")[0] for f in res["families"]] == ["period 1", "period 2", "period 4"]
    for f in res["families"]:
        n = len(f["p1"])
        assert n > 5 and len(f["period"]) == len(f["max_u1"]) == len(f["stable"]) == n
        assert f["p2"] == pytest.approx(8 / 3, rel=1e-15)
    assert [sp["type"] for sp in res["special_points"]] == ["PD", "PD", "PD"]
    for sp in res["special_points"]:
        assert all(len(m) == 2 for m in sp["multipliers"]) and len(sp["multipliers"]) == 3


def test_each_pd_lies_on_its_family_with_a_multiplier_minus_one(scene):
    """The PD is a point of its family; its multipliers hold the trivial 1 and
    -1 (the PD test |mu| - 1 is located to EPSS = 1e-4 in c.lor.*)."""
    _, res = scene
    for sp in res["special_points"]:
        f = next(x for x in res["families"] if x["name"] == sp["family"])
        d = np.hypot(np.asarray(f["p1"]) - sp["p1"], np.asarray(f["max_u1"]) - sp["max_u1"])
        assert d.min() < 1e-12
        mult = np.array([complex(*m) for m in sp["multipliers"]])
        assert np.min(abs(mult + 1)) < 1e-4 and np.min(abs(mult - 1)) < 1e-4, mult


def test_the_doubled_families_start_at_the_pds_and_lose_stability_at_their_own(scene):
    """Family k + 1 starts at PD k with twice its period; each family is stable
    from its start down to its PD (r decreasing) and unstable beyond."""
    _, res = scene
    fams, pds = res["families"], res["special_points"]
    for k in (1, 2):
        assert fams[k]["p1"][0] == pytest.approx(pds[k - 1]["p1"], rel=1e-12)
        assert fams[k]["period"][0] == pytest.approx(2 * pds[k - 1]["period"], rel=1e-12)
    for f, pd in zip(fams, pds):
        r, st = np.asarray(f["p1"]), f["stable"]
        assert all(s for s, x in zip(st, r) if x > pd["p1"] + 1e-9 and s is not None)
        assert not any(s for s, x in zip(st, r) if x < pd["p1"] - 1e-9)
    assert res["feigenbaum_ratio"] == pytest.approx(
        (pds[0]["p1"] - pds[1]["p1"]) / (pds[1]["p1"] - pds[2]["p1"]), rel=1e-14)


def test_orbits_are_closed(scene):
    _, res = scene
    for o in res["orbits"]:
        assert o["x"][0] == pytest.approx(o["x"][-1], abs=1e-8) and o["z"][0] == pytest.approx(o["z"][-1], abs=1e-8)


def test_draw(scene, tmp_path):
    mod, res = scene
    mod.draw(res, tmp_path / "lorenz_pd.png")
    assert (tmp_path / "lorenz_pd.png").stat().st_size > 10000
