"""Hopf loci on b1 in (omega, B) (coathanger.rod.loci, scene fig15; docs/loci.md).

Checks: the LINBC = 3 centring row (M1^t) against LINBC = 1 (kappa1^t); the
extended-system start (the measures as the integral conditions require); at
gamma = 0.05 the locus passes through the Hopf point of the direct spectrum at
B = 35 (docs/results.md, omega = 2.4282671517) when started elsewhere (B = 30);
every pitchfork end lies on formula (B)'s B_1(omega) to 1e-6 relative; along
each locus the direct spectrum of the base helix (an independent computation:
shift-invert on the rod's own linearisation) has the eigenvalue i lam_i with
|Re lam| < 1e-8; the other end of the gamma = 0.05 locus has a static zero eigenvalue;
with gamma = 0 the locus is omega = 0 (direct spectrum).
"""

import math

import numpy as np
import pytest

from coathanger.problems import rod as rod_model
from coathanger.problems import rod_eigen
from coathanger.results import auto_integral
from coathanger.rod import loci
from coathanger.rod import linearisation as lin

HB_B35 = 2.4282671517      # docs/results.md, Section 6.2: (per:bc12) as printed, gamma = 0.05


def _direct_check(L, every=8):
    """max over every ``every``-th locus point of min |lam - i lam_i| and of |Re lam| there."""
    worst_dist, worst_re = 0.0, 0.0
    for s in L.solutions[::every]:
        li = float(s.parameter("lam_i"))
        base = loci.base_solution(s)
        lam = loci.rod_spectrum(base, 4, 1j * li + 0.05).eigenvalues
        k = int(np.argmin(np.abs(lam - 1j * li)))
        worst_dist = max(worst_dist, abs(lam[k] - 1j * li))
        worst_re = max(worst_re, abs(lam[k].real))
    return worst_dist, worst_re


def test_centring_in_M1_equals_kappa1_without_damping_and_differs_with_it():
    """LINBC = 3 puts (1 + gamma lam) on the centring row's m1: the same spectrum as
    LINBC = 1 when gamma = 0, a different one when gamma > 0."""
    spec = lambda g, linbc: np.sort_complex(loci.rod_spectrum(  # noqa: E731
        loci.b1_solution(2.0, 35.0, gamma=g, linbc=linbc), 4, loci.SHIFT).eigenvalues)
    a, b = spec(0.0, lin.LINBC_CENTRE), spec(0.0, lin.LINBC_CENTRE_M1)
    assert np.max(np.abs(a - b)) < 1e-10
    a, b = spec(0.05, lin.LINBC_CENTRE), spec(0.05, lin.LINBC_CENTRE_M1)
    assert np.max(np.abs(a - b)) > 1e-3
    assert np.max(np.abs(spec(0.05, lin.LINBC_AS_ENDBC) - a)) < 1e-10   # ENDBC = 1: as LINBC 1


def test_extended_start_has_the_measures_and_the_eigenfunction():
    """The start's v_r, v_i integrate to nu_r + i nu_i = 1 with the weight of rod_eigen, and
    are the direct spectrum's eigenfunction (a complex multiple)."""
    base = loci.b1_solution(HB_B35, 35.0, gamma=0.05)
    sp = loci.rod_spectrum(base, 4, loci.SHIFT, eigenfunctions=True)
    k = int(np.argmin(np.abs(sp.eigenvalues - 3.7382j)))
    st = loci.extended_start(base, sp.eigenvalues[k], sp.eigenfunctions[k])
    v = st.u[:, 30:42] + 1j * st.u[:, 18:30]
    # the weight as problems/rod_eigen.py states it: exp(z) on x^t, y^t, alpha_3
    z = np.asarray(base.u)[:, rod_model.UNAMES.index("z")]
    w = np.array([np.exp(z) if n in rod_eigen.WEIGHTED else 0 * z for n in lin.VNAMES]).T
    wv = np.sum(w * v, axis=1)
    nu = complex(auto_integral(st.t, wv.real[:, None], st.ncol, 1),
                 auto_integral(st.t, wv.imag[:, None], st.ncol, 1))
    assert abs(nu - 1.0) < 1e-13
    c = v[5, 0] / sp.eigenfunctions[k][5, 0]
    assert np.max(np.abs(v - c * sp.eigenfunctions[k])) < 1e-12 * np.max(np.abs(v))
    slot = {n: k for k, n in st.problem.parnames.items()}
    assert st.par[slot["lam_r"] - 1] == sp.eigenvalues[k].real
    assert st.par[slot["lam_i"] - 1] == sp.eigenvalues[k].imag


