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
    from auto07p import d_file_multipliers
    return d_file_multipliers(d_file, branch, pt)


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


def _pd_test(mu):
    """mu + 1 for the real negative multiplier nearest -1."""
    neg = [m.real for m in mu[1:] if abs(m.imag) < 1e-9 and m.real < 0]
    return min(neg, key=lambda m: abs(m + 1)) + 1


def _tr_test(mu):
    """|mu| - 1 for the complex multiplier nearest the unit circle."""
    pair = [m for m in mu[1:] if m.imag > 1e-9]
    return abs(min(pair, key=lambda m: abs(abs(m) - 1))) - 1


def _reference_zero(sol, segments, f, jac, npar, test, rel=1e-4, tol=1e-12):
    """The special point near ``sol`` by the independent shooting reference
    (orbits at fixed PAR(1) by multiple shooting from sol's orbit,
    multipliers by its periodic QR, at rtol = atol = tol): the zero of
    test(multipliers) by Brent's method within ``rel`` of sol's PAR(1).
    Returns (PAR(1), period, multipliers)."""
    from scipy.optimize import brentq
    from reference import periodic_shooting as ps
    x0, period = _segment_starts(sol, segments), float(sol.par[10])

    def orbit(p1):
        p = np.array(sol.par[:npar], float)
        p[0] = p1
        return ps.find_orbit(f, jac, x0, period, p, segments=segments, rtol=tol, atol=tol)

    def g(p1):
        return test(ps.floquet(f, jac, orbit(p1), rtol=tol, atol=tol))

    p1 = float(sol.par[0])
    root = brentq(g, p1 - rel * abs(p1), p1 + rel * abs(p1), xtol=1e-13, rtol=1e-15)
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
        p1, period, mu = _reference_zero(pd, segments, pm.lor_f, pm.lor_jac, 3, _pd_test)
        np.testing.assert_allclose(pd.par[0], p1, rtol=1e-8)
        np.testing.assert_allclose(pd.par[10], period, rtol=1e-8)
        b, k = _row(r, pd)
        np.testing.assert_allclose(b.multipliers[k], mu, rtol=1e-6)
        assert abs(b.multipliers[k][0] - 1) < 1e-8


def tor_runs(demos=DEMOS):
    """AUTO's tor.auto with its constants files: the equilibria in PAR(1)
    (c.tor.1), then AUTO's automatic switch at their BP (MXBF > 0 makes
    AUTO-07p follow both new branches of equilibria in IPS=1; coathanger
    does not, so the two runs are written out: ISW = -1 with DS and -DS,
    labels after the largest so far), the cycles from HB1 (c.tor.2) and the
    family switched at their first BP (c.tor.3)."""
    import warnings
    r1 = ch.run("tor", c=demos / "c.tor.1")
    bp = r1("BP")[0]
    up = ch.run(bp, ISW=-1)
    down = ch.run(r1 + up, c=demos / "c.tor.1", IRS=bp.label, ISW=-1, DS=-r1[0].constants["DS"])
    with warnings.catch_warnings():
        # the cycles of long period toward the homoclinic end (beyond what the
        # comparison below uses): events not located, MX at their end
        warnings.simplefilter("ignore")
        r2 = ch.run(r1 + up + down, c=demos / "c.tor.2", IRS=2)
    r3 = ch.run(r2("BP")[0], c=demos / "c.tor.3")
    return r1, up, down, r2, r3


@pytest.fixture(scope="module")
def tor():
    return tor_runs()


@pytest.fixture(scope="module")
def auto_tor(auto07p, tmp_path_factory):
    root = tmp_path_factory.mktemp("auto_tor")
    _auto_demo(auto07p, root, "tor", ["c.tor.1", "c.tor.2", "c.tor.3"],
               "r1 = run(e='tor', c='tor.1')\n"
               "r2 = run(r1('HB1'), c='tor.2')\n"
               "r3 = run(r2('BP1'), c='tor.3')\n"
               "save(r1 + r2 + r3, 'tor')\n")
    from coathanger.autofiles import read_diagram
    return read_diagram(root / "b.tor", root / "s.tor"), root / "d.tor"


def _labelled(branch):
    """(label, type) of a branch's labelled rows, in order."""
    from coathanger.results import ty_name
    return [(int(lab), ty_name(ty)) for lab, ty in zip(branch.lab, branch.ty) if lab]


def _branch_point(branch, label):
    return int(np.flatnonzero(branch.lab == label)[0])


def _matched(got, want):
    """``got`` reordered to ``want`` (each the nearest not yet taken: a
    conjugate pair may come in either order)."""
    got, out = list(got), []
    for w in want:
        i = int(np.argmin([abs(g - w) for g in got]))
        out.append(got.pop(i))
    return np.array(out)


