#!/usr/bin/env python3
"""How the coathanger engine's cost scales, and where its time goes.

Parts (``--parts a,b,c,d,e``; all by default):

a. time per continuation step against NTST (5 ... 320) on the 18-dimensional
   rod's straight branch (``coathanger.run("rod", ICP=["B"], ...)``, fixed
   step IADS=0, DS=DSMAX, ISP=0, ILP=0, IAD=0: one Newton iteration, one
   factorisation and two solves per step, so every step costs the same).
   Time per step is the difference of two runs (NMX = n0 and n0 + K) divided
   by K, which removes the start-up (first Newton solve, allocation, Python).
b. time per step against NDIM (2 ... 60) on a synthetic family compiled at
   run time: a chain of NDIM/2 coupled Bratu oscillators
   ``u_i'' = -lambda exp(u_i) + c (u_{i+1} - 2 u_i + u_{i-1})``, u_0 = u_{N+1} = 0,
   Dirichlet conditions, NTST=20, NCOL=4, continuation in lambda from 0.
c. flop rate of the linear solver: the factorisation's flops counted
   analytically (condensation, mesh elimination, final dense LU), divided by
   the measured time per factorisation (from a/b, which includes assembly
   and solves, and from d, the factorisation alone); compared with the dgemm
   rate of numpy's bundled OpenBLAS and of the system BLAS that the
   extension links (ctypes on libblas.so.3).
d. where the time goes: the engine's own Fortran routines
   (collocation_evaluate, abd_factor, abd_solve from fortran/engine/, read
   only) compiled with the extension's flags into a small timing driver,
   linked to the same system LAPACK/BLAS, timed phase by phase on the same
   problems and sizes; the rest of a step ("other") is the measured step time
   minus these phases.
e. the same measurements under each BLAS that is installed: the system
   default (Debian alternatives), OpenBLAS forced to its SkylakeX kernels
   (OPENBLAS_CORETYPE), and Debian's reference BLAS/LAPACK (LD_LIBRARY_PATH),
   each in a subprocess.

Benchmarks, not tests: they print tables (and ``--json PATH``). The default
run takes about 1-2 minutes; ``--quick`` a fraction of that. The engine is
serial; OPENBLAS_NUM_THREADS and OMP_NUM_THREADS default to 1 here, so
numpy's dgemm is a one-core rate as well.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import ctypes
import hashlib
import json
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ENGINE_DIR = ROOT / "fortran" / "engine"
ENGINE_SOURCES = ["kinds.f90", "problem.f90", "mesh.f90", "abd_solver.f90", "collocation.f90"]
#: the extension's Fortran flags (meson buildtype=release: -O3; never fast-math)
DRIVER_FFLAGS = ["-O3", "-fno-fast-math"]

#: which clock the tables use: "cpu" (thread CPU time; robust to other load) or "wall"
STEP_KEY, PHASE_KEY = "step_cpu_s", "cpu_min"

BLAS_VARIANTS = {
    "system": {},
    "openblas-skylakex": {"OPENBLAS_CORETYPE": "SkylakeX"},
    "reference": {"LD_LIBRARY_PATH": "/usr/lib/x86_64-linux-gnu/blas:/usr/lib/x86_64-linux-gnu/lapack"},
}


# ----------------------------------------------------------------- utilities

from _common import busy_fraction  # noqa: E402

def log(*a):
    """Print to stderr, flushed.

    Parameters
    ----------
    *a
        What to print.
    """
    print(*a, file=sys.stderr, flush=True)


def table(rows, cols, fmt=None):
    """A plain-text table of dicts, right-aligned columns.

    Parameters
    ----------
    rows : list of dict
        The rows.
    cols : list of tuple of str
        (key, header) pairs, in order.
    fmt : dict of str to str, optional
        A format per key; a missing or None value prints as '-'.

    Returns
    -------
    str
        The header, a rule and one line per row.
    """
    fmt = fmt or {}
    head = [h for _, h in cols]
    body = []
    for r in rows:
        line = []
        for k, _ in cols:
            v = r.get(k, "")
            f = fmt.get(k)
            if v is None or v == "":
                line.append("-")
            elif f:
                line.append(f.format(v))
            else:
                line.append(str(v))
        body.append(line)
    w = [max(len(str(x)) for x in col) for col in zip(head, *body)] if body else [len(h) for h in head]
    out = ["  ".join(h.rjust(n) for h, n in zip(head, w)), "  ".join("-" * n for n in w)]
    out += ["  ".join(x.rjust(n) for x, n in zip(line, w)) for line in body]
    return "\n".join(out)


def mapped_libraries(patterns=("blas", "lapack", "openblas", "mkl", "blis")):
    """The shared objects mapped into this process whose path contains one of the patterns.

    Parameters
    ----------
    patterns : tuple of str, optional
        Lower-case substrings of the paths.

    Returns
    -------
    list of str
        The paths, in /proc/self/maps order, each once (empty when it cannot be
        read).
    """
    seen = []
    try:
        with open("/proc/self/maps") as fh:
            for line in fh:
                parts = line.split()
                if len(parts) >= 6 and any(p in parts[5].lower() for p in patterns):
                    if parts[5] not in seen:
                        seen.append(parts[5])
    except OSError:
        pass
    return seen


def openblas_corename(paths):
    """The kernels and configuration of the first OpenBLAS among some libraries.

    Parameters
    ----------
    paths : list of str
        Shared objects.

    Returns
    -------
    core : str or None
        openblas_get_corename() (None when no OpenBLAS answers).
    config : str or None
        openblas_get_config().
    """
    for p in paths:
        if "openblas" in os.path.basename(p).lower():
            try:
                lib = ctypes.CDLL(p)
                f = lib.openblas_get_corename
                f.restype = ctypes.c_char_p
                cfg = lib.openblas_get_config
                cfg.restype = ctypes.c_char_p
                return f().decode(), cfg().decode().strip()
            except (OSError, AttributeError):
                continue
    return None, None


def blas_info():
    """Which BLAS/LAPACK the extension coathanger._core uses in this process.

    Returns
    -------
    dict
        'extension', 'loaded' (the BLAS/LAPACK libraries mapped, numpy's own
        left out), 'ldd', 'alternatives', 'openblas_core', 'openblas_config',
        'env' (the variables that choose them), 'numpy_blas'.
    """
    import coathanger._core as core  # noqa: F401  (loads liblapack/libblas)
    so = core.__file__
    libs = [p for p in mapped_libraries() if "numpy" not in p and "scipy_openblas" not in p]
    ldd = ""
    if shutil.which("ldd"):
        r = subprocess.run(["ldd", so], capture_output=True, text=True)
        ldd = "\n".join(ln.strip() for ln in r.stdout.splitlines()
                        if any(k in ln for k in ("blas", "lapack")))
    alt = ""
    if shutil.which("update-alternatives"):
        r = subprocess.run(["update-alternatives", "--display", "libblas.so.3-x86_64-linux-gnu"],
                           capture_output=True, text=True)
        alt = r.stdout.strip()
    core_name, core_cfg = openblas_corename(libs)
    np_cfg = None
    try:
        cfg = np.show_config(mode="dicts")
        np_cfg = cfg["Build Dependencies"]["blas"].get("openblas configuration") or cfg["Build Dependencies"]["blas"]["name"]
    except Exception:
        pass
    return {"extension": so, "loaded": libs, "ldd": ldd, "alternatives": alt,
            "openblas_core": core_name, "openblas_config": core_cfg,
            "env": {k: os.environ[k] for k in ("OPENBLAS_CORETYPE", "LD_LIBRARY_PATH", "OPENBLAS_NUM_THREADS")
                    if k in os.environ},
            "numpy_blas": np_cfg}


def blas_label(info):
    """A short name of the BLAS in use.

    Parameters
    ----------
    info : dict
        What :func:`blas_info` returns.

    Returns
    -------
    str
        'reference BLAS', 'OpenBLAS (... kernels)' or the libraries' paths.
    """
    libs = [os.path.realpath(p) for p in info["loaded"] if "libblas" in p or "openblas" in p]
    name = "reference BLAS" if any("/blas/" in p for p in libs) else \
        ("OpenBLAS" if any("openblas" in p for p in libs) else ", ".join(libs) or "?")
    if info.get("openblas_core"):
        name += f" ({info['openblas_core']} kernels)"
    return name


def machine_info():
    """The machine: CPU, count, Python, numpy, load.

    Returns
    -------
    dict
        'cpu', 'ncpu', 'python', 'numpy', 'loadavg', 'busy_before'.
    """
    cpu = platform.processor()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cpu": cpu, "ncpu": os.cpu_count(), "python": sys.executable, "numpy": np.__version__,
            "loadavg": os.getloadavg(), "busy_before": busy_fraction()}


# ------------------------------------------------------------ flop counts

def lu_flops(m, n):
    """The flops of an LU with partial pivoting of an m x n panel (m >= n): m n^2 - n^3/3.

    Parameters
    ----------
    m, n : int
        The panel's size.

    Returns
    -------
    float
        The flops.
    """
    return m * n * n - n ** 3 / 3.0


def panel_flops(m, n, nrest, nd):
    """The flops of one condensation panel: LU of m x n, dtrsm and dgemm on nrest columns, nd dense rows.

    Parameters
    ----------
    m, n : int
        The panel's size.
    nrest : int
        The columns the elimination is applied to.
    nd : int
        The dense (bordering) rows.

    Returns
    -------
    float
        The flops.
    """
    return (lu_flops(m, n) + n * n * nrest + 2.0 * (m - n) * n * nrest
            + n * n * nd + 2.0 * nd * n * nrest)


def factor_flops(ndim, ntst, ncol, nfpar=1, ndense=1):
    """The flops of one factorisation of the almost block diagonal system, by stage.

    Parameters
    ----------
    ndim, ntst, ncol : int
        The problem's size and mesh.
    nfpar : int, optional
        The free parameters.
    ndense : int, optional
        The dense rows.

    Returns
    -------
    dict of str to float
        'condensation', 'mesh', 'final' and 'total'.
    """
    n, m, ny = (ncol - 1) * ndim, ncol * ndim, 2 * ndim + nfpar
    cond = ntst * panel_flops(m, n, ny, ndense)
    mesh = max(ntst - 1, 0) * panel_flops(2 * ndim, ndim, ny, ndense)
    nf = 2 * ndim + nfpar
    final = 2.0 / 3.0 * nf ** 3
    return {"condensation": cond, "mesh": mesh, "final": final, "total": cond + mesh + final}


def solve_flops(ndim, ntst, ncol, nfpar=1, ndense=1):
    """The flops of one solve with the factorised system (forward, final dgetrs, back substitution).

    Parameters
    ----------
    ndim, ntst, ncol : int
        The problem's size and mesh.
    nfpar : int, optional
        The free parameters.
    ndense : int, optional
        The dense rows.

    Returns
    -------
    float
        The flops.
    """
    n, m, ny = (ncol - 1) * ndim, ncol * ndim, 2 * ndim + nfpar
    fwd = ntst * (n * n + 2.0 * (m - n) * n + 2.0 * ndense * n) \
        + max(ntst - 1, 0) * (ndim * ndim + 2.0 * ndim * ndim + 2.0 * ndense * ndim)
    nf = 2 * ndim + nfpar
    back = max(ntst - 1, 0) * (2.0 * ndim * ny + ndim * ndim) + ntst * (2.0 * n * ny + n * n)
    return fwd + 2.0 * nf * nf + back


# --------------------------------------------------------------- problems

def chain_model(ndim, coupling=1.0):
    """NDIM/2 Bratu oscillators coupled in a chain (u_0 = u_{N+1} = 0), Dirichlet conditions.

    Parameters
    ----------
    ndim : int
        The model's NDIM, even.
    coupling : float, optional
        The default of the coupling c.

    Returns
    -------
    Model
        ``bchainNDIM``, parameters lam and c.

    Raises
    ------
    ValueError
        If NDIM is odd.
    """
    import sympy
    from coathanger.symbolic import Model
    if ndim % 2:
        raise ValueError("NDIM must be even")
    N = ndim // 2
    un = [f"u{i}" for i in range(1, N + 1)]
    vn = [f"v{i}" for i in range(1, N + 1)]
    unames = [x for pair in zip(un, vn) for x in pair]

    def f(u, p):
        us = [getattr(u, n) for n in un]
        vs = [getattr(u, n) for n in vn]
        out = []
        for i in range(N):
            left = us[i - 1] if i > 0 else 0
            right = us[i + 1] if i < N - 1 else 0
            out += [vs[i], -p.lam * sympy.exp(us[i]) + p.c * (right - 2 * us[i] + left)]
        return out

    def bc(u0, u1, p):
        return [getattr(u0, n) for n in un] + [getattr(u1, n) for n in un]

    return Model(f"bchain{ndim}", unames=unames, parnames=["lam", "c"], f=f, bc=bc,
                 start=[0] * ndim, defaults={"lam": 0.0, "c": coupling},
                 doc=f"chain of {N} coupled Bratu oscillators (benchmark)")


_CHAINS = {}


def chain(ndim):
    """:func:`chain_model` of one size, made once per process.

    Parameters
    ----------
    ndim : int
        The model's NDIM, even.

    Returns
    -------
    Model
        The model.
    """
    if ndim not in _CHAINS:
        _CHAINS[ndim] = chain_model(ndim)
    return _CHAINS[ndim]


ROD_SETTINGS = dict(ICP=["B"], NCOL=4, IADS=0, DS=50.0, DSMAX=50.0, ISP=0, ILP=0, IAD=0, NPR=0)
CHAIN_SETTINGS = dict(ICP=["lam"], NTST=20, NCOL=4, IADS=0, DS=0.05, DSMAX=0.05, DSMIN=1e-4,
                      ISP=0, ILP=0, IAD=0, NPR=0)


def timed_run(source, **kw):
    """One run and its times.

    Parameters
    ----------
    source : str or CompiledProblem
        The problem.
    **kw
        The run's constants.

    Returns
    -------
    tuple
        (engine seconds, wall seconds, the RunStats, the status, the process's
        CPU seconds: run() computes in a worker thread).
    """
    import coathanger as ch
    # the process's CPU time: run() computes in a worker thread (engine.py)
    c0 = time.process_time()
    t0 = time.perf_counter()
    d = ch.run(source, **kw)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    b = d[0]
    return b.stats.seconds, wall, b.stats, b.status, cpu


def per_step(source, settings, n0, k, reps):
    """The steady cost of one continuation step: best-of-reps runs with NMX = n0 and n0 + k, differenced.

    Parameters
    ----------
    source : str or CompiledProblem
        The problem.
    settings : dict
        The runs' constants.
    n0 : int
        The first run's NMX.
    k : int
        The extra steps of the second.
    reps : int
        The runs of each (the fastest is kept).

    Returns
    -------
    dict
        'step_s', 'step_cpu_s', 'factorisations_per_step', 'newton_per_step',
        'run_engine_s', 'run_wall_s', 'python_overhead_s', 'steps',
        'factorisations', 'time_per_factorisation_s', 'status'.

    Raises
    ------
    RuntimeError
        If the second run made no extra steps.
    """
    runs1 = [timed_run(source, NMX=n0, **settings) for _ in range(reps)]
    runs2 = [timed_run(source, NMX=n0 + k, **settings) for _ in range(reps)]
    e1, w1, s1, _, _ = min(runs1, key=lambda r: r[0])
    e2, w2, s2, st, _ = min(runs2, key=lambda r: r[0])
    # the same with the process's CPU time (less sensitive to other load on the machine)
    c1 = min(r[4] for r in runs1)
    c2 = min(r[4] for r in runs2)
    dsteps = s2.steps - s1.steps
    dfac = s2.factorisations - s1.factorisations
    dnewton = s2.newton - s1.newton
    if dsteps <= 0:
        raise RuntimeError(f"no extra steps between NMX={n0} and {n0 + k} (status {st})")
    return {"step_s": (e2 - e1) / dsteps, "step_cpu_s": (c2 - c1) / dsteps,
            "factorisations_per_step": dfac / dsteps,
            "newton_per_step": dnewton / dsteps, "run_engine_s": e2, "run_wall_s": w2,
            "python_overhead_s": w2 - e2, "steps": s2.steps, "factorisations": s2.factorisations,
            "time_per_factorisation_s": e2 / s2.factorisations, "status": st}


# ----------------------------------------------------------------- part a

def part_a(ntsts, n0, k, reps):
    """Part a: the time per step of the rod against NTST.

    Parameters
    ----------
    ntsts : list of int
        The meshes.
    n0, k, reps : int
        As for :func:`per_step`.

    Returns
    -------
    list of dict
        :func:`per_step`'s rows with 'ntst', 'step_per_ntst_us',
        'factor_mflop' and 'gflops_incl_assembly'.
    """
    import coathanger as ch
    ch.run("rod", NMX=3, NTST=10, **ROD_SETTINGS)   # load / warm up
    rows = []
    for ntst in ntsts:
        r = per_step("rod", dict(ROD_SETTINGS, NTST=ntst), n0, k, reps)
        r["ntst"] = ntst
        r["step_per_ntst_us"] = r[STEP_KEY] / ntst * 1e6
        fl = factor_flops(18, ntst, 4)
        r["factor_mflop"] = fl["total"] / 1e6
        # the straight rod's steps are exact: with no test, they may reuse the Jacobian (0 factorisations)
        nf = r["factorisations_per_step"]
        r["gflops_incl_assembly"] = fl["total"] / r[STEP_KEY] / nf / 1e9 if nf > 0 else float("nan")
        rows.append(r)
        log(f"  a: NTST={ntst}: {r['step_s'] * 1e3:.3f} ms/step wall, {r['step_cpu_s'] * 1e3:.3f} cpu")
    return rows


# ----------------------------------------------------------------- part b

def part_b(ndims, n0, k, reps):
    """Part b: the time per step of the coupled chain against NDIM (NTST = 20, NCOL = 4).

    Parameters
    ----------
    ndims : list of int
        The sizes (even).
    n0, k, reps : int
        As for :func:`per_step`.

    Returns
    -------
    list of dict
        :func:`per_step`'s rows with 'ndim', 'compile_s', 'factor_mflop',
        'factor_s_est', 'gflops_incl_assembly', 'step_per_ndim3_ns'.
    """
    from coathanger.compile import compile_problem
    rows = []
    for nd in ndims:
        t0 = time.perf_counter()
        prob = compile_problem(chain(nd))
        tcomp = time.perf_counter() - t0
        timed_run(prob, NMX=2, **CHAIN_SETTINGS)   # warm up
        r = per_step(prob, CHAIN_SETTINGS, n0, k, reps)
        r["ndim"] = nd
        r["compile_s"] = tcomp
        fl = factor_flops(nd, 20, 4)
        r["factor_mflop"] = fl["total"] / 1e6
        r["factor_s_est"] = r[STEP_KEY] / max(r["factorisations_per_step"], 1e-9)
        r["gflops_incl_assembly"] = fl["total"] / r["factor_s_est"] / 1e9
        r["step_per_ndim3_ns"] = r[STEP_KEY] / nd ** 3 * 1e9
        rows.append(r)
        log(f"  b: NDIM={nd}: {r['step_s'] * 1e3:.3f} ms/step wall, {r['step_cpu_s'] * 1e3:.3f} cpu "
            f"(model compiled/loaded in {tcomp:.1f} s)")
    return rows


# ----------------------------------------------------------------- part c

def _blas_dgemm(lib):
    f = lib.dgemm_
    c_int_p, c_dbl_p = ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_double)
    f.argtypes = [ctypes.c_char_p, ctypes.c_char_p, c_int_p, c_int_p, c_int_p, c_dbl_p, ctypes.c_void_p,
                  c_int_p, ctypes.c_void_p, c_int_p, c_dbl_p, ctypes.c_void_p, c_int_p,
                  ctypes.c_size_t, ctypes.c_size_t]
    f.restype = None
    return f


def dgemm_rate_ctypes(path, n, min_time=0.3):
    """The dgemm rate of a BLAS library called through ctypes, checked against numpy's product.

    Parameters
    ----------
    path : str
        The library.
    n : int
        The matrices' size.
    min_time : float, optional
        The least total time of the timed calls.

    Returns
    -------
    float
        GFlop/s of the fastest call.

    Raises
    ------
    RuntimeError
        If the product is wrong.
    """
    lib = ctypes.CDLL(path)
    f = _blas_dgemm(lib)
    rng = np.random.default_rng(1)
    a = np.asfortranarray(rng.standard_normal((n, n)))
    b = np.asfortranarray(rng.standard_normal((n, n)))
    c = np.asfortranarray(np.zeros((n, n)))
    ni = ctypes.c_int(n)
    one, zero = ctypes.c_double(1.0), ctypes.c_double(0.0)
    args = (b"N", b"N", ctypes.byref(ni), ctypes.byref(ni), ctypes.byref(ni), ctypes.byref(one),
            a.ctypes.data, ctypes.byref(ni), b.ctypes.data, ctypes.byref(ni), ctypes.byref(zero),
            c.ctypes.data, ctypes.byref(ni), 1, 1)
    f(*args)
    best, total, reps = float("inf"), 0.0, 0
    while total < min_time or reps < 2:
        t0 = time.perf_counter()
        f(*args)
        dt = time.perf_counter() - t0
        best, total, reps = min(best, dt), total + dt, reps + 1
    if not np.allclose(c, a @ b):
        raise RuntimeError(f"dgemm from {path} gave a wrong product")
    return 2.0 * n ** 3 / best / 1e9


def dgemm_rate_numpy(n, min_time=0.3):
    """numpy's matrix product rate.

    Parameters
    ----------
    n : int
        The matrices' size.
    min_time : float, optional
        The least total time of the timed calls.

    Returns
    -------
    float
        GFlop/s of the fastest call.
    """
    rng = np.random.default_rng(1)
    a, b = rng.standard_normal((n, n)), rng.standard_normal((n, n))
    np.dot(a, b)
    best, total, reps = float("inf"), 0.0, 0
    while total < min_time or reps < 2:
        t0 = time.perf_counter()
        np.dot(a, b)
        dt = time.perf_counter() - t0
        best, total, reps = min(best, dt), total + dt, reps + 1
    return 2.0 * n ** 3 / best / 1e9


def system_blas_path(info):
    """The system BLAS the extension loaded.

    Parameters
    ----------
    info : dict
        What :func:`blas_info` returns.

    Returns
    -------
    str
        Its path, or 'libblas.so.3' when none is mapped.
    """
    for p in info["loaded"]:
        if os.path.basename(p).startswith("libblas.so"):
            return p
    return "libblas.so.3"


def part_c(info, sizes=(200, 1000), numpy_too=True):
    """Part c: dgemm rates of numpy and of the system BLAS.

    Parameters
    ----------
    info : dict
        What :func:`blas_info` returns.
    sizes : tuple of int, optional
        The matrices' sizes.
    numpy_too : bool, optional
        Whether to time numpy's as well.

    Returns
    -------
    dict
        'numpy' and 'system' ({size: GFlop/s}), 'system_path'.
    """
    out = {"numpy": {}, "system": {}}
    if numpy_too:
        for n in sizes:
            out["numpy"][n] = dgemm_rate_numpy(n)
    path = system_blas_path(info)
    out["system_path"] = os.path.realpath(path)
    for n in sizes:
        out["system"][n] = dgemm_rate_ctypes(path, n)
    log("  c: dgemm rates " + ", ".join(f"{k} {n}: {v:.1f} GF/s" for k in ("numpy", "system")
                                         for n, v in out[k].items()))
    return out


# ----------------------------------------------------------------- part d

DRIVER_TEMPLATE = r"""
! Phase timing of the coathanger engine's own routines (benchmark driver).
program phase_timing
  use iso_c_binding, only: c_intptr_t, c_funloc
  use coathanger_kinds, only: dp
  use problem_interface, only: problem_t, problem_from_addresses
  use abd_solver, only: abd_system, abd_allocate, abd_factor, abd_solve
  use collocation, only: collocation_t, collocation_setup, collocation_evaluate
  use mesh, only: uniform_mesh
  use problem_@NAME@, only: pfunc => @NAME@_func, pbcnd => @NAME@_bcnd, picnd => @NAME@_icnd
  use, intrinsic :: ieee_arithmetic, only: ieee_is_nan
  implicit none
  integer :: ndim, nbc, nint, npar, nfpar, ntst, ncol, nrep, nnodes, nd, rep, info, k
  integer, allocatable :: icp(:)
  real(dp), allocatable :: par(:), u(:,:), t(:), r_coll(:,:), r_bc(:), r_dense(:), x(:,:), xp(:)
  type(problem_t) :: prob
  type(collocation_t) :: col
  type(abd_system) :: sys
  integer, parameter :: nph = 7
  real(dp) :: tmin(nph), tsum(nph), cmin(nph), tt, p0, p1, kw(4), kc(4)
  logical :: bad
  integer(8) :: c0, c1, rate
  character(len=16), parameter :: names(nph) = [character(len=16) :: 'assemble_jac', 'factor', &
       'solve', 'solve_tangent', 'residual', 'nan_scan', 'zero_coll']
  read (*, *) ndim, nbc, nint, npar, nfpar, ntst, ncol, nrep
  allocate(icp(nfpar), par(npar))
  read (*, *) icp
  read (*, *) par
  nnodes = ntst * ncol + 1
  allocate(u(ndim, nnodes), t(ntst + 1))
  read (*, *) u
  call uniform_mesh(ntst, t)
  call problem_from_addresses(prob, transfer(c_funloc(pfunc), 0_c_intptr_t), &
       transfer(c_funloc(pbcnd), 0_c_intptr_t), transfer(c_funloc(picnd), 0_c_intptr_t), &
       ndim, nbc, nint, npar)
  call collocation_setup(col, ndim, ntst, ncol, t)
  nd = nint + 1
  call abd_allocate(sys, ndim, ntst, ncol, nfpar, nbc, nd)
  allocate(r_coll(ncol * ndim, ntst), r_bc(nbc), r_dense(nd), x(ndim, nnodes), xp(nfpar))
  call system_clock(count_rate=rate)
  tmin = huge(1.0_dp); tsum = 0; cmin = huge(1.0_dp)
  bad = .false.
  do rep = 1, nrep
     call cpu_time(p0); call system_clock(c0)
     call collocation_evaluate(col, prob, u, par, icp, .true., sys, r_coll, r_bc, r_dense)
     call system_clock(c1); call cpu_time(p1); call note(1)
     ! the engine's NaN check of the assembled matrix (continuation.f90 has_nan_matrix)
     call cpu_time(p0); call system_clock(c0)
     bad = bad .or. any(ieee_is_nan(sys%coll)) .or. any(ieee_is_nan(sys%bc)) &
          .or. any(ieee_is_nan(sys%dense_int)) .or. any(ieee_is_nan(sys%dense_mesh)) &
          .or. any(ieee_is_nan(sys%dense_p))
     call system_clock(c1); call cpu_time(p1); call note(6)
     ! border row fixing the first free parameter (the engine's first Newton solve)
     sys%dense_mesh(nd, :, :) = 0; sys%dense_int(nd, :, :) = 0; sys%dense_p(nd, :) = 0
     sys%dense_p(nd, 1) = 1; r_dense(nd) = 0
     call cpu_time(p0); call system_clock(c0)
     call abd_factor(sys, info)
     call system_clock(c1); call cpu_time(p1); call note(2)
     if (info /= 0) print '(a,i0)', 'FACTOR_INFO ', info
     call cpu_time(p0); call system_clock(c0)
     call abd_solve(sys, r_coll, r_bc, r_dense, x, xp)
     call system_clock(c1); call cpu_time(p1); call note(3)
     r_coll = 0; r_bc = 0; r_dense = 0; r_dense(nd) = 1
     call cpu_time(p0); call system_clock(c0)
     call abd_solve(sys, r_coll, r_bc, r_dense, x, xp)
     call system_clock(c1); call cpu_time(p1); call note(4)
     call cpu_time(p0); call system_clock(c0)
     call collocation_evaluate(col, prob, u, par, icp, .false., sys, r_coll, r_bc, r_dense)
     call system_clock(c1); call cpu_time(p1); call note(5)
     ! the zeroing of the collocation blocks at the top of collocation_evaluate
     call cpu_time(p0); call system_clock(c0)
     sys%coll = 0.0_dp
     call system_clock(c1); call cpu_time(p1); call note(7)
     if (sys%coll(1, 1, 1) /= 0.0_dp) print *, 'unexpected'
  end do
  if (bad) print '(a)', 'NAN_IN_MATRIX'
  ! The LAPACK/BLAS calls of one condensation panel (abd_solver eliminate_panel) at their sizes.
  block
    integer :: m, n, nr, j2
    integer, allocatable :: ip(:)
    real(dp), allocatable :: a0(:,:), a(:,:), r0(:,:), r(:,:)
    character(len=8), parameter :: kn(4) = [character(len=8) :: 'dgetrf', 'dlaswp', 'dtrsm', 'dgemm']
    m = ncol * ndim; n = (ncol - 1) * ndim; nr = 2 * ndim + nfpar
    allocate(a0(m, n), a(m, n), r0(m, nr), r(m, nr), ip(n))
    call random_number(a0); call random_number(r0)
    do j2 = 1, n
       a0(j2, j2) = a0(j2, j2) + 1.0_dp
    end do
    kw = huge(1.0_dp); kc = huge(1.0_dp)
    do rep = 1, 10 * nrep
       a = a0; r = r0
       call cpu_time(p0); call system_clock(c0)
       call dgetrf(m, n, a, m, ip, info)
       call system_clock(c1); call cpu_time(p1); call knote(1)
       call cpu_time(p0); call system_clock(c0)
       call dlaswp(nr, r, m, 1, n, ip, 1)
       call system_clock(c1); call cpu_time(p1); call knote(2)
       call cpu_time(p0); call system_clock(c0)
       call dtrsm('L', 'L', 'N', 'U', n, nr, 1.0_dp, a, m, r, m)
       call system_clock(c1); call cpu_time(p1); call knote(3)
       call cpu_time(p0); call system_clock(c0)
       call dgemm('N', 'N', m - n, nr, n, -1.0_dp, a(n + 1, 1), m, r, m, 1.0_dp, r(n + 1, 1), m)
       call system_clock(c1); call cpu_time(p1); call knote(4)
    end do
    do k = 1, 4
       print '(a,1x,a,3(1x,i0),2(1x,es14.6))', 'KERNEL', trim(kn(k)), m, n, nr, kw(k), kc(k)
    end do
  end block
  do k = 1, nph
     print '(a,1x,a,3(1x,es14.6))', 'PHASE', trim(names(k)), tmin(k), tsum(k) / nrep, cmin(k)
  end do
contains
  subroutine knote(i)
    integer, intent(in) :: i
    kw(i) = min(kw(i), real(c1 - c0, dp) / real(rate, dp))
    kc(i) = min(kc(i), p1 - p0)
  end subroutine knote
  subroutine note(i)
    integer, intent(in) :: i
    tt = real(c1 - c0, dp) / real(rate, dp)
    tmin(i) = min(tmin(i), tt)
    tsum(i) = tsum(i) + tt
    cmin(i) = min(cmin(i), p1 - p0)
  end subroutine note
end program phase_timing
"""


def driver_cache_dir():
    """Where the phase-timing drivers are kept: $XDG_CACHE_HOME/coathanger/bench-driver.

    Returns
    -------
    pathlib.Path
        The directory (not made here).
    """
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "coathanger" / "bench-driver"


def build_driver(model):
    """Compile (cached) the phase-timing driver for a model against the engine's sources.

    Parameters
    ----------
    model : Model
        The problem.

    Returns
    -------
    pathlib.Path
        The executable.

    Raises
    ------
    RuntimeError
        If the compiler is missing or the build fails (the engine's interfaces
        may have changed).
    """
    from coathanger.symbolic import generate_fortran
    fc = os.environ.get("FC") or "gfortran"
    if shutil.which(fc) is None:
        raise RuntimeError(f"{fc} not on PATH")
    psrc = generate_fortran(model)
    dsrc = DRIVER_TEMPLATE.replace("@NAME@", model.name)
    h = hashlib.sha256()
    for s in ENGINE_SOURCES:
        h.update((ENGINE_DIR / s).read_bytes())
    for s in (psrc, dsrc, " ".join(DRIVER_FFLAGS), fc):
        h.update(s.encode())
    d = driver_cache_dir() / f"{model.name}-{h.hexdigest()[:16]}"
    exe = d / "phase_timing"
    if exe.exists():
        return exe
    d.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=d))
    try:
        (tmp / f"problem_{model.name}.f90").write_text(psrc)
        (tmp / "driver.f90").write_text(dsrc)
        cmd = [fc, *DRIVER_FFLAGS, "-J", str(tmp), *[str(ENGINE_DIR / s) for s in ENGINE_SOURCES],
               str(tmp / f"problem_{model.name}.f90"), str(tmp / "driver.f90"), "-o", str(tmp / "exe"),
               "-llapack", "-lblas"]
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)
        if r.returncode != 0:
            raise RuntimeError("building the phase-timing driver failed (have the engine's "
                               f"interfaces changed?):\n{' '.join(cmd)}\n{r.stderr[-3000:]}")
        os.replace(tmp / "exe", exe)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return exe


def run_driver(model, ntst, ncol, icp, par_over=None, nrep=50):
    """Time the engine's phases on a model's starting solution with the compiled driver.

    Parameters
    ----------
    model : Model
        The problem.
    ntst, ncol : int
        The mesh.
    icp : list of int
        The free parameters (slots).
    par_over : dict, optional
        {name: value} overriding the starting parameters.
    nrep : int, optional
        The repetitions of each phase.

    Returns
    -------
    dict
        Per phase {'min', 'mean', 'cpu_min'} seconds; '_kernels' (the LAPACK and
        BLAS calls of one condensation panel) and '_warnings' when the driver
        printed any.

    Raises
    ------
    RuntimeError
        If the driver fails.
    """
    from coathanger import engine
    exe = build_driver(model)
    t = np.linspace(0.0, 1.0, ntst + 1)
    u, par = model.starting_solution(engine.node_coordinates(t, ncol))
    par = np.array(par, float)
    for k, v in (par_over or {}).items():
        par[model.par_index(k) - 1] = v
    text = (f"{model.ndim} {model.nbc} {model.nint} {model.npar} {len(icp)} {ntst} {ncol} {nrep}\n"
            + " ".join(str(i) for i in icp) + "\n" + " ".join(repr(float(x)) for x in par) + "\n"
            + " ".join(repr(float(x)) for x in np.asarray(u, float).ravel()) + "\n")
    r = subprocess.run([str(exe)], input=text, capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        raise RuntimeError(f"phase driver failed: {r.stdout[-2000:]}{r.stderr[-2000:]}")
    phases = {}
    for line in r.stdout.splitlines():
        if line.startswith("PHASE"):
            _, name, tmin, tmean, cmin = line.split()
            phases[name] = {"min": float(tmin), "mean": float(tmean), "cpu_min": float(cmin)}
        elif line.startswith("KERNEL"):
            _, name, m, n, nr, tw, tc = line.split()
            phases.setdefault("_kernels", {})[name] = {"m": int(m), "n": int(n), "nrest": int(nr),
                                                        "min": float(tw), "cpu_min": float(tc)}
        elif line.startswith("FACTOR_INFO") or line.startswith("NAN_IN_MATRIX"):
            phases.setdefault("_warnings", []).append(line.strip())
    return phases


def part_d(cases, step_times, nrep):
    """Part d: the phases of one step (assembly, factorisation, solves, ...) and their shares.

    Parameters
    ----------
    cases : list of tuple
        (kind 'rod' or 'chain', size: NTST of the rod or NDIM of the chain).
    step_times : dict
        {(kind, size): :func:`per_step`'s row} from parts a and b, for the
        shares of a step.
    nrep : int
        The repetitions of each phase.

    Returns
    -------
    list of dict
        One row per case: the phases' milliseconds and GFlop/s, the panel's
        kernels and, when the step's time is known, the shares.
    """
    from coathanger.problems import get_model
    rows = []
    for kind, size in cases:
        if kind == "rod":
            model, ntst, ndim = get_model("rod"), size, 18
            icp = [model.par_index("B")]
        else:
            model, ntst, ndim = chain(size), 20, size
            icp = [model.par_index("lam")]
        ph = run_driver(model, ntst, 4, icp, par_over={"lam": 0.5} if kind == "chain" else None,
                        nrep=nrep)
        t = {k: v[PHASE_KEY] for k, v in ph.items() if not k.startswith("_")}
        fl = factor_flops(ndim, ntst, 4)
        row = {"problem": f"{kind} NDIM={ndim} NTST={ntst}", "ndim": ndim, "ntst": ntst,
               "assemble_jac_ms": t["assemble_jac"] * 1e3, "zero_coll_ms": t["zero_coll"] * 1e3,
               "factor_ms": t["factor"] * 1e3, "solve_ms": t["solve"] * 1e3,
               "residual_ms": t["residual"] * 1e3, "nan_scan_ms": t["nan_scan"] * 1e3,
               "factor_gflops": fl["total"] / t["factor"] / 1e9,
               "solve_gflops": solve_flops(ndim, ntst, 4) / t["solve"] / 1e9,
               "factor_mflop": fl["total"] / 1e6, "warnings": ph.get("_warnings", [])}
        kern = ph.get("_kernels", {})
        if kern:
            key = "min"   # wall: cpu_time() has only 1 us resolution; min over 10 x nrep calls
            kflops = {"dgetrf": lambda k: lu_flops(k["m"], k["n"]), "dlaswp": lambda k: 0.0,
                      "dtrsm": lambda k: k["n"] ** 2 * k["nrest"],
                      "dgemm": lambda k: 2.0 * (k["m"] - k["n"]) * k["n"] * k["nrest"]}
            tot = 0.0
            for name, k in kern.items():
                tk = k[key]
                tot += tk
                row[f"k_{name}_us"] = tk * 1e6
                row[f"k_{name}_gflops"] = kflops[name](k) / tk / 1e9 if tk > 0 else None
                row["panel"] = f"{k['m']}x{k['n']} | {k['nrest']}"
            row["k_panel_us"] = tot * 1e6
            # the condensation panels' share of the factorisation, if the calls ran at these speeds
            row["k_condensation_share"] = ntst * tot / t["factor"]
        st = step_times.get((kind, size))
        if st is not None:
            nf = st["factorisations_per_step"]
            ns = st["newton_per_step"]
            # per step: nf x (assembly + NaN scan + factorisation), ns Newton solves, 1 tangent solve
            model_s = nf * (t["assemble_jac"] + t["nan_scan"] + t["factor"]) + (ns + 1) * t["solve"] \
                + max(ns - nf, 0) * t["residual"]
            step = st[STEP_KEY]
            row.update({"step_ms": step * 1e3, "phases_ms": model_s * 1e3,
                        "other_ms": (step - model_s) * 1e3,
                        "factor_share": nf * t["factor"] / step,
                        "assembly_share": nf * t["assemble_jac"] / step,
                        "solve_share": (ns + 1) * t["solve"] / step,
                        "nan_share": nf * t["nan_scan"] / step,
                        "other_share": (step - model_s) / step})
        rows.append(row)
        log(f"  d: {row['problem']}: factor {row['factor_ms']:.3f} ms, assembly {row['assemble_jac_ms']:.3f} ms")
    return rows


# ----------------------------------------------------------------- part e

def part_e(args):
    """Part e: parts a, c and d again under each BLAS variant, in a subprocess each.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (e_ntst, reps, k, clock).

    Returns
    -------
    list of dict
        One row per variant: the BLAS, dgemm rates, the rod's step times and
        factorisation; 'error' when the subprocess failed.
    """
    rows = []
    for variant, env_extra in BLAS_VARIANTS.items():
        if variant == "reference" and not Path("/usr/lib/x86_64-linux-gnu/blas/libblas.so.3").exists():
            continue
        with tempfile.TemporaryDirectory() as td:
            out = Path(td) / "e.json"
            cmd = [sys.executable, str(Path(__file__).resolve()), "--parts", "a,c,d", "--blas", variant,
                   "--ntst", ",".join(str(x) for x in args.e_ntst), "--d-cases", "rod:20",
                   "--reps", str(args.reps), "--k", str(max(10, args.k // 2)), "--no-numpy",
                   "--clock", args.clock,
                   "--json", str(out), "--nested"]
            log(f"  e: {variant}: {' '.join(cmd[2:])}")
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
            if r.returncode != 0:
                rows.append({"variant": variant, "error": r.stderr[-500:]})
                continue
            data = json.loads(out.read_text())
        row = {"variant": variant, "blas": blas_label(data["blas"]), "env": data["blas"]["env"],
               "dgemm200": data["c"]["system"].get("200"), "dgemm1000": data["c"]["system"].get("1000")}
        for ra in data["a"]:
            row[f"rod{ra['ntst']}_ms"] = ra[STEP_KEY] * 1e3
        if data.get("d"):
            row["factor20_ms"] = data["d"][0]["factor_ms"]
            row["factor20_gflops"] = data["d"][0]["factor_gflops"]
            row["assembly20_ms"] = data["d"][0]["assemble_jac_ms"]
        rows.append(row)
    return rows


# ------------------------------------------------------------------ main

def parse_list(s, typ=int):
    """A comma-separated list.

    Parameters
    ----------
    s : str
        The text.
    typ : callable, optional
        The items' conversion.

    Returns
    -------
    list
        The items.
    """
    return [typ(x) for x in str(s).split(",") if x.strip()]


def main(argv=None):
    """Run the parts asked for and print their tables (the machine's load is recorded).

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``); see ``--help``.
    """
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="fewer sizes, repetitions and steps")
    p.add_argument("--json", metavar="PATH", help="write all numbers to PATH")
    p.add_argument("--parts", default="a,b,c,d,e", help="comma-separated subset of a,b,c,d,e")
    p.add_argument("--ntst", help="NTST values for part a (default 5,10,20,40,80,160,320)")
    p.add_argument("--ndim", help="NDIM values for part b (default 2,4,8,16,32,60)")
    p.add_argument("--reps", type=int, help="repetitions per timing (best is kept)")
    p.add_argument("--k", type=int, help="extra steps between the two runs that are differenced")
    p.add_argument("--d-cases", help="part d cases, e.g. rod:20,rod:160,chain:8,chain:60")
    p.add_argument("--blas", choices=list(BLAS_VARIANTS), default="system",
                   help="run under this BLAS (re-executes with the environment set)")
    p.add_argument("--clock", choices=["cpu", "wall"], default="cpu",
                   help="clock of the tables: the process's CPU time (default; robust when other jobs "
                        "share the machine) or wall time; the JSON has both")
    p.add_argument("--no-numpy", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--nested", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args(argv)

    # Choose the BLAS before anything loads it.
    if args.blas != "system" and os.environ.get("_COATHANGER_BENCH_BLAS") != args.blas:
        env = dict(os.environ, _COATHANGER_BENCH_BLAS=args.blas)
        for k, v in BLAS_VARIANTS[args.blas].items():
            env[k] = v + (":" + env[k] if k == "LD_LIBRARY_PATH" and env.get(k) else "")
        os.execve(sys.executable, [sys.executable, str(Path(__file__).resolve()), *sys.argv[1:]], env)

    global STEP_KEY, PHASE_KEY
    if args.clock == "wall":
        STEP_KEY, PHASE_KEY = "step_s", "min"
    parts = set(parse_list(args.parts, str))
    quick = args.quick
    ntsts = parse_list(args.ntst) if args.ntst else ([10, 40, 160] if quick else [5, 10, 20, 40, 80, 160, 320])
    ndims = parse_list(args.ndim) if args.ndim else ([2, 8, 32] if quick else [2, 4, 8, 16, 32, 60])
    reps = args.reps or (2 if quick else 5)
    k = args.k or (12 if quick else 40)
    args.reps, args.k = reps, k
    args.e_ntst = [20, 160]
    if args.d_cases:
        d_cases = [(c.split(":")[0], int(c.split(":")[1])) for c in args.d_cases.split(",")]
    else:
        d_cases = [("rod", 20), ("rod", 160), ("chain", 8), ("chain", 32 if quick else 60)]

    t_start = time.perf_counter()
    import coathanger  # noqa: F401
    info = blas_info()
    res = {"machine": machine_info(), "blas": info, "settings": {"reps": reps, "k": k, "quick": quick}}
    if not args.nested:
        m = res["machine"]
        print(f"# coathanger engine scaling  ({m['cpu']}, {m['ncpu']} cores, load {m['loadavg'][0]:.2f}, "
              f"{100 * (m['busy_before'] or 0):.0f}% of the machine busy just before the start)")
        print(f"# extension {info['extension']}")
        print(f"#   BLAS/LAPACK mapped in this process: {', '.join(info['loaded'])}")
        for ln in info["ldd"].splitlines():
            print(f"#   ldd: {ln}")
        for ln in info["alternatives"].splitlines():
            if "currently points" in ln or "priority" in ln:
                print(f"#   alternatives libblas.so.3: {ln.strip()}")
        if info["openblas_core"]:
            print(f"# OpenBLAS: {info['openblas_config']}; core: {info['openblas_core']}")
        print(f"# numpy {np.__version__}, its own BLAS: {info['numpy_blas']}")
        print(f"# best of {reps}; time per step = difference of runs NMX=n0 and n0+{k}, over the extra steps;")
        print(f"# tables use the {args.clock} clock (cpu = the process's CPU time, wall = perf_counter)\n")

    step_times = {}
    if "a" in parts:
        log("part a: NTST scaling (rod)")
        rows = part_a(ntsts, 5, k, reps)
        res["a"] = rows
        for r in rows:
            step_times[("rod", r["ntst"])] = r
        if not args.nested:
            for r in rows:
                r["_ms"] = r[STEP_KEY] * 1e3
                r["_wall"] = r["step_s"] * 1e3
                r["_cpu"] = r["step_cpu_s"] * 1e3
            print("a. Time per continuation step against NTST: rod straight branch, NDIM=18, NCOL=4,")
            print("   fixed step (IADS=0, DS=DSMAX=50), ISP=0, ILP=0, IAD=0: 1 Newton iteration, 1 factorisation,")
            print("   2 solves per step")
            print(table(rows, [("ntst", "NTST"), ("_cpu", "ms/step cpu"), ("_wall", "ms/step wall"),
                               ("step_per_ntst_us", "us/step/NTST"),
                               ("factorisations_per_step", "fact/step"), ("factor_mflop", "Mflop/fact"),
                               ("gflops_incl_assembly", "GF/s(step)"), ("run_engine_s", "engine s"),
                               ("python_overhead_s", "front s")],
                        {"_cpu": "{:.4f}", "_wall": "{:.4f}", "step_per_ntst_us": "{:.1f}", "factorisations_per_step": "{:.2f}",
                         "factor_mflop": "{:.2f}", "gflops_incl_assembly": "{:.2f}", "run_engine_s": "{:.4f}",
                         "python_overhead_s": "{:.4f}"}))
            print(f"   us/step/NTST and GF/s(step) (= factorisation flops / time per step) use the {args.clock} clock;")
            print(f"   engine s = RunStats.seconds (wall) of the NMX={5 + k} run; front s = wall time of")
            print("   coathanger.run minus RunStats.seconds (the Python front)\n")
    if "b" in parts:
        log("part b: NDIM scaling (coupled Bratu chain)")
        rows = part_b(ndims, 3, max(5, k // 4), reps)
        res["b"] = rows
        for r in rows:
            step_times[("chain", r["ndim"])] = r
        if not args.nested:
            print("b. Time per step against NDIM: chain of NDIM/2 coupled Bratu oscillators, NTST=20, NCOL=4,")
            print("   fixed step DS=DSMAX=0.05 in lambda, ISP=0, ILP=0, IAD=0")
            for r in rows:
                r["_wall"] = r["step_s"] * 1e3
                r["_cpu"] = r["step_cpu_s"] * 1e3
                r["_fms"] = r["factor_s_est"] * 1e3
            print(table(rows, [("ndim", "NDIM"), ("_cpu", "ms/step cpu"), ("_wall", "ms/step wall"),
                               ("newton_per_step", "Newton/step"),
                               ("factorisations_per_step", "fact/step"), ("_fms", "ms/fact"),
                               ("step_per_ndim3_ns", "ns/step/NDIM^3"), ("factor_mflop", "Mflop/fact"),
                               ("gflops_incl_assembly", "GF/s(fact+asm)"), ("compile_s", "compile s")],
                        {"_cpu": "{:.4g}", "_wall": "{:.4g}", "newton_per_step": "{:.2f}", "factorisations_per_step": "{:.2f}",
                         "_fms": "{:.4g}", "step_per_ndim3_ns": "{:.1f}", "factor_mflop": "{:.2f}",
                         "gflops_incl_assembly": "{:.2f}", "compile_s": "{:.2f}"}))
            print(f"   ms/fact = step time ({args.clock}) / factorisations per step (includes assembly and solves)\n")
    if "c" in parts:
        log("part c: dgemm rates")
        res["c"] = part_c(info, numpy_too=not args.no_numpy)
    if "d" in parts:
        log("part d: phase timing of the engine's routines")
        try:
            res["d"] = part_d(d_cases, step_times, nrep=20 if quick else 40)
        except RuntimeError as exc:
            res["d"] = []
            res["d_error"] = str(exc)
            log(f"  d: skipped: {exc}")
    if "c" in parts and not args.nested:
        c = res["c"]
        print("c. Flop rates (Gflop/s, one core)")
        print(f"   dgemm n=200 / n=1000: numpy (bundled {info['numpy_blas']}): "
              + " / ".join(f"{c['numpy'][n]:.1f}" for n in (200, 1000) if n in c["numpy"]))
        print(f"   dgemm n=200 / n=1000: system BLAS via ctypes ({c['system_path']}; {blas_label(info)}): "
              + " / ".join(f"{c['system'][n]:.1f}" for n in (200, 1000)))
        if res.get("a"):
            print("   engine factorisation, rod NDIM=18 (flops / (time per step), step includes assembly + 2 solves): "
                  + ", ".join(f"NTST={r['ntst']}: {r['gflops_incl_assembly']:.2f}" for r in res["a"]))
        if res.get("d"):
            print("   engine factorisation alone (flops / abd_factor time, part d): "
                  + ", ".join(f"{r['problem']}: {r['factor_gflops']:.2f}" for r in res["d"]))
        print()
    if res.get("d") and not args.nested:
        print(f"d. Where the time goes: the engine's routines timed one by one (best of repetitions, ms, {args.clock}),")
        print("   and the measured step (parts a/b) split into them; other = step - phases")
        print(table(res["d"], [("problem", "problem"), ("assemble_jac_ms", "assembly"),
                               ("zero_coll_ms", "(zeroing)"), ("nan_scan_ms", "NaN scan"),
                               ("factor_ms", "factor"), ("solve_ms", "solve"), ("residual_ms", "residual"),
                               ("step_ms", "step"), ("other_ms", "other"), ("factor_share", "factor%"),
                               ("assembly_share", "asm%"), ("solve_share", "solve%"), ("nan_share", "NaN%")],
                    {k: "{:.4f}" for k in ("assemble_jac_ms", "zero_coll_ms", "nan_scan_ms", "factor_ms",
                                           "solve_ms", "residual_ms", "step_ms", "other_ms")}
                    | {k: "{:.0%}" for k in ("factor_share", "assembly_share", "solve_share", "nan_share")}))
        print("   assembly = collocation_evaluate with Jacobian (includes its zeroing of the blocks);"
              " NaN scan = the engine's has_nan_matrix")
        krows = [r for r in res["d"] if "k_panel_us" in r]
        if krows:
            print("   LAPACK/BLAS calls of one condensation panel (eliminate_panel: LU of the m x n interior")
            print("   columns, then dlaswp/dtrsm/dgemm on the 2*NDIM+1 other columns), timed alone (us, GF/s; wall,")
            print("   best of 10 x repetitions; the last column assumes the engine's calls run at these speeds):")
            print(table(krows, [("problem", "problem"), ("panel", "m x n | rest"),
                                ("k_dgetrf_us", "dgetrf us"), ("k_dgetrf_gflops", "GF/s"),
                                ("k_dlaswp_us", "dlaswp us"), ("k_dtrsm_us", "dtrsm us"),
                                ("k_dtrsm_gflops", "GF/s"), ("k_dgemm_us", "dgemm us"),
                                ("k_dgemm_gflops", "GF/s"), ("k_condensation_share", "NTST x panel / factor")],
                        {"k_dgetrf_us": "{:.2f}", "k_dgetrf_gflops": "{:.2f}", "k_dlaswp_us": "{:.2f}",
                         "k_dtrsm_us": "{:.2f}", "k_dtrsm_gflops": "{:.2f}", "k_dgemm_us": "{:.2f}",
                         "k_dgemm_gflops": "{:.2f}", "k_condensation_share": "{:.0%}"}))
        print()
    if "e" in parts and not args.nested:
        log("part e: BLAS variants (subprocesses)")
        res["e"] = part_e(args)
        print("e. The same engine under each installed BLAS (subprocesses; dgemm via ctypes on libblas.so.3)")
        print(table(res["e"], [("variant", "variant"), ("blas", "BLAS loaded"), ("dgemm200", "dgemm200 GF/s"),
                               ("dgemm1000", "dgemm1000 GF/s"), ("rod20_ms", "rod NTST=20 ms/step"),
                               ("rod160_ms", "rod NTST=160 ms/step"), ("factor20_ms", "factor ms (NTST=20)"),
                               ("factor20_gflops", "factor GF/s"), ("assembly20_ms", "assembly ms")],
                    {k: "{:.3g}" for k in ("dgemm200", "dgemm1000", "rod20_ms", "rod160_ms", "factor20_ms",
                                           "factor20_gflops", "assembly20_ms")}))
        print()
    res["machine"]["loadavg_end"] = os.getloadavg()
    res["machine"]["busy_after"] = busy_fraction()
    res["seconds"] = time.perf_counter() - t_start
    if not args.nested:
        print(f"# total {res['seconds']:.1f} s; load average at the end {res['machine']['loadavg_end'][0]:.2f}; "
              f"{100 * (res['machine']['busy_after'] or 0):.0f}% busy just after (other jobs slow these numbers)")
    if args.json:
        Path(args.json).write_text(json.dumps(_jsonable(res), indent=1))
        if not args.nested:
            print(f"# wrote {args.json}")


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items() if not str(k).startswith("_")}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if hasattr(x, "__dataclass_fields__"):
        return _jsonable(vars(x))
    return x


if __name__ == "__main__":
    main()
