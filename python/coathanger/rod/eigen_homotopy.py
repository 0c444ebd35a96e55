"""The rod's eigenvalues by the paper's 3-step homotopy (Section 5.3).

The extended systems are the built-in problems ``rod_eig30`` (18 + 12: the
imaginary part of the eigenfunction, lam = i lam_i) and ``rod_eig42``
(18 + 12 + 12), generated from :func:`coathanger.rod.linearisation.linearisation`
by :mod:`coathanger.symbolic.eigensystem` (:mod:`coathanger.problems.rod_eigen`:
the measures' weight).

* :func:`unperturbed_branch_points`: step 1 at T = gamma = omega = B = 0.
* :func:`eigenpairs`: steps 1-3 at any solution of ``rod`` whose spectrum is
  imaginary and whose lam-odd terms vanish (omega = damping = 0).
* :func:`trace_straight`: one eigenvalue followed in B along the straight rod.
"""

from __future__ import annotations

import math

from ..problems import rod_eigen
from ..stability.homotopy import EigenHomotopy, eigenvalue, zero_crossing

__all__ = ["rod_homotopy", "straight_solution", "write_auto07p", "AUTO_SCRIPT",
           "unperturbed_branch_points", "eigenpairs", "trace_straight", "eigenvalue",
           "zero_crossing"]

#: discretisation of the homotopy runs on the rod (the unperturbed spectrum to
#: 1e-10: tests/test_eigen_homotopy.py)
ROD_CONSTANTS = {"NTST": 24, "NCOL": 6}


def _lin():
    return rod_eigen.linearisation()


def imaginary_model():
    """The 30-dimensional system, the built-in ``rod_eig30``: the rod and the imaginary part of an eigenfunction.

    Returns
    -------
    Model
        18 + 12 states (lam = i lam_i).
    """
    return rod_eigen.model30()


def complex_model():
    """The 42-dimensional system, the built-in ``rod_eig42``: the rod and both parts of an eigenfunction.

    Returns
    -------
    Model
        18 + 12 + 12 states (lam = lam_r + i lam_i).
    """
    return rod_eigen.model42()


def rod_homotopy(constants=None) -> EigenHomotopy:
    """The eigenvalue homotopy on the built-in rod_eig30 and rod_eig42.

    Parameters
    ----------
    constants : mapping, optional
        Engine constants overriding :data:`ROD_CONSTANTS` and the homotopy's
        defaults.

    Returns
    -------
    EigenHomotopy
        The homotopy of the rod's linearisation.
    """
    return EigenHomotopy(_lin(), imaginary="rod_eig30", complex_="rod_eig42",
                         constants={**ROD_CONSTANTS, **(constants or {})})


def straight_solution(h, **params):
    """The straight rod (exact) at given parameters, as a base Solution.

    Parameters
    ----------
    h : EigenHomotopy
        The homotopy (its base model and mesh are used).
    **params
        The rod's parameters by name (ENDBC is 0 unless given).

    Returns
    -------
    Solution
        The base model's starting solution, the straight rod.
    """
    par = {"ENDBC": 0.0, **params}
    return h.base_start(par=par)


def unperturbed_branch_points(lam_i_max=150.0, *, constants=None, P=1e-3, R=1.0,
                              Gamma=1.0 / 1.3):
    """Step 1 at T = gamma = omega = B = 0.

    Parameters
    ----------
    lam_i_max : float, optional
        The end of the lam_i interval.
    constants : mapping, optional
        Engine constants.
    P, R, Gamma : float, optional
        The rod's parameters.

    Returns
    -------
    h : EigenHomotopy
        The homotopy.
    diagram : BifurcationDiagram
        The run of step 1.
    bps : list of Solution
        Its BP solutions (the eigenvalues i lam_i).

    Raises
    ------
    HomotopyError
        If step 1 fails.
    """
    h = rod_homotopy(constants)
    base = straight_solution(h, P=P, R=R, Gamma=Gamma)
    d, bps = h.branch_points(base, lam_i_max)
    return h, d, bps


def eigenpairs(h, base_sol, lam_i_max, count=None, nu=1.0):
    """Steps 1-3 at a base solution.

    Parameters
    ----------
    h : EigenHomotopy
        The homotopy.
    base_sol : Solution
        A solution of ``rod`` whose spectrum is imaginary and whose lam-odd
        terms vanish (omega = damping = 0).
    lam_i_max : float
        The end of the lam_i interval of step 1.
    count : int, optional
        How many BPs (default all).
    nu : float, optional
        The eigenfunction's scale.

    Returns
    -------
    list of tuple of Solution
        (BP, step-2 solution, step-3 solution) per eigenvalue.

    Raises
    ------
    HomotopyError
        If a step fails.
    """
    return h.eigenpairs(base_sol, lam_i_max, count=count, nu=nu)


