"""Convergence orders of the collocation engine.

1. The linear problem ``lin`` (exact solution u1 = a e^s sin(pi s)): one
   solve at PAR(1) = 1 on uniform meshes (demos/c.lin, IAD=0) for NCOL = 2..7
   and NTST = 2, 4, 8, 16, 32.  Errors (max over u1, u2) at

   - the mesh points: superconvergence, order 2*NCOL;
   - the interior nodes (the NCOL-1 equally spaced points inside each
     interval, i.e. the stored node values): order NCOL+1 -- except NCOL=2,
     whose only interior node is the midpoint (see below);
   - the interval midpoints, evaluated on the collocation polynomial through
     the interval's NCOL+1 node values (for even NCOL the midpoint is a
     node): order NCOL+1 for odd NCOL, NCOL+2 for even NCOL (the leading
     error term of Gauss collocation, proportional to P_{NCOL+1} - P_{NCOL-1}
     in the interval, vanishes at its midpoint when NCOL is even);
   - a generic interior point (tau = 0.382 of each interval, on the same
     polynomial): order NCOL+1 for every NCOL.

   An observed order uses the errors at NTST and 2 NTST and counts only when
   the finer error is above 1e-12 (ten times the ~1e-13 round-off floor seen
   here); pairs from NTST >= 4 are used, NTST = 2 -> 4 only when no finer pair
   is above the floor (NCOL = 5 at mesh points).  For NCOL = 6, 7 the
   mesh-point error is at round-off for every NTST >= 4 and its order cannot be
   observed in double precision: the test asserts that it is <= 1e-12.

2. Bratu's fold (problem exp) on uniform meshes: |lambda_LP - lambda*| of
   order 2*NCOL in NTST (NCOL = 2, 3, 4).

The table in docs/convergence.md is printed by ``python3 tests/test_convergence.py``.
"""

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import coathanger as ch
from coathanger.problems import lin

DEMOS = Path(__file__).resolve().parents[1] / "demos"
FOLD = 3.513830719125161
NTSTS = (2, 4, 8, 16, 32)
NCOLS = (2, 3, 4, 5, 6, 7)
FLOOR = 1e-12          # finer error must exceed this for an order to count
TAU_GENERIC = 0.3819660112501051
MEASURES = ("mesh", "nodes", "mid", "generic")


def expected_order(measure, ncol):
    if measure == "mesh":
        return 2 * ncol
    if measure == "nodes":
        return 4 if ncol == 2 else ncol + 1      # NCOL=2: the only node is the midpoint
    if measure == "mid":
        return ncol + 2 if ncol % 2 == 0 else ncol + 1
    return ncol + 1


def _poly_on_interval(nodes, values, x):
    """The degree-NCOL polynomial through (nodes, values) at x (Lagrange form)."""
    out = np.zeros(values.shape[1])
    for k in range(len(nodes)):
        lk = 1.0
        for m in range(len(nodes)):
            if m != k:
                lk *= (x - nodes[m]) / (nodes[k] - nodes[m])
        out += lk * values[k]
    return out


def lin_errors(ntst, ncol):
    """Max errors of the collocation solution of lin at PAR(1) = 1."""
    r = ch.run("lin", c=DEMOS / "c.lin", NTST=ntst, NCOL=ncol, PAR={"a": 1.0}, NMX=1, UZR={})
    (sol,) = r[0].solutions
    assert sol.ntst == ntst and sol.ncol == ncol
    assert sol["a"] == 1.0
    t, u = sol.t, sol.u[:, :2]
    np.testing.assert_allclose(t, ch.engine.node_coordinates(np.linspace(0, 1, ntst + 1), ncol),
                               atol=1e-15)    # the mesh stayed uniform (IAD=0)
    err = np.abs(u - lin.exact(t, sol.par)[:, :2]).max(axis=1)
    out = {"mesh": err[::ncol].max(), "nodes": np.delete(err, np.s_[::ncol]).max()}
    mid, gen = [], []
    for j in range(ntst):
        nodes, vals = t[j * ncol:(j + 1) * ncol + 1], u[j * ncol:(j + 1) * ncol + 1]
        for tau, into in ((0.5, mid), (TAU_GENERIC, gen)):
            x = nodes[0] + tau * (nodes[-1] - nodes[0])
            into.append(np.abs(_poly_on_interval(nodes, vals, x) - lin.exact([x], sol.par)[0, :2]).max())
    out["mid"], out["generic"] = max(mid), max(gen)
    return out


def lin_table(ncols=NCOLS, ntsts=NTSTS):
    """{ncol: [(ntst, {measure: error})]}."""
    return {ncol: [(n, lin_errors(n, ncol)) for n in ntsts] for ncol in ncols}


def observed_orders(rows, measure):
    """[(coarse NTST, order or None if below the floor)] for successive rows."""
    out = []
    for (n1, e1), (n2, e2) in zip(rows, rows[1:]):
        a, b = e1[measure], e2[measure]
        order = math.log(a / b) / math.log(n2 / n1) if b > FLOOR else None
        out.append((n1, order))
    return out


def orders_to_check(rows, measure):
    """The orders a test asserts: pairs from NTST >= 4 above the floor, else the 2 -> 4 pair."""
    pairs = observed_orders(rows, measure)
    fine = [(n, p) for n, p in pairs if n >= 4 and p is not None]
    if fine:
        return fine
    return [(n, p) for n, p in pairs if p is not None]


