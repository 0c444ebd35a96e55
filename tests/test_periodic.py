"""Periodic orbits (IPS=2): the periodic BVP the engine builds from a problem's
own f, the start at a Hopf point of an IPS=1 run, and the Floquet multipliers.

Checks, each independent of the engine:
* the Hopf normal form x' = mu x - w y - x r^2, y' = w x + mu y - y r^2, whose
  orbits are the circles r = sqrt(mu) with period 2 pi / w exactly and the
  nontrivial multiplier exp(-2 mu T) (the radial rate d/dr (mu r - r^3) = -2 mu);
  the errors shrink with NTST at the collocation order 2 NCOL;
* AUTO's demo ``ab`` (c.ab.3, AUTO's own constants file for its cycles): the
  trivial multiplier is 1 to the discretisation error, and the product of the
  multipliers is Liouville's exp(T int_0^1 div f dt), the integral computed
  here from the orbit's node values, while the other multiplier grows to 1e9.
"""

from pathlib import Path

import numpy as np
import pytest

import coathanger as ch
from coathanger.autofiles import read_diagram, save
from coathanger.constants import ConstantsError
from coathanger.results import newton_cotes_weights, ty_name
from coathanger.symbolic import Model

DEMOS = Path(__file__).resolve().parents[1] / "demos"
OMEGA = 2.0
MU = 0.5          # the orbit checked: a UZ point of PAR(1)
EPS = np.finfo(float).eps


def hopf_normal_form():
    return Model("hopf_nf", unames=["x", "y"], parnames=["mu", "omega"],
                 f=lambda u, p: [p.mu * u.x - p.omega * u.y - u.x * (u.x ** 2 + u.y ** 2),
                                 p.omega * u.x + p.mu * u.y - u.y * (u.x ** 2 + u.y ** 2)],
                 start=[0, 0], defaults={"mu": -0.5, "omega": OMEGA},
                 doc="the Hopf normal form (supercritical)")


@pytest.fixture(scope="module")
def nf_hb():
    eq = ch.run(hopf_normal_form(), IPS=1, ICP=["mu"], DS=0.05, DSMAX=0.1, NMX=40,
                UZSTOP={"mu": 0.5}, ISP=1, EPSS=1e-8)
    return eq("HB")[0]


def nf_orbit(hb, ntst, ncol):
    """The IPS=2 family from the normal form's HB up to mu = MU (a UZ point
    there, pinned): (branch, the UZ solution, its multipliers)."""
    r = ch.run(hb, IPS=2, ICP=["mu", 11], NTST=ntst, NCOL=ncol, IAD=0, DS=0.05, DSMAX=0.2,
               NMX=100, THL={11: 0.0}, EPSL=1e-12, EPSU=1e-12, UZSTOP={"mu": MU})
    b = r.branches[0]
    s = r("UZ")[0]
    row = int(np.flatnonzero(b.lab == s.label)[0])
    return b, s, b.multipliers[row]


def nf_errors(hb, ntst, ncol):
    """(period, radius at the mesh points, nontrivial multiplier) errors at mu = MU."""
    _, s, mult = nf_orbit(hb, ntst, ncol)
    assert s.par[0] == pytest.approx(MU, abs=1e-12)
    period = 2 * np.pi / OMEGA
    mesh_points = s.u[::s.ncol]
    radius = np.sqrt((mesh_points ** 2).sum(axis=1))
    return (abs(s.par[10] - period), abs(radius - np.sqrt(MU)).max(),
            abs(mult[1] - np.exp(-2 * MU * period)))


