"""Two-parameter continuation (ISW = 2): a special point continued in a second parameter.

``run(point, ISW=2, ICP=[a, b])`` goes to the handler of the run's problem
type and the point's type, looked up in :data:`coathanger.codim2.registry.HANDLERS`
(keyed by (IPS, point type), e.g. ``(4, "LP")``). A handler is given a
:class:`Request` and returns an :class:`ExtendedRun`: the extended problem
whose solutions are the special points, its starting solution and the
constants of its run; the runner carries the run out (ISW = 1 of the extended
problem). Handlers never import the runner: what they need of it (its
problem loader, ``run`` itself for a preliminary run) comes in the request.

The handlers: :mod:`coathanger.equilibria` (folds and Hopf points of
equilibria, IPS = 1), :mod:`coathanger.folds`, :mod:`coathanger.branch_points`
and :mod:`coathanger.hopf_bvp` (folds, branch points and Hopf points of
BVPs, IPS = 4), :mod:`coathanger.cycle_loci` (folds, period doublings and
torus bifurcations of periodic orbits, IPS = 2).
"""

from __future__ import annotations

from typing import Any, Callable, NamedTuple, Optional

__all__ = ["Request", "ExtendedRun"]


class Request(NamedTuple):
    """What a handler is given.

    Attributes
    ----------
    problem : coathanger.compile.CompiledProblem
        The base problem.
    point : coathanger.results.Solution or None
        The special point to continue (None: a fresh start, which the
        handlers refuse).
    constants : coathanger.constants.Constants
        The run's constants, validated (ICP: the two-parameter run's).
    linearisation : object, optional
        ``run(..., linearisation=)``: the problem's linearisation when it is
        not built in.
    load_problem : callable, optional
        The runner's problem loader, ``load_problem(source)`` for a built-in
        name, a Model or a CompiledProblem (shared with the runs' cache).
    run : callable, optional
        The runner's ``run``, for a handler whose start needs a run of its own.
    """

    problem: Any
    point: Any
    constants: Any
    linearisation: Any = None
    load_problem: Optional[Callable] = None
    run: Optional[Callable] = None


class ExtendedRun(NamedTuple):
    """What a handler returns: the run that continues the point.

    Attributes
    ----------
    problem : coathanger.compile.CompiledProblem
        The extended problem.
    start : coathanger.results.Solution
        Its starting solution (``start.problem`` is ``problem``).
    constants : coathanger.constants.Constants
        The constants of its run (ISW = 1, ICP: the extended problem's free
        parameters).
    check : callable, optional
        ``check(diagram)`` after the run: raises
        :class:`~coathanger.errors.RunError` if its points are not special
        points of the kind continued.
    """

    problem: Any
    start: Any
    constants: Any
    check: Optional[Callable] = None
