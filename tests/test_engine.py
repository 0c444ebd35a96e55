"""The continuation engine through coathanger.run(), on AUTO-07p's demos.

- exp (Bratu) with AUTO's demo constants (demos/c.exp, unchanged): the fold
  at NTST=10, NCOL=4 to 1e-8 of lambda* = 3.513830719125161; labels and types
  numbered as AUTO numbers them; UZR values hit exactly; RL1, UZSTOP, STOP;
- bvp with AUTO's constants (demos/c.bvp): branch points at PAR(1) = 1..5,
  switching at each in both directions onto the non-trivial branches (close
  to multiples of sin(n pi s) near the BP), as AUTO's bvp.auto does;
- restarts from labelled regular points and with other NTST/NCOL;
- a user model compiled at run time (Bratu on [0, 2], parameter 'kappa');
- AUTO-07p's own parseB/parseS read the b./s. files coathanger writes, AUTO
  restarts from our s-file, and AUTO's first steps off the bvp branch points
  agree with ours (skipped when AUTO-07p or its venv is missing);
- AUTO-07p behaviours that coathanger once missed: rl() on run results,
  run(r1, ...) restarting from r1's last label, no BVP branch points with
  ISP=1.
"""

import math
import shutil
import textwrap
from pathlib import Path

import numpy as np
import pytest
import sympy

import coathanger as ch
from coathanger.autofiles import read_diagram, save
from coathanger.compile import compile_problem
from coathanger.constants import read_constants
from coathanger.results import ty_name
from coathanger.runner import RunError
from coathanger.symbolic import Model

DEMOS = Path(__file__).resolve().parents[1] / "demos"
C_EXP, C_BVP = DEMOS / "c.exp", DEMOS / "c.bvp"
FOLD = 3.513830719125161
#: AUTO's bvp.auto switch constants (its c.bvp.2)
SWITCH = dict(ISW=-1, DSMAX=10, UZR={2: [-6.0, -3.0, 3.0, 6.0]},
              UZSTOP={1: [0.0, 5.5], 2: [-9.0, 9.0]})

# AUTO-07p side by side: tests/auto07p.py, the fixtures of conftest.py (need_*
# skip without AUTO-07p) and the demo equations of tests/test_autofiles.py.
from auto07p import run_script as run_auto  # noqa: E402
from test_autofiles import BVP_F90, EXP_F90, auto_read, need_auto, need_parsers  # noqa: E402


def labelled(branch):
    """[(PT, TY name, LAB, PAR(ICP(1)))] of the labelled rows."""
    i1 = branch.icp[0] - 1
    return [(int(branch.pt[i]), ty_name(int(branch.ty[i])), int(branch.lab[i]), float(branch.par[i, i1]))
            for i in np.flatnonzero(branch.lab)]


# ------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def exp_run():
    return ch.run("exp", c=C_EXP)


@pytest.fixture(scope="module")
def bvp_run():
    return ch.run("bvp", c=C_BVP)


@pytest.fixture(scope="module")
def bvp_switched(bvp_run):
    """AUTO's bvp.auto: at every BP, ISW=-1 with DS and DS='-'."""
    out = {}
    for bp in bvp_run("BP"):
        n = round(bp["PAR(1)"])
        out[n, +1] = ch.run(bp, **SWITCH)
        out[n, -1] = ch.run(bp, DS="-", **SWITCH)
    return out


@pytest.fixture(scope="module")
def bvp_near(bvp_run):
    """One step off each BP in both directions (NMX=2: the EP is labelled)."""
    return {(round(bp["PAR(1)"]), sgn): ch.run(bp, ISW=-1, NMX=2, **({"DS": "-"} if sgn < 0 else {}))
            for bp in bvp_run("BP") for sgn in (+1, -1)}


