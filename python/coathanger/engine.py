"""Thin facade over the compiled engine (``coathanger._core`` via f90wrap).

It packs constants and a starting solution into the flat arrays of
``coathanger_api.run_continuation`` and turns the ``continuation_run`` it
fills into a :class:`~coathanger.results.Branch`. Everything numerical happens
in Fortran; this module only moves arrays.

The compiled call releases the GIL (``!f2py threadsafe``, injected by
tools/run_f90wrap.py): other Python threads run during a run. Called from the
main thread, the run goes on in a worker thread while the main thread waits;
Ctrl-C sets the cancel flag the engine reads before every step, and the
engine returns the branch so far, raised as :class:`Interrupted` (a
``KeyboardInterrupt``).

Two engine calls run at once only if the linked BLAS/LAPACK allows
concurrent calls (:func:`blas_thread_safe`); otherwise they take turns
(:func:`engine_calls`).
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import threading
import time
import warnings
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from .constants import ConstantsError
from .options import ENGINE_INT_KEYS, ENGINE_OPTIONS, ENGINE_REAL_KEYS
from .results import Branch, Solution
from .status import RUN, fortran_text

#: The settings the engine takes, passed by name (settings.f90 reads each by
#: its name and refuses a missing or an unknown one; order does not matter),
#: from the options table (:mod:`coathanger.options`). Their defaults are
#: AUTO's, except the two counts the runner derives from STOP (the n-th BP/LP
#: ends the run) and IPS, which it takes from the validated constants (4 for
#: a direct call).
INT_KEYS = ENGINE_INT_KEYS
REAL_KEYS = ENGINE_REAL_KEYS

#: Start modes of api.f90; FRESH_RESTART recomputes the tangent of a restart;
#: HOPF starts periodic orbits (IPS=2) at a Hopf point (continuation.f90 start_hopf).
START_FRESH, START_WITH_TANGENT, START_SWITCH, START_FRESH_RESTART, START_HOPF = 0, 1, 2, 3, 4
#: How a run ended (the status table :data:`coathanger.status.RUN`).
STATUS_OK, STATUS_MX, STATUS_NAN, STATUS_INPUT, STATUS_SINGULAR, STATUS_CANCELLED = (
    RUN.code(name) for name in ("ok", "mx", "nan", "input", "singular", "cancelled"))

_INT32 = np.iinfo(np.int32)

#: AUTO's PAR(11), the period of a periodic orbit (IPS=2), and its name.
PERIOD_SLOT, PERIOD_NAME = 11, "PERIOD"

#: The mesh of an equilibrium (IPS=1): one interval, the lowest degree.
ALGEBRAIC_NTST, ALGEBRAIC_NCOL = 1, 2


def run_npar(problem, ips: int) -> int:
    """The parameters of a run: the problem's, and for periodic orbits
    (IPS=2) at least PAR(1..11), PAR(11) the period.

    Parameters
    ----------
    problem : CompiledProblem
        The problem (its ``npar`` is read).
    ips : int
        The problem type of the run.

    Returns
    -------
    int
        ``max(problem.npar, 11)`` for IPS=2, else ``problem.npar``.
    """
    return max(problem.npar, PERIOD_SLOT) if ips == 2 else problem.npar


class EngineError(RuntimeError):
    """The engine stopped before the run could start, or on bad input.

    Parameters
    ----------
    message : str
        What is wrong.
    status : int
        The run status (:data:`coathanger.status.RUN`), kept as ``status``.
    branch : Branch or None
        What was computed, kept as ``branch``.
    """

    def __init__(self, message, status=STATUS_INPUT, branch=None):
        super().__init__(message)
        self.status = status
        self.branch = branch


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a run.

    Parameters
    ----------
    message : str
        The run's message.
    branch : Branch or None
        What was computed until then (its last point an EP with its solution
        stored, as at NMX), kept as ``branch``.
    stats : RunStats or None
        The run's cost, kept as ``stats``.

    Attributes
    ----------
    diagram : BifurcationDiagram or None
        None here; :func:`coathanger.run` sets it to the diagram of
        ``branch``.
    """

    def __init__(self, message, branch=None, stats=None):
        super().__init__(message)
        self.branch = branch
        self.stats = stats
        self.diagram = None


class EventNotLocatedWarning(UserWarning):
    """A test function changed sign between two points but the event could
    not be located (a trial point did not converge): the run went on past
    it, and the point after it is labelled (TY RG) for a restart."""


class SpectrumFailedWarning(UserWarning):
    """The spectrum of a run's points (NEIG > 0, or F_u's for IPS=1) could
    not be computed at some points (stability unknown there)."""


