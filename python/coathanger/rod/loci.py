"""Loci of Hopf points on b1 in the (omega, B) plane (Section 6.2, Fig. 15).

A Hopf point on the whirling helix b1 is a solution of the built-in
``rod_eig42`` (the 18 rod states and the real and imaginary parts of an
eigenfunction, docs/eigen-homotopy.md) with lam_r = 0: the base helix at
(omega, B) has the eigenvalue i lam_i.  With lam_r fixed and both measures
nu_r, nu_i fixed (they fix the eigenfunction's complex scale) the system has
three free parameters, omega, B and lam_i, and its solutions form a curve: the
Hopf locus, continued by the engine (ICP = [omega, B, lam_i]).

The start is a Hopf point on b1 from the direct spectrum
(:func:`coathanger.spectrum`): the exact helix at (omega_H, B) and the
eigenfunction of the critical eigenvalue, scaled so that
int w.v ds = nu_r + i nu_i (w the weight of problems/rod_eigen.py), mapped
onto rod_eig42's v_i, v_r.

Each end of a locus is where the Hopf frequency lam_i reaches 0 and the pair
meets at lam = 0 (a double zero eigenvalue): at the primary pitchfork (b1's
amplitude -> 0, B -> B_1(omega), formula (B)) or, for larger omega, at a
Takens-Bogdanov point of b1, where b1 has a static zero eigenvalue (the same
for every gamma).  Such a point is singular for the extended system (there
the straight rod, on which the centring rows vanish identically, carries a
whole family of its solutions; at a double zero lam_i is a double root), so
it is not solved for: the engine locates points with lam_i pinned at
END_LAM_I = 0.2, 0.1, 0.05 (UZ events), steps over lam_i = 0 onto the mirror
image (lam_i < 0, the conjugate eigenvalue: the same Hopf point) and stops at
lam_i = -0.05; omega, B and theta^2 are extrapolated to lam_i = 0 in lam_i^2
(the locus is even in lam_i), as homotopy.zero_crossing does for a pair
reaching 0.  With gamma = 0 the locus is omega = 0 (:func:`undamped_locus`).
docs/loci.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..problems import rod as rod_model
from ..results import Solution
from . import exact
from . import linearisation as lin

__all__ = ["PROBLEM", "HopfLocus", "End", "hopf_locus", "hopf_loci", "undamped_locus", "b1_solution", "base_solution",
           "hopf_points_at_B", "extended_start", "helix_angle"]

#: the extended system the loci are continued in
PROBLEM = "rod_eig42"
#: discretisation of the base helix and the eigenfunction (docs/results.md's stability checks)
NTST, NCOL = 16, 6
#: engine constants of the locus runs
CONSTANTS = {"NTST": NTST, "NCOL": NCOL, "IAD": 0, "ISP": 0, "ILP": 0, "ISW": 1,
             "EPSL": 1e-11, "EPSU": 1e-11, "EPSS": 1e-8, "ITNW": 9, "NWTN": 3}
_ROD_NPAR = len(rod_model.PARNAMES)
#: the direct spectrum's shift: near b1's lowest pairs (3.7i, 5.8i at B = 35), not on them
SHIFT = 3j


def _par(**values):
    """Rod parameter vector (PARNAMES order) from the model's defaults and ``values``."""
    unknown = set(values) - set(rod_model.PARNAMES)
    if unknown:
        raise KeyError(f"unknown rod parameters {sorted(unknown)}; known: {rod_model.PARNAMES}")
    return np.array([float(values.get(k, rod_model.DEFAULTS[k])) for k in rod_model.PARNAMES])


def _solution(t, u, par, ntst, ncol, unames, parnames):
    return Solution(label=0, ty=0, pt=0, branch=1, ntst=ntst, ncol=ncol, t=t, u=u, par=par,
                    unames=dict(enumerate(unames, 1)), parnames=dict(parnames))


