"""Implicit time steps of a PDE in s and t by Rothe's method (docs/dynamics.md).

A :class:`~coathanger.symbolic.model.Model` with data (``datanames``,
``update``) declares one implicit-midpoint step: its states are the
s-state at the midpoint t + dt/2, its data the previous step's values at
each collocation (Gauss) point and at the ends, and ``update`` the data at
t + dt. :func:`compile_step_model` generates and compiles its routines;
:class:`TimeStepper` advances a state with the engine's time-step driver
(fortran/engine/time_stepping.f90: collocation, Newton, ABD solver, step
halving on Newton failure).
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from .status import TIME_STEP

__all__ = ["StepProblem", "StepFailure", "StepStats", "TimeStepper", "compile_step_model", "gauss_values",
           "fitted_eigenvalue"]

_c_int = ctypes.c_int
_c_dbl = ctypes.c_double
_c_ptr = ctypes.c_void_p
_MESSAGE_LEN = 256


def _core_lib():
    from . import _core
    lib = ctypes.CDLL(_core.__file__)
    f = lib.coathanger_time_step
    f.restype = None
    f.argtypes = ([ctypes.c_ssize_t] * 3 + [_c_int] * 7 + [_c_ptr] * 6 + [_c_dbl, _c_int, _c_dbl, _c_int, _c_int]
                  + [_c_ptr, _c_ptr, ctypes.c_char_p, _c_int])
    g = lib.coathanger_gauss_values
    g.restype = None
    g.argtypes = [_c_int] * 3 + [_c_ptr] * 5
    return lib


_LIB = None


def _lib():
    global _LIB
    if _LIB is None:
        _LIB = _core_lib()
    return _LIB


def _farray(a, shape, what):
    a = np.asarray(a, dtype=float)
    if a.shape != tuple(shape):
        raise ValueError(f"{what} has shape {a.shape}, expected {tuple(shape)}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what} has non-finite values")
    return np.array(a, dtype=float, order="F", copy=True)


def _ptr(a):
    return a.ctypes.data_as(_c_ptr)


class StepFailure(RuntimeError):
    """A time step failed (Newton, at the smallest step allowed); the state is that of ``time``.

    Parameters
    ----------
    message : str
        What failed, and at which time.
    time : float
        The time the state reached (kept as ``time``).
    """

    def __init__(self, message, time):
        super().__init__(message)
        self.time = time


@dataclass
class StepStats:
    """Counts of one :meth:`TimeStepper.advance`.

    Attributes
    ----------
    substeps : int
        Substeps taken, over all steps (a halved step takes more than one).
    halvings : int
        The most halvings any one step needed.
    newton : int
        Newton iterations, over all steps.
    message : str
        The engine's last remark ('' when none).
    """
    substeps: int
    halvings: int
    newton: int
    message: str


class StepProblem:
    """A compiled model with data: its routine addresses and dimensions.

    Made by :func:`compile_step_model`.

    Parameters
    ----------
    model : Model
        The model with data (``datanames``, ``update``).
    lib : ctypes.CDLL
        The loaded shared object of its generated routines (kept, so that it
        stays loaded).
    library : str or os.PathLike
        The shared object's path.

    Attributes
    ----------
    model : Model
        As given.
    name : str
        The model's name.
    ndim, ndata, nbc, npar : int
        The numbers of states, data, boundary conditions and parameters.
    func_addr, bcnd_addr, update_addr : int
        The addresses of the generated routines: the equations, the boundary
        conditions and the data update.
    library : str or os.PathLike
        As given.
    """

    def __init__(self, model, lib, library):
        from .symbolic.fortran_dynamic import dynamic_routine_names
        self.model = model
        self.name = model.name
        self.ndim, self.ndata, self.nbc, self.npar = model.ndim, model.ndata, model.nbc, model.npar
        self._lib = lib
        self.library = library
        names = dynamic_routine_names(model.name)
        self.func_addr = ctypes.cast(getattr(lib, names["func"]), _c_ptr).value
        self.bcnd_addr = ctypes.cast(getattr(lib, names["bcnd"]), _c_ptr).value
        self.update_addr = ctypes.cast(getattr(lib, names["update"]), _c_ptr).value

    def __repr__(self):
        return f"StepProblem({self.name!r}, ndim={self.ndim}, ndata={self.ndata})"


def compile_step_model(model, workdir=None) -> StepProblem:
    """Generate (coathanger.symbolic.fortran_dynamic), compile (cached) and load a model with data.

    Parameters
    ----------
    model : Model
        A model with data, with NBC = NDIM.
    workdir : str or os.PathLike or None
        The cache directory (default :func:`coathanger.compile.cache_dir`).

    Returns
    -------
    StepProblem
        The loaded routines.

    Raises
    ------
    ValueError
        If the model's NBC is not its NDIM.
    CompileError
        If compiling or loading fails.
    """
    from .compile import compile_and_load
    from .symbolic.fortran_dynamic import generate_fortran_dynamic
    if model.nbc != model.ndim:
        raise ValueError(f"model {model.name!r}: a time step needs NBC = NDIM boundary conditions "
                         f"(has {model.nbc} for {model.ndim} states)")
    source = generate_fortran_dynamic(model)
    lib, so = compile_and_load(f"problem_{model.name}", f"model {model.name!r}", source, workdir, None)
    return StepProblem(model, lib, so)


def gauss_values(t, ncol, u):
    """A nodal solution at the Gauss points of its mesh (the engine's basis).

    Parameters
    ----------
    t : array (ntst+1,)
        Mesh.
    ncol : int
        Collocation points per interval.
    u : array (ndim, ntst*ncol+1)
        Values at the nodes.

    Returns
    -------
    ug : array (ndim, ncol, ntst)
        Values at the Gauss points.
    dug : array (ndim, ncol, ntst)
        Their derivatives in s.
    sg : array (ncol, ntst)
        The Gauss points.
    """
    t = _farray(t, (np.size(t),), "t")
    ntst = t.size - 1
    u = np.asarray(u, dtype=float)
    u = _farray(u, (u.shape[0] if u.ndim == 2 else 0, ntst * ncol + 1), "u")
    ug = np.zeros((u.shape[0], ncol, ntst), order="F")
    dug = np.zeros_like(ug)
    sg = np.zeros((ncol, ntst), order="F")
    _lib().coathanger_gauss_values(u.shape[0], ntst, ncol, _ptr(t), _ptr(u), _ptr(ug), _ptr(dug), _ptr(sg))
    return ug, dug, sg


class TimeStepper:
    """Implicit-midpoint steps of a :class:`StepProblem` on a fixed mesh.

    Parameters
    ----------
    problem : StepProblem
    t : array (ntst+1,)
        The mesh in s (kept for the whole run).
    ncol : int
        Collocation points per interval.
    par : array (npar,)
        Parameters (the time step's slot is overwritten).
    dt_par : str or int
        The parameter holding the time step.
    eps : float
        Newton's tolerance on the relative correction.
    itmax, max_halvings : int
        Newton iterations per attempt, halvings of a failing step.

    The state is ``u`` (ndim, nnodes) at the nodes, ``data`` (ndata, ncol,
    ntst) at the Gauss points, ``data_ends`` (ndata, 2), ``umid`` (ndim,
    nnodes) the last midpoint state (Newton's next guess) and ``time``.
    """

    def __init__(self, problem, t, ncol, par, dt_par, eps=1e-11, itmax=10, max_halvings=8):
        self.problem = problem
        self.t = _farray(t, (np.size(t),), "t")
        self.ntst = self.t.size - 1
        self.ncol = int(ncol)
        self.nnodes = self.ntst * self.ncol + 1
        self.par = _farray(par, (problem.npar,), "par")
        self.dt_index = problem.model.par_index(dt_par, "dt_par")
        self.eps, self.itmax, self.max_halvings = float(eps), int(itmax), int(max_halvings)
        self.u = self.data = self.data_ends = self.umid = None
        self.time = 0.0

    def set_state(self, u, data, data_ends, time=0.0, umid=None):
        """Set the state at ``time`` (the arrays are copied, in Fortran order).

        Parameters
        ----------
        u : array (ndim, nnodes)
            The state at the nodes, ``nnodes = ntst*ncol + 1``.
        data : array (ndata, ncol, ntst)
            The data at the Gauss points.
        data_ends : array (ndata, 2)
            The data at s = 0 and s = 1.
        time : float
            The time of the state.
        umid : array (ndim, nnodes) or None
            Newton's first guess of the next midpoint state (default ``u``).

        Raises
        ------
        ValueError
            If an array has another shape or a non-finite value.
        """
        p = self.problem
        self.u = _farray(u, (p.ndim, self.nnodes), "u")
        self.data = _farray(data, (p.ndata, self.ncol, self.ntst), "data")
        self.data_ends = _farray(data_ends, (p.ndata, 2), "data_ends")
        self.umid = _farray(self.u if umid is None else umid, (p.ndim, self.nnodes), "umid")
        self.time = float(time)

    def advance(self, dt, nsteps=1) -> StepStats:
        """``nsteps`` steps of size ``dt``, the state updated in place.

        Parameters
        ----------
        dt : float
            The step, > 0.
        nsteps : int
            The number of steps, >= 1.

        Returns
        -------
        StepStats
            The counts of the steps.

        Raises
        ------
        StepFailure
            If a step fails at its smallest halving; the state is kept at the
            time reached.
        ValueError
            Without a state (:meth:`set_state`), for a bad ``dt`` or
            ``nsteps``, state arrays replaced by arrays not in Fortran order,
            or input the engine refuses (the mesh, NCOL, the tolerances).
        """
        if self.u is None:
            raise ValueError("TimeStepper.advance: no state (call set_state first)")
        dt = float(dt)
        if not dt > 0 or not np.isfinite(dt):
            raise ValueError(f"TimeStepper.advance: dt = {dt!r} must be a positive number")
        if int(nsteps) < 1:
            raise ValueError(f"TimeStepper.advance: nsteps = {nsteps!r} must be >= 1")
        p = self.problem
        arrays = (self.t, self.u, self.data, self.data_ends, self.umid, self.par)
        if not all(a.flags.f_contiguous and a.dtype == np.float64 for a in arrays):
            raise ValueError("TimeStepper: the state arrays were replaced by arrays not in Fortran order "
                             "(use set_state)")
        out_int = np.zeros(5, dtype=np.int32)
        out_real = np.zeros(1)
        msg = ctypes.create_string_buffer(_MESSAGE_LEN)
        _lib().coathanger_time_step(
            p.func_addr, p.bcnd_addr, p.update_addr, p.ndim, p.ndata, p.nbc, p.npar, self.dt_index,
            self.ntst, self.ncol, _ptr(self.t), _ptr(self.u), _ptr(self.data), _ptr(self.data_ends),
            _ptr(self.umid), _ptr(self.par), dt, int(nsteps), self.eps, self.itmax, self.max_halvings,
            _ptr(out_int), _ptr(out_real), msg, _MESSAGE_LEN)
        text = msg.value.decode(errors="replace").strip()
        status = int(out_int[0])
        if TIME_STEP[status].bad_input:
            raise ValueError(f"time step: {TIME_STEP.message(status, text)}")
        self.time += float(out_real[0])
        stats = StepStats(int(out_int[1]), int(out_int[2]), int(out_int[3]), text)
        if status != TIME_STEP.code("ok"):
            raise StepFailure(f"at t = {self.time:.12g}: {TIME_STEP.message(status, text)}", self.time)
        return stats


def fitted_eigenvalue(q, dt):
    """The eigenvalue of a mode sampled by the midpoint rule.

    Parameters
    ----------
    q : array (n, k)
        n >= 3 samples, every dt, of k quantities moving as one mode (a
        complex pair lambda, conj(lambda)).
    dt : float

    Returns
    -------
    complex
        q_{n+1} = a q_n + b q_{n-1} fitted by least squares; its root rho
        (Im >= 0; for a real mode the root that fits q_{n+1} = rho q_n) mapped back through the midpoint rule's multiplier
        rho = (1 + lambda dt/2) / (1 - lambda dt/2): exact for the linear phase.
    """
    q = np.asarray(q, dtype=float)
    q = q.reshape(q.shape[0], -1)
    if q.shape[0] < 3:
        raise ValueError(f"fitted_eigenvalue needs at least 3 samples, got {q.shape[0]}")
    A = np.stack([q[1:-1].ravel(), q[:-2].ravel()], axis=1)
    (a, b), *_ = np.linalg.lstsq(A, q[2:].ravel(), rcond=None)
    roots = np.roots([1.0, -a, -b]).astype(complex)
    if np.all(np.abs(roots.imag) <= 1e-12 * np.abs(roots)):
        # a real mode: q_{n+1} = rho q_n fixes one root only; the other is arbitrary
        x, y = q[:-1].ravel(), q[1:].ravel()
        rho = roots[np.argmin([np.linalg.norm(y - r.real * x) for r in roots])].real
    else:
        rho = roots[np.argmax(roots.imag)]
    return complex(2.0 / dt * (rho - 1.0) / (rho + 1.0))