def test_normal_form_hb_and_the_start(nf_hb):
    """The HB at mu = 0; the cycles start there with period 2 pi / w."""
    assert nf_hb.ty_name == "HB" and abs(nf_hb.par[0]) < 1e-8
    b, s, _ = nf_orbit(nf_hb, 8, 4)
    assert b.ty[0] == 0 and b.lab[0] == 0          # AUTO: a restart's first point is not labelled
    np.testing.assert_allclose(b["PERIOD"][0], 2 * np.pi / OMEGA, rtol=1e-13)
    np.testing.assert_allclose(b.u0[0], nf_hb.u[0], atol=0)   # the stationary orbit at the HB
    assert b.number == nf_hb.label          # AUTO's branch number from an HB
    assert s.ips == 2 and s.npar >= 11


@pytest.mark.parametrize("ncol", [2, 3])
def test_normal_form_orders_in_ntst(nf_hb, ncol):
    """Period and radius converge at the order 2 NCOL of the mesh points, the
    nontrivial multiplier at least that fast (each halving of h divides its
    error by at least 2^(2 NCOL) / 4)."""
    errs = np.array([nf_errors(nf_hb, ntst, ncol) for ntst in (8, 16, 32)])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(orders[:, :2] > 2 * ncol - 0.3) and np.all(orders[:, :2] < 2 * ncol + 0.5), orders
    assert np.all(errs[:-1, 2] / errs[1:, 2] > 2 ** (2 * ncol) / 4), errs[:, 2]


def test_normal_form_multipliers_and_stability(nf_hb):
    """At NCOL = 4, NTST = 16 the multiplier is exp(-2 mu T) to the error the
    order predicts from NTST = 8; the trivial multiplier is 1 to roundoff (the
    rotation symmetry keeps the discrete orbit's phase shifts collocation
    solutions: N pivots' rounding); every orbit is stable (PT < 0). The first
    point, the stationary orbit at the HB, has no multipliers and no
    stability (PT > 0), as in AUTO."""
    e8 = nf_errors(nf_hb, 8, 4)
    e16 = nf_errors(nf_hb, 16, 4)
    assert e16[2] <= 4 * e8[2] / 2 ** 8
    assert e16[2] < 1e-10
    b, _, _ = nf_orbit(nf_hb, 16, 4)
    mult = b.multipliers
    assert mult.shape == (len(b), 2)
    assert np.all(abs(mult[1:, 0] - 1) <= 10 * 16 * 2 * EPS)
    assert np.all(np.isnan(mult[0])) and b.pt[0] > 0
    assert np.all(b.pt[1:] < 0)
    # the nontrivial multiplier along the family: exp(-2 mu T) at each point
    mu, period = b.par[:, 0], b["PERIOD"]
    np.testing.assert_allclose(mult[1:, 1].real, np.exp(-2 * mu[1:] * period[1:]), rtol=0, atol=1e-9)


def test_restart_from_a_periodic_orbit(nf_hb):
    """IRS = a cycle's label (IPS = 2 inherited): the family goes on from it,
    on the circles r = sqrt(mu), with labels after the run's."""
    r = ch.run(nf_hb, IPS=2, ICP=["mu", 11], NTST=16, NCOL=4, IAD=0, DS=0.05, DSMAX=0.2, NMX=100,
               THL={11: 0.0}, EPSL=1e-12, EPSU=1e-12, UZSTOP={"mu": MU})
    uz = r("UZ")[0]
    more = ch.run(uz, NMX=6, UZSTOP={})
    b = more.branches[0]
    assert b.number == r.branches[0].number and b.ty[0] == 0
    assert b.par[-1, 0] > MU + 0.1
    s = more.solutions[-1]
    assert s.label > uz.label and s.ips == 2
    radius = np.sqrt((s.u[::s.ncol] ** 2).sum(axis=1))
    np.testing.assert_allclose(radius, np.sqrt(s.par[0]), rtol=0, atol=1e-9)
    np.testing.assert_allclose(s.par[10], 2 * np.pi / OMEGA, rtol=1e-10)


