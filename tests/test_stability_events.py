"""Stability along a run (NEIG > 0) and the spectral events HB, HH and the
eigenvalue-through-zero BP (fortran/engine/events.f90, continuation.f90).

Toys first, with the exact answers written here (not taken from the code
under test): a Kelvin-Voigt string with negative viscous damping (one pair
crosses Re = 0 at a known parameter: HB), the built-in whirling string
gyrostring (two imaginary pairs collide at mu = Omega^2 + pi^2: HH). Then
the rod: along the straight rod the lowest pair reaches 0 at B = pi^3, where
the eigenvalue BP must agree with the determinant's; b1 stable, b2 unstable.
"""

import os
import shutil
import warnings

import numpy as np
import pytest
import sympy

import coathanger
from coathanger.constants import ConstantsError
from coathanger.problems import gyrostring
from coathanger.symbolic import Linearisation, Model

pytestmark = pytest.mark.skipif(shutil.which(os.environ.get("FC", "gfortran")) is None,
                                reason="gfortran not installed")

PI = np.pi


def arc_model():
    """u = s (x' = 1, x(0) = 0); a, b only enter the linearisation."""
    return Model("arcstab", unames=["x"], parnames=["a", "b"], f=lambda u, p: [1],
                 bc=lambda u0, u1, p: [u0.x], start=lambda s, p: [s], defaults={"a": 0.0, "b": 0.0})


ARC = arc_model()


def voigt_lin(m=ARC):
    """(1 + b lam) v'' = lam^2 v + 2 a lam v, v(0) = v(1) = 0.

    With v = sin(k s), k = n pi: lam^2 + (2a + b k^2) lam + k^2 = 0, so mode n
    has Re lam = -(a + b k^2 / 2) while complex: it crosses Re = 0 at
    a = -b (n pi)^2 / 2 with lam = +-i n pi."""
    a, b = m.p.a, m.p.b
    E1 = sympy.Matrix([[0, 0], [0, b]])
    L0 = sympy.Matrix([[0, 1], [0, 0]])
    L1 = sympy.Matrix([[0, 0], [2 * a, 0]])
    L2 = sympy.Matrix([[0, 0], [1, 0]])
    return Linearisation(m, ["v", "dv"], E=[sympy.eye(2), E1], L=[L0, L1, L2],
                         Ba=[sympy.Matrix([[1, 0], [0, 0]])], Bb=[sympy.Matrix([[0, 0], [1, 0]])],
                         name="voigtneg")


VOIGT = voigt_lin()
TOY = dict(NDIM=1, NTST=16, NCOL=4, ISP=0, ILP=0, EPSS=1e-10, NMX=200)


def run_voigt(b=0.02, neig=8, **kw):
    # b small: the overdamped eigenvalues gather at -1/b, far from the 8 nearest 0.
    return coathanger.run(ARC, linearisation=VOIGT, ICP=["a"], PAR={"a": 0.0, "b": b},
                          **{**TOY, "DS": -0.01, "DSMAX": 0.02, "RL0": -0.3, "NEIG": neig, **kw})


def test_hopf_located_at_the_exact_crossing():
    b = 0.02
    d = run_voigt(b)
    br = d[0]
    hb = [s for s in br.solutions if s.ty_name == "HB"]
    # Mode 1 (a = -0.0987) crosses before RL0 = -0.3; mode 2 (at -0.395) does not.
    assert len(hb) == 1
    a_exact = -b * PI ** 2 / 2
    assert abs(hb[0].par[0] - a_exact) < 1e-8
    lam = hb[0].eigenvalues
    nearest = lam[np.argmin(np.abs(lam - 1j * PI))]
    assert abs(nearest - 1j * PI) < 1e-7
    # Stable (PT < 0) before the HB, unstable after; the count of unstable
    # eigenvalues is 2 (the pair) after it.
    a = br.par[:, 0]
    before, after = a > a_exact + 1e-6, a < a_exact - 1e-6
    assert np.all(br.pt[before] < 0) and np.all(br.pt[after] > 0)
    assert np.all(br.nunstable[after] == 2) and np.all(br.nunstable[before] == 0)
    # No HH and no eigenvalue BP in a damped spectrum.
    assert not any(s.ty_name in ("HH", "BP") for s in br.solutions)


def test_eigenvalues_along_the_run_match_the_closed_form():
    b = 0.02
    br = run_voigt(b, NMX=6)[0]
    for r in range(len(br)):
        a = br.par[r, 0]
        exact = []
        for n in range(1, 8):
            k = n * PI
            exact += list(np.roots([1.0, 2 * a + b * k * k, k * k]))
        lam = br.eigenvalues[r]
        lam = lam[np.isfinite(lam)]
        assert len(lam) == 8
        for x in lam:
            assert np.min(np.abs(np.array(exact) - x)) < 1e-8 * max(1, abs(x))


