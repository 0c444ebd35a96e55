"""The paper's 3-step eigenvalue homotopy (Section 5.3) on the engine.

Toys first (coathanger.stability.toys: exact spectra from characteristic
polynomials, solved by numpy.roots, independent of the BVP code), then the rod
against Section 5.2's closed forms (coathanger.rod.exact).
"""

import os
import shutil

import numpy as np
import pytest

from coathanger.stability import toys
from coathanger.stability.homotopy import (EigenHomotopy, HomotopyError, eigenvalue,
                                           zero_crossing)
from coathanger.symbolic.eigensystem import complex_system, imaginary_system, quadratic_start

_CACHE = {}


def homotopy(kind, **constants):
    """One EigenHomotopy per toy, its models compiled once; constants per call."""
    if kind not in _CACHE:
        lin = toys.beam() if kind == "beam" else toys.strings()
        w = lambda u, p: toys.weight(u, p, 4)  # noqa: E731
        _CACHE[kind] = (lin, imaginary_system(lin, weight=w), complex_system(lin, weight=w))
    lin, m_i, m_c = _CACHE[kind]
    return EigenHomotopy(lin, imaginary=m_i, complex_=m_c, constants=constants)


def beam_mu(n, P=0.01):
    return abs(toys.beam_eigenvalues(n, P=P)[0].imag)


def test_extended_systems_have_the_papers_shape():
    lin = toys.beam()
    m_i, m_c = imaginary_system(lin), complex_system(lin)
    # the complex system extends the imaginary one by v_r at the end (AUTO pads with zeros)
    assert m_c.unames[:m_i.ndim] == m_i.unames
    assert m_c.unames[m_i.ndim:] == ("w_r", "w1_r", "w2_r", "w3_r")
    # 1 base + 4 imaginary; 1 base + 4 real + 4 imaginary
    assert (m_i.ndim, m_i.nbc, m_i.nint) == (5, 5, 1)
    assert (m_c.ndim, m_c.nbc, m_c.nint) == (9, 9, 2)
    # free parameters: lam_i, nu_i (step 1, 2); three in the complex system
    assert m_i.nbc + m_i.nint - m_i.ndim + 1 == 2
    assert m_c.nbc + m_c.nint - m_c.ndim + 1 == 3
    assert m_i.par_index("lam_i") == m_c.par_index("lam_i") == 7
    assert m_c.par_index("nu_r") == 8 and m_c.par_index("nu_i") == m_i.par_index("nu_i") == 9


def test_step1_needs_the_odd_terms_to_vanish():
    h = homotopy("strings", NTST=10, NCOL=4)
    with pytest.raises(HomotopyError, match="lam-odd"):
        h.branch_points(h.base_start(par={"Omega": 0.5}), 5.0)


def test_step1_beam_branch_points_are_the_exact_eigenvalues():
    h = homotopy("beam", NTST=20, NCOL=6)
    _, bps = h.branch_points(h.base_start(), 150.0)
    got = np.array([eigenvalue(bp).imag for bp in bps])
    want = np.array([beam_mu(n) for n in range(1, 6)])
    assert len(got) == 5
    assert np.max(np.abs(got - want)) < 1e-10
    assert all(abs(eigenvalue(bp).real) == 0.0 for bp in bps)


def test_step1_eigenvalues_converge_with_order_2ncol():
    errs = []
    for ntst in (10, 20):
        h = homotopy("beam", NTST=ntst, NCOL=3)
        _, bps = h.branch_points(h.base_start(), 40.0)
        # the eigenvalue on the switched branch is Newton-converged (not an event location)
        errs.append(eigenvalue(h.grow_imaginary(bps[1]).solution).imag - beam_mu(2))
    order = np.log2(abs(errs[0] / errs[1]))
    assert 5.5 < order < 6.5, (errs, order)


