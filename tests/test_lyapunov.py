"""The first Lyapunov coefficient l1 at the Hopf points of equilibria.

Checks, independent of the formula's implementation:
* planar systems x' = mu x - w y + f(x, y), y' = w x + mu y + g(x, y) with
  quadratic and cubic f, g: Guckenheimer and Holmes' explicit coefficient a
  (Nonlinear Oscillations, (3.4.11)), written from the Taylor coefficients,
  gives l1 = 2 a / w in the normalisation <q, q> = 1; embedded in 3-D with a
  transverse w' = -lam w + kappa r^2 acting back through beta (x, y) w, whose
  centre manifold w = kappa r^2 / lam adds beta kappa / lam to a, and turned
  by an orthogonal matrix (l1 is invariant under it);
* the normal form with s = -1 and s = +1 (l1 = 2 s / w at any mu);
* the IPS=2 family leaves each HB on the side sign(mu - mu_H) =
  -sign(l1 Re lambda'), stable for l1 < 0; on ab quantitatively:
  mu - mu_H = -(w l1 / Re lambda') |z|^2 + O(|z|^4), with |z|^2 half the mean
  square distance of the orbit from the Hopf point.
"""

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy

import coathanger as ch
from coathanger.autofiles import save
from coathanger.compile import compile_problem
from coathanger.lyapunov import first_lyapunov_coefficient
from coathanger.results import auto_l2norm
from coathanger.symbolic import Model

DEMOS = Path(__file__).resolve().parents[1] / "demos"
QUAD = ["20", "11", "02"]
CUBIC = ["30", "21", "12", "03"]
COEFFS = [f"{fg}{ij}" for fg in "fg" for ij in QUAD + CUBIC]
#: an orthogonal matrix with rational entries (exact in the model)
ROTATION = sympy.Matrix([[1, 2, 2], [2, 1, -2], [2, -2, 1]]) / 3


def planar_parts(u, p):
    x, y = u
    f = sum(p[f"f{ij}"] * x ** int(ij[0]) * y ** int(ij[1]) for ij in QUAD + CUBIC)
    g = sum(p[f"g{ij}"] * x ** int(ij[0]) * y ** int(ij[1]) for ij in QUAD + CUBIC)
    return f, g


def embedded_model():
    """The planar system with the transverse direction w, turned by ROTATION."""
    def rhs(u, p):
        xi = ROTATION.T * sympy.Matrix([u.X1, u.X2, u.X3])
        x, y, w = xi
        f, g = planar_parts((x, y), p)
        field = sympy.Matrix([p.mu * x - p.om * y + f + p.beta * x * w,
                              p.om * x + p.mu * y + g + p.beta * y * w,
                              -p.lam * w + p.kappa * (x ** 2 + y ** 2)])
        return list(ROTATION * field)
    return Model("hopf_embedded", unames=["X1", "X2", "X3"],
                 parnames=["mu", "om", "beta", "lam", "kappa"] + COEFFS, f=rhs, start=[0, 0, 0],
                 defaults={"om": 1.3, "lam": 0.7})


def guckenheimer_holmes_a(c, om):
    """a of r' = a r^3 for the planar system, from its Taylor coefficients c."""
    fxx, fxy, fyy = 2 * c["f20"], c["f11"], 2 * c["f02"]
    gxx, gxy, gyy = 2 * c["g20"], c["g11"], 2 * c["g02"]
    fxxx, fxyy = 6 * c["f30"], 2 * c["f12"]
    gxxy, gyyy = 2 * c["g21"], 6 * c["g03"]
    return ((fxxx + fxyy + gxxy + gyyy)
            + (fxy * (fxx + fyy) - gxy * (gxx + gyy) - fxx * gxx + fyy * gyy) / om) / 16


@pytest.fixture(scope="module")
def embedded():
    return compile_problem(embedded_model())


