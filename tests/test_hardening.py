"""Bad input, faults and interrupted writes (issue 6): each test drives one
case of tests/reliability_cases.py, the source of docs/reliability.md.

The CLI is driven in-process (``cli.main``) except where the real process
matters (no traceback on stderr, exit status); package functions are
replaced with ``monkeypatch`` only to inject a fault (a kill between two
renames, a full disk) or to prove that nothing is computed.
"""

import dataclasses
import errno
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy

import coathanger as ch
from coathanger import autofiles, cli
from coathanger.autofiles import AutoFileError, load, read_s, save, write_s
from coathanger.constants import ConstantsError
from coathanger.engine import EngineError, node_coordinates
from coathanger.results import BifurcationDiagram, Branch, Solution
from coathanger.runner import NoConvergence, RunError
from coathanger.symbolic import Model

ROOT = Path(__file__).resolve().parents[1]
C_EXP = str(ROOT / "demos" / "c.exp")
IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


def run_cli(capsys, *args):
    """(exit status, stdout, stderr lines) of ``coathanger ARGS`` in-process."""
    code = cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, [ln for ln in err.splitlines() if ln.strip()]


def error_of(lines):
    """The one error line (warnings before it are 'coathanger: warning: ...')."""
    errors = [ln for ln in lines if not ln.startswith("coathanger: warning:")]
    assert len(errors) == 1, lines
    assert "Traceback" not in errors[0]
    return errors[0]


def unwritable(tmp_path):
    """A directory path that cannot be created, even by root: its parent is a file."""
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory\n")
    return blocker / "out"


@pytest.fixture(scope="module")
def exp_s_file(tmp_path_factory):
    """b.exp/s.exp of a short exp run (labels 1 = EP start, ...)."""
    d = tmp_path_factory.mktemp("exp")
    r = ch.run("exp", c=C_EXP, NMX=12)
    save(r, "exp", directory=d)
    return d


# ---------------------------------------------------------------- CLI (6)
@pytest.mark.parametrize("setting, reason", [
    ("DS=0", "DS"),
    # the engine-contract helper validates EPSL and ITNW first; either reason is the real one
    ("EPSL=-1", r"EPSL|did not converge"),
    ("ITNW=0", r"ITNW|did not converge"),
], ids=["DS=0", "EPSL=-1", "ITNW=0"])
def test_run_with_no_point_reports_the_reason(capsys, tmp_path, setting, reason):
    code, out, err = run_cli(capsys, "run", "exp", "-c", C_EXP, "--out", tmp_path, setting)
    line = error_of(err)
    assert code != 0
    assert "KeyError" not in line and "NEWTON" not in line
    import re
    assert re.search(reason, line), line
    assert not list(tmp_path.iterdir()), "no b./s./d. files for an empty run"


def test_restart_from_an_s_file_with_nan_names_file_and_line(capsys, tmp_path, exp_s_file):
    lines = (exp_s_file / "s.exp").read_text().splitlines()
    lines[2] = lines[2][:23] + "NaN".rjust(19) + lines[2][42:]
    bad = tmp_path / "s.nan"
    bad.write_text("\n".join(lines) + "\n")
    code, _, err = run_cli(capsys, "run", "exp", "-c", C_EXP, "-s", bad, "IRS=1",
                           "--out", tmp_path / "o")
    line = error_of(err)
    assert code == 2
    assert f"{bad}, line 3" in line and "nan" in line and "not a finite number" in line


# ---------------------------------------------------------- CLI errors (9)
def _raise(exc):
    def fake(*a, **k):
        raise exc
    return fake


@pytest.mark.parametrize("exc, code, text", [
    (ConstantsError("c.x, line 3: bad value for NTST", key="NTST"), 2, "c.x, line 3: bad value for NTST"),
    (EngineError("starting solution has shape (3, 2)"), 1, "starting solution has shape (3, 2)"),
    (AutoFileError("s.x, line 7: bad number"), 2, "s.x, line 7: bad number"),
    (NoConvergence("exp: branch 1 ended in MX", None), 1, "no convergence: exp: branch 1 ended in MX"),
    (RunError("exp: need DS /= 0"), 1, "exp: need DS /= 0"),
    (FileNotFoundError(errno.ENOENT, "No such file or directory", "s.gone"), 2,
     "No such file or directory: 's.gone'"),
    (ValueError("model 'm': f[0]: 'x.y' is not allowed"), 2, "model 'm': f[0]"),
    (RuntimeError("b1 did not reach B = 35"), 1, "b1 did not reach B = 35"),
    (TypeError("unexpected"), 3, "internal error (TypeError: unexpected); rerun with --debug"),
], ids=lambda x: type(x).__name__ if isinstance(x, BaseException) else None)
def test_every_error_class_is_one_line_and_nonzero(capsys, tmp_path, monkeypatch, exc, code, text):
    monkeypatch.setattr("coathanger.runner.run", _raise(exc))
    got, _, err = run_cli(capsys, "run", "exp", "-c", C_EXP, "--out", tmp_path)
    line = error_of(err)
    assert got == code
    assert line.startswith("coathanger: ") and text in line