# ------------------------------------------------------------------ constants files
def test_demo_constants_are_autos():
    """demos/c.exp and demos/c.bvp hold AUTO-07p 0.9's demo values."""
    c = read_constants(C_EXP)
    assert {k: c[k] for k in ("NDIM", "IPS", "IRS", "ILP", "NTST", "NCOL", "IAD", "ISP", "ISW",
                              "IPLT", "NBC", "NINT", "NMX", "NPR", "MXBF", "IID", "ITMX", "ITNW",
                              "NWTN", "JAC", "EPSL", "EPSU", "EPSS", "DS", "DSMIN", "DSMAX",
                              "IADS", "NPAR")} == dict(
        NDIM=2, IPS=4, IRS=0, ILP=1, NTST=10, NCOL=4, IAD=3, ISP=1, ISW=1, IPLT=3, NBC=2, NINT=0,
        NMX=100, NPR=100, MXBF=10, IID=2, ITMX=8, ITNW=5, NWTN=3, JAC=0, EPSL=1e-7, EPSU=1e-7,
        EPSS=1e-4, DS=0.01, DSMIN=0.001, DSMAX=0.2, IADS=1, NPAR=1)
    assert c["ICP"] == ["lambda"] and c["UZR"] == {"lambda": [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]}
    c = read_constants(C_BVP)
    assert {k: c[k] for k in ("NDIM", "IPS", "NTST", "NCOL", "IAD", "ISP", "IPLT", "NBC", "NINT",
                              "NMX", "NPR", "EPSL", "EPSU", "EPSS", "DS", "DSMIN", "DSMAX",
                              "NPAR")} == dict(
        NDIM=2, IPS=4, NTST=20, NCOL=4, IAD=3, ISP=2, IPLT=0, NBC=2, NINT=1, NMX=200, NPR=200,
        EPSL=1e-7, EPSU=1e-7, EPSS=1e-5, DS=0.2, DSMIN=0.001, DSMAX=0.2, NPAR=2)
    assert c["ICP"] == [1, 2] and c["UZSTOP"] == {1: [0.0, 5.5]}


# ------------------------------------------------------------------ exp
def test_bratu_fold_at_autos_default_discretisation(exp_run):
    """NTST=10, NCOL=4, AUTO's tolerances as they are (EPSS=1e-4): |error| < 1e-8."""
    lp = exp_run("LP1")
    assert (lp.ntst, lp.ncol) == (10, 4)
    assert abs(lp["lambda"] - FOLD) < 1e-8
    assert len(exp_run("LP")) == 1
    # a fold: lambda is largest there, the branch turns back
    lam = exp_run[0].column("lambda")
    assert lam.max() == pytest.approx(lp["lambda"], abs=1e-12)


def test_exp_labels_follow_autos_numbering(exp_run):
    """As AUTO-07p 0.9.2 on this demo: PT 1..NMX, first point EP label 1, UZ at
    each UZR value in order, the LP, the UZ values again, last point EP
    (label 15, PT 100); unlabelled rows TY 0."""
    b = exp_run[0]
    assert len(b) == 100 and list(b.pt) == list(range(1, 101))
    rows = labelled(b)
    assert [lab for _, _, lab, _ in rows] == list(range(1, 16))
    assert [ty for _, ty, _, _ in rows] == ["EP"] + ["UZ"] * 6 + ["LP"] + ["UZ"] * 6 + ["EP"]
    assert rows[0][0] == 1 and rows[-1][0] == 100
    assert rows[7][0] == 33                       # AUTO: LP at PT 33
    assert set(b.ty[b.lab == 0]) == {0}
    assert [s.label for s in exp_run.solutions] == list(range(1, 16))
    assert b.number == 1


def test_uzr_values_are_located_exactly(exp_run):
    uz = [p for _, ty, _, p in labelled(exp_run[0]) if ty == "UZ"]
    want = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
    assert np.max(np.abs(np.array(uz) - (want + want[::-1]))) < 1e-10
    for s in exp_run("UZ"):                       # the stored solutions too
        assert abs(s["lambda"] - round(2 * s["lambda"]) / 2) < 1e-10


