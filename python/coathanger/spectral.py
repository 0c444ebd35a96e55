"""The direct spectrum of a solution: :func:`spectrum` (``coathanger.spectrum``).

For a solution of a problem that declares a linearisation
(:class:`~coathanger.symbolic.Linearisation`: built-in through
``coathanger.problems.LINEARISATIONS``, or given at run time), the compiled
core (fortran/engine/spectrum.f90) collocates the linearisation on the
solution's mesh and NCOL and returns the eigenvalues nearest a shift.
docs/spectrum.md describes the algorithm, its cost and its accuracy.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .memo import PerObject
from .status import SPECTRUM, fortran_text

__all__ = ["spectrum", "Spectrum", "SpectrumError", "SingularShiftError", "METHODS", "VERDICTS", "AXIS_RTOL"]

#: method name -> api code (spectrum_api.f90)
METHODS = {"arnoldi": 0, "dense": 1}
#: the engine's status codes of the spectrum: bad input, a singular operator
STATUS_INPUT, STATUS_SINGULAR = SPECTRUM.code("input"), SPECTRUM.code("singular")
#: verdict code (spectrum_api.f90) -> name
VERDICTS = {0: "undecided", 1: "stable", 2: "unstable"}
#: Re lam > AXIS_RTOL max(1, |lam|): right of the axis (the engine's stab_rtol, docs/engine.md 5a)
AXIS_RTOL = 1e-6


class SpectrumError(RuntimeError):
    """The spectrum could not be computed (bad input, no convergence, LAPACK failure).

    Parameters
    ----------
    message : str
        What went wrong.
    status : int, optional
        The engine's status code (3: bad input).

    Attributes
    ----------
    status : int
        The engine's status code.
    """

    def __init__(self, message, status=STATUS_INPUT):
        super().__init__(message)
        self.status = status


class SingularShiftError(SpectrumError):
    """The shift is (numerically) an eigenvalue: P(shift) is singular."""


@dataclass
class Spectrum:
    """Eigenvalues of a solution's linearisation nearest ``shift``, sorted by distance to it.

    Returned by :func:`spectrum`; ``len(spec)`` is the number found.

    Attributes
    ----------
    eigenvalues : ndarray, shape (count,), complex
        The eigenvalues.
    estimate : ndarray, shape (count,), or None
        The distance of each to the nearest eigenvalue on the mesh with every
        interval halved (None without ``estimate``).
    backward : ndarray, shape (count,)
        Backward errors |P(lam) v| / ((|A0| + |lam| |A1| + |lam|^2 |A2|) |v|)
        of the collocated problem.
    eigenfunctions : ndarray, shape (count, nnodes, nlin), complex, or None
        The eigenfunctions at the nodes ``t``, scaled so that the largest entry
        is 1.
    t : ndarray, shape (nnodes,)
        The solution's nodes.
    vnames : tuple of str
        The names of the perturbation variables (nlin of them).
    shift : complex
        The shift.
    method : str
        'arnoldi' or 'dense'.
    ntst, ncol : int
        The mesh of the collocation.
    order : int
        The order of the collocated pencil (its size times its degree in lambda):
        how many eigenvalues the discrete problem has.
    seconds : float
        The wall time of the computation.
    stats : dict
        'factorisations', 'operator_applications', 'restarts', 'degree',
        'backward_bound'.
    verdict, rightmost, check, rejected
        See their own entries below.
    """

    eigenvalues: np.ndarray
    estimate: Optional[np.ndarray]
    backward: np.ndarray
    eigenfunctions: Optional[np.ndarray]
    t: np.ndarray
    vnames: tuple
    shift: complex
    method: str
    ntst: int
    ncol: int
    order: int
    seconds: float
    stats: dict = field(default_factory=dict)
    #: 'stable', 'unstable' or 'undecided' (``check=True``), else None: whether any
    #: eigenvalue lies right of the imaginary axis, from these and a rightmost search
    verdict: Optional[str] = None
    #: the known eigenvalue of largest real part (these and the search's), or None
    rightmost: Optional[complex] = None
    #: what the check did: 'why' (undecided), 'radius' (max |lam - shift| here),
    #: 'poles', 'reach' (the discs |lam - pole| <= reach searched), 'nright',
    #: 'rejected' (spurious values it left out), 'factorisations', 'operator_applications'
    check: Optional[dict] = None
    #: (nrejected,) complex: Ritz values left out as spurious (backward error above the
    #: rounding bound even after Newton)
    rejected: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))

    def __len__(self):
        return len(self.eigenvalues)

    def __repr__(self):
        return (f"Spectrum({len(self)} eigenvalues nearest {self.shift}, method={self.method!r}, "
                f"NTST={self.ntst}, NCOL={self.ncol}, order {self.order}, {self.seconds * 1e3:.1f} ms)")


#: symbolic Linearisation -> its CompiledLinearisation
_COMPILED = PerObject()


def linearisation_for(solution, problem, linearisation):
    """The CompiledLinearisation to use (given, compiled at run time, or built in).

    Parameters
    ----------
    solution : coathanger.results.Solution
        Its ``problem`` is used when neither ``problem`` nor ``linearisation`` is given.
    problem : str or coathanger.compile.CompiledProblem or None
        A built-in problem (its declared linearisation).
    linearisation : Linearisation or CompiledLinearisation or None
        Given: used (a symbolic one compiled once per object).

    Returns
    -------
    coathanger.compile.CompiledLinearisation

    Raises
    ------
    SpectrumError
        No linearisation can be found (saying what to pass).
    TypeError
        ``problem`` or ``linearisation`` of the wrong type.
    """
    from .compile import CompiledLinearisation, CompiledProblem, builtin_linearisation, compile_linearisation
    from .symbolic import Linearisation
    if isinstance(linearisation, CompiledLinearisation):
        return linearisation
    if isinstance(linearisation, Linearisation):
        return _COMPILED.get(linearisation, lambda: compile_linearisation(linearisation))
    if linearisation is not None:
        raise TypeError(f"linearisation must be a Linearisation or CompiledLinearisation, "
                        f"not {type(linearisation).__name__}")
    prob = problem if problem is not None else getattr(solution, "problem", None)
    if prob is None:
        raise SpectrumError("the solution carries no problem: pass problem= (a built-in name) "
                            "or linearisation=")
    if isinstance(prob, str):
        name = prob
    elif isinstance(prob, CompiledProblem):
        name = prob.name
        if prob.source is not None:  # compiled at run time: its linearisation must be given
            raise SpectrumError(f"problem {name!r} declares no linearisation: pass "
                                "linearisation=Linearisation(model, ...)")
    else:
        raise TypeError(f"problem must be a built-in name or a CompiledProblem, not {type(prob).__name__}")
    try:
        return builtin_linearisation(name)
    except ValueError as exc:
        raise SpectrumError(f"no linearisation declared: {exc}") from None


def spectrum(solution, count=6, shift=0.0, eigenfunctions=False, *, method="arnoldi",
             estimate=True, refine=True, tol=1e-12, problem=None, linearisation=None,
             check=None) -> Spectrum:
    """The eigenvalues of a solution's linearisation nearest a shift.

    The compiled core collocates the linearisation on the solution's mesh and
    NCOL (docs/spectrum.md describes the algorithm, its cost and its
    accuracy). Fewer than ``count`` are returned when Ritz values among them
    are spurious (:attr:`Spectrum.rejected`).

    Parameters
    ----------
    solution : Solution
        Its mesh, NCOL, node values and parameters are used as they are.
    count : int, optional
        How many eigenvalues, >= 1.
    shift : complex, optional
        The point they are nearest.
    eigenfunctions : bool, optional
        Also return the eigenfunctions.
    method : {'arnoldi', 'dense'}, optional
        'arnoldi': shift-invert Arnoldi on the banded pencil, then Newton
        (milliseconds); 'dense': QZ of the companion pencil (the reference,
        seconds).
    estimate : bool, optional
        Also solve on the mesh with every interval halved and report the
        distances (:attr:`Spectrum.estimate`).
    refine : bool, optional
        Newton on each Arnoldi eigenpair to rounding level (one factorisation
        per step; False is about twice as fast and good to ~1e-12 relative).
    tol : float, optional
        The relative Ritz residual at which Arnoldi stops.
    problem : str or CompiledProblem, optional
        The problem whose built-in linearisation to use, when the solution
        carries none.
    linearisation : Linearisation or CompiledLinearisation, optional
        The linearisation (a Linearisation is compiled at run time, once per
        object); by default the built-in one of the solution's problem.
    check : bool, optional
        Decide whether any eigenvalue lies right of the imaginary axis
        (:attr:`Spectrum.verdict`, :attr:`Spectrum.rightmost`) by a rightmost
        search beyond the ``count`` reported (docs/spectrum.md, "Stability
        verdicts"). Default: True for 'arnoldi', which alone supports it.

    Returns
    -------
    Spectrum
        The eigenvalues sorted by distance to the shift, with their estimates,
        backward errors and, if asked, eigenfunctions and the verdict.

    Raises
    ------
    ValueError
        If ``count``, ``method`` or ``shift`` is invalid, or ``check`` is asked
        with 'dense'.
    TypeError
        If ``solution`` is not a Solution, or ``problem`` / ``linearisation`` is
        of the wrong kind.
    SingularShiftError
        If the shift is (numerically) an eigenvalue.
    SpectrumError
        If no linearisation is declared, the solution does not fit it, or the
        computation fails (no convergence, LAPACK failure).
    """
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"count must be a positive integer, got {count!r}")
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; known: {', '.join(METHODS)}")
    try:
        sigma = complex(shift)
    except (TypeError, ValueError):
        raise ValueError(f"shift must be a number, got {shift!r}") from None
    if not np.isfinite(sigma.real) or not np.isfinite(sigma.imag):
        raise ValueError(f"shift must be finite, got {shift!r}")
    for attr in ("t", "u", "par", "ntst", "ncol"):
        if not hasattr(solution, attr):
            raise TypeError(f"spectrum needs a Solution (with t, u, par, ntst, ncol), got {type(solution).__name__}")
    if check is None:
        check = method == "arnoldi"
    if check and method != "arnoldi":
        raise ValueError("check=True needs method='arnoldi'")
    lin = linearisation_for(solution, problem, linearisation)
    u = np.asarray(solution.u, float)
    if u.ndim != 2 or u.shape[1] != lin.ndim:
        raise SpectrumError(f"the solution has {u.shape[1] if u.ndim == 2 else '?'} components; the "
                            f"linearisation {lin.name!r} is about {lin.problem_name!r} with {lin.ndim}")
    ntst, ncol = int(solution.ntst), int(solution.ncol)
    if ntst < 1 or ncol < 1 or u.shape[0] != ntst * ncol + 1:
        raise SpectrumError(f"the solution has {u.shape[0]} nodes, but NTST={ntst}, NCOL={ncol}")
    mesh = np.ascontiguousarray(np.asarray(solution.t, float)[::ncol])
    par = np.zeros(max(lin.npar, 1))
    p = np.asarray(solution.par, float)[:lin.npar]
    par[:len(p)] = p

    from . import core
    from .engine import engine_calls
    run = core.spectrum_api.spectrum_run()
    t0 = time.perf_counter()
    with engine_calls():   # LAPACK inside: concurrent calls only with a thread-safe one
        core.spectrum_api.compute_spectrum(
            run, int(lin.ode_addr), int(lin.bc_addr), int(lin.ic_addr), lin.ndim, lin.npar, lin.nlin,
            lin.nbc, lin.nq, ntst, ncol, u.shape[0], mesh, np.asfortranarray(u.T), par[:max(lin.npar, 1)],
            int(count), sigma.real, sigma.imag, METHODS[method], int(bool(eigenfunctions)),
            int(bool(estimate)), float(tol), int(bool(refine)), int(bool(check)), AXIS_RTOL)
    seconds = time.perf_counter() - t0
    status = int(run.status)
    if status != 0:
        msg = SPECTRUM.message(status, run.message)
        where = f"spectrum of {lin.name!r} (NTST={ntst}, NCOL={ncol})"
        if status == STATUS_SINGULAR:
            raise SingularShiftError(f"{where}: {msg}", status)
        raise SpectrumError(f"{where}: {msg}", status)
    n = int(run.nfound)
    lam = np.array(run.lambda_re[:n]) + 1j * np.array(run.lambda_im[:n])
    vec = None
    if eigenfunctions:
        vec = (np.array(run.vec_re[:, :, :n]) + 1j * np.array(run.vec_im[:, :, :n])).transpose(2, 1, 0)
    est = np.array(run.estimate[:n]) if estimate else None
    nrej = int(run.nrejected)
    rejected = (np.array(run.rejected_re[:nrej]) + 1j * np.array(run.rejected_im[:nrej])) if nrej \
        else np.zeros(0, complex)
    verdict = rightmost = chk = None
    if check:
        verdict = VERDICTS[int(run.verdict)]
        npoles = int(run.npoles)
        rightmost = complex(float(run.rightmost_re), float(run.rightmost_im)) if n or npoles else None
        chk = {"why": fortran_text(run.message).strip(), "radius": float(run.radius),
               "poles": [float(x) for x in np.array(run.pole)[:npoles]],
               "reach": [float(x) for x in np.array(run.reach)[:npoles]],
               "nright": int(run.nright), "rejected": int(run.check_nrejected),
               "factorisations": int(run.check_nfactor), "operator_applications": int(run.check_nop)}
    return Spectrum(eigenvalues=lam, estimate=est, backward=np.array(run.backward[:n]), eigenfunctions=vec,
                    t=np.asarray(solution.t, float).copy(), vnames=tuple(lin.vnames), shift=sigma,
                    method=method, ntst=ntst, ncol=ncol, order=int(run.order), seconds=seconds,
                    stats={"factorisations": int(run.nfactor), "operator_applications": int(run.nop),
                           "restarts": int(run.nrestart), "degree": int(run.degree),
                           "backward_bound": float(run.backward_bound)},
                    verdict=verdict, rightmost=rightmost, check=chk, rejected=rejected)