def _compare_rows(bo, ko, ba, ka, d_file, par_rtol, mult_tol, period_rtol=None):
    """PAR(1), the period, the multipliers and PT's sign of row ko of our
    branch against row ka of AUTO's (its d-file's printed multipliers)."""
    np.testing.assert_allclose(bo.par[ko, 0], ba.par[ka, 0], rtol=par_rtol)
    np.testing.assert_allclose(bo.par[ko, 10], ba.par[ka, 10], rtol=period_rtol or par_rtol)
    if mult_tol is not None:
        want = _auto_multipliers(d_file, ba.number, abs(int(ba.pt[ka])))
        got = _matched(bo.multipliers[ko], want)
        err = np.abs(got - want) / np.maximum(1.0, np.abs(want))
        assert np.all(err <= mult_tol), (bo.lab[ko], got, want, err)


def test_tor_side_by_side_with_auto(tor, auto_tor):
    """tor.auto with c.tor.1-3. Equilibria: EP 1, HB 2, BP 3, UZ 4, and the
    two branches of the BP to UZ 5 (u1 > 0) and UZ 6 (u1 < 0), as AUTO's.
    Cycles from HB2 (branch 2): LP 7, BP 8, LP 9, BP 10, as AUTO's, PAR(1)
    to AUTO's six printed digits, the period likewise at TR and PD and to
    1e-4 at LP and BP (8e-6 apart at LP 9 when written: at a fold PAR(1) is
    stationary but the period is not, and both programs locate the fold's
    test to EPSS = 1e-5 of a step, where the period changes by 0.2 between
    LP 9 and BP 10), and the multipliers at LP 7 and BP 8 to 2e-5 of
    max(1, |mu|) (AUTO's printed digits and its location of the LPs and BPs
    to EPSS = 1e-5). (PT's sign at a special point is not compared: AUTO
    prints the previous point's stability there, and at LP 9 the
    multipliers are 1 + 4e-6 in modulus.) At LP 9 (period 19.4) AUTO
    prints the small multiplier 3.3e-6; the shooting reference
    (tests/reference, 32 segments at 1e-12, on the orbit at our PAR(1)) has
    8.46e-11, ours 8.42e-11: AUTO's multipliers are not compared there.
    The family switched at BP 8 (branch 3): TR, PD, LP, LP, as AUTO's, the
    same comparisons, the multipliers at TR and PD only: at its folds
    (periods 14 and 19) the two multipliers at 1 form a Jordan block,
    computed to the square root of the fold's location error (ours 1 +-
    1.3e-3 at the first, AUTO's 1.029). AUTO's labels there are 15-18; ours
    start one higher, after branch 2's one label more (below).

    Beyond period ~29 toward the homoclinic end (multipliers past 1e3 and
    below 1e-15; AUTO's there break Liouville's det M > 0, e.g. -1.1e-6 and
    81 at its point 80 of branch 2) the two lists part: ours has a BP beside
    AUTO's LP 11 and ends in MX at period 49 (AUTO: LP 12, LP 13, EP 14 at
    period 43); on branch 3 ours has a PD beside AUTO's LP 18 (the test
    below shows it is there) and one label more from there on."""
    diagram, d_file = auto_tor
    r1, up, down, r2, r3 = tor
    ours = [r.branches[0] for r in (r1, up, down, r2, r3)]
    theirs = diagram.branches
    assert [b.number for b in ours] == [b.number for b in theirs] == [1, 2, 2, 2, 3]
    for bo, ba in zip(ours[:3], theirs[:3]):
        assert _labelled(bo) == _labelled(ba)
    assert np.sign(up("UZ")[0].u[0, 0]) == np.sign(theirs[1].u0[-1, 0]) == 1
    assert np.sign(down("UZ")[0].u[0, 0]) == np.sign(theirs[2].u0[-1, 0]) == -1
    hb_o, hb_a = r1("HB")[0], theirs[0]
    np.testing.assert_allclose(hb_o.par[0], hb_a.par[_branch_point(hb_a, 2), 0], rtol=5e-6)
    cyc_o, cyc_a = ours[3], theirs[3]
    assert _labelled(cyc_o)[:4] == _labelled(cyc_a)[:4] == [(7, "LP"), (8, "BP"), (9, "LP"), (10, "BP")]
    for lab, _ in _labelled(cyc_a)[:4]:
        ka = _branch_point(cyc_a, lab)
        # AUTO's multipliers at LP 9 and BP 10 (period 19) are off: see the docstring
        _compare_rows(cyc_o, _branch_point(cyc_o, lab), cyc_a, ka, d_file, par_rtol=5e-6,
                      mult_tol=2e-5 if cyc_a.par[ka, 10] < 10 else None, period_rtol=1e-4)
    sw_o, sw_a = ours[4], theirs[4]
    first_o, first_a = _labelled(sw_o)[0][0], _labelled(sw_a)[0][0]
    assert first_a == 15 and first_o == max(cyc_o.lab) + 1
    types = [t for _, t in _labelled(sw_o)[:4]]
    assert types == [t for _, t in _labelled(sw_a)[:4]] == ["TR", "PD", "LP", "LP"]
    for (lo, ty), (la, _) in zip(_labelled(sw_o)[:4], _labelled(sw_a)[:4]):
        fold = ty == "LP"
        _compare_rows(sw_o, _branch_point(sw_o, lo), sw_a, _branch_point(sw_a, la), d_file,
                      par_rtol=5e-6, mult_tol=None if fold else 2e-5, period_rtol=1e-4 if fold else None)


