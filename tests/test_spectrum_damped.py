"""The direct spectrum with Kelvin-Voigt damping (issue 7, items 3 and 7).

With damping gamma the rod's E(lam) (the coefficient of v') is singular at
lam = -1/gamma: every mode has a root tending there, so -1/gamma is an
accumulation point (hundreds of discrete eigenvalues within 1e-3 of it on the
straight rod).  The core finds such points as the roots of det E(lam) and leaves
out the disc |lam - acc| < 0.1 |acc| (docs/spectrum.md, "Damping"); the
independent reference (tests/reference/rod_spectrum.py) leaves out the same disc
(its accumulation_radius, |gamma lam + 1| < 0.1).  Checks: against that reference
on the straight rod, against the dense QZ of the same pencil on b1, the
symmetry lam -> -conj(lam) of the undamped gyroscopic problem, and Re lam <= 0
with damping at omega = 0.
"""

import numpy as np
import pytest

from reference import rod_spectrum as ref_straight
import stability_points as sp

GAMMA = 0.05
#: a shift on the axis, away from the sliding end's lam = 0 at omega = 0 (a shift 1e-3
#: from an eigenvalue makes the Ritz values far from it, |lam| > 300, unreliable)
SHIFT = 3j


def nearest_error(computed, wanted):
    """max over ``wanted`` of the distance to the nearest computed value, relative to max(1, |w|)."""
    computed = np.asarray(computed)
    return max(np.min(np.abs(computed - w)) / max(1.0, abs(w)) for w in wanted)


def outside_disc(lam, gamma=GAMMA):
    lam = np.asarray(lam)
    return lam[np.abs(gamma * lam + 1.0) >= 0.1]


@pytest.mark.parametrize("B,T,omega,end", [(20.0, 1.0, 1.0, "pin"), (0.0, 0.0, 0.0, "pin"),
                                           (20.0, 0.0, 1.5, "slide")])
def test_damped_straight_rod_matches_the_reference(B, T, omega, end):
    """gamma = 0.05, NTST = 16, NCOL = 6: the ten eigenvalues (Im >= 0) nearest 0 outside
    the accumulation disc, against the Chebyshev reference (n = 48), 1e-8 relative, none
    extra. (Before the disc was left out, more than four eigenvalues near 3i did not
    converge: the cluster at -1/gamma.)"""
    sol = sp.straight_solution(B=B, T=T, omega=omega, damping=GAMMA)
    want = ref_straight.straight_rod_eigenvalues(B, T=T, omega=omega, gamma=GAMMA, count=10, end=end)
    got = sp.upper(sp.spectrum(sol, end, count=24, shift=3j).eigenvalues)
    assert nearest_error(got, want) < 1e-8
    assert nearest_error(want, got[np.abs(got) < 0.9 * np.abs(want[-1])]) < 1e-8


@pytest.mark.parametrize("omega", [-3.0, 0.0, 2.4282671517, 3.0])
@pytest.mark.parametrize("end", ["paper", "slide"])
def test_damped_b1_twelve_and_more_converge(omega, end):
    """b1 at B = 35, gamma = 0.05 (exact helix, NTST = 16, NCOL = 6): 12 and 28 eigenvalues
    converge, to rounding-level backward errors; the 28 hold b1's four underdamped pairs
    and none lies in the accumulation disc."""
    sol = sp.helix_solution(1, 35.0, omega=omega, damping=GAMMA)
    for count in (12, 28):
        s = sp.spectrum(sol, end, count=count, shift=SHIFT)
        assert len(s) == count and np.max(s.backward) < 1e-13
        assert np.all(np.abs(GAMMA * s.eigenvalues + 1.0) >= 0.1)
    cplx = s.eigenvalues[s.eigenvalues.imag > 1e-6]
    assert cplx.size == 4, cplx


def test_damped_b1_is_stable_at_omega0():
    """Section 6.2: with damping b1 at B = 35, omega = 0 is stable: every one of the 28
    eigenvalues nearest 0 has Re lam < 0 (paper's conditions and sliding end)."""
    sol = sp.helix_solution(1, 35.0, damping=GAMMA)
    for end in ("paper", "slide"):
        lam = sp.spectrum(sol, end, count=28, shift=SHIFT).eigenvalues
        lam = lam[np.abs(lam) > 1e-6]   # the sliding end's rigid translation: lam = 0
        assert np.max(lam.real) < -0.1, (end, lam)


@pytest.mark.parametrize("omega", [0.5, 2.0, -2.5])
def test_undamped_gyroscopic_spectrum_is_symmetric(omega):
    """gamma = 0, omega != 0, sliding end (LINBC = 2) on b1: the problem is gyroscopic and
    conservative, so its spectrum is symmetric about the imaginary axis (lam -> -conj lam).
    The 16 nearest a shift on the axis form a symmetric set (ties at the edge aside)."""
    sol = sp.helix_solution(1, 35.0, omega=omega)
    s = sp.spectrum(sol, "slide", count=16, shift=3j)
    lam = s.eigenvalues
    inner = lam[np.abs(lam - 3j) < 0.95 * np.max(np.abs(lam - 3j))]
    assert inner.size >= 10
    for z in inner:
        assert np.min(np.abs(lam + np.conj(z))) < 1e-8 * max(1.0, abs(z)), z


@pytest.mark.slow   # dense QZ of the 1176-order companion pencil: ~1 min on a loaded machine
@pytest.mark.parametrize("omega", [0.0, 2.4282671517])
def test_damped_b1_arnoldi_matches_dense_qz(omega):
    """b1 at B = 35, gamma = 0.05, NTST = 8, NCOL = 6: the 24 eigenvalues nearest the shift
    (outside the disc) from Arnoldi + Newton and from the dense QZ of the same pencil
    agree to 1e-10 relative, both ways."""
    sol = sp.helix_solution(1, 35.0, 8, 6, omega=omega, damping=GAMMA)
    arn = sp.spectrum(sol, "paper", count=24, shift=SHIFT).eigenvalues
    qz = sp.spectrum(sol, "paper", count=24, shift=SHIFT, method="dense").eigenvalues
    assert nearest_error(arn, qz) < 1e-10 and nearest_error(qz, arn) < 1e-10
    assert np.all(np.abs(GAMMA * qz + 1.0) >= 0.1)
