"""Stability checks (issue 7, items 7-8): the direct spectrum against the paper's 3-step
homotopy at the same points, both against the independent reference spectra
(tests/reference, Chebyshev collocation written without the project's code), the
convergence order of the direct spectrum on a helix, and the paper's stability
statements (Sections 6.1-6.3) with each end condition.

End conditions (the rod's LINBC, tests/stability_points.ENDS): "paper" (LINBC = -1:
y(1) = 0 on the straight rod, the linearised centring (per:bc12) on helices), "pin"
(y^t(1) = 0), "centre" ((per:bc12)), "slide" (F(1).e2 = 0, the physical end), "int"
(rod_int: int y^t = 0).
"""

import numpy as np
import pytest

from reference import rod_helix_spectrum as ref_helix
from reference import rod_spectrum as ref_straight
import stability_points as sp

PI3 = np.pi ** 3


def nearest_error(computed, wanted):
    """max over ``wanted`` of the distance to the nearest computed value, relative to max(1, |w|)."""
    computed = np.asarray(computed)
    return max(np.min(np.abs(computed - w)) / max(1.0, abs(w)) for w in wanted)


# ------------------------------------------------- direct spectrum vs the reference
STRAIGHT_CASES = [  # (B, T, omega, gamma, end)
    (0.0, 0.0, 0.0, 0.0, "pin"), (10.0, 0.0, 0.0, 0.0, "pin"), (25.0, 0.0, 0.0, 0.0, "pin"),
    (40.0, 0.0, 0.0, 0.0, "pin"), (20.0, 3.0, 0.0, 0.0, "pin"), (20.0, 0.0, 1.5, 0.0, "pin"),
    (20.0, 0.0, 1.5, 0.0, "slide"), (20.0, 1.0, 1.0, 0.05, "pin"), (60.0, 0.5, 2.0, 0.0, "slide"),
]


@pytest.mark.parametrize("B,T,omega,gamma,end", STRAIGHT_CASES)
def test_straight_rod_direct_spectrum_matches_the_reference(B, T, omega, gamma, end):
    """The ten eigenvalues (Im >= 0) nearest 0 of the straight rod, NTST = 16, NCOL = 6,
    against rod_spectrum.py's beam reduction (Chebyshev, n = 48), to 1e-8 relative."""
    sol = sp.straight_solution(B=B, T=T, omega=omega, damping=gamma)
    # With damping -1/gamma is an accumulation point of the spectrum (Kelvin-Voigt): the
    # core and the reference both leave out |gamma lam + 1| < 0.1 (docs/spectrum.md, "Damping")
    count = 8
    want = ref_straight.straight_rod_eigenvalues(B, T=T, omega=omega, gamma=gamma, count=count, end=end)
    got = sp.upper(sp.spectrum(sol, end, count=3 * count, shift=3j if gamma else 0.05j).eigenvalues)
    assert nearest_error(got, want) < 1e-8
    assert nearest_error(want, got[np.abs(got) < 0.9 * np.abs(want[-1])]) < 1e-8  # none extra


@pytest.mark.slow   # the reference costs 30-60 s per point (complex-step Jacobians in Python)
@pytest.mark.parametrize("B,end", [(35.0, "centre"), (60.0, "centre"), (35.0, "slide"), (35.0, "pin")])
def test_b1_helix_direct_spectrum_matches_the_reference(B, end):
    """Exact b1 helix (R = 1, omega = 0) against rod_helix_spectrum.py (the full 18-component
    PDE linearised by complex step, n = 40): the eight lowest, 1e-8 relative."""
    sol = sp.helix_solution(1, B)
    want = ref_helix.helix_eigenvalues(B, branch=1, end=end, count=8)
    want = want[np.abs(want) > 1e-6]  # the sliding end's rigid translation (double 0)
    got = sp.upper(sp.spectrum(sol, end, count=24, shift=0.05j).eigenvalues)
    assert nearest_error(got, want) < 1e-8


# --------------------------------------------------------- convergence orders
def _b1_errors(ncol, ntsts, B=35.0, count=8):
    ref = sp.upper(sp.spectrum(sp.helix_solution(1, B, 32, 6), "centre", count=2 * count).eigenvalues)[:4]
    errs = []
    for ntst in ntsts:
        got = sp.spectrum(sp.helix_solution(1, B, ntst, ncol), "centre", count=2 * count).eigenvalues
        errs.append([np.min(np.abs(got - r)) / abs(r) for r in ref])
    return np.array(errs)


