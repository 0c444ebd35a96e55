"""Branch points of BVPs continued in two parameters (ISW = 2 at a BP, coathanger.branch_points).

Test problems, each with a branch point kept by a symmetry, and its locus in closed form:

* ``sine``: u'' + lam L^2 sin u = 0, u(0) = u(1) = 0 (u -> -u): the trivial
  branch u = 0 has pitchforks at lam L^2 = (n pi)^2. Its adjoint is known
  too: w = (-n pi c cos(n pi s), c sin(n pi s)), psi_b = (w_1(0), -w_1(1)).
* ``swap``: two strings coupled through sin(a - b), a'' = 1 - lam L^2 sin(a - b),
  b'' = 1 + lam L^2 sin(a - b), a = b = 0 at both ends (a <-> b): the symmetric
  solution a = b = s(s - 1)/2 exists for all lam, L; d = a - b obeys
  d'' = -2 lam L^2 sin d, pitchforks at 2 lam L^2 = (n pi)^2. Here the
  symmetric solution's a - b is roundoff, not an exact zero: the fold system
  (coathanger.folds) started with the bifurcating direction, singular at a BP,
  does not converge, which is why the BP has its own system.
* the rod's straight branch (coathanger.rod): its pitchforks in (R, B) at
  omega = 0 on B = (n pi)^3 sqrt(R) (char_coat) and, for ``rod_int`` (NINT = 1),
  in (omega, B) on formula (B) of Appendix B, B_n(omega) = (n pi)^3 - omega^2/(n pi)
  + n pi omega^2 P (written out here).

A BP that no structure keeps (``sine`` with u^2 and a load mu, u'' + lam L^2 sin u
+ u^2 + mu = 0, continued in (lam, mu): BP1 is transcritical at mu = 0, and mu
breaks the trivial branch)
ends in a RunError, as do a point that is not a BP and a wrong ICP.
"""

import math
import warnings

import numpy as np
import pytest
import sympy

import coathanger as ch
from coathanger import folds
from coathanger.branch_points import (SLACK, SLACK_TOLERANCE, adjoint_at, adjoint_names,
                                      bp_bvp_model)
from coathanger.results import auto_l2norm
from coathanger.runner import RunError, problem
from coathanger.symbolic import Model

TIGHT = {"EPSL": 1e-11, "EPSU": 1e-11, "EPSS": 1e-9}
MESH = {"NTST": 20, "NCOL": 5}


def sine(load=False):
    return Model("sine_load" if load else "sine_len", unames=["u", "v"],
                 parnames=["lam", "L", "mu"],
                 f=lambda u, p: [u.v, -p.lam * p.L ** 2 * sympy.sin(u.u) - (u.u ** 2 + p.mu if load else 0)],
                 bc=lambda u0, u1, p: [u0.u, u1.u], start=[0, 0], defaults={"L": 1.0})


def swap():
    coupling = lambda u, p: p.lam * p.L ** 2 * sympy.sin(u.a - u.b)  # noqa: E731
    return Model("swap_len", unames=["a", "da", "b", "db"], parnames=["lam", "L"],
                 f=lambda u, p: [u.da, 1 - coupling(u, p), u.db, 1 + coupling(u, p)],
                 bc=lambda u0, u1, p: [u0.a, u1.a, u0.b, u1.b],
                 start=lambda s, p: [s * (s - 1) / 2, s - 0.5, s * (s - 1) / 2, s - 0.5],
                 defaults={"L": 1.0})


SINE, SWAP, SINE_LOAD = sine(), swap(), sine(load=True)


def branch_points(model, nbp=2):
    d = ch.run(model, ICP=["lam"], DS=0.5, DSMAX=2.0, NMX=100, ISP=2, ILP=0,
               STOP=[f"BP{nbp}"], **MESH, **TIGHT)
    return [s for s in d[0].solutions if s.ty_name == "BP"]


def slack_of(branch):
    slot = next(s for s, name in branch.parnames.items() if name == SLACK)
    return branch.par[:, slot - 1]


