#!/usr/bin/env python3
"""Branch-point loci of BVPs (ISW=2 at a BP, IPS=4): time per locus point and error, with AUTO-07p.

Both codes continue the same branch point in two parameters, AUTO-07p running
the equations coathanger emits from the same model
(:func:`coathanger.symbolic.generate_auto07p`), with the same mesh, NMX, DS,
DSMAX and Newton tolerances:

* ``sine``: u'' + lam L^2 sin u = 0, u(0) = u(1) = 0 (tests/test_branch_points.py),
  BP1 in (lam, L); exact locus lam L^2 = pi^2;
* ``rod``: the straight rod's BP n (n = 1, 2) at omega = 0 in (R, B); exact
  locus B = (n pi)^3 sqrt(R).

The error is max |B / B_exact - 1| (sine: lam L^2 / pi^2 - 1) over the locus
points (AUTO's: from its b-file, printed to 11 digits, so ~1e-11 is its floor).
Timings: wall seconds of the locus run() (coathanger: the start's adjoint by
shooting included, and given apart, the generated module cached by a first
run; AUTO: the restart from its own BP-start run, ``sw``, whose time is given
apart, the compile excluded), the minimum of --repeat. The two codes' step
controls differ, so NMX points end at different places (``ends``: the first
continuation parameter at the locus's first and last point).

    python benchmarks/bp_loci.py --repeat 3 --json out/bp_loci.json
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import _auto07p  # noqa: E402
from _common import busy_fraction, write_json  # noqa: E402

import coathanger as ch  # noqa: E402
from coathanger.branch_points import adjoint_at  # noqa: E402
from coathanger.problems import get_model  # noqa: E402
from coathanger.symbolic.auto07p import auto07p_constants, generate_auto07p  # noqa: E402

TIGHT = {"EPSL": 1e-11, "EPSU": 1e-11, "EPSS": 1e-9}


def sine_model():
    """The model u'' + lam L^2 sin u = 0, u(0) = u(1) = 0 of tests/test_branch_points.py.

    Returns
    -------
    Model
        SINE.
    """
    from test_branch_points import SINE
    return SINE


#: name: (model, first-run constants, BP label, locus ICP (slots), locus settings, B(p) / exact)
def cases():
    """The loci to compare.

    Returns
    -------
    dict of str to tuple
        name: (model, the first run's constants, the BP's label, the locus's ICP
        (slots), the locus's settings, a function of the parameters (npar,) whose
        exact value on the locus is 1).
    """
    sine = sine_model()
    rod = get_model("rod")
    locus = dict(NMX=30, DS=0.1, DSMAX=0.5)
    rod_locus = dict(NMX=30, DS=1.0, DSMAX=5.0)
    mesh = {"NTST": 20, "NCOL": 5, "IAD": 0}
    rod_mesh = {"NTST": 16, "NCOL": 6, "IAD": 0}
    straight = dict(ICP=[1], ISP=2, ILP=0, DS=1.0, DSMAX=50.0, NMX=500, **rod_mesh, **TIGHT)
    return {
        "sine BP1": (sine, dict(ICP=[1], ISP=2, ILP=0, DS=0.5, DSMAX=2.0, NMX=100, STOP=["BP1"], **mesh, **TIGHT),
                     "BP1", [1, 2], locus,
                     lambda par: par[0] * par[1] ** 2 / math.pi ** 2),
        "rod BP1": (rod, dict(straight, STOP=["BP1"]), "BP1", [6, 1], rod_locus,
                    lambda par: par[0] / (math.pi ** 3 * math.sqrt(par[5]))),
        "rod BP2": (rod, dict(straight, STOP=["BP2"]), "BP2", [6, 1], rod_locus,
                    lambda par: par[0] / ((2 * math.pi) ** 3 * math.sqrt(par[5]))),
    }


def ours(model, first, label, icp, locus, ratio, repeat):
    """coathanger's locus: the best wall time of ``repeat`` runs, the largest error and the start's cost.

    Parameters
    ----------
    model : Model
        The problem (the rod runs as the built-in).
    first : dict
        The constants of the run to the BP.
    label : str
        The BP's label ('BP1').
    icp : list of int
        The locus's free parameters.
    locus : dict
        Its settings (NMX, DS, DSMAX).
    ratio : callable
        ``ratio(par)``: 1 on the exact locus.
    repeat : int
        How many timed runs.

    Returns
    -------
    dict
        'seconds', 'points', 'max_error', 'start_seconds' (the adjoint by
        shooting), 'engine_seconds', 'ends' (the first free parameter at the
        first and last point).
    """
    problem = "rod" if model.name == "rod" else model
    d = ch.run(problem, **first)
    bp = d(label)
    ch.run(bp, ISW=2, ICP=icp, STOP=[], **dict(locus, NMX=2))    # generate and compile, untimed
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        loc = ch.run(bp, ISW=2, ICP=icp, STOP=[], **locus)
        best = min(best, time.perf_counter() - t0)
    b = loc[0]
    err = max(abs(ratio(p) - 1) for p in b.par)
    # what the start (the adjoint by shooting) costs of that
    t0 = time.perf_counter()
    adjoint_at(bp.problem, bp, [int(i) for i in bp.icp[:1]])
    start = time.perf_counter() - t0
    return {"seconds": best, "points": len(b), "max_error": err, "start_seconds": start,
            "engine_seconds": b.stats.seconds,
            "ends": [float(b.par[0, icp[0] - 1]), float(b.par[-1, icp[0] - 1])]}


def autos(model, first, label, icp, locus, ratio, repeat):
    """AUTO-07p's locus on the equations coathanger emits.

    Parameters
    ----------
    model, first, label, icp, locus, ratio, repeat
        As for :func:`ours`.

    Returns
    -------
    dict
        'seconds', 'start_seconds' (its BP-start run), 'points', 'max_error',
        'ends'.

    Raises
    ------
    AutoFailed
        If AUTO-07p's script fails.
    """
    root = Path(tempfile.mkdtemp(prefix=f"auto07p-bp-{model.name}-"))
    (root / f"{model.name}.f90").write_text(generate_auto07p(model))
    (root / f"c.{model.name}").write_text(auto07p_constants(model, first))
    names = [model.parnames[i] for i in range(1, model.npar + 1)]
    body = (f"r1 = run(e='{model.name}', c='{model.name}')\n"
            f"bp = r1('{label}')\n"
            f"sw = _timed(bp, ICP={icp}, ISW=2, NMX=20, NPR=1000, STOP=[])\n"
            f"for k in range({repeat}):\n"
            f"    loc = _timed(sw, NPR=1000, STOP=[], **{locus!r})\n"
            "cols = {}\n"
            f"for n in {names!r}:\n"
            "    try:\n"
            "        cols[n] = [float(x) for x in loc[n]]\n"
            "    except Exception:\n"
            "        pass\n"
            f"_emit(bp=[float(bp.PAR[n]) for n in {names!r}], sw_points=len(sw[0]), points=len(loc[0]),"
            " cols=cols)\n")
    data = _auto07p.run_script(root, body, timeout=3000)
    par = np.array(data["bp"], float)
    errs = []
    for k in range(data["points"]):
        p = par.copy()
        for i, n in enumerate(names):
            if n in data["cols"]:
                p[i] = data["cols"][n][k]
        errs.append(abs(ratio(p) - 1))
    first_icp = names[icp[0] - 1]
    return {"seconds": min(data["runs"][1:]), "start_seconds": data["runs"][0],
            "points": data["points"], "max_error": max(errs) if errs else float("nan"),
            "ends": [data["cols"][first_icp][0], data["cols"][first_icp][-1]] if data["points"] else None}


def main():
    """Run the benchmark and print its table (the load before and after is recorded).

    The options are parsed from the command line; see the module's docstring.
    """
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", default=None, help="run the cases whose name contains this")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    ok, why = _auto07p.available()
    out = {"busy_before": busy_fraction(), "rows": []}
    print(f"{'locus':9} {'code':11} {'points':>6} {'s/point':>10} {'max error':>10} {'AUTO/ch':>8}  ends")
    for name, case in cases().items():
        if args.only and args.only not in name:
            continue
        row = {"case": name, "coathanger": ours(*case, args.repeat)}
        c = row["coathanger"]
        print(f"{name:9} {'coathanger':11} {c['points']:6d} {c['seconds'] / c['points']:10.2e} "
              f"{c['max_error']:10.1e} {'':8}  {np.round(c['ends'], 6).tolist()} (its adjoint start: "
              f"{c['start_seconds']:.2f} s of it)", flush=True)
        if ok:
            try:
                row["auto07p"] = a = autos(*case, args.repeat)
            except _auto07p.AutoFailed as exc:
                row["auto07p"] = a = None
                row["auto07p_failed"] = str(exc)[-2000:]
                print(f"{name:9} AUTO-07p failed: {str(exc)[-600:]}")
            if a:
                ratio = (a["seconds"] / a["points"]) / (c["seconds"] / c["points"])
                row["ratio_per_point"] = ratio
                print(f"{name:9} {'AUTO-07p':11} {a['points']:6d} {a['seconds'] / a['points']:10.2e} "
                      f"{a['max_error']:10.1e} {ratio:8.2f}  {a['ends']} (its BP start run: "
                      f"{a['start_seconds']:.2f} s)", flush=True)
        else:
            print(f"{name:9} AUTO-07p not run: {why}")
        out["rows"].append(row)
    out["busy_after"] = busy_fraction()
    if args.json:
        write_json(args.json, out)


if __name__ == "__main__":
    main()
