"""Compile a symbolic model at run time and hand its routines to the engine.

:func:`compile_problem` generates the model's Fortran module, compiles it with
``gfortran -O2 -fPIC -shared`` into a shared object kept in a cache directory
(keyed by a hash of the source and the compiler command), loads it with ctypes
and returns a :class:`CompiledProblem` holding the dimensions, names, the
model and the three routine addresses the engine needs.

:func:`builtin_problem` returns the same kind of object for the problems
compiled into the extension ``coathanger._core``.
"""

from __future__ import annotations

import ctypes
import errno
import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path
from typing import Optional

import numpy as np

__all__ = ["CompiledProblem", "CompileError", "compile_problem", "builtin_problem", "cache_dir", "CacheWarning",
           "FFLAGS", "CompiledLinearisation", "compile_linearisation", "builtin_linearisation",
           "info_routine_names"]

#: compiler flags for run-time compiled problems
FFLAGS = ["-O2", "-fPIC", "-shared"]

_c_int = ctypes.c_int
_dp = ctypes.POINTER(ctypes.c_double)
_FUNC_T = ctypes.CFUNCTYPE(None, _c_int, _dp, _c_int, _dp, _c_int, _dp, _dp, _dp)
_BCND_T = ctypes.CFUNCTYPE(None, _c_int, _dp, _dp, _c_int, _dp, _c_int, _c_int, _dp, _dp, _dp, _dp)
_ICND_T = ctypes.CFUNCTYPE(None, _c_int, _dp, _c_int, _dp, _c_int, _c_int, _dp, _dp, _dp)


def info_routine_names(name) -> dict:
    """The routines of a built-in problem's compiled description.

    The module :mod:`coathanger.symbolic.fortran_info` generates them.

    Parameters
    ----------
    name : str
        The problem's name.

    Returns
    -------
    dict of str to str
        The symbol names by role: 'dims', 'uname', 'parname', 'start_par' and
        'start'.
    """
    return {k: f"{name}_info_{k}" for k in ("dims", "uname", "parname", "start_par", "start")}


class CompileError(RuntimeError):
    """gfortran is missing, or compiling a generated problem failed."""


class CacheWarning(UserWarning):
    """The default compile cache cannot be written; another directory is used."""


def _cannot_write(path: Path) -> Optional[OSError]:
    """None when ``path`` is (made) a directory a file can be created in, else the error."""
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".coathanger-write-test.", dir=path)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        return exc
    return None


def _private_temporary_cache() -> Path:
    """A cache under the system's temporary directory that only this user can write
    (shared objects are loaded from it: another user's directory is never used)."""
    path = Path(tempfile.gettempdir()) / f"coathanger-{os.getuid()}" / "problems"
    path.parent.mkdir(mode=0o700, exist_ok=True)
    st = path.parent.stat()
    if st.st_uid != os.getuid() or st.st_mode & 0o022:
        raise PermissionError(errno.EACCES, "not a private directory of this user", str(path.parent))
    return path


def cache_dir() -> Path:
    """Where compiled problems are kept, made if needed.

    $COATHANGER_CACHE, else $XDG_CACHE_HOME/coathanger/problems (by default
    ~/.cache/coathanger/problems). When the default cannot be written (a
    read-only HOME), a private directory under the system's temporary directory
    is used, with a :class:`CacheWarning`.

    Returns
    -------
    pathlib.Path
        The directory.

    Raises
    ------
    OSError
        If COATHANGER_CACHE is set and cannot be written (naming it), or neither
        the default nor the temporary directory can.
    """
    env = os.environ.get("COATHANGER_CACHE")
    if env:
        exc = _cannot_write(Path(env))
        if exc is not None:
            raise type(exc)(exc.errno, f"COATHANGER_CACHE: cannot keep compiled problems "
                            f"there ({exc.strerror}); set COATHANGER_CACHE to a writable "
                            "directory", env)
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    path = Path(base) / "coathanger" / "problems"
    exc = _cannot_write(path)
    if exc is None:
        return path
    try:
        fallback = _private_temporary_cache()
        again = _cannot_write(fallback)
    except OSError as err:
        again = err
    if again is not None:
        raise type(exc)(exc.errno, f"the compile cache cannot be written ({exc.strerror}), "
                        f"nor a temporary one ({again.strerror}: {again.filename}); set "
                        "COATHANGER_CACHE to a writable directory", str(path))
    warnings.warn(f"the compile cache {path} cannot be written ({exc.strerror}); using "
                  f"{fallback} (set COATHANGER_CACHE to choose the directory)", CacheWarning,
                  stacklevel=2)
    return fallback