@pytest.mark.parametrize("seed", range(4))
def test_l1_against_guckenheimer_holmes_in_three_dimensions(embedded, seed):
    """At the Hopf point mu = 0, u = 0, random coefficients: l1 = 2 a / w, a
    with the centre manifold's beta kappa / lam. The computation is an
    eigen-decomposition and two 3x3 solves of condition < 10: rounding ~1e-14
    relative; 1e-10 leaves four orders of margin."""
    rng = np.random.default_rng(seed)
    names = ["mu", "om", "beta", "lam", "kappa"] + COEFFS
    vals = dict(zip(COEFFS, rng.uniform(-1, 1, len(COEFFS))))
    vals.update(mu=0.0, om=rng.uniform(0.5, 2.0), beta=rng.uniform(-1, 1),
                lam=rng.uniform(0.3, 2.0), kappa=rng.uniform(-1, 1))
    par = np.array([vals[k] for k in names])
    a = guckenheimer_holmes_a(vals, vals["om"]) + vals["beta"] * vals["kappa"] / vals["lam"]
    l1 = first_lyapunov_coefficient(embedded, np.zeros(3), par)
    assert l1 == pytest.approx(2 * a / vals["om"], rel=1e-10, abs=1e-12)
    # without the centre manifold's term the value would differ: the check sees it
    assert abs(vals["beta"] * vals["kappa"] / vals["lam"]) > 1e-3


def normal_form(s, om):
    return Model("hopf_nf_l1", unames=["x", "y"], parnames=["mu", "sgn", "om"],
                 f=lambda u, p: [p.mu * u.x - p.om * u.y + p.sgn * u.x * (u.x ** 2 + u.y ** 2),
                                 p.om * u.x + p.mu * u.y + p.sgn * u.y * (u.x ** 2 + u.y ** 2)],
                 start=[0, 0], defaults={"mu": -0.5, "sgn": s, "om": om})


@pytest.mark.parametrize("s", [-1.0, 1.0])
def test_normal_form_l1_and_the_side_of_its_cycles(s, tmp_path):
    """x' = mu x - w y + s x r^2, ...: l1 = 2 s / w at the HB found by the run
    (it does not depend on mu), in the d. file; the cycles r^2 = -mu / s lie
    on the side mu < 0 for s > 0 (unstable), mu > 0 for s < 0 (stable)."""
    om = 1.5
    eq = ch.run(normal_form(s, om), IPS=1, ICP=["mu"], DS=0.05, DSMAX=0.1, NMX=40, UZSTOP={"mu": 0.5})
    hb = eq("HB")[0]
    assert hb.lyapunov == pytest.approx(2 * s / om, rel=1e-10)
    save(eq, "nf", directory=tmp_path)
    lines = [x for x in (tmp_path / "d.nf").read_text().splitlines() if "First Lyapunov coefficient" in x]
    assert len(lines) == 1 and float(lines[0].split(":")[-1]) == pytest.approx(2 * s / om, rel=1e-5)
    cyc = ch.run(hb, IPS=2, ICP=["mu", 11], NTST=20, DS=0.02, DSMAX=0.05, NMX=6).branches[0]
    side = np.sign(cyc.par[1:, 0] - hb.par[0])
    np.testing.assert_array_equal(side, -np.sign(s))
    np.testing.assert_array_equal(cyc.pt[1:] < 0, s < 0)


def test_no_lyapunov_away_from_a_hopf_point():
    eq = ch.run(normal_form(-1.0, 1.5), IPS=1, ICP=["mu"], DS=0.05, DSMAX=0.1, NMX=40, UZSTOP={"mu": 0.5})
    assert all(x.lyapunov is None for x in eq.solutions if x.ty_name != "HB")


# ---------------------------------------------------------------------- ab

@pytest.fixture(scope="module")
def ab_hopf_points():
    """The HBs of ab's families at B = 14 and B = 17 (c.ab.1, then c.ab.2)."""
    r1 = ch.run("ab", c=str(DEMOS / "c.ab.1"))
    return [hb for k in (1, 4) for hb in ch.run(r1.solutions[k], c=str(DEMOS / "c.ab.2"))("HB")]


def crossing_speed(hb, h=1e-5):
    """(d Re lambda / d Da, w) of the critical pair along the equilibria, by a
    central difference of the equilibria solved by Newton at Da_H +- h
    (error O(h^2) ~ 1e-10)."""
    prob = ch.problem("ab")
    lam = []
    for step in (h, -h):
        par = hb.par[:prob.npar].copy()
        par[0] += step
        u = hb.u[0].copy()
        for _ in range(20):
            f, jac = prob.eval_func(u, par, ijac=1)
            u = u - np.linalg.solve(jac, f)
        ev = np.linalg.eigvals(prob.eval_func(u, par, ijac=1)[1])
        lam.append(ev[np.argmax(ev.imag)])
    return (lam[0].real - lam[1].real) / (2 * h), (lam[0].imag + lam[1].imag) / 2