def saddle_model():
    """The normal form's cycle beside a saddle z' = k w, w' = k z (its
    directions z = +-w): the multipliers 1, exp(-2 mu T), exp(+-k T), with
    k T = 23 about 1e+-10, the monodromy's entries ~1e10."""
    return Model("cycle_saddle", unames=["x", "y", "z", "w"], parnames=["mu", "omega", "k"],
                 f=lambda u, p: _planar(u, p) + [p.k * u.w, p.k * u.z],
                 start=[0, 0, 0, 0], defaults={"mu": -0.5, "omega": OMEGA, "k": 23 * OMEGA / (2 * np.pi)})


def gauss_stability_function(ncol, z):
    """exp(z)'s diagonal Pade approximant of degree ncol: the map of one
    interval of Gauss collocation (Gauss-Legendre Runge-Kutta) for v' = a v."""
    from math import factorial
    n = ncol
    c = [factorial(2 * n - k) * factorial(n) / (factorial(2 * n) * factorial(k) * factorial(n - k))
         for k in range(n + 1)]
    return sum(ck * z ** k for k, ck in enumerate(c)) / sum(ck * (-z) ** k for k, ck in enumerate(c))


def test_multipliers_spanning_1e_pm10_to_full_relative_accuracy(nf_hb):
    """On a uniform mesh the collocated saddle's multipliers are exactly
    R(k T / NTST)^NTST (R Gauss collocation's stability function; T the
    computed period): the engine's are those to 1e-12 relative, the one near
    1e-10 as the one near 1e10 (eigenvalues of the formed product would have
    the small one only to roundoff of its entries, ~eps 1e10 = 1e-6)."""
    eq = ch.run(saddle_model(), IPS=1, ICP=["mu"], DS=0.05, DSMAX=0.1, NMX=40, UZSTOP={"mu": 0.2},
                ISP=1, EPSS=1e-8)
    r = ch.run(eq("HB")[0], IPS=2, ICP=["mu", 11], NTST=16, NCOL=4, IAD=0, DS=0.05, DSMAX=0.2, NMX=100,
               THL={11: 0.0}, EPSL=1e-12, EPSU=1e-12, UZSTOP={"mu": MU})
    b = r.branches[0]
    s = r("UZ")[0]
    mult = b.multipliers[int(np.flatnonzero(b.lab == s.label)[0])]
    k, period = s.par[2], s.par[10]
    big, small = (gauss_stability_function(4, z * k * period / 16) ** 16 for z in (1, -1))
    assert big > 1e9 and small < 1e-9
    got = sorted(mult.real, key=abs)
    np.testing.assert_allclose(got[0], small, rtol=1e-12)
    np.testing.assert_allclose(got[-1], big, rtol=1e-12)
    np.testing.assert_allclose(abs(mult.imag), 0, atol=0)
    assert abs(mult[0] - 1) < 1e-13


# ----------------------------------------------------------------- demo ab

@pytest.fixture(scope="module")
def ab_hb():
    start = ch.run("ab", c=str(DEMOS / "c.ab.1"))
    return ch.run(start.solutions[5], c=str(DEMOS / "c.ab.2"))("HB")[0]


def ab_cycles(hb, ntst):
    """c.ab.3 (AUTO's file, NTST overridden) from the HB to the period 30."""
    return ch.run(hb, c=str(DEMOS / "c.ab.3"), NTST=ntst, NMX=200, UZR={11: [15.0]},
                  UZSTOP={11: 30.0})


def liouville_log(sol):
    """T int_0^1 div f(u(t)) dt for ab, by the node (Newton-Cotes) quadrature
    of the orbit's node values: log |mu_1 mu_2| of the exact orbit."""
    da, b, beta = sol.par[:3]
    u1, u2 = sol.u[:, 0], sol.u[:, 1]
    div = (-1 - da * np.exp(u2)) + (-1 + da * b * (1 - u1) * np.exp(u2) - beta)
    w, k, t = newton_cotes_weights(sol.ncol), sol.ncol, sol.mesh
    return sol.par[10] * sum((t[j + 1] - t[j]) * np.dot(w, div[j * k:(j + 1) * k + 1])
                             for j in range(sol.ntst))