def _linearisation_args(lin):
    """The linearisation's addresses and dimensions for run_continuation (zeros: none)."""
    if lin is None:
        return (0, 0, 0, 0, 0, 0, 0)
    return (int(lin.ode_addr), int(lin.bc_addr), int(lin.ic_addr), int(lin.npar), int(lin.nlin),
            int(lin.nbc), int(lin.nq))


@dataclass
class Start:
    """A starting point for :func:`run_engine`.

    Attributes
    ----------
    t : ndarray, shape (ntst+1,)
        The mesh in [0, 1].
    ncol : int
        Collocation points per mesh interval.
    u : ndarray, shape (nnodes, ndim)
        The values at the nodes (:func:`node_coordinates`), ``nnodes =
        ntst*ncol + 1``.
    par : ndarray, shape (npar,)
        The parameters, ``par[i-1] = PAR(i)``; the run takes the first
        :func:`run_npar` of them and zeros for any missing.
    udot : ndarray, shape (nnodes, ndim), or None
        The profile's part of the tangent (None: zeros).
    pardot : ndarray, shape (nfpar,), or None
        The free parameters' part of the tangent (None, or another length:
        zeros).
    """

    t: np.ndarray
    ncol: int
    u: np.ndarray
    par: np.ndarray
    udot: Optional[np.ndarray] = None
    pardot: Optional[np.ndarray] = None

    @property
    def ntst(self) -> int:
        """The number of mesh intervals, ``len(t) - 1``."""
        return len(self.t) - 1

    @classmethod
    def from_solution(cls, sol: Solution) -> "Start":
        """The start at a stored solution, its mesh, profile and direction.

        Parameters
        ----------
        sol : Solution
            The solution (its arrays are shared, not copied).

        Returns
        -------
        Start
        """
        return cls(t=np.asarray(sol.mesh, float), ncol=sol.ncol, u=sol.u, par=sol.par,
                   udot=sol.udot, pardot=sol.pardot)


@dataclass
class RunStats:
    """What a run cost.

    Attributes
    ----------
    seconds : float
        Wall time of the compiled call (with any wait for the engine lock,
        :func:`engine_calls`).
    steps : int
        Continuation steps.
    newton : int
        Newton iterations.
    factorisations : int
        Factorisations of the Jacobian.
    """

    seconds: float
    steps: int
    newton: int
    factorisations: int


def node_coordinates(t: np.ndarray, ncol: int) -> np.ndarray:
    """Node coordinates: each mesh interval with ncol-1 equally spaced interior nodes.

    Parameters
    ----------
    t : array_like, shape (ntst+1,)
        The mesh.
    ncol : int
        Collocation points per interval.

    Returns
    -------
    ndarray, shape (ntst*ncol + 1,)
        Each interval's left end and its interior nodes, then ``t[-1]``.
    """
    t = np.asarray(t, float)
    h = np.diff(t)
    inner = t[:-1, None] + h[:, None] * (np.arange(ncol) / ncol)[None, :]
    return np.append(inner.ravel(), t[-1])


def _core_api():
    from . import core  # f90wrap shadow module of the extension
    return core


def _int_array(a, n=None):
    a = np.asarray(a, dtype=np.int32).ravel()
    if a.size == 0:
        a = np.zeros(1, np.int32)
    return np.asfortranarray(a)


