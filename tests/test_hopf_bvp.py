"""ISW = 2 at an HB of a BVP: the Hopf point continued in two parameters in the
complex eigen-system (coathanger.hopf_bvp; issue 9 item 1).

Checks against answers written here: on the Kelvin-Voigt string with negative
viscous damping (tests/test_stability_events.py's toy) mode 1 is on the axis
where a = -b pi^2 / 2, with lam = i pi, so its Hopf locus in (a, b) is that
line; on the rod, every point of the locus from b1's HB at B = 35, gamma = 0.05
has the eigenvalue i lam_i in the direct spectrum of its base helix (shift-invert
on the rod's own linearisation: an independent computation), and the same run
works from the s-file and the command line as in AUTO.
"""

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import coathanger
import coathanger.hopf_bvp
import coathanger.runner
from coathanger import autofiles
from coathanger.runner import RunError

sys.path.insert(0, os.path.dirname(__file__))
from test_stability_events import ARC, VOIGT, run_voigt  # noqa: E402

pytestmark = pytest.mark.skipif(shutil.which(os.environ.get("FC", "gfortran")) is None,
                                reason="gfortran not installed")


@pytest.fixture(scope="module")
def voigt_hb():
    d = run_voigt(0.02)
    return [s for s in d[0].solutions if s.ty_name == "HB"][0]


def test_voigt_hopf_locus_is_the_exact_line(voigt_hb):
    r = coathanger.run(voigt_hb, ISW=2, ICP=["a", "b"], linearisation=VOIGT, NMX=20, DS=0.01,
                       DSMAX=0.05, NPR=5)
    br = r[0]
    names = {n: k for k, n in br.solutions[0].parnames.items()}
    a, b, li = (br.par[:, names[n] - 1] for n in ("a", "b", "lam_i"))
    assert len(a) == 20 and np.ptp(a) > 0.5         # it moved along the line
    assert np.max(np.abs(a + b * np.pi ** 2 / 2)) < 1e-10
    assert np.max(np.abs(li - np.pi)) < 1e-10
    assert np.all(br.par[:, names["lam_r"] - 1] == 0.0)  # held fixed
    # the states hold (base, v_i, v_r): the eigenfunction is sin(pi s) times a constant
    s = br.solutions[-1]
    t = np.asarray(s.t)
    v = s.u[:, 3] + 1j * s.u[:, 1]
    c = v[len(t) // 2] / np.sin(np.pi * t[len(t) // 2])
    assert np.max(np.abs(v - c * np.sin(np.pi * t))) < 1e-6 * abs(c)


def test_isw2_at_hb_errors(voigt_hb):
    with pytest.raises(RunError, match="exactly two"):
        coathanger.run(voigt_hb, ISW=2, ICP=["a"], linearisation=VOIGT, NMX=3)
    # no linearisation given and ARC is no built-in problem with a complex system
    with pytest.raises(RunError, match="HOPF_SYSTEMS"):
        coathanger.run(voigt_hb, ISW=2, ICP=["a", "b"], NMX=3)
    # a regular point is refused by the fold continuation (it is not an HB)
    d = run_voigt(0.02)
    regular = [s for s in d[0].solutions if s.ty_name not in ("HB",)][0]
    with pytest.raises(RunError):
        coathanger.run(regular, ISW=2, ICP=["a", "b"], linearisation=VOIGT, NMX=3)


@pytest.fixture(scope="module")
def rod_hb():
    from coathanger.rod import driver
    bp = driver.straight_branch({}, nbp=1).branch_points[0]
    d = driver.helical_branch(bp, 1, B_stop=36.0, constants={"NMX": 400, "DSMAX": 0.2, "UZR": {"B": [35.0]}})
    s35 = [s for s in d[0].solutions if s.ty_name == "UZ"][0]
    run = coathanger.run(s35, ICP=["omega"], PAR={"damping": 0.05}, NEIG=6, ISP=0, ILP=0, DS=0.25,
                         DSMAX=0.25, NMX=40, RL0=-1.0, RL1=2.6, EPSS=1e-8, UZR={})
    return run, [s for s in run[0].solutions if s.ty_name == "HB"][0]


def _check_rod_locus(branch_solutions, B0):
    from coathanger.rod import loci
    sols = list(branch_solutions)
    assert len(sols) >= 6
    B = [float(s.parameter("B")) for s in sols]
    assert max(B) > B0 + 0.5                          # it moved along the locus
    for s in sols:
        li = float(s.parameter("lam_i"))
        lam = loci.rod_spectrum(loci.base_solution(s), 4, 1j * li + 0.05).eigenvalues
        k = int(np.argmin(np.abs(lam - 1j * li)))
        assert abs(lam[k] - 1j * li) < 1e-8 * li      # i lam_i is an eigenvalue: on the axis


@pytest.mark.slow
def test_rod_hopf_locus_from_the_hb_label(rod_hb):
    _, hb = rod_hb
    r = coathanger.run(hb, ISW=2, ICP=["omega", "B"], NMX=8, DS=0.5, DSMAX=2.0, NPR=1,
                       EPSL=1e-9, EPSU=1e-9)
    _check_rod_locus(r[0].solutions, 35.0)
    names = {n: k for k, n in r[0].solutions[0].parnames.items()}
    first = r[0].par[0]
    # it starts at the HB (omega_H, 35) with the HB's frequency
    assert abs(first[names["omega"] - 1] - hb.parameter("omega")) < 1e-9
    assert abs(first[names["B"] - 1] - 35.0) < 1e-9
    lam_hb = coathanger.hopf_bvp.critical_pair(hb.eigenvalues)
    assert abs(first[names["lam_i"] - 1] - lam_hb.imag) < 1e-8


@pytest.mark.slow
def test_rod_hopf_locus_from_files_and_the_command_line(rod_hb, tmp_path):
    run, hb = rod_hb
    autofiles.save(run, "hb", directory=tmp_path)
    out_dir = tmp_path / "out"
    cmd = [sys.executable, "-m", "coathanger.cli", "run", "rod", "-s", "s.hb", "--out", str(out_dir),
           f"IRS={hb.label}", "ISW=2", "ICP=[omega,B]", "NMX=7", "DS=0.5", "DSMAX=2", "NPR=1",
           "EPSL=1e-9", "EPSU=1e-9"]
    out = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    ext = coathanger.runner.problem("rod_eig42")
    sols = [s for s in autofiles.read_s(out_dir / "s.rod", unames=dict(enumerate(ext.unames, 1)),
                                         parnames=ext.parnames) if s.label > hb.label]
    assert all(np.shape(s.u)[1] == 42 for s in sols)
    _check_rod_locus(sols, 35.0)