def test_steps_2_and_3_grow_the_eigenfunction_at_fixed_eigenvalue():
    h = homotopy("beam", NTST=20, NCOL=6)
    _, bps = h.branch_points(h.base_start(), 40.0)
    bp = bps[1]
    s2 = h.grow_imaginary(bp, nu=1.0).solution
    assert abs(abs(s2.parameter("nu_i")) - 1.0) < 1e-12
    assert abs(eigenvalue(s2).imag - eigenvalue(bp).imag) < 1e-9
    s3 = h.grow_real(s2, nu=0.5).solution
    assert abs(s3.parameter("nu_r") - 0.5) < 1e-12
    assert abs(s3.parameter("nu_i") - s2.parameter("nu_i")) == 0.0
    assert abs(eigenvalue(s3) - eigenvalue(s2)) < 1e-11
    # undamped beam: the eigenfunction is real up to a complex factor, v_r = (nu_r/nu_i) v_i
    vi, vr = s3.u[:, 1:5], s3.u[:, 5:9]
    ratio = s3.parameter("nu_r") / s3.parameter("nu_i")
    assert np.max(np.abs(vr - ratio * vi)) < 1e-10 * np.max(np.abs(vi))
    # and it is the exact mode sin(2 pi s) (w component), to discretisation accuracy
    w = vi[:, 0]
    mode = np.sin(2 * np.pi * s3.t)
    a = np.dot(w, mode) / np.dot(mode, mode)
    assert np.max(np.abs(w - a * mode)) < 1e-7 * abs(a)


def test_the_quadratic_measure_follows_the_exact_eigenvalue():
    """The imaginary system normalised by int v_i.v_i ds = nu_i, started from a
    linear-measure step-2 solution rescaled (quadratic_start), follows the
    beam's second eigenvalue in P: the exact one (numpy roots of the
    characteristic polynomial) to 1e-9, with int v_i.v_i ds = 1 kept and the
    linear system's lam_i at the same P."""
    from coathanger import run
    from coathanger.results import auto_l2norm
    h = homotopy("beam", NTST=20, NCOL=6)
    lin = toys.beam()
    m_q = imaginary_system(lin, weight=lambda u, p: toys.weight(u, p, 4), measure="quadratic")
    assert m_q.ic[-1] == sum(m_q.u[n] ** 2 for n in ("w_i", "w1_i", "w2_i", "w3_i")) - m_q.p.nu_i
    _, bps = h.branch_points(h.base_start(), 40.0)
    s2 = h.grow_imaginary(bps[1], nu=1.0).solution
    q = quadratic_start(s2, 1, 4)
    assert auto_l2norm(q.t, q.u[:, 1:5], q.ncol) == pytest.approx(1.0, rel=1e-14)
    runs = {}
    for name, start, prob in (("quadratic", q, m_q), ("linear", s2, h.imaginary)):
        d = run(start, problem=prob, ICP=["P", "lam_i"], ISW=1, ISP=0, DS=0.01, DSMIN=1e-6, DSMAX=0.5,
                NMX=200, UZSTOP={"P": [0.05]})
        runs[name] = d[0].solutions[-1]
        assert runs[name].ty_name == "UZ" and runs[name].parameter("P") == pytest.approx(0.05, abs=1e-12)
    end = runs["quadratic"]
    assert abs(end.parameter("lam_i") - beam_mu(2, P=0.05)) < 1e-9
    assert end.parameter("lam_i") == pytest.approx(runs["linear"].parameter("lam_i"), abs=1e-11)
    assert end.parameter("nu_i") == 1.0
    assert auto_l2norm(end.t, end.u[:, 1:5], end.ncol) == pytest.approx(1.0, rel=1e-6)
    with pytest.raises(ValueError, match="measure 'cubic'"):
        imaginary_system(lin, measure="cubic")


def test_trace_in_damping_follows_the_exact_complex_eigenvalue():
    h = homotopy("beam", NTST=20, NCOL=6)
    _, bps = h.branch_points(h.base_start(), 12.0)
    s3 = h.grow_real(h.grow_imaginary(bps[0]).solution).solution
    d = h.trace(s3, "eta", 0.01, ds=2e-3, dsmax=5e-3)
    br = d[0]
    assert br.par[-1, 1] == pytest.approx(0.01, abs=1e-14)
    errs = [min(abs(toys.beam_eigenvalues(1, P=0.01, eta=eta) - complex(lr, li)))
            for eta, lr, li in br.par[:, [1, 5, 6]]]
    assert max(errs) < 1e-9
    assert br.par[-1, 5] < -0.1  # damped: the real part has moved off the axis