class CompiledProblem:
    """A problem whose routines are loaded: what the engine needs to run it.

    Made by :func:`compile_problem` and :func:`builtin_problem`. A deep copy
    is the object itself: the loaded library is shared (solutions refer to it).

    Parameters
    ----------
    name : str
        The problem's name; the routines are ``NAME_func``, ``NAME_bcnd`` and
        ``NAME_icnd`` in ``lib``.
    model : Model or None
        The symbolic model (None for a built-in: built on first use).
    ndim, nbc, nint, npar : int
        The dimensions.
    unames : sequence of str
        The names of the components, in order.
    parnames : mapping of int to str
        The names of the parameters by slot (1-based).
    lib : ctypes.CDLL
        The loaded shared object (kept, so that it stays loaded).
    library : str or os.PathLike
        Its path.
    source : str, optional
        The generated Fortran.
    start : tuple, optional
        (start parameters (npar,), start routine or None) of a built-in, from
        its compiled description.

    Attributes
    ----------
    name : str
        The problem's name.
    ndim, nbc, nint, npar : int
        The dimensions.
    unames : tuple of str
        The names of the components.
    parnames : dict of int to str
        The names of the parameters by slot.
    func_addr, bcnd_addr, icnd_addr : int
        The routines' addresses, for the engine's ``integer(c_intptr_t)``
        arguments.
    library : str
        The path of the shared object.
    source : str or None
        The generated Fortran (None for a built-in).

    Raises
    ------
    CompileError
        If a routine is missing from the library.
    """

    def __deepcopy__(self, memo):
        # A loaded library is shared, never copied (solutions refer to it).
        return self

    def __init__(self, name, model, ndim, nbc, nint, npar, unames, parnames, lib, library, source=None,
                 start=None):
        self.name = name
        self._model = model
        # (start parameters, start routine or None) of a built-in described by its compiled module
        self._start = start
        self.ndim, self.nbc, self.nint, self.npar = int(ndim), int(nbc), int(nint), int(npar)
        # its integral conditions take the last solution after the states (Model.uref)
        self.ic_reference = bool(getattr(model, "ic_reference", False))
        self.unames = tuple(unames)
        self.parnames = dict(parnames)
        self.library = str(library)
        self.source = source
        self._lib = lib  # keeps the shared object loaded
        try:
            f, b, i = (getattr(lib, f"{name}_{r}") for r in ("func", "bcnd", "icnd"))
        except AttributeError as exc:
            raise CompileError(f"problem {name!r}: routine missing from {library}: {exc}") from None
        self.func_addr = ctypes.cast(f, ctypes.c_void_p).value
        self.bcnd_addr = ctypes.cast(b, ctypes.c_void_p).value
        self.icnd_addr = ctypes.cast(i, ctypes.c_void_p).value
        self._func = _FUNC_T(self.func_addr)
        self._bcnd = _BCND_T(self.bcnd_addr)
        self._icnd = _ICND_T(self.icnd_addr)

    @property
    def model(self):
        """The symbolic model; a built-in's is built on first use (it needs sympy)."""
        if self._model is None:
            from .problems import get_model   # sympy: only when the model itself is asked for
            self._model = get_model(self.name)
        return self._model

    def starting_solution(self, s, par=None):
        """The model's starting solution at some points.

        A built-in with a compiled start routine is evaluated without sympy;
        otherwise :meth:`Model.starting_solution
        <coathanger.symbolic.model.Model.starting_solution>` is.

        Parameters
        ----------
        s : array_like, shape (npts,) or scalar
            The points in [0, 1].
        par : mapping, optional
            {name or slot: value} overriding the starting parameters.

        Returns
        -------
        u : ndarray, shape (npts, ndim)
            The starting profile at the points.
        par : ndarray, shape (npar,)
            The starting parameters.

        Raises
        ------
        ValueError
            If a key of ``par`` is neither a parameter name nor a slot 1..npar, or a
            value is not a real number.
        """
        if self._start is None or self._start[1] is None:
            return self.model.starting_solution(s, par=par)
        s = np.ascontiguousarray(np.atleast_1d(np.asarray(s, dtype=float)))
        pv = self._start[0].copy()
        slots = {v: k for k, v in self.parnames.items()}
        for k, v in (par or {}).items():
            slot = slots.get(k, k)
            if not isinstance(slot, (int, np.integer)) or not 1 <= slot <= self.npar:
                raise ValueError(f"problem {self.name!r}: par: {k!r} is not a parameter name or "
                                 f"slot 1..{self.npar}")
            try:
                pv[slot - 1] = float(v)
            except (TypeError, ValueError):
                raise ValueError(f"problem {self.name!r}: par: {k} = {v!r} is not a real number") from None
        u = np.zeros((s.size, self.ndim))   # C order (npts, ndim) = Fortran u(ndim, npts)
        self._start[1](s.size, self._ptr(s), self.npar, self._ptr(pv), self.ndim, self._ptr(u))
        return u, pv

    @property
    def addresses(self):
        """(func_addr, bcnd_addr, icnd_addr)."""
        return self.func_addr, self.bcnd_addr, self.icnd_addr

    # -- calling the compiled routines from Python
    @staticmethod
    def _ptr(a):
        return a.ctypes.data_as(_dp)

    def _par(self, par):
        par = np.ascontiguousarray(par, dtype=float)
        if par.shape != (self.npar,):
            raise ValueError(f"problem {self.name!r}: par has shape {par.shape}, expected ({self.npar},)")
        return par

    def _vec(self, u, what):
        u = np.ascontiguousarray(u, dtype=float)
        if u.shape != (self.ndim,):
            raise ValueError(f"problem {self.name!r}: {what} has shape {u.shape}, expected ({self.ndim},)")
        return u

    def eval_func(self, u, par, ijac=0):
        """The right-hand side f(u, par) and its derivatives, from the compiled routine.

        For tests and checks; the engine calls the routine directly.

        Parameters
        ----------
        u : array_like, shape (ndim,)
            The state.
        par : array_like, shape (npar,)
            The parameters.
        ijac : int, optional
            0: f only; 1: also df/du; 2: also df/dpar.

        Returns
        -------
        f : ndarray, shape (ndim,)
            The right-hand side (alone when ``ijac == 0``).
        dfdu : ndarray, shape (ndim, ndim)
            Its Jacobian in u (when ``ijac >= 1``).
        dfdp : ndarray, shape (ndim, npar)
            Its derivatives in the parameters (when ``ijac >= 2``).

        Raises
        ------
        ValueError
            If ``u`` or ``par`` has the wrong shape.
        """
        u, par = self._vec(u, "u"), self._par(par)
        n, p = self.ndim, self.npar
        f = np.zeros(n)
        dfdu = np.zeros((n, n), order="F")
        dfdp = np.zeros((n, max(p, 1)), order="F")
        self._func(n, self._ptr(u), p, self._ptr(par), int(ijac), self._ptr(f), self._ptr(dfdu), self._ptr(dfdp))
        out = (f, dfdu, dfdp[:, :p])
        return f if ijac == 0 else out[: 1 + min(int(ijac), 2)]

    def eval_bcnd(self, u0, u1, par, ijac=0):
        """The boundary conditions fb(u0, u1, par) and their derivatives, from the compiled routine.

        Parameters
        ----------
        u0, u1 : array_like, shape (ndim,)
            The states at t = 0 and t = 1.
        par : array_like, shape (npar,)
            The parameters.
        ijac : int, optional
            0: fb only; 1: also the derivatives in u0 and u1; 2: also in par.

        Returns
        -------
        fb : ndarray, shape (nbc,)
            The residuals (alone when ``ijac == 0``).
        dbdu0, dbdu1 : ndarray, shape (nbc, ndim)
            Their derivatives in u0 and u1 (when ``ijac >= 1``).
        dbdp : ndarray, shape (nbc, npar)
            Their derivatives in the parameters (when ``ijac >= 2``).

        Raises
        ------
        ValueError
            If a state or ``par`` has the wrong shape.
        """
        u0, u1, par = self._vec(u0, "u0"), self._vec(u1, "u1"), self._par(par)
        n, p, m = self.ndim, self.npar, self.nbc
        fb = np.zeros(max(m, 1))
        d0 = np.zeros((max(m, 1), n), order="F")
        d1 = np.zeros((max(m, 1), n), order="F")
        dp = np.zeros((max(m, 1), max(p, 1)), order="F")
        self._bcnd(n, self._ptr(u0), self._ptr(u1), p, self._ptr(par), m, int(ijac), self._ptr(fb),
                   self._ptr(d0), self._ptr(d1), self._ptr(dp))
        if ijac == 0:
            return fb[:m]
        if ijac == 1:
            return fb[:m], d0[:m], d1[:m]
        return fb[:m], d0[:m], d1[:m], dp[:m, :p]

    def eval_icnd(self, u, par, ijac=0):
        """The integrands of the integral conditions fi(u, par) and their derivatives, from the compiled routine.

        Parameters
        ----------
        u : array_like, shape (ndim,)
            The state.
        par : array_like, shape (npar,)
            The parameters.
        ijac : int, optional
            0: fi only; 1: also the derivatives in u; 2: also in par.

        Returns
        -------
        fi : ndarray, shape (nint,)
            The integrands (alone when ``ijac == 0``).
        didu : ndarray, shape (nint, ndim)
            Their derivatives in u (when ``ijac >= 1``).
        didp : ndarray, shape (nint, npar)
            Their derivatives in the parameters (when ``ijac >= 2``).

        Raises
        ------
        ValueError
            If ``u`` or ``par`` has the wrong shape, or the conditions take
            the last solution (``ic_reference``).
        """
        if self.ic_reference:
            raise ValueError(f"problem {self.name!r}: its integral conditions take the last solution "
                             "(Model.uref) as well; they are evaluated by the engine only")
        u, par = self._vec(u, "u"), self._par(par)
        n, p, m = self.ndim, self.npar, self.nint
        fi = np.zeros(max(m, 1))
        du = np.zeros((max(m, 1), n), order="F")
        dp = np.zeros((max(m, 1), max(p, 1)), order="F")
        self._icnd(n, self._ptr(u), p, self._ptr(par), m, int(ijac), self._ptr(fi), self._ptr(du), self._ptr(dp))
        if ijac == 0:
            return fi[:m]
        if ijac == 1:
            return fi[:m], du[:m]
        return fi[:m], du[:m], dp[:m, :p]

    def __repr__(self):
        return (f"CompiledProblem({self.name!r}, ndim={self.ndim}, nbc={self.nbc}, nint={self.nint}, "
                f"npar={self.npar}, library={self.library!r})")


