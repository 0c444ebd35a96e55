#!/usr/bin/env python3
"""Periodic orbits (IPS=2): time per point against AUTO-07p at equal accuracy, and the cost in NTST and NDIM.

Part 1, AUTO's demos, each run by both tools with AUTO's constants file and
the same overrides, over a ladder of NTST:

* ``ab``: c.ab.3 from the HB of c.ab.1 / c.ab.2 (the demo's ab.auto), up to
  the period 30 (UZSTOP; the homoclinic end beyond is not compared);
* ``lor``: c.lor.1 from the data file of coathanger.problems.lor
  (write_starting_orbit: the orbit at r = 280 closed by shooting);
* ``tor``: c.tor.2 from the HB of c.tor.1 up to the period 16 (UZSTOP; past
  its first LP and BP, before the long periods toward the homoclinic end).

Each run gets a UZ point at a fixed value of one coordinate (ab: the period
PAR(11) = 15, where PAR(1) hardly moves; lor: r = 250; tor: nu = -0.7), and
its error there is measured against the independent shooting reference
(tests/reference/periodic_shooting.py, multiple shooting with the
variational equations, DOP853 at 1e-12): the other coordinate (ab: PAR(1);
lor, tor: the period), relative, and the modulus of the largest nontrivial
Floquet multiplier, relative to max(1, |mu|). The reference is computed at
the target and at target * (1 + 1e-6) and taken linearly at the tool's own
value of the fixed coordinate (UZ location leaves it off the target by up to
~1e-7 relative; the quadratic term is below 1e-12). AUTO's values are read
from its s-file (11 significant digits) and d-file (multipliers, 6 digits):
floors of ~1e-11 and ~1e-6 on its measurable errors. Per tool, the table
also gives, for a few error levels, the least time per point over the NTST
that reach it ("equal accuracy").

Part 2, the cost in NTST and NDIM: a chain of n diffusively coupled Hopf
oscillators with shear (NDIM = 2n), generated at run time as a coathanger
Model and, for AUTO, emitted with coathanger.symbolic.generate_auto07p and
auto07p_constants:

    x_i' = mu x_i - (omega + b r_i^2) y_i - r_i^2 x_i + k (x_{i-1} - 2 x_i + x_{i+1})
    y_i' = (omega + b r_i^2) x_i + mu y_i - r_i^2 y_i + k (y_{i-1} - 2 y_i + y_{i+1})

(r_i^2 = x_i^2 + y_i^2, free ends x_0 = x_1, x_{n+1} = x_n). Its in-phase
orbit is exact: x_i + i y_i = sqrt(mu) exp(i (omega + b mu) t), period
2 pi / (omega + b mu), stable for every k > 0 (multipliers exp(-l_j T) and
exp(-(l_j + 2 mu) T), l_j = 4 k sin^2(pi j / 2n)). Both tools start from it
written as a data file (dat=) at mu = 0.2 and take the same 20 steps in mu
(DS = DSMAX = 0.05); the error is the largest relative period error over
the branch against the exact period.

Timing (OMP_NUM_THREADS=1; each setting repeated --repeat times, at least 3,
the two tools taking turns, the best kept): coathanger "engine" =
RunStats.seconds (the Fortran engine call), "wall" = the coathanger.run
call; AUTO "engine" = its own "Total Time" (3 digits; includes writing
fort.7/8/9), "wall" = the run() call in an AUTO script (process start and
AUTO's Python parsing included). Time per point = engine seconds / rows of
the branch (the start included; located special points cost extra solves in
both tools and are not counted as points). AUTO runs coathanger's emitted
equations (exact derivatives: JAC=1 for AUTO; the demos' files say JAC=0,
which would give AUTO finite-difference Jacobians). The load average is
printed per setting and over each table: on a loaded machine the times
mean little.

    python benchmarks/periodic_vs_auto07p.py --quick
    python benchmarks/periodic_vs_auto07p.py --repeat 5 --json out/periodic_vs_auto07p.json

A benchmark, not a test.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import math
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DEMOS = ROOT / "demos"
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "tests"))

import _auto07p  # noqa: E402
from _common import busy_fraction, write_json  # noqa: E402
from auto07p import d_file_multipliers  # noqa: E402

#: relative offset of the second reference point (the slope for the tool's own fixed coordinate)
REF_DELTA = 1e-6
#: the shooting reference's integration tolerance
REF_TOL = 1e-12
#: the error levels of the "equal accuracy" summary
LEVELS = (1e-4, 1e-6, 1e-8)

# name: AUTO's constants file, how the run starts, the fixed coordinate (index
# into PAR, 10 = the period) and its value at the UZ, the measured coordinate,
# the overrides of both tools, the reference's shooting segments, NTST ladders
DEMO_CASES = {
    "ab": {"constants": "c.ab.3", "fixed": 10, "target": 15.0, "measured": 0, "segments": 8,
           "over": {"UZSTOP": {11: 30.0}}, "ntst": (10, 20, 35, 70, 140), "quick": (20, 70)},
    "lor": {"constants": "c.lor.1", "fixed": 0, "target": 250.0, "measured": 10, "segments": 4,
            "over": {}, "ntst": (5, 10, 20, 40, 80), "quick": (10, 20)},
    "tor": {"constants": "c.tor.2", "fixed": 0, "target": -0.7, "measured": 10, "segments": 8,
            "over": {"NMX": 400, "UZSTOP": {11: 16.0}}, "ntst": (12, 25, 50, 100), "quick": (25, 50)},
}

CHAIN_NDIMS = (2, 4, 8, 16, 30, 60)
CHAIN_NTSTS = (10, 20, 40, 80, 160)
CHAIN_QUICK_NDIMS = (2, 6, 10)
CHAIN_QUICK_NTSTS = (10, 20)
CHAIN_NDIM_AT = 10           # NDIM of the NTST ladder
CHAIN_NTST_AT = 20           # NTST of the NDIM ladder
CHAIN_PAR = {"mu": 0.2, "omega": 1.0, "b": 0.5, "k": 0.5}
CHAIN_CONSTANTS = {"IPS": 2, "IRS": 0, "ICP": [1, 11], "NCOL": 4, "IAD": 3, "ISP": 2, "ILP": 1,
                   "ISW": 1, "NMX": 21, "NPR": 1000, "ITMX": 8, "ITNW": 5, "NWTN": 3,
                   "EPSL": 1e-7, "EPSU": 1e-7, "EPSS": 1e-5, "DS": 0.05, "DSMIN": 1e-3, "DSMAX": 0.05,
                   "IADS": 1, "THL": {11: 0.0}, "THU": {}}


def log(*a):
    """Print to stderr, flushed.

    Parameters
    ----------
    *a
        What to print.
    """
    print(*a, file=sys.stderr, flush=True)


def fmt(v, spec="{:.3g}"):
    """A number for the tables: '-' for None or a non-finite float.

    Parameters
    ----------
    v : float or None
        The number.
    spec : str, optional
        Its format.

    Returns
    -------
    str
        The text.
    """
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else spec.format(v)


def print_table(head, rows):
    """Print a table, columns left-aligned to their widest entry.

    Parameters
    ----------
    head : list of str
        The headers.
    rows : list of list of str
        The rows.
    """
    w = [max(len(x) for x in col) for col in zip(head, *rows)]
    print("  ".join(h.rjust(n) for h, n in zip(head, w)))
    print("  ".join("-" * n for n in w))
    for r in rows:
        print("  ".join(x.rjust(n) for x, n in zip(r, w)))


# ---------------------------------------------------------------- the chain

def chain_model(ndim):
    """The chain of ndim / 2 coupled Hopf oscillators with shear (the module's docstring) as a Model.

    Parameters
    ----------
    ndim : int
        NDIM, even and at least 2.

    Returns
    -------
    Model
        ``cyc_chainNDIM`` with CHAIN_PAR's parameters.

    Raises
    ------
    ValueError
        If NDIM is odd or below 2.
    """
    from coathanger.symbolic import Model
    if ndim < 2 or ndim % 2:
        raise ValueError(f"chain: NDIM = {ndim}, must be even and at least 2")
    n = ndim // 2
    unames = [f"{c}{i}" for i in range(1, n + 1) for c in ("x", "y")]

    def f(u, p):
        x = [getattr(u, f"x{i}") for i in range(1, n + 1)]
        y = [getattr(u, f"y{i}") for i in range(1, n + 1)]
        out = []
        for i in range(n):
            lo, hi = max(i - 1, 0), min(i + 1, n - 1)
            r2 = x[i] ** 2 + y[i] ** 2
            om = p.omega + p.b * r2
            out.append(p.mu * x[i] - om * y[i] - r2 * x[i] + p.k * (x[lo] - 2 * x[i] + x[hi]))
            out.append(om * x[i] + p.mu * y[i] - r2 * y[i] + p.k * (y[lo] - 2 * y[i] + y[hi]))
        return out

    return Model(f"cyc_chain{ndim}", unames=unames, parnames=list(CHAIN_PAR), f=f, start=[0] * ndim,
                 defaults=dict(CHAIN_PAR), doc=f"{n} coupled Hopf oscillators with shear (benchmark)")


def chain_period(mu):
    """The exact period of the chain's in-phase orbit, 2 pi / (omega + b mu).

    Parameters
    ----------
    mu : float
        The parameter mu.

    Returns
    -------
    float
        The period.
    """
    return 2 * math.pi / (CHAIN_PAR["omega"] + CHAIN_PAR["b"] * mu)


def write_chain_orbit(path, ndim, npoints=101):
    """The exact in-phase orbit at CHAIN_PAR's mu as a data file (t, u1 .. u_ndim), written atomically.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    ndim : int
        NDIM.
    npoints : int, optional
        The rows, over one period.
    """
    mu = CHAIN_PAR["mu"]
    period = chain_period(mu)
    t = np.linspace(0.0, period, npoints)
    ph = 2 * math.pi * t / period
    cols = [t] + [math.sqrt(mu) * (np.cos(ph) if k % 2 == 0 else np.sin(ph)) for k in range(ndim)]
    tmp = Path(str(path) + ".tmp")
    tmp.write_text("".join(" ".join(f"{v: .16e}" for v in row) + "\n" for row in np.column_stack(cols)))
    os.replace(tmp, path)


def chain_multipliers(ndim, mu):
    """The exact Floquet multipliers of the in-phase orbit at mu, by decreasing modulus.

    Parameters
    ----------
    ndim : int
        NDIM.
    mu : float
        The parameter mu.

    Returns
    -------
    ndarray, shape (ndim,)
        exp(-l_j T) and exp(-(l_j + 2 mu) T), l_j = 4 k sin^2(pi j / 2n).
    """
    n = ndim // 2
    period = chain_period(mu)
    lam = 4 * CHAIN_PAR["k"] * np.sin(np.pi * np.arange(n) / (2 * n)) ** 2
    return np.sort(np.concatenate([np.exp(-lam * period), np.exp(-(lam + 2 * mu) * period)]))[::-1]


def chain_multiplier_error(ndim, mu, got):
    """The largest difference of the moduli (sorted) from the exact multipliers.

    Parameters
    ----------
    ndim : int
        NDIM.
    mu : float
        The parameter mu.
    got : array_like, shape (ndim,), complex
        The computed multipliers.

    Returns
    -------
    float or None
        The difference; None when the counts differ.
    """
    got = np.sort(np.abs(np.asarray(got)))[::-1]
    want = chain_multipliers(ndim, mu)
    if len(got) != len(want):
        return None
    return float(np.max(np.abs(got - want)))


def chain_error(par):
    """The largest relative period error over a branch's rows.

    Parameters
    ----------
    par : array_like, shape (rows, npar)
        The branch's parameters (mu is PAR(1), the period PAR(11)).

    Returns
    -------
    float
        max |T - T_exact(mu)| / T_exact(mu).
    """
    par = np.asarray(par, float)
    exact = np.array([chain_period(m) for m in par[:, 0]])
    return float(np.max(np.abs(par[:, 10] - exact) / exact))


# ------------------------------------------------------- the shooting reference

def _segment_starts(sol, segments):
    """A solution's orbit at t = k / segments, its node values interpolated."""
    from coathanger.engine import node_coordinates
    s = node_coordinates(np.asarray(sol.mesh), sol.ncol)
    return np.array([[np.interp(k / segments, s, sol.u[:, i]) for i in range(sol.ndim)]
                     for k in range(segments)])


def _largest_nontrivial(mu):
    """|mu| of the largest nontrivial multiplier (the trivial one is listed first)."""
    mu = np.asarray(mu)
    return float(np.max(np.abs(mu[1:])))


def demo_reference(name, sol):
    """The shooting reference at the demo's target and at target (1 + REF_DELTA).

    Seeded by a coathanger solution near the target; when the period is the
    fixed coordinate, PAR(1) is found by the secant method.

    Parameters
    ----------
    name : {'ab', 'lor', 'tor'}
        The demo.
    sol : Solution
        coathanger's UZ solution near the target.

    Returns
    -------
    dict
        'x' (the fixed coordinate), 'y' (the measured one), 'mu' (|largest
        nontrivial multiplier|), two values each; 'segments', 'tol', 'par'.
    """
    from scipy.optimize import root_scalar
    from reference import periodic_models as pm
    from reference import periodic_shooting as ps
    case = DEMO_CASES[name]
    f, jac = getattr(pm, f"{name}_f"), getattr(pm, f"{name}_jac")
    npar = {"ab": 3, "lor": 3, "tor": 6}[name]
    x0, period0 = _segment_starts(sol, case["segments"]), float(sol.par[10])
    base = np.array(sol.par[:npar], float)

    def orbit(p1, guess=None):
        p = base.copy()
        p[0] = p1
        g = guess if guess is not None else (x0, period0)
        return ps.find_orbit(f, jac, g[0], g[1], p, segments=case["segments"], rtol=REF_TOL, atol=REF_TOL)

    out = {"x": [], "y": [], "mu": [], "segments": case["segments"], "tol": REF_TOL,
           "par": base.tolist()}
    for x in (case["target"], case["target"] * (1 + REF_DELTA)):
        if case["fixed"] == 0:                       # PAR(1) fixed: the period measured
            o = orbit(x)
            y = o.T
        else:                                        # the period fixed: PAR(1) by the secant method
            last = {}

            def gap(p1):
                last["o"] = orbit(p1)
                return last["o"].T - x
            p1 = float(sol.par[0])
            res = root_scalar(gap, x0=p1, x1=p1 * (1 + 1e-7), method="secant", xtol=1e-15, rtol=1e-14)
            o = orbit(res.root)
            y = res.root
        out["x"].append(float(x))
        out["y"].append(float(y))
        out["mu"].append(_largest_nontrivial(ps.floquet(f, jac, o, rtol=REF_TOL, atol=REF_TOL)))
    return out


def reference_at(ref, x):
    """The reference's measured coordinate and |mu| at x, linear through its two points.

    Parameters
    ----------
    ref : dict
        What :func:`demo_reference` returns.
    x : float
        The fixed coordinate.

    Returns
    -------
    y : float
        The measured coordinate.
    mu : float
        |largest nontrivial multiplier|.
    """
    (xa, xb), (ya, yb), (ma, mb) = ref["x"], ref["y"], ref["mu"]
    s = (x - xa) / (xb - xa)
    return ya + s * (yb - ya), ma + s * (mb - ma)


def other_parameters_differ(ref, par):
    """A message if a tool's parameters other than PAR(1) are not the reference's.

    The tolerance is 1e-10 relative: AUTO's s-file prints 11 significant
    digits.

    Parameters
    ----------
    ref : dict
        What :func:`demo_reference` returns.
    par : array_like, shape (npar,)
        The tool's parameters.

    Returns
    -------
    str or None
        The message, None when they agree.
    """
    want = np.asarray(ref["par"][1:])
    got = np.asarray(par[1:len(ref["par"])], float)
    bad = np.abs(got - want) > 1e-10 * np.maximum(1.0, np.abs(want))
    if np.any(bad):
        return f"PAR(2..) {got.tolist()} differ from the reference's {want.tolist()}"
    return None


def fill_errors(row, name, ref, sol, mu_abs):
    """Put into a row the UZ solution's coordinates and |mu|, and their errors.

    The measured coordinate's error is relative, |mu|'s relative to
    max(1, |mu|).

    Parameters
    ----------
    row : dict
        The row (updated).
    name : {'ab', 'lor', 'tor'}
        The demo.
    ref : dict
        What :func:`demo_reference` returns.
    sol : Solution
        The UZ solution.
    mu_abs : float or None
        Its |largest nontrivial multiplier|.
    """
    case = DEMO_CASES[name]
    x, y = float(sol.par[case["fixed"]]), float(sol.par[case["measured"]])
    yr, mr = reference_at(ref, x)
    row.update(x=x, y=y, mu_abs=mu_abs, err=abs(y - yr) / abs(yr),
               mu_err=None if mu_abs is None else abs(mu_abs - mr) / max(1.0, abs(mr)))
    differ = other_parameters_differ(ref, sol.par)
    if differ:
        row["message"] = differ


def demo_uz(name, diagram, row):
    """The run's UZ at the demo's target and its row in the branch.

    Parameters
    ----------
    name : {'ab', 'lor', 'tor'}
        The demo.
    diagram : BifurcationDiagram
        The run.
    row : dict
        The row; a message is put in it when there is no such UZ.

    Returns
    -------
    sol : Solution or None
        The UZ solution.
    index : int or None
        Its row.
    """
    case = DEMO_CASES[name]
    uz = [s for s in diagram.solutions if s.ty_name == "UZ"
          and abs(s.par[case["fixed"]] - case["target"]) <= 1e-3 * abs(case["target"])]
    if not uz:
        row["message"] = f"no UZ at PAR({case['fixed'] + 1}) = {case['target']}"
        return None, None
    return uz[0], int(np.flatnonzero(diagram.branches[0].lab == uz[0].label)[0])


# ---------------------------------------------------------------- coathanger

def demo_overrides(name, ntst, eps):
    """What both tools change in the demo's constants.

    NTST, the UZ at the target, the demo's own overrides, and EPSL = EPSU = eps
    unless eps is None (the file's).

    Parameters
    ----------
    name : {'ab', 'lor', 'tor'}
        The demo.
    ntst : int
        NTST.
    eps : float or None
        EPSL = EPSU.

    Returns
    -------
    dict
        The overrides.
    """
    case = DEMO_CASES[name]
    over = {"NTST": ntst, "UZR": {case["fixed"] + 1: [case["target"]]}, **case["over"]}
    if eps is not None:
        over.update(EPSL=eps, EPSU=eps)
    return over


class CoathangerDemos:
    """The demos' starts (the HBs of ab and tor; lor's data file), made once.

    Parameters
    ----------
    workdir : str or os.PathLike
        Where lor's data file and constants are written.
    """

    def __init__(self, workdir):
        import coathanger as ch
        from coathanger.problems.lor import write_starting_orbit
        self.ch = ch
        self.dir = Path(workdir)
        write_starting_orbit(self.dir / "lor.dat")
        for k in (1, 2, 3):
            shutil.copy(DEMOS / f"c.lor.{k}", self.dir / f"c.lor.{k}")
        start = ch.run("ab", c=str(DEMOS / "c.ab.1"))
        self.ab_hb = ch.run(start.solutions[5], c=str(DEMOS / "c.ab.2"))("HB")[0]
        self.tor_hb = ch.run("tor", c=str(DEMOS / "c.tor.1"))("HB")[0]

    def run(self, name, ntst, eps):
        """One run of a demo.

        Parameters
        ----------
        name : {'ab', 'lor', 'tor'}
            The demo.
        ntst : int
            NTST.
        eps : float or None
            EPSL = EPSU (None: the file's).

        Returns
        -------
        diagram : BifurcationDiagram
            The run.
        wall : float
            Its wall time.
        warnings : list of str
            The warnings it gave.
        """
        ch = self.ch
        over = demo_overrides(name, ntst, eps)
        c = str(DEMOS / DEMO_CASES[name]["constants"])
        start = {"ab": self.ab_hb, "tor": self.tor_hb}.get(name, "lor")
        if name == "lor":
            c = str(self.dir / "c.lor.1")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            t0 = time.perf_counter()
            d = ch.run(start, c=c, **over)
            wall = time.perf_counter() - t0
        return d, wall, [f"{w.category.__name__}: {w.message}"[:300] for w in caught]

    def row(self, name, ntst, eps, ref_holder):
        """One timed run of a demo as a row; the reference is computed on the first.

        Parameters
        ----------
        name : {'ab', 'lor', 'tor'}
            The demo.
        ntst : int
            NTST.
        eps : float or None
            EPSL = EPSU.
        ref_holder : dict
            {demo: reference}, filled on first use.

        Returns
        -------
        dict
            'tool', 'demo', 'NTST', 'eps', 'engine', 'wall', 'points', 'end', and at
            the UZ (:func:`fill_errors`) 'x', 'y', 'mu_abs', 'err', 'mu_err'; a
            'message' when something is missing.
        """
        case = DEMO_CASES[name]
        d, wall, caught = self.run(name, ntst, eps)
        b = d.branches[0]
        st = d[0].stats
        row = {"tool": "coathanger", "demo": name, "NTST": ntst, "eps": eps, "engine": st.seconds, "wall": wall,
               "points": len(b), "steps": st.steps, "factorisations": st.factorisations,
               "end": d.solutions[-1].ty_name if d.solutions else None, "warnings": caught}
        s, k = demo_uz(name, d, row)
        if s is None:
            return row
        if ref_holder.get(name) is None:
            log(f"  {name}: the shooting reference (segments {case['segments']}, tol {REF_TOL:g})")
            ref_holder[name] = demo_reference(name, s)
        row["trivial_err"] = float(abs(b.multipliers[k][0] - 1))
        fill_errors(row, name, ref_holder[name], s, _largest_nontrivial(b.multipliers[k]))
        return row


def coathanger_chain(ndim, ntst, workdir):
    """coathanger on the chain from its exact orbit: one run of 20 steps in mu.

    Parameters
    ----------
    ndim : int
        NDIM.
    ntst : int
        NTST.
    workdir : str or os.PathLike
        Where the data file is written (once).

    Returns
    -------
    dict
        'tool', 'NDIM', 'NTST', 'engine', 'wall', 'points', 'err' (the largest
        relative period error), 'mu_err' (the multipliers' at the last point),
        'end'.
    """
    import coathanger as ch
    model = chain_model(ndim)
    dat = Path(workdir) / f"chain{ndim}.dat"
    if not dat.exists():
        write_chain_orbit(dat, ndim)
    c = {k: v for k, v in CHAIN_CONSTANTS.items()}
    c["NTST"] = ntst
    t0 = time.perf_counter()
    d = ch.run(model, dat=dat, **c)
    wall = time.perf_counter() - t0
    b = d.branches[0]
    st = d[0].stats
    return {"tool": "coathanger", "NDIM": ndim, "NTST": ntst, "engine": st.seconds, "wall": wall,
            "points": len(b), "steps": st.steps, "err": chain_error(b.par),
            "mu_err": chain_multiplier_error(ndim, float(b.par[-1, 0]), b.multipliers[-1]),
            "end": d.solutions[-1].ty_name if d.solutions else None}


# ------------------------------------------------------------------- AUTO

class AutoDir:
    """A directory with one problem's AUTO-07p executable built (by an untimed first script).

    Parameters
    ----------
    name : str
        The problem's name (its equations are NAME.f90).
    equations : str
        The Fortran of the equations.
    files : dict of str to str
        Further files (constants, data) by name.
    prep : str
        The first script's body.
    root : str or os.PathLike
        Where the directory is made.

    Attributes
    ----------
    name : str
        The problem's name.
    dir : pathlib.Path
        The directory.

    Raises
    ------
    AutoUnavailable
        If AUTO-07p is not available.
    """

    def __init__(self, name, equations, files, prep, root):
        ok, why = _auto07p.available()
        if not ok:
            raise _auto07p.AutoUnavailable(why)
        self.name = name
        self.dir = Path(tempfile.mkdtemp(prefix=f"auto-{name}-", dir=root))
        (self.dir / f"{name}.f90").write_text(equations)
        for fn, text in files.items():
            (self.dir / fn).write_text(text)
        _auto07p.run_script(self.dir, prep + "\n_emit()\n")

    def timed(self, start, constants, over):
        """One run() with AUTO's constants file and keyword overrides, timed.

        Parameters
        ----------
        start : str
            The start's arguments in AUTO's script, with a trailing comma
            ("e='lor', " or "loadbd('hb')('HB1'), ").
        constants : str
            The constants file's suffix (c.NAME).
        over : dict
            The overrides.

        Returns
        -------
        diagram : BifurcationDiagram
            AUTO's b- and s-file, read.
        times : dict
            'engine' (AUTO's Total Time) and 'wall'.
        """
        from coathanger.autofiles import read_diagram
        for f in self.dir.glob("[bsd].out"):
            f.unlink()
        kw = ", ".join(f"{k}={v!r}" for k, v in over.items())
        body = f"r = _timed({start}c={constants!r}, {kw})\nsave(r, 'out')\n_emit()\n"
        data = _auto07p.run_script(self.dir, body)
        totals = data["total_times"]
        d = read_diagram(self.dir / "b.out", self.dir / "s.out")
        return d, {"engine": totals[-1] if totals else float("nan"), "wall": data["runs"][0]}


def auto_demo_dirs(root):
    """AUTO-07p directories for ab, lor and tor (coathanger's emitted equations, the demos' files).

    Parameters
    ----------
    root : str or os.PathLike
        Where they are made.

    Returns
    -------
    dict of str to AutoDir
        By demo.
    """
    from coathanger.problems import get_model
    from coathanger.problems.lor import write_starting_orbit
    from coathanger.symbolic import generate_auto07p
    out = {}
    files = {fn: (DEMOS / fn).read_text() for fn in ("c.ab.1", "c.ab.2", "c.ab.3")}
    out["ab"] = AutoDir("ab", generate_auto07p(get_model("ab")), files,
                        # PAR(2) = 18 exactly: AUTO's UZ of c.ab.1 leaves it 6e-7 off
                        "s = run(e='ab', c='ab.1')\nsave(run(s(6), c='ab.2', PAR={2: 18.0}), 'hb')", root)
    files = {"c.lor.1": (DEMOS / "c.lor.1").read_text()}
    tmp = Path(tempfile.mkdtemp(dir=root))
    write_starting_orbit(tmp / "lor.dat")
    files["lor.dat"] = (tmp / "lor.dat").read_text()
    out["lor"] = AutoDir("lor", generate_auto07p(get_model("lor")), files,
                         "run(e='lor', c='lor.1', NMX=2)", root)
    files = {fn: (DEMOS / fn).read_text() for fn in ("c.tor.1", "c.tor.2")}
    out["tor"] = AutoDir("tor", generate_auto07p(get_model("tor")), files,
                         "save(run(e='tor', c='tor.1'), 'hb')", root)
    return out


def auto_demo_row(adir, name, ntst, eps, ref_holder):
    """One timed AUTO-07p run of a demo as a row.

    Parameters
    ----------
    adir : AutoDir
        The demo's directory.
    name : {'ab', 'lor', 'tor'}
        The demo.
    ntst : int
        NTST.
    eps : float or None
        EPSL = EPSU.
    ref_holder : dict
        {demo: reference} (coathanger's runs compute it).

    Returns
    -------
    dict
        'tool', 'demo', 'NTST', 'eps', 'engine', 'wall', 'points', 'end', and at
        the UZ (:func:`fill_errors`) 'x', 'y', 'mu_abs', 'err', 'mu_err'; a
        'message' when something is missing.
    """
    case = DEMO_CASES[name]
    over = {**demo_overrides(name, ntst, eps), "JAC": 1}
    start = {"ab": "loadbd('hb')('HB1'), ", "tor": "loadbd('hb')('HB1'), ", "lor": "e='lor', "}[name]
    cfile = case["constants"][2:]
    d, t = adir.timed(start, cfile, over)
    b = d.branches[0]
    row = {"tool": "AUTO-07p", "demo": name, "NTST": ntst, "eps": eps, "engine": t["engine"], "wall": t["wall"],
           "points": len(b), "end": d.solutions[-1].ty_name if d.solutions else None}
    s, k = demo_uz(name, d, row)
    if s is None:
        return row
    mult = d_file_multipliers(adir.dir / "d.out", b.number, abs(int(b.pt[k])))
    mu_abs = _largest_nontrivial(mult) if len(mult) > 1 else None
    if ref_holder.get(name) is not None:
        fill_errors(row, name, ref_holder[name], s, mu_abs)
    else:
        row["message"] = "no reference (coathanger found no UZ)"
    return row


def auto_chain_dir(ndim, root):
    """An AUTO-07p directory for the chain of one size, with its data file.

    Parameters
    ----------
    ndim : int
        NDIM.
    root : str or os.PathLike
        Where it is made.

    Returns
    -------
    AutoDir
        The directory.
    """
    from coathanger.symbolic import auto07p_constants, generate_auto07p
    model = chain_model(ndim)
    c = dict(CHAIN_CONSTANTS, NTST=CHAIN_NTST_AT, dat=model.name)
    tmp = Path(tempfile.mkdtemp(dir=root))
    write_chain_orbit(tmp / "o.dat", ndim)
    files = {f"c.{model.name}": auto07p_constants(model, c), f"{model.name}.dat": (tmp / "o.dat").read_text()}
    return AutoDir(model.name, generate_auto07p(model), files,
                   f"run(e='{model.name}', c='{model.name}', NMX=2)", root)


def auto_chain(adir, ndim, ntst):
    """AUTO-07p on the chain: one timed run.

    Parameters
    ----------
    adir : AutoDir
        The chain's directory.
    ndim : int
        NDIM.
    ntst : int
        NTST.

    Returns
    -------
    dict
        'tool', 'NDIM', 'NTST', 'engine', 'wall', 'points', 'err' (the largest
        relative period error), 'mu_err' (the multipliers' at the last point),
        'end'.
    """
    d, t = adir.timed(f"e='{adir.name}', ", adir.name, {"NTST": ntst})
    b = d.branches[0]
    mult = d_file_multipliers(adir.dir / "d.out", b.number, abs(int(b.pt[-1])))
    return {"tool": "AUTO-07p", "NDIM": ndim, "NTST": ntst, "engine": t["engine"], "wall": t["wall"],
            "points": len(b), "err": chain_error(b.par),
            "mu_err": chain_multiplier_error(ndim, float(b.par[-1, 0]), mult),
            "end": d.solutions[-1].ty_name if d.solutions else None}


# ------------------------------------------------------------ taking turns

def failed_row(tool, exc, **key):
    """The row of a run that raised.

    Parameters
    ----------
    tool : str
        The tool.
    exc : Exception
        What it raised.
    **key
        The setting's keys.

    Returns
    -------
    dict
        NaN times, no points, and the failure as 'message'.
    """
    return {"tool": tool, **key, "engine": float("nan"), "wall": float("nan"), "points": 0,
            "message": f"failed: {type(exc).__name__}: {exc}"[:400]}


def interleaved(runs, repeat):
    """Several tools' runs taking turns, the fastest row of each kept.

    A B A B ...: both tools see the same load. A run that raises gives a
    :func:`failed_row`.

    Parameters
    ----------
    runs : list of tuple
        (tool, fn): ``fn()`` returns a row.
    repeat : int
        The rounds.

    Returns
    -------
    list of dict
        Per tool the row of its fastest run (engine time), with 'engine_all',
        'wall_all', 'per_point' and 'load' (the load average before and after).
    """
    load0 = os.getloadavg()[0]
    rows = {tool: [] for tool, _ in runs}
    for _ in range(repeat):
        for tool, fn in runs:
            try:
                rows[tool].append(fn())
            except Exception as exc:   # say what failed and go on
                rows[tool].append(failed_row(tool, exc))
    load1 = os.getloadavg()[0]
    out = []
    for tool, _ in runs:
        rs = rows[tool]
        good = [r for r in rs if math.isfinite(r["engine"])]
        best = dict(min(good, key=lambda r: r["engine"]) if good else rs[-1])
        best["engine_all"] = [r["engine"] for r in rs]
        best["wall_all"] = [r["wall"] for r in rs]
        if good:
            best["wall"] = min(r["wall"] for r in good)
        best["per_point"] = best["engine"] / best["points"] if best.get("points") else float("nan")
        best["load"] = [load0, load1]
        out.append(best)
    return out


def run_setting(runs, repeat, label, **key):
    """:func:`interleaved`, each row given the setting's keys, and one line of progress with the load.

    Parameters
    ----------
    runs : list of tuple
        (tool, fn) pairs.
    repeat : int
        The rounds.
    label : str
        The setting, for the progress line.
    **key
        The setting's keys (kept where a failed run left them out).

    Returns
    -------
    list of dict
        The rows.
    """
    got = interleaved(runs, repeat)
    for r in got:
        for k, v in key.items():
            r.setdefault(k, v)
    log(f"  {label}: " + " | ".join(f"{r['tool']} {fmt(r['per_point'] * 1e3)} ms/pt err "
                                    f"{fmt(r.get('err'), '{:.1e}')}" for r in got)
        + f"  (load {got[0]['load'][0]:.1f} -> {got[0]['load'][1]:.1f})")
    return got


def slopes(rows, key):
    """d log(time per point) / d log(key) between successive rows.

    Parameters
    ----------
    rows : list of dict
        The rows, in increasing ``key``.
    key : str
        'NDIM' or 'NTST'.

    Returns
    -------
    list of float or None
        None first and where a time is not positive and finite.
    """
    out = [None]
    for a, b in zip(rows, rows[1:]):
        ok = all(math.isfinite(r["per_point"]) and r["per_point"] > 0 for r in (a, b))
        out.append(math.log(b["per_point"] / a["per_point"]) / math.log(b[key] / a[key]) if ok else None)
    return out


def equal_accuracy(rows, levels=LEVELS):
    """Per error level: the least time per point over the rows that reach it.

    Parameters
    ----------
    rows : list of dict
        One tool's rows of one demo.
    levels : sequence of float, optional
        The error levels.

    Returns
    -------
    dict of str to dict or None
        {level: {'NTST', 'eps', 'per_point'}}, None where no row reaches it.
    """
    out = {}
    for lev in levels:
        ok = [r for r in rows if r.get("err") is not None and r["err"] <= lev and math.isfinite(r["per_point"])]
        best = min(ok, key=lambda r: r["per_point"]) if ok else None
        out[f"{lev:g}"] = None if best is None else {"NTST": best["NTST"], "eps": best.get("eps"),
                                                     "per_point": best["per_point"]}
    return out


def load_span(rows):
    """The least and largest load average recorded in some rows.

    Parameters
    ----------
    rows : list of dict
        Rows with 'load'.

    Returns
    -------
    tuple of float
        (min, max); NaNs when none is recorded.
    """
    flat = [x for r in rows for x in r.get("load", [])]
    return (min(flat), max(flat)) if flat else (float("nan"), float("nan"))


# ------------------------------------------------------------------- main

def main(argv=None):
    """Run parts 1 and 2 with both tools and print the tables (the load is printed throughout).

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``): --quick, --repeat, --demos,
        --eps, --no-chain, --no-auto, --json.

    Returns
    -------
    dict
        Every number (also written with --json).
    """
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="short ladders (a correctness check, not timings)")
    p.add_argument("--repeat", type=int, default=None, help="repeats per setting, at least 3 (default 5, quick 3)")
    p.add_argument("--demos", default="ab,lor,tor", help="comma-separated subset of ab,lor,tor ('' for none)")
    p.add_argument("--eps", default=None,
                   help="comma-separated EPSL = EPSU values of the demos' ladders, 'demo' for the files' "
                        "own 1e-7 (default 'demo,1e-10', quick 'demo')")
    p.add_argument("--no-chain", action="store_true", help="skip part 2")
    p.add_argument("--no-auto", action="store_true", help="coathanger only")
    p.add_argument("--json", metavar="PATH", help="write every number to PATH")
    a = p.parse_args(argv)
    repeat = a.repeat if a.repeat is not None else (3 if a.quick else 5)
    if repeat < 3:
        p.error(f"--repeat {repeat}: at least 3 repeats per setting")
    demos = [x for x in a.demos.split(",") if x]
    epss = []
    for x in (a.eps or ("demo" if a.quick else "demo,1e-10")).split(","):
        try:
            epss.append(None if x.strip() == "demo" else float(x))
        except ValueError:
            p.error(f"--eps: {x!r} is neither 'demo' nor a number")
    for x in demos:
        if x not in DEMO_CASES:
            p.error(f"--demos: unknown demo {x!r} (ab, lor, tor)")

    ok, why = (False, "--no-auto") if a.no_auto else _auto07p.available()
    root = Path(tempfile.mkdtemp(prefix="cyc-vs-auto-"))
    busy = busy_fraction()
    out = {"machine": {"loadavg": os.getloadavg(), "cpu_count": os.cpu_count(), "busy_before": busy},
           "repeat": repeat, "quick": a.quick, "auto_available": ok, "auto_unavailable_reason": why,
           "auto_blas": _auto07p.auto_blas_note() if ok else None, "ref_delta": REF_DELTA,
           "demo_cases": {k: {kk: vv for kk, vv in v.items()} for k, v in DEMO_CASES.items()},
           "chain_par": CHAIN_PAR, "chain_constants": CHAIN_CONSTANTS}
    print(f"# periodic orbits, coathanger vs AUTO-07p (OMP_NUM_THREADS=1, best of {repeat}, taking turns); "
          f"load {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs, {100 * (busy or 0):.0f}% busy before")
    if os.getloadavg()[0] > 0.5:
        print("# the machine is loaded: these times are not results (take them on a quiet machine)")
    print(f"# AUTO-07p: {out['auto_blas'] if ok else 'not run: ' + why}")

    # ---------------------------------------------------------- part 1
    demo_rows, refs = [], {}
    if demos:
        chd = CoathangerDemos(root)
        adirs = {}
        if ok:
            try:
                adirs = auto_demo_dirs(root)
            except Exception as exc:
                print(f"# AUTO-07p demo directories failed: {exc}"[:500])
        for name in demos:
            ladder = DEMO_CASES[name]["quick" if a.quick else "ntst"]
            # warm-up, and the reference (not timed), seeded by the finest run
            chd.row(name, ladder[-1], 1e-10, refs)
            for eps, ntst in ((e, n) for e in epss for n in ladder):
                runs = [("coathanger", lambda n=name, m=ntst, e=eps: chd.row(n, m, e, refs))]
                if name in adirs:
                    runs.append(("AUTO-07p", lambda n=name, m=ntst, e=eps: auto_demo_row(adirs[n], n, m, e, refs)))
                demo_rows += run_setting(runs, repeat, f"{name} EPS={eps or 'demo'} NTST={ntst}",
                                         demo=name, NTST=ntst, eps=eps)
        out["references"] = refs
        out["demos"] = demo_rows
        lo, hi = load_span(demo_rows)
        print(f"\n## Part 1: AUTO's demos, NTST ladder (load average over the table {lo:.1f} .. {hi:.1f})")
        head = ["demo", "EPSL=EPSU", "NTST", "tool", "points", "engine s", "ms/point", "wall s", "err",
                "|mu| err", "end", "load"]
        lines = []
        for r in demo_rows:
            lines.append([r["demo"], "file's" if r["eps"] is None else f"{r['eps']:g}", str(r["NTST"]), r["tool"],
                          str(r.get("points", 0)), fmt(r["engine"]),
                          fmt(r["per_point"] * 1e3), fmt(r["wall"]), fmt(r.get("err"), "{:.1e}"),
                          fmt(r.get("mu_err"), "{:.1e}"), str(r.get("end") or r.get("message", "")[:30]),
                          f"{r['load'][0]:.1f}-{r['load'][1]:.1f}"])
        print_table(head, lines)
        print("err: ab |PAR(1) - ref| / PAR(1) at the period 15; lor, tor |T - ref| / T at r = 250, nu = -0.7;")
        print("|mu| err: the largest nontrivial multiplier's modulus (AUTO's d-file: 6 digits).")
        for r in demo_rows:
            for m in ([r["message"]] if r.get("message") else []) + r.get("warnings", []):
                print(f"  {r['demo']} EPS={r['eps'] or 'demo'} NTST={r['NTST']} {r['tool']}: {m}")
        summary = {}
        print("\nequal accuracy: least ms per point reaching err <= level, over every NTST and EPSL "
              "(NTST in brackets)")
        head = ["demo", "tool"] + [f"err<={lev:g}" for lev in LEVELS]
        lines = []
        for name in demos:
            for tool in ("coathanger", "AUTO-07p"):
                rows = [r for r in demo_rows if r["demo"] == name and r["tool"] == tool]
                if not rows:
                    continue
                eq = equal_accuracy(rows)
                summary.setdefault(name, {})[tool] = eq
                lines.append([name, tool] + [
                    "-" if v is None else f"{v['per_point'] * 1e3:.3g} ({v['NTST']}"
                    + ("" if v["eps"] is None else f", {v['eps']:g}") + ")" for v in eq.values()])
        print_table(head, lines)
        out["equal_accuracy"] = summary

    # ---------------------------------------------------------- part 2
    if not a.no_chain:
        ndims = CHAIN_QUICK_NDIMS if a.quick else CHAIN_NDIMS
        ntsts = CHAIN_QUICK_NTSTS if a.quick else CHAIN_NTSTS
        ndim_at = 6 if a.quick else CHAIN_NDIM_AT
        settings = list(dict.fromkeys([(nd, CHAIN_NTST_AT) for nd in ndims] + [(ndim_at, nt) for nt in ntsts]))
        chain_rows, adirs = [], {}
        for nd, nt in settings:
            if ok and nd not in adirs:
                try:
                    adirs[nd] = auto_chain_dir(nd, root)
                except Exception as exc:
                    adirs[nd] = None
                    print(f"# AUTO-07p chain NDIM={nd} not built: {exc}"[:500])
            coathanger_chain(nd, nt, root)                   # warm-up (compiles the model)
            runs = [("coathanger", lambda nd=nd, nt=nt: coathanger_chain(nd, nt, root))]
            if adirs.get(nd) is not None:
                runs.append(("AUTO-07p", lambda nd=nd, nt=nt: auto_chain(adirs[nd], nd, nt)))
            chain_rows += run_setting(runs, repeat, f"chain NDIM={nd} NTST={nt}", NDIM=nd, NTST=nt)
        out["chain"] = chain_rows
        for title, key, sel in (("NDIM ladder at NTST %d" % CHAIN_NTST_AT, "NDIM",
                                 lambda r: r["NTST"] == CHAIN_NTST_AT and r["NDIM"] in ndims),
                                ("NTST ladder at NDIM %d" % ndim_at, "NTST",
                                 lambda r: r["NDIM"] == ndim_at and r["NTST"] in ntsts)):
            uniq = sorted((r for r in chain_rows if sel(r)), key=lambda r: r[key])
            lo, hi = load_span(uniq)
            print(f"\n## Part 2: coupled oscillators, {title} (load average over the table {lo:.1f} .. {hi:.1f})")
            head = ["tool", "NDIM", "NTST", "points", "engine s", "ms/point", "slope", "AUTO/ch", "wall s",
                    "period err", "|mu| err", "end", "load"]
            lines = []
            for tool in ("coathanger", "AUTO-07p"):
                rows = [r for r in uniq if r["tool"] == tool]
                for r, sl in zip(rows, slopes(rows, key)):
                    other = [c for c in uniq if c["tool"] == "coathanger" and c["NDIM"] == r["NDIM"]
                             and c["NTST"] == r["NTST"]]
                    ratio = (r["per_point"] / other[0]["per_point"]
                             if tool == "AUTO-07p" and other and other[0]["per_point"] > 0 else None)
                    r[f"slope_{key}"] = sl
                    lines.append([tool, str(r["NDIM"]), str(r["NTST"]), str(r.get("points", 0)),
                                  fmt(r["engine"]), fmt(r["per_point"] * 1e3), fmt(sl, "{:.2f}"),
                                  fmt(ratio, "{:.2f}"), fmt(r["wall"]), fmt(r.get("err"), "{:.1e}"),
                                  fmt(r.get("mu_err"), "{:.1e}"),
                                  str(r.get("end") or r.get("message", "")[:30]),
                                  f"{r['load'][0]:.1f}-{r['load'][1]:.1f}"])
            print_table(head, lines)
        print("slope: d log(ms per point) / d log(NDIM or NTST) from the row above; period err: the largest")
        print("relative error of the period over the branch against 2 pi / (omega + b mu); |mu| err: the")
        print("multipliers' moduli at the last point against the exact ones (AUTO's d-file: 6 digits).")
        for r in chain_rows:
            if r.get("message"):
                print(f"  chain NDIM={r['NDIM']} NTST={r['NTST']} {r['tool']}: {r['message']}")

    out["machine"]["loadavg_end"] = os.getloadavg()
    out["machine"]["busy_after"] = busy_fraction()
    print(f"\n# load at the end {os.getloadavg()[0]:.2f}, {100 * (out['machine']['busy_after'] or 0):.0f}% busy "
          "just after. Times from a loaded machine are not results.")
    shutil.rmtree(root, ignore_errors=True)
    if a.json:
        write_json(a.json, out)
    return out


if __name__ == "__main__":
    main()
