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


# ------------------------------------------------------- switching (ISW = -1)

NU, OMEGA = 0.5, 2.0


def pitchfork_of_cycles():
    """The Hopf normal form (orbits r = sqrt(mu), period 2 pi / w) with a
    third direction z' = (nu - r^2) z - z^3: on the orbit z = 0 its
    multiplier exp((nu - mu) T) passes through 1 at mu = nu, a pitchfork of
    cycles (z -> -z), and the orbits z = +-sqrt(nu - mu) (constant along the
    circle) branch off there, exactly."""
    from coathanger.symbolic import Model
    return Model("pitchfork_cycles", unames=["x", "y", "z"], parnames=["mu", "nu", "omega"],
                 f=lambda u, p: [p.mu * u.x - p.omega * u.y - u.x * (u.x ** 2 + u.y ** 2),
                                 p.omega * u.x + p.mu * u.y - u.y * (u.x ** 2 + u.y ** 2),
                                 (p.nu - u.x ** 2 - u.y ** 2) * u.z - u.z ** 3],
                 start=[0, 0, 0], defaults={"mu": -0.5, "nu": NU, "omega": OMEGA},
                 doc="a pitchfork of cycles at mu = nu")


@pytest.fixture(scope="module")
def pitchfork_cycles():
    eq = ch.run(pitchfork_of_cycles(), IPS=1, ICP=["mu"], DS=0.05, DSMAX=0.1, NMX=40,
                UZSTOP={"mu": 0.2}, ISP=1, EPSS=1e-8)
    return ch.run(eq("HB")[0], IPS=2, ICP=["mu", 11], NTST=10, NCOL=4, DS=0.05, DSMAX=0.1, NMX=60,
                  ISP=2, ILP=1, THL={11: 0.0}, UZSTOP={"mu": 0.8}, EPSS=1e-7)


def test_bp_of_cycles_where_the_pitchfork_is(pitchfork_cycles):
    """The determinant's BP test finds the one BP of the family at mu = nu
    (the located sign change of the determinant; EPSS = 1e-7 bounds the
    step, the secant lands at 5e-13 when written), no LP."""
    types = [s.ty_name for s in pitchfork_cycles.solutions]
    assert types.count("BP") == 1 and "LP" not in types
    bp = pitchfork_cycles("BP")[0]
    assert abs(bp.par[0] - NU) < 1e-8
    b = pitchfork_cycles.branches[0]
    k = int(np.flatnonzero(b.lab == bp.label)[0])
    # the multiplier of z: exp((nu - mu) T) = 1 there, a second multiplier 1
    assert np.sort(np.abs(b.multipliers[k] - 1))[1] < 1e-6


@pytest.mark.parametrize("side", [1, -1])
def test_switch_at_the_bp_of_cycles_onto_the_exact_family(pitchfork_cycles, side):
    """ISW = -1 at the BP: DS's sign picks the side; every orbit of the new
    family has z = +-sqrt(nu - mu) (the mean over the nodes; z varies by the
    collocation error of the circle, 1e-7 at NTST = 10), the period 2 pi / w
    to that error, and z != 0 from the first step on."""
    bp = pitchfork_cycles("BP")[0]
    sw = ch.run(bp, ISW=-1, DS=side * 0.05, NMX=10)
    b = sw.branches[0]
    assert b.number == bp.branch + 1
    assert np.all(side * b.u0[1:, 2] > 0.04)
    assert np.all(b.par[1:, 0] < NU)
    for s in sw.solutions:
        z = s.u[:, 2]
        np.testing.assert_allclose(z, side * np.sqrt(NU - s.par[0]), rtol=0, atol=1e-6)
        assert abs(z.mean() ** 2 + s.par[0] - NU) < 1e-9
        assert abs(s.par[10] - np.pi) < 1e-7


def test_isw_minus_one_at_a_regular_orbit_is_refused(pitchfork_cycles):
    uz = pitchfork_cycles("UZ")[0]
    with pytest.raises(ch.RunError, match=r"ISW = -1 switches branches at a BP or, of periodic orbits, "
                                          r"a PD, but label \d+ is UZ"):
        ch.run(uz, ISW=-1)


@pytest.fixture(scope="module")
def lor_runs(lor_dir):
    """AUTO's lor.auto: c.lor.1 from the data file, c.lor.2 at PD1, c.lor.3 at PD2."""
    r1 = ch.run("lor", c=lor_dir / "c.lor.1")
    r2 = ch.run(r1("PD")[0], c=lor_dir / "c.lor.2")
    r3 = ch.run(r2("PD")[0], c=lor_dir / "c.lor.3")
    return r1, r2, r3


def _row(diagram, sol):
    b = diagram.branches[0]
    return b, int(np.flatnonzero(b.lab == sol.label)[0])


