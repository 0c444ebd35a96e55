"""Sweeps: a list of independent tasks run through any ``concurrent.futures.Executor``.

``sweep(fn, tasks)`` calls ``fn(**params)`` for every ``params`` dict in ``tasks``
and returns the results in the order of ``tasks``, whatever the order in which
they finish.  The executor is a process pool by default; any
``concurrent.futures.Executor`` can be given instead, e.g. a thread pool, or
``dask.distributed``'s ``client.get_executor()`` unchanged (docs/charts.md).

* A task that raises is recorded (its index, parameters, the exception's type,
  message and traceback) and the other tasks go on: ``SweepResult.failures``.
  A worker that dies (a crash in compiled code) fails the tasks it took the
  same way; the sweep itself does not raise.
* Tasks are pickled in the calling process first: a task that cannot be
  pickled, or whose pickle exceeds ``MAX_TASK_BYTES`` (a task names its
  parameters; the worker builds the state it needs), is refused before
  anything runs, with a ValueError naming it.
* Progress: a tqdm bar on stderr when stderr is a terminal (``progress=None``),
  forced on or off with ``progress=True/False``.

Why processes by default, not threads (the compiled calls do release the GIL):
a task also runs Python between the compiled calls (the continuation driver,
building solutions, numpy), which holds the GIL; a crash in compiled code
takes down one worker, not the caller; and a process pool has the same model
as a distributed cluster (nothing shared, tasks pickled).  The measurement is
in docs/charts.md (benchmarks/chart_throughput.py): 95 % of a chart cell's CPU
time and 78 % of a chart column's is in the compiled calls.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import pickle
import sys
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable, Optional, Sequence

__all__ = ["sweep", "SweepResult", "TaskFailure", "SweepError", "make_executor", "default_workers",
           "MAX_TASK_BYTES", "EXECUTORS"]

#: largest pickled task (function reference + parameters) accepted
MAX_TASK_BYTES = 64 * 1024
#: executor names accepted by :func:`make_executor` (besides an Executor instance)
EXECUTORS = ("process", "thread", "serial")


@dataclass(frozen=True)
class TaskFailure:
    """A task that raised (or whose worker died): what it was and what went wrong.

    Attributes
    ----------
    index : int
        The task's position in ``tasks``.
    params : dict
        Its parameters.
    error : str
        The exception's type name.
    message : str
        The exception's message.
    traceback : str
        The worker's traceback ("" when the worker died).
    """

    index: int
    params: dict
    error: str          #: the exception's type name
    message: str
    traceback: str = ""

    def __str__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"task {self.index} ({args}): {self.error}: {self.message}"

    def as_dict(self):
        """The failure as plain data (for JSON), without the traceback.

        Returns
        -------
        dict
            ``index``, ``params``, ``error``, ``message``.
        """
        return {"index": self.index, "params": self.params, "error": self.error, "message": self.message}


class SweepError(RuntimeError):
    """Raised by :meth:`SweepResult.raise_failures`: carries the failures.

    Parameters
    ----------
    failures : iterable of TaskFailure

    Attributes
    ----------
    failures : list of TaskFailure
    """

    def __init__(self, failures):
        self.failures = list(failures)
        lines = "\n  ".join(str(f) for f in self.failures[:10])
        more = f"\n  ... and {len(self.failures) - 10} more" if len(self.failures) > 10 else ""
        super().__init__(f"{len(self.failures)} task(s) failed:\n  {lines}{more}")


@dataclass
class SweepResult:
    """The outcome of :func:`sweep`.

    Attributes
    ----------
    results : list, length ntasks
        ``results[i]``: what ``fn(**tasks[i])`` returned (None where it failed).
    failures : list of TaskFailure
        The failed tasks, by index.
    seconds : float
        Wall-clock time of the sweep.
    executor : str
        The executor's name (``'process'``, ``'thread'``, ``'serial'`` or the
        type name of one given).
    workers : int or None
        Number of workers (None for an executor given without ``workers``).
    """

    results: list
    failures: list = field(default_factory=list)
    seconds: float = 0.0
    executor: str = ""
    workers: Optional[int] = None

    @property
    def ok(self):
        """True when no task failed."""
        return not self.failures

    def raise_failures(self):
        """Raise if any task failed; else return this result.

        Returns
        -------
        SweepResult
            self.

        Raises
        ------
        SweepError
            Some tasks failed (the first ten listed in the message).
        """
        if self.failures:
            raise SweepError(self.failures)
        return self


def default_workers() -> int:
    """The number of CPUs this process may run on.

    Returns
    -------
    int
        At least 1.
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:          # not Linux
        return max(1, os.cpu_count() or 1)