def test_uzstop_stops_at_the_value():
    r = ch.run("exp", c=C_EXP, UZR={}, UZSTOP={"lambda": [2.7182818]})
    b = r[0]
    assert len(b) < 100
    assert ty_name(int(b.ty[-1])) == "UZ" and b.lab[-1] > 0
    assert abs(b.par[-1, 0] - 2.7182818) < 1e-10
    assert [ty for _, ty, _, _ in labelled(b)] == ["EP", "UZ"]
    # the same point when only located (UZR), not stopped
    r2 = ch.run("exp", c=C_EXP, UZR={"lambda": [2.7182818]}, NMX=40)
    assert r2("UZ1")["lambda"] == pytest.approx(2.7182818, abs=1e-10)
    assert ty_name(int(r2[0].ty[-1])) == "EP" and len(r2[0]) == 40


def test_rl1_bound_ends_with_ep_at_rl1():
    r = ch.run("exp", c=C_EXP, UZR={}, RL1=2.25)
    b = r[0]
    assert r.status == 0
    assert ty_name(int(b.ty[-1])) == "EP" and b.lab[-1] > 0
    assert abs(b.par[-1, 0] - 2.25) < 1e-10
    assert b.par[:, 0].max() <= 2.25 + 1e-10
    assert r.solutions[-1]["lambda"] == pytest.approx(2.25, abs=1e-10)


def test_nmx_ends_with_ep():
    r = ch.run("exp", c=C_EXP, NMX=7)
    b = r[0]
    assert len(b) == 7 and ty_name(int(b.ty[-1])) == "EP" and b.lab[-1] == 2


# ------------------------------------------------------------------ bvp
def test_bvp_branch_points(bvp_run):
    """AUTO's constants: five BPs at PAR(1) = 1..5 (to 1e-6; in fact the
    discretisation error, <= 1e-7), labels 2..6, then UZSTOP at 5.5."""
    b = bvp_run[0]
    rows = labelled(b)
    assert [ty for _, ty, _, _ in rows] == ["EP"] + ["BP"] * 5 + ["UZ"]
    assert [lab for _, _, lab, _ in rows] == list(range(1, 8))
    bps = np.array([p for _, ty, _, p in rows if ty == "BP"])
    assert np.max(np.abs(bps - np.arange(1, 6))) < 1e-6
    assert abs(b.par[-1, 0] - 5.5) < 1e-10
    # the trivial branch: u = 0 and PAR(2) = 0 throughout
    assert np.max(np.abs(b.l2norm)) < 1e-10 and np.max(np.abs(b.par[:, 1])) < 1e-10


