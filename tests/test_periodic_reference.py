"""The independent periodic-orbit reference (shooting) against closed forms.

Tolerances: orbits and multipliers are integrated with DOP853 at rtol =
atol = 1e-13 (1e-12 where a continuation is run), which gives the orbit to
~1e-13 on these O(1) problems; the asserted 1e-10 keeps a margin of ~1000
for the error growth over one period and Newton's stopping test (1e-11 step).
"""

import json
import pathlib

import numpy as np
import pytest

from reference import periodic_models as pm
from reference import periodic_shooting as ps

HERE = pathlib.Path(__file__).parent


@pytest.mark.parametrize("name,n,p", [
    ("hopf", 2, [0.3, 2.0]), ("bautin", 2, [-0.5, 1.0, 0.3]), ("hopf_stiff", 4, [0.3, 2.0, 8.0, 7.5]),
    ("ab", 2, [0.15, 14.0, 3.0]), ("lor", 3, [280.0, 8 / 3, 10.0]),
    ("tor", 3, [-0.6, 0.5, -0.6, 0.6, 0.328578, 0.933578])])
def test_model_jacobians_match_central_differences(name, n, p):
    f, jac = getattr(pm, name + "_f"), getattr(pm, name + "_jac")
    u = np.random.default_rng(1).normal(size=n) * 0.5
    h = 1e-6
    fd = np.array([(f(u + h * e, p) - f(u - h * e, p)) / (2 * h) for e in np.eye(n)]).T
    # central-difference error h^2 |f_uuu| / 6 + eps |f| / h, well below 1e-7 here
    assert np.max(np.abs(fd - jac(u, p))) < 1e-7 * (1 + np.max(np.abs(jac(u, p))))


def test_hopf_normal_form_orbit_period_multiplier():
    mu, w = 0.3, 2.0
    orb = ps.find_orbit(pm.hopf_f, pm.hopf_jac, [0.5, 0.1], 3.0, [mu, w])
    assert abs(np.hypot(*orb.u0) - np.sqrt(mu)) < 1e-10
    assert abs(orb.T - 2 * np.pi / w) < 1e-10
    m = ps.floquet(pm.hopf_f, pm.hopf_jac, orb)
    assert abs(m[0] - 1) < 1e-10
    assert abs(m[1] - np.exp(-2 * mu * orb.T)) < 1e-10


def test_hopf_start_amplitude_gives_exact_parameter():
    # The phase and amplitude rows pin x_0 = (a, 0), so r = a and mu = a^2.
    w = 1.5
    u, p, om, v = ps.hopf_point(pm.hopf_f, pm.hopf_jac, [0.0, 0.0], [0.02, w], 0)
    assert abs(p[0]) < 1e-13 and abs(om - w) < 1e-13
    a = 0.1
    orb = ps.orbit_from_hopf(pm.hopf_f, pm.hopf_jac, u, p, 0, om, v, a, segments=2)
    assert abs(orb.p[0] - a * a) < 1e-10
    assert abs(np.hypot(*orb.u0) - a) < 1e-10
    assert abs(orb.T - 2 * np.pi / w) < 1e-10


def test_bautin_fold_of_cycles_located_exactly():
    # Inner family rho = 1 - sqrt(1 + mu), continued toward mu = -1 where it
    # folds into the outer one; rtol 1e-12 gives the test functions to ~1e-11.
    w, c, tol = 1.0, 0.5, 1e-12
    mu0 = -0.9
    rho, T, m_exact = pm.bautin_orbit(mu0, w, c, outer=False)
    orb = ps.find_orbit(pm.bautin_f, pm.bautin_jac, [np.sqrt(rho) * 1.001, 0.0], T * 1.001,
                        [mu0, w, c], rtol=tol, atol=tol)
    start = ps.start_point(pm.bautin_f, pm.bautin_jac, orb, 0, direction=-1, rtol=tol, atol=tol)
    assert abs(start.multipliers[1] / m_exact - 1) < 1e-9
    br = ps.continue_orbits(pm.bautin_f, pm.bautin_jac, start, 0, ds=0.08, steps=8,
                            events=("LP",), rtol=tol, atol=tol)
    lps = [s for s in br.special if s.kind == "LP"]
    assert len(lps) == 1
    o = lps[0].point.orbit
    assert abs(o.p[0] + 1) < 1e-8
    assert abs(np.sum(o.u0 ** 2) - 1) < 1e-6  # rho - 1 ~ sqrt(mu + 1)
    assert abs(o.T - 2 * np.pi / (w + c)) < 1e-6
    assert np.max(np.abs(lps[0].point.multipliers - 1)) < 1e-5
    # beyond the fold: the outer family, its multiplier in closed form
    last = br.points[-1].orbit
    rho_out, T_out, m_out = pm.bautin_orbit(last.p[0], w, c, outer=True)
    assert np.sum(last.u0 ** 2) > 1
    assert abs(np.sum(last.u0 ** 2) - rho_out) < 1e-10
    assert abs(last.T - T_out) < 1e-10
    assert abs(br.points[-1].multipliers[1] / m_out - 1) < 1e-8