@pytest.fixture(scope="module")
def sine_bps():
    return branch_points(SINE)


@pytest.mark.parametrize("n", [1, 2])
def test_sine_loci_on_the_closed_form(sine_bps, n):
    """Both halves of the loci of BP1, BP2 on lam L^2 = (n pi)^2 to 1e-12,
    ending at the UZSTOP values of L; the slack b stays at roundoff."""
    bp = sine_bps[n - 1]
    assert bp.parameter("lam") == pytest.approx((n * math.pi) ** 2, rel=1e-10)
    ends = []
    for ds in (0.1, -0.1):
        d = ch.run(bp, ISW=2, ICP=["lam", "L"], NMX=300, DS=ds, DSMAX=0.5, STOP=[],
                   UZSTOP={"L": [0.5, 2.0]})
        b = d[0]
        assert d.status == 0 and b.solutions[-1].ty_name == "UZ"
        ends.append(b.solutions[-1].parameter("L"))
        lam, L = b.par[:, 0], b.par[:, 1]
        assert np.max(np.abs(lam * L ** 2 / (n * math.pi) ** 2 - 1)) < 1e-12
        assert np.max(np.abs(slack_of(b))) < 1e-12
        # u stays the trivial solution, w solves the adjoint problem
        s = b.solutions[-1]
        assert np.max(np.abs(s.u[:, :2])) == 0.0
    assert sorted(ends) == pytest.approx([0.5, 2.0], abs=1e-12)


@pytest.mark.parametrize("n", [1, 2])
def test_start_adjoint_matches_the_closed_form(sine_bps, n):
    """The shooting adjoint at BP n: w = c (-n pi cos(n pi s), sin(n pi s)),
    psi_b = (w_1(0), -w_1(1)), normalised to int w.w ds + |psi_b|^2 = 1."""
    bp = sine_bps[n - 1]
    w, psi_b, psi_q, ratio = adjoint_at(problem(SINE), bp, [1])
    assert ratio < 1e-8 and psi_q.size == 0
    s = bp.t
    shape = np.stack([-n * math.pi * np.cos(n * math.pi * s), np.sin(n * math.pi * s)], axis=1)
    # c from the closed-form norm: int w.w = c^2 ((n pi)^2 + 1)/2, |psi_b|^2 = 2 (n pi c)^2
    c = 1 / math.sqrt(((n * math.pi) ** 2 + 1) / 2 + 2 * (n * math.pi) ** 2)
    sign = np.sign(w[0, 0] / shape[0, 0])
    assert np.max(np.abs(w - sign * c * shape)) < 1e-8
    assert psi_b == pytest.approx(sign * c * np.array([-n * math.pi, n * math.pi * math.cos(n * math.pi)]),
                                  abs=1e-8)
    assert auto_l2norm(bp.t, w, bp.ncol) ** 2 + psi_b @ psi_b == pytest.approx(1.0, abs=1e-12)


def test_swap_locus_and_the_fold_system_at_its_bp():
    """swap: the BP system follows 2 lam L^2 = pi^2 to 1e-12; the fold system,
    started at the same BP with the bifurcating direction (from ISW = -1),
    fails to converge at the start: its Jacobian is singular there and
    roundoff in a - b excites the null direction."""
    bp = branch_points(SWAP, nbp=1)[0]
    assert 2 * bp.parameter("lam") == pytest.approx(math.pi ** 2, rel=1e-10)
    assert 0 < np.max(np.abs(bp.u[:, 0] - bp.u[:, 2])) < 1e-12     # roundoff, not exact zeros
    d = ch.run(bp, ISW=2, ICP=["lam", "L"], NMX=60, DS=0.1, DSMAX=0.5, STOP=[], UZSTOP={"L": [0.7]})
    b = d[0]
    assert d.status == 0 and b.solutions[-1].parameter("L") == pytest.approx(0.7, abs=1e-12)
    assert np.max(np.abs(2 * b.par[:, 0] * b.par[:, 1] ** 2 / math.pi ** 2 - 1)) < 1e-12
    # the fold system at the BP, v = the bifurcating direction (pdot = 0 here)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        direction = ch.run(bp, ISW=-1, NMX=1)[0].solutions[-1]
        assert abs(direction.pardot[0]) < 1e-12
        as_lp = direction.copy()
        as_lp.ty = 5
        fold = folds.extended_problem(SWAP, [])
        start = folds.fold_start(as_lp, fold, [1, 2], [], 1)
        r = ch.run(start, ISW=1, ICP=start.icp, NMX=30, DS=0.1, DSMAX=0.5, ISP=0, ILP=0, **MESH, **TIGHT)
    assert r.status != 0 and "did not converge" in r.message