def test_debug_shows_the_traceback(tmp_path, monkeypatch):
    monkeypatch.setattr("coathanger.runner.run", _raise(EngineError("boom")))
    with pytest.raises(EngineError, match="boom"):
        cli.main(["run", "exp", "-c", C_EXP, "--out", str(tmp_path), "--debug"])


def test_the_real_process_prints_no_traceback(tmp_path):
    res = subprocess.run([sys.executable, "-m", "coathanger.cli", "run", "exp", "-c", "no-such-file",
                          "--out", str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert res.stderr.strip() == "coathanger: No such file or directory: 'no-such-file'"


@pytest.mark.parametrize("setting", ["R=0", "Gamma=0"])
def test_scene_that_cannot_start_is_one_line(capsys, tmp_path, setting):
    # refused before computing (rod/checks.py), as bad input
    code, _, err = run_cli(capsys, "scene", "fig04", "--quiet", "--out", tmp_path, "--set", setting)
    line = error_of(err)
    assert code == 2
    assert f"{setting.split('=')[0]} = 0 must be > 0" in line


def test_scene_refusing_its_parameters_is_one_line(capsys, tmp_path):
    code, _, err = run_cli(capsys, "scene", "fig10", "--quiet", "--out", tmp_path, "--set", "omega=1")
    assert code == 2 and "do not --set omega" in error_of(err)


# ------------------------------------------------ --out checked first (2)
def test_run_refuses_an_unwritable_out_before_computing(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr("coathanger.runner.run", _raise(AssertionError("computed")))
    code, _, err = run_cli(capsys, "run", "exp", "-c", C_EXP, "--out", unwritable(tmp_path))
    line = error_of(err)
    assert code == 2 and "is not writable" in line and "a-file/out" in line


def test_scene_refuses_an_unwritable_out_before_computing(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr("coathanger.scenes.fig04.compute", _raise(AssertionError("computed")))
    code, _, err = run_cli(capsys, "scene", "fig04", "--quiet", "--out", unwritable(tmp_path))
    line = error_of(err)
    assert code == 2 and "is not writable" in line


@pytest.mark.skipif(IS_ROOT, reason="root writes into read-only directories")
def test_run_refuses_a_read_only_out(capsys, tmp_path, monkeypatch):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    monkeypatch.setattr("coathanger.runner.run", _raise(AssertionError("computed")))
    try:
        code, _, err = run_cli(capsys, "run", "exp", "-c", C_EXP, "--out", ro)
    finally:
        ro.chmod(0o755)
    assert code == 2 and "is not writable" in error_of(err)


# ------------------------------------------------------ atomic output (2)
def _two_runs():
    return ch.run("exp", c=C_EXP, NMX=12), ch.run("exp", c=C_EXP, NMX=20, DS=0.02, UZR={})


def _files(d):
    return {p.name: p.read_bytes() for p in Path(d).iterdir()}


def test_a_kill_between_the_renames_is_detected_by_load(tmp_path, monkeypatch):
    old, new = _two_runs()
    save(old, "exp", directory=tmp_path)
    real, calls = os.replace, []

    def killed_after_one(src, dst):
        calls.append(dst)
        if len(calls) > 1:
            raise KeyboardInterrupt    # the kill: the b-file is new, s and d are old
        real(src, dst)

    monkeypatch.setattr(os, "replace", killed_after_one)
    with pytest.raises(KeyboardInterrupt):
        save(new, "exp", directory=tmp_path)
    monkeypatch.undo()
    assert sorted(_files(tmp_path)) == ["b.exp", "d.exp", "s.exp"], "no temporary file left"
    with pytest.raises(AutoFileError, match="are not from the same run"):
        load("exp", directory=tmp_path)


def test_a_full_disk_leaves_the_old_files_whole(tmp_path, monkeypatch):
    old, new = _two_runs()
    save(old, "exp", directory=tmp_path)
    before = _files(tmp_path)
    real, calls = os.fsync, []

    def full_on_the_third(fd):
        calls.append(fd)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        real(fd)

    monkeypatch.setattr(os, "fsync", full_on_the_third)
    with pytest.raises(OSError, match="No space left"):
        save(new, "exp", directory=tmp_path)
    assert _files(tmp_path) == before
    assert load("exp", directory=tmp_path).labels() == old.labels()


@pytest.mark.parametrize("mix", ["b-new-s-old", "b-old-s-new"])
def test_load_refuses_b_and_s_of_different_runs(tmp_path, mix):
    old, new = _two_runs()
    save(old, "old", directory=tmp_path)
    save(new, "new", directory=tmp_path)
    b, s = ("new", "old") if mix == "b-new-s-old" else ("old", "new")
    os.replace(tmp_path / f"b.{b}", tmp_path / "b.mix")
    os.replace(tmp_path / f"s.{s}", tmp_path / "s.mix")
    with pytest.raises(AutoFileError, match=r"b\.mix and .*s\.mix are not from the same run"):
        load("mix", directory=tmp_path)


def test_load_still_reads_a_consistent_pair(tmp_path):
    old, _ = _two_runs()
    save(old, "exp", directory=tmp_path)
    d = load("exp", directory=tmp_path)
    assert d.labels() == old.labels()
    for a, b in zip(d.solutions, old.solutions):
        np.testing.assert_allclose(a.u, b.u, rtol=1e-10, atol=1e-300)


class _Scene:
    NAME = "dummy"

    def __init__(self, fail_in_draw=False):
        self.fail_in_draw, self.computed = fail_in_draw, 0

    def compute(self, settings):
        self.computed += 1
        return {"x": [1.0, 2.0]}

    def draw(self, result, path):
        with open(path, "wb") as f:
            f.write(b"\x89PNG new")
        if self.fail_in_draw:
            raise RuntimeError("killed while drawing")


def test_scene_json_and_png_are_replaced_whole(tmp_path):
    from coathanger.scenes import _scene
    (tmp_path / "dummy.json").write_text('{"old": true}')
    (tmp_path / "dummy.png").write_bytes(b"\x89PNG old")
    with pytest.raises(RuntimeError, match="killed while drawing"):
        _scene.run_scene(_Scene(fail_in_draw=True), str(tmp_path), {})
    assert _files(tmp_path) == {"dummy.json": b'{"old": true}', "dummy.png": b"\x89PNG old"}
    _scene.run_scene(_Scene(), str(tmp_path), {})
    assert sorted(_files(tmp_path)) == ["dummy.json", "dummy.png"]
    assert (tmp_path / "dummy.png").read_bytes() == b"\x89PNG new"
    assert '"x"' in (tmp_path / "dummy.json").read_text()


def test_scene_refuses_unwritable_out_without_computing(tmp_path):
    from coathanger.scenes import _scene
    scene = _Scene()
    with pytest.raises(OSError, match="is not writable"):
        _scene.run_scene(scene, str(unwritable(tmp_path)), {})
    assert scene.computed == 0


# --------------------------------------------------- expressions (3)
def test_string_expressions_run_no_code(tmp_path):
    marker = tmp_path / "pwned"
    evil = f'__import__("os").system("touch {marker}")'
    with pytest.raises(ValueError, match=r"f\[1\].*is not allowed"):
        Model("evil", ["x", "y"], ["k"], f=["y", evil])
    for text in ["x.__class__", "().__class__", "[x][0]", "'a'", "lambda: 1", "exec('1')",
                 "sin(x, key=1)", "9**9**9**9"]:
        with pytest.raises(ValueError, match="is not allowed"):
            Model("evil", ["x", "y"], ["k"], f=["y", text])
    assert not marker.exists()


def test_string_expressions_are_the_sympy_ones():
    m = Model("strs", ["u", "v"], ["lam"], f=["v", "-lam*exp(u) + sin(pi*u)/2"],
              bc=["u(0)", "u1.u - 1"], ic=["u**2 - lam"], start=["s", "1 - s"])
    u, v, lam, s = m.u.u, m.u.v, m.p.lam, m.s
    assert m.f == (v, -lam * sympy.exp(u) + sympy.sin(sympy.pi * u) / 2)
    assert m.bc == (m.u0.u, m.u1.u - 1)
    assert m.ic == (u ** 2 - lam,) and m.start == (s, 1 - s)


@pytest.mark.parametrize("what", ["f", "bc", "ic", "start"])
@pytest.mark.parametrize("form", ["sympy", "string"])
def test_complex_values_are_an_error_naming_the_expression(what, form):
    x = sympy.Symbol("x", real=True)
    base = dict(f=[x], bc=[], ic=[], start=[0])
    if form == "sympy":
        bad = {"f": sympy.I * x, "bc": sympy.I * sympy.Symbol("x(0)", real=True),
               "ic": x + sympy.sqrt(-2), "start": 1 + sympy.I}[what]
    else:
        bad = {"f": "I*x", "bc": "2j*x(1)", "ic": "x + sqrt(-2)", "start": "1 + I"}[what]
    base[what] = [bad]
    with pytest.raises(ValueError, match=rf"model 'cx': {what}\[0\].*(complex|imaginary)"):
        Model("cx", ["x"], [], **base)


@pytest.mark.parametrize("where", ["defaults", "start_par"])
def test_complex_parameter_values_are_an_error_naming_them(where):
    with pytest.raises(ValueError, match=rf"model 'cx': {where}: k = 1j is not a real number"):
        Model("cx", ["x"], ["k"], f=["k*x"], **{where: {"k": 1j}})


# ----------------------------------------------- s-file mesh (10)
def _nonuniform_solution():
    ntst, ncol = 10, 4
    mesh = np.linspace(0.0, 1.0, ntst + 1) ** 1.5
    t = node_coordinates(mesh, ncol)
    u = np.column_stack([np.sin(t), np.cos(t)])
    return Solution(label=1, ty=9, pt=1, branch=1, ntst=ntst, ncol=ncol, t=t, u=u, par=[0.5], icp=[1])


def _with_header(path, ntst, ncol):
    lines = path.read_text().splitlines()
    h = lines[0].split()
    h[9], h[10] = str(ntst), str(ncol)
    lines[0] = "".join(w.rjust(n) for w, n in zip(h, (6, 6, 6, 6, 6, 6, 8, 6, 8) + (5,) * 7))
    path.write_text("\n".join(lines) + "\n")


def test_a_good_nonuniform_mesh_reads_back(tmp_path):
    sol = _nonuniform_solution()
    write_s(tmp_path / "s.ok", [sol])
    (back,) = read_s(tmp_path / "s.ok")
    np.testing.assert_allclose(back.t, sol.t, rtol=0, atol=1e-10)


@pytest.mark.parametrize("ntst, ncol", [(8, 5), (5, 8), (4, 10), (2, 20)])
def test_corrupted_ntst_ncol_with_the_same_node_count_is_rejected(tmp_path, ntst, ncol):
    path = tmp_path / "s.bad"
    write_s(path, [_nonuniform_solution()])
    _with_header(path, ntst, ncol)
    with pytest.raises(AutoFileError, match=rf"{path}, line \d+: solution 1: .*NTST={ntst}, NCOL={ncol}"):
        read_s(path)


@pytest.mark.parametrize("ntst, ncol", [(20, 2), (40, 1)])
def test_a_refinement_of_the_mesh_is_the_same_nodes(tmp_path, ntst, ncol):
    """The limit of the check: NCOL' dividing NCOL (or a uniform mesh) puts
    every node where the corrupted header says, so the file is a valid
    solution of that discretisation and reads (nothing is shifted)."""
    path = tmp_path / "s.refined"
    sol = _nonuniform_solution()
    write_s(path, [sol])
    _with_header(path, ntst, ncol)
    (back,) = read_s(path)
    assert (back.ntst, back.ncol) == (ntst, ncol)
    np.testing.assert_allclose(back.t, sol.t, rtol=0, atol=1e-10)


def test_a_node_count_that_does_not_fit_ntst_ncol_names_file_and_line(tmp_path):
    path = tmp_path / "s.bad"
    write_s(path, [_nonuniform_solution()])
    _with_header(path, 12, 4)
    with pytest.raises(AutoFileError, match=rf"{path}, line 1: solution 1: NTST=12, NCOL=4 need "
                                            r"NTST\*NCOL\+1 = 49 mesh nodes, the header says NTPL = 41"):
        read_s(path)


def test_a_non_increasing_mesh_is_rejected_naming_the_line(tmp_path):
    path = tmp_path / "s.bad"
    write_s(path, [_nonuniform_solution()])
    lines = path.read_text().splitlines()
    lines[5], lines[6] = lines[6], lines[5]      # nodes 4 and 5 (lines 6, 7) swapped
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(AutoFileError, match=rf"{path}, line 7: solution 1: .*not increasing"):
        read_s(path)


# ---------------------------------------------------- scene constants (7)
@pytest.fixture(scope="module")
def straight():
    from coathanger.rod import driver
    return driver.straight_branch(dict(driver.DEFAULT_PARAMS), {"NMX": 60, "DS": 2.0}, nbp=1)


def test_scene_constants_reach_the_straight_branch(straight):
    b = straight.diagram[0]
    assert len(b) <= 60 and b.constants["NMX"] == 60 and b.constants["DS"] == 2.0
    assert len(straight.branch_points) == 1


def test_scene_constants_reach_the_helical_branch(straight):
    from coathanger.rod import driver
    bp = straight.branch_points[0]
    d = driver.helical_branch(bp, 1, B_stop=60.0, constants={
        "NMX": 7, "DS": 0.01, "THL": {"B": 2e-3}, "THU": {"F1": 5e-4}})
    c = d[0].constants
    assert len(d[0]) == 7 and c["NMX"] == 7 and c["DS"] == 0.01
    assert c["THL"][1] == 2e-3                          # the caller's weight for B
    assert c["THU"][4] == 5e-4                          # and for F1 (U(4) of the rod)
    assert c["THU"][7] == pytest.approx(1 / np.pi ** 2)  # the driver's own M1 weight kept


@pytest.mark.parametrize("setting", ["NMX=40", "DS=0.5", "THL={'B': 1e-3}", "THU={'F1': 1e-3}"])
def test_scene_accepts_every_constant_its_help_lists(setting, monkeypatch):
    """fig04's compute as the CLI calls it (before: 'got multiple values for
    keyword argument'), cut to two branch points and 3-point helical branches."""
    from coathanger.rod import driver
    from coathanger.scenes import _scene, fig04
    straight_branch, helical_branch = driver.straight_branch, driver.helical_branch

    def two_bps(params, consts, nbp, **kw):
        return straight_branch(params, consts, nbp=2, **kw)

    def short(bp, n, **kw):
        return helical_branch(bp, n, **{**kw, "constants": {**kw["constants"], "NMX": 3}})

    monkeypatch.setattr(driver, "straight_branch", two_bps)
    monkeypatch.setattr(driver, "helical_branch", short)
    key, value = setting.split("=", 1)
    result = fig04.compute(_scene.parse_settings([setting]))
    assert len(result["branch_points"]) == 2
    assert [b["points"] for b in result["branches"]] == [3, 3]


# ---------------------------------------------- declared provenance (5)
def test_provenance_fields_are_declared():
    names = {f.name for f in dataclasses.fields(Solution)}
    assert {"problem", "constants", "max_label"} <= names
    assert {"stats", "status", "message", "constants"} <= {f.name for f in dataclasses.fields(Branch)}
    d = BifurcationDiagram()
    assert (d.status, d.message, d.start_solution) == (0, "", None)
    s = _nonuniform_solution()
    assert (s.problem, s.constants, s.max_label) == (None, None, None)


def test_a_run_fills_the_provenance_fields():
    r1 = ch.run("exp", c=C_EXP, NMX=12)
    b = r1[0]
    assert b.stats.steps >= len(b) - 1 and b.status == 0 and r1.status == 0
    assert r1.start_solution is None
    sol = r1.solutions[-1]
    assert sol.problem.name == "exp" and sol.constants["NMX"] == 12
    assert sol.max_label == max(b.labels())
    r2 = ch.run(sol, NMX=5)
    assert r2.start_solution is sol
    assert min(r2[0].labels()) == sol.max_label + 1


def test_no_late_attributes_or_getattr_defaults_on_results():
    """The runner and the rod driver read provenance as declared fields."""
    import re
    for rel in ("python/coathanger/runner.py", "python/coathanger/rod/driver.py"):
        text = (ROOT / rel).read_text()
        assert not re.search(r"getattr\([^)]*,\s*\"(problem|constants|max_label|stats|status|message|"
                             r"start_solution)\"", text), rel


# ------------------------------------------------- files read strictly
def _cut_last_number(text, keep):
    """The file cut inside its last number, keeping ``keep`` of its characters."""
    body = text.rstrip("\n")
    last = body.split()[-1]
    return body[:len(body) - len(last) + keep]


@pytest.mark.parametrize("keep, newline", [(9, True), (16, True), (11, False)],
                         ids=["exponent-lost", "exponent-digit-lost", "no-final-newline"])
def test_a_truncated_s_file_is_refused_naming_file_and_line(capsys, tmp_path, exp_s_file, keep, newline):
    """'8.7720476996E-001' (the last PAR) cut to '8.7720476', to '...E-00' (read
    as ten times the value) or mid-number at the end of the file."""
    text = (exp_s_file / "s.exp").read_text()
    last_line = len(text.splitlines())
    bad = tmp_path / "s.cut"
    bad.write_text(_cut_last_number(text, keep) + ("\n" if newline else ""))
    with pytest.raises(AutoFileError, match=rf"s\.cut, line {last_line}: .*truncated or damaged"):
        read_s(bad)
    code, _, err = run_cli(capsys, "run", "exp", "-c", C_EXP, "-s", bad, "IRS=3", "--out", tmp_path / "o")
    assert code == 2 and f"{bad}, line {last_line}" in error_of(err)


def test_an_s_file_without_its_final_newline_still_reads(tmp_path, exp_s_file):
    whole = read_s(exp_s_file / "s.exp")
    p = tmp_path / "s.nonl"
    p.write_text((exp_s_file / "s.exp").read_text().rstrip("\n"))
    assert [s.par[0] for s in read_s(p)] == [s.par[0] for s in whole]


def _damage_b(text, how):
    lines = text.splitlines()
    rows = [i for i, ln in enumerate(lines) if not ln.split()[0] == "0"]
    r = rows[-3]          # an unlabelled row (labels are checked against the s-file)
    if how == "nan":
        lines[r] = lines[r][:-19] + "NaN".rjust(19)
    elif how == "cut-field":
        lines[r] = lines[r][:-10]
    elif how == "short-row":
        lines[r] = lines[r][:19 + 19]
    elif how == "three-fields":
        lines = lines[:rows[0]] + [lines[rows[0]][:14]]
    elif how == "empty":
        lines = []
    elif how == "header-only":
        lines = lines[:rows[0]]
    elif how == "bad-ndim":
        lines = [ln.replace("NDIM=   2", "NDIM=  2x") for ln in lines]
    elif how == "no-icp-line":
        lines = [ln for ln in lines if "User-specified" not in ln]
    elif how == "bad-icp":
        lines = [ln.replace("parameter:          1", "parameter:   +      1") for ln in lines]
    elif how == "no-column-line":
        lines = [ln for ln in lines if "PT  TY  LAB" not in ln]
    elif how == "damaged-column-line":
        lines = [ln.replace("L2-NORM", "92-NORM") for ln in lines]
    else:
        raise AssertionError(how)
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("how, message", [
    ("nan", r"b\.x, line \d+: branch row: value nan is not a finite number"),
    ("cut-field", r"b\.x, line \d+: branch row: '[\d.]+' is not a whole number"),
    ("short-row", r"b\.x, line \d+: 5 fields, the row at line \d+ 8"),
    ("three-fields", r"b\.x, line \d+: a b-file row needs BR, PT, TY, LAB and at least one number"),
    ("empty", r"not from the same run: the b-file has no points, the s-file 3 solutions"),
    ("header-only", r"not from the same run: the b-file has no points, the s-file 3 solutions"),
    ("bad-ndim", r"b\.x, line 4: bad value for NDIM"),
    ("no-icp-line", r"b\.x, lines 1-\d+: the header has no 'User-specified parameter' line"),
    ("bad-icp", r"b\.x, line \d+: ICP entry '\+'"),
    ("no-column-line", r"b\.x, lines 1-\d+: the header has no column line"),
    ("damaged-column-line", r"b\.x, line 16: the column line does not name"),
], ids=lambda x: x if "\\" not in x and " " not in x else "")
def test_a_damaged_b_file_beside_a_good_s_file_is_refused(tmp_path, exp_s_file, how, message):
    """Each was an IndexError or ValueError from numpy, or loaded with NaN or empty."""
    (tmp_path / "b.x").write_text(_damage_b((exp_s_file / "b.exp").read_text(), how))
    (tmp_path / "s.x").write_text((exp_s_file / "s.exp").read_text())
    with pytest.raises((AutoFileError, ConstantsError), match=message):
        load("x", directory=tmp_path)


def test_label_counts_start_at_1_as_in_auto(exp_s_file):
    r = load("exp", directory=exp_s_file)
    assert r("UZ1").label == 2 and r("EP2").label == 3
    for spec in ("UZ0", "EP0"):
        with pytest.raises(ValueError, match=rf"'{spec}': counts start at 1 as in AUTO \({spec[:2]}1 is the first\)"):
            r(spec)
        with pytest.raises(ValueError, match="counts start at 1"):
            r[0].solution(spec)


@pytest.mark.parametrize("label", [2.5, 2.0, None, b"UZ1"], ids=repr)
def test_a_label_that_is_neither_a_number_nor_a_string_is_a_type_error(exp_s_file, label):
    r = load("exp", directory=exp_s_file)
    with pytest.raises(TypeError, match="a label is a number such as 3 or a string such as 'BP1'"):
        r.solution(label)
    if label is not None:      # r() is every solution
        with pytest.raises(TypeError, match="a label is a number"):
            r(label)


# --------------------------------------------- errors that name the user's thing
def test_a_restart_from_another_problems_s_file_names_the_file_and_ndim(capsys, tmp_path, exp_s_file):
    """rod (NDIM = 18) from exp's s-file: was exit 1, 'starting solution has shape (41, 2)'."""
    s = exp_s_file / "s.exp"
    code, _, err = run_cli(capsys, "run", "rod", "-s", s, "IRS=1", "--out", tmp_path / "o")
    line = error_of(err)
    assert code == 2
    assert f"{s}: solution 1 has NDIM = 2, problem 'rod' has NDIM = 18" in line, line


@pytest.mark.parametrize("name", ["", " ", "../x", "a/b", "/abs/x", "sub/../../x"])
def test_save_refuses_names_that_are_empty_or_leave_the_directory(tmp_path, exp_s_file, name):
    r = load("exp", directory=exp_s_file)
    inside = tmp_path / "d"
    inside.mkdir()
    (inside / "b.sub").mkdir()      # so that 'sub/../../x' would resolve
    before = sorted(p.name for p in tmp_path.rglob("*"))
    with pytest.raises(ValueError, match="run name .*: give a non-empty name without '/'"):
        save(r, name, directory=inside)
    assert sorted(p.name for p in tmp_path.rglob("*")) == before, "no file made anywhere"
    with pytest.raises(ValueError, match="run name"):
        load(name, directory=inside)


def test_save_errors_name_the_users_path_not_a_temporary_file(capsys, tmp_path, exp_s_file):
    r = load("exp", directory=exp_s_file)
    missing = tmp_path / "no" / "such"
    with pytest.raises(FileNotFoundError, match=f"no directory '{missing}'") as info:
        save(r, "exp", directory=missing)
    assert info.value.filename == str(missing / "b.exp")
    out = tmp_path / "out"
    (out / "b.exp").mkdir(parents=True)
    with pytest.raises(IsADirectoryError) as info:
        save(r, "exp", directory=out)
    assert info.value.filename == str(out / "b.exp") and ".tmp" not in str(info.value)
    code, _, err = run_cli(capsys, "run", "exp", "-c", C_EXP, "NMX=5", "--out", out)
    line = error_of(err)
    assert code == 2 and f"'{out / 'b.exp'}'" in line and ".tmp" not in line, line
    assert sorted(p.name for p in out.iterdir()) == ["b.exp"], "no temporary file left"


def test_a_read_only_home_falls_back_to_a_private_temporary_cache(tmp_path, monkeypatch):
    import tempfile
    from coathanger.compile import CacheWarning, cache_dir
    monkeypatch.delenv("COATHANGER_CACHE", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(unwritable(tmp_path)))     # mkdir fails, even as root
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    with pytest.warns(CacheWarning, match="cannot be written .*set COATHANGER_CACHE"):
        d = cache_dir()
    assert d == tmp_path / "tmp" / f"coathanger-{os.getuid()}" / "problems" and d.is_dir()
    # a temporary directory another user could write is never used (shared objects load from it)
    os.chmod(d.parent, 0o777)
    with pytest.raises(OSError, match="set COATHANGER_CACHE to a writable directory"):
        cache_dir()


def test_an_unwritable_coathanger_cache_is_named(tmp_path, monkeypatch):
    from coathanger.compile import cache_dir
    bad = unwritable(tmp_path)
    monkeypatch.setenv("COATHANGER_CACHE", str(bad))
    with pytest.raises(OSError, match="COATHANGER_CACHE: cannot keep compiled problems there") as info:
        cache_dir()
    assert info.value.filename == str(bad)


def test_the_longest_model_name_validation_accepts_compiles_and_runs():
    """A 55-character name was accepted and failed in gfortran (a line past 132 columns)."""
    from coathanger.symbolic.fortran_linear import info_routine_names, routine_names
    from coathanger.symbolic.model import MAX_MODEL_NAME
    name = "m" * MAX_MODEL_NAME
    assert max(len(n) for n in (*routine_names(name), *info_routine_names(name), f"linear_{name}")) <= 63
    m = Model(name, unames=["u", "v"], parnames=["lam"], f=["v", "-lam*exp(u)"],
              bc=lambda u0, u1, p: [u0.u, u1.u], start=[0, 0])
    r = ch.run(m, ICP=["lam"], NMX=3, NTST=5, NCOL=3)
    assert len(r[0]) == 3
    with pytest.raises(ValueError, match=f"is too long: {MAX_MODEL_NAME + 1} characters, at most {MAX_MODEL_NAME}"):
        Model(name + "m", unames=["u", "v"], parnames=["lam"], f=["v", "-lam"], bc=lambda u0, u1, p: [u0.u, u1.u])


@pytest.mark.parametrize("kind", ["c", "s", "b"])
def test_a_byte_order_mark_is_named(capsys, tmp_path, exp_s_file, kind):
    src = {"c": Path(C_EXP), "s": exp_s_file / "s.exp", "b": exp_s_file / "b.exp"}[kind]
    bad = tmp_path / f"{kind}.bom"
    bad.write_bytes(b"\xef\xbb\xbf" + src.read_bytes())
    if kind == "b":
        (tmp_path / "s.bom").write_bytes((exp_s_file / "s.exp").read_bytes())
        with pytest.raises(AutoFileError, match=r"b\.bom, line 1: the file starts with a UTF-8 byte-order mark \(BOM\)"):
            load("bom", directory=tmp_path)
        return
    args = ["-c", bad] if kind == "c" else ["-c", C_EXP, "-s", bad, "IRS=1"]
    code, _, err = run_cli(capsys, "run", "exp", *args, "--out", tmp_path / "o")
    line = error_of(err)
    assert code == 2 and f"{bad}, line 1: the file starts with a UTF-8 byte-order mark (BOM)" in line, line


def test_a_problem_file_with_a_syntax_error_is_bad_input(capsys, tmp_path):
    bad = tmp_path / "prob.py"
    bad.write_text("def model(:\n")
    code, _, err = run_cli(capsys, "run", bad, "--out", tmp_path / "o")
    assert code == 2 and f"{bad}, line 1: " in error_of(err)


@pytest.mark.parametrize("setting, text", [
    ("gamma=1e400", "--set gamma=1e400: not a finite number"),
    ("B=1e400", "--set B=1e400: not a finite number"),
    ("LINBC=12", "--set LINBC=12: LINBC must be one of -1 (as ENDBC), 0 (pinned), 1 (centred), 2 (sliding)"),
    ("LINBC=2.5", "--set LINBC=2.5: LINBC must be one of"),
    ("LINBC=1", "--set LINBC=1: the centring condition vanishes identically on the straight rod"),
    ("LINBC=3", "--set LINBC=3: the centring condition vanishes identically on the straight rod"),
])
def test_spectrum_settings_are_refused_naming_the_key_as_typed(capsys, tmp_path, monkeypatch, setting, text):
    """gamma=1e400 was reported as 'damping'; LINBC=12 as 'boundary row 12 ... identically zero', exit 1."""
    from coathanger.rod import stability
    monkeypatch.setattr(stability, "spectrum_on_branch", _raise(AssertionError("computed")))
    code, _, err = run_cli(capsys, "spectrum", "--branch", "straight", "--out", tmp_path, "--set", setting)
    line = error_of(err)
    assert code == 2 and text in line, line


def test_a_spectrum_count_too_large_is_reported_as_given(capsys, tmp_path):
    """Was 'count = 200004 exceeds the order of the problem', exit 1 (the engine's 2K+4)."""
    code, _, err = run_cli(capsys, "spectrum", "--branch", "straight", "--out", tmp_path, "--count", 100000)
    line = error_of(err)
    assert code == 2 and "--count 100000 is too large for this mesh: the problem has 2328 eigenvalues" in line, line


# ------------------------------------------------------------ conventions
def test_dir_lists_the_public_api():
    names = dir(ch)
    for name in ch.__all__ + ["NoConvergence", "RunError", "SpectrumError", "__version__"]:
        assert name in names, name
        assert getattr(ch, name) is not None


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"coathanger {ch.__version__}"


@pytest.mark.parametrize("command", [[], ["run"], ["scene"], ["spectrum"], ["problems"]], ids=str)
def test_help_is_plain_text(capsys, command):
    with pytest.raises(SystemExit):
        cli.main(command + ["--help"])
    out = capsys.readouterr().out
    assert out.startswith("usage: coathanger") and "`" not in out
