"""coathanger spectrum and the stability scenes fig07, fig08, fig09, fig12 (issue 7, items 5-6).

Fast tests use short grids and the functions the scenes are made of; the
scenes themselves run under the 'slow' mark.
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from coathanger.rod import stability

PAIRS = 5


@pytest.fixture(scope="module")
def straight():
    return stability.solution_on_branch("straight", {"B": 0.0})


def test_zero_crossing_at_pi_cubed_sqrt_R(straight):
    # Section 5.1: the lowest pair reaches 0 at B = pi^3 sqrt(R); R != 1 so that
    # sqrt(R) is exercised. The bracket [25, 40] comes from nothing but pi^3 ~ 31.
    # NTST = 8 (NCOL = 6): the straight rod is exact on any mesh and its lowest
    # eigenvalues are at the rounding floor there (docs/spectrum.md); rtol 1e-8 suffices.
    R = 0.8
    sol = stability.solution_on_branch("straight", {"B": 0.0, "R": R}, {"NTST": 8})
    Bs = [25.0, 40.0]
    rows = [stability.lowest_pairs(stability.with_par(sol, B=b), 2, refine=False)[0] for b in Bs]
    found = stability.locate_special_points(Bs, rows, lambda b: stability.with_par(sol, B=b), 2,
                                            rtol=1e-8, fixed={"R": R, "omega": 0.0, "damping": 0.0})
    assert len(found) == 1
    sp = found[0]
    exact = math.pi ** 3 * math.sqrt(R)
    assert sp["type"] == "BP" and sp["located"] == "spectrum bisection"
    assert abs(sp["B"] - exact) / exact < 1e-6
    assert abs(complex(*sp["lambda"])) < 1e-2


@pytest.mark.parametrize("B", [10.0, 31.0, 60.0, 300.0])
def test_straight_rod_lambda_squared_real(straight, B):
    # omega = T = gamma = 0: the straight rod's problem is symmetric definite in lambda^2
    # (Section 5.1), so every eigenvalue is real or imaginary, never complex.
    sp = stability.point_spectrum(stability.with_par(straight, B=B), 16)
    lam2 = sp.eigenvalues ** 2
    assert np.all(np.abs(lam2.imag) <= 1e-8 * (1.0 + np.abs(lam2)))
    # and the number of real pairs is the number of branch points below B
    n_bp = sum((n * math.pi) ** 3 < B for n in range(1, 4))
    reps = stability.representatives(sp.eigenvalues)
    assert int(np.count_nonzero(~stability.on_axis(reps))) == n_bp


def test_representatives_one_per_pair():
    lam = np.array([2j, -2j, 3.0, -3.0, 1 + 4j, -1 - 4j, 1 - 4j, -1 + 4j])
    reps = stability.representatives(lam)
    assert sorted(map(complex, reps), key=abs) == sorted([2j, 3.0, 1 + 4j, 1 - 4j], key=abs)


def test_connect_paths_follows_crossing():
    # two straight lines in C that cross; sorted by |lambda| the rows swap, the paths do not
    t = np.linspace(0, 1, 11)
    a, b = 1j * (1 + t), 1j * (2 - t) + 0.01
    rows = [np.array(sorted([x, y], key=abs)) for x, y in zip(a, b)]
    paths = stability.connect_paths(rows)
    assert np.allclose(paths[:, 0], a) or np.allclose(paths[:, 1], a)


@pytest.mark.slow
def test_b1_stable_b2_unstable():
    # Section 6.1: b1 stable, b2 unstable (spectrum with the linearised centring condition)
    b1 = stability.spectrum_on_branch("b1", {"B": 40.0}, count=PAIRS)
    assert b1["max_re"] < 1e-7
    b2 = stability.spectrum_on_branch("b2", {"B": 300.0}, count=PAIRS)
    assert b2["max_re"] > 1.0


def test_spectrum_function_shape(straight):
    out = stability.spectrum_on_branch("straight", {"B": 20.0}, count=4)
    assert out["branch"] == "straight"
    lam = np.array(out["eigenvalues"])
    assert lam.shape == (4, 2) and np.all(lam[:, 1] >= 0)
    assert np.all(np.diff(np.hypot(lam[:, 0], lam[:, 1])) >= 0)
    assert len(out["estimate"]) == 4 and max(out["estimate"]) < 1e-8
    assert out["params"]["B"] == 20.0


@pytest.mark.parametrize("args, text", [
    (["--branch", "straight", "--count", "0"], "--count must be a positive integer"),
    (["--branch", "c1"], "unknown branch 'c1'"),
    (["--branch", "b0"], "unknown branch 'b0'"),
    (["--branch", "straight", "--set", "Q=1"], "Q: not a rod parameter"),
    (["--branch", "straight", "--set", "gamma=x"], "gamma=x: not a number"),
    (["--branch", "b1", "--set", "B=20"], "lies at or below BP1 = 31.0062766"),
])
def test_cli_one_line_errors(tmp_path, args, text):
    p = subprocess.run([sys.executable, "-m", "coathanger.cli", "spectrum", "--out", str(tmp_path), *args],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and text in lines[0], p.stderr
    assert not (tmp_path / "spectrum.json").exists()


def test_cli_writes_json_and_png(tmp_path):
    p = subprocess.run([sys.executable, "-m", "coathanger.cli", "spectrum", "--branch", "straight",
                        "--out", str(tmp_path), "--count", "3", "--set", "B=50", "gamma=0.05"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    out = json.loads((tmp_path / "spectrum.json").read_text())
    assert set(out) >= {"params", "branch", "eigenvalues"}
    assert out["params"]["damping"] == 0.05 and len(out["eigenvalues"]) == 3
    # B = 50 > BP1: one real pair, its positive member first (damping does not move lambda = 0)
    assert out["eigenvalues"][0][0] > 0
    assert (tmp_path / "spectrum.png").read_bytes()[:4] == b"\x89PNG"


def _check_scene_json(res, name, named=True):
    """``named``: the special points name their paths (not fig08, whose paths join two branches)."""
    from test_stability_scenes2 import _assert_marked_on_named_paths
    assert set(res) >= {"params", "paths", "special_points", name}
    n = len(res[name])
    assert len(res["paths"]) == PAIRS
    for p in res["paths"]:
        assert set(p) >= {"name", "re", "im"} and len(p["re"]) == n == len(p["im"])
    for sp in res["special_points"]:
        assert sp["type"] in ("HB", "HH", "BP") and sp["located"] == "spectrum bisection"
        assert set(sp) >= {"B", "omega", "gamma", "R", "lambda"} and len(sp["lambda"]) == 2
    if named:
        _assert_marked_on_named_paths(res[name], res["paths"], res["special_points"], name)


@pytest.mark.slow
def test_scene_fig07(tmp_path):
    from coathanger.scenes import _scene, fig07
    _scene.run_scene(fig07, str(tmp_path), {})
    res = json.loads((tmp_path / "fig07.json").read_text())
    _check_scene_json(res, "B")
    bps = [s for s in res["special_points"] if s["type"] == "BP"]
    assert [s["n"] for s in bps] == [1, 2]
    for s in bps:
        assert abs(s["relative_error"]) < 1e-6
    assert res["lambda_squared_max_relative_imag"] < 1e-8


@pytest.mark.slow
@pytest.mark.parametrize("scene, name", [("fig08", "B"), ("fig09", "B"), ("fig12", "omega")])
def test_scene_shapes(tmp_path, scene, name):
    import importlib
    from coathanger.scenes import _scene
    mod = importlib.import_module(f"coathanger.scenes.{scene}")
    _scene.run_scene(mod, str(tmp_path), {})
    res = json.loads((tmp_path / f"{scene}.json").read_text())
    _check_scene_json(res, name, named=scene != "fig08")
    if scene == "fig08":
        assert res["stable_b1"]
    if scene == "fig09":
        assert res["unstable_b2"]


def test_point_spectrum_refuses_an_empty_list_of_shifts():
    # no shift to try is the caller's slip: said as such, not a bare TypeError
    with pytest.raises(ValueError, match="shifts is empty"):
        stability.point_spectrum(None, 4, shifts=[])