def _compiler():
    fc = os.environ.get("FC") or "gfortran"
    path = shutil.which(fc)
    if path is None:
        raise CompileError(f"Fortran compiler {fc!r} not found on PATH: install gfortran "
                           "(Debian: apt-get install gfortran) or set FC")
    return path


def compile_and_load(stem_name, what, source, workdir, fflags):
    """Compile one generated module (cached by a hash) into a shared object and load it.

    Parameters
    ----------
    stem_name : str
        The shared object's name before its hash (``problem_NAME``).
    what : str
        What it is, for error messages (``"problem 'rod'"``).
    source : str
        The Fortran source.
    workdir : str or path-like or None
        Where the shared objects are kept; None: :func:`cache_dir`.
    fflags : sequence of str or None
        Compiler flags; None: :data:`FFLAGS`.

    Returns
    -------
    lib : ctypes.CDLL
        The loaded library.
    so : pathlib.Path
        Its file.

    Raises
    ------
    CompileError
        The compiler failed (its output in the message).
    """
    fc = _compiler()
    flags = list(FFLAGS if fflags is None else fflags)
    key = hashlib.sha256("\0".join([source, os.path.basename(fc)] + flags).encode()).hexdigest()[:20]
    wd = Path(workdir) if workdir is not None else cache_dir()
    wd.mkdir(parents=True, exist_ok=True)
    stem = f"{stem_name}-{key}"
    so = wd / f"{stem}.so"
    if not so.exists():
        tmp = Path(tempfile.mkdtemp(prefix=f".{stem}-", dir=wd))
        try:
            src = tmp / f"{stem_name}.f90"
            src.write_text(source)
            cmd = [fc, *flags, "-J", str(tmp), "-o", str(tmp / "lib.so"), str(src)]
            try:
                res = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)
            except OSError as exc:
                raise CompileError(f"could not run {fc}: {exc}") from exc
            if res.returncode != 0:
                raise CompileError(f"compiling {what} failed ({' '.join(cmd)}), "
                                   f"exit {res.returncode}:\n{res.stderr.strip()}")
            shutil.copyfile(src, wd / f"{stem}.f90")
            os.replace(tmp / "lib.so", so)  # atomic: concurrent compilers agree
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    try:
        return ctypes.CDLL(str(so)), so
    except OSError as exc:
        raise CompileError(f"could not load {so}: {exc}") from exc


