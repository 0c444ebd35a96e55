"""Stability verdicts of the direct spectrum (spectrum.f90 check_rightmost).

The verdict says whether any eigenvalue lies right of the imaginary axis,
from the reported eigenvalues (the nearest a shift) and a rightmost search at
poles on the positive real axis; spurious Ritz values are left out by their
residual in the polynomial pencil. Exact spectra are written here (closed
forms), independently of the code under test.
"""

import json
import os
import shutil

import numpy as np
import pytest
import sympy

import coathanger
from coathanger import cli
from coathanger.compile import compile_linearisation
from coathanger.engine import node_coordinates
from coathanger.results import Solution
from coathanger.rod import stability
from coathanger.spectral import AXIS_RTOL
from coathanger.symbolic import Linearisation, Model

pytestmark = pytest.mark.skipif(shutil.which(os.environ.get("FC", "gfortran")) is None,
                                reason="gfortran not installed")

PI = np.pi
SHIFT = 1.3e-3 + 0.7e-3j     # the rod's spectrum shift (rod/stability.py)


def arc_model():
    """u = s; parameters a, K for the toys' coefficients."""
    return Model("arcv", unames=["x"], parnames=["a", "K"], f=lambda u, p: [1],
                 bc=lambda u0, u1, p: [u0.x], start=lambda s, p: [s], defaults={"a": 0.0, "K": 0.0})


ARC = arc_model()


def solution(par, ntst=16, ncol=6):
    t = node_coordinates(np.linspace(0, 1, ntst + 1), ncol)
    return Solution(label=1, ty=9, pt=1, branch=1, ntst=ntst, ncol=ncol, t=t, u=t[:, None],
                    par=np.asarray(par, float))


def _m(rows):
    return sympy.Matrix(rows)


def far_mode_lin(m=ARC):
    """A string v'' = lam^2 v (Dirichlet: lam = +-i n pi) beside a constant w with
    (lam^2 - K) w(0) = 0: lam = +-sqrt(K), exactly on any mesh (w is constant)."""
    L0 = _m([[0, 1, 0], [0, 0, 0], [0, 0, 0]])
    L2 = _m([[0, 0, 0], [1, 0, 0], [0, 0, 0]])
    Ba0 = _m([[1, 0, 0], [0, 0, -m.p.K], [0, 0, 0]])
    Ba2 = _m([[0, 0, 0], [0, 0, 1], [0, 0, 0]])
    Bb0 = _m([[0, 0, 0], [0, 0, 0], [1, 0, 0]])
    return Linearisation(m, ["v", "dv", "w"], E=[sympy.eye(3)], L=[L0, None, L2],
                         Ba=[Ba0, None, Ba2], Bb=[Bb0], name="farmode")


def damped_lin(m=ARC):
    """v'' = lam^2 v + 2 a lam v, Dirichlet: lam = -a +- sqrt(a^2 - n^2 pi^2)."""
    return Linearisation(m, ["v", "dv"], E=[sympy.eye(2)],
                         L=[_m([[0, 1], [0, 0]]), _m([[0, 0], [2 * m.p.a, 0]]), _m([[0, 0], [1, 0]])],
                         Ba=[_m([[1, 0], [0, 0]])], Bb=[_m([[0, 0], [1, 0]])], name="dampedv")


@pytest.fixture(scope="module")
def lins(tmp_path_factory):
    wd = tmp_path_factory.mktemp("verdict")
    return {f.__name__[:-4]: compile_linearisation(f(), workdir=wd) for f in (far_mode_lin, damped_lin)}


def right_of_axis(lam):
    lam = np.asarray(lam, complex)
    return lam.real > AXIS_RTOL * np.maximum(1.0, np.abs(lam))


# ------------------------------------------------------------ toys, exact
def test_far_unstable_real_eigenvalue_is_found(lins):
    K = 800.0 ** 2
    sp = coathanger.spectrum(solution((0.0, K)), count=20, estimate=False, linearisation=lins["far_mode"])
    # the 20 nearest the shift are the string's +-i n pi, n <= 10 (which ones, not their
    # digits: the discretisation error of n = 10 is 2e-8 here), none right of the axis
    exact_near = np.array([s * 1j * n * PI for n in range(1, 11) for s in (1, -1)])
    assert np.max(np.min(np.abs(sp.eigenvalues[:, None] - exact_near[None, :]), axis=1)) < 1e-6
    assert not np.any(right_of_axis(sp.eigenvalues))
    # ... but +sqrt(K) = 800 is an eigenvalue: the verdict must see it
    assert sp.verdict == "unstable"
    assert sp.rightmost == pytest.approx(800.0, rel=1e-10)
    assert sp.check["nright"] >= 1


