"""The paper's 3-step eigenvalue homotopy (Section 5.3) as engine runs.

Given a base solution (no eigenvalue with both lam_r and lam_i non-zero, and
the lam-odd terms of the linearisation zero there):

1. :meth:`EigenHomotopy.branch_points`: the imaginary system, v_i = 0, lam_i
   continued with nu_i free; the eigenvalues i lam_i are its BPs.
2. :meth:`EigenHomotopy.grow_imaginary`: switch at a BP; lam_i stays, nu_i
   grows to a target (the eigenfunction's scale).
3. :meth:`EigenHomotopy.grow_real`: the complex system from that point
   (v_r = 0), nu_i fixed, nu_r, lam_r, lam_i free; nu_r grows to a target.

Then :meth:`EigenHomotopy.trace`: nu_r, nu_i fixed, a system parameter, lam_r
and lam_i free: one eigenvalue followed in that parameter.  The problems are
the Models of :mod:`coathanger.symbolic.eigensystem` (or built-in names of
their generated modules).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..results import Solution
from ..runner import RunError, run
from ..symbolic.eigensystem import (complex_system, eigen_slots, imaginary_system,
                                    odd_terms_size, append_zero_columns)

__all__ = ["EigenHomotopy", "HomotopyError", "eigenvalue"]

#: engine constants of the homotopy runs (overridable per call)
DEFAULT_CONSTANTS = {"NTST": 20, "NCOL": 6, "IAD": 0, "EPSL": 1e-12, "EPSU": 1e-12,
                     "EPSS": 1e-10, "ITNW": 9, "NWTN": 3, "ILP": 0}


class HomotopyError(RunError):
    """A step of the homotopy did not give what it must (with the evidence)."""


def eigenvalue(sol) -> complex:
    """The eigenvalue lam_r + i lam_i a solution of either eigen-system carries.

    Parameters
    ----------
    sol : Solution
        A solution of the imaginary system (lam_r = 0 there) or the complex one.

    Returns
    -------
    complex
        lam_r + i lam_i, read from the parameters named 'lam_r' and 'lam_i'.
    """
    names = {v: k for k, v in sol.parnames.items()}
    lr = float(sol.par[names["lam_r"] - 1]) if "lam_r" in names else 0.0
    return complex(lr, float(sol.par[names["lam_i"] - 1]))


@dataclass
class Step:
    """What a step of the homotopy produced.

    Attributes
    ----------
    diagram : BifurcationDiagram
        The diagram of its run.
    solution : Solution
        The solution it hands on to the next step.
    """
    diagram: object
    solution: Solution


class EigenHomotopy:
    """Steps 1-3 of the eigenvalue homotopy, and tracing, for one linearisation.

    Parameters
    ----------
    lin : Linearisation
        The linearisation (:class:`~coathanger.symbolic.Linearisation`); its
        model is the base problem.
    weight : optional
        The measure weight (see :mod:`~coathanger.symbolic.eigensystem`).
    imaginary, complex_ : str or Model, optional
        The imaginary and complex systems to run (built-in names or Models);
        by default built from ``lin``.
    constants : mapping, optional
        Engine constants overriding :data:`DEFAULT_CONSTANTS` in every run.

    Attributes
    ----------
    base : Model
        The base model.
    nbase, nlin : int
        Its NDIM and the number of perturbation variables.
    slots : dict of str to int
        The parameter slots of lam_r, lam_i, nu_r and nu_i.
    imaginary, complex : str or Model
        The two systems.
    constants : dict
        The engine constants of the runs.
    """

    def __init__(self, lin, *, weight=None, imaginary=None, complex_=None, constants=None):
        self.lin = lin
        self.base = lin.model
        self.nbase, self.nlin = self.base.ndim, lin.nlin
        self.slots = eigen_slots(self.base)
        self.imaginary = imaginary if imaginary is not None else imaginary_system(lin, weight=weight)
        self.complex = complex_ if complex_ is not None else complex_system(lin, weight=weight)
        self.constants = {**DEFAULT_CONSTANTS, **(constants or {})}

    # ------------------------------------------------------------ helpers
    def _c(self, extra):
        return {**self.constants, **(extra or {})}

    def _solution(self, like, u, par, icp, names_from):
        from ..runner import problem as load
        prob = load(names_from)
        return Solution(label=0, ty=0, pt=0, branch=1, ntst=like.ntst, ncol=like.ncol,
                        t=like.t, u=u, par=par, icp=icp,
                        unames=dict(enumerate(prob.unames, 1)), parnames=dict(prob.parnames))

    def _par(self, par_base, **eig):
        par = np.zeros(self.base.npar + 4)
        par[:self.base.npar] = np.asarray(par_base, float)[:self.base.npar]
        for k, v in eig.items():
            par[self.slots[k] - 1] = v
        return par

    def odd_terms(self, base_sol) -> float:
        """The size of the lam-odd coefficients of the linearisation on a base solution.

        Parameters
        ----------
        base_sol : Solution
            A solution of the base problem (its first nbase components are used).

        Returns
        -------
        float
            Their size; 0 when step 1 applies (no damping or Coriolis terms).
        """
        return odd_terms_size(self.lin, base_sol.t, base_sol.u[:, :self.nbase], base_sol.par)

    # -------------------------------------------------------------- steps
    def branch_points(self, base_sol, lam_i_max, *, lam_i_min=0.0, ds=None, dsmax=None,
                      constants=None, odd_tol=1e-12):
        """Step 1: the BPs of the imaginary system in lam_i on [lam_i_min, lam_i_max].

        v_i = 0, lam_i continued with nu_i free: its branch points are the
        eigenvalues i lam_i.

        Parameters
        ----------
        base_sol : Solution
            A solution of the base problem (or anything with t, u, par, ntst,
            ncol).
        lam_i_max : float
            The end of the lam_i interval (RL1).
        lam_i_min : float, optional
            Its start.
        ds, dsmax : float, optional
            The first and largest step (default: 1/200 and 1/50 of the interval).
        constants : mapping, optional
            Engine constants overriding the homotopy's for this run.
        odd_tol : float, optional
            The largest size of the lam-odd terms accepted.

        Returns
        -------
        diagram : BifurcationDiagram
            The run.
        bps : list of Solution
            Its BP solutions, in order of lam_i.

        Raises
        ------
        HomotopyError
            If the lam-odd terms do not vanish on the base solution, or the run
            does not end normally.
        """
        odd = self.odd_terms(base_sol)
        if odd > odd_tol:
            raise HomotopyError(f"step 1 needs the lam-odd terms to vanish on the base solution "
                                f"(damping, Coriolis); their size there is {odd:.3g}")
        u = append_zero_columns(base_sol.u[:, :self.nbase], self.nlin)
        icp = [self.slots["lam_i"], self.slots["nu_i"]]
        start = self._solution(base_sol, u, self._par(base_sol.par, lam_i=lam_i_min), icp,
                               self.imaginary)
        span = lam_i_max - lam_i_min
        c = self._c(constants)
        d = run(start, problem=self.imaginary, ICP=icp, ISP=2, ISW=1, RL1=lam_i_max,
                DS=ds or span / 200.0, DSMAX=dsmax or span / 50.0, NMX=100000, **c)
        if d.status != 0:
            raise HomotopyError(f"step 1 (lam_i from {lam_i_min} to {lam_i_max}): {d.message}", d)
        return d, [s for s in d[0].solutions if s.ty_name == "BP"]

    def grow_imaginary(self, bp, *, nu=1.0, ds=None, constants=None):
        """Step 2: switch at a BP of step 1 and grow v_i until nu_i = +-nu.

        lam_i stays; the branch is a straight line (the problem is linear in v).

        Parameters
        ----------
        bp : Solution
            A BP solution of :meth:`branch_points`.
        nu : float, optional
            The target of |nu_i|, the eigenfunction's scale.
        ds : float, optional
            The first step (default nu / 10).
        constants : mapping, optional
            Engine constants overriding the homotopy's for this run.

        Returns
        -------
        Step
            The run and its UZ solution at nu_i = +-nu.

        Raises
        ------
        HomotopyError
            If the run does not end normally at a UZ point.
        """
        c = self._c(constants)
        # The branch is a straight line (the problem is linear in v): steps may grow
        # without bound; the arclength also counts every component of v, however
        # little of it the measure sees.
        d = run(bp, ISW=-1, UZSTOP={"nu_i": [nu, -nu]}, DS=ds or nu / 10.0, DSMAX=1e6 * nu,
                NMX=200, **c)
        last = d[0].solutions[-1] if d[0].solutions else None
        if d.status != 0 or last is None or last.ty_name != "UZ":
            raise HomotopyError(f"step 2 at lam_i = {bp.par[self.slots['lam_i'] - 1]:.10g}: "
                                f"the eigenfunction did not reach nu_i = +-{nu} "
                                f"({d.message or 'no UZ point'})", d)
        return Step(d, last)

    def grow_real(self, sol_i, *, nu=1.0, ds=None, constants=None):
        """Step 3: the complex system from a step-2 solution; nu_i fixed, nu_r grown to nu.

        v_r = 0 at the start; nu_r, lam_r and lam_i are free.

        Parameters
        ----------
        sol_i : Solution
            The solution of :meth:`grow_imaginary`.
        nu : float, optional
            The target of nu_r.
        ds : float, optional
            The first step (default nu / 10).
        constants : mapping, optional
            Engine constants overriding the homotopy's for this run.

        Returns
        -------
        Step
            The run and its UZ solution at nu_r = nu.

        Raises
        ------
        HomotopyError
            If the run does not end normally at a UZ point.
        """
        u = append_zero_columns(sol_i.u, self.nlin)
        icp = [self.slots["nu_r"], self.slots["lam_r"], self.slots["lam_i"]]
        start = self._solution(sol_i, u, np.asarray(sol_i.par, float), icp, self.complex)
        c = self._c(constants)
        d = run(start, problem=self.complex, ICP=icp, ISW=1, ISP=0, UZSTOP={"nu_r": [nu]},
                DS=ds or nu / 10.0, DSMAX=1e6 * nu, NMX=200, **c)
        last = d[0].solutions[-1] if d[0].solutions else None
        if d.status != 0 or last is None or last.ty_name != "UZ":
            raise HomotopyError(f"step 3: nu_r did not reach {nu} ({d.message or 'no UZ point'})", d)
        return Step(d, last)

    def trace(self, sol_c, parameter, stop, *, ds, dsmax=None, nmx=400, constants=None, **kw):
        """Follow an eigenvalue of a complex-system solution in a parameter.

        nu_r and nu_i are fixed; the parameter, lam_r and lam_i are free.

        Parameters
        ----------
        sol_c : Solution
            A solution of the complex system (from :meth:`grow_real` or a trace).
        parameter : str or int
            The system parameter to continue in.
        stop : float
            Where to stop: RL1 when ``ds > 0``, RL0 otherwise.
        ds : float
            The first step; its sign is the direction.
        dsmax : float, optional
            The largest step (default |ds|; DSMIN is 1e-6 of it).
        nmx : int, optional
            The largest number of steps.
        constants : mapping, optional
            Engine constants overriding the homotopy's for this run.
        **kw
            Further constants for :func:`coathanger.run`.

        Returns
        -------
        BifurcationDiagram
            The run (its status is not checked here).
        """
        icp = [parameter, "lam_r", "lam_i"]
        c = self._c(constants)
        stop_key = "RL1" if ds > 0 else "RL0"
        dsmax = dsmax or abs(ds)
        settings = {**c, "ISW": 1, "DS": ds, "DSMAX": dsmax, "DSMIN": 1e-6 * dsmax, "NMX": nmx,
                    stop_key: stop, **kw}
        return run(sol_c, problem=self.complex, ICP=icp, **settings)

    def eigenpairs(self, base_sol, lam_i_max, *, count=None, nu=1.0, constants=None, **kw):
        """Steps 1-3 for the first ``count`` BPs.

        Parameters
        ----------
        base_sol : Solution
            A solution of the base problem.
        lam_i_max : float
            The end of the lam_i interval of step 1.
        count : int, optional
            How many BPs (default all).
        nu : float, optional
            The eigenfunction's scale in steps 2 and 3.
        constants : mapping, optional
            Engine constants overriding the homotopy's for this run.
        **kw
            Further keywords for :meth:`branch_points`.

        Returns
        -------
        list of tuple of Solution
            (BP, step-2 solution, step-3 solution) per eigenvalue.

        Raises
        ------
        HomotopyError
            If a step fails.
        """
        _, bps = self.branch_points(base_sol, lam_i_max, constants=constants, **kw)
        out = []
        for bp in bps[:count]:
            s2 = self.grow_imaginary(bp, nu=nu, constants=constants)
            s3 = self.grow_real(s2.solution, nu=nu, constants=constants)
            out.append((bp, s2.solution, s3.solution))
        return out

    def base_start(self, par=None, ntst=None, ncol=None):
        """The base model's starting solution as a Solution, on a uniform mesh.

        Parameters
        ----------
        par : mapping, optional
            {name or slot: value} overriding the starting parameters.
        ntst, ncol : int, optional
            The mesh (default the homotopy's NTST and NCOL).

        Returns
        -------
        Solution
            The starting solution, ``ntst*ncol + 1`` nodes.
        """
        from ..engine import node_coordinates
        ntst = int(ntst or self.constants["NTST"])
        ncol = int(ncol or self.constants["NCOL"])
        t = node_coordinates(np.linspace(0, 1, ntst + 1), ncol)
        u, pv = self.base.starting_solution(t, par=par)
        return Solution(label=0, ty=0, pt=0, branch=1, ntst=ntst, ncol=ncol, t=t, u=u, par=pv,
                        unames=self.base.unames_dict, parnames=self.base.parnames)


def zero_crossing(h, sol_c, parameter, lam_i_values=(0.02, 0.01, 0.005), *, constants=None):
    """Where an imaginary pair reaches lam = 0 (and turns real).

    The value of ``parameter`` there comes from solutions pinned at small
    lam_i (lam_i the continuation parameter, ``parameter`` and lam_r free) and
    the polynomial in lam_i^2 through them (quadratic for three), evaluated at
    lam_i = 0. At lam = 0 itself the pair is a double eigenvalue and the
    imaginary and the real branch of the traced system cross there: a singular
    point, so it is not solved for directly.

    Parameters
    ----------
    h : EigenHomotopy
        The homotopy whose complex system is run.
    sol_c : Solution
        A complex-system solution on the pair's branch with lam_i above
        max(lam_i_values).
    parameter : str
        The system parameter's name.
    lam_i_values : sequence of float, optional
        The lam_i of the pinned solutions.
    constants : mapping, optional
        Engine constants for the run.

    Returns
    -------
    value : float
        The extrapolated value of ``parameter`` at lam_i = 0.
    rows : list of tuple of float
        (lam_i, value, lam_r) of the pinned solutions, lam_i decreasing.

    Raises
    ------
    HomotopyError
        If the run does not reach every lam_i value.
    """
    c = h._c({"ILP": 0, **(constants or {})})
    vals = sorted(lam_i_values, reverse=True)
    li0 = float(sol_c.par[h.slots["lam_i"] - 1])
    d = run(sol_c, problem=h.complex, ICP=["lam_i", parameter, "lam_r"], ISW=1, ISP=0,
            DS=-0.1 * (li0 - vals[0]), DSMAX=li0, DSMIN=1e-9 * li0,
            UZR={"lam_i": vals[:-1]}, UZSTOP={"lam_i": [vals[-1]]}, NMX=2000, **c)
    pins = [s for s in d[0].solutions if s.ty_name == "UZ"]
    if len(pins) != len(vals):
        raise HomotopyError(f"zero_crossing: reached {len(pins)} of the lam_i values {vals} "
                            f"({d.message})", d)
    k = {n: i for i, n in sol_c.parnames.items()}
    rows = [(s.par[k["lam_i"] - 1], s.par[k[parameter] - 1], s.par[k["lam_r"] - 1]) for s in pins]
    li, pv = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
    coef = np.polyfit(li ** 2, pv, len(rows) - 1)
    return float(np.polyval(coef, 0.0)), rows