def test_ab_hopf_points_sub_and_supercritical(ab_hopf_points):
    """AUTO's ab has both kinds at B = 17: the lower HB subcritical, the upper supercritical."""
    l1 = [hb.lyapunov for hb in ab_hopf_points]
    assert len(l1) == 3 and l1[0] > 0 and l1[1] > 0 and l1[2] < 0, l1


def test_ab_cycles_leave_on_the_side_l1_says(ab_hopf_points):
    """c.ab.3 from every HB: the side and the stability of the cycles, and
    (Da - Da_H) / |z|^2 against -w l1 / Re lambda'. That ratio has an
    O(|z|^2) correction (measured here ~15 |z|^2 relative) and the HB's
    location error ~1e-9 / |Da - Da_H|: at |z|^2 = 2e-4 and 4.5e-4 both are
    below 0.7 %, so 1 %; a factor in l1 (its normalisation, a dropped term of
    the formula) would be off by far more."""
    for hb in ab_hopf_points:
        dre, w = crossing_speed(hb)
        cyc = ch.run(hb, c=str(DEMOS / "c.ab.3"), NMX=4, NPR=1, UZSTOP={}, EPSL=1e-11, EPSU=1e-11)
        b = cyc.branches[0]
        side = np.sign(b.par[1:, 0] - hb.par[0])
        np.testing.assert_array_equal(side, -np.sign(hb.lyapunov * dre))
        np.testing.assert_array_equal(b.pt[1:] < 0, hb.lyapunov < 0)
        predicted = -w * hb.lyapunov / dre
        for s in cyc.solutions[1:3]:
            z2 = auto_l2norm(s.t, s.u - hb.u[0], s.ncol) ** 2 / 2
            assert 1e-4 < z2 < 5e-4
            assert (s.par[0] - hb.par[0]) / z2 == pytest.approx(predicted, rel=1e-2)


def test_command_line_d_file_has_l1_at_each_hb(tmp_path, ab_hopf_points):
    """coathanger run ab (c.ab.1, then c.ab.2 from the UZ at B = 17): one
    l1 line per HB in the d. file, the values of the Python run."""
    def cli(*args):
        res = subprocess.run([sys.executable, "-m", "coathanger.cli", "run", "ab", *map(str, args)],
                             capture_output=True, text=True, cwd=tmp_path, timeout=300)
        assert res.returncode == 0, res.stderr
    for name in ("c.ab.1", "c.ab.2"):
        shutil.copy(DEMOS / name, tmp_path / name)
    cli("-c", "c.ab.1", "--out", tmp_path)
    shutil.copy(tmp_path / "s.ab", tmp_path / "s.start")
    cli("-c", "c.ab.2", "-s", "s.start", "IRS=5", "--out", tmp_path)
    lines = [x for x in (tmp_path / "d.ab").read_text().splitlines() if "First Lyapunov coefficient" in x]
    # the d. file prints 6 digits
    np.testing.assert_allclose([float(x.split(":")[-1]) for x in lines],
                               [hb.lyapunov for hb in ab_hopf_points[1:]], rtol=1e-5)


def test_l1_is_computed_only_when_asked_for(ab_hopf_points):
    """A built-in run with Hopf points imports no sympy; asking for l1 does
    (its second and third derivatives come from the model), once per solution."""
    code = ("import sys, coathanger as ch\n"
            f"r1 = ch.run('ab', c={str(DEMOS / 'c.ab.1')!r})\n"
            f"fam = ch.run(r1.solutions[4], c={str(DEMOS / 'c.ab.2')!r})\n"
            "hbs = fam('HB')\n"
            "print(any(k.split('.')[0] == 'sympy' for k in sys.modules))\n"
            "print(repr([h.lyapunov for h in hbs]))\n"
            "print(any(k.split('.')[0] == 'sympy' for k in sys.modules))\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    before, values, after = res.stdout.strip().splitlines()[-3:]
    assert before == "False" and after == "True"
    # the values of this process's own run (the same numbers, computed apart)
    assert ast.literal_eval(values) == [hb.lyapunov for hb in ab_hopf_points[1:]]
