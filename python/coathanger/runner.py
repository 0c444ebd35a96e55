"""AUTO-style driver: ``run``, restart from a label, switch branch, save, load.

    import coathanger as ch
    r1 = ch.run("bvp", c="demos/c.bvp")          # constants file, AUTO format
    r2 = ch.run(r1("BP1"), ISW=-1, NMX=20)       # switch at the first BP
    ch.save(r1 + r2, "bvp", directory="out")     # b.bvp, s.bvp, d.bvp

A run returns a :class:`~coathanger.results.BifurcationDiagram` holding one
branch. Constants are AUTO-07p's keys; keyword overrides are validated like a
file, and every error names the key and where it came from.
"""

from __future__ import annotations

import logging
import os
import threading
import warnings
from typing import Any, Optional

import numpy as np

from . import engine
from .constants import Constants, ConstantsError, free_parameter_count, read_constants, validate
from .engine import ALGEBRAIC_NCOL, ALGEBRAIC_NTST
from .errors import NoConvergence, NoConvergenceWarning, RunError
from .memo import PerObject
from .results import BifurcationDiagram, Branch, Solution

log = logging.getLogger("coathanger")

__all__ = ["run", "run_many", "problem", "NoConvergence", "RunError", "ConstantsError"]


def supported_ips(prob) -> tuple:
    """The problem types a problem can be run as.

    Parameters
    ----------
    prob : CompiledProblem
        The problem (its ``nbc``, ``nint`` and ``cycle_locus``, if any).

    Returns
    -------
    tuple of int
        ``(1, 2)``, equilibria of u' = f(u, p) and its periodic orbits, for a
        problem without boundary or integral conditions; ``(2,)`` for a locus
        of cycles (:mod:`coathanger.cycle_loci`); else ``(4,)``, a BVP.  The
        first is the default IPS.
    """
    if getattr(prob, "cycle_locus", None):
        return (2,)     # a locus of cycles: periodic with conditions of its own (cycle_loci)
    return (1, 2) if prob.nbc == 0 and prob.nint == 0 else (4,)


def _as_equilibrium(sol: Solution) -> Solution:
    """An equilibrium as AUTO stores it (IPS=1): one node, NTST=1, NCOL=0."""
    sol.t, sol.u = sol.t[:1].copy(), sol.u[:1].copy()
    if sol.udot is not None:
        sol.udot = sol.udot[:1].copy()
    sol.ntst, sol.ncol, sol.ips = 1, 0, 1
    return sol


def _equilibrium_start(sol: Solution) -> "engine.Start":
    """The constant solution on the one-interval mesh of an equilibrium."""
    nodes = ALGEBRAIC_NTST * ALGEBRAIC_NCOL + 1
    u = np.repeat(np.asarray(sol.u, float)[:1], nodes, axis=0)
    udot = None if sol.udot is None else np.repeat(np.asarray(sol.udot, float)[:1], nodes, axis=0)
    return engine.Start(t=np.linspace(0.0, 1.0, ALGEBRAIC_NTST + 1), ncol=ALGEBRAIC_NCOL, u=u,
                        par=sol.par, udot=udot, pardot=sol.pardot)


_PROBLEMS: dict = {}
# Runs in threads (run_many) load a problem once, not once per thread.
_PROBLEMS_LOCK = threading.Lock()
#: compiled problems of the Models run, by the Model itself (an id() could be a dead one's)
_MODEL_PROBLEMS = PerObject()


