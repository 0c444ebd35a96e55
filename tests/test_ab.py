"""Equilibria (IPS=1) on AUTO-07p's demo ``ab`` (reaction A -> B in a CSTR).

AUTO's ab.auto: ``c.ab.1`` continues the trivial state u = 0 in PAR(2) with
UZ points at PAR(2) = 14..17 (and stops at 18); each labelled solution is then
continued in PAR(1) with ``c.ab.2``, finding folds (LP) and Hopf points (HB).

Checks, each independent of the engine:
* closed forms: on the branch u2 = PAR(2) u1 / (1 + PAR(3)) and
  PAR(1) = u1 exp(-u2) / (1 - u1); a fold is d PAR(1)/du1 = 0, a Hopf point
  trace F_u = 0 with det F_u > 0 (two dimensions);
* AUTO-07p's own run of the same demo (equations emitted from the same model);
* the PT sign against the eigenvalues of F_u computed here with numpy.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import coathanger as ch
from coathanger.autofiles import read_diagram, read_s
from coathanger.constants import ConstantsError
from coathanger.problems import get_model
from coathanger.results import ty_name
from coathanger.symbolic.auto07p import generate_auto07p

from auto07p import run_script as run_auto

DEMOS = Path(__file__).resolve().parents[1] / "demos"
C1, C2 = DEMOS / "c.ab.1", DEMOS / "c.ab.2"
#: AUTO-07p 0.9.x demos/ab/c.ab.1 and c.ab.2, verbatim (the files must stay AUTO's)
AUTO_C1 = """\
NDIM=   2, IPS =   1, IRS =   0, ILP =   1
ICP =  [2]
NTST=  50, NCOL=   4, IAD =   3, ISP =   1, ISW = 1, IPLT= 0, NBC= 0, NINT= 0
NMX=  200, NPR=  200, MXBF=  10, IID =   2, ITMX= 8, ITNW= 5, NWTN= 3, JAC= 0
EPSL= 1e-07, EPSU = 1e-07, EPSS = 1e-05
DS  =   0.1, DSMIN= 0.001, DSMAX=   0.2, IADS=   1
NPAR=   3, THL =  {11: 0.0}, THU =  {}
UZR =  {2: [14.0, 15.0, 16.0, 17.0]}
UZSTOP={2: 18.0}
"""
AUTO_C2 = """\
NDIM=   2, IPS =   1, IRS =   0, ILP =   1
ICP =  [1]
NTST=  50, NCOL=   4, IAD =   3, ISP =   1, ISW = 1, IPLT= 0, NBC= 0, NINT= 0
NMX=  400, NPR=  400, MXBF=  10, IID =   2, ITMX= 8, ITNW= 5, NWTN= 3, JAC= 0
EPSL= 1e-07, EPSU = 1e-07, EPSS = 1e-05
DS  =   0.1, DSMIN= 0.001, DSMAX=  0.05, IADS=   1
NPAR=   3, THL =  {11: 0.0}, THU =  {}
UZSTOP = {1: 0.25}
"""


def test_constants_files_are_autos():
    assert C1.read_text() == AUTO_C1
    assert C2.read_text() == AUTO_C2


# ------------------------------------------------------------------ runs
@pytest.fixture(scope="module")
def start():
    return ch.run("ab", c=str(C1))


@pytest.fixture(scope="module")
def families(start):
    """ab.auto: every labelled solution of the first run continued with c.ab.2."""
    return [ch.run(sol, c=str(C2)) for sol in start.solutions]


def test_first_run_is_autos(start):
    b = start[0]
    assert [ty_name(int(t)) for t in b.ty[b.lab > 0]] == ["EP", "UZ", "UZ", "UZ", "UZ", "UZ"]
    np.testing.assert_allclose([s["B"] for s in start.solutions], [8, 14, 15, 16, 17, 18], atol=1e-12)
    assert np.all(b.pt < 0)               # u = 0 is stable: F_u = diag(-1, -1 - PAR(3))


# ------------------------------------------------------------------ closed forms
def _branch(p2, p3):
    """(u1 -> PAR(1), u1 -> trace F_u, u1 -> det F_u) on the equilibrium branch."""
    def u2(u1):
        return p2 * u1 / (1 + p3)

    def p1(u1):
        return u1 * np.exp(-u2(u1)) / (1 - u1)

    def jac(u1):
        e = np.exp(u2(u1))
        a = p1(u1)
        return np.array([[-1 - a * e, a * (1 - u1) * e],
                         [-a * p2 * e, -1 + a * p2 * (1 - u1) * e - p3]])
    return u2, p1, jac


def _exact_points(p2, p3):
    """The folds (roots of d log PAR(1)/du1) and Hopf points (trace 0, det > 0) in u1."""
    u2, p1, jac = _branch(p2, p3)
    grid = np.linspace(1e-6, 1 - 1e-6, 20001)
    dlog = lambda u: 1 / u + 1 / (1 - u) - p2 / (1 + p3)        # noqa: E731
    trace = lambda u: np.trace(jac(u))                            # noqa: E731

    def roots(g):
        vals = np.array([g(u) for u in grid])
        k = np.flatnonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)
        return [brentq(g, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15) for i in k]
    folds = roots(dlog)
    hopfs = [u for u in roots(trace) if np.linalg.det(jac(u)) > 0]
    return ([(p1(u), u, u2(u)) for u in folds], [(p1(u), u, u2(u)) for u in hopfs])


def _found(diagram, name):
    return [(s["Da"], s.u[0, 0], s.u[0, 1]) for s in diagram(name)]


def _check_closed_form(start, families, atol):
    checked = 0
    for sol, fam in zip(start.solutions, families):
        p2, p3 = sol["B"], sol["beta"]
        folds, hopfs = _exact_points(p2, p3)
        # the families end at PAR(1) = 0.25 (UZSTOP): only the points before it
        reach = fam[0].umax[:, 0].max()
        folds = [x for x in folds if x[1] < reach]
        hopfs = [x for x in hopfs if x[1] < reach]
        lp, hb = _found(fam, "LP"), _found(fam, "HB")
        assert len(lp) == len(folds), (p2, lp, folds)
        assert len(hb) == len(hopfs), (p2, hb, hopfs)
        for got, want in zip(lp + hb, folds + hopfs):
            np.testing.assert_allclose(got, want, rtol=0, atol=atol)
            checked += 1
    assert checked >= 10


def test_special_points_are_located_to_epss(start, families):
    """At AUTO's EPSS = 1e-5 the location brackets the point in arclength to
    EPSS |ds| <= EPSS DSMAX = 5e-7; no component moves faster than s."""
    _check_closed_form(start, families, atol=1e-5 * 0.05)


def test_special_points_agree_with_the_closed_form(start):
    """With a tight EPSS the located LP and HB are the exact ones to 1e-9."""
    tight = [ch.run(sol, c=str(C2), EPSS=1e-10) for sol in start.solutions]
    _check_closed_form(start, tight, atol=1e-9)


def test_pt_sign_is_stability(families):
    """PT < 0 exactly where every eigenvalue of F_u (numpy, here) has Re < 0."""
    model = get_model("ab")
    n = 0
    for fam in families:
        b = fam[0]
        for i in range(len(b)):
            if b.ty[i] in (2, 3):          # at an LP/HB an eigenvalue is on the axis
                continue
            u, par = b.u0[i], b.par[i]
            e = np.exp(u[1])
            J = np.array([[-1 - par[0] * e, par[0] * (1 - u[0]) * e],
                          [-par[0] * par[1] * e, -1 + par[0] * par[1] * (1 - u[0]) * e - par[2]]])
            lam = np.linalg.eigvals(J)
            if np.min(np.abs(lam.real)) < 1e-6:
                continue
            assert (b.pt[i] < 0) == bool(np.all(lam.real < 0)), (i, b.pt[i], lam)
            n += 1
    assert n > 100 and model.ndim == 2


def test_eigenvalues_are_those_of_f_u(families):
    """The engine's spectrum of an equilibrium (the one its HB and PT read) is
    F_u's, here from numpy; a stored solution's PT stays positive (AUTO's s-file)."""
    n = 0
    for fam in families:
        b = fam[0]
        assert b.eigenvalues.shape == (len(b), 2) and np.all(b.nunstable >= 0)
        for i in range(len(b)):
            u, par = b.u0[i], b.par[i]
            e = np.exp(u[1])
            J = np.array([[-1 - par[0] * e, par[0] * (1 - u[0]) * e],
                          [-par[0] * par[1] * e, -1 + par[0] * par[1] * (1 - u[0]) * e - par[2]]])
            want = np.sort_complex(np.linalg.eigvals(J).astype(complex))
            got = np.sort_complex(b.eigenvalues[i])
            np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
            n += 1
        assert all(s.pt > 0 for s in b.solutions)
    assert n > 100


def test_neig_is_refused_for_equilibria():
    from coathanger.constants import ConstantsError
    with pytest.raises(ConstantsError, match="NEIG = 2 .*IPS=1"):
        ch.run("ab", c=str(C1), NEIG=2)


def test_hopf_is_located_to_epss(families):
    """At a located HB the complex pair is on the imaginary axis (to EPSS)."""
    for fam in families:
        for s in fam("HB"):
            u, par = s.u[0], s.par
            e = np.exp(u[1])
            J = np.array([[-1 - par[0] * e, par[0] * (1 - u[0]) * e],
                          [-par[0] * par[1] * e, -1 + par[0] * par[1] * (1 - u[0]) * e - par[2]]])
            lam = np.linalg.eigvals(J)
            assert abs(lam.real).max() < 1e-5 and abs(lam.imag).min() > 0.1   # EPSS = 1e-5


# ------------------------------------------------------------------ files, command line
def test_command_line_runs_the_demo_with_restarts(tmp_path, start):
    out = tmp_path
    def cli(*args):
        res = subprocess.run([sys.executable, "-m", "coathanger.cli", "run", "ab", *map(str, args)],
                             capture_output=True, text=True, cwd=out, timeout=300)
        assert res.returncode == 0, res.stderr
    shutil.copy(C1, out / "c.ab.1")
    shutil.copy(C2, out / "c.ab.2")
    cli("-c", "c.ab.1", "--out", out)
    (b,) = read_diagram(out / "b.ab", out / "s.ab")
    sols = read_s(out / "s.ab")
    assert [s.label for s in sols] == [1, 2, 3, 4, 5, 6]
    assert all(s.ips == 1 and s.ncol == 0 and s.nnodes == 1 for s in sols)
    shutil.copy(out / "s.ab", out / "s.start")
    cli("-c", "c.ab.2", "-s", "s.start", "IRS=3", "--out", out)
    (fam,) = read_diagram(out / "b.ab", out / "s.ab")
    ref = ch.run(start(3), c=str(C2))
    np.testing.assert_allclose([s["PAR(1)"] for s in read_diagram(out / "b.ab", out / "s.ab")("HB")],
                               [s["Da"] for s in ref("HB")], rtol=0, atol=1e-10)
    head = (out / "b.ab").read_text().splitlines()
    cols = next(ln for ln in head if "PT  TY  LAB" in ln)
    assert "L2-NORM" in cols and "MAX" not in cols


# ------------------------------------------------------------------ AUTO-07p side by side
@pytest.fixture(scope="module")
def auto_ab(auto07p, tmp_path_factory):
    """AUTO-07p runs ab.auto's first two steps on the equations emitted from our model."""
    root = tmp_path_factory.mktemp("auto_ab")
    (root / "ab.f90").write_text(generate_auto07p(get_model("ab")))
    shutil.copy(C1, root / "c.ab.1")
    shutil.copy(C2, root / "c.ab.2")
    run_auto(root, "start = run(e='ab', c='ab.1')\nsave(start, 'start')\n"
                   "for k, s in enumerate(start()):\n"
                   "    save(run(s, c='ab.2'), 'fam%d' % (k + 1))\n")
    return root


def test_special_points_agree_with_auto(auto_ab, start, families):
    """Same LP and HB points, in the same order, as AUTO-07p's run.

    Not to 1e-8: AUTO's own points are off the closed form (at its PAR(2),
    which its UZ location leaves 6e-7 above 14, ..., 18) by up to 4.4e-6 in
    u2 with EPSS = 1e-5 (its secant stops on a correction below EPSS); so the
    agreement asserted is 1e-5, and AUTO's own error is asserted below it."""
    n = 0
    for k, fam in enumerate(families, 1):
        a = read_diagram(auto_ab / f"b.fam{k}", auto_ab / f"s.fam{k}")
        assert [ty_name(int(t)) for t in a[0].ty if t in (2, 3)] == \
               [ty_name(int(t)) for t in fam[0].ty if t in (2, 3)]
        for name in ("LP", "HB"):
            want = [(s["PAR(1)"], *s.u[0]) for s in a(name)]
            got = _found(fam, name)
            assert len(got) == len(want), (k, name, got, want)
            if want:
                np.testing.assert_allclose(got, want, rtol=0, atol=1e-5)
                n += len(want)
            for s in a(name):
                folds, hopfs = _exact_points(s["PAR(2)"], s["PAR(3)"])
                exact = min(folds if name == "LP" else hopfs, key=lambda x: abs(x[1] - s.u[0, 0]))
                np.testing.assert_allclose((s["PAR(1)"], *s.u[0]), exact, rtol=0, atol=1e-5)
        # stability as AUTO reports it: the sign of PT of the first point
        assert np.sign(a[0].pt[0]) == np.sign(fam[0].pt[0])
    assert n >= 10


# ------------------------------------------------------------------ two parameters
def test_fold_continued_in_two_parameters(start):
    """ISW=2 at an LP with ICP = [1, 2]: every point of the locus is a fold
    (closed form: 1/u1 + 1/(1 - u1) = PAR(2)/(1 + PAR(3)) with u on the
    branch), and the locus turns at the cusp PAR(2) = 4 (1 + PAR(3)) = 16,
    u1 = 1/2, where the two folds meet."""
    fam = ch.run(start.solutions[5], c=str(C2))           # PAR(2) = 18: two folds
    lp = fam("LP")[0]
    locus = ch.run(lp, c=str(C2), ISW=2, ICP=[1, 2], NMX=200, UZSTOP={2: [20.0]}, STOP=[])
    b = locus[0]
    u1, u2, p1, p2, p3 = b.u0[:, 0], b.u0[:, 1], b.par[:, 0], b.par[:, 1], b.par[:, 2]
    np.testing.assert_allclose(1 / u1 + 1 / (1 - u1), p2 / (1 + p3), rtol=1e-12)
    np.testing.assert_allclose(u2, p2 * u1 / (1 + p3), rtol=0, atol=1e-12)
    np.testing.assert_allclose(p1, u1 * np.exp(-u2) / (1 - u1), rtol=1e-12)
    k = int(np.argmin(p2))
    assert 0 < k < len(b) - 1                        # it turned
    assert p2[k] == pytest.approx(16.0, abs=1e-3) and u1[k] == pytest.approx(0.5, abs=2e-2)
    # and it reaches the other fold of PAR(2) = 18
    assert np.any(np.abs(u1 - 2 / 3) < 0.05)


def _hopf_exact(p2, p3, u1_near):
    """The Hopf point of the closed-form branch at (PAR(2), PAR(3)) nearest u1_near:
    (PAR(1), u1, u2, frequency sqrt(det F_u)); trace F_u = 0 solved by brentq."""
    u2, p1, jac = _branch(p2, p3)
    u1 = brentq(lambda u: np.trace(jac(u)), u1_near - 0.05, u1_near + 0.05, xtol=1e-15, rtol=1e-15)
    return p1(u1), u1, u2(u1), float(np.sqrt(np.linalg.det(jac(u1))))


@pytest.fixture(scope="module")
def hopf_locus(start):
    """ISW=2 at the first HB of PAR(2) = 18, continued in PAR(1), PAR(3)."""
    fam = ch.run(start.solutions[5], c=str(C2))
    return ch.run(fam("HB")[0], c=str(C2), ISW=2, ICP=[1, 3], NMX=80, UZR={3: [4.0, 5.0]},
                  UZSTOP={}, STOP=[])


def test_hopf_continued_in_two_parameters(hopf_locus):
    """Every point of the locus is a Hopf point of the closed-form branch: trace F_u = 0,
    the state on the branch, the last state the frequency sqrt(det F_u)."""
    b = hopf_locus[0]
    assert len(b) == 80
    for u, par in zip(b.u0, b.par):
        u2, p1, jac = _branch(par[1], par[2])
        J = jac(u[0])
        assert abs(np.trace(J)) < 1e-10 * np.abs(J).max()
        assert u[1] == pytest.approx(u2(u[0]), abs=1e-12)
        assert par[0] == pytest.approx(p1(u[0]), rel=1e-12)
        assert u[-1] == pytest.approx(np.sqrt(np.linalg.det(J)), rel=1e-10)
    # it moves in both parameters, from PAR(3) = 3 past 5
    assert b.par[0, 2] == pytest.approx(3.0, abs=1e-8) and b.par[:, 2].max() > 5.0
    uz = hopf_locus("UZ")
    np.testing.assert_allclose([s["beta"] for s in uz], [4.0, 5.0], rtol=0, atol=1e-12)
    for s in uz:
        want = _hopf_exact(s["B"], s["beta"], s.u[0, 0])
        np.testing.assert_allclose((s["Da"], s.u[0, 0], s.u[0, 1], s.u[0, -1]), want, rtol=0, atol=1e-10)


def test_hopf_locus_agrees_with_auto(auto07p, tmp_path, hopf_locus):
    """AUTO-07p's own ISW=2 at the same HB (ICP = [1, 3]): the same UZ points. AUTO's
    start is its PAR(2) = 18.000001 (its UZ location in c.ab.1, see above) and its UZ
    at PAR(3) = 3.9999999981: each code is compared with the closed form at its own
    parameters (AUTO's period PAR(11) = 2 pi / frequency), to 1e-8 for AUTO and
    1e-10 for coathanger, and the two with each other to the parameters' offset."""
    (tmp_path / "ab.f90").write_text(generate_auto07p(get_model("ab")))
    shutil.copy(C1, tmp_path / "c.ab.1")
    shutil.copy(C2, tmp_path / "c.ab.2")
    run_auto(tmp_path, "start = run(e='ab', c='ab.1')\nfam = run(start(6), c='ab.2')\n"
                       "loc = run(fam('HB')[0], ISW=2, ICP=[1, 3], NMX=80, UZR={3: [4.0, 5.0]}, UZSTOP={})\n"
                       "save(loc, 'loc')\n")
    auto = read_diagram(tmp_path / "b.loc", tmp_path / "s.loc")
    mine = hopf_locus("UZ")
    theirs = auto("UZ")
    assert len(theirs) == len(mine) == 2
    for a, m in zip(theirs, mine):
        want = _hopf_exact(a["PAR(2)"], a["PAR(3)"], a.u[0, 0])
        got = (a["PAR(1)"], a.u[0, 0], a.u[0, 1], 2 * np.pi / a["PAR(11)"])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-8)
        np.testing.assert_allclose((m["Da"], *m.u[0, :2]), got[:3], rtol=0, atol=1e-5)


def test_isw2_needs_an_lp_or_hb(start):
    with pytest.raises(ch.RunError, match="LP or an HB"):
        ch.run(start.solutions[1], c=str(C2), ISW=2, ICP=[1, 2])


def test_isw2_at_a_hopf_point_needs_two_parameters(start):
    fam = ch.run(start.solutions[5], c=str(C2))
    with pytest.raises(ConstantsError, match="need 2 with ISW = 2"):
        ch.run(fam("HB")[0], c=str(C2), ISW=2, ICP=[1])