def test_stop_at_third_bp():
    r = ch.run("bvp", c=C_BVP, STOP=["BP3"])
    b = r[0]
    rows = labelled(b)
    assert [ty for _, ty, _, _ in rows] == ["EP", "BP", "BP", "BP"]
    assert ty_name(int(b.ty[-1])) == "BP"
    assert abs(b.par[-1, 0] - 3.0) < 1e-6


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_switching_at_each_bp_reaches_nontrivial_branches(bvp_switched, bvp_run, n):
    plus, minus = bvp_switched[n, +1][0], bvp_switched[n, -1][0]
    bp = bvp_run("BP%d" % n)
    for b in (plus, minus):
        assert b.status == 0, b.message
        assert b.number == 2                        # a new branch, as AUTO
        assert b.par[0, 0] == pytest.approx(bp["PAR(1)"], abs=1e-12)
        # L2-norm grows off the BP and the branch is not the zero solution
        assert b.l2norm[0] < 1e-10
        assert np.all(np.diff(b.l2norm[:6]) > 0)
        assert b.l2norm.max() > 1.0
        sols = [s for s in b.solutions if s.label != b.lab[0]]
        assert sols and all(np.abs(s.u[:, 0]).max() > 0.1 for s in sols)
        # it ends where AUTO's bvp.auto stops it (UZSTOP on PAR(1) or PAR(2))
        assert ty_name(int(b.ty[-1])) == "UZ"
        last = b.par[-1]
        assert min(abs(last[0] - 0.0), abs(last[0] - 5.5), abs(abs(last[1]) - 9.0)) < 1e-10
        # PAR(2) is the mean of u1 (the integral condition) on stored solutions
        for s in b.solutions:
            assert s["PAR(2)"] == pytest.approx(s.integral(1), abs=1e-10)
    # the two directions are different branches (halves) through the BP
    p2p, p2m = plus.par[1:, 1], minus.par[1:, 1]
    u2p, u2m = plus.u0[1, 1], minus.u0[1, 1]
    assert np.sign(u2p) == -np.sign(u2m)
    if n % 2:
        # odd n: transcritical; PAR(2) = int u changes sign between them
        assert np.all(np.sign(p2p[:5]) == np.sign(p2p[0]))
        assert np.all(np.sign(p2m[:5]) == np.sign(p2m[0]))
        assert p2p[0] * p2m[0] < 0
    else:
        # even n: u(s) -> u(1-s) maps one half onto the other (a pitchfork):
        # the same PAR(1), PAR(2) and L2-norm, mirrored u
        assert plus.par[1, 1] == pytest.approx(minus.par[1, 1], rel=1e-6)
        assert plus.par[1, 0] == pytest.approx(minus.par[1, 0], rel=1e-9)
        assert plus.l2norm[1] == pytest.approx(minus.l2norm[1], rel=1e-6)
        assert minus.u0[1, 1] == pytest.approx(-plus.u1[1, 1], rel=1e-6)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_solution_near_bp_is_a_multiple_of_sin_n_pi_s(bvp_near, n):
    coefs = []
    for sgn in (+1, -1):
        r = bvp_near[n, sgn]
        sol = r.solutions[-1]
        assert sol.pt == 2 and sol.ty_name == "EP"
        phi = np.sin(n * np.pi * sol.t)
        c = float(sol.u[:, 0] @ phi / (phi @ phi))
        assert abs(c) > 1e-3                       # not the zero solution
        resid = np.abs(sol.u[:, 0] - c * phi).max() / abs(c)
        assert resid < 1e-2, (n, sgn, resid)
        # u2 = u1' ~ c n pi cos(n pi s)
        assert np.abs(sol.u[:, 1] - c * n * np.pi * np.cos(n * np.pi * sol.t)).max() < 2e-2 * abs(c) * n * np.pi
        coefs.append(c)
    # DS > 0 and DS < 0 go to opposite sides
    assert coefs[0] * coefs[1] < 0
    assert abs(coefs[0]) == pytest.approx(abs(coefs[1]), rel=0.05)


# u' = 0 with int (lam u - u^3) ds = 0: u = 0 for every lam, and u^2 = lam
# beyond the pitchfork at lam = 0. At u = 0, lam = 0 the integral row of the
# Jacobian is identically zero: the bordered system is singular in floating
# point on every machine, whatever the roundoff of the steps before it.
PITCHFORK = Model("pitch_int", unames=["u"], parnames=["lam"], f=lambda u, p: [0],
                  bc=lambda u0, u1, p: [], ic=lambda u, p: [p["lam"] * u.u - u.u ** 3],
                  start=lambda s, p: [0], defaults={"lam": -1.0}, start_par={"lam": -1.0})
PITCHFORK_RUN = dict(ICP=["lam"], NTST=4, NCOL=3, DS=0.25, DSMAX=0.25, NMX=8, ISP=2, ILP=0,
                     RL1=1.0)