def b1_solution(omega, B=None, *, theta=None, gamma=0.0, linbc=lin.LINBC_AS_ENDBC,
                ntst=NTST, ncol=NCOL):
    """The exact b1 helix (R = 1, Appendix B) as a Solution of ``rod``.

    On a uniform mesh, with ENDBC = 1 (the centring statics).

    Parameters
    ----------
    omega : float
        Whirling speed.
    B : float, optional
        Load; give exactly one of B and ``theta``.
    theta : float, optional
        Helix angle.
    gamma : float, optional
        Damping, stored among the parameters.
    linbc : float, optional
        The linearisation's last end condition (LINBC; default the paper's
        (per:bc12), kappa1^t).
    ntst, ncol : int, optional
        Mesh intervals and collocation nodes per interval.

    Returns
    -------
    coathanger.results.Solution
        ``u`` of shape (ntst * ncol + 1, 18).

    Raises
    ------
    ValueError
        Neither or both of B and theta, or no helix there.
    """
    if (B is None) == (theta is None):
        raise ValueError("b1_solution: give exactly one of B and theta")
    h = (exact.helix_at_B(1, B, omega=omega) if theta is None
         else exact.helix(1, theta, omega=omega))
    par = _par(B=h.B, omega=omega, ENDBC=rod_model.ENDBC_CENTRE, damping=gamma, LINBC=linbc)
    return h.solution(par, ntst, ncol)


def base_solution(sol) -> Solution:
    """The rod Solution (18 states, the rod's parameters) under a rod_eig42 solution.

    Parameters
    ----------
    sol : coathanger.results.Solution
        A solution of ``rod_eig42``.

    Returns
    -------
    coathanger.results.Solution
    """
    n = len(rod_model.UNAMES)
    return _solution(sol.t, np.asarray(sol.u, float)[:, :n].copy(),
                     np.asarray(sol.par, float)[:_ROD_NPAR].copy(), sol.ntst, sol.ncol,
                     rod_model.UNAMES, enumerate(rod_model.PARNAMES, 1))


def helix_angle(sol) -> float:
    """theta of a b1 state: d33 = cos theta (the exact helices have it constant).

    Parameters
    ----------
    sol : coathanger.results.Solution
        A solution of ``rod`` or of an extended system over it (d33 at s = 0 is read).

    Returns
    -------
    float
    """
    d33 = float(np.asarray(sol.u)[0, rod_model.UNAMES.index("d33")])
    return math.acos(min(1.0, d33))


def _critical(lam, tol=1e-6):
    """The eigenvalue with Im > tol and the largest real part."""
    lam = np.asarray(lam)
    c = lam[lam.imag > tol]
    if c.size == 0:
        raise ValueError("no complex eigenvalue among those computed")
    return c[np.argmax(c.real)]


def rod_spectrum(sol, count, shift, eigenfunctions=False):
    """The direct spectrum of a rod solution nearest a shift (no rightmost estimate).

    Parameters
    ----------
    sol : coathanger.results.Solution
        A solution of the built-in ``rod``.
    count : int
        How many eigenvalues.
    shift : complex
        Their centre.
    eigenfunctions : bool, optional
        Return the eigenfunctions too.

    Returns
    -------
    coathanger.spectral.Spectrum
    """
    from ..spectral import spectrum
    return spectrum(sol, count=count, shift=shift, problem="rod", estimate=False,
                    eigenfunctions=eigenfunctions)


def _secant(f, x0, x1, tol=1e-12, maxit=40):
    f0, f1 = f(x0), f(x1)
    for _ in range(maxit):
        if f1 == f0:
            break
        x0, f0, x1 = x1, f1, x1 - f1 * (x1 - x0) / (f1 - f0)
        f1 = f(x1)
        if abs(x1 - x0) < tol * max(1.0, abs(x1)):
            return x1
    raise RuntimeError(f"Hopf point: the secant did not converge (last {x0}, {x1}, Re lam = {f1})")


def hopf_points_at_B(B, gamma, omegas, *, linbc=lin.LINBC_AS_ENDBC, count=6, shift=None,
                     ntst=NTST, ncol=NCOL):
    """Hopf points on b1 at load B over a grid of omega.

    The sign changes of the largest Re lam (of the ``count`` eigenvalues
    nearest ``shift`` with Im > 0) over the grid ``omegas``, each refined by a
    secant in omega. Grid points where b1 does not exist (B below B_1(omega))
    are skipped.

    Parameters
    ----------
    B : float
        Load.
    gamma : float
        Damping.
    omegas : array_like, shape (m,)
        The grid of omega, increasing.
    linbc : float, optional
        The linearisation's last end condition (LINBC; default the paper's
        (per:bc12), kappa1^t).
    count : int, optional
        Number of eigenvalues of each spectrum.
    shift : complex, optional
        The spectrum's shift (default :data:`SHIFT`).
    ntst, ncol : int, optional
        Mesh intervals and collocation nodes per interval.

    Returns
    -------
    list of (float, complex)
        (omega_H, lam) of each Hopf point.

    Raises
    ------
    RuntimeError
        A secant did not converge.
    """
    shift = SHIFT if shift is None else shift
    def re(w):
        s = b1_solution(w, B, gamma=gamma, linbc=linbc, ntst=ntst, ncol=ncol)
        return float(_critical(rod_spectrum(s, count, shift).eigenvalues).real)

    def re_or_nan(w):      # nan where b1 does not exist (B below B_1(omega))
        return re(w) if B > exact.branch_point(1, omega=w) else math.nan
    omegas = np.asarray(omegas, float)
    vals = [re_or_nan(w) for w in omegas]
    out = []
    for k in range(len(omegas) - 1):
        if vals[k] == 0.0 or vals[k] * vals[k + 1] < 0:
            w = _secant(re, omegas[k], omegas[k + 1])
            s = b1_solution(w, B, gamma=gamma, linbc=linbc, ntst=ntst, ncol=ncol)
            out.append((w, complex(_critical(rod_spectrum(s, count, shift).eigenvalues))))
    return out


