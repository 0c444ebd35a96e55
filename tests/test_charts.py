"""Stability charts of b1 (issue 9 items 4-5): the chart cells against the continued b1 and
against independent secants (tests/stability_points: the helix and the spectrum called
without the chart code), the sign changes against the known Hopf / Hamiltonian-Hopf
points (docs/results.md Sections 6.2-6.3), the boundary check itself on synthetic
charts, the scenes, and the same numbers on a local Dask cluster."""

import json
import math

import numpy as np
import pytest

import stability_points as sp
from coathanger.rod import charts, stability
from coathanger.scenes import _scene, chart_omega_B, chart_R_B

HOPF_B35 = 2.4282671517            # docs/results.md Section 6.2 (gamma = 0.05, LINBC default)
HH_R0553 = (23.2589, 54.7984)       # docs/results.md Section 6.3 (omega = gamma = 0)
OMEGAS, BS = [2.0, 2.25, 2.5, 2.75], [30.0, 35.0, 40.0]


def _max_re_secant_function(B):
    """max Re of the six eigenvalues nearest 3i on the exact helix, built by the tests'
    own helpers (stability_points), as the damped checks of test_stability_checks do."""
    def f(w):
        sol = sp.helix_solution(1, B, omega=w, damping=0.05)
        return float(np.max(sp.spectrum(sol, "paper", count=6, shift=3j).eigenvalues.real))
    return f


@pytest.fixture(scope="module")
def small_omega_B():
    """4 x 3 cells around the Hopf point, on a process pool of 2 workers and in-process."""
    pool = charts.chart_omega_B(OMEGAS, BS, 0.05, workers=2)
    serial = charts.chart_omega_B(OMEGAS, BS, 0.05, executor="serial")
    return pool, serial


def test_omega_B_chart_is_the_same_on_a_process_pool_and_in_process(small_omega_B):
    pool, serial = small_omega_B
    assert pool["failures"] == [] and pool["cells"] == 12
    for key in ("max_re", "lambda", "unstable", "backward"):
        assert pool[key] == serial[key], key                 # bitwise (== on floats)
    assert pool["executor"] == "process" and serial["executor"] == "serial"


def test_omega_B_sign_change_brackets_the_hopf_point_at_B_35(small_omega_B):
    chart = small_omega_B[0]
    assert charts.brackets(chart, (HOPF_B35, 35.0), "x")
    assert not charts.brackets(chart, (2.1, 35.0), "x")      # the check can fail
    assert not charts.brackets(chart, (HOPF_B35, 35.0), "y")
    j = BS.index(35.0)
    assert [chart["unstable"][i][j] for i in range(len(OMEGAS))] == [False, False, True, True]


def test_omega_B_boundary_lies_on_an_independent_hopf_locus(small_omega_B):
    """The Hopf omega at B = 30 and 40 by a secant on max Re (independent of the chart
    code), with the known B = 35 value: every sign change of the chart lies on this
    polyline within a grid spacing, and the changes along omega are bracketed by it."""
    chart = small_omega_B[0]
    locus = {"name": "secant", "x": [], "y": []}
    for B, bracket in ((30.0, (2.5, 2.75)), (35.0, None), (40.0, (2.5, 2.75))):
        w = HOPF_B35 if bracket is None else sp.secant(_max_re_secant_function(B), *bracket, tol=1e-8)
        locus["x"].append(w)
        locus["y"].append(B)
    assert abs(locus["x"][1] - sp.secant(_max_re_secant_function(35.0), 2.25, 2.5, tol=1e-10)) < 1e-8
    report = charts.check_boundary(chart, [locus])
    assert report["ok"] and len(report["changes"]) >= 4, report
    along_omega = [c for c in report["changes"] if c["axis"] == "x"]
    assert along_omega and all(c["distance"] == 0.0 for c in along_omega)
    shifted = {"name": "shifted", "x": [w - 0.6 for w in locus["x"]], "y": locus["y"]}
    assert not charts.check_boundary(chart, [shifted])["ok"]


def test_exact_helix_cell_agrees_with_the_continued_b1():
    """A chart cell (exact helix on a uniform mesh) against b1 continued from BP1 to B = 35
    and then in omega (solution_on_branch): the same eigenvalues to 1e-8."""
    cell = charts.omega_B_cell(2.5, 35.0, 0.05)
    sol = stability.solution_on_branch("b1", {"B": 35.0, "omega": 2.5, "damping": 0.05})
    lam = sp.spectrum(sol, "paper", count=6, shift=3j).eigenvalues
    top = lam[np.argmax(lam.real)]
    assert abs(cell["max_re"] - top.real) < 1e-8
    assert abs(abs(cell["lambda"][1]) - abs(top.imag)) < 1e-8
    assert cell["unstable"] and cell["max_re"] > 0.01