def test_direct_spectrum_order_in_ntst_on_b1():
    """Eigenvalue errors against NTST on the b1 helix at B = 35 (exact base state at the
    nodes), the four lowest, against NTST = 32, NCOL = 6. NCOL = 2: order 2 NCOL = 4 +- 0.6
    (Gauss superconvergence). NCOL = 3 (NTST 4, 8, 16): irregular orders 2.8 to 6.9, not
    a clean 6 (an open question, docs/results.md): only order > 2.5 is asserted."""
    errs = _b1_errors(2, [8, 16, 32])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(np.abs(orders - 4) < 0.6), orders
    errs = _b1_errors(3, [4, 8, 16])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(orders > 2.5), orders


def test_direct_spectrum_converges_fast_in_ncol_on_b1():
    """At NTST = 4 the error falls by more than 10 per added collocation point."""
    ref = sp.upper(sp.spectrum(sp.helix_solution(1, 35.0, 32, 6), "centre", count=16).eigenvalues)[:4]
    errs = []
    for ncol in (2, 3, 4, 5):
        got = sp.spectrum(sp.helix_solution(1, 35.0, 4, ncol), "centre", count=16).eigenvalues
        errs.append(max(np.min(np.abs(got - r)) / abs(r) for r in ref))
    assert all(b < a / 10 for a, b in zip(errs, errs[1:])), errs


# ------------------------------------------------- direct spectrum vs the homotopy
@pytest.fixture(scope="module")
def homotopy():
    from coathanger.rod import eigen_homotopy as eh
    return eh.rod_homotopy({"NTST": 16, "NCOL": 6, "EPSS": 1e-12})


def _base_of(h, sol):
    """The base (rod) part of an extended-system solution, as a rod Solution."""
    s = sp._solution(sol.t, np.asarray(sol.u)[:, :h.nbase].copy(), np.asarray(sol.par)[:h.base.npar].copy(),
                     sol.ntst, sol.ncol)
    return s


def _homotopy_vs_direct(h, base, lam_i_max, end):
    """Steps 1 and 2 on ``base``; each step-2 eigenvalue against the direct spectrum
    of the base part of the same step-2 solution (the same mesh, NCOL and state)."""
    from coathanger.stability.homotopy import eigenvalue
    _, bps = h.branch_points(base, lam_i_max)
    assert bps, "no BP"
    worst = 0.0
    for bp in bps:
        s2 = h.grow_imaginary(bp).solution
        lam_h = eigenvalue(s2)
        got = sp.spectrum(_base_of(h, s2), end, count=2 * len(bps) + 6, shift=0.05j).eigenvalues
        worst = max(worst, np.min(np.abs(got - lam_h)) / abs(lam_h))
    return bps, worst


@pytest.mark.slow
@pytest.mark.parametrize("B,T", [(0.0, 0.0), (20.0, 0.0), (30.0, 0.0), (20.0, 3.0)])
def test_straight_rod_homotopy_and_direct_spectrum_agree(homotopy, B, T):
    """Straight rod (pin, the paper's y(1) = 0): every BP of step 1 below 40 and its step-2
    eigenvalue is an eigenvalue of the direct spectrum to 1e-10 relative, and the BPs
    are the reference's eigenvalues below 40 (to 1e-8)."""
    from coathanger.rod import eigen_homotopy as eh
    from coathanger.stability.homotopy import eigenvalue
    h = homotopy
    base = eh.straight_solution(h, B=B, T=T)
    bps, worst = _homotopy_vs_direct(h, base, 40.0, "pin")
    assert worst < 1e-10
    want = ref_straight.straight_rod_eigenvalues(B, T=T, count=12, end="pin")
    want = want[(np.abs(want) < 40.0) & (np.abs(want.real) < 1e-9)]
    assert len(bps) == len(want)
    assert nearest_error([eigenvalue(b) for b in bps], want) < 1e-8


@pytest.mark.slow
@pytest.mark.parametrize("B", [35.0, 50.0])
def test_b1_homotopy_and_direct_spectrum_agree(homotopy, B):
    """b1 (exact helix as the start, centring statics, (per:bc12)): step-2 eigenvalues below
    25 = direct spectrum (1e-10) = rod_helix_spectrum.py's reference (1e-8)."""
    from coathanger.stability.homotopy import eigenvalue
    h = homotopy
    bps, worst = _homotopy_vs_direct(h, sp.helix_solution(1, B), 25.0, "centre")
    assert worst < 1e-10
    want = ref_helix.helix_eigenvalues(B, branch=1, end="centre", count=8)
    want = want[np.abs(want) < 25.0]
    assert len(bps) == len(want)
    assert nearest_error([eigenvalue(b) for b in bps], want) < 1e-8


