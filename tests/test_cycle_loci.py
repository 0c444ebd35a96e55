"""Loci of folds (LP), period doublings (PD) and torus bifurcations (TR) of
periodic orbits in two parameters: ISW = 2 at such a point of an IPS = 2 run
(coathanger.cycle_loci, docs/loci.md "Loci of special points of cycles").

- tor (AUTO-07p's tor.auto, runs 4-6, with c.tor.4-6 unchanged): the TR
  locus in (PAR(1), PAR(2)) and the three-parameter run with the angle
  fixed, side by side with AUTO-07p's own runs, pinned at AUTO's points;
- the Bautin normal form, whose fold of cycles is mu = -beta^2 / 4 exactly;
- lor's PD locus in (r, b) against the independent shooting reference
  (tests/reference/periodic_shooting.py);
- ISW = 2 at a point of cycles that is none of LP, PD, TR.
"""

import copy
import warnings

import numpy as np
import pytest

import coathanger as ch
from coathanger.engine import STATUS_MX, STATUS_OK
from coathanger.runner import NoConvergenceWarning, RunError
from coathanger.symbolic import Model

from test_periodic_demos import (DEMOS, _auto_demo, _pd_test, _reference_zero, _tr_test,  # noqa: F401
                                 lor_dir, lor_orbit, tor_runs)


def _labelled(branch):
    from coathanger.results import ty_name
    return [(int(pt), ty_name(ty)) for pt, lab, ty in zip(branch.pt, branch.lab, branch.ty) if lab]


def _base(sol, ndim):
    """The orbit part of a locus point, as a solution of the base problem."""
    out = copy.copy(sol)
    out.u = np.asarray(sol.u)[:, :ndim]
    return out


@pytest.fixture(scope="module")
def tor_tr():
    return tor_runs()[4]("TR")[0]


@pytest.fixture(scope="module")
def tor_start(tor_tr):
    """tor.auto's fourth run, from c.tor.4 (its IRS = 15 is AUTO's label of
    TR1; ours is given as the solution)."""
    return ch.run(tor_tr, c=DEMOS / "c.tor.4")


@pytest.fixture(scope="module")
def auto_tor_loci(auto07p, tmp_path_factory):
    """AUTO-07p's tor.auto runs 1-6 with c.tor.1-6 (runs 5 and 6 from run
    4's EP, as tor.auto's run(r4, ...): c.tor.5's IRS = 23 is no label of
    this AUTO's run 4)."""
    from coathanger.autofiles import read_diagram
    root = tmp_path_factory.mktemp("auto_tor_loci")
    _auto_demo(auto07p, root, "tor", [f"c.tor.{k}" for k in range(1, 7)],
               "r1 = run(e='tor', c='tor.1')\n"
               "r2 = run(r1('HB1'), c='tor.2')\n"
               "r3 = run(r2('BP1'), c='tor.3')\n"
               "r4 = run(r3('TR1'), c='tor.4')\n"
               "r5 = run(r4('EP1'), c='tor.5')\n"
               "r6 = run(r4('EP1'), c='tor.6')\n"
               "l4 = run(r2('LP1'), ICP=[1, 2, 11], ISW=2)\n"
               "l5 = run(l4, NMX=40)\n"
               "save(r4, 'tor4')\nsave(r5, 'tor5')\nsave(r6, 'tor6')\nsave(l5, 'lp5')\n")
    return [read_diagram(root / f"b.{name}", root / f"s.{name}") for name in ("tor4", "tor5", "tor6", "lp5")]


def test_tor_start_run_as_autos(tor_tr, tor_start):
    """c.tor.4 at TR: AUTO's five steps generating the starting data, PAR(2)
    fixed, the eigenfunction's norm PAR(13) growing, ICP = [1, 11, 12, 13];
    the orbit stays the TR's (PAR(1), the period to the Newton tolerance)
    and PAR(12) is the angle of its multiplier e^{i theta}."""
    b = tor_start.branches[0]
    assert b.icp == [1, 11, 12, 13]
    assert _labelled(b) == [(5, "EP")]
    assert tor_start.solutions[-1].label == tor_tr.max_label + 1
    np.testing.assert_allclose(b.par[:, 0], tor_tr.par[0], rtol=1e-9)
    np.testing.assert_allclose(b.par[:, 1], tor_tr.par[1], rtol=0, atol=0)
    np.testing.assert_allclose(b.par[:, 10], tor_tr.par[10], rtol=1e-9)
    assert np.all(np.diff(b.par[:, 12]) > 0)
    mu = [m for m in tor_tr.multipliers if m.imag > 1e-6]
    theta = np.angle(min(mu, key=lambda m: abs(abs(m) - 1)))
    # the located TR has |mu| = 1 to EPSS: its angle to a few 1e-6
    np.testing.assert_allclose(b.par[:, 11], theta, atol=1e-5)


