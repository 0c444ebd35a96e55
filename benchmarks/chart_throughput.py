"""Chart throughput: cells per second of the stability charts with 1 and
2 workers, on a process pool, a thread pool, in-process, and on a local Dask cluster when
Dask is installed; and how much of a cell's time is spent in the compiled calls (which
release the GIL: the bound on what threads can gain).

    python3 benchmarks/chart_throughput.py                 # omega-B cells, about 2-4 min
    python3 benchmarks/chart_throughput.py --kind R_B      # R-B columns (continuation + spectra)
    python3 benchmarks/chart_throughput.py --cells 24 --json /tmp/chart_throughput.json

Every run of a configuration computes the same cells; the results are compared with the
in-process run bitwise (== on floats) and the table says so.  Wall time per
configuration includes starting the pool (process workers import coathanger once)."""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import busy_fraction, write_json  # noqa: E402

from coathanger.rod import charts  # noqa: E402


def omega_B_grid(cells):
    """About ``cells`` cells above B_1(omega): omega in [0.5, 3], B in [35, 80].

    Parameters
    ----------
    cells : int
        The number of cells wanted.

    Returns
    -------
    omega : list of float
        The whirl rates.
    B : list of float
        The loads (about sqrt(cells / 2) of them).
    """
    n_b = max(1, int(round(np.sqrt(cells / 2))))
    n_w = max(1, int(round(cells / n_b)))
    return list(np.linspace(0.5, 3.0, n_w)), list(np.linspace(35.0, 80.0, n_b))


def run_chart(kind, grid, executor, workers):
    """One chart on one executor, and its wall time.

    Parameters
    ----------
    kind : {'omega_B', 'R_B'}
        The chart.
    grid : tuple of list of float
        Its two axes.
    executor : str or concurrent.futures.Executor
        As :func:`coathanger.sweep.sweep` takes it.
    workers : int or None
        The number of workers.

    Returns
    -------
    chart : dict
        The chart.
    seconds : float
        Its wall time.
    """
    t0 = time.perf_counter()
    if kind == "omega_B":
        chart = charts.chart_omega_B(*grid, 0.05, executor=executor, workers=workers, progress=False)
    else:
        chart = charts.chart_R_B(*grid, executor=executor, workers=workers, progress=False)
    return chart, time.perf_counter() - t0


def compiled_fraction(repeat=6):
    """The share of an omega-B cell's CPU time spent in the compiled spectrum call (GIL released).

    CPU time (process_time), not wall time: on a loaded machine the wall time
    is mostly waiting.

    Parameters
    ----------
    repeat : int, optional
        The number of cells timed.

    Returns
    -------
    fraction : float
        The compiled call's CPU time over the cells' (building the helix, the
        call, the verdict).
    per_cell : float
        The CPU seconds per cell.
    """
    import coathanger
    from coathanger import core
    inner = [0.0]
    call = core.spectrum_api.compute_spectrum

    def timed(*args, **kw):
        t0 = time.process_time()
        try:
            return call(*args, **kw)
        finally:
            inner[0] += time.process_time() - t0
    core.spectrum_api.compute_spectrum = timed
    try:
        t0 = time.process_time()
        for k in range(repeat):
            w, B = 1.0 + 0.3 * k, 40.0 + 5 * k
            sol = charts.helix_solution(B, w, 0.05)
            sp = coathanger.spectrum(sol, count=charts.DAMPED_COUNT, shift=charts.DAMPED_SHIFTS[0],
                                     estimate=False, refine=False)
            charts.cell_verdict(sp.eigenvalues)
        total = time.process_time() - t0
    finally:
        core.spectrum_api.compute_spectrum = call
    return inner[0] / total, total / repeat


def compiled_fraction_R_B(R, B):
    """The share of one R-B column's CPU time spent in the two compiled calls (continuation and spectra).

    Parameters
    ----------
    R : float
        The column's R.
    B : list of float
        Its loads.

    Returns
    -------
    fraction : float
        The compiled calls' CPU time over the column's.
    seconds : float
        The column's CPU seconds.
    """
    from coathanger import core
    inner = [0.0]
    saved = {}

    def timed(owner, name):
        fn = getattr(owner, name)
        saved[(owner, name)] = fn

        def wrapper(*args, **kw):
            t0 = time.process_time()
            try:
                return fn(*args, **kw)
            finally:
                inner[0] += time.process_time() - t0
        setattr(owner, name, wrapper)
    timed(core.coathanger_api, "run_continuation")
    timed(core.spectrum_api, "compute_spectrum")
    try:
        t0 = time.process_time()
        charts.R_B_column(R, B)
        total = time.process_time() - t0
    finally:
        for (owner, name), fn in saved.items():
            setattr(owner, name, fn)
    return inner[0] / total, total


def dask_executor(workers, processes):
    """A local dask cluster and its client.

    Parameters
    ----------
    workers : int
        The number of workers (one thread each).
    processes : bool
        Processes or threads.

    Returns
    -------
    cluster : distributed.LocalCluster
        The cluster (close it after the client).
    client : distributed.Client
        Its client.
    """
    import logging
    from distributed import Client, LocalCluster
    # the nanny's warnings and tracebacks when it stops a worker at close() are not results
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=processes,
                           dashboard_address=None)
    return cluster, Client(cluster)