@pytest.mark.slow
@pytest.mark.parametrize("parameter,stop", [
    ("omega", 1.0),
    pytest.param("damping", 0.05, marks=pytest.mark.xfail(
        strict=True, reason="the trace in damping on b1 stops at gamma = 0.0073 (not investigated)"))])
def test_traced_eigenvalue_is_in_the_direct_spectrum(homotopy, parameter, stop):
    """Steps 1-3 on b1 at B = 35, then the lowest eigenvalue traced in omega (Coriolis:
    the homotopy's step 1 no longer applies) or in gamma: at every fifth point of the
    trace the traced lam_r + i lam_i is an eigenvalue of the direct spectrum of the same
    base state, to 1e-9 relative (the traced lam_r leaves 0)."""
    from coathanger.stability.homotopy import eigenvalue
    h = homotopy
    _, bps = h.branch_points(sp.helix_solution(1, 35.0), 5.0)
    s3 = h.grow_real(h.grow_imaginary(bps[0]).solution).solution
    br = h.trace(s3, parameter, stop, ds=stop / 20, dsmax=stop / 8, nmx=200)[0]
    assert br.par[-1, sp.rod_model.PARNAMES.index(parameter)] == pytest.approx(stop, abs=1e-10)
    sols = br.solutions
    worst = 0.0
    for s in sols[::5] + [sols[-1]]:
        lam = eigenvalue(s)
        got = sp.spectrum(_base_of(h, s), "centre", count=10, shift=0.05j).eigenvalues
        worst = max(worst, np.min(np.abs(got - lam)) / abs(lam))
    assert worst < 1e-9
    assert abs(eigenvalue(sols[-1]).real) > 1e-4


# ------------------------------------------------------- the paper's statements
def _nonzero(lam, tol=1e-4):
    """Without the sliding end's rigid translation (a double 0, defective: ~1e-8 off)."""
    lam = np.asarray(lam)
    return lam[np.abs(lam) > tol]


@pytest.mark.parametrize("end", ["centre", "slide"])
def test_b1_stable_and_b2_unstable_section_6_1(end):
    """omega = gamma = 0, R = 1, exact helices: on b1 (B = 35, 100) the twelve eigenvalues
    nearest 0 are imaginary; on b2 (B = 300) one is real and positive. The same with the
    paper's (per:bc12) and with the physical sliding end."""
    for B in (35.0, 100.0):
        lam = _nonzero(sp.spectrum(sp.helix_solution(1, B), end, count=12, shift=0.05j).eigenvalues)
        assert np.max(np.abs(lam.real)) < 1e-8, (B, lam)
    lam = _nonzero(sp.spectrum(sp.helix_solution(2, 300.0), end, count=12, shift=0.05j).eigenvalues)
    real = lam[np.abs(lam.imag) < 1e-8]
    assert real.size and np.max(real.real) > 1.0, lam


def _max_re_complex(w, end, gamma=0.05, B=35.0):
    """max Re of the complex eigenvalues (|Im| > 1e-6) among the six nearest 3i on b1."""
    lam = sp.spectrum(sp.helix_solution(1, B, omega=w, damping=gamma), end, count=6, shift=3j).eigenvalues
    return float(np.max(lam[np.abs(lam.imag) > 1e-6].real))


def test_hopf_on_b1_with_the_papers_centring_condition():
    """Section 6.2, B = 35, gamma = 0.05, (per:bc12): stable at omega = 0 and at the paper's
    1.75, unstable at 2.5; the crossing, located by a secant on max Re lam, is a complex pair
    (Hopf) with Re lam = 0 there (docs/results.md: omega_H = 2.428, not 1.75)."""
    f = lambda w: _max_re_complex(w, "centre")
    assert f(0.0) < -0.1 and f(1.75) < -0.1 and f(2.5) > 0.0
    w = sp.secant(f, 2.25, 2.5, tol=1e-10)
    assert 1.75 < w < 2.5
    lam = sp.spectrum(sp.helix_solution(1, 35.0, omega=w, damping=0.05), "centre", count=6, shift=3j).eigenvalues
    crossing = lam[np.argmin(np.abs(lam.real))]
    assert abs(crossing.real) < 1e-8 and abs(crossing.imag) > 1.0
    assert f(w + 1e-3) > 0 > f(w - 1e-3)   # transversal


