#!/usr/bin/env python3
"""fig04 as the scene computes it against AUTO-07p at its best, at equal accuracy.

    python benchmarks/fig04_vs_auto07p.py [--repeat N] [--quick] [--level E] [--json PATH]

coathanger: ``coathanger.scenes.fig04.compute({})`` at the scene's defaults
(its own strategy: per-branch meshes, long helical steps, the straight
branch in pieces), timed by the wall clock around ``compute`` (the Python
front and the checks against the exact helices included), which is what
the ratio uses; the process's CPU time and the sum of ``RunStats.seconds``
are printed too (that sum counts the time the helical branches' threads
wait for each other: with a serial BLAS the engine calls take turns, see
``engine.engine_calls``, so it exceeds the wall time).

AUTO-07p (Debian 0.9.2, the rod's equations emitted by coathanger, JAC=1,
OMP_NUM_THREADS=1): the same diagram (straight rod, six BPs, ISW=-1 at
each, centring restart, branch to r = 0.99/(n pi)) over a ladder of
settings, and the cheapest that reaches the error level is "AUTO tuned":

* uniform meshes NTST x NCOL (16 x 6, 16 x 7, 20 x 6, 24 x 6) for every
  run, and the scene's own per-branch mesh (NTST = 5 n on b_n, NCOL 7,
  from the centring restart on: AUTO's
  switch at a BP does not leave the straight rod on another mesh; the
  straight branch at NTST 16, NCOL 6; ``perbranch``);
* helical steps DS/DSMAX 0.02/0.2 (the driver's) and the scene's 0.3/1.6 with
  ITNW 12 (AUTO's step control also grows the step on few iterations);
* the straight branch at DS 1, DSMAX 150.

Errors against Appendix B: the largest | |r(B)| - r_n(B) | over every point
of b1..b6 (AUTO: from its b-file's 11 digits, which floor it near 8e-11)
and the largest relative BP error (AUTO's floor 5.7e-10). "Equal accuracy":
AUTO's r error at most LEVEL (default 1e-10, the scene's aim; coathanger's
own is printed, far below it).

Timing: best of --repeat, the tools taking turns; AUTO engine time = the
sum of its "Total Time" lines (3 digits, AUTO's wall clock around its
continuation). The load average is printed
before and after each setting: trust ratios taken on a quiet machine.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import rod_work_precision as rwp  # noqa: E402
from _common import busy_fraction, write_json  # noqa: E402

from coathanger import engine  # noqa: E402
from coathanger.rod import exact  # noqa: E402
from coathanger.scenes import fig04  # noqa: E402

PI = math.pi

AUTO_BODY = r'''
import math
NBP = 6
BSTOP = {bstop!r}
MESH = {mesh!r}
STRAIGHT = {straight!r}
DS, DSMAX, ITNW = {ds!r}, {dsmax!r}, {itnw!r}
PI = math.pi
info = {{"runs_named": [], "bps": [], "errors": []}}
def timed(name, *a, **kw):
    r = _timed(*a, **kw)
    info["runs_named"].append(name)
    return r
try:
    st = timed("straight", e="rod", c="rod", NTST=STRAIGHT[0], NCOL=STRAIGHT[1])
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
        try:
            bp = st("BP%d" % n)
            Bn = abs(bp["B"])
            ntst, ncol = MESH[n - 1]
            thl = {{1: 1.0 / Bn ** 2}}
            thu = {{4: 1.0 / Bn ** 2, 5: 1.0 / Bn ** 2, 6: 1.0 / Bn ** 2,
                   7: 1.0 / (n * PI) ** 2, 8: 1.0 / (n * PI) ** 2, 9: 1.0 / (n * PI) ** 2}}
            # (AUTO's switch needs the BP's own mesh: the new mesh from the centring restart on)
            lv = timed("leave%d" % n, bp, ISW=-1, DS=0.05, DSMAX=0.05, NMX=3, ISP=0, ILP=0,
                       THL=thl, THU=thu, STOP=[], ITNW=ITNW)
            s0 = lv(lv.getLabels()[-1])
            hb = timed("b%d" % n, s0, ISW=1, PAR={{8: 1.0}}, ICP=[1, 11, 12], RL1=BSTOP[n - 1],
                       DS=DS, DSMAX=DSMAX, NMX=400, ISP=0, ILP=0, THL=thl, THU=thu, STOP=[],
                       NTST=ntst, NCOL=ncol, ITNW=ITNW)
            save(hb, "b%d" % n)
        except Exception as exc:
            info["errors"].append("b%d: %s: %s" % (n, type(exc).__name__, exc))
except Exception as exc:
    info["errors"].append("straight: %s: %s" % (type(exc).__name__, exc))
_emit(**info)
'''


def auto_settings(quick):
    """(name, straight mesh, per-branch meshes, DS, DSMAX, ITNW) of AUTO's ladder."""
    per = [(5 * n, 7) for n in range(1, 7)]
    uniform = [(16, 6), (16, 7), (20, 6), (24, 6)] if not quick else [(16, 7)]
    out = []
    for ds, dsmax, itnw in ((0.02, 0.2, 9), (0.3, 1.6, 12)):
        out.append((f"perbranch 5n x 7, DSMAX {dsmax}", (16, 6), per, ds, dsmax, itnw))
        for ntst, ncol in uniform:
            out.append((f"{ntst} x {ncol}, DSMAX {dsmax}", (ntst, ncol), [(ntst, ncol)] * 6, ds, dsmax,
                        itnw))
    return out