def ab_checks(diagram):
    b = diagram.branches[0]
    out = []
    for s in diagram("UZ"):
        m = b.multipliers[int(np.flatnonzero(b.lab == s.label)[0])]
        out.append((s.par[10], abs(m[0] - 1), abs(np.log(abs(m[0] * m[1])) - liouville_log(s)), abs(m[1])))
    return np.array(out)


def test_ab_cycles_trivial_multiplier_and_liouville(ab_hb):
    """From ab's HB (c.ab.3) to the period 30, where the other multiplier is
    ~4e9: the trivial multiplier is 1 and log|mu_1 mu_2| is Liouville's to the
    discretisation error, which falls at the order 2 NCOL = 8 from NTST 70
    (c.ab.3's) to 140 (at least 2^8 / 4 per halving of h). A product of the
    interval maps formed explicitly would leave the trivial multiplier with an
    error ~ eps * 4e9 * (non-normality), O(1) here."""
    coarse, fine = ab_checks(ab_cycles(ab_hb, 70)), ab_checks(ab_cycles(ab_hb, 140))
    np.testing.assert_allclose(coarse[:, 0], [15.0, 30.0], rtol=1e-12)
    assert fine[-1, 3] > 1e9
    assert np.all(fine[:, 1] < 1e-9) and np.all(fine[:, 2] < 1e-6), fine
    # at T = 30 the errors are well above roundoff: their convergence
    assert coarse[1, 1] / fine[1, 1] > 2 ** 8 / 4 and coarse[1, 2] / fine[1, 2] > 2 ** 8 / 4, (coarse, fine)


def test_ab_cycles_are_unstable_with_pt_sign(ab_hb):
    """ab's HB is subcritical here: its cycles are unstable (PT > 0), as a
    nontrivial multiplier outside the unit circle says."""
    b = ab_cycles(ab_hb, 70).branches[0]
    outside = abs(b.multipliers[:, 1]) > 1 + 1e-5
    assert outside[1:].all()
    np.testing.assert_array_equal(b.pt[1:] > 0, outside[1:])


def test_ab_files_have_the_period_and_multipliers(ab_hb, tmp_path):
    """The b-file's PERIOD column (AUTO's name for PAR(11)); the d-file's
    multipliers in AUTO's layout."""
    r = ab_cycles(ab_hb, 70)
    save(r, "ab", directory=tmp_path)
    back = read_diagram(tmp_path / "b.ab", tmp_path / "s.ab")
    b, b0 = back.branches[0], r.branches[0]
    np.testing.assert_allclose(b["PERIOD"], b0["PERIOD"], rtol=1e-9)
    text = (tmp_path / "d.ab").read_text()
    assert "Multipliers:     Stable:" in text
    mult = b0.multipliers[-1]
    line = [ln for ln in text.splitlines() if f"{abs(b0.pt[-1]):6d}" in ln[:10] and "Multiplier  2" in ln][-1]
    assert float(line.split()[-1]) == pytest.approx(abs(mult[1]), rel=1e-4)


# ------------------------------------------------- PD and TR of cycles

def _planar(u, p):
    r2 = u.x ** 2 + u.y ** 2
    return [p.mu * u.x - p.omega * u.y - u.x * r2, p.omega * u.x + p.mu * u.y - u.y * r2]


def twisted_model():
    """The normal form's cycle with a plane (z, w) that turns half a
    revolution per cycle: in the frame turning at w/2 its linearisation is
    diag(nu + r, nu - r), so the multipliers are 1, exp(-2 mu T) and
    -exp((nu +- sqrt(mu)) T): a period doubling where sqrt(mu) = -nu."""
    return Model("pd_twist", unames=["x", "y", "z", "w"], parnames=["mu", "omega", "nu"],
                 f=lambda u, p: _planar(u, p) + [
                     p.nu * u.z + (u.x * u.z + u.y * u.w) - p.omega / 2 * u.w,
                     p.nu * u.w + (u.y * u.z - u.x * u.w) + p.omega / 2 * u.z],
                 start=[0, 0, 0, 0], defaults={"mu": -0.5, "omega": OMEGA, "nu": -0.6})


