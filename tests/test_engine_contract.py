"""The contract between Python and the engine, and the engine's failure paths.

- settings cross by name (settings.f90 refuses a missing or unknown name),
  with one set of defaults (constants.DEFAULTS);
- every setting is checked for finiteness and range twice: by
  constants.validate (ConstantsError naming key, file and line) and by the
  engine's check_settings (called here directly, past the Python checks);
  a run that would need too much memory is refused before anything is
  allocated; nothing hangs (DS=nan used to);
- failure paths, each forced: an event whose location fails (a trial point
  in a NaN trap) is reported as not located, never typed LP/BP/UZ at an
  unconverged point; a Jacobian that cannot be factored at the start, when
  confirming an event or after a mesh adaption is reported or handled;
- the engine releases the GIL (another thread runs during a run) and Ctrl-C
  keeps what was computed, raised as a KeyboardInterrupt.
"""

import copy
import ctypes
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import sympy

import coathanger as ch
from coathanger import engine
from coathanger.compile import _BCND_T
from coathanger.constants import DEFAULTS, ConstantsError
from coathanger.runner import NoConvergenceWarning, problem
from coathanger.symbolic import Model

DEMOS = Path(__file__).resolve().parents[1] / "demos"
C_EXP, C_BVP = DEMOS / "c.exp", DEMOS / "c.bvp"


# ------------------------------------------------------------------ the settings contract
def exp_start(ntst=10, ncol=4):
    prob = problem("exp")
    t = np.linspace(0.0, 1.0, ntst + 1)
    u, par = prob.model.starting_solution(engine.node_coordinates(t, ncol), par={})
    return prob, engine.Start(t=t, ncol=ncol, u=u, par=par)


GOOD = {"NTST": 10, "NCOL": 4, "NMX": 20, "DS": 0.01, "DSMIN": 0.001, "DSMAX": 0.2}


def run_direct(**settings):
    """The engine with these settings (and AUTO's defaults), no Python validation."""
    prob, start = exp_start()
    return engine.run_engine(prob, dict(GOOD, **settings), [1], start, engine.START_FRESH)


def test_defaults_are_autos_and_only_in_constants():
    for key in engine.INT_KEYS + engine.REAL_KEYS:
        # derived by the runner: STOP's counts, and IPS from the problem's
        # type (constants.validate; a direct engine call is a BVP, IPS 4)
        if key not in ("STOP_BP", "STOP_LP", "IPS"):
            assert engine._setting({}, key) == DEFAULTS[key]
    # AUTO-07p's values (main.f90 INIT), where constants.py and settings_t disagreed
    assert (DEFAULTS["NTST"], DEFAULTS["DSMIN"], DEFAULTS["ITMX"]) == (20, 0.005, 9)
    # settings_t declares its fields without initial values
    text = (Path(__file__).resolve().parents[1] / "fortran/engine/settings.f90").read_text()
    decl = text[text.index("type, public :: settings_t"):text.index("end type settings_t")]
    assert "=" not in "\n".join(line.split("!")[0] for line in decl.splitlines())
    # a run with nothing set takes the defaults: NMX = 0 (AUTO: no limit) is the engine's refusal
    branch, stats, status, message = run_direct(NMX=None)
    assert status == engine.STATUS_INPUT and message.startswith("NMX = 0")


def call_engine(int_names, ivalues, real_names, rvalues):
    """run_continuation with hand-made name lists (the contract's guard)."""
    core = engine._core_api()
    prob, start = exp_start()
    run = core.coathanger_api.continuation_run()
    u0 = np.asfortranarray(start.u.T)
    core.coathanger_api.run_continuation(
        run, prob.func_addr, prob.bcnd_addr, prob.icnd_addr, 2, 2, 0, prob.npar, prob.npar, 1,
        np.array([1], np.int32), int_names, np.array(ivalues, np.int32), real_names,
        np.array(rvalues, float), np.ones(prob.npar), np.ones(2), 0, np.zeros(1, np.int32),
        np.zeros(1), np.zeros(1, np.int32), 0, 10, 4, u0.shape[1], start.t, u0,
        np.asarray(start.par, float), np.zeros_like(u0), np.zeros(1), 0, np.zeros(1, np.int32),
        *engine._linearisation_args(None))
    return int(run.status), str(engine._text(run.message)).strip()