class AutoFig04(rwp.AutoRod):
    def run(self, straight, mesh, ds, dsmax, itnw):
        from coathanger.autofiles import read_b
        for f in self.dir.glob("[bsd].*"):
            f.unlink()
        (self.dir / "c.rod").write_text(rwp.auto_constants(16, 6))
        body = AUTO_BODY.format(bstop=[rwp.b_stop(n) for n in range(1, 7)], mesh=mesh, straight=straight, ds=ds,
                                dsmax=dsmax, itnw=itnw)
        data = self.auto.run_script(self.dir, body)
        totals, walls = data["total_times"], data["runs"]
        engine_s = sum(totals) if len(totals) == len(walls) else float("nan")
        msgs = list(data["errors"])
        bps = [float(b) for b in data["bps"]]
        rerr, steps = [], 0
        for n in range(1, len(bps) + 1):
            path = self.dir / f"b.b{n}"
            if not path.exists():
                rerr.append(float("nan"))
                continue
            b = read_b(path)[0]
            B, r = b["B"][1:], np.hypot(b["x0"], b["y0"])[1:]  # row 0: the unconverged restart point
            rerr.append(float(rwp.r_errors(n, B, r).max()))
            steps += len(b) - 1
            if b.ty_names[-1] != "EP":
                msgs.append(f"b{n} ended {b.ty_names[-1]}")
        row = {"engine": engine_s, "wall": sum(walls), "messages": msgs, "helix_steps": steps}
        row.update(rwp.summarise(bps, rerr, steps))
        return row


def coathanger_scene():
    """fig04.compute({}): wall and CPU seconds, RunStats seconds summed, counts, errors."""
    tot = {"engine": 0.0, "factorisations": 0, "steps": 0, "newton": 0}
    original = engine.run_engine

    def counting(*a, **k):
        out = original(*a, **k)
        st = out[1]
        tot["engine"] += st.seconds
        tot["factorisations"] += st.factorisations
        tot["steps"] += st.steps
        tot["newton"] += st.newton
        return out

    engine.run_engine = counting
    try:
        c0, w0 = time.process_time(), time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = fig04.compute({})
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    finally:
        engine.run_engine = original
    rerr = [float(rwp.r_errors(b["n"], b["B"], b["r"]).max()) for b in res["branches"]]
    row = {**tot, "cpu": cpu, "wall": wall, "warnings": res["warnings"],
           "max_state_error": res["max_state_error"], "max_profile_error": res["max_profile_error"],
           "max_bp_err": max(abs(e) for e in res["branch_point_rel_error"]),
           "max_r_err": max(rerr), "r_err": rerr}
    return row


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--quick", action="store_true", help="fewer AUTO settings")
    p.add_argument("--level", type=float, default=1e-10, help="r error AUTO must reach")
    p.add_argument("--json")
    a = p.parse_args(argv)
    print(f"# fig04: coathanger's scene vs AUTO-07p tuned (OMP_NUM_THREADS=1, best of {a.repeat}); "
          f"load {os.getloadavg()[0]:.2f}, busy {100 * (busy_fraction() or 0):.0f} %")
    coathanger_scene()   # the extension and problem loaded once (not timed)
    auto = AutoFig04()
    ch_runs, au_rows = [], []
    for name, straight, mesh, ds, dsmax, itnw in auto_settings(a.quick):
        load0 = os.getloadavg()[0]
        runs = []
        for _ in range(a.repeat):
            ch_runs.append(coathanger_scene())
            runs.append(auto.run(straight, mesh, ds, dsmax, itnw))
        best = min(runs, key=lambda r: r["engine"] if np.isfinite(r["engine"]) else math.inf)
        best = {**best, "name": name, "engine_all": [r["engine"] for r in runs],
                "load": [load0, os.getloadavg()[0]]}
        au_rows.append(best)
        print(f"AUTO {name:28s} engine {best['engine']:7.3f} s  r err {rwp.fmt(best['max_r_err'])}  "
              f"BP err {rwp.fmt(best['max_bp_err'])}  helix steps {best['helix_steps']:4d}  "
              f"load {best['load'][0]:.1f}-{best['load'][1]:.1f}  " + "; ".join(best["messages"])[:80])
    ch = dict(min(ch_runs, key=lambda r: r["wall"]))
    ch["wall_all"] = [r["wall"] for r in ch_runs]
    ch["cpu_best"] = min(r["cpu"] for r in ch_runs)
    ch["engine_best"] = min(r["engine"] for r in ch_runs)
    print(f"coathanger fig04 (scene defaults): compute wall {ch['wall']:.3f} s (best of {len(ch_runs)}), "
          f"CPU {ch['cpu_best']:.3f} s, summed RunStats {ch['engine_best']:.3f} s; "
          f"r err {ch['max_r_err']:.2e}, BP err {ch['max_bp_err']:.2e}, "
          f"state {ch['max_state_error']:.2e}, profile {ch['max_profile_error']:.2e}; "
          f"{ch['steps']} steps, {ch['newton']} Newton, {ch['factorisations']} factorisations")
    ok = [r for r in au_rows if r["max_r_err"] is not None and r["max_r_err"] <= a.level
          and np.isfinite(r["engine"])]
    out = {"coathanger": ch, "auto": au_rows, "level": a.level, "load_end": os.getloadavg()[0]}
    if ok:
        tuned = min(ok, key=lambda r: r["engine"])
        out["auto_tuned"] = tuned["name"]
        out["ratio"] = tuned["engine"] / ch["wall"]
        print(f"AUTO tuned at r error <= {a.level:g}: {tuned['name']}, {tuned['engine']:.3f} s; "
              f"AUTO / coathanger = {out['ratio']:.1f} (load now {out['load_end']:.1f})")
    else:
        print(f"no AUTO setting reached r error <= {a.level:g}")
    if a.json:
        write_json(a.json, out)


if __name__ == "__main__":
    main()