def make_executor(kind="process", workers=None, preload=()):
    """A new executor of the given kind.

    Parameters
    ----------
    kind : {'process', 'thread', 'serial'}, optional
        'process': a pool of ``workers`` processes, started by the forkserver
        method where available (the workers are forked from a clean server
        that has imported ``preload``, not from the caller, which may hold
        threads, e.g. a Dask client's); 'thread': a thread pool; 'serial': none
        (:func:`sweep` runs the tasks in the calling process, in order).
    workers : int, optional
        Number of workers (default :func:`default_workers`).
    preload : sequence of str, optional
        Modules the forkserver imports once for all workers.

    Returns
    -------
    concurrent.futures.Executor or None
        None for 'serial'.

    Raises
    ------
    ValueError
        An unknown kind, or workers not a positive integer.
    """
    if kind not in EXECUTORS:
        raise ValueError(f"unknown executor {kind!r}; known: {', '.join(EXECUTORS)} "
                         "(or pass a concurrent.futures.Executor)")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    n = workers or default_workers()
    if kind == "serial":
        return None
    if kind == "thread":
        return cf.ThreadPoolExecutor(max_workers=n)
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    if ctx.get_start_method() == "forkserver":
        # with a preload list the server also gets this process's sys.path (a task's module
        # must be importable there); no effect once the server runs
        ctx.set_forkserver_preload(["coathanger.sweep", *preload])
    return cf.ProcessPoolExecutor(max_workers=n, mp_context=ctx)


def _call(fn, params):
    """In the worker: fn(**params), an exception returned as data (type, message, traceback)
    so that it reaches the caller whatever the executor does with exceptions."""
    try:
        return True, fn(**params)
    except Exception as exc:
        return False, (type(exc).__name__, str(exc), traceback.format_exc())


def _checked(fn, tasks):
    tasks = list(tasks)
    for i, params in enumerate(tasks):
        if not isinstance(params, dict):
            raise TypeError(f"task {i}: parameters must be a dict (fn is called as fn(**params)), "
                            f"got {type(params).__name__}")
        try:
            size = len(pickle.dumps((fn, params)))
        except Exception as exc:
            raise ValueError(f"task {i} ({', '.join(params)}) cannot be pickled: {exc}; a task must be "
                             "a module-level function and plain parameters") from None
        if size > MAX_TASK_BYTES:
            raise ValueError(f"task {i} pickles to {size} bytes (> MAX_TASK_BYTES = {MAX_TASK_BYTES}): "
                             "pass parameters, not large state; the worker should build what it needs")
    return tasks


def sweep(fn: Callable[..., Any], tasks: Sequence[dict], *, executor=None, workers=None,
          progress=None, desc=None, preload=()) -> SweepResult:
    """Run ``fn(**params)`` for each ``params`` in ``tasks``; results in task order.

    Parameters
    ----------
    fn : callable
        A module-level function (it is pickled for process pools).
    tasks : sequence of dict, length ntasks
        The parameters of each call.
    executor : None, str or concurrent.futures.Executor, optional
        None or 'process' (a new process pool of ``workers`` processes, shut
        down at the end), 'thread', 'serial', or any
        ``concurrent.futures.Executor`` (used as it is and left open: e.g.
        ``distributed.Client(...).get_executor()``).
    workers : int, optional
        Workers of a new pool (default: the CPUs available).
    progress : bool, optional
        A tqdm bar on stderr; None: when stderr is a terminal.
    desc : str, optional
        The bar's label (default fn's name).
    preload : sequence of str, optional
        Modules the forkserver imports once for all workers.

    Returns
    -------
    SweepResult
        A failing task is recorded in ``failures``; the sweep does not raise.

    Raises
    ------
    TypeError
        fn not callable, a task not a dict, or an executor of another type.
    ValueError
        A task that cannot be pickled or pickles to more than
        :data:`MAX_TASK_BYTES`, or a bad ``executor`` / ``workers`` (see
        :func:`make_executor`); nothing has run then.
    """
    if not callable(fn):
        raise TypeError(f"fn must be callable, got {type(fn).__name__}")
    tasks = _checked(fn, tasks)
    own = executor is None or isinstance(executor, str)
    if own:
        kind = executor or "process"
        pool = make_executor(kind, workers, preload)
        name, nworkers = kind, (1 if kind == "serial" else workers or default_workers())
    elif isinstance(executor, cf.Executor):
        pool, name, nworkers = executor, type(executor).__name__, workers
    else:
        raise TypeError(f"executor must be None, one of {EXECUTORS} or a concurrent.futures.Executor, "
                        f"got {type(executor).__name__}")
    results = [None] * len(tasks)
    failures = []
    t0 = time.perf_counter()
    bar = _progress(len(tasks), progress, desc or getattr(fn, "__name__", "sweep"))

    def record(i, ok, value):
        if ok:
            results[i] = value
        else:
            failures.append(TaskFailure(i, dict(tasks[i]), *value))
        if bar is not None:
            bar.update(1)

    try:
        if pool is None:                          # serial: in this process, in order
            for i, params in enumerate(tasks):
                record(i, *_call(fn, params))
        else:
            futures = {pool.submit(_call, fn, params): i for i, params in enumerate(tasks)}
            for fut in cf.as_completed(futures):
                try:
                    ok, value = fut.result()
                except Exception as exc:          # the worker died, or the executor failed the task
                    ok, value = False, (type(exc).__name__, str(exc) or repr(exc), "")
                record(futures[fut], ok, value)
    finally:
        if bar is not None:
            bar.close()
        if own and pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    failures.sort(key=lambda f: f.index)
    return SweepResult(results, failures, time.perf_counter() - t0, name, nworkers)


def _progress(total, progress, desc):
    if progress is None:
        progress = total > 1 and sys.stderr is not None and sys.stderr.isatty()
    if not progress:
        return None
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit="task", file=sys.stderr, leave=False)