def test_stiff_multipliers_spanning_1e10_by_periodic_qr():
    # Normal form plus z' = -a z, v' = b v through a fixed non-orthogonal S:
    # multipliers 1, exp(-2 mu T), exp(-a T) ~ 1e-11, exp(b T) ~ 2e10.
    mu, w, a, b = 0.3, 2.0, 8.0, 7.5
    T = 2 * np.pi / w
    k = 12
    orb = ps.find_orbit(pm.hopf_stiff_f, pm.hopf_stiff_jac, pm.STIFF_S @ [0.5, 0.1, 0.0, 0.0],
                        T, [mu, w, a, b], segments=k)
    phis = [ps.flow(pm.hopf_stiff_f, pm.hopf_stiff_jac, x, orb.T / k, orb.p)[1] for x in orb.x]
    m = ps.floquet(pm.hopf_stiff_f, pm.hopf_stiff_jac, orb, segment_matrices=phis)
    exact = np.array([1.0, np.exp(b * T), np.exp(-2 * mu * T), np.exp(-a * T)])
    assert exact[1] > 1e10 and exact[3] < 1e-10
    # each factor carries ~1e-13 relative error (||Phi_k|| ~ e^{bT/k} cond S);
    # the periodic QR keeps that per factor: 1e-8 is a 1e3 margin over k * 1e-13 * cond.
    assert np.max(np.abs(m / exact - 1)) < 1e-8
    assert abs(m[0] - 1) < 1e-10
    # the formed product cannot: its rounding is absolute in ||M|| ~ 1e10
    formed = np.sort(np.abs(np.linalg.eigvals(ps.monodromy(phis))))
    assert abs(formed[0] / exact[3] - 1) > 1e-3


def test_periodic_qr_on_synthetic_cycle_with_complex_pair():
    # A_k = S_{k+1} D_k S_k^{-1} (S_K = S_0): the product is S_0 (prod D) S_0^{-1}.
    rng = np.random.default_rng(3)
    k, th = 7, 0.4
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    s = [rng.normal(size=(4, 4)) + 3 * np.eye(4) for _ in range(k)]
    s.append(s[0])
    mats = []
    for j in range(k):
        d = np.zeros((4, 4))
        d[:2, :2] = 2.0 * rot
        d[2, 2], d[3, 3] = -1e-3, 1e-2
        mats.append(s[j + 1] @ d @ np.linalg.inv(s[j]))
    mu, log_abs = ps.periodic_qr_eigenvalues(mats)
    pair = (2.0 * np.exp(1j * th)) ** k
    exact = np.array([pair, np.conj(pair), 1e-2 ** k, (-1e-3) ** k])
    got = sorted(mu, key=lambda z: (-abs(z), z.imag))
    want = sorted(exact, key=lambda z: (-abs(z), z.imag))
    assert np.max(np.abs(np.array(got) / np.array(want) - 1)) < 1e-10
    assert np.allclose(log_abs, np.log(np.abs(mu)), rtol=0, atol=1e-12)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="period"):
        ps.find_orbit(pm.hopf_f, pm.hopf_jac, [0.5, 0.0], -1.0, [0.3, 2.0])
    eq = ps.Orbit(np.zeros((1, 2)), 1.0, np.array([0.3, 2.0]))
    with pytest.raises(ValueError, match="equilibrium"):
        ps.floquet(pm.hopf_f, pm.hopf_jac, eq)


def test_reference_file_is_consistent():
    data = json.loads((HERE / "reference" / "periodic_reference.json").read_text())
    assert {"ab", "lor", "tor"} <= set(data["demos"])
    for name, demo in data["demos"].items():
        assert demo["points"], name
        for pt in demo["points"]:
            mu = np.array([complex(*z) for z in pt["multipliers"]])
            assert abs(mu[0] - 1) < 1e-8, (name, pt["type"])
            assert pt["period"] > 0, (name, pt["type"])
            if pt["type"] == "BP":
                # At a pitchfork of cycles the orbit is fixed only to O(sqrt(residual
                # noise ~ 1e-13)) along the other branch (the residual is quadratic
                # there), so multipliers and period are ~1e-7; the parameter is not.
                assert pt["accuracy_parts"]["parameter"] < 1e-8, name
                assert pt["accuracy"] < 1e-6, name
            else:
                assert pt["accuracy"] < 1e-8, (name, pt["type"])
            if pt["type"] == "PD":
                assert np.min(np.abs(mu[1:] + 1)) < 1e-6
            if pt["type"] == "TR":
                assert np.min(np.abs(np.abs(mu[1:]) - 1)) < 1e-6


MODELS = {"ab": (pm.ab_f, pm.ab_jac), "lor": (pm.lor_f, pm.lor_jac), "tor": (pm.tor_f, pm.tor_jac)}


@pytest.mark.slow
@pytest.mark.parametrize("demo", sorted(MODELS))
def test_reference_file_recomputes(demo):
    # Each stored orbit is an orbit (corrected again from u0 where the
    # fixed-parameter problem is regular; at an LP or BP it is singular, and
    # those orbits, moderately unstable, are checked by one integration), and
    # its multipliers integrated again are the stored ones.
    f, jac = MODELS[demo]
    data = json.loads((HERE / "reference" / "periodic_reference.json").read_text())
    for row in data["demos"][demo]["points"]:
        p = np.array(list(row["par"].values()))
        if row["type"] == "HB":
            lam = np.linalg.eigvals(jac(np.array(row["u"]), p))
            assert np.min(np.abs(lam - 1j * row["omega"])) < 1e-10
            continue
        u0, k = np.array(row["u0"]), row["segments"]
        orb = ps.resample(f, jac, ps.Orbit(u0[None], row["period"], p), k)
        if row["type"] in ("LP", "BP"):
            end = ps.flow(f, jac, orb.x[-1], row["period"] / k, p)[0]
            assert np.max(np.abs(end - u0)) < 1e-9 * (1 + np.max(np.abs(u0))), row["type"]
        else:
            orb = ps.find_orbit(f, jac, orb.x, row["period"], p, segments=k)
            assert abs(orb.T - row["period"]) < 1e-9 * row["period"], row["type"]
        got = np.sort_complex(ps.floquet(f, jac, orb))
        want = np.sort_complex(np.array([complex(*z) for z in row["multipliers"]]))
        assert np.max(np.abs(got / want - 1)) < 1e-8, row["type"]
