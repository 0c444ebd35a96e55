"""The command line: ``coathanger run PROBLEM -c CONSTANTS [-s SFILE] [--out DIR] [KEY=VALUE ...]``.

Invoked as ``python -m coathanger.cli`` (and as the ``coathanger`` console
script when it is on PATH): b./s./d. files written, AUTO-syntax overrides,
errors naming the key, restart and branch switching from an s-file.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import coathanger as ch
from coathanger.autofiles import read_diagram, read_s
from coathanger.results import ty_name

ROOT = Path(__file__).resolve().parents[1]
C_EXP, C_BVP = str(ROOT / "demos" / "c.exp"), str(ROOT / "demos" / "c.bvp")
MODULE = [sys.executable, "-m", "coathanger.cli"]


def cli(*args, cmd=None, cwd=None):
    res = subprocess.run((cmd or MODULE) + [str(a) for a in args], capture_output=True, text=True,
                         timeout=300, cwd=cwd)
    return res


def invocations():
    out = [pytest.param(MODULE, id="python-m")]
    # the console script installed beside this interpreter (a venv's bin/, used
    # without activating it), else the one on PATH
    beside = Path(sys.executable).parent / "coathanger"
    script = str(beside) if beside.exists() else shutil.which("coathanger")
    out.append(pytest.param([script] if script else None, id="console-script",
                            marks=pytest.mark.skipif(script is None, reason="no coathanger console script beside python or on PATH")))
    return out


@pytest.mark.parametrize("cmd", invocations())
def test_run_writes_b_s_d_files(cmd, tmp_path):
    out = tmp_path / "out"
    res = cli("run", "exp", "-c", C_EXP, "--out", out, cmd=cmd)
    assert res.returncode == 0, res.stderr
    assert sorted(p.name for p in out.iterdir()) == ["b.exp", "d.exp", "s.exp"]
    assert "exp: 100 points" in res.stdout
    d = read_diagram(out / "b.exp", out / "s.exp")
    ref = ch.run("exp", c=C_EXP)
    (b,), (rb,) = d, ref
    assert b.labels() == rb.labels() == list(range(1, 16))
    assert [ty_name(int(t)) for t in b.ty] == [ty_name(int(t)) for t in rb.ty]
    np.testing.assert_allclose(b.par[:, 0], rb.par[:, 0], rtol=1e-10, atol=1e-300)
    assert d("LP1")["lambda"] == pytest.approx(ref("LP1")["lambda"], rel=1e-10)
    assert b.constants["NTST"] == 10 and b.constants["UZR"] == {1: [0.5, 1, 1.5, 2, 2.5, 3]}
    assert (out / "d.exp").read_text().count("Point type") == 15


def test_overrides_in_auto_syntax(tmp_path):
    res = cli("run", "exp", "NMX=30", "UZR={1: [3.0]}", "-c", C_EXP, "--out", tmp_path)
    assert res.returncode == 0, res.stderr
    (b,) = read_diagram(tmp_path / "b.exp", tmp_path / "s.exp")
    assert len(b) == 30
    assert [ty_name(int(b.ty[i])) for i in np.flatnonzero(b.lab)] == ["EP", "UZ", "EP"]
    uz = b.par[b.ty == -4, 0]
    assert len(uz) == 1 and abs(uz[0] - 3.0) < 1e-10
    assert b.constants["NMX"] == 30 and b.constants["UZR"] == {1: [3]}


def test_bad_key_on_the_command_line_exits_nonzero_naming_it(tmp_path):
    res = cli("run", "exp", "NTSx=3", "-c", C_EXP, "--out", tmp_path)
    assert res.returncode != 0
    assert "NTSx" in res.stderr and "NTST" in res.stderr
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "b.exp").exists()
    res = cli("run", "exp", "NTST=", "-c", C_EXP, "--out", tmp_path)
    assert res.returncode != 0 and "NTST" in res.stderr and "Traceback" not in res.stderr


def test_bad_key_in_the_constants_file_names_key_and_file(tmp_path):
    bad = tmp_path / "c.bad"
    bad.write_text(Path(C_EXP).read_text().replace("NTST=", "NTSt="))
    res = cli("run", "exp", "-c", bad, "--out", tmp_path)
    assert res.returncode != 0
    assert "NTSt" in res.stderr and str(bad) in res.stderr and "Traceback" not in res.stderr


@pytest.fixture(scope="module")
def bvp_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("bvp")
    res = cli("run", "bvp", "-c", C_BVP, "--out", out)
    assert res.returncode == 0, res.stderr
    return out


@pytest.mark.parametrize("sign", ["+", "-"])
def test_restart_switches_at_a_bp_from_the_s_file(bvp_dir, tmp_path, sign):
    """IRS=2 (the BP at PAR(1) = 1) with ISW=-1, DS as in c.bvp or reversed."""
    extra = ["DS=-"] if sign == "-" else []
    res = cli("run", "bvp", "IRS=2", "ISW=-1", "NMX=20", *extra, "-c", C_BVP, "-s",
              bvp_dir / "s.bvp", "--out", tmp_path)
    assert res.returncode == 0, res.stderr
    (b,) = read_diagram(tmp_path / "b.bvp", tmp_path / "s.bvp")
    assert b.number == 2 and len(b) == 20
    assert b.par[0, 0] == pytest.approx(1.0, abs=1e-6) and b.l2norm[0] < 1e-10
    assert np.all(np.diff(b.l2norm) > 0) and b.l2norm[-1] > 1.0
    assert b.constants["IRS"] == 2 and b.constants["ISW"] == -1
    p2 = b.par[1:, 1]
    assert np.all(np.sign(p2) == (1 if sign == "+" else -1) * np.sign(_plus_par2(bvp_dir)))
    last = read_s(tmp_path / "s.bvp")[-1]
    assert np.abs(last.u[:, 0]).max() > 0.1


_PLUS = {}


def _plus_par2(bvp_dir):
    """PAR(2) sign of the DS>0 switch at BP1, from the library directly."""
    if "p2" not in _PLUS:
        s = [x for x in read_s(bvp_dir / "s.bvp") if x.label == 2][0]
        r = ch.run("bvp", c=C_BVP, s=[s], IRS=2, ISW=-1, NMX=3)
        _PLUS["p2"] = float(r[0].par[1, 1])
    return _PLUS["p2"]


def test_overrides_after_the_options(bvp_dir, tmp_path):
    res = cli("run", "exp", "-c", C_EXP, "--out", tmp_path / "a", "NMX=20", "UZR={1: [3.0]}")
    assert res.returncode == 0, res.stderr
    res = cli("run", "bvp", "-c", C_BVP, "-s", bvp_dir / "s.bvp", "IRS=2", "ISW=-1",
              "--out", tmp_path / "b")
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "b" / "b.bvp").exists()


def test_restart_labels_go_on_after_the_s_files_largest(bvp_dir, tmp_path):
    res = cli("run", "bvp", "IRS=2", "ISW=-1", "NMX=5", "-c", C_BVP, "-s", bvp_dir / "s.bvp",
              "--out", tmp_path)
    assert res.returncode == 0, res.stderr
    largest = max(s.label for s in read_s(bvp_dir / "s.bvp"))
    (b,) = read_diagram(tmp_path / "b.bvp", tmp_path / "s.bvp")
    assert min(b.lab[b.lab > 0]) == largest + 1