def test_R_B_columns_bracket_the_hh_points_at_R_0553_and_b1_is_stable_at_R_1():
    dB = [0.1, 0.5, 20.0, 31.0, 32.5]
    chart = charts.chart_R_B([0.553, 1.0], dB, workers=2)
    assert chart["failures"] == []
    for i, R in enumerate((0.553, 1.0)):
        assert abs(chart["BP1_computed"][i] - math.pi ** 3 * math.sqrt(R)) < 1e-8
        assert chart["Y"][i] == pytest.approx([math.pi ** 3 * math.sqrt(R) + d for d in dB], abs=1e-12)
    assert chart["unstable"][0] == [False, True, True, True, False]
    assert chart["unstable"][1] == [False] * 5                          # Section 6.1
    assert max(abs(v) for v in chart["max_re"][1]) < 1e-8
    for B in HH_R0553:
        assert charts.brackets(chart, (0.553, B), "y"), B
    assert not charts.brackets(chart, (0.553, 40.0), "y")


_REAL_CELL = charts.omega_B_cell


def flaky_cell(omega, B, damping, **kw):
    """A cell task that fails at omega = 2.25 (module level: tasks are pickled)."""
    if omega == 2.25:
        raise RuntimeError("no convergence (made up)")
    return _REAL_CELL(omega, B, damping, **kw)


def test_a_failing_cell_is_reported_with_its_parameters_and_the_chart_kept(monkeypatch):
    monkeypatch.setattr(charts, "omega_B_cell", flaky_cell)
    chart = charts.chart_omega_B([2.25, 2.5], [35.0], 0.05, executor="serial")
    assert chart["max_re"][0] == [None] and chart["max_re"][1][0] > 0
    (f,) = chart["failures"]
    assert f["params"]["omega"] == 2.25 and f["params"]["B"] == 35.0
    assert f["error"] == "RuntimeError" and "made up" in f["message"] and f["cells"] == [[0, 0]]


def test_cells_below_the_buckling_curve_are_masked_not_computed():
    chart = charts.chart_omega_B([0.0, 3.0], [29.0, 30.0], 0.05, executor="serial")
    B1 = [math.pi ** 3, math.pi ** 3 - 9 / math.pi + 9 * math.pi * 0.001]     # formula (B)
    assert chart["buckling"]["y"] == pytest.approx(B1, rel=1e-12)
    assert chart["cells"] == 2 and None not in chart["max_re"][1]         # B_1(3) = 28.17
    assert chart["max_re"][0] == [None, None] and chart["masked"][0][0] and chart["masked"][0][1]
    assert chart["masked"][1] == [None, None]


# ------------------------------------------------ the boundary check on synthetic charts
def _synthetic(boundary_x, nx=6, ny=4):
    """A rectangular chart on [0, 1] x [10, 40], unstable where x > boundary_x(y)."""
    x, y = np.linspace(0, 1, nx), np.linspace(10, 40, ny)
    X, Y = np.meshgrid(x, y, indexing="ij")
    U = (X > boundary_x(Y)).tolist()
    return {"X": X.tolist(), "Y": Y.tolist(), "unstable": U}


def test_check_boundary_on_a_synthetic_chart():
    chart = _synthetic(lambda y: 0.37 + 0.0 * y)
    line = {"name": "x = 0.37", "x": [0.37, 0.37], "y": [0.0, 50.0]}
    rep = charts.check_boundary(chart, [line])
    assert rep["ok"] and len(rep["changes"]) == 4 and rep["worst"] == 0.0
    far = {"name": "x = 0.9", "x": [0.9, 0.9], "y": [0.0, 50.0]}
    rep = charts.check_boundary(chart, [far])
    assert not rep["ok"] and len(rep["unexplained"]) == 4
    assert all(c["distance"] == pytest.approx((0.9 - 0.4) / 0.2) for c in rep["changes"])
    # within one spacing but not crossing: accepted at tol = 1, refused at tol = 0.1
    near = {"name": "x = 0.55", "x": [0.55, 0.55], "y": [0.0, 50.0]}
    assert charts.check_boundary(chart, [near])["ok"]
    assert not charts.check_boundary(chart, [near], tol=0.1)["ok"]
    # a sloping boundary: changes along both axes, all on the line
    slope = _synthetic(lambda y: 0.1 + 0.02 * (y - 10), nx=11, ny=7)
    rep = charts.check_boundary(slope, [{"name": "s", "x": [0.1, 0.7], "y": [10.0, 40.0]}])
    assert rep["ok"] and {c["axis"] for c in rep["changes"]} == {"x", "y"}
    with pytest.raises(ValueError, match="no curves"):
        charts.check_boundary(chart, [])