def test_hamiltonian_hopf_of_the_whirling_string():
    """Omega = 1: lam = -+ i Omega +- sqrt(mu - Omega^2 - pi^2): at mu = 1 + pi^2
    the pairs through +-i collide and leave the axis (a Hamiltonian-Hopf)."""
    Om = 1.0
    d = coathanger.run("gyrostring", ICP=["mu"], PAR={"Omega": Om, "mu": 5.0},
                       **{**TOY, "DS": 0.1, "DSMAX": 0.5, "RL1": 14.0, "NEIG": 6})
    br = d[0]
    hh = [s for s in br.solutions if s.ty_name == "HH"]
    assert len(hh) == 1 and hh[0].ty == 13
    mu_exact = Om ** 2 + PI ** 2
    assert abs(hh[0].par[1] - mu_exact) < 1e-8
    # The double eigenvalue at the collision: +-i Omega (two of each).
    lam = hh[0].eigenvalues
    assert np.sum(np.abs(lam - 1j * Om) < 1e-4) == 2
    # Undamped: no HB ever (the spectrum is Hamiltonian), stable before, unstable after.
    assert not any(s.ty_name == "HB" for s in br.solutions)
    mu = br.par[:, 1]
    assert np.all(br.pt[mu < mu_exact - 1e-6] < 0) and np.all(br.pt[mu > mu_exact + 1e-6] > 0)
    # Against the closed form at the end point.
    end = br.solutions[-1]
    exact = gyrostring.exact_eigenvalues(Om, end.par[1], 6)
    for x in end.eigenvalues:
        assert np.min(np.abs(exact - x)) < 1e-8 * max(1, abs(x))


def test_b_file_carries_stability_in_pt(tmp_path):
    d = run_voigt(NMX=40)
    coathanger.save(d, "voigt", directory=str(tmp_path))
    rows = [ln.split() for ln in (tmp_path / "b.voigt").read_text().splitlines()
            if ln.strip() and not ln.lstrip().startswith("0")]
    pts = [int(r[1]) for r in rows]
    assert any(p < 0 for p in pts) and any(p > 0 for p in pts)
    assert [abs(p) for p in pts] == list(range(1, len(pts) + 1))
    # The d. file: AUTO's eigenvalue lines at every point.
    dtext = (tmp_path / "d.voigt").read_text()
    br = d[0]
    assert dtext.count("Eigenvalues  :   Stable:") == len(br)
    first = [ln for ln in dtext.splitlines() if "Eigenvalue  1:" in ln][0].split()
    assert complex(float(first[-2]), float(first[-1])) == pytest.approx(br.eigenvalues[0, 0], abs=1e-5)


def test_bad_input():
    with pytest.raises(ConstantsError, match="NEIG"):
        coathanger.run("exp", ICP=[1], NMX=3, NEIG=4)
    with pytest.raises(ConstantsError, match="NEIG"):
        run_voigt(neig=-1)
    with pytest.raises(ConstantsError, match="NEIG"):
        coathanger.run(ARC, ICP=["a"], NDIM=1, NMX=3, NEIG=4)


# ------------------------------------------------------------------ the rod
ROD = dict(NTST=16, NCOL=6, IAD=0, EPSL=1e-10, EPSU=1e-10, ITNW=9, NWTN=1, ILP=0)


def straight_rod(**kw):
    from coathanger.rod.driver import rod_parameters
    return coathanger.run("rod", ICP=["B"], PAR=rod_parameters({}, ENDBC=0.0),
                          **{**ROD, "DS": 1.0, "DSMAX": 4.0, "RL1": 33.0, "NMX": 100, **kw})


def test_straight_rod_eigenvalue_bp_agrees_with_the_determinant():
    det = straight_rod(ISP=2, EPSS=1e-10, STOP=["BP1"])[0]
    eig = straight_rod(ISP=0, NEIG=4, EPSS=1e-10)[0]
    b_det = [s.par[0] for s in det.solutions if s.ty_name == "BP"]
    b_eig = [s.par[0] for s in eig.solutions if s.ty_name == "BP"]
    assert len(b_det) == 1 and len(b_eig) == 1
    assert abs(b_eig[0] - b_det[0]) < 1e-8
    assert abs(b_eig[0] - PI ** 3) < 1e-6   # the discretisation error of the statics at NTST=16
    # Below BP1 stable (every pair on the axis), above it unstable (a real pair).
    B = eig.par[:, 0]
    assert np.all(eig.pt[B < PI ** 3 - 1e-6] < 0) and np.all(eig.pt[B > PI ** 3 + 1e-6] > 0)
    # omega = T = gamma = 0: lambda^2 is real for every eigenvalue (symmetric problem).
    lam = eig.eigenvalues[np.isfinite(eig.eigenvalues)]
    assert np.max(np.abs((lam ** 2).imag) / np.maximum(1, np.abs(lam) ** 2)) < 1e-8


