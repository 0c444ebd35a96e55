#!/usr/bin/env python3
"""Work against precision for the rod's eigenvalues: the direct spectrum, the 3-step homotopy, AUTO-07p.

(a) Direct spectrum (``coathanger.spectrum``, shift-invert Arnoldi + Newton, no
    estimate) over an NTST x NCOL ladder:
    * the unperturbed straight rod (T = gamma = omega = B = 0, P = 0.001, R = 1,
      y(1) = 0), the six lowest eigenvalues against Section 5.2's closed forms
      (coathanger.rod.exact);
    * the exact b1 helix at B = 35 (omega = 0, (per:bc12)), the four lowest against
      the direct spectrum at NTST = 64, NCOL = 6 ("refined"; the same values agree
      with tests/reference's independent helix spectrum to 1e-9, see
      tests/test_stability_checks.py).
(b) The paper's 3-step homotopy on the engine (``coathanger.rod.eigen_homotopy``):
    step 1 (BPs in lam_i up to 40 on rod_eig30) + step 2 of every BP found, over
    NTST x NCOL; the same errors (step-2 eigenvalues) on the same two problems.
(c) The 42-dimensional eigenvalue continuation: the lowest pair of the straight rod
    traced in B from 0 to 30 on rod_eig42 (NTST 24, NCOL 6; ICP = B, lam_r, lam_i,
    DS 0.6, DSMAX 3), and the steps 1-3 before it, timed with coathanger and with
    Debian's AUTO-07p running the emitted equations (write_auto07p: rod_eig30.f90,
    rod_eig42.f90, the same constants), OMP_NUM_THREADS = 1.

Timings are wall seconds, the minimum of --repeat runs (the machine is shared by
several jobs: the minimum is the least disturbed run). AUTO's numbers are its
run() calls inside its Python layer (the compile of the equations excluded: the
executable is built by a first, untimed script run).

    python benchmarks/stability_work_precision.py --quick
    python benchmarks/stability_work_precision.py --repeat 3 --json out/stability_work_precision.json
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))   # tests/stability_points.py: exact states as Solutions

import _auto07p  # noqa: E402
from _common import busy_fraction, write_json  # noqa: E402

import stability_points as sp  # noqa: E402
from coathanger.rod import exact  # noqa: E402


#: CPU seconds of this process (the minimum of the repeats), beside the wall times: on an
#: overloaded machine the wall time is mostly waiting (15x the CPU time was seen)
CPU = {}


def best_of(repeat, fn, key=None):
    """The least wall time of ``repeat`` calls and the last result.

    Parameters
    ----------
    repeat : int
        The number of calls.
    fn : callable
        Called without arguments.
    key : str, optional
        When given, the least CPU time is kept in ``CPU[key]``.

    Returns
    -------
    seconds : float
        The least wall time.
    result
        What the last call returned.
    """
    best, cpu, out = np.inf, np.inf, None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        best = min(best, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    if key is not None:
        CPU[key] = cpu
    return best, out


def closed_forms(count):
    """The lowest exact eigenvalues of the unperturbed rod (Section 5.2).

    Parameters
    ----------
    count : int
        How many.

    Returns
    -------
    ndarray, shape (count,), complex
        i mu for the lowest frequencies of x-bending, y-bending and torsion.
    """
    mus = np.concatenate([exact.x_bending_frequencies(6), exact.y_bending_frequencies(6),
                          exact.torsion_frequencies(3)])
    return 1j * np.sort(mus)[:count]


def rel_error(got, want):
    """The largest relative distance from a wanted eigenvalue to the nearest one computed.

    Parameters
    ----------
    got : array_like, shape (m,), complex
        The computed eigenvalues.
    want : array_like, shape (k,), complex
        The reference ones.

    Returns
    -------
    float
        max over ``want`` of min |got - w| / |w|.
    """
    got = np.asarray(got)
    return max(np.min(np.abs(got - w)) / abs(w) for w in want)


def problems(count_exact=6):
    """The problems of the comparison.

    Parameters
    ----------
    count_exact : int, optional
        How many exact eigenvalues of the unperturbed rod.

    Returns
    -------
    dict of str to tuple
        name: (a maker of the base solution from (ntst, ncol), the end
        condition, the reference eigenvalues, lam_i_max of the homotopy).
    """
    exact_lam = closed_forms(count_exact)
    ref_b1 = sp.upper(sp.spectrum(sp.helix_solution(1, 35.0, 64, 6), "centre", count=16).eigenvalues)[:4]
    return {
        "unperturbed (Section 5.2)": (lambda n, c: sp.straight_solution(n, c), "pin", exact_lam, 40.0),
        "b1, B = 35 (refined)": (lambda n, c: sp.helix_solution(1, 35.0, n, c), "centre", ref_b1, 25.0),
    }


def part_a(ladder, repeat):
    """Part a: the direct spectrum on a ladder of meshes: time and error.

    Parameters
    ----------
    ladder : list of tuple of int
        (NTST, NCOL) pairs.
    repeat : int
        The number of timed calls (the least is kept).

    Returns
    -------
    list of dict
        One row per problem and mesh: 'problem', 'method', 'NTST', 'NCOL',
        'seconds', 'cpu', 'error', 'count'.
    """
    rows = []
    for name, (make, end, want, _) in problems().items():
        for ntst, ncol in ladder:
            sol = make(ntst, ncol)
            t, s = best_of(repeat, lambda: sp.spectrum(sol, end, count=2 * len(want) + 4, shift=0.05j), "a")
            rows.append({"problem": name, "method": "direct", "NTST": ntst, "NCOL": ncol,
                         "seconds": t, "cpu": CPU["a"], "error": rel_error(s.eigenvalues, want), "count": len(want)})
            print(f"  direct   {name:28s} NTST {ntst:3d} NCOL {ncol}  {t:8.3f} s  err {rows[-1]['error']:.2e}",
                  flush=True)
    return rows


def part_b(ladder, repeat):
    """Part b: the homotopy's steps 1 and 2 on a ladder of meshes: time and error.

    Parameters
    ----------
    ladder : list of tuple of int
        (NTST, NCOL) pairs.
    repeat : int
        The number of timed calls.

    Returns
    -------
    list of dict
        One row per problem and mesh, the keys of :func:`part_a`'s (error None
        when no eigenvalue is found).
    """
    from coathanger.rod import eigen_homotopy as eh
    from coathanger.stability.homotopy import eigenvalue
    rows = []
    for name, (make, end, want, lam_max) in problems().items():
        for ntst, ncol in ladder:
            h = eh.rod_homotopy({"NTST": ntst, "NCOL": ncol, "EPSS": 1e-10})
            base = make(ntst, ncol)

            def steps():
                _, bps = h.branch_points(base, lam_max)
                return [eigenvalue(h.grow_imaginary(bp).solution) for bp in bps]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                t, lam = best_of(repeat, steps, "b")
            below = [w for w in want if abs(w) < lam_max]   # step 1 looks below lam_max only
            rows.append({"problem": name, "method": "homotopy (steps 1+2)", "NTST": ntst, "NCOL": ncol,
                         "seconds": t, "cpu": CPU["b"], "error": rel_error(lam, below) if lam else None,
                         "count": len(lam)})
            print(f"  homotopy {name:28s} NTST {ntst:3d} NCOL {ncol}  {t:8.3f} s  err {rows[-1]['error']:.2e}"
                  f"  ({len(lam)} eigenvalues below {lam_max})", flush=True)
    return rows


def part_c(repeat, with_auto=True):
    """Part c: steps 1-3 and the trace in B (straight rod, lowest pair): coathanger against AUTO-07p.

    Parameters
    ----------
    repeat : int
        The number of timed runs (the least is kept).
    with_auto : bool, optional
        Whether to run AUTO-07p.

    Returns
    -------
    dict
        'coathanger' and 'auto07p' (the time of each step, the BPs, the trace's
        points and end), 'ratio_auto_over_coathanger'; 'auto07p' holds only
        'skipped' when AUTO-07p is not available.
    """
    from coathanger.rod import eigen_homotopy as eh
    from coathanger.stability.homotopy import eigenvalue
    out = {}
    h = eh.rod_homotopy()   # NTST 24, NCOL 6 as write_auto07p
    base = eh.straight_solution(h)
    consts = {"EPSL": 1e-12, "EPSU": 1e-12, "EPSS": 1e-10, "ITNW": 9, "NWTN": 3, "IAD": 0}
    times = {k: np.inf for k in ("step1", "step2", "step3", "trace")}
    for _ in range(repeat):
        t0 = time.perf_counter()
        _, bps = h.branch_points(base, 150.0, ds=0.5, dsmax=3.0, constants=consts)
        t1 = time.perf_counter()
        s2 = h.grow_imaginary(bps[0], constants=consts).solution
        t2 = time.perf_counter()
        s3 = h.grow_real(s2, constants=consts).solution
        t3 = time.perf_counter()
        br = h.trace(s3, "B", 30.0, ds=0.6, dsmax=3.0, nmx=400, constants=consts)[0]
        t4 = time.perf_counter()
        for k, v in zip(times, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
            times[k] = min(times[k], v)
    end = br.solutions[-1]
    out["coathanger"] = {"seconds": times, "bps": len(bps), "trace_points": int(len(br.par)),
                         "B_end": float(end.par[0]), "lam_end": [eigenvalue(end).real, eigenvalue(end).imag]}
    print(f"  coathanger: {len(bps)} BPs; steps {times['step1']:.2f} / {times['step2']:.2f} / "
          f"{times['step3']:.2f} s; trace {times['trace']:.2f} s ({len(br.par)} points), "
          f"lam(B=30) = {eigenvalue(end).imag:.12f} i", flush=True)
    if not with_auto:
        return out
    ok, why = _auto07p.available()
    if not ok:
        out["auto07p"] = {"skipped": why}
        print(f"  AUTO-07p skipped: {why}")
        return out
    work = Path(tempfile.mkdtemp(prefix="auto07p-rod-eig-"))
    eh.write_auto07p(work)
    body = """