def test_tor_start_from_python_is_the_constants_files(tor_tr, tor_start):
    """ch.run(tr, ICP=[1, 2, 11], ISW=2, ...) with c.tor.4's values is the same run."""
    r = ch.run(tor_tr, ICP=[1, 2, 11], ISW=2, ILP=0, ISP=0, NPR=25, NMX=100, DS=0.05, DSMAX=0.1)
    np.testing.assert_array_equal(r.branches[0].par, tor_start.branches[0].par)


def test_tor_start_side_by_side_with_auto(tor_start, auto_tor_loci):
    """AUTO's run 4: the same points and types (five, EP last), PAR(1), the
    period and PAR(12) at AUTO's TR1 to 5e-6 (AUTO's and our TR are located
    to EPSS = 1e-5 of a step, as in test_periodic_demos)."""
    a4 = auto_tor_loci[0].branches[0]
    b = tor_start.branches[0]
    assert [ty for _, ty in _labelled(a4)] == [ty for _, ty in _labelled(b)] == ["EP"]
    assert len(a4) == len(b) == 5
    ep_a = auto_tor_loci[0].solutions[-1]
    ep = tor_start.solutions[-1]
    for k in (0, 1, 10, 11):
        np.testing.assert_allclose(ep.par[k], ep_a.par[k], rtol=5e-6)


def _pinned(run_kwargs, pins, key):
    with warnings.catch_warnings():
        # the TR locus ends where theta -> 0 (below): MX there
        warnings.simplefilter("ignore", NoConvergenceWarning)
        return ch.run(**run_kwargs, UZR={key: pins})


@pytest.mark.parametrize("side", ["up", "down"])
def test_tor_locus_side_by_side_with_auto(tor_start, auto_tor_loci, side):
    """c.tor.5 from run 4's EP: the TR locus in (PAR(1), PAR(2)), PAR(11)
    and PAR(12) free. AUTO's run goes up in PAR(2) to (-0.6, 0.6), a
    zero-Hopf point where the orbit shrinks to the equilibrium u = 0 (theta ->
    0 as the amplitude squared), passes through amplitude 0 onto the mirrored
    orbit and retraces the curve past the start to PAR(2) = 0.457. Ours
    is pinned (UZR on PAR(2)) at AUTO's points: up (DS as in c.tor.5) and
    down (DS < 0); there PAR(1) and the period agree with AUTO's to its
    printed digits (11: 5e-12 relative rounding; 1.4e-11 at most when
    written, the two meshes' collocation errors apart) to 3e-11. Ours
    stops (MX) at the end instead of passing it (c.tor.5's ITNW, NWTN: Newton
    does not converge across): within 1e-5 of (-0.6, 0.6) and theta < 1e-2."""
    a5 = auto_tor_loci[1].branches[0]
    start = tor_start.solutions[-1]
    ks = [4, 9, 14, 19, 23] if side == "up" else [84, 89, 94, 99]
    pins = [float(a5.par[k, 1]) for k in ks]
    kw = dict(source=start, c=DEMOS / "c.tor.5")
    if side == "down":
        kw["DS"] = -0.05
    r = _pinned(kw, pins, 2)
    b = r.branches[0]
    assert b.icp == [1, 2, 11, 12]
    for k, p2 in zip(ks, pins):
        hits = [s for s in r("UZ") if abs(s.par[1] - p2) < 1e-12]
        assert hits, (k, p2)
        s = hits[0]
        np.testing.assert_allclose(s.par[0], a5.par[k, 0], rtol=3e-11, atol=0)
        np.testing.assert_allclose(s.par[10], a5.par[k, 10], rtol=3e-11, atol=0)
    if side == "up":
        assert r.status == STATUS_MX
        end = b.par[-1]
        assert abs(end[0] + 0.6) < 1e-5 and abs(end[1] - 0.6) < 1e-5 and 0 < end[11] < 1e-2
    else:
        assert r.status == STATUS_OK and len(b) == 100


