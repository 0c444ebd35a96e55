"""Errors: what a user gets for bad constants, failed Newton steps and NaNs.

- a misspelt key in a constants file, an NDIM that is not the problem's, too
  few ICP entries: ConstantsError naming the key (and the file);
- Newton failing at DSMIN: the branch ends in MX (TY -9), with a
  NoConvergenceWarning, the points before the failure kept; strict=True
  raises NoConvergence carrying the diagram;
- a NaN in a right-hand side along the branch (sqrt of a negative number):
  an MX end, never a crash of the interpreter (checked in a subprocess);
- ISW=-1 from a label that is not a BP: RunError naming the label; IRS
  without solutions or with an unknown label: ConstantsError naming IRS.
"""

import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest
import sympy

import coathanger as ch
from coathanger.constants import ConstantsError
from coathanger.results import ty_name
from coathanger.runner import NoConvergence, NoConvergenceWarning, RunError
from coathanger.symbolic import Model

DEMOS = Path(__file__).resolve().parents[1] / "demos"
C_EXP, C_BVP = DEMOS / "c.exp", DEMOS / "c.bvp"


# ------------------------------------------------------------------ constants
def test_misspelt_key_in_a_file_names_key_and_file(tmp_path):
    path = tmp_path / "c.mine"
    path.write_text("NDIM=2, IPS=4\nNTSt=10, NCOL=4\nICP=[1]\n")
    with pytest.raises(ConstantsError) as info:
        ch.run("exp", c=path)
    msg = str(info.value)
    assert "NTSt" in msg and str(path) in msg
    assert "line 2" in msg and "NTST" in msg          # where, and the suggestion
    assert info.value.key == "NTSt"


def test_misspelt_key_as_keyword_names_key():
    with pytest.raises(ConstantsError, match="NTSt"):
        ch.run("exp", c=C_EXP, NTSt=10)


def test_ndim_mismatch_names_ndim(tmp_path):
    path = tmp_path / "c.three"
    path.write_text(C_EXP.read_text().replace("NDIM=   2", "NDIM=   3"))
    with pytest.raises(ConstantsError) as info:
        ch.run("exp", c=path)
    assert info.value.key == "NDIM"
    assert "NDIM" in str(info.value) and str(path) in str(info.value)
    with pytest.raises(ConstantsError, match="NDIM"):
        ch.run("exp", c=C_EXP, NDIM=3)


def test_too_few_icp_entries_names_icp(tmp_path):
    """bvp has NBC + NINT - NDIM + 1 = 2 free parameters."""
    with pytest.raises(ConstantsError) as info:
        ch.run("bvp", c=C_BVP, ICP=[1])
    assert info.value.key == "ICP" and "ICP" in str(info.value)
    path = tmp_path / "c.one"
    path.write_text(C_BVP.read_text().replace("ICP =  [1, 2]", "ICP =  [1]"))
    with pytest.raises(ConstantsError, match="ICP") as info:
        ch.run("bvp", c=path)
    assert str(path) in str(info.value)


# ------------------------------------------------------------------ Newton failure
#: Newton allowed two iterations, the Jacobian only in the first (chord after),
#: steps of at least 0.1: fine at first, fails as the branch bends to the fold.
FAILING = dict(UZR={}, ITNW=2, NWTN=1, DS=0.2, DSMIN=0.1, DSMAX=0.4)


def test_newton_failure_ends_in_mx_and_keeps_the_branch():
    with pytest.warns(NoConvergenceWarning, match="MX") as rec:
        r = ch.run("exp", c=C_EXP, **FAILING)
    assert len(rec) == 1
    b = r[0]
    assert r.status != 0 and "no convergence" in r.message
    assert ty_name(int(b.ty[-1])) == "MX" and b.ty[-1] == -9 and b.lab[-1] > 0
    # the points before the failure are there, regular and increasing in lambda
    assert len(b) > 5
    assert list(b.pt) == list(range(1, len(b) + 1))
    assert set(b.ty[1:-1]) == {0}
    assert np.all(np.diff(b.par[:-1, 0]) > 0)
    assert 0.5 < b.par[-1, 0] < 3.6
    # the MX point is stored (AUTO writes it to the s-file too)
    assert r.solutions[-1].ty_name == "MX"


def test_newton_failure_strict_raises_with_the_diagram():
    with pytest.raises(NoConvergence) as info:
        ch.run("exp", c=C_EXP, strict=True, **FAILING)
    d = info.value.diagram
    assert d is not None
    b = d[0]
    assert len(b) > 5 and b.ty[-1] == -9
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        ref = ch.run("exp", c=C_EXP, **FAILING)[0]
    assert len(w) == 1
    np.testing.assert_array_equal(b.par, ref.par)      # the same branch as the non-strict run