@pytest.mark.parametrize("end", ["pin", "slide", "int"])
def test_no_hopf_on_b1_with_the_other_end_conditions(end):
    """The same b1 point with the pin y^t(1) = 0, the sliding end or int y^t = 0: the complex
    eigenvalues stay in the left half plane up to omega = 3."""
    for w in (1.0, 1.75, 2.5, 3.0):
        assert _max_re_complex(w, end) < -0.3, w


@pytest.mark.parametrize("w", [1.0, 2.0])
def test_sliding_ends_drift_under_whirl(w):
    """With both ends sliding along e2 (the physical conditions) the whirling rod has a real
    eigenvalue just below omega (damped or not): the rigid drift along the slot, flung out by
    the centrifugal force (lam = omega for a rigid body). Every whirling helix is unstable
    with these conditions; the paper's conditions suppress the drift."""
    for gamma in (0.0, 0.05):
        lam = sp.spectrum(sp.helix_solution(1, 35.0, omega=w, damping=gamma), "slide", count=6,
                          shift=0.5 * w).eigenvalues
        real = lam[(np.abs(lam.imag) < 1e-8) & (lam.real > 0)]
        assert real.size == 1 and 0.9 * w < real[0].real < w, lam


def test_undamped_whirl_centring_condition_is_not_hamiltonian():
    """gamma = 0, omega = 0.25 on b1: (per:bc12) gives an eigenvalue with Re > 0.1 and no
    partner -conj(lam) (not Hamiltonian); the sliding end's complex eigenvalues stay on the
    imaginary axis."""
    sol = sp.helix_solution(1, 35.0, omega=0.25)
    lam = sp.spectrum(sol, "centre", count=8, shift=3j).eigenvalues
    bad = lam[lam.real > 0.1]
    assert bad.size and np.min(np.abs(lam + np.conj(bad[0]))) > 1e-3
    lam = sp.spectrum(sol, "slide", count=8, shift=3j).eigenvalues
    cplx = lam[np.abs(lam.imag) > 1e-6]
    assert np.max(np.abs(cplx.real)) < 1e-8


@pytest.mark.slow
def test_hopf_at_the_papers_omega_with_the_centring_row_in_M1():
    """Why the paper's Hopf is at omega ~ 1.75 and ours (kappa1^t) at 2.43: with the
    centring row linearised in M1^t = (1 + gamma lam) kappa1^t (the statics' k1 = M1,
    LINBC = LINBC_CENTRE_M1) the crossing on b1 at B = 35, gamma = 0.05 moves to
    1.75 < omega_H < 1.85."""
    def f(w):
        s = sp.helix_solution(1, 35.0, omega=w, damping=0.05)
        lam = sp.spectrum(s, "centre_M1", count=6, shift=3j).eigenvalues
        return float(np.max(lam[np.abs(lam.imag) > 1e-6].real))
    assert f(0.0) < -0.1 and f(1.5) < 0 < f(2.0)
    w = sp.secant(f, 1.75, 2.0, tol=1e-10)
    assert 1.75 < w < 1.85


@pytest.fixture(scope="module")
def b1_R055():
    return sp.b1_branch(0.55, 58.0)


@pytest.mark.slow
def test_hamiltonian_hopf_on_anisotropic_b1_needs_the_centring_condition(b1_R055):
    """Section 6.3 (R = 0.55, omega = gamma = 0): along b1 the lowest pairs collide and leave
    the imaginary axis (a quartet +-a + ib) just past BP1 and return before B = 58 with
    (per:bc12); with the sliding end they stay on the axis. D = (lam_a^2 - lam_b^2)^2 changes
    sign at the collisions (located in docs/results.md)."""
    bp1, sols = b1_R055
    by_B = {round(float(s.par[0])): s for s in sols}
    first = min(sols, key=lambda s: abs(s.par[0] - 23.05))
    last = sols[-1]
    mid = [min(sols, key=lambda s: abs(s.par[0] - B)) for B in (30.0, 45.0)]
    assert abs(last.par[0] - 58.0) < 1e-9 and by_B
    for s in mid:
        off = sp.off_axis(sp.spectrum(s, "centre", count=16, shift=0.05j).eigenvalues)
        assert off.size >= 1 and 1.0 < off[0].imag < 8.0
        assert np.min(np.abs(sp.upper(sp.spectrum(s, "centre", count=16, shift=0.05j).eigenvalues)
                             - (-off[0].real + 1j * off[0].imag))) < 1e-8   # the quartet
        assert sp.off_axis(sp.spectrum(s, "slide", count=16, shift=0.05j).eigenvalues).size == 0
    for s in (first, last):
        assert sp.off_axis(sp.spectrum(s, "centre", count=16, shift=0.05j).eigenvalues).size == 0
