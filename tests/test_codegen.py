"""Symbolic models -> generated Fortran -> compiled routines (no engine needed).

For every built-in problem the generated module is compiled with
compile_problem and called through ctypes: values against a numpy evaluation
of the sympy expressions, derivatives against central finite differences of
the compiled values.  The rod is also checked against the independent numpy
transcription of the paper's vector equations (rod_reference.py), its straight starting solution against the ODE
and all boundary conditions, and its linearisation against the branch-point
formulas.  The AUTO-07p emitter is checked by running Debian's AUTO-07p.
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy

import rod_reference as ref
from coathanger.compile import CompileError, CompiledProblem, builtin_problem, compile_problem
from coathanger.problems import BUILTIN, get_model
from coathanger.problems import lin as lin_mod
from coathanger.symbolic import Model, auto07p_constants, generate_auto07p, generate_fortran, symbols_for

pytestmark = pytest.mark.skipif(shutil.which(os.environ.get("FC", "gfortran")) is None,
                                reason="gfortran not installed")

ROOT = Path(__file__).resolve().parents[1]
#: the rod's eigenvalue systems take minutes to generate and compile: checked in
#: tests/test_eigen_homotopy.py (Jacobians, the compiled extension), not here
EIGEN = {"rod_eig30", "rod_eig30q", "rod_eig42"}
NAMES = [n for n in BUILTIN if n not in EIGEN]


@pytest.fixture(scope="session")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("problems")


@pytest.fixture(scope="session")
def compiled(cache):
    return {n: compile_problem(get_model(n), workdir=cache) for n in NAMES}


def random_point(m, rng, endbc=None):
    u = rng.uniform(-1.0, 1.0, m.ndim)
    u1 = rng.uniform(-1.0, 1.0, m.ndim)
    par = rng.uniform(-1.5, 1.5, m.npar)
    if m.name.startswith("rod"):
        par[m.par_index("R") - 1] = rng.uniform(0.5, 1.5)
        par[m.par_index("Gamma") - 1] = rng.uniform(0.5, 1.0)
        par[m.par_index("ENDBC") - 1] = 0.0 if endbc is None else endbc
    return u, u1, par


def cases(name):
    return [0, 1, 2] if name == "rod" else [None]


def fd_jac(fun, x, h=1e-6):
    """Central differences of a vector function (columns = components of x)."""
    x = np.asarray(x, dtype=float)
    cols = []
    for j in range(x.size):
        step = h * max(1.0, abs(x[j]))
        xp, xm = x.copy(), x.copy()
        xp[j] += step
        xm[j] -= step
        cols.append((fun(xp) - fun(xm)) / (2 * step))
    return np.array(cols).T.reshape(-1, x.size)


def assert_close_rel(a, b, rel, what):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, what
    scale = max(1.0, float(np.abs(b).max()) if b.size else 1.0)
    err = float(np.abs(a - b).max()) if a.size else 0.0
    assert err <= rel * scale, f"{what}: max error {err:.3e} > {rel:.1e} * {scale:.3g}"


# --------------------------------------------------------------------- models
def test_registry():
    assert set(BUILTIN) == {"exp", "bvp", "lin", "rod", "rod_int", "gyrostring", "ab", "lor", "tor"} | EIGEN
    for n in NAMES:
        m = get_model(n)
        assert isinstance(m, Model) and m.name == n
    with pytest.raises(ValueError, match="unknown built-in problem 'nope'"):
        get_model("nope")


def test_auto_demo_numbering():
    e = get_model("exp")
    assert (e.ndim, e.nbc, e.nint, e.npar) == (2, 2, 0, 1)
    assert e.parnames == {1: "lambda"} and e.unames_dict == {1: "u", 2: "v"}
    b = get_model("bvp")
    assert (b.ndim, b.nbc, b.nint, b.npar) == (2, 2, 1, 2)
    # bvp: u2' = -(PAR(1) pi)^2 u1 + u1^2 ; integrand u1 - PAR(2)
    u = np.array([0.3, -0.2])
    par = np.array([1.7, 0.4])
    np.testing.assert_allclose(b.eval_f(u, par), [-0.2, -(1.7 * np.pi) ** 2 * 0.3 + 0.09], rtol=1e-14)
    np.testing.assert_allclose(b.eval_ic(u, par), [0.3 - 0.4], rtol=1e-14)
    r = get_model("rod")
    assert r.parnames == {1: "B", 2: "omega", 3: "T", 4: "chi", 5: "P", 6: "R", 7: "Gamma", 8: "ENDBC",
                          9: "damping", 10: "LINBC"}
    np.testing.assert_allclose(r.defaults, [0, 0, 0, 0, 0.001, 1, 1 / 1.3, 0, 0, -1], rtol=0, atol=0)
    assert (r.ndim, r.nbc, r.nint) == (18, 18, 0)
    ri = get_model("rod_int")
    assert (ri.ndim, ri.nbc, ri.nint, ri.npar) == (18, 17, 1, 10)


def test_symbol_access_and_user_symbols():
    u, u0, u1, p, s = symbols_for(["a", "b"], ["k"])
    m = Model("demo", ["a", "b"], ["k"], f=[u.b, -p.k * u.a], bc=[u0.a, u1.a - 1], start=[s, 1])
    assert m.u.a == u.a and m.u0["a"] == u0.a and m.p.k == p.k and m.s == s
    assert list(m.u) == [m.u.a, m.u.b] and m.u.names == ("a", "b")
    # plain user-made sympy symbols with the declared names are accepted
    a, b, k = sympy.symbols("a b k")
    m2 = Model("demo2", ["a", "b"], ["k"], f=[b, -k * a], bc=[m.u0.a, m.u1.a - 1])
    assert m2.f[1].free_symbols == {m.u.a, m.p.k}
    np.testing.assert_allclose(m2.eval_f([2.0, 3.0], [0.5]), [3.0, -1.0])
    # reserved slots: parnames as a dict with gaps and npar > highest slot
    m3 = Model("demo3", ["a", "b"], {1: "k", 4: "q"}, npar=6,
               f=lambda u, p: [u.b, -p.k * u.a + p.q], bc=lambda u0, u1, p: [u0.a, u1.a])
    assert m3.npar == 6 and m3.par_index("q") == 4
    assert m3.jacobians()["dfdp"].shape == (2, 6)
    assert m3.jacobians()["dfdp"][1, 3] == 1


def test_validation_errors():
    with pytest.raises(ValueError, match="not a valid Fortran identifier"):
        Model("9bad", ["a"], [], f=[0])
    with pytest.raises(ValueError, match=r"model 'm': state name 'a-b'"):
        Model("m", ["a-b"], [], f=[0])
    with pytest.raises(ValueError, match="duplicates"):
        Model("m", ["a", "A"], [], f=[0, 0])
    with pytest.raises(ValueError, match="duplicates"):
        Model("m", ["a"], ["a"], f=[0])
    with pytest.raises(ValueError, match="reserved for the independent variable"):
        Model("m", ["s"], [], f=[0])
    with pytest.raises(ValueError, match=r"model 'm': f has 1 components but there are 2 states"):
        Model("m", ["a", "b"], [], f=[0])
    z = sympy.Symbol("zeta")
    with pytest.raises(ValueError, match=r"model 'm': f\[0\] = zeta uses undeclared symbol\(s\) zeta"):
        Model("m", ["a"], [], f=[z])
    with pytest.raises(ValueError, match=r"model 'm': bc\[0\].*undeclared.*a"):
        Model("m", ["a"], [], f=[0], bc=[sympy.Symbol("a")])  # u(s) in a BC: must be u0.a / u1.a
    with pytest.raises(ValueError, match=r"model 'm': start has 1 components, expected 2"):
        Model("m", ["a", "b"], [], f=[0, 0], start=[0])
    with pytest.raises(ValueError, match=r"model 'm': start\[0\].*undeclared"):
        Model("m", ["a"], [], f=[0], start=[sympy.Symbol("a")])
    with pytest.raises(ValueError, match="unknown parameter 'nope'"):
        Model("m", ["a"], ["k"], f=[0], defaults={"nope": 1})
    with pytest.raises(ValueError, match="npar=1 is smaller"):
        Model("m", ["a"], {3: "k"}, npar=1, f=[0])


def test_numeric_start_callable():
    m = Model("num", ["a", "b"], ["k"], f=lambda u, p: [u.b, -u.a], bc=lambda u0, u1, p: [u0.a, u1.a],
              start=lambda s, par: np.column_stack([np.sin(np.pi * s) * par[0], np.cos(np.pi * s)]),
              start_par={"k": 2.0})
    assert m.numeric_start
    u, par = m.starting_solution(np.linspace(0, 1, 5))
    assert u.shape == (5, 2) and par[0] == 2.0
    np.testing.assert_allclose(u[:, 0], 2 * np.sin(np.pi * np.linspace(0, 1, 5)))
    with pytest.raises(ValueError, match="symbolic starting solution"):
        generate_auto07p(m)


# ------------------------------------------------------------ generated code
@pytest.mark.parametrize("name", NAMES)
def test_generated_source_form(name):
    src = generate_fortran(get_model(name))
    lines = src.splitlines()
    assert lines[0] == f"! generated by coathanger from model {name}; do not edit"
    assert f"module problem_{name}" in src and f"end module problem_{name}" in src
    for r in ("func", "bcnd", "icnd"):
        assert f'bind(c, name="{name}_{r}")' in src
    assert max(len(ln) for ln in lines) <= 132
    code = "\n".join(ln.split("!")[0] for ln in lines)
    for bad in (r"\bstop\b", r"\bprint\b", r"\bwrite\s*\(", r"\bsave\b", r"\bcommon\b"):
        assert not re.search(bad, code, re.IGNORECASE), bad
    # no integer division: every literal in a quotient is a double
    assert not re.search(r"(?<![\w.])\d+\s*/\s*\d+(?![\w.])", code)
    # no bare integer literals outside exponents and array indices
    stripped = re.sub(r"\w+\([\d, ]+\)", "X", code)          # u(3), dfdu(1, 2)
    stripped = re.sub(r"\*\*\(?-?\d+\)?", "", stripped)       # x**2, x**(-2)
    stripped = re.sub(r"\d+\.\d*d[+-]?\d+", "R", stripped)    # real literals
    stripped = re.sub(r"\b[a-z_]+\d+\b", "T", stripped)       # temporaries tf0
    body = "\n".join(ln for ln in stripped.splitlines() if "=" in ln and "::" not in ln
                     and not ln.strip().startswith("if"))
    assert not re.search(r"(?<![\w.])\d+(?![\w.])", body), body


def test_literals_and_printer():
    x = sympy.Symbol("x", real=True)
    m = Model("lit", ["x"], ["k"], f=[sympy.Rational(1, 3) * sympy.exp(x) + sympy.pi + sympy.Float(1 / 1.3) * x ** -2
                                      + 2 ** 40 * sympy.sin(x) + sympy.sqrt(x) + x ** sympy.Rational(3, 2)])
    src = re.sub(r"\s*&\n\s*", "", generate_fortran(m))   # join continuation lines
    assert "(1.0d0/3.0d0)*exp(u(1))" in src
    assert "3.141592653589793d0" in src
    assert "0.7692307692307692d0" in src          # full double precision
    assert "1099511627776.0d0*sin(u(1))" in src   # no integer overflow
    assert "sqrt(u(1))" in src and "u(1)**(3.0d0/2.0d0)" in src
    assert "/u(1)**2" in src                       # integer exponent stays integer


def test_printer_precedence(cache):
    """Many expression shapes, compiled and compared with numpy."""
    a, b, c = sympy.symbols("a b c", real=True)
    k = sympy.Symbol("k", real=True)
    R = sympy.Rational
    exprs = [
        -R(1, 3) * a, a ** R(1, 3), R(2, 7) / b, a ** -R(3, 2), (a + b) ** -2, -(a - b) ** 3, a ** (-1),
        1 / (a * b), a / (b * c), a - b / c, a ** b, 2 ** a, sympy.exp(-a ** 2), -a ** 2, (-a) ** 3,
        a ** k, k * a ** 2 / (1 + c ** 2), sympy.Abs(a) + sympy.atan2(a, b), sympy.cosh(a) * sympy.log(1 + b ** 2),
        sympy.Piecewise((a, k < R(1, 2)), (b ** 2, k < R(3, 2)), (c, True)) * 3,
        sympy.Piecewise((a * b, a > 0), (-a * b, True)), sympy.E ** a, a * 1e-300 * 1e300,
        sympy.Integer(3) / 4 * a * b * c, (a - 1) * (b + 2) / (c - 3), R(-5, 4) ** 2 * a,
    ]
    n = len(exprs)
    names = [f"x{i}" for i in range(n)]

    def f(u, p):
        return [e.xreplace({a: u[0], b: u[1], c: u[2], k: p.k}) for e in exprs]

    m = Model("prec", names, ["k"], f=f)
    cp = compile_problem(m, workdir=cache)
    rng = np.random.default_rng(5)
    for kval in (0.0, 1.0, 2.0):
        for _ in range(5):
            u = rng.uniform(0.2, 1.5, n)
            par = np.array([kval])
            got, J, P = cp.eval_func(u, par, 2)
            want, Jw, Pw = m.eval_f(u, par, 2)
            np.testing.assert_allclose(got, want, rtol=1e-13)
            np.testing.assert_allclose(J, Jw, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(P, Pw, rtol=1e-12, atol=1e-12)


def test_long_lines_wrap(cache):
    xs = [f"x{i}" for i in range(12)]
    big = lambda u, p: [sum(sympy.sin((i + 1) * u[j]) * p.k ** i for i in range(12)) * u[(j + 1) % 12]
                        for j in range(12)]
    m = Model("wide", xs, ["k"], f=big)
    src = generate_fortran(m)
    assert any(ln.endswith("&") for ln in src.splitlines())
    assert max(len(ln) for ln in src.splitlines()) <= 132
    cp = compile_problem(m, workdir=cache)
    u = np.linspace(-1, 1, 12)
    np.testing.assert_allclose(cp.eval_func(u, np.array([0.9])), m.eval_f(u, [0.9]), rtol=1e-13)


@pytest.mark.parametrize("name", NAMES)
def test_compiled_against_sympy_and_fd(name, compiled):
    m, cp = get_model(name), compiled[name]
    assert (cp.ndim, cp.nbc, cp.nint, cp.npar) == (m.ndim, m.nbc, m.nint, m.npar)
    assert cp.unames == m.unames and cp.parnames == m.parnames and cp.model is m
    assert all(isinstance(a, int) and a != 0 for a in cp.addresses)
    rng = np.random.default_rng(12345)
    for endbc in cases(name):
        for _ in range(5):
            u, u1, par = random_point(m, rng, endbc)
            # values and derivatives vs numpy (lambdify) evaluation of the expressions
            f, dfdu, dfdp = cp.eval_func(u, par, 2)
            for a, b, w in zip((f, dfdu, dfdp), m.eval_f(u, par, 2), ("f", "dfdu", "dfdp")):
                assert_close_rel(a, b, 1e-12, f"{name} {w}")
            assert_close_rel(cp.eval_func(u, par, 0), f, 0, f"{name} f(ijac=0)")
            fb, d0, d1, dp = cp.eval_bcnd(u, u1, par, 2)
            for a, b, w in zip((fb, d0, d1, dp), m.eval_bc(u, u1, par, 2), ("fb", "dbdu0", "dbdu1", "dbdp")):
                assert_close_rel(a, b, 1e-12, f"{name} {w}")
            fi, di, dip = cp.eval_icnd(u, par, 2)
            for a, b, w in zip((fi, di, dip), m.eval_ic(u, par, 2), ("fi", "didu", "didp")):
                assert_close_rel(a, b, 1e-12, f"{name} {w}")
            # derivatives vs central differences of the compiled values
            assert_close_rel(dfdu, fd_jac(lambda x: cp.eval_func(x, par), u), 1e-6, f"{name} dfdu fd")
            assert_close_rel(dfdp, fd_jac(lambda q: cp.eval_func(u, q), par), 1e-6, f"{name} dfdp fd")
            assert_close_rel(d0, fd_jac(lambda x: cp.eval_bcnd(x, u1, par), u), 1e-6, f"{name} dbdu0 fd")
            assert_close_rel(d1, fd_jac(lambda x: cp.eval_bcnd(u, x, par), u1), 1e-6, f"{name} dbdu1 fd")
            assert_close_rel(dp, fd_jac(lambda q: cp.eval_bcnd(u, u1, q), par), 1e-6, f"{name} dbdp fd")
            if m.nint:
                assert_close_rel(di, fd_jac(lambda x: cp.eval_icnd(x, par), u), 1e-6, f"{name} didu fd")
                assert_close_rel(dip, fd_jac(lambda q: cp.eval_icnd(u, q), par), 1e-6, f"{name} didp fd")


def test_ijac_levels_leave_unrequested_outputs(compiled):
    """ijac=0 touches only the values, ijac=1 not the parameter derivatives."""
    import ctypes
    cp = compiled["rod"]
    m = cp.model
    u, _, par = random_point(m, np.random.default_rng(1), 1)
    dp = ctypes.POINTER(ctypes.c_double)
    for ijac in (0, 1):
        f = np.zeros(18)
        dfdu = np.full((18, 18), 7.0, order="F")
        dfdp = np.full((18, 8), 7.0, order="F")
        cp._func(18, u.ctypes.data_as(dp), 8, par.ctypes.data_as(dp), ijac, f.ctypes.data_as(dp),
                 dfdu.ctypes.data_as(dp), dfdp.ctypes.data_as(dp))
        assert np.all(dfdp == 7.0)
        assert np.all(dfdu == 7.0) == (ijac == 0)


# ------------------------------------------------------------------- the rod
def rod_numpy(u, par):
    """The test-only transcription (rod_reference.py, from the paper's vector equations)."""
    B, w, T, chi, P, R, G = par[:7]
    return ref.rhs(u, B, w, P, R, G)


def rod_bc_numpy(u0, u1, par, endbc):
    """The 18 boundary conditions of rod_reference.py (order of rod.py's docstring)."""
    return ref.boundary_residual(u0, u1, par[2], par[3], endbc)


def test_rod_against_independent_transcription(compiled):
    rng = np.random.default_rng(7)
    for endbc in (0, 1, 2):
        for _ in range(5):
            m = get_model("rod")
            u, u1, par = random_point(m, rng, endbc)
            # the vector form equals the component form for orthonormal directors only
            q, r = np.linalg.qr(rng.standard_normal((3, 3)))
            q = q * np.sign(np.diag(r)) * np.sign(np.linalg.det(q * np.sign(np.diag(r))))
            u[9:18] = q.T.ravel()
            np.testing.assert_allclose(compiled["rod"].eval_func(u, par), rod_numpy(u, par), rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(compiled["rod"].eval_bcnd(u, u1, par), rod_bc_numpy(u, u1, par, endbc),
                                       rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(compiled["rod_int"].eval_bcnd(u, u1, par),
                                       rod_bc_numpy(u, u1, par, endbc)[:17], rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(compiled["rod_int"].eval_icnd(u, par), [u[1]])
    # ENDBC between the integers follows the documented thresholds 0.5 and 1.5
    u, u1, par = random_point(get_model("rod"), rng, 0)
    for val, form in ((0.49, 0), (0.51, 1), (1.49, 1), (1.51, 2)):
        par[7] = val
        assert compiled["rod"].eval_bcnd(u, u1, par)[17] == pytest.approx(rod_bc_numpy(u, u1, par, form)[17], abs=1e-14)


@pytest.mark.parametrize("T,chi,omega", [(0.0, 0.0, 0.0), (2.0, 0.3, 1.0), (-1.5, -0.7, 2.0), (5.0, 1.2, 0.0)])
def test_rod_straight_start(T, chi, omega, compiled):
    s = np.linspace(0.0, 1.0, 21)
    for name in ("rod", "rod_int"):
        m, cp = get_model(name), compiled[name]
        for endbc in (0, 1, 2):
            u, par = m.starting_solution(s, T=T, chi=chi, omega=omega, B=37.0, R=0.8, ENDBC=endbc)
            assert par[2] == T and par[3] == chi and par[7] == endbc
            # ODE: u'(s) (exact derivative of the symbolic start) = f(u(s))
            du = [sympy.lambdify([m.s] + [sym for _, sym in m.par_symbols], sympy.diff(e, m.s)) for e in m.start]
            for k, sk in enumerate(s):
                dk = np.array([float(d(sk, *par)) for d in du])
                assert np.abs(cp.eval_func(u[k], par) - dk).max() < 1e-14
            assert np.abs(cp.eval_bcnd(u[0], u[-1], par)).max() < 1e-14
            if name == "rod":
                assert np.abs(rod_bc_numpy(u[0], u[-1], par, endbc)).max() < 1e-14
            else:
                assert np.abs(cp.eval_icnd(u[5], par)).max() == 0.0
    # chi = 0: the trivial solution of rod-model.md, F = +T e3
    u, par = get_model("rod").starting_solution([0.0, 0.5, 1.0], T=T)
    np.testing.assert_allclose(u[1], [0, 0, 0.5, 0, 0, T, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1], atol=1e-15)


def _bc_determinant(cp, m, B, nsteps=64, **kw):
    """det of the linearised BVP around the straight rod.

    Fundamental matrix Y' = A(s) Y by RK4 on 2*nsteps steps, the integral
    condition's row int q_u Y ds by Simpson's rule on the RK4 nodes.
    """
    n, M = m.ndim, 2 * nsteps
    grid = np.linspace(0.0, 1.0, 2 * M + 1)          # RK4 nodes (even) and midpoints (odd)
    us, par = m.starting_solution(grid, B=B, **kw)
    A = [cp.eval_func(uk, par, 1)[1] for uk in us]
    h = 1.0 / M
    Ys = [np.eye(n)]
    for k in range(M):
        Y, A0, Am, A1 = Ys[-1], A[2 * k], A[2 * k + 1], A[2 * k + 2]
        k1 = A0 @ Y
        k2 = Am @ (Y + 0.5 * h * k1)
        k3 = Am @ (Y + 0.5 * h * k2)
        k4 = A1 @ (Y + h * k3)
        Ys.append(Y + h * (k1 + 2 * k2 + 2 * k3 + k4) / 6)
    _, d0, d1 = cp.eval_bcnd(us[0], us[-1], par, 1)
    D = d0 + d1 @ Ys[-1]
    if m.nint:
        QY = [cp.eval_icnd(us[2 * k], par, 1)[1] @ Ys[k] for k in range(M + 1)]
        W = h / 3 * sum(QY[k] + 4 * QY[k + 1] + QY[k + 2] for k in range(0, M, 2))
        D = np.vstack([D, W])
    return np.linalg.det(D)


def test_rod_linearisation_branch_points(compiled):
    """The generated rod reproduces rod-model.md's branch-point formulas."""
    from math import pi

    def root(name, guess, width, **kw):
        m, cp = get_model(name), compiled[name]
        fn = lambda B: _bc_determinant(cp, m, B, **kw)
        a, b = guess - width, guess + width
        fa, fb = fn(a), fn(b)
        assert np.sign(fa) != np.sign(fb), (name, kw, guess)
        for _ in range(60):
            c = 0.5 * (a + b)
            fc = fn(c)
            if np.sign(fc) == np.sign(fa):
                a, fa = c, fc
            else:
                b, fb = c, fc
        return 0.5 * (a + b)

    # statics, chi = 0, y(1) = 0 on the straight branch: B_n = (n pi)^3
    assert root("rod", pi ** 3, 1.0, ENDBC=0) == pytest.approx(pi ** 3, rel=1e-8)
    # sliding end and twist: (nπ+χ)³ - Γχ(nπ+χ)² + T(nπ+χ) - ω²/(nπ+χ) + ω²P(nπ+χ)
    chi, T, w, P, G = 0.3, 2.0, 1.0, 0.001, 1 / 1.3
    k = pi + chi
    formula = k ** 3 - G * chi * k ** 2 + T * k - w ** 2 / k + w ** 2 * P * k
    assert root("rod", formula, 1.0, ENDBC=2, chi=chi, T=T, omega=w) == pytest.approx(formula, rel=1e-6)
    # whirl, centring by the integral condition: formula (B) with omega = 2
    formula = pi ** 3 - 4 / pi + pi * 4 * 0.001
    assert root("rod_int", formula, 1.0, omega=2.0) == pytest.approx(formula, rel=1e-8)


# ------------------------------------------------------------------- lin
def test_lin_exact_solution(compiled):
    m, cp = get_model("lin"), compiled["lin"]
    s = np.linspace(0.0, 1.0, 41)
    par = np.array([1.7])
    u = lin_mod.exact(s, par)
    ustart, p0 = m.starting_solution(s, a=1.7)
    np.testing.assert_allclose(ustart, u, atol=1e-14)
    h = 1e-5
    du = (lin_mod.exact(s + h, par) - lin_mod.exact(s - h, par)) / (2 * h)
    for k in range(s.size):
        np.testing.assert_allclose(cp.eval_func(u[k], par), du[k], atol=1e-8)
    np.testing.assert_allclose(cp.eval_bcnd(u[0], u[-1], par), 0.0, atol=1e-14)
    # non-polynomial and PAR(1) enters linearly
    assert m.jacobians()["dfdp"].diff(m.p.a) == sympy.zeros(3, 1)


# ------------------------------------------------------------- compile.py
def test_compile_cache_and_errors(cache, monkeypatch, tmp_path):
    m = get_model("exp")
    a = compile_problem(m, workdir=cache)
    mtime = Path(a.library).stat().st_mtime_ns
    b = compile_problem(m, workdir=cache)
    assert b.library == a.library and Path(b.library).stat().st_mtime_ns == mtime
    assert Path(a.library).name.startswith("problem_exp-") and a.source == generate_fortran(m)
    assert isinstance(a, CompiledProblem) and a.func_addr == b.func_addr
    # compiler stderr in the message
    with pytest.raises(CompileError, match=r"compiling problem 'exp' failed.*\n.*nonexistent-flag"):
        compile_problem(m, workdir=tmp_path, fflags=["-O2", "-fPIC", "-shared", "-fnonexistent-flag"])
    monkeypatch.setenv("FC", "no-such-fortran-compiler")
    with pytest.raises(CompileError, match="not found on PATH"):
        compile_problem(m, workdir=tmp_path)


def test_generate_problems_tool(tmp_path):
    out = tmp_path / "gen"
    env = dict(os.environ)
    subprocess.run([sys.executable, str(ROOT / "tools" / "generate_problems.py"), str(out), *NAMES],
                   check=True, env=env)
    listed = subprocess.run([sys.executable, str(ROOT / "tools" / "generate_problems.py"), "--list"],
                            check=True, capture_output=True, text=True, env=env).stdout.split()
    assert sorted(p.name for p in out.iterdir()) == sorted(f"problem_{n}.f90" for n in NAMES)
    assert set(listed) == {f"problem_{n}.f90" for n in BUILTIN}
    for p in out.iterdir():
        res = subprocess.run([os.environ.get("FC", "gfortran"), "-c", "-Wall", "-Werror",
                              "-Wno-unused-dummy-argument", "-std=f2008", "-J", str(tmp_path), "-o",
                              str(tmp_path / (p.stem + ".o")), str(p)], capture_output=True, text=True)
        assert res.returncode == 0, res.stderr


def test_builtin_problem_lookup_in_one_library(tmp_path, monkeypatch, compiled):
    """builtin_problem finds NAME_func etc. in the extension's shared object by name.

    Stands in for coathanger._core with one library holding all generated modules.
    """
    import types
    gen = tmp_path / "gen"
    subprocess.run([sys.executable, str(ROOT / "tools" / "generate_problems.py"), str(gen), *NAMES],
                   check=True)
    lib = tmp_path / "fake_core.so"
    res = subprocess.run([os.environ.get("FC", "gfortran"), "-O1", "-fPIC", "-shared", "-J", str(tmp_path),
                          "-o", str(lib), *sorted(str(p) for p in gen.iterdir())], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    fake = types.ModuleType("coathanger._core")
    fake.__file__ = str(lib)
    monkeypatch.setitem(sys.modules, "coathanger._core", fake)
    import coathanger
    monkeypatch.setattr(coathanger, "_core", fake, raising=False)
    rng = np.random.default_rng(11)
    for name in NAMES:
        bp = builtin_problem(name)
        assert bp.library == str(lib) and bp.model is get_model(name)
        u, u1, par = random_point(bp.model, rng, 1 if name == "rod" else None)
        for a, b in zip(bp.eval_bcnd(u, u1, par, 2), compiled[name].eval_bcnd(u, u1, par, 2)):
            np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-14)
        for a, b in zip(bp.eval_func(u, par, 2), compiled[name].eval_func(u, par, 2)):
            np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-14)
    with pytest.raises(ValueError, match="unknown built-in problem"):
        builtin_problem("nope")


def _core_available():
    try:
        import coathanger._core  # noqa: F401  (availability probe)
    except Exception:
        return False
    return True


@pytest.mark.skipif(not _core_available(), reason="coathanger._core not built")
@pytest.mark.parametrize("name", NAMES)
def test_builtin_problem_matches_generated(name, compiled):
    bp = builtin_problem(name)
    cp = compiled[name]
    assert (bp.ndim, bp.nbc, bp.nint, bp.npar) == (cp.ndim, cp.nbc, cp.nint, cp.npar)
    rng = np.random.default_rng(3)
    for endbc in cases(name):
        u, u1, par = random_point(cp.model, rng, endbc)
        for a, b in zip(bp.eval_func(u, par, 2), cp.eval_func(u, par, 2)):
            np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13)
        for a, b in zip(bp.eval_bcnd(u, u1, par, 2), cp.eval_bcnd(u, u1, par, 2)):
            np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13)
        for a, b in zip(bp.eval_icnd(u, par, 2), cp.eval_icnd(u, par, 2)):
            np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13)