def test_read_loci_formats_and_errors(tmp_path):
    f15 = tmp_path / "fig15.json"
    f15.write_text(json.dumps({"loci": [{"gamma": 0.05, "omega": [2.4, 2.5], "B": [35, 40], "ends": [[2.6, 30]]},
                                        {"gamma": 0.0, "omega": [0.1], "B": [31], "ends": []}]}))
    loci = charts.read_loci(f15, "omega_B")
    assert [c["name"] for c in loci] == ["gamma = 0.05", "gamma = 0"] and loci[0]["x"] == [2.4, 2.5]
    f20 = tmp_path / "fig20.json"
    f20.write_text(json.dumps({"loci": [{"name": "H12", "R": [0.5, 0.6], "B": [23, 25], "ends": []}]}))
    assert charts.read_loci(f20, "R_B")[0]["name"] == "H12"
    with pytest.raises(ValueError, match="locus 0 lacks name, R"):
        charts.read_loci(f15, "R_B")
    with pytest.raises(ValueError, match="missing.json"):
        charts.read_loci(tmp_path / "missing.json", "R_B")
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    with pytest.raises(ValueError, match="not JSON"):
        charts.read_loci(bad, "R_B")


# --------------------------------------------------------------------------- scenes
def test_scene_settings_are_parsed_with_the_scenes_own_keys():
    s = _scene.parse_settings(["n_omega=3", "loci=out/fig15.json", "workers=2", "damping=0.02"],
                              chart_omega_B.SETTINGS)
    assert s == {"n_omega": 3, "loci": "out/fig15.json", "workers": 2, "damping": 0.02}
    with pytest.raises(ValueError, match="--set workers=0: not a positive integer"):
        _scene.parse_settings(["workers=0"], chart_omega_B.SETTINGS)
    with pytest.raises(ValueError, match="--set executor=gpu: give process, thread or serial"):
        _scene.parse_settings(["executor=gpu"], chart_omega_B.SETTINGS)
    with pytest.raises(ValueError, match="nor one of this scene's"):
        _scene.parse_settings(["n_R=3"], chart_omega_B.SETTINGS)
    with pytest.raises(ValueError, match="omega is a grid axis"):
        chart_omega_B.compute({"omega": 1.0})
    with pytest.raises(ValueError, match="do not --set damping"):
        chart_R_B.compute({"damping": 0.05})


def test_chart_omega_B_scene_with_loci(tmp_path):
    """A 2 x 1 chart with a fig15-style loci file: the locus of the chart's gamma drawn
    and checked, the known point bracketed, JSON and PNG written."""
    loci = tmp_path / "fig15.json"
    loci.write_text(json.dumps({"loci": [
        {"gamma": 0.05, "omega": [HOPF_B35, HOPF_B35], "B": [34.0, 36.0], "ends": []},
        {"gamma": 0.01, "omega": [1.0, 1.1], "B": [35.0, 36.0], "ends": []}]}))
    settings = {"omega_min": 2.25, "omega_max": 2.5, "n_omega": 2, "B_min": 35.0, "n_B": 1,
                "executor": "serial", "loci": str(loci)}
    out = _scene.run_scene(chart_omega_B, str(tmp_path), settings)
    res = json.loads(open(out["json"]).read())
    assert [c["name"] for c in res["loci"]] == ["gamma = 0.05"]
    assert res["check"]["ok"] and res["check"]["changes"][0]["distance"] == 0.0
    assert res["known_points"][0]["bracketed"] is True
    assert res["chart"]["unstable"] == [[False], [True]]
    assert (tmp_path / "chart_omega_B.png").stat().st_size > 10000


def test_chart_R_B_scene_small_grid(tmp_path):
    settings = {"R_min": 0.553, "n_R": 1, "dB_min": 0.1, "dB_max": 0.5, "n_dB": 2, "pairs": 3,
                "executor": "serial"}
    out = _scene.run_scene(chart_R_B, str(tmp_path), settings)
    res = json.loads(open(out["json"]).read())
    assert res["chart"]["unstable"] == [[False, True]]
    assert [k["bracketed"] for k in res["known_points"]] == [True, None]    # 54.8 is off the grid
    assert (tmp_path / "chart_R_B.png").stat().st_size > 10000


