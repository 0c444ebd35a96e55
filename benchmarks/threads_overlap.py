"""Do two engine runs in threads overlap in time, and give the numbers of
sequential runs? Two helical branches of fig04 (b1, b2), first one after
the other, then in two threads (coathanger.run_many).

    python benchmarks/threads_overlap.py [--repeat N]

Prints each run's [start, end] wall interval (relative to the batch's
start), the batch's wall time, and whether the branches are bit-identical."""

import argparse
import time

import numpy as np

import coathanger
from coathanger import engine
from coathanger.rod import driver
from coathanger.scenes import _scene


def starts():
    """The straight rod's first two branch points, the starts of the two runs.

    Returns
    -------
    bps : list of Solution
        BP1 and BP2.
    consts : dict
        The scenes' default engine constants.
    """
    params, consts = _scene.split({})
    straight = driver.straight_branch(params, dict(consts), nbp=2)
    return straight.branch_points[:2], consts


def timed(fn):
    """Call ``fn`` with the wall intervals of its engine calls recorded.

    The engine's call is wrapped for the duration of the call, then restored.

    Parameters
    ----------
    fn : callable
        Called without arguments.

    Returns
    -------
    result
        What ``fn`` returns.
    wall : float
        Its wall time.
    spans : list of tuple of float
        (start, end) of every engine call, from the start of ``fn``.
    """
    spans = []
    original = engine._call_cancellable

    def call(function, args, cancel):
        t0 = time.perf_counter()
        out = original(function, args, cancel)
        spans.append((t0, time.perf_counter()))
        return out

    engine._call_cancellable = call
    try:
        t0 = time.perf_counter()
        result = fn()
        wall = time.perf_counter() - t0
    finally:
        engine._call_cancellable = original
    return result, wall, [(a - t0, b - t0) for a, b in spans]


def main():
    """Run both branches one after the other and with run_many, and print the engine calls' overlap.

    Whether the results are bit-identical is printed too.
    """
    p = argparse.ArgumentParser()
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args()
    bps, consts = starts()
    kw = dict(ISW=-1, ICP=["B"], DS=0.02, DSMAX=0.2, NMX=60, ISP=0, ILP=0,
              **{k: consts[k] for k in ("NTST", "NCOL", "EPSL", "EPSU", "EPSS", "NWTN", "ITNW")})
    for rep in range(a.repeat):
        seq, wall_seq, spans_seq = timed(lambda: [coathanger.run(bp, **kw) for bp in bps])
        par, wall_par, spans_par = timed(lambda: coathanger.run_many(bps, **kw))
        same = all(np.array_equal(x[0].par, y[0].par) and np.array_equal(x[0].u0, y[0].u0)
                   for x, y in zip(seq, par))
        (a0, a1), (b0, b1) = sorted(spans_par)
        overlap = max(0.0, min(a1, b1) - max(a0, b0))
        print(f"sequential {wall_seq:.3f} s  engine spans "
              + ", ".join(f"[{x:.3f}, {y:.3f}]" for x, y in spans_seq))
        print(f"threads    {wall_par:.3f} s  engine spans "
              + ", ".join(f"[{x:.3f}, {y:.3f}]" for x, y in spans_par)
              + f"  overlap {overlap:.3f} s; speed-up {wall_seq / wall_par:.2f}; "
              f"bit-identical: {same}")


if __name__ == "__main__":
    main()