def extended_start(sol, lam, v, nu=1.0 + 0.0j):
    """A rod_eig42 Solution from a rod Solution, an eigenvalue and its eigenfunction.

    The eigenfunction is scaled so that int w.v = nu (nu_r + i nu_i, the
    values the integral conditions fix; see
    :func:`coathanger.hopf_bvp.complex_start`).

    Parameters
    ----------
    sol : coathanger.results.Solution
        The base helix (problem ``rod``).
    lam : complex
        The eigenvalue.
    v : ndarray, shape (nnodes, 12)
        Its eigenfunction at sol's nodes.
    nu : complex, optional
        The scale.

    Returns
    -------
    coathanger.results.Solution
    """
    from ..hopf_bvp import complex_start
    from ..runner import problem
    return complex_start(problem(PROBLEM), sol, complex(lam), v, nu)


# ------------------------------------------------------------------ the locus
#: lam_i values at which the engine locates points (UZ, lam_i pinned) next to an end;
#: the end itself (lam_i = 0) is extrapolated from them in lam_i^2
END_LAM_I = (0.2, 0.1, 0.05)
#: the loci are followed up to this load at most (the undamped one, omega = 0, has no upper end)
B_MAX = 120.0
#: a run back at its start whose helix angle fell below this on the way passed the pitchfork
#: (theta = 0) and retraced on the mirrored helix
MIRROR_THETA = 0.1
#: an end with a helix angle below this is on the pitchfork (b1's amplitude -> 0)
PITCHFORK_THETA = 1e-2


@dataclass
class End:
    """An end of a Hopf locus: where the Hopf frequency lam_i reaches 0.

    There the pair meets at lam = 0 (a double zero eigenvalue), a singular point of the
    extended system: it is extrapolated from the engine's located points (UZ, lam_i
    pinned) at lam_i = END_LAM_I.

    Attributes
    ----------
    kind : str
        ``"pitchfork"`` (b1's amplitude -> 0, B -> B_1(omega)), ``"zero"`` (on b1
        away from the pitchfork: a Takens-Bogdanov point, where b1 has a static
        zero eigenvalue), ``"bound"`` (not an end: the run stopped at B = B_max),
        ``"closed"`` (not an end: the locus is a closed curve, back at its start,
        with lam_i away from 0; HopfLocus.ends is then empty) or ``"mirror"``
        (the pitchfork reached with lam_i != 0: the run passed theta = 0 onto the
        mirrored helix and came back; the end is the computed point of smallest
        theta, NOT located: B_1(omega) holds only to O(theta^2)).
    omega, B : float
        The end.
    B1 : float
        Formula (B) at omega.
    theta : float
        The helix angle there (extrapolated).
    pins : list of (float, float, float, float)
        (lam_i, omega, B, theta) of the located points.
    mirror_gap : float
        Largest difference in omega or B between the located point at
        -min(END_LAM_I) and that at +min(END_LAM_I) (0 up to the solver's accuracy).
    """
    kind: str
    omega: float
    B: float
    B1: float                      # formula (B) at omega
    theta: float = 0.0             # the helix angle there (extrapolated)
    pins: list = field(default_factory=list)
    mirror_gap: float = 0.0        # |(omega, B) at -min(END_LAM_I) - at +min(END_LAM_I)|

    @property
    def rel_B_error(self) -> float:
        """|B - B_1(omega)| / B_1(omega) (meaningful for a pitchfork end)."""
        return abs(self.B - self.B1) / abs(self.B1)