def trace_straight(h, sol_c, B_stop, *, ds=None, dsmax=None, **kw):
    """Follow the eigenvalue of a complex-system solution in B along the straight rod.

    Parameters
    ----------
    h : EigenHomotopy
        The homotopy.
    sol_c : Solution
        A solution of the complex system on the straight rod.
    B_stop : float
        Where to stop.
    ds, dsmax : float, optional
        The first and largest step (default 1/50 and 1/10 of the distance).
    **kw
        Passed to :meth:`EigenHomotopy.trace
        <coathanger.stability.homotopy.EigenHomotopy.trace>`.

    Returns
    -------
    BifurcationDiagram
        The run.
    """
    B0 = float(sol_c.parameter("B"))
    span = B_stop - B0
    ds = ds or span / 50.0
    return h.trace(sol_c, "B", B_stop, ds=ds, dsmax=dsmax or abs(span) / 10.0, **kw)


def first_critical_B(n=1, R=1.0):
    """B = (n pi)^3 sqrt(R), where the n-th pair of the straight rod reaches 0 (Section 5.1).

    Parameters
    ----------
    n : int, optional
        The pair, >= 1.
    R : float, optional
        The rod's parameter R.

    Returns
    -------
    float
        That B.
    """
    return (n * math.pi) ** 3 * math.sqrt(R)


#: an AUTO-07p script running the same homotopy on the emitted files (lowest pair)
AUTO_SCRIPT = """\
# steps 1-3 and the trace in B of the rod's lowest pair, as coathanger runs them
r1 = run(e='rod_eig30', c='rod_eig30')                       # step 1: BPs in lam_i
bps = [s for s in r1() if s['TY name'] == 'BP']
print('BP lam_i', [s['lam_i'] for s in bps])
r2 = run(bps[0], ISW=-1, ISP=0, UZSTOP={'nu_i': [1.0, -1.0]}, DS=0.1, DSMAX=1e6)   # step 2
r3 = run(r2()[-1], e='rod_eig42', c='rod_eig42')               # step 3 (AUTO pads v_r = 0)
r4 = run(r3()[-1], ICP=['B', 'lam_r', 'lam_i'], UZSTOP={'B': [30.0]}, DS=0.6, DSMAX=3.0,
         ISP=0, NMX=400)                                        # trace along the straight rod
s = r4()[-1]
print('B', s['B'], 'lam', s['lam_r'], s['lam_i'])
"""


def write_auto07p(directory, *, ntst=ROD_CONSTANTS["NTST"], ncol=ROD_CONSTANTS["NCOL"]):
    """Write the equations of the built-in eigen-systems for AUTO-07p.

    rod_eig30.f90, c.rod_eig30 (step 1), rod_eig42.f90, c.rod_eig42 (step 3)
    and homotopy.auto (:data:`AUTO_SCRIPT`) are written; run them with
    ``auto-07p homotopy.auto`` (OMP_NUM_THREADS=1).

    Parameters
    ----------
    directory : str or os.PathLike
        Where to write them (made if needed).
    ntst, ncol : int, optional
        The mesh of the runs.

    Returns
    -------
    pathlib.Path
        The directory.
    """
    from pathlib import Path

    from ..problems import get_model
    from ..symbolic import auto07p_constants, generate_auto07p
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    common = {"NTST": ntst, "NCOL": ncol, "IAD": 0, "EPSL": 1e-12, "EPSU": 1e-12, "EPSS": 1e-10,
              "ITNW": 9, "NWTN": 3, "ILP": 0, "NMX": 2000}
    m30, m42 = get_model("rod_eig30"), get_model("rod_eig42")
    (d / "rod_eig30.f90").write_text(generate_auto07p(m30))
    (d / "c.rod_eig30").write_text(auto07p_constants(m30, {
        **common, "ICP": ["lam_i", "nu_i"], "ISP": 2, "DS": 0.5, "DSMAX": 3.0,
        "UZSTOP": {"lam_i": [150.0]}}))
    (d / "rod_eig42.f90").write_text(generate_auto07p(m42))
    (d / "c.rod_eig42").write_text(auto07p_constants(m42, {
        **common, "ICP": ["nu_r", "lam_r", "lam_i"], "ISP": 0, "DS": 0.1, "DSMAX": 1e6,
        "UZSTOP": {"nu_r": [1.0]}}))
    (d / "homotopy.auto").write_text(AUTO_SCRIPT)
    return d
