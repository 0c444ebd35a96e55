"""Hamiltonian-Hopf loci of b1 in (R, B), omega = gamma = 0 (paper Fig. 20; coathanger.rod.hh_loci).

Every check is against something computed another way:

* the ends: on the pitchfork curve B = pi^3 sqrt(R) of (char_coat), to 1e-6
  (not imposed: extrapolated from the locus);
* at R = 0.55 the loci pass through the HH points located by a secant on the
  direct spectrum of b1 (tests/stability_points.py: D = (lam_a^2 - lam_b^2)^2,
  the base state continued to each B), to 1e-6: the ones a locus reaches
  from another HH point above all;
* along a locus, the direct spectrum of its base state (the first 18
  components, as a ``rod`` solution) has two eigenvalues at i lam_i;
* rod_eig30q (quadratic measure) and rod_eig30 (the homotopy's linear one)
  have the same folds where both work.

The loci take minutes (four HH points, each from the homotopy; the 60-dim
fold system): the module's tests are slow.
"""

import warnings

import numpy as np
import pytest

import stability_points as sp
from coathanger.rod import hh_loci

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def hh_points():
    """The four LPs of rod_eig30 (the linear measure) at R = 0.55 (hh_loci.SEEDS)."""
    from coathanger.rod.eigen_homotopy import rod_homotopy
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        B1, bases = hh_loci.b1_solutions(hh_loci.R_PAPER, [s.B for s in hh_loci.SEEDS])
        h = rod_homotopy()
        return [hh_loci.hh_point(h, base, seed, B1 + 1e-4, system=hh_loci.LINEAR)[0]
                for seed, base in zip(hh_loci.SEEDS, bases)]