def test_newton_failure_at_the_start_tight_tolerance():
    """ITNW=1 with EPSU=1e-10: no step can converge; the first point stays."""
    with pytest.warns(NoConvergenceWarning):
        r = ch.run("exp", c=C_EXP, UZR={}, ITNW=1, EPSU=1e-10, EPSL=1e-10)
    b = r[0]
    assert [ty_name(int(t)) for t in b.ty] == ["EP", "MX"]
    assert b.par[0, 0] == 0.0


# ------------------------------------------------------------------ NaN in the equations
def sqrt_bratu():
    """u'' + sqrt(mu - 1) e^u = 0: real for mu >= 1; continued from mu = 2
    downwards, the branch reaches mu = 1 where the next step takes the square
    root of a negative number."""
    return Model("sqrtbratu", unames=["u", "v"], parnames=["mu"],
                 f=lambda u, p: [u.v, -sympy.sqrt(p.mu - 1) * sympy.exp(u.u)],
                 bc=lambda u0, u1, p: [u0.u, u1.u], start=[0, 0], defaults={"mu": 2.0})


NAN_RUN = dict(ICP=["mu"], PAR={"mu": 2.0}, NTST=10, NCOL=4, DS=-0.05, DSMIN=1e-4, DSMAX=0.1,
               NMX=200)


def test_nan_in_the_right_hand_side_gives_mx():
    with pytest.warns(NoConvergenceWarning, match="NaN"):
        r = ch.run(sqrt_bratu(), **NAN_RUN)
    b = r[0]
    assert b.ty[-1] == -9 and len(b) > 5
    assert np.all(np.isfinite(b.par)) and np.all(np.isfinite(b.l2norm))
    assert 1.0 <= b.par[-1, 0] < 1.01                  # stopped at the edge, not beyond
    with pytest.raises(NoConvergence, match="NaN"):
        ch.run(sqrt_bratu(), strict=True, **NAN_RUN)


def test_nan_at_the_starting_point_is_reported():
    with pytest.warns(NoConvergenceWarning, match="starting solution.*NaN"):
        r = ch.run(sqrt_bratu(), **dict(NAN_RUN, PAR={"mu": 0.5}))
    assert len(r[0]) == 0
    with pytest.raises(NoConvergence, match="NaN"):
        ch.run(sqrt_bratu(), strict=True, **dict(NAN_RUN, PAR={"mu": 0.5}))


def test_nan_never_crashes_the_interpreter(tmp_path):
    """The same runs in a fresh interpreter: it exits normally, with the MX
    warnings on stderr and no traceback or fatal signal."""
    script = tmp_path / "nan_run.py"
    script.write_text(textwrap.dedent(f"""
        import sys, warnings
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        import coathanger as ch
        from test_errors import sqrt_bratu, NAN_RUN
        r = ch.run(sqrt_bratu(), **NAN_RUN)
        print("points", len(r[0]), "last", int(r[0].ty[-1]))
        r = ch.run(sqrt_bratu(), **dict(NAN_RUN, PAR={{"mu": 0.5}}))
        print("points", len(r[0]))
        try:
            ch.run(sqrt_bratu(), strict=True, **NAN_RUN)
        except ch.runner.NoConvergence as exc:
            print("raised", type(exc).__name__)
        print("done")
    """))
    res = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    out = res.stdout.split("\n")
    assert out[-2] == "done" and "raised NoConvergence" in out
    assert out[0].startswith("points") and out[0].endswith("last -9") and out[1] == "points 0"
    assert "Traceback" not in res.stderr and "Fatal" not in res.stderr
    assert res.stderr.count("NoConvergenceWarning") == 2


# ------------------------------------------------------------------ restarts
@pytest.fixture(scope="module")
def exp_labels():
    return ch.run("exp", c=C_EXP, NPR=10, NMX=30)


def test_switch_from_a_non_bp_label_names_the_label(exp_labels):
    for spec in ("UZ1", "RG1", "EP1"):
        sol = exp_labels(spec)
        with pytest.raises(RunError, match=rf"label {sol.label}\b"):
            ch.run(sol, ISW=-1)


def test_switch_from_a_file_label_that_is_not_a_bp(exp_labels, tmp_path):
    from coathanger.autofiles import save
    save(exp_labels, "exp", directory=tmp_path)
    with pytest.raises(RunError, match=r"label 3\b"):
        ch.run("exp", c=C_EXP, s=tmp_path / "s.exp", IRS=3, ISW=-1)


def test_irs_without_solutions_or_unknown_label_names_irs(exp_labels, tmp_path):
    with pytest.raises(ConstantsError, match="IRS") as info:
        ch.run("exp", c=C_EXP, IRS=3)
    assert info.value.key == "IRS"
    with pytest.raises(ConstantsError, match="IRS") as info:
        ch.run("exp", c=C_EXP, IRS=99, s=exp_labels)
    assert info.value.key == "IRS" and "99" in str(info.value)
