"""Two-parameter continuation of Hopf points of BVPs (AUTO's ISW=2 at an HB, IPS=4).

An HB of a BVP run with NEIG > 0 is a point where a pair of the declared
linearisation's eigenvalues crosses the imaginary axis.  Its locus is
continued in the problem's complex eigen-system (:func:`coathanger.symbolic.
eigensystem.complex_system`: the base states, then the imaginary and real
parts v_i, v_r of an eigenfunction at lam = lam_r + i lam_i) with lam_r = 0
and the complex measure int w.v ds = nu_r + i nu_i fixed: the two parameters
of ICP and lam_i are free.  A built-in problem's system is named in
:data:`coathanger.problems.HOPF_SYSTEMS` (the rod's is ``rod_eig42``, with its
weight); for a problem run with a user's :class:`~coathanger.symbolic.Linearisation`
(``run(..., linearisation=L)``) it is generated from L with the constant
weight and compiled once.

The start: the HB solution, the eigenfunction of its critical eigenvalue from
the direct spectrum (:func:`coathanger.spectrum`), scaled to the measure
``nu``; the measure's weight is the complex system's own (its last two
integral conditions, evaluated by the compiled routine with nu = 0).
"""

from __future__ import annotations

import numpy as np

from .codim2 import ExtendedRun
from .errors import RunError
from .memo import PerObject
from .results import Solution, auto_integral

__all__ = ["hopf_system", "critical_pair", "measure", "complex_start", "hopf_locus"]

#: the fixed complex measure of the eigenfunction on a Hopf locus
NU = 1.0 + 0.0j
#: eigenvalues computed near the HB's to find its eigenfunction
COUNT = 4


#: symbolic Linearisation -> its compiled complex eigen-system
_GENERATED = PerObject()


def hopf_system(problem, linearisation=None, *, load_problem):
    """The compiled complex eigen-system of ``problem``.

    Generated from the user's symbolic ``linearisation`` (compiled once per
    linearisation), else the built-in one of
    :data:`~coathanger.problems.HOPF_SYSTEMS`.

    Parameters
    ----------
    problem : coathanger.compile.CompiledProblem
        The base problem.
    linearisation : coathanger.symbolic.linear.Linearisation, optional
        The user's linearisation of it.
    load_problem : callable
        ``load_problem(source)``: the CompiledProblem of a built-in name or a
        Model (the runner's :func:`~coathanger.runner.problem`).

    Returns
    -------
    coathanger.compile.CompiledProblem

    Raises
    ------
    coathanger.errors.RunError
        ``linearisation`` is compiled only (not symbolic), or the problem has
        no built-in system and none is given.
    """
    from .problems import HOPF_SYSTEMS
    from .symbolic import Linearisation
    if linearisation is not None:
        if not isinstance(linearisation, Linearisation):
            raise RunError(f"ISW = 2 at an HB: the Hopf locus is generated from a symbolic Linearisation; "
                           f"{type(linearisation).__name__} {getattr(linearisation, 'name', '')!r} is compiled "
                           "only (give the Linearisation it was compiled from)")
        from .symbolic.eigensystem import complex_system
        return _GENERATED.get(linearisation, lambda: load_problem(complex_system(linearisation)))
    if problem.name not in HOPF_SYSTEMS:
        raise RunError(f"ISW = 2 at an HB of problem {problem.name!r}: a Hopf locus needs the problem's "
                       f"complex eigen-system: give its Linearisation (run(..., linearisation=L)); "
                       f"built-in problems with one: {', '.join(HOPF_SYSTEMS)} "
                       "(coathanger.problems.HOPF_SYSTEMS)")
    return load_problem(HOPF_SYSTEMS[problem.name])