def compile_problem(model, workdir=None, fflags=None, source=None) -> CompiledProblem:
    """Generate, compile (cached) and load a model's problem module.

    The shared object is named ``problem_NAME-HASH.so``; HASH covers the
    generated source, the compiler and its flags, so an unchanged model is
    compiled only once. The compiler is $FC, else gfortran.

    Parameters
    ----------
    model : Model
        The symbolic model.
    workdir : str or os.PathLike, optional
        The cache directory (default :func:`cache_dir`).
    fflags : list of str, optional
        The compiler flags (default :data:`FFLAGS`).
    source : str, optional
        The model's generated module, when the caller has it already
        (generating a large model takes minutes).

    Returns
    -------
    CompiledProblem
        The loaded problem.

    Raises
    ------
    CompileError
        If the compiler is missing, compiling fails (its messages are quoted) or
        the shared object cannot be loaded.
    """
    if source is None:
        from .symbolic.fortran import generate_fortran  # sympy is imported only here
        source = generate_fortran(model)
    lib, so = compile_and_load(f"problem_{model.name}", f"problem {model.name!r}", source, workdir, fflags)
    return CompiledProblem(model.name, model, model.ndim, model.nbc, model.nint, model.npar,
                           model.unames, model.parnames, lib, so, source)


def builtin_problem(name) -> CompiledProblem:
    """A problem compiled into the extension ``coathanger._core``.

    Its dimensions, names and starting solution are read from the compiled
    module ``problem_info_NAME``: no sympy here (the model is built only if
    asked for, ``.model``). The built-ins are listed in
    ``coathanger.problems.BUILTIN``.

    Parameters
    ----------
    name : str
        The problem's name.

    Returns
    -------
    CompiledProblem
        The problem.

    Raises
    ------
    ValueError
        If no built-in problem has that name.
    CompileError
        If the extension is not available or lacks the problem's routines.
    """
    from .problems import BUILTIN

    if name not in BUILTIN:
        raise ValueError(f"unknown built-in problem {name!r}; known: {', '.join(BUILTIN)}")
    try:
        from . import _core
    except ImportError as exc:
        raise CompileError(f"built-in problem {name!r}: the extension coathanger._core is not "
                           f"available ({exc}); build/install the package, or use "
                           "compile_problem(get_model(name))") from exc
    lib = ctypes.CDLL(_core.__file__)
    try:
        ndim, nbc, nint, npar, unames, parnames, start = _read_info(lib, name)
        return CompiledProblem(name, None, ndim, nbc, nint, npar, unames, parnames, lib, _core.__file__,
                               start=start)
    except CompileError as exc:
        raise CompileError(f"built-in problem {name!r}: {exc} (is problem_{name}.f90 compiled into "
                           "the extension, with default symbol visibility?)") from None