def test_a_branch_point_is_located_and_switched_at_when_it_is_exactly_singular():
    import dataclasses
    bp = ch.run(PITCHFORK, **PITCHFORK_RUN)("BP1")
    assert abs(bp.par[0]) < 1e-12 and np.abs(bp.u).max() < 1e-12
    # the BP put exactly where its Jacobian is singular in floating point
    exact = dataclasses.replace(bp, par=np.where(np.arange(bp.par.size) == 0, 0.0, bp.par),
                                u=np.zeros_like(bp.u))
    for sign in (+1, -1):
        b = ch.run(exact, ISW=-1, NMX=6, DS=0.05 * sign, DSMAX=0.1)[0]
        assert b.status == 0, b.message
        lam, u = b.par[1:, 0], b.u0[1:, 0]
        assert lam.min() > 0.0                                   # the pitchfork opens to lam > 0
        assert np.abs(u ** 2 - lam).max() < 1e-12                # on u^2 = lam
        assert np.all(np.sign(u) == np.sign(u[-1])) and abs(u[-1]) > 0.1
        assert all(np.ptp(sol.u[:, 0]) < 1e-12 for sol in b.solutions)   # constant in s


def test_switching_from_a_non_bp_label_names_the_label(bvp_run):
    with pytest.raises(RunError, match="label 7"):
        ch.run(bvp_run(7), ISW=-1)


# ------------------------------------------------------------------ restarts
def test_restart_from_regular_point_continues_the_branch_bvp(bvp_run):
    """Restart from an RG label (NPR=4) between BP1 and BP2: the same branch
    (branch number, direction) with the same later branch points."""
    r = ch.run("bvp", c=C_BVP, NPR=4)
    rg = [s for s in r("RG") if 1.0 < s["PAR(1)"] < 2.0][0]
    r2 = ch.run(rg)
    b = r2[0]
    assert b.number == rg.branch == 1
    assert b.par[0, 0] == pytest.approx(rg["PAR(1)"], abs=1e-12)
    assert np.all(np.diff(b.par[:, 0]) > 0)        # forward, as the stored direction says
    original = [s["PAR(1)"] for s in bvp_run("BP") if s["PAR(1)"] > rg["PAR(1)"]]
    again = [s["PAR(1)"] for s in r2("BP")]
    assert len(again) == len(original) == 4
    np.testing.assert_allclose(again, original, atol=1e-9)
    assert ty_name(int(b.ty[-1])) == "UZ" and b.par[-1, 0] == pytest.approx(5.5, abs=1e-10)
    assert min(b.lab[b.lab > 0]) > max(r[0].lab)   # labels continue after the run's


def test_restart_from_regular_point_continues_the_branch_exp():
    r = ch.run("exp", c=C_EXP, NPR=10, UZR={}, NMX=60)
    rg = r("RG1")
    assert rg.pt == 10
    r2 = ch.run(rg, NMX=60)
    assert r2("LP1")["lambda"] == pytest.approx(r("LP1")["lambda"], abs=1e-9)
    assert abs(r2("LP1")["lambda"] - FOLD) < 1e-8
    # the same branch: it starts on the RG solution, goes on in its direction
    # and folds at the same point
    b = r2[0]
    assert b.par[0, 0] == pytest.approx(rg["lambda"], abs=1e-12)
    assert b.l2norm[0] == pytest.approx(rg.l2norm(), rel=1e-10)
    assert b.number == 1 and b.par[1, 0] > b.par[0, 0]
    lp_row = lambda d: int(np.flatnonzero(d[0].ty == 5)[0])
    assert r2[0].l2norm[lp_row(r2)] == pytest.approx(r[0].l2norm[lp_row(r)], rel=1e-6)


@pytest.mark.parametrize("ntst,ncol", [(20, 4), (16, 5), (40, 3), (8, 7), (5, 6)])
def test_restart_with_other_ntst_ncol_interpolates(ntst, ncol):
    r = ch.run("exp", c=C_EXP, NPR=10, UZR={}, NMX=40)
    start = r("RG2")                                # PT 20, before the fold
    r2 = ch.run(start, NTST=ntst, NCOL=ncol, NMX=40)
    b = r2[0]
    assert all((s.ntst, s.ncol) == (ntst, ncol) for s in r2.solutions)
    assert b.par[0, 0] == pytest.approx(start["lambda"], abs=1e-7)
    assert b.l2norm[0] == pytest.approx(start.l2norm(), rel=1e-7)
    assert abs(r2("LP1")["lambda"] - FOLD) < 1e-8


