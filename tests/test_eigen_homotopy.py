"""The paper's 3-step eigenvalue homotopy (Section 5.3) on the engine.

Toys first (coathanger.stability.toys: exact spectra from characteristic
polynomials, solved by numpy.roots, independent of the BVP code), then the rod
against Section 5.2's closed forms (coathanger.rod.exact).
"""

import numpy as np
import pytest

from coathanger.stability import toys
from coathanger.stability.homotopy import (EigenHomotopy, HomotopyError, eigenvalue,
                                           zero_crossing)
from coathanger.symbolic.eigensystem import complex_system, imaginary_system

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
    vr, vi = s3.u[:, 1:5], s3.u[:, 5:9]
    ratio = s3.parameter("nu_r") / s3.parameter("nu_i")
    assert np.max(np.abs(vr - ratio * vi)) < 1e-10 * np.max(np.abs(vi))
    # and it is the exact mode sin(2 pi s) (w component), to discretisation accuracy
    w = vi[:, 0]
    mode = np.sin(2 * np.pi * s3.t)
    a = np.dot(w, mode) / np.dot(mode, mode)
    assert np.max(np.abs(w - a * mode)) < 1e-7 * abs(a)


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
    vr, vi = last.u[:, 1:5].ravel(), last.u[:, 5:9].ravel()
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