def test_tor_pd_beside_a_fold_that_auto_does_not_report(tor, auto_tor):
    """On branch 3, between two consecutive points of AUTO's own run, both
    nontrivial multipliers change sign (AUTO: 0.94 and 7.2e-6, then -4.4e-8
    and -97, across its LP 18). Their product det M = exp(T int div f) stays
    positive and neither can pass 0 or infinity, so the pair must have met,
    turned complex and split on the negative axis, where one of them leaves
    through -1: a PD lies between the two points. AUTO's test (|mu_2| - 1
    for the multiplier nearest the circle, 0 when it is real positive) is 0
    at the first point and reports none; ours finds it, its period between
    AUTO's two points' and a multiplier -1 to EPSS."""
    diagram, d_file = auto_tor
    ba = diagram.branches[4]
    flips = []
    for k in range(1, len(ba)):
        a = _auto_multipliers(d_file, ba.number, abs(int(ba.pt[k - 1])))[1:]
        b = _auto_multipliers(d_file, ba.number, abs(int(ba.pt[k])))[1:]
        if np.all(a.imag == 0) and np.all(b.imag == 0) and np.all(a.real > 0) and np.all(b.real < 0):
            flips.append((ba.par[k - 1, 10], ba.par[k, 10]))
    assert flips, "no sign flip of both multipliers in AUTO's run"
    t_lo, t_hi = sorted(flips[0])
    r3 = tor[4]
    pds = [s for s in r3("PD") if t_lo < s.par[10] < t_hi]
    assert len(pds) == 1
    b, k = _row(r3, pds[0])
    assert np.min(np.abs(b.multipliers[k] + 1)) < 1e-4
    assert not any(t_lo < s.par[10] < t_hi for s in diagram.solutions if s.branch == 3 and s.ty_name == "PD")


@pytest.mark.slow
def test_tor_torus_and_period_doubling_against_the_shooting_reference():
    """tor's TR and PD on the switched family (c.tor.2, c.tor.3 at NTST 100,
    EPSS = 1e-9): PAR(1) and the period agree with the shooting reference
    (8 segments at 1e-12) to 1e-8 relative (1e-13 when written), the
    multipliers to 1e-6 of max(1, |mu|) (2e-12; the pair on the circle at
    the TR, -1 at the PD)."""
    from reference import periodic_models as pm
    tight = dict(EPSS=1e-9, EPSL=1e-10, EPSU=1e-10, NTST=100)
    r1 = ch.run("tor", c=DEMOS / "c.tor.1")
    r2 = ch.run(r1("HB")[0], c=DEMOS / "c.tor.2", NMX=85, **tight)
    r3 = ch.run(r2("BP")[0], c=DEMOS / "c.tor.3", NMX=80, **tight)
    for kind, test in (("TR", _tr_test), ("PD", _pd_test)):
        sol = r3(kind)[0]
        p1, period, mu = _reference_zero(sol, 8, pm.tor_f, pm.tor_jac, 6, test)
        np.testing.assert_allclose(sol.par[0], p1, rtol=1e-8)
        np.testing.assert_allclose(sol.par[10], period, rtol=1e-8)
        b, k = _row(r3, sol)
        got = _matched(b.multipliers[k], mu)
        assert np.all(np.abs(got - mu) <= 1e-6 * np.maximum(1.0, np.abs(mu))), (kind, got, mu)


def test_dat_starts_a_bvp_at_its_solution(tmp_path):
    """IPS = 4 from a data file (AUTO's dat= for a BVP): the Bratu problem's
    solution at a UZ point written as t, u1, u2 (its node values; t already
    on [0, 1], no periodicity asked) and restarted at the same PAR(1) with
    PAR(1) fixed: the first point is that solution (Newton from the data
    interpolated onto the run's own mesh gives the collocation solution on
    that mesh): u2 = u1' at both ends, mesh points of either mesh, to the
    collocation's error at NTST 10, NCOL 4 on this smooth solution (bounded
    by 1e-9 here; 4e-14 when written)."""
    r = ch.run("exp", c=DEMOS / "c.exp", UZR={1: [2.0]}, NMX=40, STOP=["UZ1"])
    uz = r("UZ")[0]
    path = _write(tmp_path / "bratu.dat", [[t, *u] for t, u in zip(uz.t, uz.u)])
    s = ch.run("exp", c=DEMOS / "c.exp", dat=path, PAR={1: uz.par[0]}, NMX=1, EPSU=1e-10,
               EPSL=1e-10).solutions[0]
    assert s.par[0] == uz.par[0]
    np.testing.assert_allclose(s.u[[0, -1], 1], uz.u[[0, -1], 1], rtol=0, atol=1e-9)
    assert s.u[0, 1] > 1.0              # not the problem's own start u = 0