def test_b1_stable_b2_unstable():
    """Section 6.1: the first helical branch is stable, the second unstable
    (here through a real positive eigenvalue, one unstable)."""
    from coathanger.rod import driver
    sb = driver.straight_branch({}, nbp=2)
    for n, stable in ((1, True), (2, False)):
        bp = sb.branch_points[n - 1]
        br = driver.helical_branch(bp, n, B_stop=bp.par[0] + 30,
                                   constants={"NEIG": 8, "NMX": 6, "DSMAX": 0.1})[0]
        assert np.all(br.nunstable >= 0)
        if stable:
            assert np.all(br.pt < 0) and np.all(br.nunstable == 0)
        else:
            assert np.all(br.pt > 0) and np.all(br.nunstable >= 1)
            lam = br.eigenvalues[-1]
            top = lam[np.nanargmax(lam.real)]
            assert top.real > 1.0 and abs(top.imag) < 1e-6 * abs(top)


@pytest.mark.slow
def test_hopf_on_b1_at_B35_damped():
    """Section 6.2: b1 at B = 35, gamma = 0.05, continued in omega, loses
    stability at a Hopf point (the paper: omega ~ 1.75). With the paper's own
    linearised end condition (LINBC default: (per:bc12) on the helix) the HB is
    at omega = 2.4283 here (docs/spectrum.md); the checks are the event's own:
    stable before, a pair on the axis at it, two unstable after."""
    from coathanger.rod import driver
    bp = driver.straight_branch({}, nbp=1).branch_points[0]
    d = driver.helical_branch(bp, 1, B_stop=36.0, constants={"NMX": 400, "DSMAX": 0.2, "UZR": {"B": [35.0]}})
    s35 = [s for s in d[0].solutions if s.ty_name == "UZ"][0]
    br = coathanger.run(s35, ICP=["omega"], PAR={"damping": 0.05}, NEIG=6, ISP=0, ILP=0, DS=0.25,
                        DSMAX=0.25, NMX=40, RL0=-1.0, RL1=2.6, EPSS=1e-8, UZR={})[0]
    hb = [s for s in br.solutions if s.ty_name == "HB"]
    assert len(hb) == 1
    w = hb[0].par[1]
    assert 2.40 < w < 2.45
    lam = hb[0].eigenvalues
    pair = lam[np.argmin(np.abs(lam.real) + (lam.imag <= 0) * 1e9)]
    assert abs(pair.real) < 1e-8 and pair.imag > 1.0
    om = br.par[:, 1]
    assert np.all(br.nunstable[om < w - 1e-6] == 0) and np.all(br.nunstable[om > w + 1e-6] == 2)


def test_core_bp_agrees_with_the_scene_special_point():
    """Issue 7 item 4: the event the core locates in a NEIG run (regula falsi
    on the trial points' spectra) is the special point a stability scene
    writes to its JSON (fig07: bisection in B on the spectrum,
    scenes/_stability.py, rod/stability.py), on the same mesh: the straight
    rod's lowest pair through 0 (B = pi^3 for R = 1). They agree to the sum
    of the two location tolerances: the scene's final bracket in B and the
    core's EPSS |ds| in arclength (|dB/ds| <= 1)."""
    from coathanger.rod import driver, stability
    from coathanger.scenes import _scene, _stability
    params, consts = _scene.split({})
    sol0 = stability.solution_on_branch("straight", {**params, "B": 0.0}, consts)
    Bs = [25.0, 40.0]
    rows, _ = _stability.spectra([stability.with_par(sol0, B=b) for b in Bs])
    (sp,) = stability.locate_special_points(Bs, rows, lambda b: stability.with_par(sol0, B=b),
                                            _stability.PAIRS, name="B",
                                            fixed=_stability.fixed_params({**params, "B": None}))
    assert sp["type"] == "BP"
    epss, dsmax = 1e-10, 8.0
    statics = {k: params[k] for k in driver.ROD_PARAMS}
    br = coathanger.run("rod", ICP=["B"], PAR=driver.rod_parameters(statics, ENDBC=0.0),
                        **{**ROD, "NTST": consts["NTST"], "NCOL": consts["NCOL"]}, ISP=0, NEIG=4,
                        EPSS=epss, DS=4.0, DSMAX=dsmax, RL1=40.0, NMX=50)[0]
    (bp,) = [s for s in br.solutions if s.ty_name == "BP"]
    assert abs(bp.par[0] - sp["B"]) <= sp["tolerance"] + epss * dsmax, (bp.par[0], sp)
    # and both are the exact one to the statics' discretisation error (see above)
    assert abs(bp.par[0] - PI ** 3) < 1e-6 and abs(sp["B"] - PI ** 3) < 1e-6