def test_far_imaginary_pair_is_stable(lins):
    K = -800.0 ** 2      # lam = +-800 i: every eigenvalue on the axis
    sp = coathanger.spectrum(solution((0.0, K)), count=20, estimate=False, linearisation=lins["far_mode"])
    assert sp.verdict == "stable", sp.check
    assert abs(sp.rightmost.real) <= AXIS_RTOL * max(1.0, abs(sp.rightmost))


@pytest.mark.parametrize("a", [0.3, -0.3])
def test_damped_string_max_re_is_exact(lins, a):
    # every eigenvalue has Re = -a (n pi > |a| for all n): the rightmost's real part is -a
    sp = coathanger.spectrum(solution((a, 0.0)), count=8, estimate=False, linearisation=lins["damped"])
    assert sp.verdict == ("stable" if a > 0 else "unstable")
    assert sp.rightmost.real == pytest.approx(-a, abs=1e-10)


def test_without_check_there_is_no_verdict(lins):
    sp = coathanger.spectrum(solution((0.0, 800.0 ** 2)), count=20, estimate=False, check=False,
                             linearisation=lins["far_mode"])
    assert sp.verdict is None and sp.rightmost is None and sp.check is None
    with pytest.raises(ValueError, match="check=True needs method='arnoldi'"):
        coathanger.spectrum(solution((0.0, 0.0)), count=4, method="dense", check=True,
                            linearisation=lins["far_mode"])


# ------------------------------------------------------------------ rod
def test_straight_rod_section_52_is_stable():
    # T = gamma = omega = B = 0: lambda = i mu, mu from Section 5.2's closed forms (x-bending,
    # torsion); the verdict is stable and the rightmost real part is rounding only
    sol = stability.solution_on_branch("straight", {"B": 0.0})
    sp = coathanger.spectrum(sol, count=14, shift=SHIFT, estimate=False)
    P, R, G = 1e-3, 1.0, 1 / 1.3
    x_bend = [(n * PI) ** 2 / np.sqrt((n * PI) ** 2 * P + 1 / R) for n in (1, 2, 3)]
    torsion = [n * PI * np.sqrt(G / (2 * P)) for n in (1,)]
    for mu in x_bend + torsion:
        assert np.min(np.abs(sp.eigenvalues - 1j * mu)) < 1e-9 * mu
    assert sp.verdict == "stable", sp.check
    assert not np.any(right_of_axis(sp.eigenvalues))
    assert abs(sp.rightmost.real) < 1e-9


def test_straight_rod_far_beyond_bp1_is_unstable():
    # B = 1e6: the 24 eigenvalues nearest the shift are imaginary (torsion and a bending
    # mode), while real pairs (about +-796, +-1135) lie farther out
    sol = stability.solution_on_branch("straight", {"B": 1e6})
    sp = coathanger.spectrum(sol, count=24, shift=SHIFT, estimate=False)
    assert not np.any(right_of_axis(sp.eigenvalues))      # what the verdict was read from
    assert sp.verdict == "unstable"
    assert sp.rightmost.real > 796.0 and abs(sp.rightmost.imag) < 1e-6 * abs(sp.rightmost)
    # not an artefact of the mesh: a finer one gives the same verdict, from a real eigenvalue
    fine = stability.solution_on_branch("straight", {"B": 1e6}, {"NTST": 24})
    sf = coathanger.spectrum(fine, count=24, shift=SHIFT, estimate=False)
    assert sf.verdict == "unstable"
    assert sf.rightmost.real > 796.0 and abs(sf.rightmost.imag) < 1e-6 * abs(sf.rightmost)