def focus_model():
    """The normal form's cycle beside a linear focus (z, w) with the rate
    mu - nu and the frequency w2: multipliers exp((mu - nu +- i w2) T), a
    torus bifurcation at mu = nu."""
    return Model("tr_focus", unames=["x", "y", "z", "w"], parnames=["mu", "omega", "nu", "w2"],
                 f=lambda u, p: _planar(u, p) + [(p.mu - p.nu) * u.z - p.w2 * u.w,
                                                 p.w2 * u.z + (p.mu - p.nu) * u.w],
                 start=[0, 0, 0, 0], defaults={"mu": -0.5, "omega": OMEGA, "nu": 0.3, "w2": 1.3})


def cycles_with_events(model):
    eq = ch.run(model, IPS=1, ICP=["mu"], DS=0.05, DSMAX=0.1, NMX=40, UZSTOP={"mu": 0.2}, ISP=1,
                EPSS=1e-8)
    return ch.run(eq("HB")[0], IPS=2, ICP=["mu", 11], NTST=10, NCOL=4, IAD=0, DS=0.05, DSMAX=0.1,
                  NMX=200, THL={11: 0.0}, UZSTOP={"mu": 0.6}, ISP=2, EPSS=1e-9, EPSL=1e-12,
                  EPSU=1e-12)


def test_period_doubling_located_where_a_multiplier_is_minus_one():
    r = cycles_with_events(twisted_model())
    b = r.branches[0]
    (pd,) = r("PD")
    mu, period = pd.par[0], 2 * np.pi / OMEGA
    assert mu == pytest.approx(0.36, abs=1e-9)
    want = [1, -1, np.exp(-2 * mu * period), -np.exp((-0.6 - np.sqrt(mu)) * period)]
    np.testing.assert_allclose(pd.multipliers, want, rtol=0, atol=1e-8)
    # stable before (PT < 0), one multiplier outside after
    k = int(np.flatnonzero(b.lab == pd.label)[0])
    assert np.all(b.pt[1:k] < 0) and np.all(b.pt[k + 1:] > 0)
    assert list(b.ty).count(7) == 1 and ty_name(7) == "PD" and 8 not in b.ty


def test_torus_bifurcation_located_where_a_pair_crosses_the_circle():
    r = cycles_with_events(focus_model())
    b = r.branches[0]
    (tr,) = r("TR")
    assert tr.par[0] == pytest.approx(0.3, abs=1e-9)
    period = 2 * np.pi / OMEGA
    pair = np.exp(1.3j * period)
    mult = tr.multipliers
    np.testing.assert_allclose(mult[0], 1, atol=1e-12)
    np.testing.assert_allclose(sorted(mult[1:3], key=np.imag), sorted([pair, pair.conjugate()], key=np.imag),
                               rtol=0, atol=1e-8)
    k = int(np.flatnonzero(b.lab == tr.label)[0])
    assert np.all(b.pt[1:k] < 0) and np.all(b.pt[k + 1:] > 0)
    assert list(b.ty).count(8) == 1 and ty_name(8) == "TR" and 7 not in b.ty


def bautin_model():
    """r' = r (mu + 2 r^2 - r^4), theta' = w: a subcritical HB at mu = 0 whose
    cycles r^2 = 1 - sqrt(1 + mu) fold at mu = -1, r = 1 (both multipliers 1
    there: the radial rate 4 r^2 (1 - r^2) vanishes) into the stable ones."""
    def f(u, p):
        r2 = u.x ** 2 + u.y ** 2
        g = p.mu + 2 * r2 - r2 ** 2
        return [u.x * g - p.omega * u.y, u.y * g + p.omega * u.x]
    return Model("bautin_nf", unames=["x", "y"], parnames=["mu", "omega"], f=f, start=[0, 0],
                 defaults={"mu": -0.5, "omega": OMEGA})