@dataclass
class HopfLocus:
    """A Hopf locus on b1 in (omega, B).

    Attributes
    ----------
    gamma : float
        Damping.
    linbc : float
        The linearisation's last end condition.
    omega, B, lam_i, theta : ndarray, shape (npoints,)
        The points, ordered along the curve from one end to the other.
    ends : list of End
        The two ends (empty for a closed curve).
    start : (float, float, complex)
        (omega_H, B, lam) of the direct spectrum's Hopf point it was started from.
    solutions : list of coathanger.results.Solution
        The engine's solutions (rod_eig42), in the order of the points.
    seconds : float
        Time taken.
    points : int
        Continuation steps taken (both directions).
    """
    gamma: float
    linbc: float
    omega: np.ndarray
    B: np.ndarray
    lam_i: np.ndarray
    theta: np.ndarray
    ends: list
    start: tuple                   # (omega_H, B, lam) of the direct spectrum
    solutions: list
    seconds: float = 0.0
    points: int = 0                # continuation steps taken (both directions)


def _p(sol, name):
    return float(sol.parameter(name))


def _end(pins, mirror):
    """The end next to the located points ``pins`` (lam_i = END_LAM_I > 0): omega, B and
    theta^2 extrapolated to lam_i = 0 in lam_i^2 (the locus is even in lam_i: -lam_i is the
    conjugate eigenvalue, the same Hopf point).  ``mirror``: the located point at
    lam_i = -min(END_LAM_I) past the end (its omega, B must equal the pin at +min)."""
    rows = sorted(((_p(s, "lam_i"), _p(s, "omega"), _p(s, "B"), helix_angle(s)) for s in pins),
                  reverse=True)
    li2 = np.array([r[0] for r in rows]) ** 2
    fit = lambda y: float(np.polyval(np.polyfit(li2, y, len(rows) - 1), 0.0))  # noqa: E731
    om, B = fit([r[1] for r in rows]), fit([r[2] for r in rows])
    th2 = fit([r[3] ** 2 for r in rows])
    kind = "pitchfork" if th2 < PITCHFORK_THETA ** 2 else "zero"
    gap = max(abs(_p(mirror, "omega") - rows[-1][1]), abs(_p(mirror, "B") - rows[-1][2]))
    return End(kind, om, B, exact.branch_point(1, omega=om), theta=math.sqrt(max(th2, 0.0)),
               pins=rows, mirror_gap=gap)


def _direction(start, ds, dsmax, nmx, constants, end_lam_i, B_max, B_marks=(35.0,)):
    """One run of the locus from ``start`` until lam_i has passed 0 or B reaches ``B_max``:
    (solutions with lam_i > 0, end, steps)."""
    from ..runner import run
    c = {**CONSTANTS, "EPSL": 1e-9, "EPSU": 1e-9, **(constants or {})}
    last = -min(end_lam_i)
    # lam_i = 0 (a double zero eigenvalue) is a singular point of the extended system, not
    # solved for: the run steps over it onto the mirror image (lam_i < 0) and stops at `last`
    d = run(start, problem=PROBLEM, ICP=["omega", "B", "lam_i"], DS=ds, DSMAX=dsmax,
            DSMIN=1e-6, NMX=nmx, NPR=1, UZR={"lam_i": list(end_lam_i), "B": sorted(set(B_marks))},
            UZSTOP={"lam_i": [last], "B": [B_max]}, **c)
    sols = list(d[0].solutions)
    stop = sols[-1] if sols else None
    w0, B0 = _p(start, "omega"), _p(start, "B")
    back = [k for k, s in enumerate(sols) if k > 0 and s.ty_name == "UZ"
            and abs(_p(s, "B") - B0) < 1e-9 and abs(_p(s, "omega") - w0) < 1e-6]
    if back:
        keep = sols[:back[0] + 1]
        th = np.array([helix_angle(s) for s in keep])
        k = int(np.argmin(th))
        if 0 < k < len(keep) - 1 and th[k] < MIRROR_THETA:
            # back along the same (omega, B, lam_i): the run passed theta = 0 (the pitchfork,
            # here with lam_i != 0) onto the mirrored helix and retraced; the end is near
            # keep[k], not located (its theta is reported)
            s = keep[k]
            return keep[:k + 1], End("mirror", _p(s, "omega"), _p(s, "B"),
                                     exact.branch_point(1, omega=_p(s, "omega")), theta=th[k]), len(keep)
        # a closed curve (lam_i stays away from 0): one revolution
        return keep, End("closed", w0, B0, exact.branch_point(1, omega=w0)), len(keep)
    if stop is None or stop.ty_name != "UZ":
        raise RuntimeError(f"Hopf locus: the run did not reach lam_i = 0 ({d.message or 'NMX'}; "
                           f"last point omega = {_p(stop, 'omega') if stop else '?'})")
    if abs(_p(stop, "B") - B_max) < 1e-9:
        end = End("bound", _p(stop, "omega"), B_max, exact.branch_point(1, omega=_p(stop, "omega")),
                  theta=helix_angle(stop))
        return sols, end, len(d[0].pt)
    pins = [s for s in sols if s.ty_name == "UZ" and any(abs(_p(s, "lam_i") - v) < 1e-12
                                                         for v in end_lam_i)]
    # the pins next to this end: the last located at each value
    near = {}
    for s in pins:
        near[round(_p(s, "lam_i"), 12)] = s
    if len(near) != len(end_lam_i):
        raise RuntimeError(f"Hopf locus: located {len(near)} of the lam_i values {end_lam_i} "
                           "before the end")
    return [s for s in sols if _p(s, "lam_i") > 0], _end(list(near.values()), stop), len(d[0].pt)


