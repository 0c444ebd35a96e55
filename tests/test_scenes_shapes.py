"""Scenes fig05 (b1..b4 at kappa^2 = 8) and fig06 (two helices on b6) against Appendix B."""

import importlib
import importlib.util
import math

import numpy as np
import pytest

from coathanger.rod import exact

KAPPA = 2.0 * math.sqrt(2.0)


def _scene_module(name):
    # the scenes are the package coathanger.scenes
    return importlib.import_module(f"coathanger.scenes.{name}")


@pytest.fixture(scope="module")
def fig05():
    mod = _scene_module("fig05")
    return mod, mod.compute({})


@pytest.fixture(scope="module")
def fig06():
    mod = _scene_module("fig06")
    return mod, mod.compute({})


def _deviation(sh, h):
    e = h.state(np.asarray(sh["s"]))
    xyz = np.array([sh["x"], sh["y"], sh["z"]])
    return float(np.max(np.linalg.norm(xyz - e[:3], axis=0)))


def _sign(sh):
    return 1 if sh["y"][0] >= 0 else -1


# --- fig05 -----------------------------------------------------------------

def test_fig05_curvature_and_load(fig05):
    _, res = fig05
    assert [sh["n"] for sh in res["shapes"]] == [1, 2, 3, 4]
    assert res["caption_B"] == [61.68, 270.69, 868.72, 2024.70]
    for sh in res["shapes"]:
        assert abs(sh["kappa"] - KAPPA) < 1e-8, sh["n"]
        B_exact = exact.helix_at_curvature(sh["n"], KAPPA).B
        assert abs(sh["B"] - B_exact) < 1e-7 * B_exact, (sh["n"], sh["B"], B_exact)


def test_fig05_caption_within_half_percent(fig05):
    _, res = fig05
    for sh, cap in zip(res["shapes"], res["caption_B"]):
        assert abs(sh["B"] - cap) < 0.005 * cap


def test_fig05_shapes_are_exact_helices(fig05):
    _, res = fig05
    for sh in res["shapes"]:
        h = exact.helix_at_curvature(sh["n"], KAPPA, sign=_sign(sh))
        assert _deviation(sh, h) < 1e-7, sh["n"]
        assert sh["max_deviation"] < 1e-7


def test_fig05_json_layout(fig05):
    _, res = fig05
    assert res["branch_points"] == pytest.approx([(n * math.pi) ** 3 for n in (1, 2, 3, 4)],
                                                 rel=1e-7)
    for b, n in zip(res["branches"], (1, 2, 3, 4)):
        assert b["n"] == n and len(b["B"]) == len(b["r"]) > 3
    for sh in res["shapes"]:
        assert len(sh["x"]) == len(sh["y"]) == len(sh["z"]) == len(sh["s"])


def test_fig05_draw(fig05, tmp_path):
    mod, res = fig05
    path = tmp_path / "fig05.png"
    mod.draw({"scene": mod.NAME, **res, "seconds": 0.0}, str(path))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --- fig06 -----------------------------------------------------------------

def test_fig06_three_full_turns(fig06):
    _, res = fig06
    assert len(res["shapes"]) == 2
    assert abs(res["shapes"][0]["B"] - res["shapes"][1]["B"]) > 1.0
    for sh in res["shapes"]:
        az = np.unwrap(np.arctan2(sh["y"], sh["x"]))
        assert abs((az[-1] - az[0]) - 6 * math.pi) < 1e-6, sh["B"]


def test_fig06_shapes_are_exact_helices(fig06):
    _, res = fig06
    for sh in res["shapes"]:
        assert sh["n"] == 6
        h = exact.helix_at_B(6, sh["B"], sign=_sign(sh))
        assert _deviation(sh, h) < 1e-7, sh["B"]
    assert res["max_deviation"] < 1e-7


def test_fig06_draw(fig06, tmp_path):
    mod, res = fig06
    path = tmp_path / "fig06.png"
    mod.draw({"scene": mod.NAME, **res, "seconds": 0.0}, str(path))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_checks_silent_and_recorded(fig05, fig06):
    for (_, res), nbp in ((fig05, 4), (fig06, 6)):
        assert res["warnings"] == []
        assert res["branch_point_n"] == list(range(1, nbp + 1))
        assert max(res["branch_point_rel_error"]) < 1e-8
    assert all(b["stop_reached"] for b in fig05[1]["branches"])
    assert fig06[1]["end"]["stop_reached"]