def settings_lists(**change):
    values = {k: engine._setting(dict(GOOD, NMX=20), k) for k in engine.INT_KEYS + engine.REAL_KEYS}
    values.update(change)
    ints = [k for k in values if k in engine.INT_KEYS or k.startswith("I_")]
    reals = [k for k in values if k not in ints]
    return " ".join(ints), [values[k] for k in ints], " ".join(reals), [values[k] for k in reals]


def test_settings_cross_by_name_in_any_order():
    names_i, vi, names_r, vr = settings_lists()
    status, _ = call_engine(names_i, vi, names_r, vr)
    assert status == engine.STATUS_OK
    rev = lambda names, values: (" ".join(names.split()[::-1]), values[::-1])
    status, _ = call_engine(*rev(names_i, vi), *rev(names_r, vr))
    assert status == engine.STATUS_OK


def test_a_missing_or_unknown_setting_name_is_refused():
    names_i, vi, names_r, vr = settings_lists()
    status, message = call_engine(names_i.replace("NTST", "NTSX"), vi, names_r, vr)
    assert status == engine.STATUS_INPUT and message == "integer setting NTST not given"
    status, message = call_engine(names_i + " I_EXTRA", vi + [1], names_r, vr)
    assert status == engine.STATUS_INPUT and message == "unknown integer setting I_EXTRA"
    status, message = call_engine(names_i, vi, names_r.replace("DSMAX", ""), vr[:-1])
    assert status == engine.STATUS_INPUT and message == "real setting DSMAX not given"


# ------------------------------------------------------------------ the engine's own checks
NAN = float("nan")
ENGINE_REFUSES = [
    (dict(DS=NAN), "DS ="), (dict(DS=0.0), "DS ="), (dict(DSMAX=NAN), "DSMAX ="),
    (dict(DSMIN=NAN), "DSMIN ="), (dict(DSMIN=0.5), "DSMAX ="), (dict(DS=float("inf")), "DS ="),
    (dict(EPSL=0.0), "EPSL ="), (dict(EPSU=-1.0), "EPSU ="), (dict(EPSS=NAN), "EPSS ="),
    (dict(ITNW=0), "ITNW ="), (dict(NWTN=-1), "NWTN ="), (dict(NMX=-1), "NMX ="),
    (dict(NPR=-1), "NPR ="), (dict(NCOL=8), "NCOL ="), (dict(NTST=0), "NTST ="),
    (dict(IAD=-1), "IAD ="), (dict(RL0=NAN), "RL0"), (dict(RL0=2.0, RL1=1.0), "RL0 < RL1"),
    (dict(A1=NAN), "A0 < A1"), (dict(DS=0.5), "DSMIN <= |DS| <= DSMAX"),
]


@pytest.mark.parametrize("change, words", ENGINE_REFUSES)
def test_the_engine_refuses_bad_settings_before_running(change, words):
    t0 = time.perf_counter()
    branch, stats, status, message = run_direct(**change)
    assert status == engine.STATUS_INPUT and words in message, message
    assert len(branch) == 0 and time.perf_counter() - t0 < 30


def test_the_engine_refuses_a_non_finite_start_and_a_bad_mesh():
    prob, start = exp_start()
    start.u = np.array(start.u)
    start.u[3, 0] = np.nan
    _, _, status, message = engine.run_engine(prob, GOOD, [1], start, engine.START_FRESH)
    assert status == engine.STATUS_INPUT and "not finite" in message
    prob, start = exp_start()
    start.t = start.t[::-1].copy()
    _, _, status, message = engine.run_engine(prob, GOOD, [1], start, engine.START_FRESH)
    assert status == engine.STATUS_INPUT and "mesh is not increasing" in message