r1 = _timed(e='rod_eig30', c='rod_eig30')
bps = [s for s in r1() if s['TY name'] == 'BP']
r2 = _timed(bps[0], ISW=-1, ISP=0, UZSTOP={'nu_i': [1.0, -1.0]}, DS=0.1, DSMAX=1e6)
r3 = _timed(r2()[-1], e='rod_eig42', c='rod_eig42')
r4 = _timed(r3()[-1], ICP=['B', 'lam_r', 'lam_i'], UZSTOP={'B': [30.0]}, DS=0.6, DSMAX=3.0, ISP=0, NMX=400)
s = r4()[-1]
_emit(bps=len(bps), bp_lam=[b['lam_i'] for b in bps], trace_points=len(r4[0]), B_end=s['B'],
      lam_end=[s['lam_r'], s['lam_i']])
"""
    _auto07p.run_script(work, body, timeout=1800)   # builds the executables (untimed)
    best = None
    for _ in range(repeat):
        d = _auto07p.run_script(work, body, timeout=1800)
        if best is None or sum(d["runs"]) < sum(best["runs"]):
            best = d
    at = dict(zip(("step1", "step2", "step3", "trace"), best["runs"]))
    out["auto07p"] = {"seconds": at, "bps": best["bps"], "trace_points": best["trace_points"],
                      "B_end": best["B_end"], "lam_end": best["lam_end"], "total_times": best["total_times"],
                      "blas": _auto07p.auto_blas_note(), "workdir": str(work)}
    print(f"  AUTO-07p:   {best['bps']} BPs; steps {at['step1']:.2f} / {at['step2']:.2f} / "
          f"{at['step3']:.2f} s; trace {at['trace']:.2f} s ({best['trace_points']} points), "
          f"lam(B=30) = {best['lam_end'][1]:.12f} i", flush=True)
    ratios = {k: at[k] / times[k] for k in times}
    out["ratio_auto_over_coathanger"] = ratios
    print("  ratio AUTO / coathanger: " + ", ".join(f"{k} {v:.2f}" for k, v in ratios.items()))
    return out


def table(rows):
    """Print the rows of parts a and b as a Markdown table.

    Parameters
    ----------
    rows : list of dict
        What :func:`part_a` and :func:`part_b` return.
    """
    print(f"\n| problem | method | NTST | NCOL | wall s (min) | CPU s (min) | max rel. error |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        err = "–" if r["error"] is None else f"{r['error']:.1e}"
        print(f"| {r['problem']} | {r['method']} | {r['NTST']} | {r['NCOL']} | {r['seconds']:.3f} | "
              f"{r['cpu']:.3f} | {err} |")


def main(argv=None):
    """Run the parts asked for and print their tables (the load before and after is recorded).

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``): --quick, --repeat, --parts,
        --no-auto, --json.
    """
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="a short ladder, repeat 1")
    p.add_argument("--repeat", type=int, default=3, help="minimum of N runs for every timing")
    p.add_argument("--parts", default="a,b,c")
    p.add_argument("--no-auto", action="store_true")
    p.add_argument("--json", help="write every number to this file")
    a = p.parse_args(argv)
    repeat = 1 if a.quick else a.repeat
    ladder_a = ([(4, 3), (8, 3), (8, 6)] if a.quick else
                [(4, 2), (8, 2), (16, 2), (4, 3), (8, 3), (16, 3), (4, 4), (8, 4), (16, 4), (8, 6), (16, 6), (32, 6)])
    ladder_b = [(8, 4), (12, 6)] if a.quick else [(6, 4), (12, 4), (6, 6), (12, 6), (24, 6)]
    parts = set(a.parts.split(","))
    out = {"load_before": os.getloadavg(), "busy_before": busy_fraction(), "repeat": repeat}
    rows = []
    if "a" in parts:
        print("(a) direct spectrum", flush=True)
        rows += part_a(ladder_a, repeat)
    if "b" in parts:
        print("(b) 3-step homotopy (steps 1 + 2)", flush=True)
        rows += part_b(ladder_b, repeat)
    out["rows"] = rows
    if rows:
        table(rows)
    if "c" in parts:
        print("\n(c) 42-dim eigenvalue continuation, coathanger vs AUTO-07p", flush=True)
        out["continuation"] = part_c(repeat, with_auto=not a.no_auto)
    out["load_after"] = os.getloadavg()
    out["busy_after"] = busy_fraction()
    print(f"\nload average before {out['load_before'][0]:.1f}, after {out['load_after'][0]:.1f} "
          f"(2 cores; timings are the minimum of {repeat})")
    if a.json:
        write_json(a.json, out)


if __name__ == "__main__":
    main()