@pytest.mark.skipif(not _core_available(), reason="coathanger._core not built")
@pytest.mark.parametrize("name", NAMES)
def test_builtin_description_is_the_models(name):
    """A built-in's compiled description (problem_info_NAME: dimensions, names,
    starting parameters and solution) against its model, the starting solution
    against the model's own (sympy lambdified) expressions, with parameters
    overridden by name and by slot."""
    bp = builtin_problem(name)
    m = get_model(name)
    assert (bp.ndim, bp.nbc, bp.nint, bp.npar) == (m.ndim, m.nbc, m.nint, m.npar)
    assert bp.unames == m.unames and bp.parnames == m.parnames
    rng = np.random.default_rng(7)
    s = np.concatenate([[0.0, 1.0], rng.uniform(0.0, 1.0, 9)])
    slots = sorted(m.parnames)
    par = {m.parnames[slots[0]]: 0.37}
    if len(slots) > 1:
        par[slots[-1]] = 1.25
    for p in (None, par):
        u, pv = bp.starting_solution(s, par=p)
        u_ref, pv_ref = m.starting_solution(s, par=p)
        np.testing.assert_array_equal(pv, pv_ref)
        np.testing.assert_allclose(u, u_ref, rtol=1e-14, atol=1e-15)
    with pytest.raises(ValueError, match="not a parameter name"):
        bp.starting_solution(s, par={"nope": 1.0})