def test_step1_strings_interleave_both_families():
    h = homotopy("strings", NTST=16, NCOL=6)
    _, bps = h.branch_points(h.base_start(), 10.0)
    got = sorted(eigenvalue(bp).imag for bp in bps)
    want = sorted([np.pi * n for n in (1, 2, 3)] + [np.pi * np.sqrt(2.0) * n for n in (1, 2)])
    assert np.max(np.abs(np.array(got) - np.array(want))) < 1e-10


def test_gyroscopic_trace_and_the_pair_reaching_zero():
    """Whirling strings: the lowest pair +-i(pi - Omega ...) meets at 0 at Omega = pi."""
    h = homotopy("strings", NTST=16, NCOL=6)
    _, bps = h.branch_points(h.base_start(), 4.0)
    s3 = h.grow_real(h.grow_imaginary(bps[0]).solution).solution
    d = h.trace(s3, "Omega", 3.0, ds=0.05, dsmax=0.2)
    br = d[0]
    errs = [min(abs(toys.strings_eigenvalues(1, Omega=om) - complex(lr, li)))
            for om, lr, li in br.par[:, [2, 5, 6]]]
    assert max(errs) < 1e-9
    last = br.solutions[-1] if br.solutions else None
    assert last is not None
    # with Coriolis coupling the eigenfunction is genuinely complex (u and v out of
    # phase): v_r is no multiple of v_i, unlike at Omega = 0
    vi, vr = last.u[:, 1:5].ravel(), last.u[:, 5:9].ravel()
    sv = np.linalg.svd(np.column_stack([vr, vi]), compute_uv=False)
    assert sv[1] > 1e-2 * sv[0]
    omega_zero, pins = zero_crossing(h, last, "Omega")
    assert abs(omega_zero - np.pi) < 1e-10
    assert all(abs(lr) < 1e-10 for _, _, lr in pins)


def test_trace_with_coriolis_and_damping():
    h = homotopy("strings", NTST=16, NCOL=6)
    _, bps = h.branch_points(h.base_start(), 4.0)
    s3 = h.grow_real(h.grow_imaginary(bps[0]).solution).solution
    at1 = h.trace(s3, "Omega", 1.0, ds=0.05, dsmax=0.2, UZSTOP={"Omega": [1.0]})[0].solutions[-1]
    assert at1.ty_name == "UZ"
    br = h.trace(at1, "gamma", 0.3, ds=0.02, dsmax=0.05)[0]
    errs = [min(abs(toys.strings_eigenvalues(1, Omega=1.0, gamma=g) - complex(lr, li)))
            for g, lr, li in br.par[:, [3, 5, 6]]]
    assert max(errs) < 1e-9
    assert br.par[-1, 3] == pytest.approx(0.3, abs=1e-14)


# ------------------------------------------------ AUTO-07p on the same equations
AUTO_VENV_PY = os.environ.get("COATHANGER_AUTO07P_VENV", "/opt/coathanger-auto07p-venv") + "/bin/python"
AUTO_BINDINGS = "/usr/lib/auto-07p/python/auto/interactiveBindings.py"
need_auto = pytest.mark.skipif(
    not (os.access(AUTO_VENV_PY, os.X_OK) and os.path.exists(AUTO_BINDINGS)
         and shutil.which("gfortran")),
    reason="auto-07p, gfortran or its numpy<1.24 venv (tools/setup_auto07p_venv.sh) missing")

_AUTO_SCRIPT = """
r1 = run(e='toybeam_eig5', c='toybeam_eig5')
bps = [s for s in r1() if s['TY name'] == 'BP']
r2 = run(bps[1], ISW=-1, ICP=['lam_i', 'nu_i'], UZSTOP={'nu_i': [1.0, -1.0]}, DS=0.1,
         DSMAX=0.25, ISP=0)
s2 = r2()[-1]
r3 = run(s2, e='toybeam_eig9', c='toybeam_eig9')      # NDIM 5 -> 9: AUTO pads v_r = 0
s3 = r3()[-1]
r4 = run(s3, ICP=['eta', 'lam_r', 'lam_i'], UZSTOP={'eta': [0.01]}, DS=2e-3, DSMAX=0.1)
s4 = r4()[-1]
import json
print("@@" + json.dumps({"bps": [s['lam_i'] for s in bps], "s2": [s2['TY name'], s2['lam_i']],
      "s3": [s3['TY name'], s3['lam_r'], s3['lam_i'], s3['nu_r']],
      "s4": [s4['TY name'], s4['eta'], s4['lam_r'], s4['lam_i']]}))
"""


