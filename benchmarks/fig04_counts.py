"""fig04's engine cost: steps, Newton iterations, factorisations and engine
seconds summed over all its runs (RunStats), with its accuracy figures.

    python benchmarks/fig04_counts.py [--repeat N] [--json FILE]

Counts are exact and machine-independent; seconds are the best of N."""

import argparse
import json
import threading
import time

from coathanger import engine
from coathanger.scenes import _scene, fig04


VERBOSE = False


def measure():
    totals = {"runs": 0, "steps": 0, "newton": 0, "factorisations": 0, "engine_seconds": 0.0}
    original = engine.run_engine

    lock = threading.Lock()   # fig04 runs its helical branches in threads

    def counting(*a, **k):
        out = original(*a, **k)
        st = out[1]
        with lock:
            add(out, st)
        return out

    def add(out, st):
        totals["runs"] += 1
        totals["steps"] += st.steps
        totals["newton"] += st.newton
        totals["factorisations"] += st.factorisations
        totals["engine_seconds"] += st.seconds
        if VERBOSE:
            br = out[0]
            print(f"  run {totals['runs']:2d}: {len(br.pt):4d} points, {st.steps:4d} steps, "
                  f"{st.newton:4d} Newton, {st.factorisations:4d} factorisations, {st.seconds:.3f} s")

    engine.run_engine = counting
    try:
        t0 = time.perf_counter()
        result = fig04.compute({})
        totals["compute_seconds"] = time.perf_counter() - t0
    finally:
        engine.run_engine = original
    totals["points"] = sum(len(b["B"]) for b in result["branches"]) + len(result["straight"]["B"])
    for k in ("max_state_error", "max_profile_error", "max_B_error_rel"):
        totals[k] = result[k]
    totals["max_bp_rel_error"] = max(abs(e) for e in result["branch_point_rel_error"])
    totals["warnings"] = len(result["warnings"])
    return totals


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--json")
    p.add_argument("--verbose", action="store_true", help="one line per engine run")
    a = p.parse_args()
    global VERBOSE
    VERBOSE = a.verbose
    runs = [measure() for _ in range(a.repeat)]
    best = dict(runs[0])
    for k in ("engine_seconds", "compute_seconds"):
        best[k] = min(r[k] for r in runs)
    for k, v in best.items():
        print(f"{k:18s} {v:.4g}" if isinstance(v, float) else f"{k:18s} {v}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(best, f, indent=1)


if __name__ == "__main__":
    main()