def undamped_locus(B_values, *, linbc=lin.LINBC_AS_ENDBC, delta=1e-4):
    """gamma = 0: the Hopf locus is omega = 0 (for B > B_1(0) = pi^3, where b1 exists).

    With gamma = 0 the equations are invariant under t -> -t, omega -> -omega, so the
    spectrum at -omega is minus that at omega: at omega = 0 every pair is imaginary and,
    for (per:bc12), Re lam of each pair is odd in omega and crosses 0 there
    transversally.  (rod_eig42's Newton does not converge on omega = 0 with gamma = 0,
    docs/loci.md, so this locus is checked by the direct spectrum, not continued.)  For
    each B: the lowest pair at omega = 0 and at +-delta.

    Parameters
    ----------
    B_values : iterable of float, length m
        Loads above pi^3.
    linbc : float, optional
        The linearisation's last end condition (LINBC; default the paper's
        (per:bc12), kappa1^t).
    delta : float, optional
        Step in omega of the central difference.

    Returns
    -------
    dict of ndarray, each of shape (m,)
        ``B``, ``lam_i`` (at omega = 0), ``re0`` (Re lam there), ``slope``
        (dRe lam/d omega, central).
    """
    rows = []
    for B in B_values:
        lam0 = rod_spectrum(b1_solution(0.0, B, linbc=linbc), 6, SHIFT).eigenvalues
        lam0 = lam0[lam0.imag > 1e-6]
        l0 = lam0[np.argmin(lam0.imag)]

        def near(w):
            lam = rod_spectrum(b1_solution(w, B, linbc=linbc), 6, SHIFT).eigenvalues
            return lam[np.argmin(np.abs(lam - l0))]
        rows.append((B, l0.imag, l0.real, (near(delta).real - near(-delta).real) / (2 * delta)))
    a = np.array(rows)
    return {"B": a[:, 0], "lam_i": a[:, 1], "re0": a[:, 2], "slope": a[:, 3]}


