"""coathanger.sweep: independent tasks on any concurrent.futures executor (issue 9 item 4).

The task functions are module-level here: a process pool's workers import this module
by name (the forkserver gets the caller's sys.path), as they would a user's."""

import concurrent.futures as cf
import io
import math
import os
import sys

import numpy as np
import pytest

from coathanger.sweep import MAX_TASK_BYTES, SweepError, make_executor, sweep


def scaled_root(x, scale=1.0):
    """math.sqrt raises ValueError for x < 0: a failing task."""
    return scale * math.sqrt(x), os.getpid()


def noisy_sum(n, seed):
    """A float result that depends on the order of many operations: any difference between
    executors would show in the last bits."""
    rng = np.random.default_rng(seed)
    return float(np.sum(np.sin(rng.standard_normal(n)) ** 3))


def die(x):
    os._exit(3)          # a crash in compiled code looks like this to the pool


TASKS = [{"x": float(x), "scale": 0.5} for x in (4.0, -1.0, 9.0, 0.0, 2.0, -3.0, 16.0)]


@pytest.mark.parametrize("executor", ["process", "thread", "serial"])
def test_results_in_task_order_and_failures_with_their_parameters(executor):
    res = sweep(scaled_root, TASKS, executor=executor, workers=2)
    want = [None if t["x"] < 0 else 0.5 * math.sqrt(t["x"]) for t in TASKS]
    assert [None if r is None else r[0] for r in res.results] == want
    assert [f.index for f in res.failures] == [1, 5]
    f = res.failures[0]
    assert f.params == {"x": -1.0, "scale": 0.5} and f.error == "ValueError"
    assert "math domain error" in f.message and "scaled_root" in f.traceback
    assert "task 1 (x=-1.0, scale=0.5): ValueError" in str(f)
    with pytest.raises(SweepError, match="2 task"):
        res.raise_failures()
    if executor == "process":
        assert os.getpid() not in {r[1] for r in res.results if r is not None}
    else:
        assert {r[1] for r in res.results if r is not None} == {os.getpid()}


def test_results_bitwise_identical_whatever_the_executor_and_worker_count():
    tasks = [{"n": 20000 + 1000 * k, "seed": k} for k in range(8)]
    ref = sweep(noisy_sum, tasks, executor="serial").results
    for executor, workers in (("process", 1), ("process", 2), ("thread", 2)):
        got = sweep(noisy_sum, tasks, executor=executor, workers=workers).results
        assert got == ref, (executor, workers)          # == on floats: bitwise


def test_a_dead_worker_fails_its_tasks_not_the_sweep():
    res = sweep(die, [{"x": 1}, {"x": 2}], workers=1)
    assert res.results == [None, None]
    assert [f.error for f in res.failures] == ["BrokenProcessPool"] * 2
    assert res.failures[1].params == {"x": 2}


def test_a_given_executor_is_used_as_it_is_and_left_open():
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        res = sweep(scaled_root, [{"x": 1.0}, {"x": 4.0}], executor=pool)
        assert [r[0] for r in res.results] == [1.0, 2.0] and res.executor == "ThreadPoolExecutor"
        assert pool.submit(lambda: 7).result() == 7        # still open


def test_tasks_are_checked_before_anything_runs():
    with pytest.raises(ValueError, match="task 0 .* cannot be pickled"):
        sweep(lambda x: x, [{"x": 1}])
    with pytest.raises(ValueError, match=f"task 1 pickles to .* MAX_TASK_BYTES = {MAX_TASK_BYTES}"):
        sweep(scaled_root, [{"x": 1.0}, {"x": 1.0, "scale": np.zeros(20000)}])
    with pytest.raises(TypeError, match="task 0: parameters must be a dict"):
        sweep(scaled_root, [(1.0,)])
    with pytest.raises(ValueError, match="unknown executor 'cluster'"):
        sweep(scaled_root, [{"x": 1.0}], executor="cluster")
    with pytest.raises(ValueError, match="workers must be a positive integer"):
        sweep(scaled_root, [{"x": 1.0}], workers=0)
    with pytest.raises(TypeError, match="executor must be"):
        sweep(scaled_root, [{"x": 1.0}], executor=3)
    assert make_executor("serial") is None


def test_progress_quiet_when_stderr_is_not_a_terminal(monkeypatch):
    err = io.StringIO()                   # not a terminal
    monkeypatch.setattr(sys, "stderr", err)
    sweep(scaled_root, TASKS, executor="serial")
    assert err.getvalue() == ""
    sweep(scaled_root, TASKS, executor="serial", progress=True, desc="roots")
    assert "roots:" in err.getvalue() and "/7" in err.getvalue()      # a bar was drawn
