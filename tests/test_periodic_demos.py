"""Periodic orbits from a user's data file (AUTO's ``dat=``), branch switching
at a period doubling and at a branch point of cycles (ISW = -1), and AUTO-07p's
demos ``lor`` and ``tor`` with their constants files (demos/c.lor.*, c.tor.*).

The data file of ``lor`` is this project's own (``coathanger.problems.lor
.starting_orbit``: the stable orbit at r = 280 closed by shooting with
scipy), not AUTO's lor.dat; with COATHANGER_AUTO07P_SRC naming an AUTO-07p
source tree its demos/lor/lor.dat is read as well.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import coathanger as ch
from coathanger.constants import ConstantsError
from coathanger.periodic import PERIODIC_GAP, read_orbit_data

DEMOS = Path(__file__).resolve().parents[1] / "demos"


@pytest.fixture(scope="module")
def lor_orbit():
    from coathanger.problems.lor import starting_orbit
    return starting_orbit()


@pytest.fixture(scope="module")
def lor_dir(tmp_path_factory, lor_orbit):
    """A directory as AUTO's demo has it: lor.dat and the constants files."""
    from coathanger.problems.lor import write_starting_orbit
    d = tmp_path_factory.mktemp("lor")
    write_starting_orbit(d / "lor.dat")
    for k in (1, 2, 3):
        (d / f"c.lor.{k}").write_text((DEMOS / f"c.lor.{k}").read_text())
    return d


def _first_orbit(path, ntst):
    r = ch.run("lor", dat=path, IPS=2, ICP=[1, 11], NTST=ntst, NCOL=4, NMX=1, THL={11: 0.0},
               EPSL=1e-12, EPSU=1e-12)
    return r.branches[0], r.solutions[0]


# ------------------------------------------------------------------ dat=

def test_start_from_data_is_the_shooting_orbit(lor_dir, lor_orbit):
    """The first point (r fixed at 280) from the data file: the period of the
    orbit closed by shooting (the data's last time, scipy at 1e-12), with
    the collocation's error of order 2 NCOL = 8 in NTST (5e-8 at NTST = 20,
    4e-10 at 40, 1.5e-12 at 80 when written): below a 50th of the NTST = 20
    error at NTST = 40 (2^8 = 256 in the limit, 150 here)."""
    t, _ = lor_orbit
    period = t[-1]
    errs = []
    for ntst in (20, 40):
        b, s = _first_orbit(lor_dir / "lor.dat", ntst)
        assert s.label == 1 and s.ty_name == "EP" and s.par[0] == 280.0
        errs.append(abs(s.par[10] - period))
    assert errs[0] < 1e-6
    assert errs[1] < errs[0] / 50
    np.testing.assert_allclose(b.multipliers[0][0], 1.0, atol=1e-6)


def test_dat_from_the_constants_file_and_auto_suffix(lor_dir):
    """c.lor.1 says dat = 'lor': lor.dat beside the constants file (AUTO
    looks in the working directory: so does coathanger first)."""
    r = ch.run("lor", c=lor_dir / "c.lor.1", NMX=2)
    assert r.solutions[0].ty_name == "EP" and r.solutions[0].par[10] == pytest.approx(0.4345, abs=1e-3)


def test_dat_with_fortran_exponents(tmp_path, lor_orbit):
    """AUTO's own files write 0.1D+01: read as 1.0."""
    t, u = lor_orbit
    path = tmp_path / "d.dat"
    path.write_text("".join(" ".join(f"{v:.12E}".replace("E", "D") for v in (ti, *ui)) + "\n"
                            for ti, ui in zip(t, u)))
    tt, uu = read_orbit_data(path, 3)
    np.testing.assert_allclose(tt, t, rtol=1e-12)
    np.testing.assert_allclose(uu, u, rtol=1e-12)


def test_cli_run_with_dat(lor_dir, tmp_path):
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "-m", "coathanger.cli", "run", "lor", "-c", str(lor_dir / "c.lor.1"),
                          "--out", str(out), "NMX=3"], capture_output=True, text=True, cwd=tmp_path,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    assert (out / "b.lor").exists() and (out / "s.lor").exists()
    res = subprocess.run([sys.executable, "-m", "coathanger.cli", "run", "lor", "-c", str(lor_dir / "c.lor.1"),
                          "--out", str(out), "dat=nothing_here", "NMX=3"], capture_output=True, text=True,
                         cwd=tmp_path, timeout=300)
    assert res.returncode != 0 and "nothing_here" in res.stderr and "dat" in res.stderr