def test_huge_kelvin_voigt_damping_is_never_unstable():
    # gamma = 1e6 cannot destabilise the straight rod below BP1; the pencil's Ritz values
    # on a circle of radius ~3000 are spurious (a perturbed Jordan block at infinity)
    sol = stability.solution_on_branch("straight", {"B": 10.0, "damping": 1e6})
    sp = coathanger.spectrum(sol, count=14, shift=SHIFT, estimate=False)
    bound = sp.stats["backward_bound"]
    assert len(sp.rejected) > 0 and np.all(np.abs(sp.rejected) > 1e3)
    assert np.all(sp.backward <= bound)
    assert not np.any(right_of_axis(sp.eigenvalues))
    assert sp.verdict in ("stable", "undecided")
    if sp.verdict == "undecided":
        assert sp.check["why"]


# BP1 of the straight rod's pencil at NTST = 16 (the engine's eigenvalue BP there).
B_BP1 = 31.006276680299628


def test_straight_rod_pair_splitting_from_zero_at_bp1_is_reported():
    # Within 1e-12 of BP1 the pair +-a through 0 (a^2 ~ 1.6 (B - B_BP1)) is resolved only to
    # rounding: Newton from either Ritz value can end at the other while both Ritz pairs are
    # eigenpairs within the rounding bound. They are eigenvalues, not spurious. (These B are
    # where that crossing happens with the default BLAS; the statement holds at any B.)
    for d in np.arange(8, 15) * 3e-14:
        sol = stability.solution_on_branch("straight", {"B": B_BP1 + d})
        sp = coathanger.spectrum(sol, count=4, shift=SHIFT, estimate=False)
        assert len(sp.eigenvalues) == 4 and len(sp.rejected) == 0, (d, sp.eigenvalues, sp.rejected)
        assert np.all(sp.backward <= sp.stats["backward_bound"])
        # |a|^2 <= 1.6 |B - B_BP1| + rounding of a^2 (~1e-12): |a| < 2e-6, here with a margin of 5
        near = sp.eigenvalues[np.abs(sp.eigenvalues) < 1e-5]
        # +-a: with omega = T = gamma = 0 the pencil is even in lambda
        assert len(near) == 2 and abs(near[0] + near[1]) <= 1e-6 * max(1, abs(near[0])), near
        # the other pair (about +-11.1i), on the axis
        far = sp.eigenvalues[np.abs(sp.eigenvalues) >= 1e-5]
        assert np.all(np.abs(far.real) <= AXIS_RTOL * np.abs(far)) and np.all(np.abs(far) > 10.0)


def _cli_spectrum(tmp_path, *settings, count=None):
    argv = ["spectrum", "--branch", "straight", "--out", str(tmp_path)]
    if count is not None:
        argv += ["--count", str(count)]
    rc = cli.main(argv + ["--set", *settings])
    path = tmp_path / "spectrum.json"
    return rc, (json.loads(path.read_text()) if path.exists() else None)


def test_cli_far_beyond_bp1_reports_unstable(tmp_path, capsys):
    rc, res = _cli_spectrum(tmp_path, "B=1e6")
    assert rc == 0
    assert res["verdict"] == "unstable" and res["max_re"] > 796.0
    assert "unstable" in capsys.readouterr().out


def test_cli_huge_damping_reports_no_unstable_value(tmp_path, capsys):
    rc, res = _cli_spectrum(tmp_path, "gamma=1e6", "B=10")
    out = capsys.readouterr()
    if rc != 0:          # the nearest eigenvalues did not converge: said, nothing written
        assert res is None and "converged" in out.err
        return
    assert res["verdict"] in ("stable", "undecided")
    assert all(re_ <= AXIS_RTOL * max(1.0, abs(complex(re_, im_))) for re_, im_ in res["eigenvalues"])
    if res["verdict"] == "undecided":
        assert res["max_re"] is None and "undecided" in out.err


# --------------------------------------------------------------- engine
def test_engine_point_beyond_bp1_is_not_called_stable():
    # NEIG = 6 nearest 0 at B = 1e6 are imaginary; the point is unstable (PT > 0)
    from coathanger.rod.driver import rod_parameters
    d = coathanger.run("rod", ICP=["B"], PAR=rod_parameters({"B": 1e6}, ENDBC=0.0), NTST=16, NCOL=6, ISP=0, ILP=0,
                       NEIG=6, DS=1.0, NMX=2)
    br = d[0]
    lam = br.eigenvalues[np.isfinite(br.eigenvalues)]
    assert not np.any(right_of_axis(lam))
    assert np.all(br.nunstable >= 1) and np.all(br.pt > 0)
