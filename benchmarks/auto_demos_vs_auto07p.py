#!/usr/bin/env python3
"""AUTO-07p's demos ``exp`` (Bratu) and ``bvp`` run by coathanger and by AUTO-07p side by side.

Same constants for both tools: AUTO's demo constants files (``demos/c.exp``,
``demos/c.bvp`` of this project if present, else ``demos/exp/c.exp`` and
``demos/bvp/c.bvp`` of a local auto-07p/auto-07p checkout, else the same
values written out below). Same equations: AUTO runs coathanger's own
emitted equations file (:func:`coathanger.symbolic.generate_auto07p`, exact
derivatives, so the constants get JAC=1), and, when a local AUTO-07p checkout
is there, also AUTO's demo ``.f90`` as shipped (JAC=0: finite-difference
Jacobians, as the demo's constants say).

Cases:

* ``exp``: the Bratu branch of ``c.exp`` (100 steps, fold, 12 UZ points);
  error = |PAR(1) at LP - 3.513830719125161|.
* ``bvp``: the trivial branch of ``c.bvp`` (BPs at PAR(1) = 1..5); error =
  max |BP_k - k|.
* ``bvp-demo``: the whole demo script ``bvp.auto``: the trivial branch, then
  both directions at each of the 5 BPs (ISW=-1, DSMAX=10, UZR/UZSTOP as in
  the demo): 11 runs; error as for ``bvp``.

Timing (OMP_NUM_THREADS=1, best of ``--repeat``, compile time excluded):

* coathanger "engine": ``RunStats.seconds`` (the Fortran engine call only);
  "call": wall time of ``coathanger.run`` (Python front included).
* AUTO "engine": AUTO's own "Total Time" (its stopwatch around the
  continuation, includes writing fort.7/8/9; printed to 3 digits); "exe":
  wall time of the compiled ``NAME.exe`` run directly with fort.2 (process
  start included; fresh runs only); "call": wall time of ``run()`` inside an
  AUTO Python script (``time.time()``; AUTO's Python layer writes the
  constants, runs the executable and parses its output).

Prints a table (``--json PATH`` for all numbers). A benchmark, not a test.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _auto07p  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FOLD = 3.513830719125161
BP_EXACT = [1.0, 2.0, 3.0, 4.0, 5.0]

# AUTO-07p's demo constants (demos/exp/c.exp, demos/bvp/c.bvp), used only if
# neither this project's demos/ nor a local AUTO-07p checkout provides them.
FALLBACK_CONSTANTS = {
    "exp": ("unames = {1: 'u', 2: 'v'}\nparnames = {1: 'lambda'}\n"
            "NDIM= 2, IPS = 4, IRS = 0, ILP = 1\nICP = ['lambda']\n"
            "NTST= 10, NCOL= 4, IAD = 3, ISP = 1, ISW = 1, IPLT= 3, NBC= 2, NINT= 0\n"
            "NMX= 100, NPR= 100, MXBF= 10, IID = 2, ITMX= 8, ITNW= 5, NWTN= 3, JAC= 0\n"
            "EPSL= 1e-07, EPSU = 1e-07, EPSS =0.0001\n"
            "DS = 0.01, DSMIN= 0.001, DSMAX= 0.2, IADS= 1\n"
            "NPAR = 1, THL = {}, THU = {}\n"
            "UZR = {'lambda': [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]}\n"),
    "bvp": ("NDIM= 2, IPS = 4, IRS = 0, ILP = 1\nICP = [1, 2]\n"
            "NTST= 20, NCOL= 4, IAD = 3, ISP = 2, ISW = 1, IPLT= 0, NBC= 2, NINT= 1\n"
            "NMX= 200, NPR= 200, MXBF= 10, IID = 2, ITMX= 8, ITNW= 5, NWTN= 3, JAC= 0\n"
            "EPSL= 1e-07, EPSU = 1e-07, EPSS = 1e-05\n"
            "DS = 0.2, DSMIN= 0.001, DSMAX= 0.2, IADS= 1\n"
            "NPAR = 2, THL = {}, THU = {}\n"
            "UZSTOP = {1: [0.0, 5.5]}\n"),
}
#: branch switching in AUTO's demos/bvp/bvp.auto (the same in its c.bvp.2)
BVP_SWITCH = {"ISW": -1, "DSMAX": 10, "UZR": {2: [-6.0, -3.0, 3.0, 6.0]},
              "UZSTOP": {1: [0.0, 5.5], 2: [-9.0, 9.0]}}


from _common import busy_fraction  # noqa: E402

def log(*a):
    """Print to stderr, flushed.

    Parameters
    ----------
    *a
        What to print.
    """
    print(*a, file=sys.stderr, flush=True)


def demo_constants(name):
    """The demo's constants file, and where it came from.

    The project's demos/ first, then a local AUTO-07p checkout, then the
    values written out in this script.

    Parameters
    ----------
    name : {'exp', 'bvp'}
        The demo.

    Returns
    -------
    text : str
        The constants file.
    source : str
        Where it came from.
    """
    p = ROOT / "demos" / f"c.{name}"
    if p.exists():
        return p.read_text(), str(p.relative_to(ROOT))
    text = _auto07p.repo_file(f"demos/{name}/c.{name}")
    if text:
        return text, f"auto-07p/auto-07p demos/{name}/c.{name} (local checkout {_auto07p.auto_repo()})"
    return FALLBACK_CONSTANTS[name], f"values of AUTO-07p demos/{name}/c.{name} (written out in this script)"


# ------------------------------------------------------------- coathanger

def ch_case(case, cfile, repeat):
    """coathanger on one case: engine and call times (the least of ``repeat``), the work and the error.

    Parameters
    ----------
    case : {'exp', 'bvp', 'bvp-demo'}
        The case (bvp-demo: also the switches at every BP, both ways).
    cfile : str
        The constants file.
    repeat : int
        The number of timed repetitions (after a warm-up).

    Returns
    -------
    dict
        'tool', 'engine_s', 'call_s', 'steps', 'factorisations', 'runs',
        'error' (exp: the fold's; bvp: the largest of the BPs'; None when not
        found), 'found', 'engine_all', 'call_all'.
    """
    import coathanger as ch

    def once():
        t0 = time.perf_counter()
        engine = 0.0
        steps = fact = 0
        runs = []
        name = "bvp" if case.startswith("bvp") else "exp"
        r1 = ch.run(name, c=cfile)
        runs.append(r1)
        if case == "bvp-demo":
            for bp in r1("BP"):
                runs.append(ch.run(bp, **BVP_SWITCH))
                runs.append(ch.run(bp, **BVP_SWITCH, DS="-"))
        wall = time.perf_counter() - t0
        for r in runs:
            st = r[0].stats
            engine += st.seconds
            steps += st.steps
            fact += st.factorisations
        return {"engine": engine, "call": wall, "steps": steps, "factorisations": fact, "first": r1,
                "nruns": len(runs)}

    once()  # warm-up (loads the problem)
    res = [once() for _ in range(repeat)]
    best = {"engine": min(r["engine"] for r in res), "call": min(r["call"] for r in res)}
    r = res[-1]
    d = r["first"]
    if case == "exp":
        lps = [s.par[0] for s in d.solutions if s.ty_name == "LP"]
        err = abs(lps[0] - FOLD) if lps else None
        found = lps
    else:
        bps = sorted(s.par[0] for s in d.solutions if s.ty_name == "BP")
        err = max(abs(b - e) for b, e in zip(bps, BP_EXACT)) if len(bps) >= 5 else None
        found = bps
    return {"tool": "coathanger", "engine_s": best["engine"], "call_s": best["call"], "steps": r["steps"],
            "factorisations": r["factorisations"], "runs": r["nruns"], "error": err,
            "found": [float(x) for x in found], "engine_all": [x["engine"] for x in res],
            "call_all": [x["call"] for x in res]}


def exp_budget(cfile, repeat):
    """Where coathanger's factorisations go on Bratu, with and without the located points.

    The demo constants, then without locating the fold (ILP=0), without the
    UZ points (UZR={}), without both.

    Parameters
    ----------
    cfile : str
        The constants file.
    repeat : int
        The number of runs per variant (the fastest is kept).

    Returns
    -------
    list of dict
        Per variant: 'variant', 'engine_s', 'steps', 'newton',
        'factorisations', 'lp_error'.
    """
    import coathanger as ch
    variants = [("c.exp as is (LP + 12 UZ located)", {}),
                ("ILP=0 (no LP location)", {"ILP": 0}),
                ("UZR={} (no UZ location)", {"UZR": {}}),
                ("ILP=0, UZR={} (no location)", {"ILP": 0, "UZR": {}})]
    rows = []
    for label, over in variants:
        best = None
        for _ in range(repeat):
            d = ch.run("exp", c=cfile, **over)
            st = d[0].stats
            if best is None or st.seconds < best.seconds:
                best = st
        lps = [s.par[0] for s in d[0].solutions if s.ty_name == "LP"]
        if not lps:   # ILP=0: the fold is passed, not located; the nearest point on the branch
            lps = [float(d[0].par[:, 0].max())]
        rows.append({"variant": label, "engine_s": best.seconds, "steps": best.steps, "newton": best.newton,
                     "factorisations": best.factorisations,
                     "lp_error": abs(lps[0] - FOLD) if lps else None})
    return rows


# ------------------------------------------------------------------- AUTO

def auto_script(case, name, repeat):
    """The body of AUTO's Python script: a warm-up (compile) run, then ``repeat`` timed repetitions.

    Parameters
    ----------
    case : {'exp', 'bvp', 'bvp-demo'}
        The case.
    name : str
        The equations' and constants' name.
    repeat : int
        The number of timed repetitions.

    Returns
    -------
    str
        The script's body (for ``_auto07p.run_script``).
    """
    sw = BVP_SWITCH
    if case == "bvp-demo":
        body = f"""