def _write(path, rows):
    path.write_text("".join(" ".join(str(v) for v in r) + "\n" for r in rows))
    return path


@pytest.fixture()
def good_rows(lor_orbit):
    t, u = lor_orbit
    return [[ti, *ui] for ti, ui in zip(t[:-1:4], u[:-1:4])] + [[t[-1], *u[-1]]]


def test_data_file_with_one_row(tmp_path, good_rows):
    path = _write(tmp_path / "one.dat", good_rows[:1])
    with pytest.raises(ConstantsError, match=r"one\.dat: 1 data row\(s\)") as exc:
        ch.run("lor", dat=path, IPS=2, ICP=[1, 11])
    assert exc.value.key == "dat"


def test_data_file_not_periodic(tmp_path, good_rows):
    """Half an orbit: u(t_end) far from u(t_0) for its size."""
    path = _write(tmp_path / "half.dat", good_rows[:len(good_rows) // 2])
    with pytest.raises(ConstantsError, match=r"half\.dat: not one period of an orbit"):
        ch.run("lor", dat=path, IPS=2, ICP=[1, 11])
    # a gap just below the bound is closed by the start's Newton: accepted by the reader
    rows = [list(r) for r in good_rows]
    size = max(np.ptp([r[k] for r in rows]) for k in (1, 2, 3))
    rows[-1][1] += 0.5 * PERIODIC_GAP * size
    read_orbit_data(_write(tmp_path / "gap.dat", rows), 3)


def test_data_file_t_not_increasing(tmp_path, good_rows):
    rows = [list(r) for r in good_rows]
    rows[5][0] = rows[4][0]
    path = _write(tmp_path / "t.dat", rows)
    with pytest.raises(ConstantsError, match=r"t\.dat, line 6: t = .* does not increase"):
        ch.run("lor", dat=path, IPS=2, ICP=[1, 11])


def test_data_file_wrong_columns(tmp_path, good_rows):
    rows = [list(r) for r in good_rows]
    rows[3] = rows[3][:3]
    path = _write(tmp_path / "cols.dat", rows)
    with pytest.raises(ConstantsError, match=r"cols\.dat, line 4: 3 columns, expected 4"):
        ch.run("lor", dat=path, IPS=2, ICP=[1, 11])


def test_data_file_bad_number_and_missing(tmp_path, good_rows):
    rows = [list(r) for r in good_rows]
    rows[2][1] = "x1.5"
    path = _write(tmp_path / "num.dat", rows)
    with pytest.raises(ConstantsError, match=r"num\.dat, line 3: 'x1\.5' is not a number"):
        ch.run("lor", dat=path, IPS=2, ICP=[1, 11])
    with pytest.raises(ConstantsError, match=r"dat = .*no such data file"):
        ch.run("lor", dat=tmp_path / "absent", IPS=2, ICP=[1, 11])


def test_dat_is_for_periodic_orbits_or_bvps(tmp_path, good_rows):
    path = _write(tmp_path / "ok.dat", good_rows)
    with pytest.raises(ConstantsError, match="dat = .*IPS = 1"):
        ch.run("lor", dat=path, IPS=1, ICP=[1])


@pytest.mark.skipif(not os.environ.get("COATHANGER_AUTO07P_SRC"),
                    reason="COATHANGER_AUTO07P_SRC (an AUTO-07p source tree) not set: AUTO's own lor.dat "
                           "is not shipped here")
def test_autos_own_lor_dat_gives_the_same_family(lor_dir):
    """AUTO's lor.dat (its Fortran D exponents, a coarser orbit): the same PD1."""
    src = Path(os.environ["COATHANGER_AUTO07P_SRC"]) / "demos" / "lor" / "lor.dat"
    ours = ch.run("lor", c=lor_dir / "c.lor.1")
    theirs = ch.run("lor", c=lor_dir / "c.lor.1", dat=src)
    np.testing.assert_allclose(theirs("PD1").par[0], ours("PD1").par[0], rtol=1e-6)
