"""Hamiltonian-Hopf loci of b1 in (R, B), omega = gamma = 0 (paper Fig. 20; coathanger.rod.hh_loci).

Every check is against something computed another way:

* the ends: on the pitchfork curve B = pi^3 sqrt(R) of (char_coat), to 1e-6;
* at R = 0.55 the loci pass through the HH points located by a secant on the
  direct spectrum of b1 (tests/stability_points.py: D = (lam_a^2 - lam_b^2)^2,
  the base state continued to each B), to 1e-6;
* along a locus, the direct spectrum of its base state (the first 18
  components, as a ``rod`` solution) has two eigenvalues at i lam_i.

The loci take minutes (four HH points, each from the homotopy; the 60-dim
fold system): the module's tests are slow.
"""

import math
import warnings

import numpy as np
import pytest

import stability_points as sp
from coathanger.rod import hh_loci

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def loci():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return hh_loci.compute_loci(hh_loci.R_PAPER)


def test_the_hh_points_at_R_055_are_folds_of_lam_i(loci):
    """The four LPs (H12 twice, H56 twice) at fig18's values (4-6 digits in docs/results.md)."""
    got = sorted(p["B"] for p in loci["hh_points"])
    assert got == pytest.approx([23.1889, 23.3016, 23.6476, 54.6904], abs=1e-4)


def test_every_locus_ends_on_the_pitchfork(loci):
    ends = [e for lo in loci["loci"] for e in lo.ends]
    assert len(ends) == 2 * len(loci["loci"]), [lo.ends for lo in loci["loci"]]
    for R, B in ends:
        assert B / hh_loci.pitchfork_B(R) - 1 == pytest.approx(0.0, abs=1e-6), (R, B)


def test_loci_pass_the_hh_points_of_the_direct_spectrum(loci):
    """Each HH point at R = 0.55 from the secant on the direct spectrum is a
    start or a crossing of R = 0.55 of a locus, to 1e-6 relative in B."""
    R = hh_loci.R_PAPER
    B1, sols = sp.b1_branch(R, 57.0)
    direct = []
    for B_a, B_b, centre in ((23.15, 23.17, 2.0j), (23.28, 23.29, 62.9j),
                             (23.66, 23.65, 63.2j), (54.8, 54.75, 6.2j)):
        base = min(sols, key=lambda s: abs(s.par[0] - B_a))

        def D(B, base=base, centre=centre):
            s = sp.solution_at_B(base, B)
            return sp.collision_function(sp.spectrum(s, count=16, shift=centre).eigenvalues, centre)
        direct.append(sp.secant(D, B_a, B_b, tol=1e-10))
    on_loci = [(b, lo.name) for lo in loci["loci"] for _, b in lo.seeds] + \
              [(b, lo.name) for lo in loci["loci"] for r, b, _ in lo.crossings if abs(r - R) < 1e-12]
    for B in direct:
        nearest = min(on_loci, key=lambda x: abs(x[0] - B))
        assert nearest[0] == pytest.approx(B, rel=1e-6), (B, on_loci)


def test_the_base_state_has_a_double_imaginary_eigenvalue_along_each_locus(loci):
    """Three points of each locus: the two eigenvalues of the direct spectrum
    nearest i lam_i are both at i lam_i (to the square-root sensitivity of a
    double eigenvalue: 1e-3 relative) and on the axis."""
    for lo in loci["loci"]:
        sols = lo.solutions
        for s in (sols[len(sols) // 4], sols[len(sols) // 2], sols[3 * len(sols) // 4]):
            base = sp._solution(s.t, np.asarray(s.u)[:, :18].copy(), np.asarray(s.par)[:10].copy(),
                                s.ntst, s.ncol)
            lam_i = float(s.parameter("lam_i"))
            lam = sp.upper(sp.spectrum(base, count=16, shift=1j * lam_i).eigenvalues)
            a, b = lam[np.argsort(np.abs(lam - 1j * lam_i))[:2]]
            for x in (a, b):
                assert abs(x - 1j * lam_i) < 1e-3 * lam_i, (lo.name, s.par[5], s.par[0], lam_i, a, b)


def test_locus_names_count_the_eigenvalues_below(loci):
    """H_ij: at the first HH point of each locus, i - 1 eigenvalues (Im > 0) lie
    below the colliding pair on the axis."""
    for lo in loci["loci"]:
        p = next(p for p in loci["hh_points"] if p["name"] == lo.name)
        R, B = p["R"], p["B"]
        B1, sols = sp.b1_branch(R, B + 1.0)
        s = sp.solution_at_B(min(sols, key=lambda x: abs(x.par[0] - B)), B)
        lam = sp.upper(sp.spectrum(s, count=24, shift=0.05j).eigenvalues)
        below = int(np.sum((lam.imag > 1e-6) & (lam.imag < p["lam_i"] * (1 - 1e-3))))
        i = int(lo.name[1])
        assert below == i - 1, (lo.name, below, lam[:12])