@pytest.fixture(scope="module")
def locus_005_from_B30():
    return loci.hopf_locus(0.05, B_start=30.0, omegas=np.linspace(2.2, 3.0, 5))


@pytest.mark.slow
def test_locus_passes_through_the_known_hopf_point(locus_005_from_B30):
    """Started at the Hopf point of B = 30, the locus reaches B = 35 (a UZ point) at the
    omega the direct spectrum's secant gives there (docs/results.md) to 1e-8."""
    L = locus_005_from_B30
    at35 = [s for s in L.solutions if s.ty_name == "UZ" and abs(s.parameter("B") - 35.0) < 1e-12]
    assert at35, "the locus did not cross B = 35"
    assert min(abs(s.parameter("omega") - HB_B35) for s in at35) < 1e-8


@pytest.mark.slow
def test_locus_005_ends_on_the_pitchfork_and_agrees_with_the_direct_spectrum(locus_005_from_B30):
    """One end on B_1(omega) (1e-6 relative), the other a Takens-Bogdanov point: there the
    undamped direct spectrum of the exact helix has a (static) zero eigenvalue."""
    L = locus_005_from_B30
    pf = [e for e in L.ends if e.kind == "pitchfork"]
    assert len(pf) == 1 and pf[0].rel_B_error < 1e-6 and pf[0].mirror_gap < 1e-7
    assert 2.7 < pf[0].omega < 2.8
    tb, = [e for e in L.ends if e.kind == "zero"]
    lam = loci.rod_spectrum(loci.b1_solution(tb.omega, tb.B), 4, 0.3).eigenvalues
    assert np.min(np.abs(lam)) < 1e-6
    dist, re = _direct_check(L)
    assert dist < 1e-8 and re < 1e-8


@pytest.mark.slow
@pytest.mark.parametrize("gamma", [0.01, 0.025])
def test_damped_loci_end_on_the_pitchfork(gamma):
    """Every locus through a Hopf point of b1 at B = 35 or 31.5 (for gamma = 0.01 also a
    second pair's, at negative omega) ends on B_1(omega) wherever it meets the pitchfork."""
    ls = loci.hopf_loci(gamma)
    assert ls
    for L in ls:
        pf = [e for e in L.ends if e.kind == "pitchfork"]
        assert all(e.rel_B_error < 1e-6 and e.mirror_gap < 1e-7 for e in pf)
        # gamma = 0.01: the second pair's locus at omega < 0 reaches the pitchfork with
        # lam_i != 0 (not located: only near B_1)
        assert all(e.theta < loci.MIRROR_THETA and e.rel_B_error < 1e-2
                   for e in L.ends if e.kind == "mirror")
        assert pf or any(e.kind == "mirror" for e in L.ends)
        dist, re = _direct_check(L, every=12)
        assert dist < 1e-8 and re < 1e-8


def test_undamped_locus_is_omega_zero():
    """gamma = 0: at omega = 0 the lowest pair of b1 is on the axis and its Re lam changes
    sign there with non-zero slope (t -> -t, omega -> -omega): the locus is omega = 0;
    the continuation refuses gamma = 0."""
    u = loci.undamped_locus([35.0, 60.0])
    assert np.max(np.abs(u["re0"])) < 1e-10
    assert np.min(u["slope"]) > 0.1
    with pytest.raises(ValueError, match="gamma = 0"):
        loci.hopf_locus(0.0)