# ------------------------------------------------------------------ user model
#: exp's demo constants, for the user problem's parameter name and slot
USER_CONSTANTS = dict(NTST=10, NCOL=4, ICP=["kappa"], DS=0.01, DSMIN=0.001, DSMAX=0.2, NMX=60,
                      NPR=100, UZR={"kappa": [0.25]}, EPSS=1e-4)


def bratu_on_0_2():
    """u_xx + kappa e^u = 0 on [0, 2], in s = x/2: u' = v, v' = -4 kappa e^u;
    parameter 'kappa' in slot 3. Fold at kappa = lambda*/4."""
    return Model("bratu2", unames=["w", "dw"], parnames={3: "kappa"},
                 f=lambda u, p: [u.dw, -4 * p.kappa * sympy.exp(u.w)],
                 bc=lambda u0, u1, p: [u0.w, u1.w], start=[0, 0], defaults={"kappa": 0.0})


def bratu_exact(lam):
    """The lower solution of u'' + lam e^u = 0, u(0) = u(1) = 0:
    u(x) = -2 ln(cosh((x - 1/2) theta/2) / cosh(theta/4)) with
    theta = sqrt(2 lam) cosh(theta/4) (the smaller root).  Returns u'(0) and
    the integral of u over [0, 1]."""
    from scipy.integrate import quad
    theta = 1.0
    for _ in range(200):
        theta = math.sqrt(2 * lam) * math.cosh(theta / 4)
    u = lambda x: -2 * math.log(math.cosh((x - 0.5) * theta / 2) / math.cosh(theta / 4))
    return theta * math.tanh(theta / 4), quad(u, 0, 1, epsabs=1e-14, epsrel=1e-14)[0]


@pytest.mark.parametrize("how", ["model", "compiled"])
def test_user_model_compiled_at_run_time(how, tmp_path):
    m = bratu_on_0_2()
    source = m if how == "model" else compile_problem(m)
    r = ch.run(source, c=USER_CONSTANTS)
    b = r[0]
    assert b.icp == [3] and r.status == 0
    assert abs(r("LP1")["kappa"] - FOLD / 4) < 1e-8
    uz = r("UZ1")
    assert abs(uz["kappa"] - 0.25) < 1e-10
    # the exact Bratu solution (lambda = 4 kappa = 1): slope at s = 0 (a mesh
    # point: superconvergent) and the integral of w (exact quadrature of the
    # collocation polynomials)
    slope, integral = bratu_exact(1.0)
    assert uz.u[0, 1] == pytest.approx(slope, abs=1e-10)
    assert uz.integral(1) == pytest.approx(integral, abs=1e-10)
    assert uz.parnames.get(3) == "kappa" and list(uz.unames.values())[:1] == ["w"]


# ------------------------------------------------------------------ coathanger.scenes.auto_demos
def test_auto_demos_script_numbers_like_autos_scripts(tmp_path, capsys):
    """coathanger.scenes.auto_demos (exp.auto and bvp.auto): the labels, branches and
    types AUTO-07p 0.9.2 gives for these scripts (cf. test_autofiles.py)."""
    from coathanger.scenes import auto_demos as mod
    assert mod.main(["--out", str(tmp_path)]) == 0
    assert "exp: LP at lambda = 3.5138307" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        f"{k}.{n}" for k in "bsd" for n in ("exp", "bvp"))
    exp = read_diagram(tmp_path / "b.exp", tmp_path / "s.exp")
    assert [b.number for b in exp] == [1, 1]
    assert exp[0].labels() == list(range(1, 16)) and exp[1].labels() == [16]
    assert exp[1].ty[0] == 0 and exp[1].ty[-1] == 9 and exp.solutions[-1].ntst == 20
    bvp = read_diagram(tmp_path / "b.bvp", tmp_path / "s.bvp")
    assert len(bvp) == 11 and [b.number for b in bvp] == [1] + [2] * 10
    assert bvp.labels() == list(range(1, 40))
    assert [s.label for s in bvp("BP")] == [2, 3, 4, 5, 6]
    assert bvp[0].ty[0] == 9 and bvp[0].ty[-1] == -4
    assert all(b.ty[0] == 0 and b.lab[0] == 0 and b.ty[-1] == -4 for b in bvp.branches[1:])