def test_too_much_memory_is_refused_before_allocating():
    """Python refuses it with the file and line; the engine on its own too."""
    prob, start = exp_start()
    nbytes, limit = engine.workspace_estimate(prob, 10**8, 4, 1)
    assert nbytes > limit > 1e9
    small, _ = engine.workspace_estimate(prob, 400, 4, 1)
    assert small < 1e7
    with pytest.raises(ConstantsError, match="NTST = 100000000") as info:
        engine.run_engine(prob, dict(GOOD, NTST=10**8), [1], start, engine.START_FRESH)
    assert info.value.key == "NTST"
    names_i, vi, names_r, vr = settings_lists(NTST=10**8)
    status, message = call_engine(names_i, vi, names_r, vr)
    assert status == engine.STATUS_INPUT and "NTST = 100000000" in message and "bytes" in message


# ------------------------------------------------------------------ Python's checks (file, line)
PYTHON_REFUSES = [
    ("DS", "nan"), ("DSMAX", "nan"), ("DSMIN", "inf"), ("DS", "0"), ("DSMIN", "0.5"),
    ("EPSL", "-1"), ("EPSU", "0"), ("EPSS", "nan"), ("ITNW", "0"), ("NMX", "-1"),
    ("NWTN", "-2"), ("ISW", "3"), ("NPR", "-5"), ("RL0", "nan"), ("A1", "-1.7976931348623157e308"),
    ("NTST", "3000000000"), ("NTST", "100000000"),
]


@pytest.mark.parametrize("key, value", PYTHON_REFUSES)
def test_bad_values_name_key_file_and_line(tmp_path, key, value):
    text = C_EXP.read_text()
    path = tmp_path / "c.bad"
    path.write_text(text + f"\n{key} = {value}\n")
    line = len(path.read_text().splitlines())
    with pytest.raises(ConstantsError) as info:
        ch.run("exp", c=path)
    msg = str(info.value)
    expected_key = {"DSMIN": "DSMAX", "A1": "A0"}.get(key, key) if value in ("0.5", "-1.7976931348623157e308") \
        else key
    assert info.value.key == expected_key and str(path) in msg, msg
    if expected_key == key:
        assert f"line {line}" in msg, msg
    # as an override: named as such, not as the file
    with pytest.raises(ConstantsError) as info:
        ch.run("exp", c=C_EXP, **{key: float(value) if "." in value or "e" in value or "n" in value
                                  else int(value)})
    assert info.value.key == expected_key


def test_uzr_and_par_values_must_be_finite():
    with pytest.raises(ConstantsError, match="finite"):
        ch.run("exp", c=C_EXP, UZR={1: [NAN]})
    with pytest.raises(ConstantsError, match="finite"):
        ch.run("exp", c=C_EXP, PAR={1: float("inf")})
    with pytest.raises(ConstantsError, match="THL"):
        ch.run("exp", c=C_EXP, THL={1: -1.0})