def critical_pair(eigenvalues, tol=1e-6) -> complex:
    """The eigenvalue with Im > tol nearest the imaginary axis (an HB's crossing one).

    Parameters
    ----------
    eigenvalues : array_like, shape (k,)
        Complex; non-finite entries are ignored.
    tol : float, optional
        Smallest imaginary part of a complex eigenvalue.

    Returns
    -------
    complex

    Raises
    ------
    ValueError
        No complex eigenvalue among them.
    """
    lam = np.asarray(eigenvalues, complex)
    lam = lam[np.isfinite(lam) & (lam.imag > tol)]
    if lam.size == 0:
        raise ValueError("no complex eigenvalue among those computed")
    return complex(lam[np.argmin(np.abs(lam.real))])


def _slots(ext):
    """{parameter name: its 1-based slot} of the complex eigen-system."""
    return {name: k for k, name in ext.parnames.items()}


def _base_par(ext, sol):
    """The slots, and the system's parameter vector (npar,): the base's, zeros after."""
    slots = _slots(ext)
    nbase = slots["lam_r"] - 1
    par = np.zeros(ext.npar)
    par[:nbase] = np.asarray(sol.par, float)[:nbase]
    return slots, par


def measure(ext, sol, v) -> complex:
    """int w.v ds for an eigenfunction at a base solution.

    The complex system's last two integral conditions at nu = 0, with AUTO's
    quadrature on sol's mesh.

    Parameters
    ----------
    ext : coathanger.compile.CompiledProblem
        The complex eigen-system.
    sol : coathanger.results.Solution
        The base solution (``u`` of shape (nnodes, ndim)).
    v : ndarray, shape (nnodes, nlin)
        The eigenfunction at sol's nodes, complex.

    Returns
    -------
    complex

    Raises
    ------
    ValueError
        ndim + 2 nlin is not the system's dimension.
    """
    base = np.asarray(sol.u, float)
    n = base.shape[1]
    _, par = _base_par(ext, sol)
    u_ext = np.hstack([base, v.imag, v.real])
    if u_ext.shape[1] != ext.ndim:
        raise ValueError(f"{ext.name}: {u_ext.shape[1]} components from a base of {n} and "
                         f"an eigenfunction of {v.shape[1]}, expected {ext.ndim}")
    wv = np.array([ext.eval_icnd(row, par)[-2:] for row in u_ext])
    return complex(auto_integral(sol.t, wv, sol.ncol, 1), auto_integral(sol.t, wv, sol.ncol, 2))


def complex_start(ext, sol, lam, v, nu=NU) -> Solution:
    """A Solution of the complex system from a base solution and an eigenpair.

    The eigenfunction is scaled so that int w.v ds = nu.

    Parameters
    ----------
    ext : coathanger.compile.CompiledProblem
        The complex eigen-system.
    sol : coathanger.results.Solution
        The base solution (``u`` of shape (nnodes, ndim)).
    lam : complex
        The eigenvalue.
    v : array_like, shape (nnodes, nlin)
        Its eigenfunction at sol's nodes, complex.
    nu : complex, optional
        The measure.

    Returns
    -------
    coathanger.results.Solution
        ``u`` of shape (nnodes, ndim + 2 nlin): base, v_i, v_r.

    Raises
    ------
    ValueError
        The eigenfunction's measure vanishes (the weight misses it).
    """
    v = np.asarray(v, complex)
    m = measure(ext, sol, v)
    if abs(m) < 1e-12 * max(1.0, float(np.max(np.abs(v)))):
        raise ValueError(f"{ext.name}: the eigenfunction at lam = {lam:.10g} has measure "
                         f"{m:.3g}: the weight misses it")
    v = (complex(nu) / m) * v
    slots, par = _base_par(ext, sol)
    for name, val in (("lam_r", lam.real), ("lam_i", lam.imag), ("nu_r", complex(nu).real),
                      ("nu_i", complex(nu).imag)):
        par[slots[name] - 1] = val
    out = Solution(label=sol.label, ty=sol.ty, pt=sol.pt, branch=sol.branch, ntst=sol.ntst,
                   ncol=sol.ncol, t=np.asarray(sol.t, float),
                   u=np.hstack([np.asarray(sol.u, float), v.imag, v.real]), par=par,
                   unames=dict(enumerate(ext.unames, 1)), parnames=dict(ext.parnames))
    out.problem = ext
    out.max_label = getattr(sol, "max_label", None)
    return out


