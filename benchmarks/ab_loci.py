#!/usr/bin/env python3
"""Fold and Hopf loci of AUTO's demo ``ab`` (ISW=2, IPS=1): time per locus point and error.

Both codes continue the same special points (the first LP and the first HB of
ab.auto's family at PAR(2) = 18) in two parameters, ICP = [1, 3], for NMX
points with the same DS/DSMAX (c.ab.2's), AUTO-07p running the equations that
coathanger emits from the same model. The error of each point is the residual of
the closed form's defining equation (tests/test_ab.py's: on the branch u2 =
PAR(2) u1 / (1 + PAR(3)), PAR(1) = u1 exp(-u2) / (1 - u1); a fold has
d PAR(1)/du1 = 0, a Hopf point trace F_u = 0) at the point's own u1, PAR(2),
PAR(3) (AUTO's from its b-file, 11 digits).
Timings: wall seconds of the run() call (AUTO: inside its Python layer, the
compile excluded), the minimum of --repeat.

    python benchmarks/ab_loci.py --repeat 3 --json out/ab_loci.json
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import shutil  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _auto07p  # noqa: E402
from _common import busy_fraction, write_json  # noqa: E402

import coathanger as ch  # noqa: E402
from coathanger.autofiles import read_diagram  # noqa: E402
from coathanger.problems import get_model  # noqa: E402
from coathanger.symbolic.auto07p import generate_auto07p  # noqa: E402

DEMOS = Path(__file__).resolve().parents[1] / "demos"
C1, C2 = DEMOS / "c.ab.1", DEMOS / "c.ab.2"


def residual(kind, p2, p3, u1):
    """The defining equation of the special point at (PAR(2), PAR(3)), u1 on the closed-form branch.

    d log PAR(1)/du1 for a fold, trace F_u for a Hopf point. It is a residual,
    not a distance in u1: near the cusp of the fold locus u1 is square-root
    sensitive to the parameters, which both codes print to 11 digits.

    Parameters
    ----------
    kind : {'LP', 'HB'}
        The locus.
    p2, p3 : float
        PAR(2) and PAR(3).
    u1 : float
        The state's first component.

    Returns
    -------
    float
        The residual's absolute value.
    """
    if kind == "LP":
        return abs(1 / u1 + 1 / (1 - u1) - p2 / (1 + p3))
    u2 = p2 * u1 / (1 + p3)
    a = u1 * np.exp(-u2) / (1 - u1)
    e = np.exp(u2)
    return abs((-1 - a * e) + (-1 + a * p2 * (1 - u1) * e - p3))


def ours(kind, nmx, repeat):
    """coathanger's locus: the best wall time of ``repeat`` runs and the largest residual.

    Parameters
    ----------
    kind : {'LP', 'HB'}
        The locus.
    nmx : int
        The number of locus points (NMX).
    repeat : int
        How many timed runs (the generated module is compiled by an untimed one
        first).

    Returns
    -------
    dict
        'seconds', 'points', 'max_residual'.
    """
    start = ch.run("ab", c=str(C1))
    fam = ch.run(start.solutions[5], c=str(C2))
    sp = fam(kind)[0]
    ch.run(sp, c=str(C2), ISW=2, ICP=[1, 3], NMX=5, UZSTOP={}, STOP=[])   # compile, untimed
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        loc = ch.run(sp, c=str(C2), ISW=2, ICP=[1, 3], NMX=nmx, UZSTOP={}, STOP=[])
        best = min(best, time.perf_counter() - t0)
    b = loc[0]
    err = max(residual(kind, p[1], p[2], u[0]) for u, p in zip(b.u0, b.par))
    return {"seconds": best, "points": len(b), "max_residual": err}


def autos(kind, nmx, repeat):
    """AUTO-07p's locus on the equations coathanger emits: the best wall time and the largest residual.

    Parameters
    ----------
    kind : {'LP', 'HB'}
        The locus.
    nmx : int
        The number of locus points (NMX).
    repeat : int
        How many timed runs.

    Returns
    -------
    dict
        'seconds', 'points', 'max_residual'.

    Raises
    ------
    AutoFailed
        If AUTO-07p's script fails.
    """
    root = Path(tempfile.mkdtemp(prefix="auto07p-ab-loci-"))
    (root / "ab.f90").write_text(generate_auto07p(get_model("ab")))
    shutil.copy(C1, root / "c.ab.1")
    shutil.copy(C2, root / "c.ab.2")
    body = (f"start = run(e='ab', c='ab.1')\nfam = run(start(6), c='ab.2')\nsp = fam('{kind}')[0]\n"
            f"for k in range({repeat}):\n"
            f"    loc = _timed(sp, ISW=2, ICP=[1, 3], NMX={nmx}, UZSTOP={{}})\n"
            "save(loc, 'loc')\n_emit()\n")
    data = _auto07p.run_script(root, body)
    d = read_diagram(root / "b.loc", root / "s.loc")
    a = d[0]
    # AUTO's b-file has PAR(1), U(1), U(2), PAR(3); PAR(2) (fixed) is in its s-file
    p2 = d.solutions[0]["PAR(2)"]
    err = max(residual(kind, p2, p3, x) for x, p3 in zip(a.column("U(1)"), a.column("PAR(3)")))
    return {"seconds": min(data["runs"]), "points": len(a), "max_residual": err}


def main():
    """Run the benchmark and print its table (the load before and after is recorded).

    The options are parsed from the command line; see the module's docstring.
    """
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nmx", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    ok, why = _auto07p.available()
    out = {"busy_before": busy_fraction(), "nmx": args.nmx, "rows": []}
    print(f"{'locus':6} {'code':11} {'points':>6} {'s/point':>10} {'residual':>10} {'AUTO/ch':>8}")
    for kind in ("LP", "HB"):
        row = {"kind": kind, "coathanger": ours(kind, args.nmx, args.repeat)}
        row["auto07p"] = autos(kind, args.nmx, args.repeat) if ok else None
        c = row["coathanger"]
        print(f"{kind:6} {'coathanger':11} {c['points']:6d} {c['seconds'] / c['points']:10.2e} "
              f"{c['max_residual']:10.1e}")
        a = row["auto07p"]
        if a:
            ratio = (a["seconds"] / a["points"]) / (c["seconds"] / c["points"])
            row["ratio_per_point"] = ratio
            print(f"{kind:6} {'AUTO-07p':11} {a['points']:6d} {a['seconds'] / a['points']:10.2e} "
                  f"{a['max_residual']:10.1e} {ratio:8.2f}")
        else:
            print(f"{kind:6} AUTO-07p not run: {why}")
        out["rows"].append(row)
    out["busy_after"] = busy_fraction()
    if args.json:
        write_json(args.json, out)


if __name__ == "__main__":
    main()