def test_tor_locus_passes_the_zero_hopf_point_as_autos(tor_start, auto_tor_loci):
    """c.tor.5 with full Newton (NWTN = ITNW = 7: with c.tor.5's NWTN = 3 the
    chord iterations diverge on the steps across, above): the TR locus passes
    the zero-Hopf point (-0.6, 0.6) as AUTO's does. The orbit shrinks to the
    equilibrium u = 0 and comes back mirrored (u(0) changes sign, tor's u ->
    -u), theta -> 0 there (as the amplitude squared; AUTO's stays positive,
    ours may continue with -theta, the same torus) and the run retraces the
    curve. Labels as AUTO's (NPR = 25: RG, RG, RG, then EP at NMX = 100; ours
    takes more, shorter steps across, so that its retrace reaches AUTO's last
    point later: NMX = 300 for the pins), and pinned at AUTO's points after
    its passage (UZR on PAR(2), the hits after ours) PAR(1) and the period
    agree with AUTO's to 3e-11 as before it, the orbits being those before
    the passage, mirrored."""
    from coathanger.results import auto_l2norm
    a5 = auto_tor_loci[1].branches[0]
    ka = int(np.argmax(a5.par[:, 1]))
    ks = [40, 60, 84, 99]
    assert all(k > ka for k in ks)
    pins = [float(a5.par[k, 1]) for k in ks]
    base = dict(source=tor_start.solutions[-1], c=DEMOS / "c.tor.5", NWTN=7)
    r = ch.run(**base)
    b = r.branches[0]
    assert r.status == STATUS_OK and len(b) == len(a5) == 100
    assert [ty for _, ty in _labelled(b)] == [ty for _, ty in _labelled(a5)] == ["RG", "RG", "RG", "EP"]
    k = int(np.argmax(b.par[:, 1]))
    assert abs(b.par[k, 0] + 0.6) < 1e-5 and abs(b.par[k, 1] - 0.6) < 1e-5
    # theta -> 0 there; beyond it either sign is the same torus (theta, w -> -theta, -w),
    # the two branches tangent at the point: AUTO's stays positive, ours may not
    assert np.min(np.abs(b.par[k - 1:k + 2, 11])) < 1e-4
    # ours spends more (shorter) steps across: its retrace reaches AUTO's last point later
    r = _pinned(dict(base, NMX=300), pins, 2)
    after = [s for s in r("UZ") if s.pt > k]
    before = [s for s in r("UZ") if s.pt <= k]
    for kk, p2 in zip(ks, pins):
        hits = [s for s in after if abs(s.par[1] - p2) < 1e-12]
        assert hits, (kk, p2)
        np.testing.assert_allclose(hits[0].par[0], a5.par[kk, 0], rtol=3e-11, atol=0)
        np.testing.assert_allclose(hits[0].par[10], a5.par[kk, 10], rtol=3e-11, atol=0)
        # the same orbit as before the passage (its L2 norm, to the two
        # meshes' collocation error), mirrored through the zero amplitude
        twin = [s for s in before if abs(s.par[1] - p2) < 1e-12]
        if twin:
            norms = [auto_l2norm(x.t, np.asarray(x.u)[:, :3], x.ncol) for x in (twin[0], hits[0])]
            np.testing.assert_allclose(norms[1], norms[0], rtol=1e-8)
            assert np.sign(np.asarray(twin[0].u)[0, 0]) == -np.sign(np.asarray(hits[0].u)[0, 0])


def test_tor_locus_orbits_have_the_torus_multiplier(tor_start):
    """Independent of both programs' collocation: at two points of the locus
    the shooting reference (8 segments, 1e-12) puts the TR (|mu| = 1) at the
    locus' PAR(1) to 1e-8 relative at fixed PAR(2), and its multiplier's
    angle is the locus' PAR(12) to 1e-7."""
    from reference import periodic_models as pm
    r = _pinned(dict(source=tor_start.solutions[-1], c=DEMOS / "c.tor.5", NMX=30), [0.55, 0.59], 2)
    for s in r("UZ"):
        base = _base(s, 3)
        p1, period, mu = _reference_zero(base, 8, pm.tor_f, pm.tor_jac, 6, _tr_test)
        np.testing.assert_allclose(s.par[0], p1, rtol=1e-8)
        np.testing.assert_allclose(s.par[10], period, rtol=1e-8)
        pair = [m for m in mu[1:] if m.imag > 1e-9]
        theta = np.angle(min(pair, key=lambda m: abs(abs(m) - 1)))
        np.testing.assert_allclose(s.par[11], theta, atol=1e-7)