# ------------------------------------------------------------------ AUTO-07p
def _check_b(path, diagram):
    ab = auto_read("b", path)
    assert len(ab) == len(diagram)
    for br, mine in zip(ab, diagram):
        assert br["BR"] == mine.number
        assert br["PT"] == [int(x) for x in mine.pt]
        want = [(int(i), ty_name(int(mine.ty[i])), int(mine.ty[i]), int(mine.lab[i]))
                for i in np.flatnonzero(mine.lab)]
        assert [tuple(x) for x in br["labels"]] == want
        data = np.array(br["data"])
        np.testing.assert_allclose(data[:, 0], mine.par[:, mine.icp[0] - 1], rtol=1e-10, atol=1e-300)
        if len(mine.icp) > 1:
            np.testing.assert_allclose(data[:, -1], mine.par[:, mine.icp[1] - 1], rtol=1e-10,
                                       atol=1e-300)


def _check_s(path, diagram):
    asol = auto_read("s", path)
    sols = diagram.solutions
    assert len(asol) == len(sols)
    for a, s in zip(asol, sols):
        assert (a["LAB"], a["TY number"], a["PT"], a["BR"], a["NTST"], a["NCOL"]) == \
            (s.label, s.ty, s.pt, s.branch, s.ntst, s.ncol)
        np.testing.assert_allclose(a["PAR"], s.par, rtol=1e-10, atol=1e-300)
        np.testing.assert_allclose(a["t"], s.t, rtol=1e-10, atol=1e-300)
        np.testing.assert_allclose(np.array(a["u"]), s.u, rtol=1e-10, atol=1e-300)


@need_parsers
@pytest.mark.parametrize("which", ["exp", "exp_restart", "bvp_switched", "user"])
def test_autos_parsers_read_our_files(which, exp_run, bvp_run, bvp_switched, tmp_path):
    if which == "exp":
        d, c = exp_run, exp_run[0].constants
    elif which == "exp_restart":
        d = exp_run + ch.run(exp_run(15), NTST=20)    # AUTO's exp.auto: r1 + run(r1, NTST=20)
        c = None
    elif which == "bvp_switched":
        # AUTO's bvp.auto, without its final rl() (see test_relabel_a_run_diagram)
        d = bvp_run
        for n in range(1, 6):
            d = d + bvp_switched[n, +1] + bvp_switched[n, -1]
        c = None
        assert len(d) == 11
    else:
        d = ch.run(bratu_on_0_2(), c=USER_CONSTANTS)
        c = None
    paths = save(d, which, c, directory=tmp_path)
    _check_b(paths[0], d)
    _check_s(paths[1], d)


@need_auto
def test_auto_restarts_from_our_exp_s_file(exp_run, tmp_path):
    """AUTO-07p reads the s-file coathanger wrote for exp, restarts (IRS=4,
    the UZ at lambda = 1.5) and finds the same fold."""
    save(exp_run, "ours", directory=tmp_path)
    (tmp_path / "exp.f90").write_text(EXP_F90)
    shutil.copy(C_EXP, tmp_path / "c.exp")
    run_auto(tmp_path, "r = run(e='exp', c='exp', s='ours', IRS=4, UZR={}, NMX=40)\n"
                       "save(r, 'fromours')\n")
    d = read_diagram(tmp_path / "b.fromours", tmp_path / "s.fromours")
    b = d[0]
    assert b.par[0, 0] == pytest.approx(exp_run(4)["lambda"], abs=1e-9)
    assert b.par[1, 0] > b.par[0, 0]                # in our stored direction
    assert d("LP1")["lambda"] == pytest.approx(exp_run("LP1")["lambda"], abs=1e-6)
    assert abs(d("LP1")["lambda"] - FOLD) < 1e-6