def test_fold_of_cycles_where_the_closed_form_has_it():
    """LP of cycles (the generic fold test) at mu = -1, r = 1, T = 2 pi / w;
    DS < 0 from the HB, with the BP test on (ISP = 2): no spurious BP (the
    phase row keeps its orientation from the start on)."""
    eq = ch.run(bautin_model(), IPS=1, ICP=["mu"], DS=0.05, DSMAX=0.1, NMX=40, UZSTOP={"mu": 0.5},
                ISP=1, EPSS=1e-8)
    r = ch.run(eq("HB")[0], IPS=2, ICP=["mu", 11], NTST=20, NCOL=4, IAD=0, DS=-0.02, DSMAX=0.1,
               NMX=300, THL={11: 0.0}, UZSTOP={"mu": 0.5}, ILP=1, ISP=2, EPSS=1e-9, EPSL=1e-12,
               EPSU=1e-12)
    b = r.branches[0]
    assert [ty_name(t) for t in b.ty if t not in (0, 4)] == ["LP", "UZ"]
    (lp,) = r("LP")
    assert lp.par[0] == pytest.approx(-1.0, abs=1e-12)
    np.testing.assert_allclose(np.sqrt((lp.u[::lp.ncol] ** 2).sum(axis=1)), 1.0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(lp.par[10], 2 * np.pi / OMEGA, rtol=1e-10)
    np.testing.assert_allclose(lp.multipliers, [1, 1], rtol=0, atol=1e-6)
    k = int(np.flatnonzero(b.lab == lp.label)[0])
    assert np.all(b.pt[1:k] > 0) and np.all(b.pt[k + 1:] < 0)


def test_isp1_computes_multipliers_without_pd_tr():
    """ISP = 1 (c.ab.3's): multipliers and stability, no PD/TR tests (AUTO's);
    ISP = 0: no multipliers either, the same branch."""
    eq = ch.run(twisted_model(), IPS=1, ICP=["mu"], DS=0.05, DSMAX=0.1, NMX=40, UZSTOP={"mu": 0.2},
                ISP=1, EPSS=1e-8)
    r = ch.run(eq("HB")[0], IPS=2, ICP=["mu", 11], NTST=10, NCOL=4, IAD=0, DS=0.05, DSMAX=0.1,
               NMX=200, THL={11: 0.0}, UZSTOP={"mu": 0.6}, ISP=1)
    b = r.branches[0]
    assert 7 not in b.ty and b.pt[-1] > 0 and b.pt[2] < 0
    # ISP = 0: none computed, no stability (PT > 0), as AUTO
    r0 = ch.run(eq("HB")[0], IPS=2, ICP=["mu", 11], NTST=10, NCOL=4, IAD=0, DS=0.05, DSMAX=0.1,
                NMX=200, THL={11: 0.0}, UZSTOP={"mu": 0.6}, ISP=0)
    b0 = r0.branches[0]
    assert np.all(b0.pt > 0) and np.all(np.isnan(b0.multipliers))
    np.testing.assert_allclose(b0.par, b.par, rtol=0, atol=1e-12)


@pytest.fixture(scope="module")
def auto_cycles(auto07p, tmp_path_factory):
    """AUTO-07p's ab.auto to its cycles (c.ab.3 from the first HB of the
    PAR(2) = 18 family, to the period 30), on the equations emitted from our model."""
    from coathanger.problems import get_model
    from coathanger.symbolic.auto07p import generate_auto07p
    root = tmp_path_factory.mktemp("auto_ab_cycles")
    (root / "ab.f90").write_text(generate_auto07p(get_model("ab")))
    for k in (1, 2, 3):
        (root / f"c.ab.{k}").write_text((DEMOS / f"c.ab.{k}").read_text())
    auto07p.run_script(root, "start = run(e='ab', c='ab.1')\n"
                             "fam = run(start()[5], c='ab.2')\n"
                             "save(run(fam('HB')[0], c='ab.3', UZR={11: [15.0]}, UZSTOP={11: 30.0}, "
                             "NMX=200), 'cyc')\n")
    return root


def _auto_multipliers(d_file, pt):
    """AUTO's printed multipliers of point pt (its d-file's last block for it)."""
    import re
    found = []
    for ln in d_file.read_text().splitlines():
        m = re.match(r"\s*-?\d+\s+(\d+)\s+Multiplier\s+(\d+)\s+(\S+)\s+(\S+)", ln)
        if m and int(m.group(1)) == pt:
            if int(m.group(2)) == 1:
                found = []
            found.append(complex(float(m.group(3)), float(m.group(4))))
    return np.array(found)


def test_ab_cycles_side_by_side_with_auto(ab_hb, auto_cycles):
    """The same labels, types and branch number (the HB's label, negative in
    the b-file) as AUTO-07p; PAR(1), MAX U at the UZ points to AUTO's location
    of the period (1.3e-6 off 15, 2.7e-4 off 30 with its EPSS): 1e-7, and MAX U
    (the largest node value: each run's adapted mesh puts its nodes elsewhere
    near the maximum) to 1e-5;
    the multipliers at the period 15 to AUTO's printed digits (5e-6 relative:
    its own error, ours is Liouville's to 3e-12 above). At the period 30 AUTO
    prints -1.48e9 for the multiplier that Liouville's formula puts at
    +3.6e9 (ours, to 5e-5): no comparison there."""
    a = read_diagram(auto_cycles / "b.cyc", auto_cycles / "s.cyc")
    ours = ab_cycles(ab_hb, 70)
    ba, bo = a.branches[0], ours.branches[0]
    assert ba.number == bo.number == ab_hb.label
    assert (auto_cycles / "b.cyc").read_text().splitlines()[-1].split()[0] == f"-{ab_hb.label}"
    assert [int(x) for x in ba.lab if x] == [int(x) for x in bo.lab if x]
    assert [ty_name(t) for t in ba.ty if t] == [ty_name(t) for t in bo.ty if t]
    for sa, so in zip(a("UZ"), ours("UZ")):
        ka = int(np.flatnonzero(ba.lab == sa.label)[0])
        ko = int(np.flatnonzero(bo.lab == so.label)[0])
        assert ba.pt[ka] > 0 and bo.pt[ko] > 0                  # unstable, both
        np.testing.assert_allclose(so.par[0], sa.par[0], rtol=0, atol=1e-7)
        np.testing.assert_allclose(bo.umax[ko], ba.umax[ka], rtol=0, atol=1e-5)
    s15 = a("UZ")[0]
    k = int(np.flatnonzero(ba.lab == s15.label)[0])
    want = _auto_multipliers(auto_cycles / "d.cyc", abs(int(ba.pt[k])))
    got = bo.multipliers[int(np.flatnonzero(bo.lab == ours("UZ")[0].label)[0])]
    np.testing.assert_allclose(got, want, rtol=5e-6)
    assert ba.pt[0] > 0 and bo.pt[0] > 0                         # the start: no stability


# ----------------------------------------------------------------- bad input

def test_ips2_needs_a_start(nf_hb):
    with pytest.raises(ConstantsError, match="IRS"):
        ch.run(hopf_normal_form(), IPS=2, ICP=["mu", 11])


def test_ips2_from_a_point_that_is_no_hb():
    eq = ch.run(hopf_normal_form(), IPS=1, ICP=["mu"], DS=0.05, DSMAX=0.1, NMX=10, NPR=3)
    regular = next(s for s in eq.solutions if s.ty_name != "HB")
    with pytest.raises(ch.RunError, match="Hopf point"):
        ch.run(regular, IPS=2, ICP=["mu", 11])


def test_ips2_of_a_bvp_is_refused():
    with pytest.raises(ConstantsError, match="IPS = 2 is not supported"):
        ch.run("bvp", c=str(DEMOS / "c.bvp"), IPS=2)


def test_ips2_with_a_period_not_positive(nf_hb):
    with pytest.raises(ConstantsError, match="period PAR\\(11\\)"):
        ch.run(nf_hb, IPS=2, ICP=["mu", 11], PAR={11: 0.0})


_AUTO_READ = """
    from auto import parseB, parseS
    b, s = sys.argv[1], sys.argv[2]
    br = parseB.parseBR(b)[0]
    sols = [{'IPS': x['IPS'], 'NTST': x['NTST'], 'LAB': x['LAB'],
             'PAR11': float(x.PAR.toarray()[10])} for x in parseS.parseS(s)]
    result({'names': list(br.coordnames), 'period': [float(v) for v in br['PERIOD']],
            'sols': sols})
"""


def test_ab_files_read_by_autos_parsers(ab_hb, tmp_path, auto07p_python):
    """AUTO-07p's own parseB/parseS read the periodic b- and s-files: the
    PERIOD column, IPS = 2, PAR(11) of each stored orbit."""
    r = ab_cycles(ab_hb, 70)
    save(r, "ab", directory=tmp_path)
    got = auto07p_python.run_python(_AUTO_READ, tmp_path / "b.ab", tmp_path / "s.ab")
    assert "PERIOD" in got["names"]
    np.testing.assert_allclose(got["period"], r.branches[0]["PERIOD"], rtol=1e-9)
    assert [s["IPS"] for s in got["sols"]] == [2] * len(r.solutions)
    assert [s["NTST"] for s in got["sols"]] == [70] * len(r.solutions)
    np.testing.assert_allclose([s["PAR11"] for s in got["sols"]], [s.par[10] for s in r.solutions],
                               rtol=1e-9)


def test_ips2_isw2_at_an_hb_is_refused(nf_hb):
    """ISW = 2 with IPS = 2 continues an LP, PD or TR of cycles (test_cycle_loci), not an HB."""
    with pytest.raises(ch.RunError, match=rf"not an HB \(label {nf_hb.label}\)"):
        ch.run(nf_hb, IPS=2, ICP=["mu", 11], ISW=2)


def test_engine_refuses_a_period_not_positive(nf_hb):
    """The engine's own guard (status INPUT, before anything is allocated)."""
    from coathanger import engine
    from coathanger.periodic import hopf_start
    prob = nf_hb.problem
    start = hopf_start(prob, nf_hb, 8, 4, 11)
    start.par[10] = -1.0
    settings = dict(NTST=8, NCOL=4, IAD=0, IPS=2, NMX=5, DS=0.05, DSMAX=0.1)
    _, _, status, message = engine.run_engine(prob, settings, [1, 11], start, engine.START_HOPF)
    assert status == engine.STATUS_INPUT and "period PAR(11)" in message



def test_restart_from_the_s_file(ab_hb, tmp_path):
    """A cycle read back from the s-file (IPS = 2 in its header, PAR(11) the
    period) restarts the family: its first point is the stored orbit."""
    r = ab_cycles(ab_hb, 70)
    save(r, "ab", directory=tmp_path)
    last = r.solutions[-1]
    more = ch.run("ab", c=str(DEMOS / "c.ab.3"), s=str(tmp_path / "s.ab"), IRS=last.label, NMX=5)
    b = more.branches[0]
    assert b.number == r.branches[0].number and more.solutions[-1].label == last.label + 1
    np.testing.assert_allclose(b["PERIOD"][0], last.par[10], rtol=1e-8)
    assert b["PERIOD"][-1] > last.par[10]