def run_engine(problem, settings: dict, icp: Sequence[int], start: Start, mode: int,
               *, label0: int = 0, branch: int = 1, thl: Optional[dict] = None,
               thu: Optional[dict] = None, uzr: Sequence = (), names=None,
               constants=None, linearisation=None) -> tuple:
    """One continuation run.

    Parameters
    ----------
    problem : CompiledProblem
        The problem.
    settings : dict
        Values by the names of :data:`INT_KEYS` and :data:`REAL_KEYS`; a
        missing one (or None) takes its default.
    icp : sequence of int
        The free parameters, 1-based (nfpar of them).
    start : Start
        The starting point; ``start.u`` must have shape ``(ntst*ncol + 1,
        ndim)``.
    mode : int
        How to start: one of the ``START_*`` constants.
    label0 : int
        The label after which the run numbers its labels.
    branch : int
        The branch number of the result.
    thl : dict or None
        Weights of parameters by 1-based index (others 1).
    thu : dict or None
        Weights of components by 1-based index (others 1).
    uzr : sequence of tuple
        ``(parameter index, value, stop)`` triples: the user points, ``stop``
        true to end the run there.
    names : object
        Not used.
    constants : Constants or None
        When given, errors name its file and line.
    linearisation : CompiledLinearisation or None
        The problem's linearisation, read with NEIG > 0 (the spectrum at
        every point; the engine refuses NEIG > 0 without one).

    Returns
    -------
    tuple
        ``(branch, stats, status, message)``: the :class:`Branch`, its
        :class:`RunStats`, the status code (:data:`coathanger.status.RUN`)
        and the engine's message.

    Raises
    ------
    Interrupted
        On Ctrl-C, with the branch so far.
    ConstantsError
        When an integer setting does not fit 32 bits or the run would take
        more memory than the engine allows (:func:`check_workspace`).
    EngineError
        When ``start.u`` does not have the shape of the mesh.

    Warns
    -----
    SpectrumFailedWarning
        When the spectrum could not be computed at some points.
    EventNotLocatedWarning
        When an event was seen and not located (the run went on past it).
    """
    core = _core_api()
    ints = {key: int(_setting(settings, key)) for key in INT_KEYS}
    ndim = problem.ndim
    # Periodic orbits (IPS=2) have the period in PAR(11), beside the problem's own.
    npar = run_npar(problem, ints["IPS"])
    nfpar = len(icp)
    for key, value in ints.items():
        if not _INT32.min <= value <= _INT32.max:
            raise _settings_error(f"{key} = {value} does not fit the engine's 32-bit integers",
                                  key, value, constants)
    ivalues = np.array([ints[key] for key in INT_KEYS], np.int32)
    rvalues = np.array([float(_setting(settings, key)) for key in REAL_KEYS])
    check_workspace(problem, ints["NTST"], ints["NCOL"], nfpar, constants)
    thl_arr = np.ones(npar)
    for k, w in (thl or {}).items():
        thl_arr[int(k) - 1] = float(w)
    thu_arr = np.ones(ndim)
    for k, w in (thu or {}).items():
        thu_arr[int(k) - 1] = float(w)
    uzr = list(uzr)
    u0 = np.asfortranarray(np.asarray(start.u, float).T)
    if u0.shape != (ndim, start.ntst * start.ncol + 1):
        raise EngineError(f"starting solution has shape {np.asarray(start.u).shape}, expected "
                          f"({start.ntst * start.ncol + 1}, {ndim}) for NTST={start.ntst}, NCOL={start.ncol}")
    udot0 = np.zeros_like(u0) if start.udot is None else np.asfortranarray(np.asarray(start.udot, float).T)
    pardot0 = np.zeros(nfpar) if start.pardot is None or len(start.pardot) != nfpar \
        else np.asarray(start.pardot, float)
    par0 = np.zeros(npar)
    p = np.asarray(start.par, float)[:npar]
    par0[:len(p)] = p

    run = core.coathanger_api.continuation_run()
    # Read by the engine before every step; the engine gets this very buffer
    # (int32, contiguous: f2py passes it without a copy).
    cancel = np.zeros(1, np.int32)
    args = (run, int(problem.func_addr), int(problem.bcnd_addr), int(problem.icnd_addr),
            ndim, problem.nbc, problem.nint, npar, problem.npar, nfpar, _int_array(icp),
            " ".join(INT_KEYS), _int_array(ivalues), " ".join(REAL_KEYS), rvalues, thl_arr, thu_arr,
            len(uzr), _int_array([int(z[0]) for z in uzr]),
            np.asarray([float(z[1]) for z in uzr] or [0.0]), _int_array([int(bool(z[2])) for z in uzr]),
            int(mode), start.ntst, int(start.ncol), u0.shape[1],
            np.asarray(start.t, float), u0, par0, udot0, pardot0, int(label0), cancel,
            *_linearisation_args(linearisation))
    t_start = time.perf_counter()
    with engine_calls():
        # (an optional argument of the engine's: integral conditions that read the last solution)
        run_continuation = functools.partial(core.coathanger_api.run_continuation,
                                             ic_reference=int(getattr(problem, "ic_reference", False)))
        interrupted = _call_cancellable(run_continuation, args, cancel)
    seconds = time.perf_counter() - t_start
    result = _branch_from_run(run, problem, icp, branch, settings, names, periodic=ints["IPS"] == 2)
    rec = run.record
    stats = RunStats(seconds=seconds, steps=int(rec.nsteps), newton=int(rec.nnewton),
                     factorisations=int(rec.nfactor))
    status, message = int(run.status), fortran_text(run.message).strip()
    if interrupted or status == STATUS_CANCELLED:
        raise Interrupted(RUN.message(STATUS_CANCELLED, message), result, stats)
    if int(rec.nspecfail) > 0:
        warnings.warn(SpectrumFailedWarning(
            f"the spectrum failed at {int(rec.nspecfail)} point(s) (stability unknown there, no HB/HH/"
            f"eigenvalue BP test): {fortran_text(rec.specwhy).strip()}"), stacklevel=3)
    if int(rec.nunlocated) > 0:
        warnings.warn(EventNotLocatedWarning(
            f"{int(rec.nunlocated)} event(s) seen but not located, the run went on past them; "
            f"the first: {fortran_text(rec.warning).strip()}"), stacklevel=3)
    return result, stats, status, message