@pytest.fixture(scope="module")
def loci():
    """All loci through the four HH points at R = 0.55, on rod_eig30q (the scene's run)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return hh_loci.compute_loci(hh_loci.R_PAPER, system=hh_loci.QUADRATIC)


def by_name(loci, name):
    (lo,) = [lo for lo in loci["loci"] if lo.name == name]
    return lo


def direct_hh_points(R):
    """The HH points of b1 at R from the direct spectrum: secants on D (fig18's method)."""
    B1, sols = sp.b1_branch(R, 57.0)
    out = []
    for B_a, B_b, centre in ((23.15, 23.17, 2.0j), (23.28, 23.29, 62.9j),
                             (23.66, 23.65, 63.2j), (54.8, 54.75, 6.2j)):
        base = min(sols, key=lambda s: abs(s.par[0] - B_a))

        def D(B, base=base, centre=centre):
            s = sp.solution_at_B(base, B)
            return sp.collision_function(sp.spectrum(s, count=16, shift=centre).eigenvalues, centre)
        out.append(sp.secant(D, B_a, B_b, tol=1e-10))
    return out


@pytest.fixture(scope="module")
def direct():
    """The four HH points at R = 0.55 from the direct spectrum, in B order."""
    return direct_hh_points(hh_loci.R_PAPER)


def test_the_hh_points_at_R_055_are_the_direct_spectrums(hh_points, direct):
    """The folds of lam_i (the loci's start points at R = 0.55) at the HH
    points of the direct spectrum (an independent discretisation and
    location), to 1e-6 relative (observed ~1e-11)."""
    got = sorted(float(lp.par[0]) for lp in hh_points)       # SEEDS are not in B order
    for B, want in zip(got, sorted(direct)):
        assert B == pytest.approx(want, rel=1e-6)
    assert all(lp.ty_name == "LP" and lp.parameter("R") == hh_loci.R_PAPER for lp in hh_points)


def test_two_loci_each_through_two_hh_points(loci, direct):
    """H12 from 23.19 passes R = 0.55 again at 54.69, H56 from 23.30 at 23.65
    (each to 1e-6 of the direct spectrum's HH point, computed independently):
    two curves, not four. On rod_eig30 H12 stops before (the measure's zero)."""
    assert [lo.name for lo in loci["loci"]] == ["H12", "H56"]
    for lo, (start, other) in zip(loci["loci"], ((direct[0], direct[3]), (direct[1], direct[2]))):
        assert lo.seeds[0][1] == pytest.approx(start, rel=1e-6)
        assert len(lo.seeds) == 2 and lo.seeds[1][1] == pytest.approx(other, rel=1e-6)
        crossed = [B for R, B, _ in lo.crossings]
        assert any(B == pytest.approx(other, rel=1e-6) for B in crossed), (lo.name, crossed)


def test_every_pitchfork_end_is_on_the_pitchfork(loci):
    """H12's first end (the pair at lam -> 0) and H56's two ends (the pair at
    lam_i -> 61.61: b1's amplitude -> 0 at a finite frequency) lie on
    B = pi^3 sqrt(R) to 1e-6, their extrapolation errors below that; H56's two
    ends are one point (its two arcs meet there)."""
    h12, h56 = by_name(loci, "H12"), by_name(loci, "H56")
    assert len(h12.ends) == 1 and len(h56.ends) == 2
    for lo in (h12, h56):
        for (R, B), e in zip(lo.ends, lo.end_details):
            assert B / hh_loci.pitchfork_B(R) - 1 == pytest.approx(0.0, abs=1e-6), (lo.name, R, B)
            assert e["R_error"] < 1e-5, e          # the extrapolation error estimate
    assert h12.end_details[0]["approach"] == "lam_i" and h12.ends[0][0] < hh_loci.R_PAPER
    assert abs(h12.end_details[0]["amplitude"]) < 1e-3 * max(p[3] for p in h12.end_details[0]["pins"])
    (R1, B1), (R2, B2) = h56.ends
    assert R1 == pytest.approx(R2, abs=1e-6) and B1 == pytest.approx(B2, rel=1e-6)


def test_h56_meets_the_pitchfork_at_the_first_torsion_frequency(loci):
    """At H56's end the pair's lam_i (extrapolated like R and B) is the straight
    rod's first torsional frequency pi sqrt(Gamma / (2 P)) (rod.exact, Section
    5.2: independent of R and B), to 1e-6 relative: there the torsion mode
    meets a bending mode on the straight rod at the pitchfork."""
    from coathanger.rod import exact
    mu = float(exact.torsion_frequencies(1)[0])
    for e in by_name(loci, "H56").end_details:
        assert e["lam_i"] == pytest.approx(mu, rel=1e-6), e


def test_h12_second_end_is_the_origin(loci):
    """H12's other end: R -> 0 with lam_i -> 0 and b1's amplitude growing like
    1/sqrt(R), along B ~ c pi^3 sqrt(R) with c = 1.354 != 1 (the fits at R = 0
    of the pins' ratios): it runs into (0, 0), where the pitchfork curve
    ends too, not onto the pitchfork at a finite R."""
    (stop,) = by_name(loci, "H12").stops
    assert stop["kind"] == "origin" and stop["R_fit"] < 1e-6
    pins = stop["pins"]
    assert pins[-1][1] < 1e-3 and pins[-1][2] / hh_loci.pitchfork_B(pins[-1][1]) > 1.3
    assert stop["B_over_pitchfork_at_R0"] == pytest.approx(1.354, abs=2e-3)
    assert stop["lam_i_over_sqrtR_at_R0"] > 8 and stop["amplitude_sqrtR_at_R0"] > 0.3


def test_the_quadratic_measure_has_the_linear_ones_folds(hh_points, loci):
    """The HH points at R = 0.55 as LPs of rod_eig30 (the homotopy's measure)
    and of rod_eig30q (its solution rescaled, the LP located again): the
    same B and lam_i to 1e-9."""
    for lin, q in zip(hh_points, loci["hh_points"]):
        assert q["B"] == pytest.approx(float(lin.par[0]), rel=1e-9)
        assert q["lam_i"] == pytest.approx(lin.parameter("lam_i"), rel=1e-9)


def test_the_base_state_has_a_double_imaginary_eigenvalue_along_the_loci(loci):
    """Points of H12 (one beyond the point where rod_eig30's measure is 0) and
    of H56: the two eigenvalues of the direct spectrum of its base state (the
    first 18 components, as a ``rod`` solution) nearest i lam_i are both at
    i lam_i (to the square-root sensitivity of a double eigenvalue: 1e-3
    relative)."""
    h12 = [s for s in by_name(loci, "H12").solutions if s.parameter("lam_i") > 0.6]
    h56 = by_name(loci, "H56").solutions
    beyond = [s for s in h12 if s.parameter("R") > 0.6 and s.parameter("B") > 53.0]
    assert beyond
    for s in (h12[0], h12[len(h12) // 2], beyond[0], h56[len(h56) // 3], h56[2 * len(h56) // 3]):
        base = sp._solution(s.t, np.asarray(s.u)[:, :18].copy(), np.asarray(s.par)[:10].copy(),
                            s.ntst, s.ncol)
        lam_i = float(s.parameter("lam_i"))
        # the shift beside i lam_i: at the double eigenvalue itself the operator is singular
        lam = sp.upper(sp.spectrum(base, count=16, shift=1j * lam_i * (1 + 1e-2)).eigenvalues)
        a, b = lam[np.argsort(np.abs(lam - 1j * lam_i))[:2]]
        for x in (a, b):
            assert abs(x - 1j * lam_i) < 1e-3 * lam_i, (s.par[5], s.par[0], lam_i, a, b)


def _count_below(seeds_and_points, name):
    for seed, lp in seeds_and_points:
        R, B, lam_i = lp.parameter("R"), lp.parameter("B"), lp.parameter("lam_i")
        _, sols = sp.b1_branch(R, B + 1.0)
        s = sp.solution_at_B(min(sols, key=lambda x: abs(x.par[0] - B)), B)
        lam = sp.upper(sp.spectrum(s, count=24, shift=0.05j).eigenvalues)
        below = int(np.sum((lam.imag > 1e-6) & (lam.imag < lam_i * (1 - 1e-3))))
        assert below == int(name[1]) - 1, (seed.name, seed.B, below, lam[:12])


def test_locus_names_count_the_eigenvalues_below_h12(hh_points):
    """H_ij: at each HH point of H12, i - 1 = 0 eigenvalues (Im > 0) lie below the colliding pair."""
    _count_below([(s, lp) for s, lp in zip(hh_loci.SEEDS, hh_points) if s.name == "H12"], "H12")


@pytest.mark.xfail(strict=True, reason="at 23.30 and 23.65 five eigenvalues (Im > 0) lie below the "
                   "pair near 63i (the quartet's 2.19i twice, 19.69i, 27.20i, 50.93i): by this count the "
                   "pair is the 6th and 7th, the paper's 'fifth and sixth' (H56) counts differently")
def test_locus_names_count_the_eigenvalues_below_h56(hh_points):
    """As above for the pair near 63i the paper calls the fifth and sixth."""
    _count_below([(s, lp) for s, lp in zip(hh_loci.SEEDS, hh_points) if s.name == "H56"], "H56")


def _measures_of_the_pair(sol, centre):
    """The two eigenvalues of b1's direct spectrum nearest ``centre`` and the
    measures nu = int exp(z)(x^t + y^t + alpha_3) ds (rod_eig30's normalisation,
    problems/rod_eigen.py) of their eigenfunctions, each scaled to largest entry 1."""
    spec = sp.spectrum(sol, count=8, shift=centre, eigenfunctions=True)
    names = list(spec.vnames)
    z_col = {v: k for k, v in sol.unames.items()}["z"] - 1
    z = np.interp(spec.t, np.asarray(sol.t), np.asarray(sol.u)[:, z_col])
    out = []
    for k in np.argsort(np.abs(spec.eigenvalues - centre))[:2]:
        v = spec.eigenfunctions[k]
        v = v / v[np.unravel_index(np.argmax(np.abs(v)), v.shape)]
        f = np.exp(z) * (v[:, names.index("xt")] + v[:, names.index("yt")] + v[:, names.index("alpha3")])
        out.append((spec.eigenvalues[k], complex(np.trapezoid(f, spec.t))))
    return out


def test_where_h12_stops_the_pair_is_simple_and_its_measure_crosses_0():
    """At (R, B) ~ (0.66222, 52.764), where the locus run on rod_eig30 (the
    linear measure) from (0.55, 23.19) stops, the direct spectrum has a simple HH (a quartet just below, two
    eigenvalues on the axis just above, nothing else within 10 of 6.3i) whose
    two axis eigenfunctions have measures of opposite sign (merging: 0 at the
    HH point), while at both HH points at R = 0.55 the pair's measures have one
    sign, opposite at the two: so the locus joining them meets nu = 0."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _, (below, above) = hh_loci.b1_solutions(0.66222, [52.70, 52.83])
        _, (s1, s2) = hh_loci.b1_solutions(hh_loci.R_PAPER, [23.18, 54.75])
    lam = sp.spectrum(below, count=12, shift=6.3j).eigenvalues
    near = lam[np.abs(lam - 6.3j) < 10]
    assert len(near) == 2 and np.all(np.abs(near.real) > 1e-3), near        # a quartet's upper half
    (a, nu_a), (b, nu_b) = _measures_of_the_pair(above, 6.3j)
    assert abs(a.real) < 1e-8 and abs(b.real) < 1e-8 and abs(a - b) > 1e-3, (a, b)
    assert nu_a.real * nu_b.real < 0 and max(abs(nu_a), abs(nu_b)) < 1e-2, (nu_a, nu_b)
    start = [nu.real for _, nu in _measures_of_the_pair(s1, 2.0j)]
    reverse = [nu.real for _, nu in _measures_of_the_pair(s2, 6.2j)]
    assert start[0] * start[1] > 0 and reverse[0] * reverse[1] > 0 and start[0] * reverse[0] < 0


def test_the_R_B_chart_boundary_lies_on_the_continued_loci(loci, tmp_path):
    """Issue 9 item 5 on the scenes' own data: the loci as fig20 writes them, read back by
    the chart scene on its default grid (b1 continued per R, the direct spectrum at each
    cell): every stable/unstable change lies on a continued locus within one grid spacing;
    the same loci moved by 0.2 in R are refused (the check can fail)."""
    import json
    from coathanger.rod import charts
    from coathanger.scenes import chart_R_B
    path = tmp_path / "fig20.json"
    path.write_text(json.dumps({"loci": [lo.as_json() for lo in loci["loci"]]}))   # as fig20 writes it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = chart_R_B.compute({"loci": str(path), "executor": "serial"})
    report = out["check"]
    assert out["chart"]["failures"] == []
    assert report["ok"], report["unexplained"]
    assert {c["axis"] for c in report["changes"]} == {"x", "y"} and len(report["changes"]) >= 4
    moved = [{**c, "x": [r + 0.2 for r in c["x"]]} for c in charts.read_loci(path, "R_B")]
    assert not charts.check_boundary(out["chart"], moved)["ok"]