@pytest.fixture(scope="module")
def table():
    return lin_table()


@pytest.mark.parametrize("ncol", NCOLS)
@pytest.mark.parametrize("measure", MEASURES)
def test_lin_convergence_orders(table, ncol, measure):
    rows = table[ncol]
    want = expected_order(measure, ncol)
    checked = orders_to_check(rows, measure)
    if measure == "mesh" and not checked:
        # NCOL >= 6: superconvergent beyond double precision at once
        assert ncol >= 6
        assert all(e["mesh"] <= FLOOR for n, e in rows if n >= 4), rows
        return
    assert checked, f"no error above the round-off floor for {measure}, NCOL={ncol}"
    for n, p in checked:
        assert abs(p - want) <= 0.5, \
            f"NCOL={ncol}, {measure}: order {p:.2f} from NTST {n} -> {2 * n}, expected {want}"


def test_mesh_points_are_superconvergent(table):
    """For NCOL >= 3, at every NTST >= 4, the mesh-point error is below the
    interior-node one by at least a factor 10 (2*NCOL > NCOL+1; for NCOL=2
    both orders are 4)."""
    for ncol, rows in table.items():
        if ncol == 2:
            continue
        for n, e in rows:
            if n >= 4 and e["nodes"] > 1e-11:
                assert e["mesh"] < 0.1 * e["nodes"], (ncol, n, e)


# ------------------------------------------------------------ Bratu's fold
FOLD_NTSTS = (8, 16, 32)


def fold_error(ntst, ncol):
    r = ch.run("exp", c=DEMOS / "c.exp", NTST=ntst, NCOL=ncol, IAD=0, UZR={}, EPSS=1e-7,
               STOP=["LP1"], NMX=60)
    return r("LP1")["lambda"] - FOLD


def fold_table(ncols=(2, 3, 4), ntsts=FOLD_NTSTS):
    return {ncol: [(n, fold_error(n, ncol)) for n in ntsts] for ncol in ncols}


@pytest.mark.parametrize("ncol", [2, 3, 4])
def test_bratu_fold_converges_at_order_2ncol(ncol):
    """Uniform meshes (IAD=0), location tightened to EPSS=1e-7 so that the
    error is the discretisation's."""
    rows = [(n, fold_error(n, ncol)) for n in FOLD_NTSTS]
    checked = 0
    for (n1, e1), (n2, e2) in zip(rows, rows[1:]):
        if abs(e2) <= FLOOR:
            continue
        assert np.sign(e1) == np.sign(e2), rows
        p = math.log(abs(e1 / e2)) / math.log(n2 / n1)
        assert abs(p - 2 * ncol) <= 0.5, (ncol, rows, p)
        checked += 1
    assert checked >= 1, rows


def test_bratu_fold_adaptive_mesh_default_constants():
    """With AUTO's mesh adaption (IAD=3) the fold at NTST=10 is better than
    on the uniform mesh, and both are within 1e-8 at NCOL=4."""
    adaptive = ch.run("exp", c=DEMOS / "c.exp", UZR={}, EPSS=1e-7, STOP=["LP1"], NMX=60)("LP1")["lambda"] - FOLD
    uniform = fold_error(10, 4)
    assert abs(adaptive) < 1e-8 and abs(uniform) < 1e-8
    assert abs(adaptive) < abs(uniform)


# ------------------------------------------------------------ the table
def format_tables(table=None, folds=None):
    table = lin_table() if table is None else table
    folds = fold_table() if folds is None else folds
    lines = ["Problem lin at PAR(1) = 1, uniform mesh: max |u - u_exact| over u1, u2, and the",
             "observed order p = log2(e(NTST/2) / e(NTST)) (blank: finer error below 1e-12,",
             "round-off).  Expected p: mesh 2*NCOL; nodes NCOL+1 (NCOL=2: 4); mid NCOL+1",
             "(odd NCOL) or NCOL+2 (even NCOL); generic NCOL+1.", ""]
    head = f"{'NCOL':>4} {'NTST':>4}" + "".join(f" {m:>9} {'p':>5}" for m in MEASURES)
    lines += [head, "-" * len(head)]
    for ncol, rows in table.items():
        orders = {m: dict(observed_orders(rows, m)) for m in MEASURES}
        for i, (n, e) in enumerate(rows):
            cells = ""
            for m in MEASURES:
                p = orders[m].get(rows[i - 1][0]) if i > 0 else None
                cells += f" {e[m]:9.2e} " + (f"{p:5.2f}" if p is not None else " " * 5)
            lines.append(f"{ncol:>4} {n:>4}" + cells)
        lines.append("")
    lines += ["Bratu (exp), uniform mesh, EPSS=1e-7: lambda_LP - 3.513830719125161, order p", ""]
    head = f"{'NCOL':>4} {'NTST':>4} {'error':>10} {'p':>5}"
    lines += [head, "-" * len(head)]
    for ncol, rows in folds.items():
        for i, (n, e) in enumerate(rows):
            p = ""
            if i > 0 and abs(e) > FLOOR:
                p = f"{math.log(abs(rows[i - 1][1] / e)) / math.log(n / rows[i - 1][0]):5.2f}"
            lines.append(f"{ncol:>4} {n:>4} {e:10.2e} {p:>5}")
    return "\n".join(lines)


if __name__ == "__main__":
    warnings.simplefilter("error")
    print(format_tables())