def _linearisation_of(prob, consts, given=None):
    """The problem's linearisation when NEIG > 0 asks for spectra: ``given``
    (a Linearisation, compiled here, or a CompiledLinearisation), else the
    built-in problem's declared one."""
    if int(consts["NEIG"]) <= 0:
        return None
    if consts["IPS"] == 1:
        raise ConstantsError(f"{consts.source}: NEIG = {consts['NEIG']} asks for the spectrum of a linearisation, "
                             "but equilibria (IPS=1) always have all NDIM eigenvalues of F_u: NEIG applies "
                             "to BVPs", key="NEIG", value=consts["NEIG"])
    from .compile import builtin_linearisation
    if given is not None:
        from .spectral import linearisation_for
        lin = linearisation_for(None, prob, given)
        if lin.ndim != prob.ndim:
            raise ConstantsError(f"{consts.source}: the linearisation {lin.name!r} is about a problem with "
                                 f"NDIM = {lin.ndim}, not {prob.name!r} (NDIM = {prob.ndim})", key="NEIG",
                                 value=consts["NEIG"])
        return lin
    if prob.source is None:
        try:
            return builtin_linearisation(prob.name)
        except ValueError as exc:
            raise ConstantsError(f"{consts.source}: NEIG = {consts['NEIG']}: {exc}", key="NEIG",
                                 value=consts["NEIG"]) from None
    raise ConstantsError(f"{consts.source}: NEIG = {consts['NEIG']} needs a linearisation, but problem "
                         f"{prob.name!r} (compiled at run time) declares none", key="NEIG",
                         value=consts["NEIG"])


def problem(source):
    """A loaded problem from a built-in name, a Model or a CompiledProblem.

    A built-in is loaded, and a Model compiled, once per process (keyed by
    the name, or by the Model's identity); the cache is shared by threads.

    Parameters
    ----------
    source : str, Model or CompiledProblem
        A built-in problem's name, a symbolic model, or a loaded problem
        (returned as it is).

    Returns
    -------
    CompiledProblem

    Raises
    ------
    TypeError
        If ``source`` is none of these.
    """
    from .compile import CompiledProblem, builtin_problem, compile_problem
    if isinstance(source, CompiledProblem):
        return source
    if isinstance(source, str):
        key = ("builtin", source)
        with _PROBLEMS_LOCK:
            if key not in _PROBLEMS:
                _PROBLEMS[key] = builtin_problem(source)
            return _PROBLEMS[key]
    from .symbolic import Model
    if isinstance(source, Model):
        return _MODEL_PROBLEMS.get(source, lambda: compile_problem(source))
    raise TypeError(f"not a problem: {source!r} (give a built-in name, a Model or a CompiledProblem)")


def _first(icp):
    """ICP(1) as given (a name or an index)."""
    items = [icp] if isinstance(icp, (str, int)) else list(icp)
    return items[0] if items else None


def _base_constants(c) -> Constants:
    if c is None:
        return Constants()
    if isinstance(c, Constants):
        return c.copy()
    if isinstance(c, (str, os.PathLike)):
        return read_constants(c)
    return Constants(dict(c), source="<constants dict>")


def _find_solution(store, irs, source_name) -> tuple:
    """(solution IRS, the largest label of the store)."""
    if isinstance(store, (str, os.PathLike)):
        from .autofiles import read_s
        store = read_s(store)
    if isinstance(store, Solution):   # the one solution given is the start, as in AUTO
        return store, int(store.label)
    if isinstance(store, (list, tuple)):
        store = BifurcationDiagram([Branch(number=1, solutions=list(store))])
    try:
        sol = store(irs)
    except Exception as exc:
        raise ConstantsError(f"{source_name}: IRS = {irs!r}: no such labelled solution ({exc})",
                             key="IRS", value=irs) from None
    # Labels of the new run go on after the largest one of the store (AUTO).
    sols = store.solutions if isinstance(store, (BifurcationDiagram, Branch)) else [sol]
    return sol, max([int(s.label) for s in sols] + [int(sol.label)])


def _stop_counts(c: Constants) -> dict:
    """SP/STOP entries as engine switches: 'LP0' turns fold detection off,
    'BP3' stops at the third branch point."""
    out = {}
    for key in ("SP", "STOP"):
        for item in c[key]:
            kind, num = item[:2].upper(), item[2:]
            if kind not in ("LP", "BP", "UZ", "EP", "MX"):
                raise ConstantsError(f"{c.source}: {key} entry {item!r}: coathanger's BVP engine "
                                     "detects LP, BP and UZ points only", key=key, value=item)
            if not num:
                continue
            n = int(num)
            if kind in ("LP", "BP"):
                if n == 0:
                    out["ILP" if kind == "LP" else "ISP"] = 0
                else:
                    out["STOP_" + kind] = n
    return out