def test_tor_three_parameters_with_the_angle_fixed(tor_start, auto_tor_loci):
    """c.tor.6 from run 4's EP: ICP = [1, 2, 3, 11], PAR(12) fixed at the
    start's angle, the period growing toward the homoclinic end (AUTO ends
    in MX at period 2017 before its UZSTOP 3000; ours reaches NMX = 100 at
    period ~1560). Pinned at AUTO's periods (UZR on PAR(11)), PAR(1..3) agree
    with AUTO's to 2e-10 relative (1.5e-10 at most, mostly 1e-11, when
    written) up to period 640."""
    a6 = auto_tor_loci[2].branches[0]
    ks = [5, 10, 15, 20, 30, 40]
    pins = [float(a6.par[k, 10]) for k in ks]
    r = _pinned(dict(source=tor_start.solutions[-1], c=DEMOS / "c.tor.6"), pins, 11)
    b = r.branches[0]
    assert b.icp == [1, 2, 3, 11]
    np.testing.assert_array_equal(b.par[:, 11], tor_start.solutions[-1].par[11])
    for k, period in zip(ks, pins):
        s = [x for x in r("UZ") if abs(x.par[10] - period) < 1e-9 * period]
        assert s, (k, period)
        np.testing.assert_allclose(s[0].par[:3], a6.par[k, :3], rtol=2e-10, atol=0)


def test_tor_fold_of_cycles_locus_side_by_side_with_auto(auto_tor_loci):
    """The first LP of tor's cycles (c.tor.2, label 7 in both programs)
    continued in (PAR(1), PAR(2)): ICP = [1, 2, 11], ISW = 2 (the start run:
    ICP = [1, 11, 14, 13], five points, EP), then the locus from its EP
    (NMX = 40), as AUTO's run(r2('LP1'), ICP=[1, 2, 11], ISW=2) and run(l4,
    NMX=40). Pinned at AUTO's points (UZR on PAR(2)) PAR(1) and the period agree
    with AUTO's to 3e-11 relative (9e-12 at most when written). Both runs
    report the locus' own fold in PAR(1) (AUTO's LP 16 at its point 26, ours
    at point 53 with smaller steps): PAR(1) to 1e-7 relative (2.4e-8 when
    written: stationary there), PAR(2) and the period to 1e-6 (1.4e-7; the
    location to EPSS of a step). That fold is a cusp of cycles (PAR(2) turns
    there too); with pins before it our run misses it or does not locate it
    (other step sequences: docs/loci.md), so the fold is checked unpinned."""
    a5 = auto_tor_loci[3].branches[0]
    lp = tor_runs()[3]("LP")[0]
    assert lp.label == 7
    start = ch.run(lp, ICP=[1, 2, 11], ISW=2)
    b = start.branches[0]
    assert b.icp == [1, 11, 14, 13] and _labelled(b) == [(5, "EP")]
    ks = [5, 10, 15, 20]
    r = ch.run(start, NMX=60, UZR={2: [float(a5.par[k, 1]) for k in ks]})
    assert r.branches[0].icp == [1, 2, 11, 14]
    for k in ks:
        hits = [x for x in r("UZ") if abs(x.par[1] - a5.par[k, 1]) < 1e-12]
        assert hits, k
        np.testing.assert_allclose(hits[0].par[0], a5.par[k, 0], rtol=3e-11, atol=0)
        np.testing.assert_allclose(hits[0].par[10], a5.par[k, 10], rtol=3e-11, atol=0)
    fold_a = [k for k in range(len(a5)) if a5.ty[k] % 10 == 5 and a5.lab[k]]
    assert len(fold_a) == 1
    r = ch.run(start, NMX=60)
    folds = r("LP")
    assert len(folds) == 1
    np.testing.assert_allclose(folds[0].par[0], a5.par[fold_a[0], 0], rtol=1e-7)
    np.testing.assert_allclose(folds[0].par[[1, 10]], a5.par[fold_a[0], [1, 10]], rtol=1e-6)


# ------------------------------------------------------------------ the fold of cycles, exactly