def test_two_free_parameters_at_the_bp():
    """A BP run with NFPAR = 2 (the measure nu = int u ds free too, NINT = 1):
    ICP = [lam, L] gets nu appended, psi^T G_lam = psi^T G_nu = 0 are both
    imposed, and the loci of BP1, BP2 keep lam L^2 = (n pi)^2, nu = 0."""
    m = Model("sine_nu", unames=["u", "v"], parnames=["lam", "L", "nu"],
              f=lambda u, p: [u.v, -p.lam * p.L ** 2 * sympy.sin(u.u)],
              bc=lambda u0, u1, p: [u0.u, u1.u], ic=lambda u, p: [u.u - p.nu], start=[0, 0],
              defaults={"L": 1.0})
    d = ch.run(m, ICP=["lam", "nu"], DS=0.5, DSMAX=2.0, NMX=100, ISP=2, ILP=0, STOP=["BP2"],
               **MESH, **TIGHT)
    bps = [s for s in d[0].solutions if s.ty_name == "BP"]
    assert len(bps) == 2
    for n, bp in enumerate(bps, 1):
        loc = ch.run(bp, ISW=2, ICP=["lam", "L"], NMX=200, DS=0.5, DSMAX=2.0, STOP=[], UZSTOP={"L": [0.7]})
        b = loc[0]
        assert loc.status == 0 and b.solutions[-1].parameter("L") == pytest.approx(0.7, abs=1e-12)
        assert list(b.icp[:3]) == [1, 2, 3] and len(b.icp) == 3 + 2 + 1 + 1 + 2
        assert np.max(np.abs(b.par[:, 0] * b.par[:, 1] ** 2 / (n * math.pi) ** 2 - 1)) < 1e-12
        assert np.max(np.abs(b.par[:, 2])) < 1e-12


def test_sine_locus_agrees_with_auto(auto07p, tmp_path, sine_bps):
    """AUTO-07p's own ISW = 2 at BP1 of the same emitted equations (its start
    run, then the locus to L = 0.7): its points on lam L^2 = pi^2 to the 11
    digits of its b-file, and its end at coathanger's."""
    from coathanger.autofiles import read_diagram
    from coathanger.symbolic.auto07p import auto07p_constants, generate_auto07p
    (tmp_path / "sine_len.f90").write_text(generate_auto07p(SINE))
    (tmp_path / "c.sine_len").write_text(auto07p_constants(SINE, dict(
        ICP=[1], ISP=2, ILP=0, DS=0.5, DSMAX=2.0, NMX=100, STOP=["BP1"], IAD=3, **MESH, **TIGHT)))
    auto07p.run_script(tmp_path, "r1 = run(e='sine_len', c='sine_len')\n"
                                 "sw = run(r1('BP1'), ICP=[1, 2], ISW=2, NMX=20, STOP=[])\n"
                                 "loc = run(sw, NMX=200, DS=0.5, DSMAX=2.0, STOP=[], UZSTOP={2: [0.7]})\n"
                                 "save(loc, 'loc')\n")
    a = read_diagram(tmp_path / "b.loc", tmp_path / "s.loc")[0]
    lam, L = a.column("lam"), a.column("L")
    assert len(lam) > 5 and L[-1] == pytest.approx(0.7, abs=1e-10)
    assert np.max(np.abs(lam * L ** 2 / math.pi ** 2 - 1)) < 1e-10
    ours = ch.run(sine_bps[0], ISW=2, ICP=["lam", "L"], NMX=200, DS=0.5, DSMAX=2.0, STOP=[],
                  UZSTOP={"L": [0.7]})[0]
    assert ours.par[-1, 0] == pytest.approx(lam[-1], rel=1e-10)