def _read_info(lib, name):
    """(ndim, nbc, nint, npar, unames, parnames, (start par, start routine or None)) from
    a built-in's compiled description (coathanger.symbolic.fortran_info)."""
    r = info_routine_names(name)
    try:
        fn = {k: getattr(lib, v) for k, v in r.items() if k != "start"}
    except AttributeError as exc:
        raise CompileError(f"routine missing from {lib._name}: {exc}") from None
    dims = (ctypes.c_int * 5)()
    fn["dims"].restype = None
    fn["dims"](dims)
    ndim, nbc, nint, npar, has_start = (int(d) for d in dims)

    def names(routine, count):
        routine.restype = None
        routine.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int]
        out = []
        for k in range(1, count + 1):
            buf = ctypes.create_string_buffer(256)
            routine(k, buf, 256)
            out.append(buf.raw.decode().strip("\0 "))
        return out
    unames = names(fn["uname"], ndim)
    parnames = {k: v for k, v in enumerate(names(fn["parname"], npar), 1) if v}
    par = np.zeros(npar)
    fn["start_par"].restype = None
    fn["start_par"](ctypes.c_int(npar), par.ctypes.data_as(_dp))
    routine = None
    if has_start:
        try:
            routine = ctypes.CFUNCTYPE(None, _c_int, _dp, _c_int, _dp, _c_int, _dp)(
                ctypes.cast(getattr(lib, r["start"]), ctypes.c_void_p).value)
        except AttributeError as exc:
            raise CompileError(f"routine missing from {lib._name}: {exc}") from None
    return ndim, nbc, nint, npar, unames, parnames, (par, routine)