def hopf_locus(gamma, linbc=lin.LINBC_AS_ENDBC, *, B_start=35.0, omegas=None, start=None,
               ds=0.2, dsmax=3.0, nmx=150, end_lam_i=END_LAM_I, B_max=B_MAX, B_marks=(35.0,),
               constants=None):
    """The Hopf locus on b1 through the Hopf point at load ``B_start``, in (omega, B).

    The start is the first Hopf point of :func:`hopf_points_at_B` over
    ``omegas``, or ``start`` given. The locus is continued in both directions
    on rod_eig42 (ICP = [omega, B, lam_i], lam_r = 0, nu_r + i nu_i = 1) until
    lam_i reaches 0 at each end (:class:`End`) or B_max, or, on a closed curve,
    until it is back at the start; with UZ points at the loads ``B_marks``, 35
    and ``B_start``.

    Parameters
    ----------
    gamma : float
        Damping, > 0.
    linbc : float, optional
        The linearisation's last end condition (default the paper's (per:bc12),
        kappa1^t; :data:`~coathanger.rod.linearisation.LINBC_CENTRE_M1`: the
        centring row in M1^t, which reproduces the paper's omega ~ 1.75).
    B_start : float, optional
        Load of the start.
    omegas : array_like, shape (m,), optional
        Grid searched for the start (default 80 points in [0.05, 4]).
    start : (float, complex), optional
        (omega_H, lam) of the start, instead of a search.
    ds, dsmax : float, optional
        First and largest step.
    nmx : int, optional
        Largest number of steps in each direction.
    end_lam_i : tuple of float, optional
        lam_i of the located points next to an end (see :data:`END_LAM_I`).
    B_max : float, optional
        Largest load followed.
    B_marks : tuple of float, optional
        Loads with UZ points.
    constants : dict, optional
        AUTO constants over :data:`CONSTANTS`.

    Returns
    -------
    HopfLocus

    Raises
    ------
    ValueError
        gamma <= 0 (the locus is then omega = 0: :func:`undamped_locus`).
    RuntimeError
        No Hopf point at B_start, the start's eigenvalue not in its spectrum,
        or a run that neither reached lam_i = 0 nor B_max.
    """
    import time
    t0 = time.perf_counter()
    if gamma <= 0:
        raise ValueError(f"hopf_locus: gamma = {gamma}: the continuation needs damping > 0; "
                         "with gamma = 0 the locus is omega = 0 (undamped_locus, docs/loci.md)")
    if start is None:
        grid = np.linspace(0.05, 4.0, 80) if omegas is None else omegas
        found = hopf_points_at_B(B_start, gamma, grid, linbc=linbc)
        if not found:
            raise RuntimeError(f"hopf_locus: no Hopf point on b1 at B = {B_start}, gamma = {gamma} "
                               f"for omega in [{min(grid)}, {max(grid)}]")
        start = found[0]
    w, lam = start
    base = b1_solution(w, B_start, gamma=gamma, linbc=linbc)
    spec = rod_spectrum(base, 6, SHIFT, eigenfunctions=True)
    k = int(np.argmin(np.abs(spec.eigenvalues - lam)))
    if abs(spec.eigenvalues[k] - lam) > 1e-8 * max(1.0, abs(lam)):
        raise RuntimeError(f"hopf_locus: the eigenvalue {lam} is not in the spectrum at the start")
    st = extended_start(base, spec.eigenvalues[k], spec.eigenfunctions[k])
    marks = tuple(B_marks) + (35.0, B_start)
    up, end_up, n_up = _direction(st, ds, dsmax, nmx, constants, end_lam_i, B_max, marks)
    if end_up.kind == "closed":
        sols, ends, n_down = up, [], 0
    else:
        down, end_down, n_down = _direction(st, -ds, dsmax, nmx, constants, end_lam_i, B_max, marks)
        sols = down[::-1] + up[1:]
        ends = [end_down, end_up]
    arr = lambda f: np.array([f(s) for s in sols])  # noqa: E731
    return HopfLocus(gamma=float(gamma), linbc=float(linbc), omega=arr(lambda s: _p(s, "omega")),
                     B=arr(lambda s: _p(s, "B")), lam_i=arr(lambda s: _p(s, "lam_i")),
                     theta=arr(helix_angle), ends=ends, start=(w, B_start, lam), solutions=sols,
                     seconds=time.perf_counter() - t0, points=n_up + n_down)


#: loads and omega grid on which fig15 looks for Hopf points of b1 to start loci from
SCAN_B = (35.0, 31.5)
SCAN_OMEGA = tuple(np.round(np.linspace(-3.0, 4.0, 36), 6))


def hopf_loci(gamma, linbc=lin.LINBC_AS_ENDBC, *, scan_B=SCAN_B, omegas=SCAN_OMEGA, **kw):
    """Every Hopf locus through a Hopf point found on b1 at the loads ``scan_B``.

    A start already on a traced locus (a UZ point of it at that load within
    1e-6 in omega) is not traced again.

    Parameters
    ----------
    gamma : float
        Damping, > 0.
    linbc : float, optional
        The linearisation's last end condition (LINBC; default the paper's
        (per:bc12), kappa1^t).
    scan_B : tuple of float, optional
        Loads searched.
    omegas : array_like, shape (m,), optional
        Grid of omega searched (:func:`hopf_points_at_B`).
    **kw
        Keywords of :func:`hopf_locus`.

    Returns
    -------
    list of HopfLocus
    """
    out = []
    for B in scan_B:
        for w, lam in hopf_points_at_B(B, gamma, omegas, linbc=linbc):
            seen = any(s.ty_name == "UZ" and abs(_p(s, "B") - B) < 1e-9
                       and abs(_p(s, "omega") - w) < 1e-6 for L in out for s in L.solutions)
            if not seen:
                out.append(hopf_locus(gamma, linbc, B_start=B, start=(w, lam), B_marks=scan_B, **kw))
    return out