def test_chart_scene_from_the_command_line(tmp_path, capsys):
    from coathanger import cli
    rc = cli.main(["scene", "chart_omega_B", "--out", str(tmp_path), "--quiet", "--set", "n_omega=1",
                   "omega_min=2.5", "n_B=1", "B_min=35", "executor=serial"])
    assert rc == 0 and "chart_omega_B: wrote" in capsys.readouterr().out
    res = json.loads((tmp_path / "chart_omega_B.json").read_text())
    assert res["chart"]["unstable"] == [[True]] and res["params"]["run_on"] == "serial"
    assert cli.main(["scene", "chart_omega_B", "--out", str(tmp_path), "--set", "workers=two"]) == 2
    assert "--set workers=two: not a number" in capsys.readouterr().err


# ---------------------------------------------------------------------------- Dask
def _dask_chart(processes):
    distributed = pytest.importorskip("distributed", reason="Dask is not installed (pip install \".[dask]\")")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=processes,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        return charts.chart_omega_B([2.25, 2.5], [35.0, 40.0], 0.05, executor=client.get_executor())


def test_chart_on_a_local_dask_cluster_gives_the_process_pool_numbers():
    """Dask's client.get_executor(), unchanged, on a local cluster of two (thread) workers:
    the same numbers as the process pool, bitwise.  Thread workers: process workers take
    10-30 s to start on this shared machine (the slow test below runs them)."""
    dask = _dask_chart(processes=False)
    pool = charts.chart_omega_B([2.25, 2.5], [35.0, 40.0], 0.05, workers=2)
    assert dask["failures"] == [] and dask["executor"] == "ClientExecutor"
    for key in ("max_re", "lambda", "unstable"):
        assert dask[key] == pool[key], key


@pytest.mark.slow
def test_chart_on_a_local_dask_cluster_of_processes():
    dask = _dask_chart(processes=True)
    serial = charts.chart_omega_B([2.25, 2.5], [35.0, 40.0], 0.05, executor="serial")
    for key in ("max_re", "lambda", "unstable"):
        assert dask[key] == serial[key], key


@pytest.mark.slow
def test_chart_scene_on_dask_local(tmp_path):
    """--set dask=local: a LocalCluster of `workers` processes made for the run and closed."""
    pytest.importorskip("distributed", reason="Dask is not installed (pip install \".[dask]\")")
    settings = {"omega_min": 2.25, "omega_max": 2.5, "n_omega": 2, "B_min": 35.0, "n_B": 1,
                "dask": "local", "workers": 2}
    out = _scene.run_scene(chart_omega_B, str(tmp_path), settings)
    res = json.loads(open(out["json"]).read())
    assert res["params"]["run_on"] == "dask (local)" and res["chart"]["executor"] == "ClientExecutor"
    assert res["chart"]["unstable"] == [[False], [True]]


def test_fig20_seeds_setting():
    from coathanger.scenes import fig20
    from coathanger.rod import hh_loci
    assert _scene.parse_settings(["seeds=0,2"], fig20.SETTINGS) == {"seeds": (0, 2)}
    assert _scene.parse_settings(["seeds=all"], fig20.SETTINGS)["seeds"] == tuple(range(len(hh_loci.SEEDS)))
    for bad in ("seeds=9", "seeds=x"):
        with pytest.raises(ValueError, match="--set seeds=.*indices 0..3 into hh_loci.SEEDS"):
            _scene.parse_settings([bad], fig20.SETTINGS)


@pytest.mark.slow
def test_omega_B_chart_boundary_lies_on_the_continued_hopf_loci(tmp_path):
    """Issue 9 item 5 on the scenes' own data: the gamma = 0.05 loci as fig15 computes and
    writes them (loci.hopf_loci, fig15.locus_entry) and the chart scene on its default grid
    read from that JSON: every sign change of max Re lambda lies on a continued locus
    within one grid spacing, and there are sign changes along both axes."""
    from coathanger.rod import linearisation as lin
    from coathanger.rod import loci
    from coathanger.scenes import fig15
    entries = [fig15.locus_entry(L, lin.LINBC_AS_ENDBC) for L in loci.hopf_loci(0.05)]
    path = tmp_path / "fig15.json"
    path.write_text(json.dumps({"loci": entries}))
    out = chart_omega_B.compute({"loci": str(path), "executor": "serial"})
    report = out["check"]
    assert out["chart"]["failures"] == []
    assert report["ok"], report["unexplained"]
    assert {c["axis"] for c in report["changes"]} == {"x", "y"} and len(report["changes"]) >= 4
    # the check can fail: the same loci moved by two grid spacings in omega are refused
    moved = [{**c, "x": [w + 0.5 for w in c["x"]]} for c in charts.read_loci(path, "omega_B")]
    assert not charts.check_boundary(out["chart"], moved)["ok"]