def differences(ref, values):
    """How two charts' values differ.

    Parameters
    ----------
    ref, values : list
        [max_re, lambda, unstable] of each chart, grids of the same shape.

    Returns
    -------
    dict
        'cells' (how many differ), 'max_re' and 'lambda' (the largest
        differences; infinite when a cell failed in one only), 'verdicts' (how
        many changed).
    """
    out = {"cells": 0, "max_re": 0.0, "lambda": 0.0, "verdicts": 0}
    for i, row in enumerate(ref[0]):
        for j, a in enumerate(row):
            b = values[0][i][j]
            la, lb, ua, ub = ref[1][i][j], values[1][i][j], ref[2][i][j], values[2][i][j]
            if (a, la, ua) == (b, lb, ub):
                continue
            out["cells"] += 1
            if a is None or b is None:
                out["max_re"] = float("inf")
                continue
            out["max_re"] = max(out["max_re"], abs(a - b))
            out["lambda"] = max(out["lambda"], abs(complex(*la) - complex(*lb)))
            out["verdicts"] += int(ua != ub)
    return out


def main(argv=None):
    """Compute one chart on every executor, check they agree, and print the table.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``): --kind, --cells, --only, --json.
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kind", choices=("omega_B", "R_B"), default="omega_B")
    ap.add_argument("--cells", type=int, default=32, help="omega-B cells (R_B: 4 columns of 5)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--only", default=None, help="comma-separated executors (serial is always run first)")
    a = ap.parse_args(argv)
    grid = (omega_B_grid(a.cells) if a.kind == "omega_B"
            else ([0.45, 0.553, 0.7, 0.9], [0.1, 1.0, 5.0, 20.0, 40.0]))
    ncells = len(grid[0]) * len(grid[1])
    print(f"chart {a.kind}: {ncells} cells; load average {os.getloadavg()[0]:.2f}, "
          f"busy {100 * (busy_fraction() or 0):.0f} %, CPUs {os.cpu_count()}")
    if a.kind == "omega_B":
        frac, per = compiled_fraction()
        print(f"one omega-B cell in this process: {per * 1e3:.0f} ms CPU, {100 * frac:.0f} % of it in the "
              "compiled spectrum call (GIL released)")
    else:
        R, dB = grid[0][1], grid[1]
        frac, per = compiled_fraction_R_B(R, [np.pi ** 3 * np.sqrt(R) + d for d in dB])
        print(f"one R-B column in this process: {per:.1f} s CPU, {100 * frac:.0f} % of it in the "
              "compiled calls (continuation and spectra; GIL released)")
    configs = [("serial", 1), ("process", 1), ("process", 2), ("thread", 1), ("thread", 2)]
    try:
        import distributed  # noqa: F401
        configs += [("dask threads", 2), ("dask processes", 1), ("dask processes", 2)]
    except ImportError:
        print("Dask is not installed: no Dask rows (pip install \".[dask]\")")
    if a.only:
        keep = set(a.only.split(","))
        configs = [c for c in configs if c[0] == "serial" or c[0] in keep]
    rows, ref = [], None
    for name, workers in configs:
        start = 0.0
        if name.startswith("dask"):
            t0 = time.perf_counter()
            cluster, client = dask_executor(workers, processes=name.endswith("processes"))
            start = time.perf_counter() - t0
            try:
                chart, secs = run_chart(a.kind, grid, client.get_executor(), None)
            finally:
                client.close()
                cluster.close()
        else:
            chart, secs = run_chart(a.kind, grid, name, workers)
        values = [chart["max_re"], chart["lambda"], chart["unstable"]]
        if ref is None:
            ref = values
        same = values == ref
        diff = differences(ref, values)
        n_ok = sum(v is not None for row in chart["max_re"] for v in row)
        rows.append({"executor": name, "workers": workers, "seconds": secs, "cluster_start": start,
                     "cells": n_ok, "cells_per_second": n_ok / secs, "identical": same,
                     "failures": len(chart["failures"]), "differences": diff})
        print(f"  {name:15s} {workers} worker(s): {secs:7.2f} s, {n_ok / secs:6.2f} cells/s"
              + (f" (+ {start:.1f} s cluster start)" if start else "")
              + ("" if same else f"  DIFFERENT: {diff['cells']} cell(s), max |d max_re| {diff['max_re']:.3g}, "
                                 f"max |d lambda| {diff['lambda']:.3g}, verdicts changed {diff['verdicts']}"))
    print()
    print("| executor | workers | wall s | cells/s | identical to in-process |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['executor']} | {r['workers']} | {r['seconds']:.2f} | {r['cells_per_second']:.2f} | "
              f"{'yes' if r['identical'] else 'NO'} |")
    print(f"\nload average after: {os.getloadavg()[0]:.2f}, busy {100 * (busy_fraction() or 0):.0f} %")
    if a.json:
        write_json(a.json, {"kind": a.kind, "cells": ncells, "grid": grid, "compiled_fraction": frac,
                            "cell_seconds_in_process": per, "rows": rows})


if __name__ == "__main__":
    main()