@pytest.mark.parametrize("override", ["DS=nan", "DSMAX=nan", "DS=0", "NTST=100000000"])
def test_cli_gives_one_clear_line_and_never_hangs(tmp_path, override):
    res = subprocess.run([sys.executable, "-m", "coathanger.cli", "run", "exp", "-c", str(C_EXP),
                          "--out", str(tmp_path / "x"), override],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode != 0
    assert override.split("=")[0] in res.stderr and "Traceback" not in res.stderr, res.stderr


# ------------------------------------------------------------------ failure paths
def trap_fold():
    """u' = 0, u(0)^2 + lam - 1 + w sqrt((u(0) - c)^2 - e) = 0: constant
    solutions on lam = 1 - u^2 (w = 0), a fold at u = 0, lam = 1. The trap
    term is 0 where (u - c)^2 > e and NaN (0 * NaN) where |u - c| < sqrt(e):
    a point there cannot converge. e < 0: no trap."""
    return Model("trapfold", unames=["u"], parnames=["lam", "w", "e", "c"],
                 f=lambda u, p: [sympy.Integer(0)],
                 bc=lambda u0, u1, p: [u0.u**2 + p.lam - 1 + p.w * sympy.sqrt((u0.u - p.c)**2 - p.e)],
                 start=[-1.0], defaults={"lam": 0.0, "w": 0.0, "e": -1.0, "c": 0.0})


def trap_bvp():
    """AUTO's bvp (problems/bvp.py: branch points at lambda = 1, 2, ... on
    the trivial branch) with a trap w sqrt((lambda - 1)^2 - e) in u2': NaN
    where |lambda - 1| < sqrt(e)."""
    return Model("trapbvp", unames=["u1", "u2"], parnames=["lambda", "mean", "w", "e"],
                 f=lambda u, p: [u.u2, -(p["lambda"] * sympy.pi) ** 2 * u.u1 + u.u1 ** 2
                                 + p.w * sympy.sqrt((p["lambda"] - 1) ** 2 - p.e)],
                 bc=lambda u0, u1, p: [u0.u1, u1.u1], ic=lambda u, p: [u.u1 - p.mean],
                 start=[0, 0], defaults={"lambda": 0.03, "mean": 0.0, "w": 0.0, "e": -1.0})


#: Fixed steps of 0.1 in arclength: the converged points miss the traps
#: (|u - c|, |lam| > 2e-3, asserted below); the location's trials do not.
FIXED = dict(ICP=["lam"], NTST=4, NCOL=2, DS=0.1, DSMIN=0.1, DSMAX=0.1, IADS=0, IAD=0, NMX=30)


def run_caught(model, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = ch.run(model, **kw)
    return r[0], [w for w in caught]


@pytest.fixture(scope="module")
def fold_model():
    return trap_fold()


def test_located_fold_without_the_trap(fold_model):
    b, caught = run_caught(fold_model, ISP=0, **FIXED)
    assert not caught
    lp = [i for i in range(len(b)) if b.ty[i] == 5]
    assert len(lp) == 1
    assert abs(b.par[lp[0], 0] - 1.0) < 1e-9 and abs(b.u0[lp[0], 0]) < 1e-4


def test_a_fold_that_cannot_be_located_is_reported_not_typed_lp(fold_model):
    b, caught = run_caught(fold_model, ISP=0, PAR={"e": 1e-6}, **FIXED)
    notes = [w for w in caught if issubclass(w.category, engine.EventNotLocatedWarning)]
    assert len(notes) == 1 and "LP between points" in str(notes[0].message)
    assert "not located: NaN" in str(notes[0].message)
    assert 5 not in b.ty                                    # no LP anywhere
    u, lam = b.u0[:, 0], b.par[:, 0]
    np.testing.assert_allclose(lam, 1 - u**2, atol=1e-9)    # every point converged
    assert np.all(np.abs(u) > 2e-3)                         # none in the trap
    after = int(np.argmax(u > 0))                           # past the fold, labelled
    assert b.ty[after] == 4 and b.lab[after] > 0 and after > 5
    assert b.ty[-1] == 9 and len(b) == 30                   # the run went on to NMX


def test_a_user_value_that_cannot_be_located_is_reported(fold_model):
    """UZR on the free parameter is located by a pinned Newton solve; that
    fails in the trap, so does the regula falsi it falls back to."""
    c = -math.sqrt(0.5)              # u at lam = 0.5 before the fold (after it: +sqrt(0.5))
    good, caught = run_caught(fold_model, ISP=0, ILP=0, UZR={"lam": [0.5]}, PAR={"c": c}, **FIXED)
    uz = good.ty == -4
    assert not caught and list(good.u0[uz, 0].round(12)) == [round(c, 12), round(-c, 12)]
    b, caught = run_caught(fold_model, ISP=0, ILP=0, UZR={"lam": [0.5]}, PAR={"c": c, "e": 1e-6},
                           **FIXED)
    notes = [w for w in caught if issubclass(w.category, engine.EventNotLocatedWarning)]
    assert len(notes) == 1 and "UZ between points" in str(notes[0].message)
    uz = b.ty == -4
    assert list(b.u0[uz, 0].round(12)) == [round(-c, 12)]   # only the one outside the trap
    np.testing.assert_allclose(b.par[:, 0], 1 - b.u0[:, 0]**2, atol=1e-9)


def test_a_branch_point_that_cannot_be_located_is_reported():
    model = trap_bvp()
    run = dict(ICP=["lambda", "mean"], NTST=10, NCOL=4, DS=0.2, DSMIN=0.2, DSMAX=0.2, IADS=0,
               NMX=8, ISP=2, ILP=1)
    good, caught = run_caught(model, **run)
    assert not caught and list(good.ty).count(6) == 1
    assert abs(good.par[list(good.ty).index(6), 0] - 1) < 1e-8
    b, caught = run_caught(model, PAR={"e": 1e-6}, **run)
    notes = [w for w in caught if issubclass(w.category, engine.EventNotLocatedWarning)]
    assert len(notes) == 1 and "BP between points" in str(notes[0].message), notes
    assert 6 not in b.ty and len(b) == 8
    assert np.all(np.abs(b.par[:, 0] - 1) > 2e-3) and b.par[-1, 0] > 1.2
    assert b.ty[list(b.par[:, 0] > 1).index(True)] == 4      # labelled just past it


class JacobianFault:
    """A compiled problem whose boundary routine gets a NaN in its Jacobian
    on call number `bad` (counting calls with ijac >= 1, from 1); every call
    is logged as (ijac, par[0], u0[0]). Residuals are never touched, so
    only the factorisations the engine makes see the fault."""

    def __init__(self, prob, bad=None):
        self.prob = copy.copy(prob)
        self.bad, self.count, self.log = bad, 0, []
        real = prob._bcnd
        npar = prob.npar

        def bcnd(ndim, u0, u1, npar_, par, nbc, ijac, fb, d0, d1, dp):
            real(ndim, u0, u1, npar_, par, nbc, ijac, fb, d0, d1, dp)
            self.log.append((ijac, par[0], u0[0]))
            if ijac >= 1:
                self.count += 1
                if self.count == self.bad:
                    d0[0] = float("nan")

        self._callback = _BCND_T(bcnd)           # kept alive as long as the problem
        self.prob.bcnd_addr = ctypes.cast(self._callback, ctypes.c_void_p).value
        self.prob._fault = self


def jacobian_calls(fault):
    return [(p, u) for ijac, p, u in fault.log if ijac >= 1]


def test_a_jacobian_that_cannot_be_factored_at_the_start_is_reported(fold_model):
    probe = JacobianFault(problem(fold_model))
    ch.run(probe.prob, ISP=0, **FIXED)
    calls = jacobian_calls(probe)
    # At the start (exact already): Newton's factorisation, that of the
    # converged point after a roundoff-sized correction; the continuation row
    # is bordered onto it (no new Jacobian). The last call before the first
    # step's (at another lam).
    k = next(i for i in range(len(calls)) if calls[i] != calls[0])
    assert k >= 1
    fault = JacobianFault(problem(fold_model), bad=k)
    with pytest.warns(NoConvergenceWarning, match="starting solution did not converge: NaN in the Jacobian"):
        r = ch.run(fault.prob, ISP=0, **FIXED)
    assert len(r[0]) == 0 and fault.count == k


@pytest.mark.parametrize("which", ["before", "after"])
def test_a_jacobian_that_cannot_be_factored_to_confirm_an_event_ends_in_mx(fold_model, which):
    # NWTN = 1: a step's factorisation is that of its predictor, so a crossing
    # is confirmed with both ends refactored (with full Newton it is that of
    # the converged point already, and nothing is refactored).
    chord = dict(FIXED, NWTN=1)
    probe = JacobianFault(problem(fold_model))
    ref = ch.run(probe.prob, ISP=0, **chord)[0]
    calls = jacobian_calls(probe)
    lp = list(ref.ty).index(5)
    before = (ref.par[lp - 1, 0], ref.u0[lp - 1, 0])
    # The confirmation refactors at the point before the fold (the first
    # factorisation at a recorded point after the start), then after the step.
    k = next(i for i in range(2, len(calls)) if calls[i] == before)
    fault = JacobianFault(problem(fold_model), bad=k + 1 + (which == "after"))
    with pytest.warns(NoConvergenceWarning, match="confirm an event.*NaN"):
        b = ch.run(fault.prob, ISP=0, **chord)[0]
    assert b.ty[-1] == -9 and 5 not in b.ty and len(b) == lp + 1
    np.testing.assert_array_equal(b.par[:-1], ref.par[:lp])  # the branch so far, unchanged
    np.testing.assert_array_equal(b.par[-1], ref.par[lp - 1])


def test_a_crossing_seen_with_factorisations_at_the_points_is_not_refactored(fold_model):
    """Full Newton (NWTN = 3): the factorisation of a step is that of its
    converged point (the last correction is roundoff), so the fold's crossing
    needs no confirmation: no Jacobian at the point before it. The fold is
    the one the chord run (NWTN = 1, confirmed by refactoring) locates."""
    probe = JacobianFault(problem(fold_model))
    ref = ch.run(probe.prob, ISP=0, **FIXED)[0]
    lp = list(ref.ty).index(5)
    assert (ref.par[lp - 1, 0], ref.u0[lp - 1, 0]) not in jacobian_calls(probe)
    chord = ch.run(fold_model, ISP=0, **dict(FIXED, NWTN=1))[0]
    lp_chord = list(chord.ty).index(5)
    assert abs(ref.par[lp, 0] - 1.0) < 1e-9 and abs(chord.par[lp_chord, 0] - 1.0) < 1e-9


def test_a_jacobian_that_cannot_be_factored_after_mesh_adaption_keeps_the_mesh():
    """bvp's branch from BP1 (BP detection, IAD=3): after a new mesh the BP
    test's reference is refactored at the same point; if that fails the old
    mesh is kept and the run goes on."""
    trivial = ch.run("bvp", c=C_BVP, NMX=10)[0]
    switch = dict(ISW=-1, NMX=12, DSMAX=0.5)
    probe = JacobianFault(problem("bvp"))
    ref = ch.run(trivial.solutions[1], problem=probe.prob, **switch)[0]
    assert trivial.solutions[1].ty_name == "BP" and list(ref.ty[1:-1]) == [0] * (len(ref) - 2)
    calls = jacobian_calls(probe)
    # Every third step a new mesh: a factorisation at a recorded regular
    # point (Newton's happen at predictors, off the branch).
    at_points = [i for i, (p, u) in enumerate(calls) if p in set(ref.par[1:-1, 0])]
    assert len(at_points) >= 2
    k = at_points[0]
    pt = list(ref.par[:, 0]).index(calls[k][0])
    fault = JacobianFault(problem("bvp"), bad=k + 1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        b = ch.run(trivial.solutions[1], problem=fault.prob, **switch)[0]
    assert fault.count > k + 1 and len(b) == len(ref)      # the run went on
    np.testing.assert_array_equal(b.par[:pt + 1], ref.par[:pt + 1])
    assert not np.array_equal(b.par[pt + 1:], ref.par[pt + 1:])  # on the old mesh from there
    np.testing.assert_allclose(b.par, ref.par, rtol=1e-3, atol=1e-3)  # the same branch


# ------------------------------------------------------------------ GIL and Ctrl-C
LONG = dict(c=C_EXP, NTST=300, NMX=100000, UZR={}, DSMAX=0.05, RL1=1e9, IAD=0, ILP=0)


def _run_with_ticker(nmx):
    """A run of NMX steps with a thread ticking beside it: (run, t0, t1, ticks)."""
    ticks, stop = [], threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.002)

    th = threading.Thread(target=ticker)
    t0 = time.perf_counter()
    th.start()
    r = ch.run("exp", **dict(LONG, NMX=nmx))
    t1 = time.perf_counter()
    stop.set()
    th.join()
    return r, t0, t1, ticks


def test_another_thread_runs_during_a_run():
    ch.run("exp", c=C_EXP, NMX=3)                          # compiled, loaded
    # a run long enough to see the ticker's gaps, whatever the machine's speed
    for nmx in (150, 300, 600, 1200, 2400):
        r, t0, t1, ticks = _run_with_ticker(nmx)
        if t1 - t0 > 0.5:
            break
    assert len(r[0]) == nmx and t1 - t0 > 0.5
    inside = [t for t in ticks if t0 < t < t1]
    gaps = np.diff([t0] + inside + [t1])
    # with the GIL held through the run the ticker would stop for all of it
    assert len(inside) > 50 and gaps.max() < 0.5 * (t1 - t0), (len(inside), gaps.max(), t1 - t0)


def test_ctrl_c_keeps_the_branch_and_raises_keyboard_interrupt(tmp_path):
    script = tmp_path / "long_run.py"
    script.write_text(textwrap.dedent(f"""
        import signal, sys, time
        # the standard handler even if the test runner was started with SIGINT ignored
        signal.signal(signal.SIGINT, signal.default_int_handler)
        import coathanger as ch
        ch.run("exp", c={str(C_EXP)!r}, NMX=3)
        print("running", flush=True)
        try:
            ch.run("exp", **{dict(LONG, c=str(C_EXP))!r})
            print("finished")
        except KeyboardInterrupt as exc:
            d = exc.diagram
            b = d[0]
            print("interrupted", type(exc).__name__, len(b), int(b.ty[-1]), d.status,
                  d.solutions[-1].label, int(b.pt[-1]), flush=True)
            # the partial branch restarts
            r = ch.run(d.solutions[-1], NMX=5)
            print("restarted", len(r[0]), flush=True)
    """))
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "running"
        time.sleep(3.0)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    words = out.split()
    assert words[:2] == ["interrupted", "Interrupted"], out
    npts, ty, status, label, pt = map(int, words[2:7])
    assert npts > 10 and ty == 9 and status == engine.STATUS_CANCELLED and label > 0 and pt == npts
    assert "restarted 5" in out
    assert "Traceback" not in err and "Fatal" not in err and "corrupted" not in err


def _wait_for_extension(proc, timeout=180.0):
    """Until the child has loaded the compiled extension (Linux: /proc/PID/maps), so an
    interrupt reaches the run and not the imports; elsewhere a fixed 20 s."""
    maps = f"/proc/{proc.pid}/maps"
    if not os.path.exists(maps):
        time.sleep(20.0)
        return
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout and proc.poll() is None:
        try:
            with open(maps) as fh:
                if "_core" in fh.read():
                    return
        except OSError:
            pass
        time.sleep(0.2)
    raise AssertionError(f"the CLI did not load the extension in {timeout:g} s")


def test_ctrl_c_in_the_cli_writes_the_points_computed(tmp_path):
    out = tmp_path / "out"
    args = [sys.executable, "-m", "coathanger.cli", "run", "exp", "-c", str(C_EXP), "--out", str(out)]
    args += [f"{k}={v}" for k, v in LONG.items() if k != "c"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_extension(proc)   # start-up (imports) over: slow on a loaded machine
        time.sleep(5.0)             # then well into the long run
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    b = (out / "b.exp").read_text()
    assert (out / "s.exp").stat().st_size > 0 and len(b.splitlines()) > 10