def run(source=None, c=None, *, s=None, strict: bool = False, linearisation=None,
        **overrides) -> BifurcationDiagram:
    """Run one continuation, AUTO-style.

    IPS=1 computes equilibria, IPS=2 periodic orbits (from an HB, a periodic
    orbit or ``dat=``), IPS=4 a BVP; ISW=-1 switches branches at a BP (or,
    of periodic orbits, a PD), ISW=2 continues a special point in two
    parameters (:mod:`coathanger.codim2`).

    Parameters
    ----------
    source : str, Model, CompiledProblem, Solution, BifurcationDiagram, Branch or None
        A built-in problem's name, a Model or a CompiledProblem; or a labelled
        Solution to restart from (then the problem and the constants come
        from its run unless given); or a diagram or branch, restarting from
        its last labelled solution (or, with ``IRS=``, looking the label up
        in it).
    c : str, os.PathLike, Constants, Mapping or None
        The constants: a file (AUTO format), a Constants or a dict.
    s : str, os.PathLike, BifurcationDiagram, Branch, list of Solution, or None
        Where IRS labels are looked up (an s-file, a diagram or branch, a list
        of solutions).
    strict : bool
        Raise :class:`NoConvergence` at an MX stop instead of warning.
    linearisation : Linearisation, CompiledLinearisation or None
        With NEIG > 0, the linearisation whose spectrum is computed at every
        point (default: the built-in problem's own).
    **overrides
        Constants that override ``c``, validated like a file (``NMX=50``,
        ``ICP=['B']``, ``UZR={'B': [35]}``, ``PAR={'T': 2}``, ``ISW=-1``,
        ``DS='-'``); and ``problem=``, naming the problem explicitly.

    Returns
    -------
    BifurcationDiagram
        One branch; its solutions carry the problem and the validated
        constants, for a restart.

    Raises
    ------
    ConstantsError
        For constants that are wrong, for the problem or in themselves (the
        message names the key and where it came from); an IRS that names no
        solution or comes without ``s``; a start that IPS or ``dat=`` does
        not allow; a solution of another NDIM; a run too large for the
        engine; NEIG > 0 without a linearisation.
    RunError
        When no problem is given, the starting solution does not fit IPS or
        ISW (IPS=2 from a point that is not an HB, ISW=-1 at a point that is
        not a BP or PD), or the engine stops with an error; ``diagram`` holds
        what was computed.
    NoConvergence
        With ``strict``, at an MX stop.
    Interrupted
        On Ctrl-C (a KeyboardInterrupt), with ``diagram`` the branch so far.

    Warns
    -----
    NoConvergenceWarning
        At an MX stop (without ``strict``); the branch so far is returned.
    """
    prob_source = overrides.pop("problem", None)
    start_sol: Optional[Solution] = None
    store_max_label = None
    if isinstance(source, Solution):
        start_sol = source
    elif isinstance(source, (BifurcationDiagram, Branch)):
        # AUTO's run(r1, ...): restart from r1's last labelled solution.
        if "IRS" not in overrides and source.solutions:
            start_sol = source.solutions[-1]
            store_max_label = max(int(x.label) for x in source.solutions)
        else:
            s = source if s is None else s
    elif source is not None:
        prob_source = source if prob_source is None else prob_source
    if getattr(start_sol, "cycle_locus", None) is not None and prob_source is None:
        # a point of a locus of cycles: the locus goes on, on the base problem with its run's
        # constants (ISW = 2) unless c= is given, as AUTO's run(r4, ...) (coathanger.cycle_loci)
        prob_source = start_sol.cycle_locus[2]
        c = start_sol.constants if c is None else c
    if prob_source is None and start_sol is not None:
        prob_source = start_sol.problem
    if prob_source is None and isinstance(s, (BifurcationDiagram, Branch)):
        prob_source = s.solutions[0].problem if s.solutions else None
    if prob_source is None:
        raise RunError("run(): no problem given (a built-in name, a Model, or a solution of an earlier run)")
    prob = problem(prob_source)

    if c is None and start_sol is not None and start_sol.constants is not None:
        # Inherit the run's constants, but not its starting overrides.
        base = start_sol.constants.copy()
        base["IRS"] = 0
        base["PAR"] = {}
        base["U"] = {}
        base["ISW"] = 1
        if "ICP" in overrides and _first(overrides["ICP"]) != _first(base["ICP"]):
            # RL0/RL1 bound PAR(ICP(1)): a new first parameter does not inherit them
            from .constants import DEFAULTS
            for key in ("RL0", "RL1"):
                base[key] = DEFAULTS[key]
        if start_sol.problem is not None and prob.name != start_sol.problem.name:
            # another problem (e.g. rod -> rod_int): its own dimensions apply
            for key in ("NDIM", "NBC", "NINT"):
                del base[key]
    else:
        base = _base_constants(c)
    if isinstance(overrides.get("dat"), os.PathLike):
        overrides["dat"] = os.fspath(overrides["dat"])
    consts = base.updated(**overrides)
    consts = validate(consts, prob.ndim, prob.nbc, prob.nint, prob.npar,
                      parnames=prob.parnames, unames=dict(enumerate(prob.unames, 1)),
                      source=consts.source, supported_ips=supported_ips(prob))
    if start_sol is None and consts["IRS"] not in (0, "0", None):
        if s is None:
            raise ConstantsError(f"{consts.source}: IRS = {consts['IRS']!r} but no solutions (s=) were given",
                                 key="IRS", value=consts["IRS"])
        start_sol, store_max_label = _find_solution(s, consts["IRS"], consts.source)

    algebraic = consts["IPS"] == 1
    periodic = consts["IPS"] == 2
    dat = consts["dat"] if start_sol is None else ""
    if periodic and start_sol is None and not dat:
        raise ConstantsError(f"{consts.source}: IPS = 2 (periodic orbits) starts from a labelled "
                             "solution: an HB of an IPS=1 run or a periodic orbit (expected IRS = "
                             "its label), or from a data file (dat=)", key="IRS", value=consts["IRS"])
    if dat and consts["IPS"] not in (2, 4):
        raise ConstantsError(f"{consts.source}: dat = {dat!r}: a data file starts a periodic orbit "
                             f"(IPS = 2) or a BVP (IPS = 4), not IPS = {consts['IPS']}", key="dat",
                             value=dat)
    if consts["ISW"] == 2:
        # a special point continued in two parameters: its handler (by IPS and point type,
        # coathanger.codim2.registry) gives the extended problem's run, carried out here
        from .codim2 import Request
        from .codim2.registry import extended_run
        ext = extended_run(Request(prob, start_sol, consts, linearisation=linearisation,
                                   load_problem=problem, run=run))
        diagram = run(ext.start, c=ext.constants, strict=strict, problem=ext.problem)
        if ext.check is not None:
            ext.check(diagram)
        return diagram
    nfree = free_parameter_count(consts["IPS"], prob.ndim, prob.nbc, prob.nint)
    icp = [int(i) for i in consts["ICP"]][:nfree]
    # Equilibria are the BVP u' = 0 with NDIM conditions F(u(0), p) = 0
    # (api.f90): constant on one interval, whatever the file's NTST, NCOL.
    ntst, ncol = (ALGEBRAIC_NTST, ALGEBRAIC_NCOL) if algebraic else (int(consts["NTST"]), int(consts["NCOL"]))
    # Before the starting solution is built on that mesh.
    engine.check_workspace(prob, ntst, ncol, nfree, consts)
    settings = {k: consts[k] for k in engine.INT_KEYS + engine.REAL_KEYS if k in consts}
    settings["NMX"] = consts["NMX"] if consts["NMX"] > 0 else 100000
    if algebraic:
        settings.update(NTST=ntst, NCOL=ncol, IAD=0)
    if abs(consts["DS"]) > consts["DSMAX"]:
        settings["DS"] = float(np.copysign(consts["DSMAX"], consts["DS"]))
    settings.update(_stop_counts(consts))
    npar = engine.run_npar(prob, consts["IPS"])

    label0, number, mode = 0, int(consts["IBR"]) or 1, engine.START_FRESH
    if start_sol is None:
        t = np.linspace(0.0, 1.0, ntst + 1)
        u, par = prob.starting_solution(engine.node_coordinates(t, ncol), par=dict(consts["PAR"]))
        start = engine.Start(t=t, ncol=ncol, u=u, par=par)
        if dat:
            # AUTO's dat=: the orbit (or BVP solution) from the user's file, the problem's parameters
            from .periodic import data_start, read_orbit_data, resolve_data_path
            path = resolve_data_path(dat, consts)
            t_data, u_data = read_orbit_data(path, prob.ndim, periodic=periodic)
            par = np.concatenate([par, np.zeros(max(npar - len(par), 0))])
            start = data_start(t_data, u_data, ntst, ncol, par, periodic=periodic)
    else:
        if start_sol.ndim != prob.ndim:
            where = os.fspath(s) if isinstance(s, (str, os.PathLike)) else "the starting solution"
            raise ConstantsError(f"{where}: solution {start_sol.label} has NDIM = {start_sol.ndim}, "
                                 f"problem {prob.name!r} has NDIM = {prob.ndim}: a solution of "
                                 "another problem?", key="IRS", value=consts["IRS"])
        if algebraic:
            start = _equilibrium_start(start_sol)
        elif periodic and start_sol.ips == 1:
            if start_sol.ty_name != "HB":
                raise RunError(f"IPS = 2 starts periodic orbits at a Hopf point (or restarts a periodic "
                               f"orbit), but label {start_sol.label} is "
                               f"{start_sol.ty_name or 'a regular point'} of equilibria")
            from .periodic import hopf_start
            start = hopf_start(prob, start_sol, ntst, ncol, npar)
        elif periodic and start_sol.ips != 2:
            raise RunError(f"IPS = 2 starts from an HB of equilibria (IPS=1) or a periodic orbit "
                           f"(IPS=2), but label {start_sol.label} is a solution of IPS = {start_sol.ips}")
        else:
            start = engine.Start.from_solution(start_sol)
        # Labels go on after the largest of the run or file the start came from.
        label0 = next(x for x in (store_max_label, start_sol.max_label, start_sol.label)
                      if x is not None)
        same_free = list(start_sol.icp[:nfree]) == icp and start_sol.udot is not None
        if periodic and start_sol.ips == 1:
            # the periodic family's branch number is the HB's label (AUTO's NEWLAB)
            mode = engine.START_HOPF
            number = int(consts["IBR"]) or int(start_sol.label)
        elif consts["ISW"] == -1:
            pd = periodic and start_sol.ty_name == "PD"
            if start_sol.ty_name != "BP" and not pd:
                what = "a BP or, of periodic orbits, a PD" if periodic else "a BP"
                raise RunError(f"ISW = -1 switches branches at {what}, but label {start_sol.label} "
                               f"is {start_sol.ty_name or 'a regular point'}")
            if pd:
                # the orbit run twice; the engine's switch finds the -1 eigenfunction (AUTO's)
                from .periodic import doubled_start
                start = doubled_start(start_sol)
            mode = engine.START_SWITCH
            number = int(consts["IBR"]) or start_sol.branch + 1
        else:
            # Changed parameters make the stored tangent meaningless.
            fresh = not same_free or bool(consts["PAR"]) or bool(consts["U"])
            mode = engine.START_FRESH_RESTART if fresh else engine.START_WITH_TANGENT
            number = int(consts["IBR"]) or start_sol.branch
    par = np.array(start.par, float)
    if len(par) < npar:
        par = np.concatenate([par, np.zeros(npar - len(par))])
    for i, v in consts["PAR"].items():
        par[int(i) - 1] = float(v)
    start.par = par
    if periodic:
        from .periodic import check_period
        check_period(par, consts)
    for i, v in consts["U"].items():
        start.u = np.array(start.u, float)
        start.u[:, int(i) - 1] = float(v)

    uzr = [(i, v, False) for i, vals in consts["UZR"].items() for v in vals]
    uzr += [(i, v, True) for i, vals in consts["UZSTOP"].items() for v in vals]
    def diagram_of(branch, stats, status, message):
        branch.constants = consts
        branch.stats = stats
        branch.status, branch.message = status, message
        max_label = max([label0] + [int(x) for x in branch.lab])
        if algebraic:
            branch.solutions = [_as_equilibrium(sol) for sol in branch.solutions]
        for sol in branch.solutions:
            if periodic:
                sol.ips = 2
            sol.problem = prob
            sol.constants = consts
            sol.max_label = max_label
        return BifurcationDiagram([branch], status=status, message=message,
                                  start_solution=start_sol)

    try:
        branch, stats, status, message = engine.run_engine(
            prob, settings, icp, start, mode, label0=label0, branch=number,
            thl=consts["THL"], thu=consts["THU"], uzr=uzr, constants=consts,
            linearisation=_linearisation_of(prob, consts, linearisation))
    except engine.Interrupted as exc:
        # Ctrl-C: the branch so far goes with the KeyboardInterrupt.
        exc.diagram = diagram_of(exc.branch, exc.stats, engine.STATUS_CANCELLED, str(exc))
        raise
    diagram = diagram_of(branch, stats, status, message)
    if status == engine.STATUS_OK:
        log.info("%s: branch %d, %d points, PAR(ICP(1)) %.6g -> %.6g, %.3f s", prob.name, number,
                 len(branch), branch.par[0, icp[0] - 1], branch.par[-1, icp[0] - 1], stats.seconds)
        return diagram
    if status in (engine.STATUS_MX, engine.STATUS_NAN):
        text = f"{prob.name}: branch {number} ended in MX: {message}"
        if strict:
            raise NoConvergence(text, diagram)
        warnings.warn(text, NoConvergenceWarning, stacklevel=2)
        return diagram
    raise RunError(f"{prob.name}: {message}", diagram)


