#!/usr/bin/env python3
"""Work against precision for the rod's Fig. 4 diagram: coathanger, AUTO-07p, SciPy.

The computation is the Fig. 4 scene's (coathanger.scenes.fig04) -- the straight rod from
B = 0 with its six branch points (ENDBC = 0: y(1) = 0, ISP = 2, STOP BP6),
then at each BP a switch (ISW = -1, 3 steps, DS = DSMAX = 0.05) and a restart
with the centring condition (PAR(8) = ENDBC = 1) up to the B where the exact
helix has r = 0.99/(n pi) -- with the discretisation varied over NTST x NCOL.
All other constants are coathanger.rod.driver's (EPSL = EPSU = 1e-10,
EPSS = 1e-8, IAD = 0, ITNW = 9, NWTN = 1, the helical branches' THL/THU
weights and DSMAX = 0.2, the straight branch's DS = 1, DSMAX = 150).

Errors, against Appendix B (coathanger.rod.exact):

* r error: max over b1..b6 and over every point of the centred part of b_n
  of | |r(B)| - exact.radius(n, B) |, r = hypot(x(0), y(0));
* BP error: max over the six BPs of |B_n / (n pi)^3 - 1| (a BP not found
  counts as "missing", and the row is marked).

Side by side:

(a) Debian's AUTO-07p 0.9.2 on the *same equations* (emitted from
    coathanger.problems.get_model('rod') by coathanger.symbolic.auto07p;
    the only addition is a PVLS that stores x(0), y(0) in PAR(11), PAR(12),
    printed in the b-file as monitored parameters ICP = [1, 11, 12]) with the
    same constants and the same straight-branch / switch / restart strategy.
    Timed: AUTO's run() calls only (compile excluded). AUTO's b-file prints
    11 significant digits, which floors its measurable errors near 1e-11
    relative. The first row of each AUTO restart is the pinned (y(1) = 0)
    starting point, printed unconverged for the new condition, and is left
    out of AUTO's r error (coathanger's restart corrects it first).
(b) SciPy's solve_bvp, natural-parameter continuation along b1 only:
    100 equal steps in B from f0 * BP1 to the b1 stop value, each solve
    started from the previous solution (interpolated onto a uniform mesh of
    41 nodes: "fresh"; or its own, ever-growing mesh: "carry"), the first
    from the exact helix at the first B; equations
    coathanger.rod.numeric.rhs / boundary_residual(ENDBC=1) (the model lambdified), finite-
    difference Jacobians. f0 = 1.001 ("just above BP1") and 1.05. A naive
    start (straight rod plus a small perturbation) is tried as well.

Timing (OMP_NUM_THREADS=1, best of --repeat, the two tools' repeats taking
turns, the load average printed per setting): coathanger "engine" = the sum
of RunStats.seconds (the Fortran engine calls), "wall" = the Python driver
calls; AUTO "engine" = the sum of AUTO's own "Total Time" lines (3 digits),
"wall" = the run() calls inside the AUTO script. Ratios compare engine with
engine and wall with wall.

    python benchmarks/rod_work_precision.py --quick
    python benchmarks/rod_work_precision.py --json out/rod_work_precision.json

A benchmark, not a test. The machine is shared: timings are noisy, hence
--repeat.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import math
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from coathanger.rod import driver, exact  # noqa: E402

PI = math.pi
NBP = 6
NTSTS = (5, 10, 20, 40, 80)
NCOLS = (2, 3, 4, 5, 6, 7)
QUICK_NTSTS = (10, 20)
QUICK_NCOLS = (4, 6)
SCIPY_TOLS = (1e-4, 1e-6, 1e-8)
KEEP = ("T", "omega", "chi", "P", "R", "Gamma")


# ---------------------------------------------------------------------------
# the common strategy (driver.py's numbers, spelled out for AUTO)
# ---------------------------------------------------------------------------

from _common import write_json  # noqa: E402

def b_max(nbp=NBP, R=1.0):
    """RL1 of the straight branch, as coathanger.rod.driver.straight_branch sets it.

    Parameters
    ----------
    nbp : int, optional
        The number of branch points wanted.
    R : float, optional
        The rod's R.

    Returns
    -------
    float
        1.08 (nbp pi)^3 sqrt(R) + 50.
    """
    return 1.08 * (nbp * PI) ** 3 * math.sqrt(R) + 50.0


def weights(n, Bn):
    """THL/THU of coathanger.rod.driver.helical_branch, by AUTO index (B = PAR(1); F = U(4..6), M = U(7..9)).

    Parameters
    ----------
    n : int
        The branch.
    Bn : float
        Its branch point's B.

    Returns
    -------
    thl : dict of int to float
        {1: 1/Bn^2}.
    thu : dict of int to float
        1/Bn^2 for the forces, 1/(n pi)^2 for the moments.
    """
    thl = {1: 1.0 / Bn ** 2}
    thu = {i: 1.0 / Bn ** 2 for i in (4, 5, 6)}
    thu.update({i: 1.0 / (n * PI) ** 2 for i in (7, 8, 9)})
    return thl, thu


def b_stop(n):
    """Where b_n is stopped: the B at which the exact helix has r = 0.99/(n pi).

    Parameters
    ----------
    n : int
        The branch.

    Returns
    -------
    float
        That B (the default rod).
    """
    return driver.stop_for_radius(n, 0.99, **{k: driver.DEFAULT_PARAMS[k] for k in KEEP})


def r_errors(n, B, r):
    """The radius errors along a branch, against the exact helices.

    Parameters
    ----------
    n : int
        The branch.
    B : array_like, shape (npts,)
        The loads.
    r : array_like, shape (npts,)
        The computed radii (their absolute values are compared).

    Returns
    -------
    ndarray, shape (npts,)
        | |r| - exact.radius(n, B) |.
    """
    ex = np.array([exact.radius(n, float(b)) for b in B])
    return np.abs(np.abs(np.asarray(r, float)) - ex)


def bp_rel_error(n, B):
    """The relative error of the n-th branch point, |B / (n pi)^3 - 1|.

    Parameters
    ----------
    n : int
        The branch point.
    B : float
        Its computed B.

    Returns
    -------
    float
        The error.
    """
    return abs(float(B) / (n * PI) ** 3 - 1.0)


def summarise(bps, rerr, steps, nbp=NBP, nbranch=None):
    """A row's common fields from the branch points and the per-branch radius errors.

    Parameters
    ----------
    bps : list of float
        The branch points found (may be fewer than nbp).
    rerr : list of float
        The largest radius error of each branch computed.
    steps : int or None
        The continuation steps.
    nbp : int, optional
        The branch points wanted.
    nbranch : int, optional
        The branches wanted (default nbp).

    Returns
    -------
    dict
        'bps', 'bp_err', 'r_err', 'nbp', 'steps', 'max_bp_err' and 'max_r_err'
        (None unless all nbp branch points were found and all nbranch branches
        computed, with finite errors).
    """
    nbranch = nbp if nbranch is None else nbranch
    bp_err = [bp_rel_error(n, b) for n, b in enumerate(bps, 1)]
    return {"bps": [float(b) for b in bps], "bp_err": bp_err, "r_err": rerr,
            "nbp": len(bps), "steps": steps,
            "max_bp_err": max(bp_err) if len(bps) == nbp else None,
            "max_r_err": max(rerr) if len(rerr) == nbranch and all(np.isfinite(rerr)) else None}


# ---------------------------------------------------------------------------
# coathanger
# ---------------------------------------------------------------------------

def coathanger_fig04(ntst, ncol, nbp=NBP, branches=None):
    """The Fig. 4 computation with coathanger at one NTST, NCOL.

    Parameters
    ----------
    ntst, ncol : int
        The mesh.
    nbp : int, optional
        The branch points (and branches) computed.
    branches : iterable of int, optional
        The branches to follow (default 1..nbp).

    Returns
    -------
    dict
        'tool', 'NTST', 'NCOL', 'engine' and 'wall' seconds, the straight
        branch's, 'branches' (per b_n: engine, wall, steps, points, end type, end
        B, r error), 'messages', and :func:`summarise`'s fields.
    """
    params = dict(driver.DEFAULT_PARAMS)
    consts = {**driver.DEFAULT_CONSTANTS, "NTST": ntst, "NCOL": ncol}
    keep = {k: params[k] for k in KEEP}
    branches = range(1, nbp + 1) if branches is None else branches
    t0 = time.perf_counter()
    messages = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        st = driver.straight_branch(params, dict(consts), nbp=nbp)
        eng, steps = st.diagram[0].stats.seconds, st.diagram[0].stats.steps
        bps = [float(bp.par[0]) for bp in st.branch_points]
        t_straight = time.perf_counter() - t0
        rerr, per = [], {}
        for n, bp in enumerate(st.branch_points, 1):
            if n not in branches:
                continue
            t1 = time.perf_counter()
            d = driver.helical_branch(bp, n, B_stop=driver.stop_for_radius(n, 0.99, **keep),
                                      constants=dict(consts))
            b = d[0]
            wall_n = time.perf_counter() - t1
            e = r_errors(n, b.par[:, 0], driver.radius(b))
            rerr.append(float(e.max()))
            eng += b.stats.seconds
            steps += b.stats.steps
            per[n] = {"engine": b.stats.seconds, "wall": wall_n, "steps": b.stats.steps,
                      "points": len(b), "end": b.ty_names[-1], "B_end": float(b.par[-1, 0]),
                      "r_err": float(e.max())}
            if b.ty_names[-1] != "EP" or abs(b.par[-1, 0] / b_stop(n) - 1) > 1e-6:
                messages.append(f"b{n} ended {b.ty_names[-1]} at B={b.par[-1, 0]:.6g}")
    wall = time.perf_counter() - t0
    messages += [str(w.message) for w in caught]
    if len(bps) < nbp:
        messages.append(f"straight branch found {len(bps)} of {nbp} BPs "
                        f"(stopped {st.diagram[0].ty_names[-1]} at B={st.diagram[0].par[-1, 0]:.6g})")
    row = {"tool": "coathanger", "NTST": ntst, "NCOL": ncol, "engine": eng, "wall": wall,
           "straight_engine": st.diagram[0].stats.seconds, "straight_wall": t_straight,
           "branches": per, "messages": messages}
    row.update(summarise(bps, rerr, steps, nbp, len(list(branches))))
    return row


def coathanger_demo_fig04():
    """The Fig. 4 scene's own compute() at its defaults, and its wall time.

    It imports ``fig04`` from demos/, where the scene no longer is (it is
    coathanger.scenes.fig04): the default run of :func:`main` fails there.

    Returns
    -------
    dict
        'tool', 'NTST', 'NCOL', 'wall', and :func:`summarise`'s fields.
    """
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "demos"))
    import fig04  # noqa: E402
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = fig04.compute({})
    wall = time.perf_counter() - t0
    rerr = [float(r_errors(b["n"], b["B"], b["r"]).max()) for b in res["branches"]]
    return {"tool": "demos/fig04.py compute()", "NTST": res["params"]["NTST"],
            "NCOL": res["params"]["NCOL"], "wall": wall, **summarise(res["branch_points"], rerr, None)}


# ---------------------------------------------------------------------------
# AUTO-07p
# ---------------------------------------------------------------------------

PVLS = """SUBROUTINE PVLS(NDIM, U, PAR)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: PAR(*)
  DOUBLE PRECISION, EXTERNAL :: GETP
  ! monitored only (ICP = [1, 11, 12]): x(0), y(0) for the helix radius
  PAR(11) = GETP('BV0', 1, U)
  PAR(12) = GETP('BV0', 2, U)