@need_auto
def test_auto07p_runs_the_same_homotopy_on_the_emitted_equations(tmp_path):
    """AUTO-07p (an independent collocation code) on the emitted toy systems:
    its BPs, the step-2 eigenvalue and the traced damped eigenvalue are ours."""
    import json
    import subprocess
    from coathanger.symbolic import auto07p_constants, generate_auto07p
    lin, m_i, m_c = (homotopy("beam").lin, homotopy("beam").imaginary, homotopy("beam").complex)
    common = {"NTST": 20, "NCOL": 4, "IAD": 0, "EPSL": 1e-10, "EPSU": 1e-10, "EPSS": 1e-8,
              "ITNW": 9, "NWTN": 3, "ILP": 0, "NMX": 500}
    (tmp_path / f"{m_i.name}.f90").write_text(generate_auto07p(m_i))
    (tmp_path / f"c.{m_i.name}").write_text(auto07p_constants(m_i, {
        **common, "ICP": ["lam_i", "nu_i"], "ISP": 2, "DS": 0.2, "DSMAX": 1.0,
        "UZSTOP": {"lam_i": [40.0]}}))
    (tmp_path / f"{m_c.name}.f90").write_text(generate_auto07p(m_c))
    (tmp_path / f"c.{m_c.name}").write_text(auto07p_constants(m_c, {
        **common, "ICP": ["nu_r", "lam_r", "lam_i"], "ISP": 0, "DS": 0.1, "DSMAX": 0.25,
        "UZSTOP": {"nu_r": [1.0]}}))
    (tmp_path / "h.auto").write_text(_AUTO_SCRIPT)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "AUTO_DIR")}
    env["OMP_NUM_THREADS"] = "1"
    res = subprocess.run([AUTO_VENV_PY, AUTO_BINDINGS, "h.auto"], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=600)
    lines = [ln for ln in res.stdout.splitlines() if ln.startswith("@@")]
    assert lines, res.stdout[-2000:] + res.stderr[-2000:]
    auto = json.loads(lines[-1][2:])
    # ours, same discretisation
    h = homotopy("beam", NTST=20, NCOL=4)
    _, bps = h.branch_points(h.base_start(), 40.0)
    ours = [eigenvalue(b).imag for b in bps]
    assert len(auto["bps"]) == len(ours) == 2
    # AUTO locates BPs to its own (looser) tolerance
    assert np.max(np.abs(np.array(auto["bps"]) - ours)) < 1e-6
    s2 = h.grow_imaginary(bps[1]).solution
    assert [auto[k][0] for k in ("s2", "s3", "s4")] == ["UZ"] * 3, auto
    # Newton-converged eigenvalues: the same discrete eigenvalue (s-file: 11 digits)
    assert abs(auto["s2"][1] - eigenvalue(s2).imag) < 1e-9 * eigenvalue(s2).imag
    assert abs(auto["s3"][2] - eigenvalue(s2).imag) < 1e-9 * eigenvalue(s2).imag
    assert abs(auto["s3"][1]) < 1e-12
    eta, lr, li = auto["s4"][1:]
    exact = toys.beam_eigenvalues(2, P=0.01, eta=eta)
    assert min(abs(exact - complex(lr, li))) < 1e-7


# ------------------------------------------------------------------ the rod
@pytest.fixture(scope="module")
def rod_unperturbed():
    """Step 1 on rod_eig30 at T = gamma = omega = B = 0 (P = 0.001, Gamma = 1/1.3, R = 1)."""
    from coathanger.rod import eigen_homotopy as eh
    h = eh.rod_homotopy({"EPSS": 1e-12})
    _, bps = h.branch_points(eh.straight_solution(h), 150.0)
    return h, bps


def _rod_closed_forms(lam_max):
    from coathanger.rod import exact
    fam = {"x": exact.x_bending_frequencies(6), "y": exact.y_bending_frequencies(6),
           "torsion": exact.torsion_frequencies(3)}
    return sorted((float(mu), name) for name, mus in fam.items() for mu in mus if mu < lam_max)