@functools.lru_cache(maxsize=None)
def blas_thread_safe() -> bool:
    """Whether the BLAS/LAPACK linked to the extension may be called from two
    threads at once.

    An OpenBLAS built SINGLE_THREADED is taken as not: its buffer allocator
    (``blas_memory_alloc``) takes no lock unless built with USE_LOCKING,
    which its configuration string does not say, and Debian's 0.3.21 serial
    build gives wrong numbers when two threads call dgetrf/dtrsm/dgemm at
    once (docs/performance.md, benchmarks/blas_race.f90). Other BLAS
    (reference, OpenBLAS with threads, MKL) are re-entrant.

    Returns
    -------
    bool
        False for an OpenBLAS whose configuration says SINGLE_THREADED; the
        answer is cached.
    """
    from . import _core
    try:
        config = ctypes.CDLL(_core.__file__).openblas_get_config
    except AttributeError:   # not OpenBLAS
        return True
    config.restype = ctypes.c_char_p
    return b"SINGLE_THREADED" not in config()


_ENGINE_LOCK = threading.Lock()


def engine_calls():
    """Context for a compiled engine call.

    Returns
    -------
    context manager
        A process-wide lock when the BLAS is not thread-safe
        (:func:`blas_thread_safe`), so that concurrent runs take turns and
        give the numbers of sequential ones; else a
        :func:`contextlib.nullcontext`.
    """
    return contextlib.nullcontext() if blas_thread_safe() else _ENGINE_LOCK


def _call_cancellable(function, args, cancel) -> bool:
    """function(*args) in a worker thread, the main thread waiting; on Ctrl-C
    cancel[0] = 1 and wait for the engine to stop. True if interrupted.
    Off the main thread (which gets no KeyboardInterrupt) it is a plain call."""
    if threading.current_thread() is not threading.main_thread():
        function(*args)
        return False
    failure = []
    done = threading.Event()

    def work():
        try:
            function(*args)
        except BaseException as exc:  # handed to the caller's thread
            failure.append(exc)
        finally:
            done.set()

    worker = threading.Thread(target=work, name="coathanger-engine", daemon=True)
    interrupted = False
    try:
        worker.start()
    except KeyboardInterrupt:
        # Ctrl-C inside start(): once the thread exists it runs the engine, which
        # must be cancelled and waited for (leaving here would leave it running)
        if worker.ident is None:
            raise
        cancel[0] = 1
        interrupted = True
    # Not Thread.join: interrupted by KeyboardInterrupt it may report a
    # thread that still runs as finished. The engine writes into its
    # arguments until done is set.
    while True:
        try:
            if done.wait(0.25):
                break
        except KeyboardInterrupt:
            cancel[0] = 1
            interrupted = True
    worker.join()
    if failure:
        raise failure[0]
    return interrupted


def workspace_estimate(problem, ntst: int, ncol: int, nfpar: int) -> tuple:
    """What a run's workspace takes and the most the engine allows.

    Both come from the engine (settings.f90 workspace_bytes).

    Parameters
    ----------
    problem : CompiledProblem
        The problem (its ``ndim``, ``nbc``, ``nint``).
    ntst, ncol : int
        The mesh.
    nfpar : int
        The number of free parameters.

    Returns
    -------
    tuple of (float, float)
        ``(bytes, limit)``.
    """
    core = _core_api()
    nbytes, limit = core.coathanger_api.workspace_estimate(
        problem.ndim, problem.nbc, problem.nint, int(nfpar), int(ntst), int(ncol))
    return float(nbytes), float(limit)