class CompiledLinearisation:
    """A linearisation whose coefficient routines are loaded, for :func:`coathanger.spectrum`.

    Made by :func:`compile_linearisation` and :func:`builtin_linearisation`;
    the dimensions and names are read from the compiled module. A deep copy is
    the object itself.

    Parameters
    ----------
    name : str
        The linearisation's name (the prefix of its routines).
    problem_name : str
        The name of its base problem.
    lib : ctypes.CDLL
        The loaded shared object.
    library : str or os.PathLike
        Its path.
    source : str, optional
        The generated Fortran.
    linearisation : Linearisation, optional
        The symbolic linearisation it was compiled from (None for a built-in,
        which need not be derived again).

    Attributes
    ----------
    ndim, npar : int
        The base problem's dimensions.
    nlin, nbc, nq : int
        The number of perturbation variables, boundary conditions and
        integral conditions of the linearised problem.
    vnames : tuple of str
        The names of the perturbation variables.
    ode_addr, bc_addr, ic_addr : int
        The coefficient routines' addresses.

    Raises
    ------
    CompileError
        If a routine is missing from the library.
    """

    def __deepcopy__(self, memo):
        return self

    def __init__(self, name, problem_name, lib, library, source=None, linearisation=None):
        from .symbolic.fortran_linear import info_routine_names, routine_names
        self.name, self.problem_name, self.linearisation = name, problem_name, linearisation
        self.library, self.source, self._lib = str(library), source, lib
        try:
            o, b, i = (getattr(lib, r) for r in routine_names(name))
            dims_fn, vname_fn = (getattr(lib, r) for r in info_routine_names(name))
        except AttributeError as exc:
            raise CompileError(f"linearisation {name!r}: routine missing from {library}: {exc}") from None
        self.ode_addr = ctypes.cast(o, ctypes.c_void_p).value
        self.bc_addr = ctypes.cast(b, ctypes.c_void_p).value
        self.ic_addr = ctypes.cast(i, ctypes.c_void_p).value
        dims = (ctypes.c_int * 5)()
        dims_fn.restype = None
        dims_fn(dims)
        self.ndim, self.npar, self.nlin, self.nbc, self.nq = (int(d) for d in dims)
        vname_fn.restype = None
        vname_fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int]
        names = []
        for k in range(1, self.nlin + 1):
            buf = ctypes.create_string_buffer(64)
            vname_fn(k, buf, 64)
            names.append(buf.raw.decode().strip("\0 "))
        self.vnames = tuple(names)

    def eval_coefficients(self, u, u0, u1, par):
        """The compiled coefficients of the linearisation at a state, for checks.

        Index 0..2 of the first axis is the power of the eigenvalue lambda.

        Parameters
        ----------
        u : array_like, shape (ndim,)
            The base state at which E, L and Q are evaluated.
        u0, u1 : array_like, shape (ndim,)
            The base states at t = 0 and t = 1, for Ba and Bb.
        par : array_like, shape (npar,) or longer
            The parameters (the first npar are used).

        Returns
        -------
        dict of str to ndarray
            'E' and 'L' of shape (3, nlin, nlin), 'Ba' and 'Bb' of shape
            (3, nbc, nlin), 'Q' of shape (3, nq, nlin).

        Raises
        ------
        ValueError
            If a state does not have shape (ndim,).
        """
        n, nb, nq = self.nlin, self.nbc, self.nq
        vec = [np.ascontiguousarray(x, dtype=float) for x in (u, u0, u1)]
        if any(x.shape != (self.ndim,) for x in vec):
            raise ValueError(f"linearisation {self.name!r}: states must have shape ({self.ndim},)")
        p = np.zeros(max(self.npar, 1))
        p[:self.npar] = np.asarray(par, float)[:self.npar]
        ptr = CompiledProblem._ptr
        e, l = np.zeros((n, n, 3), order="F"), np.zeros((n, n, 3), order="F")
        ba, bb = np.zeros((max(nb, 1), n, 3), order="F"), np.zeros((max(nb, 1), n, 3), order="F")
        q = np.zeros((max(nq, 1), n, 3), order="F")
        ci = ctypes.c_int
        ctypes.CFUNCTYPE(None, ci, _dp, ci, _dp, ci, _dp, _dp)(self.ode_addr)(
            self.ndim, ptr(vec[0]), self.npar, ptr(p), n, ptr(e), ptr(l))
        ctypes.CFUNCTYPE(None, ci, _dp, _dp, ci, _dp, ci, ci, _dp, _dp)(self.bc_addr)(
            self.ndim, ptr(vec[1]), ptr(vec[2]), self.npar, ptr(p), n, nb, ptr(ba), ptr(bb))
        ctypes.CFUNCTYPE(None, ci, _dp, ci, _dp, ci, ci, _dp)(self.ic_addr)(
            self.ndim, ptr(vec[0]), self.npar, ptr(p), n, nq, ptr(q))
        tr = lambda a, rows: np.moveaxis(a[:rows], 2, 0)  # noqa: E731
        return {"E": tr(e, n), "L": tr(l, n), "Ba": tr(ba, nb), "Bb": tr(bb, nb), "Q": tr(q, nq)}

    def __repr__(self):
        return (f"CompiledLinearisation({self.name!r} of {self.problem_name!r}, nlin={self.nlin}, "
                f"nbc={self.nbc}, nq={self.nq})")