def test_rod_unperturbed_eigenvalues_are_the_branch_points_of_step1(rod_unperturbed):
    """Section 5.2: sin a = 0, the transcendental y family and torsion, all below 150,
    each once, as BPs of the 30-dimensional system (NTST = 24, NCOL = 6)."""
    h, bps = rod_unperturbed
    want = _rod_closed_forms(150.0)
    got = [eigenvalue(bp).imag for bp in bps]
    assert [n for _, n in want].count("torsion") == 2 and len(want) == 10
    assert len(got) == len(want)
    assert np.max(np.abs(np.array(got) - [mu for mu, _ in want])) < 1e-10


def test_rod_step2_eigenvalues_converge_to_the_closed_forms(rod_unperturbed):
    h, bps = rod_unperturbed
    want = _rod_closed_forms(150.0)
    for bp, (mu, fam) in list(zip(bps, want))[:4]:
        s2 = h.grow_imaginary(bp).solution
        assert abs(eigenvalue(s2).imag - mu) < 1e-11 * mu, fam


def test_rod_lowest_pair_reaches_zero_at_pi_cubed(rod_unperturbed):
    """Steps 2, 3, then B released along the straight rod (Section 5.1): lam^2 stays
    real (lam_r = 0: the problem is symmetric there) and the lowest pair reaches
    lam = 0 at the first buckling load B = pi^3 (R = 1)."""
    h, bps = rod_unperturbed
    s3 = h.grow_real(h.grow_imaginary(bps[0]).solution).solution
    assert abs(eigenvalue(s3).imag - eigenvalue(bps[0]).imag) < 1e-9
    from coathanger.rod import eigen_homotopy as eh
    br = eh.trace_straight(h, s3, 30.0)[0]
    assert br.par[-1, 0] == pytest.approx(30.0, abs=1e-12)
    lam_r, lam_i = br.par[:, h.slots["lam_r"] - 1], br.par[:, h.slots["lam_i"] - 1]
    assert np.max(np.abs(lam_r)) < 1e-10
    assert np.all(np.diff(lam_i) < 0) and 0.0 < lam_i[-1] < 1.5
    B_zero, pins = zero_crossing(h, br.solutions[-1], "B")
    assert abs(B_zero - np.pi ** 3) < 1e-8


@pytest.mark.slow
def test_rod_b1_trace_agrees_with_a_fresh_step1_at_its_end():
    """Along b1 (omega = gamma = 0, centred helix, linearised centring condition):
    the lowest pair traced in B from B = 35 is, at the end of the trace, the
    lowest BP of step 1 computed afresh on the base solution there; the traced
    pair stays imaginary (lam_r = 0: b1 is stable, Section 6.1)."""
    import warnings
    from coathanger.rod import driver
    from coathanger.rod import eigen_homotopy as eh
    from coathanger.results import Solution
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bp1 = driver.straight_branch({}, nbp=1).branch_points[0]
        base = driver.helical_branch(bp1, 1, B_stop=35.0)[0].solutions[-1]
    h = eh.rod_homotopy({"NTST": base.ntst, "NCOL": base.ncol})
    _, bps = h.branch_points(base, 8.0)
    assert len(bps) == 2
    s3 = h.grow_real(h.grow_imaginary(bps[0]).solution).solution
    br = h.trace(s3, "B", 40.0, ds=0.5, dsmax=2.0, nmx=300)[0]
    assert br.par[-1, 0] == pytest.approx(40.0, abs=1e-12)
    assert np.max(np.abs(br.par[:, h.slots["lam_r"] - 1])) < 1e-10
    end = br.solutions[-1]
    again = Solution(label=0, ty=0, pt=0, branch=1, ntst=end.ntst, ncol=end.ncol, t=end.t,
                     u=end.u[:, :h.nbase], par=end.par[:h.base.npar])
    _, bps40 = h.branch_points(again, 8.0)
    assert abs(eigenvalue(bps40[0]).imag - eigenvalue(end).imag) < 1e-9


def test_bad_input_to_the_builder_is_a_clear_error():
    lin = toys.beam()
    with pytest.raises(ValueError, match="weight has 2 entries, expected nlin = 4"):
        imaginary_system(lin, weight=[1, 1])
    with pytest.raises(ValueError, match="undeclared symbol"):
        complex_system(lin, weight=lambda u, p: [u.sigma * __import__("sympy").Symbol("q")] * 4)