def _eigenpair(problem, start_sol, linearisation=None):
    """(lam, v): the HB's crossing eigenvalue and its eigenfunction, from the direct
    spectrum near the eigenvalue the run stored (or, for a solution read from a
    file, near the axis)."""
    from .spectral import spectrum

    def near(shift, count):
        return spectrum(start_sol, count=count, shift=shift, estimate=False, eigenfunctions=True,
                        linearisation=linearisation, problem=None if linearisation is not None else problem)
    if start_sol.eigenvalues is not None and np.any(np.isfinite(start_sol.eigenvalues)):
        lam0 = critical_pair(start_sol.eigenvalues)
        # beside the eigenvalue, not on it (a singular shift)
        spec = near(lam0 + 1e-3 * (1 + abs(lam0)), COUNT)
        k = int(np.argmin(np.abs(spec.eigenvalues - lam0)))
        if abs(spec.eigenvalues[k] - lam0) > 1e-6 * max(1.0, abs(lam0)):
            raise RunError(f"ISW = 2 at HB {start_sol.label}: the direct spectrum has no eigenvalue at the "
                           f"stored {lam0:.10g} (nearest {spec.eigenvalues[k]:.10g})")
    else:
        spec = near(0.5j, 2 * COUNT)
        lam0 = critical_pair(spec.eigenvalues)
        k = int(np.argmin(np.abs(spec.eigenvalues - lam0)))
    return complex(spec.eigenvalues[k]), np.asarray(spec.eigenfunctions[k], complex)


def hopf_locus(request):
    """The run of ``run(hb, ISW=2, ICP=[a, b])`` for a BVP: the Hopf point continued.

    In the complex eigen-system with lam_r = 0, ICP = [a, b, lam_i] (see the
    module's description).

    Parameters
    ----------
    request : coathanger.codim2.Request
        The base problem, the HB, the run's constants (ICP: exactly two
        parameters), the problem's linearisation when it is not built in, and
        the runner's problem loader.

    Returns
    -------
    coathanger.codim2.ExtendedRun
        Its solutions are the complex system's (base, v_i, v_r).

    Raises
    ------
    coathanger.errors.RunError
        Not an HB, ICP not two parameters, no eigen-system, or no complex
        crossing eigenvalue.
    """
    problem, start_sol, consts = request.problem, request.point, request.constants
    linearisation = request.linearisation
    if start_sol is None or start_sol.ty_name != "HB":
        raise RunError("ISW = 2 at an HB continues a Hopf point: restart from an HB (IRS = its label)")
    icp = list(consts["ICP"])
    if len(icp) != 2:
        raise RunError(f"ISW = 2 at an HB of a BVP continues the Hopf point in two parameters: "
                       f"ICP = {icp} must name exactly two")
    ext = hopf_system(problem, linearisation, load_problem=request.load_problem)
    lam, v = _eigenpair(problem, start_sol, linearisation)
    if lam.imag <= 0:
        raise RunError(f"ISW = 2 at HB {start_sol.label}: the crossing eigenvalue {lam} is not complex")
    start = complex_start(ext, start_sol, complex(0.0, lam.imag), v)
    slots = _slots(ext)
    c = consts.copy()
    for key in ("NDIM", "NBC", "NINT", "NPAR", "IRS", "THU", "U", "unames", "parnames"):
        if key in c:
            del c[key]
    c["ISW"], c["NEIG"] = 1, 0
    c["ICP"] = [int(i) for i in icp] + [slots["lam_i"]]
    return ExtendedRun(ext, start, c)