def check_workspace(problem, ntst: int, ncol: int, nfpar: int, constants=None) -> None:
    """Refuse a run that would take more memory than the engine allows,
    before anything is allocated.

    Parameters
    ----------
    problem : CompiledProblem
        The problem.
    ntst, ncol : int
        The mesh.
    nfpar : int
        The number of free parameters.
    constants : Constants or None
        When given, the error names its file and NTST's line.

    Raises
    ------
    ConstantsError
        Naming NTST, when :func:`workspace_estimate`'s bytes exceed its limit.
    """
    nbytes, limit = workspace_estimate(problem, ntst, ncol, nfpar)
    if nbytes > limit:
        raise _settings_error(
            f"NTST = {ntst} with NCOL = {ncol} and NDIM = {problem.ndim} needs "
            f"{nbytes / 2**30:.3g} GiB for the engine's workspace, more than the "
            f"{limit / 2**30:.3g} GiB a run may take (expected a smaller NTST)", "NTST", ntst,
            constants)


def _settings_error(message, key, value, constants) -> ConstantsError:
    source = getattr(constants, "source", None)
    line = constants.line_of(key) if hasattr(constants, "line_of") else None
    where = (f"{source}, line {line}" if line else f"{source}") if source else ""
    if hasattr(constants, "source_of") and constants.source_of(key) != source:
        where += f", overridden by {constants.source_of(key)}"
    where = where + ": " if where else ""
    return ConstantsError(where + message, key=key, value=value, source=source, line=line)


def _setting(settings, key):
    value = settings.get(key)
    if value is None:
        value = ENGINE_OPTIONS[key].engine_fallback
    return value


_text = fortran_text     # the name tests/test_engine_contract.py reads the message with


def _branch_from_run(run, problem, icp, number, settings, names, periodic=False):
    """The Branch of a run's record (``run.record``, one branch_record_t), every
    array copied out of Fortran's memory (views die with ``run``); the record's
    arrays are grown past npoints and nsol, the first ones are the run's."""
    rec = run.record
    n = int(rec.npoints)
    unames = dict(enumerate(problem.unames, start=1))
    parnames = dict(problem.parnames)
    if periodic:
        parnames.setdefault(PERIOD_SLOT, PERIOD_NAME)
    if n == 0:
        return Branch(number=number, icp=list(icp), parnames=parnames, unames=unames,
                      constants=dict(settings))
    ntst, ncol = int(run.ntst), int(run.ncol)
    nsol = int(rec.nsol)
    solutions = []
    if nsol > 0:
        sol_lab, sol_ty, sol_pt = rec.sol_lab, rec.sol_ty, rec.sol_pt
        sol_t, sol_u, sol_par, sol_udot, sol_pardot = rec.sol_t, rec.sol_u, rec.sol_par, rec.sol_udot, \
            rec.sol_pardot
    for k in range(nsol):
        t = np.array(sol_t[:, k])
        solutions.append(Solution(
            label=int(sol_lab[k]), ty=int(sol_ty[k]), pt=int(sol_pt[k]), branch=number,
            ntst=ntst, ncol=ncol, t=node_coordinates(t, ncol), u=np.array(sol_u[:, :, k]).T,
            par=np.array(sol_par[:, k]), icp=list(icp), udot=np.array(sol_udot[:, :, k]).T,
            pardot=np.array(sol_pardot[:, k]), unames=unames, parnames=parnames))
    b = Branch(number=number, icp=list(icp), pt=np.array(rec.pt[:n]), ty=np.array(rec.ty[:n]),
               lab=np.array(rec.lab[:n]), par=np.array(rec.par[:, :n]).T,
               l2norm=np.array(rec.l2norm[:n]), umax=np.array(rec.umax[:, :n]).T,
               umin=np.array(rec.umin[:, :n]).T, u0=np.array(rec.ustart[:, :n]).T,
               u1=np.array(rec.uend[:, :n]).T, solutions=solutions, constants=dict(settings),
               parnames=parnames, unames=unames)
    b.columns["NEWTON"] = np.array(rec.nit[:n])
    b.columns["STEP"] = np.array(rec.step[:n])
    neig = int(rec.neig)
    if neig > 0:
        nfound = np.array(rec.nfound[:n])
        eig = (np.array(rec.eig_re[:, :n]) + 1j * np.array(rec.eig_im[:, :n])).T
        for r in range(n):
            eig[r, max(nfound[r], 0):] = np.nan
        b.eigenvalues = eig
        # PT < 0 at a stable point comes from the engine (continuation.f90 record).
        b.nunstable = np.array(rec.nunstable[:n])
        if nsol > 0:
            sol_nfound = np.array(rec.sol_nfound[:nsol])
            sol_eig = (np.array(rec.sol_eig_re[:, :nsol]) + 1j * np.array(rec.sol_eig_im[:, :nsol])).T
            for k, sol in enumerate(solutions):
                if sol_nfound[k] > 0:
                    sol.eigenvalues = sol_eig[k, :sol_nfound[k]].copy()
    return b