def test_bp_model_generated_from_the_model():
    m = bp_bvp_model(SINE, [1])
    assert list(m.unames) == ["u", "v"] + adjoint_names(SINE)
    # 2 NDIM states, NBC + 2 NDIM + k conditions, NINT + k + 1 integrals
    assert (m.ndim, m.nbc, m.nint, m.npar) == (4, 2 + 4 + 1, 0 + 1 + 1, 3 + 2 + 1 + 1)
    assert [m.parnames[i] for i in range(4, 8)] == ["psib_1", "psib_2", SLACK, "e_lam"]
    # free: lam, L (the locus), psi_b (2), b, e_lam
    assert m.nbc + m.nint - m.ndim + 1 == 6


def test_a_bp_no_structure_keeps_ends_in_a_run_error():
    """mu breaks the trivial branch: BP1 (transcritical) at mu = 0 is isolated
    in (lam, mu), the continued points have b != 0, and the run says so."""
    bp = branch_points(SINE_LOAD, nbp=1)[0]
    with pytest.raises(RunError, match="slack b of the BP system reached") as err:
        ch.run(bp, ISW=2, ICP=["lam", "mu"], NMX=50, DS=0.05, DSMAX=0.2, STOP=[])
    b = err.value.diagram[0]
    assert abs(slack_of(b)[-1]) == pytest.approx(SLACK_TOLERANCE, rel=1e-6)


def test_a_point_that_is_not_a_bp_is_refused(sine_bps):
    moved = sine_bps[0].copy()
    moved.par = np.array(moved.par, float)
    moved.par[0] += 0.5                                  # lam off the BP, still typed BP
    with pytest.raises(RunError, match="no adjoint null vector"):
        ch.run(moved, ISW=2, ICP=["lam", "L"])
    # the same through a PAR override at the restart
    with pytest.raises(RunError, match="no adjoint null vector"):
        ch.run(sine_bps[0], ISW=2, ICP=["lam", "L"], PAR={"L": 1.1})


def test_isw2_at_a_bp_needs_one_more_parameter(sine_bps):
    with pytest.raises(RunError, match="needs 2 in the locus run"):
        ch.run(sine_bps[0], ISW=2, ICP=["lam"])
    with pytest.raises(RunError, match="needs 2 in the locus run"):
        ch.run(sine_bps[0], ISW=2, ICP=["lam", "L", "mu"])


# ------------------------------------------------------------------ the rod

ROD_MESH = {"NTST": 16, "NCOL": 6}
#: Newton's tolerances of the loci (the driver's 1e-10 leaves 3e-10 in B/B_n on long steps)
ROD_TIGHT = {"EPSL": 1e-12, "EPSU": 1e-12}


@pytest.fixture(scope="module")
def rod_bps():
    from coathanger.rod.driver import straight_branch
    return straight_branch({}, ROD_MESH, nbp=2).branch_points


@pytest.mark.parametrize("n", [1, 2])
def test_rod_pitchforks_in_R_B_on_char_coat(rod_bps, n):
    """The straight rod's BP n continued in (R, B) at omega = 0, both ways, to
    R = 0.5 and 2: every point on B = (n pi)^3 sqrt(R) to 1e-10."""
    bp = rod_bps[n - 1]
    ends = []
    for ds in (1.0, -1.0):
        d = ch.run(bp, ISW=2, ICP=["R", "B"], NMX=200, DS=ds, DSMAX=20.0, STOP=[],
                   UZSTOP={"R": [0.5, 2.0]}, **ROD_TIGHT)
        b = d[0]
        assert d.status == 0 and b.solutions[-1].ty_name == "UZ"
        ends.append(b.solutions[-1].parameter("R"))
        R, B = b.par[:, 5], b.par[:, 0]
        assert np.max(np.abs(B / ((n * math.pi) ** 3 * np.sqrt(R)) - 1)) < 1e-10
        assert np.max(np.abs(slack_of(b))) < 1e-10
    assert sorted(ends) == pytest.approx([0.5, 2.0], abs=1e-12)