@pytest.mark.skipif(not _core_available(), reason="coathanger._core not built")
def test_builtin_run_and_fig04_import_no_sympy():
    """Running a built-in problem needs no sympy (docs/performance.md: ~0.7 s of a
    scene's start-up): in a fresh interpreter, import the fig04 scene and run
    three steps of the rod."""
    code = ("import sys, coathanger\n"
            "from coathanger.scenes import fig04\n"
            "d = coathanger.run('rod', ICP=['B'], NMX=3, DS=1.0, ISP=0, ILP=0)\n"
            "assert len(d[0]) == 3, len(d[0])\n"
            "print(sorted(k for k in sys.modules if k.split('.')[0] == 'sympy'))\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().splitlines()[-1] == "[]"


# ------------------------------------------------------------------ AUTO-07p
def _read_b(path):
    """Rows (br, pt, ty, lab, par1) of an AUTO b-file (data lines only)."""
    rows = []
    for ln in Path(path).read_text().splitlines():
        parts = ln.split()
        if len(parts) >= 5 and parts[0] != "0" and re.fullmatch(r"-?\d+", parts[0]) and re.fullmatch(r"-?\d+", parts[2]):
            rows.append((int(parts[0]), int(parts[1]), int(parts[2]), int(parts[3]),
                         float(parts[4].replace("D", "E"))))
    return rows


def test_auto07p_runs_emitted_problems(auto07p, tmp_path):
    common = dict(NTST=20, NCOL=4, IAD=3, ISW=1, ILP=1, NMX=200, NPR=200, EPSL=1e-7, EPSU=1e-7,
                  EPSS=1e-5, DSMIN=0.001, IADS=1, IRS=0, ITMX=8, ITNW=5, NWTN=3, MXBF=10, IID=2)
    setups = {
        "exp": dict(common, ICP=["lambda"], ISP=1, NTST=10, DS=0.01, DSMAX=0.2, UZSTOP={"lambda": [4.0]}),
        "bvp": dict(common, ICP=[1, 2], ISP=2, DS=0.2, DSMAX=0.2, UZSTOP={1: [0.0, 3.5]}),
        "rod_int": dict(common, ICP=["B"], ISP=2, ILP=0, DS=0.5, DSMAX=10.0, UZSTOP={"B": [60.0]},
                        NMX=100),
    }
    for name, c in setups.items():
        m = get_model(name)
        (tmp_path / f"{name}.f90").write_text(generate_auto07p(m))
        (tmp_path / f"c.{name}").write_text(auto07p_constants(m, c))
    script = "\n".join([
        "r = run(e='exp', c='exp')", "save(r, 'exp')",
        "r = run(e='bvp', c='bvp')", "save(r, 'bvp')",
        "r = run(e='rod_int', c='rod_int', PAR={'omega': 2.0})", "save(r, 'rod_int')", ""])
    res = auto07p.run_script(tmp_path, script, timeout=300, name="check.auto")
    # exp: the fold of Bratu's problem
    lps = [r[4] for r in _read_b(tmp_path / "b.exp") if r[2] == 5]
    assert lps and lps[0] == pytest.approx(3.513830719125161, abs=1e-6), res.stdout[-2000:]
    # bvp (integral condition): branch points at PAR(1) = 1, 2, 3
    bps = [r[4] for r in _read_b(tmp_path / "b.bvp") if r[2] == 6]
    assert bps[:3] == pytest.approx([1.0, 2.0, 3.0], abs=1e-5)
    # rod_int (integral centring), omega = 2: formula (B), n = 1
    bps = [r[4] for r in _read_b(tmp_path / "b.rod_int") if r[2] == 6]
    assert bps and bps[0] == pytest.approx(np.pi ** 3 - 4 / np.pi + 0.004 * np.pi, rel=1e-5)