@pytest.fixture(scope="module")
def auto_bvp(auto07p, tmp_path_factory):
    """AUTO-07p on demos/c.bvp, then one step off each BP with ISW=-1, both directions."""
    root = tmp_path_factory.mktemp("auto_bvp")
    (root / "bvp.f90").write_text(BVP_F90)
    shutil.copy(C_BVP, root / "c.bvp")
    run_auto(root, textwrap.dedent("""\
        bvp = run(e='bvp', c='bvp')
        save(bvp, 'bvp')
        for bp in bvp('BP'):
            s = load(bp, ISW=-1, NMX=2)
            save(run(s), 'p' + str(bp['LAB']))
            save(run(s, DS='-'), 'm' + str(bp['LAB']))
        """))
    return root


@need_auto
def test_auto_agrees_on_bvp_branch_points(auto_bvp, bvp_run):
    (ab,) = read_diagram(auto_bvp / "b.bvp", auto_bvp / "s.bvp")
    mine = bvp_run[0]
    assert [(ty, lab) for _, ty, lab, _ in labelled(ab)] == [(ty, lab) for _, ty, lab, _ in labelled(mine)]
    # AUTO perturbs DS by 1 + 1e-7, so its BPs sit at n (1 + 1e-7)
    np.testing.assert_allclose([s["PAR(1)"] for s in read_diagram(auto_bvp / "b.bvp", auto_bvp / "s.bvp")("BP")],
                               [s["PAR(1)"] for s in bvp_run("BP")], rtol=3e-7)


@need_auto
@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_first_step_off_a_bp_agrees_with_auto(auto_bvp, bvp_near, n):
    """Same direction (ISW=-1 with DS>0 / DS<0 lands on the same half-branch
    as AUTO), same step: PAR(1), L2-NORM, MAX U(1), MAX U(2), PAR(2)."""
    for sgn, tag in ((+1, "p"), (-1, "m")):
        (a,) = read_diagram(auto_bvp / f"b.{tag}{n + 1}")
        mine = bvp_near[n, sgn][0]
        got = np.array([mine.par[1, 0], mine.l2norm[1], *mine.umax[1], mine.par[1, 1]])
        want = np.array([a.par[1, 0], a.l2norm[1], *a.umax[1], a.par[1, 1]])
        np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-6 * n)


def test_restart_first_point_is_unlabelled_like_auto(bvp_run, exp_run):
    """AUTO (bvp.f90 CNRLBV: ITP=0 unless IRS=0): a restart's or a switch's
    first point is TY 0 and not labelled; labels go on after the run's."""
    r = ch.run(bvp_run("BP1"), ISW=-1, NMX=5)
    b = r[0]
    assert b.ty[0] == 0 and b.lab[0] == 0
    assert b.labels() == [8]                      # only the final EP, after the run's 7
    r = ch.run(exp_run(15), NTST=20, NMX=10)
    assert r[0].ty[0] == 0 and r[0].lab[0] == 0 and r[0].labels() == [16]


# ------------------------------------------------------------------ AUTO behaviours once missed
def test_relabel_a_run_diagram(bvp_run, bvp_switched):
    """AUTO's rl(): labels 1..N over the run and its switched branches."""
    d = (bvp_run + bvp_switched[1, +1] + bvp_switched[1, -1]).relabel()
    assert d.labels() == list(range(1, len(d.solutions) + 1))
    assert d.solutions[-1].problem is bvp_run.solutions[0].problem


def test_run_on_a_diagram_restarts_from_its_last_label(exp_run):
    r = ch.run(exp_run, NTST=20, NMX=5)
    assert r[0].par[0, 0] == pytest.approx(exp_run(15)["lambda"], abs=1e-7)


def test_isp1_disables_bp_detection_for_bvps_like_auto():
    r = ch.run("bvp", c=C_BVP, ISP=1)
    assert len(r("BP")) == 0