END SUBROUTINE PVLS"""


def auto_equations():
    """The rod's equations for AUTO-07p, as coathanger emits them, with a PVLS storing x(0), y(0) in PAR(11), PAR(12).

    Returns
    -------
    str
        The Fortran file.

    Raises
    ------
    RuntimeError
        If the emitted file has no empty PVLS stub to replace.
    """
    from coathanger.problems import get_model
    from coathanger.symbolic.auto07p import generate_auto07p
    src = generate_auto07p(get_model("rod"))
    stub = "SUBROUTINE PVLS\nEND SUBROUTINE PVLS"
    if stub not in src:
        raise RuntimeError("the emitted AUTO-07p file has no empty PVLS stub to replace")
    return src.replace(stub, PVLS)


def auto_constants(ntst, ncol):
    """AUTO-07p's constants of the straight branch at one mesh (coathanger.rod.driver's values).

    Parameters
    ----------
    ntst, ncol : int
        The mesh.

    Returns
    -------
    str
        The constants file c.rod, with the names of PAR(11) and PAR(12).
    """
    from coathanger.problems import get_model
    from coathanger.symbolic.auto07p import auto07p_constants
    c = driver.DEFAULT_CONSTANTS
    text = auto07p_constants(get_model("rod"), {
        "NPAR": 12, "ICP": [1, 11, 12], "NTST": ntst, "NCOL": ncol, "IAD": c["IAD"],
        "EPSL": c["EPSL"], "EPSU": c["EPSU"], "EPSS": c["EPSS"], "ITNW": c["ITNW"],
        "NWTN": c["NWTN"], "ITMX": 9, "ISP": 2, "ILP": 0, "DS": 1.0, "DSMIN": 0.005,
        "DSMAX": 150.0, "NMX": 2000, "NPR": 0, "RL1": b_max(), "STOP": [f"BP{NBP}"],
        "PAR": {8: 0.0}})
    return text.replace("parnames = {", "parnames = {11: 'x0', 12: 'y0', ", 1)


AUTO_BODY = r'''
import math
NBP = {nbp}
BSTOP = {bstop!r}
BRANCHES = {branches!r}
PI = math.pi
info = {{"runs_named": [], "bps": [], "errors": []}}
def timed(name, *a, **kw):
    r = _timed(*a, **kw)
    info["runs_named"].append(name)
    return r
try:
    st = timed("straight", e="rod", c="rod")
    save(st, "straight")
    nfound = 0
    for n in range(1, NBP + 1):
        try:
            bp = st("BP%d" % n)
        except Exception:
            break
        nfound = n
        info["bps"].append(bp["B"])
    for n in range(1, nfound + 1):
        if n not in BRANCHES:
            continue
        try:
            bp = st("BP%d" % n)
            Bn = abs(bp["B"])
            thl = {{1: 1.0 / Bn ** 2}}
            thu = {{4: 1.0 / Bn ** 2, 5: 1.0 / Bn ** 2, 6: 1.0 / Bn ** 2,
                   7: 1.0 / (n * PI) ** 2, 8: 1.0 / (n * PI) ** 2, 9: 1.0 / (n * PI) ** 2}}
            lv = timed("leave%d" % n, bp, ISW=-1, DS=0.05, DSMAX=0.05, NMX=3, ISP=0, ILP=0,
                       THL=thl, THU=thu, STOP=[])
            s0 = lv(lv.getLabels()[-1])
            hb = timed("b%d" % n, s0, ISW=1, PAR={{8: 1.0}}, ICP=[1, 11, 12], RL1=BSTOP[n - 1],
                       DS=0.02, DSMAX=0.2, NMX=400, ISP=0, ILP=0, THL=thl, THU=thu, STOP=[])
            save(hb, "b%d" % n)
        except Exception as exc:
            info["errors"].append("b%d: %s: %s" % (n, type(exc).__name__, exc))
except Exception as exc:
    info["errors"].append("straight: %s: %s" % (type(exc).__name__, exc))
_emit(**info)
'''


class AutoRod:
    """A work directory with the rod's AUTO-07p executable built once.

    Parameters
    ----------
    workdir : str or os.PathLike, optional
        The directory (default a new temporary one).

    Attributes
    ----------
    dir : pathlib.Path
        The work directory.

    Raises
    ------
    AutoUnavailable
        If AUTO-07p is not available.
    """

    def __init__(self, workdir=None):
        import _auto07p
        self.auto = _auto07p
        ok, why = _auto07p.available()
        if not ok:
            raise _auto07p.AutoUnavailable(why)
        self.dir = Path(workdir or tempfile.mkdtemp(prefix="rod-wp-auto-"))
        _auto07p.prepare("rod", auto_equations(), auto_constants(20, 4), self.dir)
        # compile (AUTO's make rules) with a one-step run; not timed
        _auto07p.run_script(self.dir, 'run(e="rod", c="rod", NMX=1, STOP=[])\n_emit()')

    def fig04(self, ntst, ncol, nbp=NBP, branches=None):
        """The Fig. 4 computation with AUTO-07p at one NTST, NCOL (same strategy as coathanger's).

        Parameters
        ----------
        ntst, ncol : int
            The mesh.
        nbp : int, optional
            The branch points computed.
        branches : iterable of int, optional
            The branches to follow (default 1..nbp).

        Returns
        -------
        dict
            'tool', 'NTST', 'NCOL', 'engine' and 'wall' seconds, the straight
            branch's, 'branches' (per b_n: engine, wall, steps, points, end type, end
            B, r error), 'messages', and :func:`summarise`'s fields.
        """
        from coathanger.autofiles import read_b
        branches = list(range(1, nbp + 1) if branches is None else branches)
        for f in self.dir.glob("[bsd].*"):
            f.unlink()
        (self.dir / "c.rod").write_text(auto_constants(ntst, ncol))
        body = AUTO_BODY.format(nbp=nbp, bstop=[b_stop(n) for n in range(1, nbp + 1)],
                                branches=branches)
        data = self.auto.run_script(self.dir, body)
        names, walls, totals = data["runs_named"], data["runs"], data["total_times"]
        # one "Total Time" line per run() (AUTO prints it at the end of each run)
        engine = sum(totals) if len(totals) == len(walls) else float("nan")
        messages = list(data["errors"])
        if len(totals) != len(walls):
            messages.append(f"{len(totals)} 'Total Time' lines for {len(walls)} runs")
        bps = [float(b) for b in data["bps"]]
        st = read_b(self.dir / "b.straight")[0]
        steps = len(st) - 1
        rerr, per = [], {}
        for n in range(1, len(bps) + 1):
            if n not in branches:
                continue
            path = self.dir / f"b.b{n}"
            if not path.exists():
                rerr.append(float("nan"))
                continue
            b = read_b(path)[0]
            B, r = b["B"][1:], np.hypot(b["x0"], b["y0"])[1:]   # row 0: the unconverged restart point
            e = r_errors(n, B, r)
            rerr.append(float(e.max()))
            steps += len(b) - 1 + 3
            k = names.index(f"b{n}")
            per[n] = {"wall": walls[k] + walls[k - 1],
                      "engine": (totals[k] + totals[k - 1]) if len(totals) == len(walls) else None,
                      "points": len(b), "end": b.ty_names[-1], "B_end": float(b["B"][-1]),
                      "r_err": float(e.max())}
            if b.ty_names[-1] != "EP":
                messages.append(f"b{n} ended {b.ty_names[-1]} at B={b['B'][-1]:.6g}")
        if len(bps) < nbp:
            messages.append(f"straight branch found {len(bps)} of {nbp} BPs "
                            f"(ended {st.ty_names[-1]} at B={st.par[-1, 0]:.6g})")
        k = names.index("straight") if "straight" in names else None
        row = {"tool": "AUTO-07p", "NTST": ntst, "NCOL": ncol, "engine": engine, "wall": sum(walls),
               "straight_wall": walls[k] if k is not None else None,
               "straight_engine": totals[k] if k is not None and len(totals) == len(walls) else None,
               "branches": per, "messages": messages}
        row.update(summarise(bps, rerr, steps, nbp, len(branches)))
        return row


# ---------------------------------------------------------------------------
# SciPy solve_bvp along b1
# ---------------------------------------------------------------------------

def scipy_b1(tol, f0=1.05, npts=100, mesh="fresh", nodes=41, start="exact", max_nodes=20000):
    """Natural-parameter continuation of b1 with SciPy's solve_bvp.

    ``silent_jumps`` counts solves reported as converged (status 0) whose radius
    is off the exact b1 helix by more than half of it (the straight rod, or a
    straight rod translated along e2, which also satisfies the centring
    condition k1 y = 1 - d33^2 since both sides vanish).

    Parameters
    ----------
    tol : float
        solve_bvp's tolerance.
    f0 : float, optional
        The first load, f0 BP1.
    npts : int, optional
        The number of equal steps in B up to b1's stop.
    mesh : {'fresh', 'carry'}, optional
        Each solve starts on a uniform mesh of ``nodes`` nodes ('fresh') or on
        the previous solve's own mesh ('carry').
    nodes : int, optional
        The uniform mesh's nodes.
    start : {'exact', 'straight', 'random'}, optional
        The first guess: the exact helix, the straight rod with y bumped by
        1e-2 cos(pi s), or the straight rod plus 1e-2 noise.
    max_nodes : int, optional
        solve_bvp's max_nodes.

    Returns
    -------
    dict
        The settings, 'seconds', 'max_r_err', 'failed', 'silent_jumps',
        'off_branch', 'nodes' (min and max), 'first_off', 'r_first', 'r_last'.

    Raises
    ------
    ValueError
        For an unknown ``start``.
    """
    from scipy.integrate import solve_bvp
    from coathanger.rod import numeric as eq
    bp1 = exact.branch_point(1)
    Bs = np.linspace(f0 * bp1, b_stop(1), npts)
    s0 = np.linspace(0.0, 1.0, nodes)
    if start == "exact":
        y = exact.helix_at_B(1, Bs[0]).state(s0)
    elif start == "straight":   # naive: straight rod, y bumped by 1e-2 cos(pi s)
        y = exact.straight_state(s0)
        y[1] += 1e-2 * np.cos(PI * s0)
    elif start == "random":     # naive: straight rod plus 1e-2 noise in every component
        y = exact.straight_state(s0) + 1e-2 * np.random.default_rng(0).standard_normal((18, nodes))
    else:
        raise ValueError(start)
    s = s0
    errs, status, nn, rs = [], [], [], []
    t0 = time.perf_counter()
    for B in Bs:
        sol = solve_bvp(lambda x, u, B=B: eq.rhs(u, B=B),
                        lambda a, b, B=B: eq.boundary_residual(a, b, B=B, ENDBC=1),
                        s, y, tol=tol, max_nodes=max_nodes)
        status.append(int(sol.status))
        nn.append(len(sol.x))
        r = math.hypot(sol.y[0, 0], sol.y[1, 0])
        rs.append(r)
        errs.append(abs(r - exact.radius(1, B)))
        if mesh == "fresh":
            s, y = s0, sol.sol(s0)
        else:
            s, y = sol.x, sol.y
    sec = time.perf_counter() - t0
    rex = np.array([exact.radius(1, B) for B in Bs])
    off = np.abs(np.array(rs) - rex) > 0.5 * rex
    st = np.array(status)
    return {"tool": "scipy solve_bvp", "tol": tol, "f0": f0, "B0": float(Bs[0]), "mesh": mesh,
            "start": start, "points": npts, "seconds": sec, "max_r_err": float(max(errs)),
            "failed": int((st != 0).sum()), "silent_jumps": int((off & (st == 0)).sum()),
            "off_branch": int(off.sum()), "nodes": [min(nn), max(nn)],
            "first_off": int(np.argmax(off)) if off.any() else None,
            "r_first": rs[0], "r_last": rs[-1]}


# ---------------------------------------------------------------------------
# tables
# ---------------------------------------------------------------------------

def pareto(rows, tkey, ekey):
    """The rows not dominated in (time, error).

    Parameters
    ----------
    rows : list of dict
        The rows.
    tkey, ekey : str
        The keys of the time and the error.

    Returns
    -------
    list of dict
        Sorted by time, the error strictly decreasing.
    """
    ok = [r for r in rows if r.get(ekey) is not None and np.isfinite(r.get(tkey, np.nan))]
    ok.sort(key=lambda r: (r[tkey], r[ekey]))
    front, best = [], math.inf
    for r in ok:
        if r[ekey] < best:
            front.append(r)
            best = r[ekey]
    return front


def cheapest_below(rows, tkey, ekey, level):
    """The fastest row whose error is at most ``level``.

    Parameters
    ----------
    rows : list of dict
        The rows.
    tkey, ekey : str
        The keys of the time and the error.
    level : float
        The error level.

    Returns
    -------
    dict or None
        The row, None when none reaches the level.
    """
    c = [r for r in rows if r.get(ekey) is not None and r[ekey] <= level and np.isfinite(r[tkey])]
    return min(c, key=lambda r: r[tkey]) if c else None


def fmt(x, spec=".2e"):
    """A number for the tables: '-' for None, 'nan' for a non-finite float.

    Parameters
    ----------
    x : float or None
        The number.
    spec : str, optional
        Its format.

    Returns
    -------
    str
        The text.
    """
    if x is None:
        return "-"
    if isinstance(x, float) and not np.isfinite(x):
        return "nan"
    return format(x, spec)


def print_table(rows, title):
    """Print rows of :func:`coathanger_fig04` or :meth:`AutoRod.fig04` under a title.

    Parameters
    ----------
    rows : list of dict
        The rows.
    title : str
        The title.
    """
    print(f"\n{title}")
    print(f"{'NTST':>4} {'NCOL':>4} {'engine s':>9} {'wall s':>8} {'r error':>9} {'BP error':>9} "
          f"{'steps':>5} {'BPs':>3}  notes")
    for r in rows:
        print(f"{r['NTST']:>4} {r['NCOL']:>4} {fmt(r['engine'], '9.3f')} {fmt(r['wall'], '8.3f')} "
              f"{fmt(r['max_r_err']):>9} {fmt(r['max_bp_err']):>9} {r['steps']:>5} {r['nbp']:>3}  "
              + "; ".join(r["messages"])[:120])


def best_of(fn, repeat, *a, **kw):
    """Run a row maker ``repeat`` times and keep the row of the fastest run (engine time), with all timings.

    Parameters
    ----------
    fn : callable
        Returns a row.
    repeat : int
        The number of runs (at least 1).
    *a, **kw
        Passed to ``fn``.

    Returns
    -------
    dict
        The fastest row, with 'engine_all', 'wall_all' and the least 'wall'.
    """
    return _best([fn(*a, **kw) for _ in range(max(1, repeat))])


def best_interleaved(runs, repeat):
    """Several row makers run ``repeat`` times each, taking turns, the best row of each kept.

    A B A B ...: on a shared machine both tools see the same load.

    Parameters
    ----------
    runs : list of tuple
        (fn, args, on_error): ``on_error(exc)`` gives the row of a run that
        raised (None: raise).
    repeat : int
        The number of rounds (at least 1).

    Returns
    -------
    list of dict
        The best row of each maker, as :func:`best_of` keeps it.
    """
    rows = [[] for _ in runs]
    for _ in range(max(1, repeat)):
        for k, (fn, args, on_error) in enumerate(runs):
            try:
                rows[k].append(fn(*args))
            except Exception as exc:
                if on_error is None:
                    raise
                rows[k].append(on_error(exc))
    return [_best(r) for r in rows]


def _best(rows):
    best = min(rows, key=lambda r: (r["engine"] if np.isfinite(r["engine"]) else r["wall"]))
    best = dict(best)
    best["engine_all"] = [r["engine"] for r in rows]
    best["wall_all"] = [r["wall"] for r in rows]
    best["wall"] = min(r["wall"] for r in rows)
    return best


def git_state():
    """HEAD and the files modified in the work tree (the engine is rebuilt from the work tree).

    Returns
    -------
    dict
        'head' and 'modified'; empty when git cannot be run.
    """
    import subprocess
    root = Path(__file__).resolve().parents[1]
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--short", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.split("\n")
        return {"head": head, "modified": [x.strip() for x in dirty if x.strip()]}
    except (OSError, subprocess.SubprocessError):
        return {}


def main(argv=None):
    """Run the comparison over the NTST x NCOL ladder and print the tables.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``): --quick, --ntst, --ncol,
        --repeat, --no-auto, --no-scipy, --json.

    Returns
    -------
    dict
        Every number (also written with --json).
    """
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true",
                   help=f"NTST {QUICK_NTSTS} x NCOL {QUICK_NCOLS}; SciPy tol 1e-4, 1e-6 only")
    p.add_argument("--ntst", type=int, nargs="*", help="override the NTST list")
    p.add_argument("--ncol", type=int, nargs="*", help="override the NCOL list")
    p.add_argument("--repeat", type=int, default=1, help="best of N for every timing (default 1)")
    p.add_argument("--no-auto", action="store_true")
    p.add_argument("--no-scipy", action="store_true")
    p.add_argument("--json", metavar="PATH", help="write every number to PATH")
    a = p.parse_args(argv)
    ntsts = a.ntst or (QUICK_NTSTS if a.quick else NTSTS)
    ncols = a.ncol or (QUICK_NCOLS if a.quick else NCOLS)
    out = {"ntst": list(ntsts), "ncol": list(ncols), "repeat": a.repeat, "git": git_state(),
           "constants": dict(driver.DEFAULT_CONSTANTS), "machine": os.uname().nodename,
           "cpus": os.cpu_count()}

    coathanger_fig04(10, 4, nbp=1)   # load the extension and problem once (not timed)

    auto = None
    if not a.no_auto:
        try:
            auto = AutoRod()
            out["auto_dir"] = str(auto.dir)
        except Exception as exc:   # AUTO not installed: say so, go on
            print(f"AUTO-07p skipped: {exc}")
            out["auto_skipped"] = str(exc)

    ch_rows, au_rows, loads = [], [], []
    for ntst in ntsts:
        for ncol in ncols:
            def auto_failed(exc, ntst=ntst, ncol=ncol):
                return {"tool": "AUTO-07p", "NTST": ntst, "NCOL": ncol, "engine": float("nan"),
                        "wall": float("nan"), "max_r_err": None, "max_bp_err": None,
                        "steps": 0, "nbp": 0, "messages": [f"failed: {exc}"[:300]]}
            runs = [(coathanger_fig04, (ntst, ncol), None)]
            if auto is not None:
                runs.append((auto.fig04, (ntst, ncol), auto_failed))
            load0 = os.getloadavg()[0]
            best = best_interleaved(runs, a.repeat)
            loads.append([load0, os.getloadavg()[0]])
            ch_rows.append(best[0])
            if auto is not None:
                au_rows.append(best[1])
            r = ch_rows[-1]
            print(f"  NTST={ntst:>3} NCOL={ncol}: coathanger {r['engine']:.2f} s r {fmt(r['max_r_err'])}"
                  + (f" | AUTO {au_rows[-1]['engine']:.2f} s r {fmt(au_rows[-1]['max_r_err'])}"
                     if auto is not None else "")
                  + f"  (load {loads[-1][0]:.1f} -> {loads[-1][1]:.1f})", flush=True)
    out["coathanger"] = ch_rows
    out["auto"] = au_rows
    out["load"] = loads

    flat = [x for pair in loads for x in pair]
    if flat:
        print(f"\nload average (1 min) over the table: {min(flat):.1f} .. {max(flat):.1f} on {os.cpu_count()} CPUs")
    print_table(ch_rows, "coathanger: whole fig04 (straight branch + 6 BPs + b1..b6)")
    if au_rows:
        print_table(au_rows, "AUTO-07p 0.9.2 (Debian), same equations, constants and strategy")

    print("\nPareto front (engine seconds vs max(r error, BP error)):")
    for rows in (ch_rows, au_rows):
        for r in rows:
            if r.get("max_r_err") is not None and r.get("max_bp_err") is not None:
                r["max_err"] = max(r["max_r_err"], r["max_bp_err"])
            else:
                r["max_err"] = None
    fronts = {}
    for name, rows in (("coathanger", ch_rows), ("AUTO-07p", au_rows)):
        if not rows:
            continue
        fr = pareto(rows, "engine", "max_err")
        fronts[name] = [(r["NTST"], r["NCOL"]) for r in fr]
        print(f"  {name}: " + ", ".join(f"({r['NTST']},{r['NCOL']}) {r['engine']:.2f}s {r['max_err']:.1e}"
                                        for r in fr))
    out["pareto"] = fronts

    ratios = {}
    if au_rows:
        print("\nAUTO / coathanger at the same (NTST, NCOL) (engine, wall):")
        same = []
        for c, u in zip(ch_rows, au_rows):
            if np.isfinite(u.get("engine", np.nan)) and c["max_err"] is not None:
                same.append({"NTST": c["NTST"], "NCOL": c["NCOL"], "engine": u["engine"] / c["engine"],
                             "wall": u["wall"] / c["wall"], "err_ch": c["max_err"], "err_auto": u["max_err"]})
                print(f"  ({c['NTST']:>2},{c['NCOL']}) engine {same[-1]['engine']:.2f}  wall "
                      f"{same[-1]['wall']:.2f}   errors {fmt(c['max_err'])} vs {fmt(u['max_err'])}")
        eng = [x["engine"] for x in same]
        if eng:
            print(f"  engine ratio: median {np.median(eng):.2f}, range {min(eng):.2f} .. {max(eng):.2f}")
        ratios["same_discretisation"] = same
        print("\nAt comparable error (cheapest run reaching max(r, BP) error <= level):")
        lev = []
        for level in (1e-4, 1e-6, 1e-8, 1e-10):
            c = cheapest_below(ch_rows, "engine", "max_err", level)
            u = cheapest_below(au_rows, "engine", "max_err", level)
            lev.append({"level": level, "coathanger": c and (c["NTST"], c["NCOL"], c["engine"]),
                        "auto": u and (u["NTST"], u["NCOL"], u["engine"]),
                        "ratio": (u["engine"] / c["engine"]) if c and u else None})
            print(f"  <= {level:.0e}: coathanger {c and '(%d,%d) %.2fs' % (c['NTST'], c['NCOL'], c['engine'])}"
                  f"  AUTO {u and '(%d,%d) %.2fs' % (u['NTST'], u['NCOL'], u['engine'])}"
                  f"  AUTO/coathanger {fmt(lev[-1]['ratio'], '.2f')}")
        ratios["comparable_error"] = lev

    # b1 alone, both tools, at the default discretisation (for the SciPy ratio)
    b1 = {}
    c1 = best_of(coathanger_fig04, max(a.repeat, 3), 16, 6, nbp=1)
    b1["coathanger"] = {"NTST": 16, "NCOL": 6, "engine_b1": c1["branches"][1]["engine"],
                        "wall_b1": c1["branches"][1]["wall"],
                        "engine_with_straight": c1["engine"], "wall_with_straight": c1["wall"],
                        "r_err": c1["max_r_err"], "steps": c1["branches"][1]["points"]}
    if auto is not None:
        u1 = best_of(auto.fig04, max(a.repeat, 3), 16, 6, nbp=1)
        b1["auto"] = {"NTST": 16, "NCOL": 6, "engine_b1": u1["branches"][1]["engine"],
                      "wall_b1": u1["branches"][1]["wall"], "engine_with_straight": u1["engine"],
                      "wall_with_straight": u1["wall"], "r_err": u1["max_r_err"],
                      "points": u1["branches"][1]["points"]}
    out["b1"] = b1
    print(f"\nb1 alone at NTST=16, NCOL=6 (switch + centred run): coathanger engine "
          f"{b1['coathanger']['engine_b1']:.3f} s, wall {b1['coathanger']['wall_b1']:.3f} s, "
          f"r error {b1['coathanger']['r_err']:.1e}"
          + (f"; AUTO engine {b1['auto']['engine_b1']:.3f} s, wall {b1['auto']['wall_b1']:.3f} s, "
             f"r error {fmt(b1['auto']['r_err'])}" if "auto" in b1 else ""))

    if not a.no_scipy:
        tols = SCIPY_TOLS[:2] if a.quick else SCIPY_TOLS
        sp = []
        print("\nSciPy solve_bvp along b1 (100 equal B steps, each from the previous solution):")
        print(f"  {'tol':>6} {'B0/BP1':>6} {'mesh':>5} {'start':>8} {'seconds':>8} {'r error':>9} "
              f"{'failed':>6} {'silent':>6} {'nodes':>11}  SciPy/coathanger(b1)")
        cases = [(t, 1.05, "fresh", "exact") for t in tols] + [(t, 1.001, "fresh", "exact") for t in tols]
        if not a.quick:
            cases += [(t, 1.05, "carry", "exact") for t in tols]
        cases += [(1e-6, 1.05, "fresh", "straight"), (1e-6, 1.05, "fresh", "random")]
        for tol, f0, mesh, start in cases:
            r = scipy_b1(tol, f0=f0, mesh=mesh, start=start)
            r["ratio_engine"] = r["seconds"] / b1["coathanger"]["engine_b1"]
            r["ratio_wall"] = r["seconds"] / b1["coathanger"]["wall_b1"]
            sp.append(r)
            print(f"  {tol:>6.0e} {f0:>6} {mesh:>5} {start:>8} {r['seconds']:>8.2f} {r['max_r_err']:>9.2e} "
                  f"{r['failed']:>6} {r['silent_jumps']:>6} {str(r['nodes']):>11}  "
                  f"{r['ratio_wall']:.0f}x (wall)", flush=True)
        out["scipy"] = sp

    if a.ntst is None and a.ncol is None:
        d = coathanger_demo_fig04()
        out["fig04_demo"] = d
        print(f"\ndemos/fig04.py compute() (NTST={d['NTST']}, NCOL={d['NCOL']}): {d['wall']:.2f} s wall, "
              f"r error {fmt(d['max_r_err'])}, BP error {fmt(d['max_bp_err'])}")
    out["ratios"] = ratios
    if a.json:
        write_json(a.json, out)
    return out


if __name__ == "__main__":
    main()