def demo():
    t0 = time.time()
    n = 0
    r = run(e='{name}', c='{name}')
    first = r
    n += len(r[0])
    for bp in r("BP"):
        s = load(bp, ISW={sw['ISW']}, DSMAX={sw['DSMAX']}, UZR={sw['UZR']!r}, UZSTOP={sw['UZSTOP']!r})
        n += len(run(s)[0])
        n += len(run(s, DS='-')[0])
    return time.time() - t0, n, first
t0 = time.time()
demo()
first_wall = time.time() - t0
walls = []
for i in range({repeat}):
    w, n, first = demo()
    walls.append(w)
save(first, 'out')
_emit(first_wall=first_wall, walls=walls, npoints=n, runs_per_rep=11)
"""
    else:
        body = f"""
t0 = time.time()
r = run(e='{name}', c='{name}')
first_wall = time.time() - t0
for i in range({repeat}):
    r = _timed(e='{name}', c='{name}')
save(r, 'out')
_emit(first_wall=first_wall, walls=_bench['runs'], npoints=len(r[0]), runs_per_rep=1)
"""
    return body


def auto_case(case, equations, constants_text, label, repeat, exe_repeat, keep=None):
    """AUTO-07p on one case: times, work and error.

    Parameters
    ----------
    case : {'exp', 'bvp', 'bvp-demo'}
        The case.
    equations : str
        The Fortran of the equations.
    constants_text : str
        The constants file.
    label : str
        What the equations are (in the row's 'tool').
    repeat : int
        The number of timed repetitions of the script.
    exe_repeat : int
        The number of timed runs of the bare executable (not for bvp-demo).
    keep : str or os.PathLike, optional
        Where to keep the work directory (by default it is removed).

    Returns
    -------
    dict
        'tool', 'call_s', 'engine_s' (from AUTO's Total Time), 'compile_and_first_s',
        'steps', 'runs', 'workdir', 'call_all', 'engine_all', 'exe_s' and
        'exe_total_time_s' (exp and bvp), 'error', 'found'.

    Raises
    ------
    AutoFailed
        If AUTO-07p's script fails.
    """
    from coathanger.autofiles import read_s
    name = "bvp" if case.startswith("bvp") else "exp"
    workdir = Path(tempfile.mkdtemp(prefix=f"auto07p-{case}-", dir=keep))
    _auto07p.prepare(name, equations, constants_text, workdir)
    data = _auto07p.run_script(workdir, auto_script(case, name, repeat))
    tt = data["total_times"]
    per = data["runs_per_rep"]
    # the first `per` Total Times belong to the warm-up (compile) repetition
    reps = [sum(tt[per * (i + 1):per * (i + 2)]) for i in range(repeat)]
    out = {"tool": f"AUTO-07p ({label})", "call_s": min(data["walls"]), "engine_s": min(reps) if reps else None,
           "compile_and_first_s": data["first_wall"], "steps": data["npoints"], "runs": per,
           "workdir": str(workdir), "call_all": data["walls"], "engine_all": reps}
    if case != "bvp-demo":
        ex = _auto07p.time_executable(workdir, name, constants_text, repeat=exe_repeat)
        out["exe_s"] = ex["best_wall"]
        out["exe_total_time_s"] = ex["best_total_time"]
    sols = read_s(workdir / "s.out")
    if case == "exp":
        lps = [s.par[0] for s in sols if s.ty_name == "LP"]
        out["error"] = abs(lps[0] - FOLD) if lps else None
        out["found"] = [float(x) for x in lps]
    else:
        bps = sorted(s.par[0] for s in sols if s.ty_name == "BP")
        out["error"] = max(abs(b - e) for b, e in zip(bps, BP_EXACT)) if len(bps) >= 5 else None
        out["found"] = [float(x) for x in bps]
    if keep is None:
        shutil.rmtree(workdir, ignore_errors=True)
        out["workdir"] = None
    return out


# ------------------------------------------------------------------- main

def fmt(v, spec="{:.4g}"):
    """A number for the table, '-' for None.

    Parameters
    ----------
    v : float or None
        The number.
    spec : str, optional
        Its format.

    Returns
    -------
    str
        The text.
    """
    return "-" if v is None else spec.format(v)


def main(argv=None):
    """Run the cases with both codes and print the tables.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``): --quick, --json, --repeat,
        --cases and the others of the parser.
    """
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer repetitions, no full bvp demo")
    p.add_argument("--json", metavar="PATH", help="write all numbers to PATH")
    p.add_argument("--repeat", type=int, help="repetitions per timing (best is kept; default 10, quick 3)")
    p.add_argument("--cases", default=None, help="comma-separated subset of exp,bvp,bvp-demo")
    p.add_argument("--no-demo-f90", action="store_true",
                   help="only AUTO on coathanger's emitted equations (skip AUTO's demo .f90 files)")
    p.add_argument("--keep", metavar="DIR", help="keep AUTO's working directories under DIR")
    args = p.parse_args(argv)
    repeat = args.repeat or (3 if args.quick else 10)
    cases = args.cases.split(",") if args.cases else (["exp", "bvp"] if args.quick else ["exp", "bvp", "bvp-demo"])

    import numpy as np  # noqa: F401
    import coathanger  # noqa: F401
    from coathanger.constants import read_constants
    from coathanger.problems import get_model
    from coathanger.symbolic import auto07p_constants, generate_auto07p

    ok, why = _auto07p.available()
    t_start = time.perf_counter()
    workroot = Path(tempfile.mkdtemp(prefix="ch-vs-auto-"))
    busy = busy_fraction()
    res = {"machine": {"loadavg": os.getloadavg(), "cpu_count": os.cpu_count(), "busy_before": busy},
           "auto_available": ok, "auto_unavailable_reason": why, "auto_blas": _auto07p.auto_blas_note(),
           "repeat": repeat, "cases": {}}
    print("# coathanger vs AUTO-07p on AUTO's demos exp and bvp (OMP_NUM_THREADS=1, best of "
          f"{repeat}, load {os.getloadavg()[0]:.2f}, {100 * (busy or 0):.0f}% of the machine busy before)")
    if not ok:
        print(f"# AUTO-07p not available: {why}; coathanger only")
    else:
        print(f"# {res['auto_blas']}")
    sources = {}
    for name in ("exp", "bvp"):
        text, where = demo_constants(name)
        path = workroot / f"c.{name}"
        path.write_text(text)
        sources[name] = {"text": text, "where": where, "path": path}
        print(f"# constants {name}: {where}")
    res["constants_sources"] = {k: v["where"] for k, v in sources.items()}

    rows = []
    for case in cases:
        name = "bvp" if case.startswith("bvp") else "exp"
        src = sources[name]
        log(f"{case}: coathanger")
        ch_row = ch_case(case, src["path"], repeat)
        ch_row["case"] = case
        crow = [ch_row]
        if ok:
            model = get_model(name)
            explicit = read_constants(src["path"]).explicit()
            emitted_c = auto07p_constants(model, explicit)
            log(f"{case}: AUTO-07p, emitted equations")
            try:
                crow.append(auto_case(case, generate_auto07p(model), emitted_c,
                                      "emitted eqs, JAC=1", repeat, repeat, keep=args.keep))
            except Exception as exc:  # report and go on
                crow.append({"tool": "AUTO-07p (emitted eqs, JAC=1)", "failed": str(exc)[:2000]})
            demo_f90 = None if args.no_demo_f90 else _auto07p.repo_file(f"demos/{name}/{name}.f90")
            if demo_f90:
                log(f"{case}: AUTO-07p, demo equations")
                try:
                    crow.append(auto_case(case, demo_f90, src["text"], "demo .f90, JAC=0", repeat, repeat,
                                          keep=args.keep))
                except Exception as exc:
                    crow.append({"tool": "AUTO-07p (demo .f90, JAC=0)", "failed": str(exc)[:2000]})
        for r in crow:
            r["case"] = case
            if r is not ch_row and "failed" not in r:
                r["ratio_engine"] = r["engine_s"] / ch_row["engine_s"] if r.get("engine_s") else None
                r["ratio_call"] = r["call_s"] / ch_row["call_s"]
                r["ratio_exe"] = r["exe_s"] / ch_row["call_s"] if r.get("exe_s") else None
        rows += crow
        res["cases"][case] = crow

    if "exp" in cases:
        log("exp: coathanger factorisation budget")
        res["exp_budget"] = exp_budget(sources["exp"]["path"], repeat)

    head = ["problem", "tool", "runs", "steps", "engine s", "call s", "exe s", "AUTO/ch engine",
            "AUTO/ch call", "error"]
    lines = []
    for r in rows:
        if "failed" in r:
            lines.append([r["case"], r["tool"], "failed", r["failed"].splitlines()[-1][:60] if r["failed"] else "",
                          "", "", "", "", "", ""])
            continue
        lines.append([r["case"], r["tool"], str(r.get("runs", 1)), str(r["steps"]), fmt(r.get("engine_s")),
                      fmt(r.get("call_s")), fmt(r.get("exe_s")), fmt(r.get("ratio_engine"), "{:.2f}"),
                      fmt(r.get("ratio_call"), "{:.2f}"), fmt(r.get("error"), "{:.2e}")])
    w = [max(len(x) for x in col) for col in zip(head, *lines)]
    print()
    print("  ".join(h.rjust(n) for h, n in zip(head, w)))
    print("  ".join("-" * n for n in w))
    for ln in lines:
        print("  ".join(x.rjust(n) for x, n in zip(ln, w)))
    print()
    print("engine: coathanger RunStats.seconds (Fortran call only) / AUTO's own 'Total Time' (3 digits);")
    print("call: wall time of coathanger.run / of run() in an AUTO Python script; exe: AUTO's NAME.exe")
    print("run directly with fort.2 (process start included). steps: points computed (sum over runs).")
    print("error: exp |LP - 3.513830719125161|; bvp max_k |BP_k - k|, k = 1..5. AUTO's values are")
    print("read from its s-file, which has 11 significant digits (a floor of ~1e-10 on its errors).")
    if res.get("exp_budget"):
        print()
        print("coathanger on exp: where the factorisations go (engine s = RunStats.seconds, best of "
              f"{repeat})")
        hb = ["variant", "steps", "Newton", "factorisations", "engine s", "fold error"]
        lb = [[r["variant"], str(r["steps"]), str(r["newton"]), str(r["factorisations"]), fmt(r["engine_s"]),
               fmt(r["lp_error"], "{:.2e}")] for r in res["exp_budget"]]
        wb = [max(len(x) for x in col) for col in zip(hb, *lb)]
        print("  ".join(h.rjust(n) for h, n in zip(hb, wb)))
        print("  ".join("-" * n for n in wb))
        for ln in lb:
            print("  ".join(x.rjust(n) for x, n in zip(ln, wb)))
        print()
    for case in cases:
        c = res["cases"][case]
        for r in c:
            if r.get("compile_and_first_s") is not None:
                print(f"  {case} {r['tool']}: first run (compile + run) {r['compile_and_first_s']:.3f} s")
    shutil.rmtree(workroot, ignore_errors=True)
    res["seconds"] = time.perf_counter() - t_start
    res["machine"]["loadavg_end"] = os.getloadavg()
    res["machine"]["busy_after"] = busy_fraction()
    print(f"# total {res['seconds']:.1f} s, load at the end {os.getloadavg()[0]:.2f}, "
          f"{100 * (res['machine']['busy_after'] or 0):.0f}% busy just after")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1, default=str))
        print(f"# wrote {args.json}")


if __name__ == "__main__":
    main()