def test_rod_locus_keeps_the_symmetrys_zeros(rod_bps):
    """The start adjoint's roundoff is set to zero: along 20 short steps every
    unknown stays either zero or a normal number (Newton had shrunk the
    roundoff quadratically into subnormals, 2000 of 3500 unknowns below 1e-100,
    making each factorisation 3-5x slower)."""
    d = ch.run(rod_bps[0], ISW=2, ICP=["R", "B"], NMX=20, DS=1.0, DSMAX=5.0, STOP=[], NPR=1)
    assert d.status == 0 and len(d[0].solutions) == 19     # PT 2..20
    for s in d[0].solutions:
        x = np.abs(np.concatenate([np.ravel(s.u), s.par]))
        assert not np.any((x > 0) & (x < 1e-100)), s.label


@pytest.mark.parametrize("n", [1, 2])
def test_rod_int_pitchforks_in_omega_B_on_formula_B(n):
    """rod_int (the integral centring, NINT = 1) at omega = 2: its BP n
    continued in (omega, B) down to omega = 0 and up to 5, on Appendix B's
    B_n(omega) = (n pi)^3 - omega^2/(n pi) + n pi omega^2 P to 1e-10."""
    from coathanger.problems.rod import DEFAULTS
    from coathanger.rod.driver import straight_branch
    P, N = DEFAULTS["P"], n * math.pi
    formula_B = lambda omega: N ** 3 - omega ** 2 / N + N * omega ** 2 * P  # noqa: E731  (B), T = 0
    bp = straight_branch({"omega": 2.0}, ROD_MESH, nbp=n).branch_points[n - 1]
    for ds, stop in ((1.0, 5.0), (-1.0, 0.0)):
        d = ch.run(bp, ISW=2, ICP=["omega", "B"], NMX=200, DS=ds, DSMAX=20.0, STOP=[],
                   UZSTOP={"omega": [stop]}, **ROD_TIGHT)
        b = d[0]
        assert d.status == 0 and b.solutions[-1].parameter("omega") == pytest.approx(stop, abs=1e-12)
        want = formula_B(b.par[:, 1])
        assert np.max(np.abs(b.par[:, 0] / want - 1)) < 1e-10
        assert np.max(np.abs(slack_of(b))) < 1e-10


def test_rod_bp_locus_from_the_command_line(tmp_path):
    """``coathanger run rod ...`` to BP1, then ``-s s.rod IRS=BP1 ISW=2
    ICP=['R','B']``: the b-file's points on B = pi^3 sqrt(R) (11 digits printed)."""
    import subprocess
    import sys
    from coathanger.autofiles import read_diagram
    cli = [sys.executable, "-m", "coathanger.cli", "run", "rod"]
    first = subprocess.run(cli + ["--out", tmp_path / "d1", "ICP=[1]", "ISP=2", "ILP=0", "STOP=['BP1']",
                                  "DS=1", "DSMAX=50", "NMX=500", "NTST=16", "NCOL=6", "IAD=0"],
                           capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr
    locus = subprocess.run(cli + ["-s", tmp_path / "d1" / "s.rod", "IRS=BP1", "ISW=2", "ICP=['R','B']",
                                  "STOP=[]", "NMX=8", "DS=1", "DSMAX=5", "EPSL=1e-12", "EPSU=1e-12",
                                  "--out", tmp_path / "d2"], capture_output=True, text=True, timeout=600)
    assert locus.returncode == 0, locus.stderr
    d = read_diagram(tmp_path / "d2" / "b.rod", tmp_path / "d2" / "s.rod")
    R, B = d[0].column("R"), d[0].column("B")
    assert len(R) == 8 and R[-1] > 1.2
    assert np.max(np.abs(B / (math.pi ** 3 * np.sqrt(R)) - 1)) < 1e-10