def compile_linearisation(lin, workdir=None, fflags=None) -> CompiledLinearisation:
    """Generate, compile (cached, as :func:`compile_problem`) and load a linearisation's module.

    Parameters
    ----------
    lin : Linearisation
        The symbolic linearisation.
    workdir : str or os.PathLike, optional
        The cache directory (default :func:`cache_dir`).
    fflags : list of str, optional
        The compiler flags (default :data:`FFLAGS`).

    Returns
    -------
    CompiledLinearisation
        The loaded linearisation.

    Raises
    ------
    TypeError
        If ``lin`` is not a Linearisation.
    CompileError
        If the compiler is missing, compiling fails or the shared object cannot
        be loaded.
    """
    from .symbolic.fortran_linear import generate_fortran_linear
    from .symbolic.linear import Linearisation
    if not isinstance(lin, Linearisation):
        raise TypeError(f"compile_linearisation needs a Linearisation, got {type(lin).__name__}")
    source = generate_fortran_linear(lin)
    lib, so = compile_and_load(f"linear_{lin.name}", f"linearisation {lin.name!r}", source, workdir, fflags)
    return CompiledLinearisation(lin.name, lin.model.name, lib, so, source, linearisation=lin)


def builtin_linearisation(name) -> CompiledLinearisation:
    """The linearisation of a built-in problem, compiled into ``coathanger._core``.

    No sympy at run time: the dimensions and names come from the compiled
    module.

    Parameters
    ----------
    name : str
        The problem's name.

    Returns
    -------
    CompiledLinearisation
        The linearisation.

    Raises
    ------
    ValueError
        If the problem declares none (``coathanger.problems.LINEARISATIONS``).
    CompileError
        If the extension is not available or lacks the routines.
    """
    from .problems import LINEARISATIONS
    if name not in LINEARISATIONS:
        raise ValueError(f"built-in problem {name!r} declares no linearisation "
                         f"(those that do: {', '.join(LINEARISATIONS) or 'none'})")
    try:
        from . import _core
    except ImportError as exc:
        raise CompileError(f"linearisation of {name!r}: the extension coathanger._core is not "
                           f"available ({exc})") from exc
    return CompiledLinearisation(name, name, ctypes.CDLL(_core.__file__), _core.__file__)