def run_many(starts, executor=None, **overrides) -> list:
    """``run(start, **overrides)`` for every start, concurrently.

    The engine releases the GIL while it computes, so the runs go to threads.
    Each run has its own workspace; the engine calls overlap only if the
    linked BLAS is thread-safe (:func:`coathanger.engine.blas_thread_safe`;
    the serial OpenBLAS is not, and then the runs take turns): the numbers
    are those of sequential runs.

    Parameters
    ----------
    starts : iterable
        What :func:`run` takes as ``source``, one per run.
    executor : concurrent.futures.Executor or None
        Where the runs go; None: a thread pool with one thread per core (at
        most one per start), shut down at the end.
    **overrides
        Passed to every :func:`run`.

    Returns
    -------
    list of BifurcationDiagram
        In the order of ``starts``.

    Raises
    ------
    Exception
        The first run's (in the order of ``starts``) that raised, re-raised
        here after all have ended.
    """
    starts = list(starts)
    if executor is None:
        from concurrent.futures import ThreadPoolExecutor
        pool = ThreadPoolExecutor(max_workers=max(1, min(len(starts), os.cpu_count() or 1)))
        try:
            return run_many(starts, pool, **overrides)
        finally:
            # On Ctrl-C the runs not yet started are dropped (the running ones end first).
            pool.shutdown(wait=True, cancel_futures=True)
    futures = [executor.submit(run, start, **overrides) for start in starts]
    errors = [f.exception() for f in futures]
    for e in errors:
        if e is not None:
            raise e
    return [f.result() for f in futures]