def test_pd_switch_doubles_the_orbit(lor_runs):
    """ISW = -1 at a PD: the new family starts at the orbit run twice (period
    2 T_PD, the same parameters) and leaves it along the -1 eigenfunction,
    antiperiodic over T_PD: its orbits are not T-periodic (u(t + 1/2) !=
    u(t) in the rescaled time) and each new family has a PD of its own with
    a multiplier -1 (to EPSS = 1e-4 on the test |mu| - 1)."""
    r1, r2, r3 = lor_runs
    for old, new in ((r1, r2), (r2, r3)):
        pd = old("PD")[0]
        b = new.branches[0]
        assert b.number == pd.branch + 1
        np.testing.assert_allclose(b.par[0, 10], 2 * pd.par[10], rtol=1e-12)
        np.testing.assert_allclose(b.par[0, 0], pd.par[0], rtol=1e-12)
        uz = new("UZ")[0]
        half = uz.ntst * uz.ncol // 2
        # the mesh is adapted: compare the orbit with itself half a period on
        from coathanger.engine import node_coordinates
        s = node_coordinates(np.asarray(uz.mesh), uz.ncol)
        shifted = np.array([np.interp((s + 0.5) % 1.0, s, uz.u[:, i]) for i in range(3)]).T
        assert np.max(np.abs(shifted - uz.u)) > 1.0
        npd = new("PD")[0]
        bn, k = _row(new, npd)
        assert np.min(np.abs(bn.multipliers[k] + 1)) < 1e-4
    assert [s.label for s in r2.solutions] == [4, 5] and [s.label for s in r3.solutions] == [6, 7]


# ------------------------------------------------------- AUTO-07p side by side

def _auto_demo(auto07p, root, name, cfiles, script):
    """AUTO-07p's run of a demo on the equations emitted from our model, with
    the same constants files (and data file) as ours."""
    from coathanger.problems import get_model
    from coathanger.symbolic.auto07p import generate_auto07p
    (root / f"{name}.f90").write_text(generate_auto07p(get_model(name)))
    for c in cfiles:
        (root / c).write_text((DEMOS / c).read_text())
    auto07p.run_script(root, script)
    return root


def _auto_multipliers(d_file, branch, pt):
    """AUTO's printed multipliers of point pt of a branch (the d-file's last block for it)."""
    import re
    found = []
    for ln in Path(d_file).read_text().splitlines():
        m = re.match(r"\s*(-?\d+)\s+(\d+)\s+Multiplier\s+(\d+)\s+(\S+)\s+(\S+)", ln)
        if m and abs(int(m.group(1))) == branch and int(m.group(2)) == pt:
            if int(m.group(3)) == 1:
                found = []
            found.append(complex(float(m.group(4)), float(m.group(5))))
    return np.array(found)


def _special(diagram):
    """(label, type) of the labelled points of a diagram's branches, in order."""
    return [(int(s.label), s.ty_name) for s in diagram.solutions]


@pytest.fixture(scope="module")
def auto_lor(auto07p, lor_dir):
    root = lor_dir / "auto"
    root.mkdir(exist_ok=True)
    (root / "lor.dat").write_text((lor_dir / "lor.dat").read_text())
    _auto_demo(auto07p, root, "lor", ["c.lor.1", "c.lor.2", "c.lor.3"],
               "lor = run('lor', c='lor.1')\n"
               "lor = lor + run(lor('PD1'), c='lor.2')\n"
               "lor = lor + run(lor('PD2'), c='lor.3')\n"
               "save(lor, 'lor')\n")
    from coathanger.autofiles import read_diagram
    return read_diagram(root / "b.lor", root / "s.lor"), root / "d.lor"


def _compare_point(ours, sa, ba, d_file, par_rtol, mult_tol):
    """PAR(1), the period and the multipliers of one special point, ours
    against AUTO's (its b-file row and its d-file's printed multipliers)."""
    bo, ko = _row(ours, ours(sa.label))
    ka = int(np.flatnonzero(ba.lab == sa.label)[0])
    np.testing.assert_allclose(bo.par[ko, 0], ba.par[ka, 0], rtol=par_rtol)
    np.testing.assert_allclose(bo.par[ko, 10], ba.par[ka, 10], rtol=par_rtol)
    want = _auto_multipliers(d_file, ba.number, abs(int(ba.pt[ka])))
    got = bo.multipliers[ko]
    assert len(want) == len(got)
    # AUTO's order (trivial first, then by ||mu| - 1|) is ours: compare in it
    err = np.abs(got - want) / np.maximum(1.0, np.abs(want))
    assert np.all(err <= mult_tol), (sa.label, got, want, err)
    assert (bo.pt[ko] < 0) == (ba.pt[ka] < 0)            # stability in PT's sign