def bautin():
    """The Bautin normal form r' = r (mu + beta r^2 - r^4), theta' = 1 in
    Cartesian form. Cycles are circles of radius r with mu + beta r^2 - r^4
    = 0, period 2 pi; d mu / d(r^2) = 2 r^2 - beta = 0 at the fold: r^2 =
    beta / 2, mu = -beta^2 / 4 (beta > 0)."""
    def f(u, p):
        r2 = u.x ** 2 + u.y ** 2
        g = p.mu + p.beta * r2 - r2 ** 2
        return [u.x * g - u.y, u.y * g + u.x]
    return Model("bautin", unames=["x", "y"], parnames=["mu", "beta"], f=f, start=[0, 0],
                 defaults={"mu": -0.5, "beta": 1.0})


@pytest.fixture(scope="module")
def bautin_lp():
    m = bautin()
    hb = ch.run(m, IPS=1, ICP=[1], DS=0.01, DSMAX=0.1, NMX=100, RL1=0.2)("HB")[0]
    cycles = ch.run(hb, IPS=2, ICP=[1, 11], NTST=20, NCOL=4, DS=0.01, DSMAX=0.05, NMX=100, ISP=2,
                    THL={11: 0})
    return cycles("LP")[0]


def test_bautin_fold_of_cycles_is_mu_minus_beta_squared_over_4(bautin_lp):
    """ISW = 2 at the LP of cycles (mu = -1/4 at beta = 1), then the locus
    toward larger beta (1 to 4): at every point mu + beta^2/4 = 0, the
    period 2 pi and the orbit's mean square radius int (x^2 + y^2) dt =
    beta/2, to 1e-8 (the collocation of the circle: 4e-14, 3e-11 and 1e-9
    when written, with EPSL = EPSU = 1e-7). The fold's tangent dT / T,
    PAR(14), is 0 (the period is 2 pi on the whole family)."""
    from coathanger.results import auto_l2norm
    lp = bautin_lp
    assert abs(lp.par[0] + 0.25) < 1e-8
    start = ch.run(lp, ICP=[1, 2, 11], ISW=2)
    assert start.branches[0].icp == [1, 11, 14, 13]
    r = ch.run(start, NMX=40, DS=-0.05, DSMAX=0.2, UZSTOP={2: 4.0})
    b = r.branches[0]
    assert b.icp == [1, 2, 11, 14]
    mu, beta = b.par[:, 0], b.par[:, 1]
    assert beta[-1] == 4.0 and r.solutions[-1].ty_name == "UZ"
    assert np.max(np.abs(mu + beta ** 2 / 4)) < 1e-8
    assert np.max(np.abs(b.par[:, 10] - 2 * np.pi)) < 1e-8
    assert np.max(np.abs(b.par[:, 13])) < 1e-8
    for s in r.solutions:
        mean_r2 = auto_l2norm(s.t, np.asarray(s.u)[:, :2], s.ncol) ** 2
        np.testing.assert_allclose(mean_r2, s.par[1] / 2, rtol=1e-8)


# ------------------------------------------------------------------ period doubling

@pytest.mark.parametrize("ntst", [20, 40])
def test_lor_period_doubling_locus_against_the_shooting_reference(lor_dir, ntst):
    """lor's first PD (c.lor.1) continued in (r, b) (ICP = [1, 2, 11], ISW = 2,
    then the locus from the start run's EP), pinned at b = 3: the shooting
    reference at that b puts the PD (a multiplier -1) at the locus' r and
    period to the collocation's error, 1e-6 at NTST = 20 (4.4e-8 in r, 9.8e-8
    in the period when written) and 2e-8 at NTST = 40 (order 2 NCOL = 8)."""
    from reference import periodic_models as pm
    pd = ch.run("lor", c=lor_dir / "c.lor.1", NTST=ntst)("PD")[0]
    start = ch.run(pd, ICP=[1, 2, 11], ISW=2)
    assert start.branches[0].icp == [1, 11, 13]
    r = ch.run(start, NMX=30, UZR={2: [3.0]})
    assert r.branches[0].icp == [1, 2, 11]
    s = [x for x in r("UZ") if abs(x.par[1] - 3.0) < 1e-12][0]
    p1, period, mu = _reference_zero(_base(s, 3), 4, pm.lor_f, pm.lor_jac, 3, _pd_test)
    tol = 1e-6 if ntst == 20 else 2e-8
    np.testing.assert_allclose(s.par[0], p1, rtol=tol)
    np.testing.assert_allclose(s.par[10], period, rtol=tol)
    assert np.min(np.abs(mu + 1)) < 1e-9


@pytest.fixture(scope="module")
def auto_lor_pd(auto07p, lor_dir):
    """AUTO-07p: c.lor.1, then ISW = 2 at its PD1 in (r, b) and the locus from
    the start run's EP (NMX = 30), on the equations emitted from our model and
    our lor.dat."""
    from coathanger.autofiles import read_diagram
    root = lor_dir / "auto_pd"
    root.mkdir(exist_ok=True)
    (root / "lor.dat").write_text((lor_dir / "lor.dat").read_text())
    _auto_demo(auto07p, root, "lor", ["c.lor.1"],
               "lor = run('lor', c='lor.1')\n"
               "p4 = run(lor('PD1'), ICP=[1, 2, 11], ISW=2)\n"
               "p5 = run(p4, NMX=30)\n"
               "save(p4, 'pd4')\nsave(p5, 'pd5')\n")
    return [read_diagram(root / f"b.{n}", root / f"s.{n}") for n in ("pd4", "pd5")]


def test_lor_period_doubling_locus_side_by_side_with_auto(lor_dir, auto_lor_pd):
    """The same runs in both programs: the start run (five points, EP; AUTO's
    free parameters [1, 11, 13] are ours too, PAR(13) the norm) and the
    locus in (r, b) from its EP, to c.lor.1's UZSTOP r = 200 in both. Pinned at
    AUTO's points (UZR on b), r and the period agree with AUTO's to 2e-7
    relative: the collocation's error at NTST = 20 (against the shooting
    reference 4.4e-8 in r and 9.8e-8 in the period, above), which differs
    between the two programs' adapted meshes (tor's orbits, at NTST = 25,
    agree to AUTO's digits; here 1.9e-9 to 5.3e-8 when written); the two runs
    end in UZ at r = 200 with b and the period likewise."""
    a4, a5 = (d.branches[0] for d in auto_lor_pd)
    pd = ch.run("lor", c=lor_dir / "c.lor.1")("PD")[0]
    start = ch.run(pd, ICP=[1, 2, 11], ISW=2)
    assert _labelled(start.branches[0]) == [(5, "EP")] and len(a4) == 5
    ks = [k for k in range(1, len(a5) - 1, 3)]
    r = ch.run(start, NMX=30, UZR={2: [float(a5.par[k, 1]) for k in ks]})
    for k in ks:
        hits = [x for x in r("UZ") if abs(x.par[1] - a5.par[k, 1]) < 1e-12]
        assert hits, k
        err = abs(hits[0].par[[0, 10]] / a5.par[k, [0, 10]] - 1)
        assert np.all(err < 2e-7), (k, err)
    end_o, end_a = r.branches[0].par[-1], a5.par[-1]
    # (AUTO's UZSTOP is located to its own tolerance: r = 200.00000003)
    assert end_o[0] == 200.0 and abs(end_a[0] - 200.0) < 1e-6
    np.testing.assert_allclose(end_o[[1, 10]], end_a[[1, 10]], rtol=2e-7)


# ------------------------------------------------------------------ bad input

def test_isw2_at_a_point_of_cycles_that_is_no_lp_pd_tr(bautin_lp):
    """A regular point, an EP of cycles, and an HB of equilibria with IPS = 2,
    ISW = 2: a RunError naming the type and the label (the registry's)."""
    cycles = ch.run(bautin_lp, NMX=3, NPR=1).solutions
    rg = [s for s in cycles if s.ty_name == "RG"][0]
    with pytest.raises(RunError, match=rf"restart from an LP, a PD or a TR .*not an RG \(label {rg.label}\)"):
        ch.run(rg, ICP=[1, 2, 11], ISW=2)
    ep = [s for s in cycles if s.ty_name == "EP"][0]
    with pytest.raises(RunError, match=rf"not an EP \(label {ep.label}\)"):
        ch.run(ep, ICP=[1, 2, 11], ISW=2)
    hb = ch.run(bautin(), IPS=1, ICP=[1], DS=0.01, DSMAX=0.1, NMX=100, RL1=0.2)("HB")[0]
    with pytest.raises(RunError, match=rf"not an HB \(label {hb.label}\)"):
        ch.run(hb, IPS=2, ICP=[1, 2, 11], ISW=2)


def test_isw2_at_an_lp_needs_a_second_parameter(bautin_lp):
    with pytest.raises(RunError, match=r"ICP = \[1, 11\] must name two parameters"):
        ch.run(bautin_lp, ICP=[1, 11], ISW=2)