def test_lor_side_by_side_with_auto(lor_runs, auto_lor):
    """lor.auto: c.lor.1 from the data file, c.lor.2 at PD1, c.lor.3 at PD2.
    The same labels and types (EP 1, PD 2, UZ 3; PD 4, UZ 5; PD 6, UZ 7) and
    branch numbers (1, 2, 3, negative in the b-files) as AUTO-07p; at each PD
    PAR(1) and the period to AUTO's six printed digits (its PD located to
    EPSS = 1e-4 of |mu| - 1: 1.9e-7, 2.6e-8, 1.9e-6 relative apart at PD1,
    PD2, PD3 when written), the multipliers to 2e-5 of max(1, |mu|): AUTO's
    multiplier at its PD3 is -0.999984 (its location), ours -1 to 1e-9, and
    AUTO's small multipliers (9e-7 and 1e-5 where the reference has 1.37e-6
    and 1.6e-12) are its own error: ours agree with the reference (below)."""
    diagram, d_file = auto_lor
    ours = list(lor_runs)
    assert _special(diagram) == sum((_special(r) for r in ours), [])
    for r, ba in zip(ours, diagram.branches):
        assert r.branches[0].number == ba.number
        for sa in [s for s in diagram.solutions if s.branch == ba.number and s.ty_name == "PD"]:
            _compare_point(r, sa, ba, d_file, par_rtol=5e-6, mult_tol=2e-5)


def _segment_starts(sol, segments):
    """The orbit of a solution at t = k / segments (its node values interpolated)."""
    from coathanger.engine import node_coordinates
    s = node_coordinates(np.asarray(sol.mesh), sol.ncol)
    return np.array([[np.interp(k / segments, s, sol.u[:, i]) for i in range(sol.ndim)]
                     for k in range(segments)])


def _reference_pd(sol, segments, f, jac, npar, rel=1e-4, tol=1e-12):
    """The PD near ``sol`` by the independent shooting reference (orbits at
    fixed PAR(1) by multiple shooting, multipliers by its periodic QR, at
    rtol = atol = tol): the zero of mu + 1 for the real negative multiplier
    nearest -1, by Brent's method within ``rel`` of sol's PAR(1).
    Returns (PAR(1), period, multipliers)."""
    from scipy.optimize import brentq
    from reference import periodic_shooting as ps
    x0, period = _segment_starts(sol, segments), float(sol.par[10])

    def orbit(p1):
        p = np.array(sol.par[:npar], float)
        p[0] = p1
        return ps.find_orbit(f, jac, x0, period, p, segments=segments, rtol=tol, atol=tol)

    def g(p1):
        mu = ps.floquet(f, jac, orbit(p1), rtol=tol, atol=tol)
        neg = [m.real for m in mu[1:] if abs(m.imag) < 1e-9 and m.real < 0]
        return min(neg, key=lambda m: abs(m + 1)) + 1

    p1 = float(sol.par[0])
    root = brentq(g, p1 * (1 - rel), p1 * (1 + rel), xtol=1e-13, rtol=1e-15)
    o = orbit(root)
    return root, o.T, ps.floquet(f, jac, o, rtol=tol, atol=tol)


@pytest.mark.slow
def test_lor_period_doublings_against_the_shooting_reference(lor_dir):
    """lor.auto with 4 times AUTO's NTST (80, 160, 240) and EPSS = 1e-9: the
    three PDs' PAR(1) and period agree with the independent shooting
    reference (tests/reference/periodic_shooting.py, 4 / 8 / 16 segments,
    1e-12) to 1e-8 relative (5e-13, 1e-13, 1e-12 when written), the
    multipliers to 1e-6 relative each, the smallest 1.6e-12 among them
    (AUTO-07p prints 1e-5 for it), the trivial one to 1e-8."""
    from reference import periodic_models as pm
    tight = dict(EPSS=1e-9, EPSL=1e-11, EPSU=1e-11)
    r1 = ch.run("lor", c=lor_dir / "c.lor.1", NTST=80, **tight)
    r2 = ch.run(r1("PD")[0], c=lor_dir / "c.lor.2", NTST=160, **tight)
    r3 = ch.run(r2("PD")[0], c=lor_dir / "c.lor.3", NTST=240, **tight)
    for r, segments in ((r1, 4), (r2, 8), (r3, 16)):
        pd = r("PD")[0]
        p1, period, mu = _reference_pd(pd, segments, pm.lor_f, pm.lor_jac, 3)
        np.testing.assert_allclose(pd.par[0], p1, rtol=1e-8)
        np.testing.assert_allclose(pd.par[10], period, rtol=1e-8)
        b, k = _row(r, pd)
        np.testing.assert_allclose(b.multipliers[k], mu, rtol=1e-6)
        assert abs(b.multipliers[k][0] - 1) < 1e-8
