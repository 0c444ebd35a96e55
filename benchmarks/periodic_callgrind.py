#!/usr/bin/env python3
"""Periodic orbits (IPS=2): instructions per point, coathanger against AUTO-07p, by callgrind.

Instruction counts are repeatable on a loaded machine, where times are not.
Each case is the setting of ``periodic_vs_auto07p.py`` (the demo's constants
file with NTST, the UZ and UZSTOP overrides; AUTO with JAC=1 on coathanger's
emitted equations), run once per tool under ``valgrind --tool=callgrind``:

* coathanger: the instructions inside the engine's ``run_branch`` (collected
  only there), per row of the branch; the IPS=1 runs that find ab's and
  tor's Hopf points are counted apart (``--pre``) and subtracted;
* AUTO-07p: the instructions inside its ``CNRLBV`` (the continuation,
  writing fort.7/8/9 included), per row; the executable is run directly
  (a wrapper in place of NAME.exe runs it under valgrind).

    python benchmarks/periodic_callgrind.py tor:25 ab:20 lor:10 chain:20:6

Needs valgrind; AUTO-07p as for the other comparisons
(COATHANGER_AUTO07P_VENV). A benchmark, not a test; about 30 s per case
and tool.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))

import periodic_vs_auto07p as B  # noqa: E402

DEMOS = HERE.parent / "demos"


def child(name, ntst, ndim, pre, workdir):
    """One coathanger run (under valgrind, collecting in run_branch only); prints the rows."""
    import coathanger as ch
    D = str(DEMOS) + "/"
    over = None if name == "chain" else B.demo_overrides(name, ntst, None)
    if name == "tor":
        start = ch.run("tor", c=D + "c.tor.1")("HB")[0]
    elif name == "ab":
        s = ch.run("ab", c=D + "c.ab.1")
        start = ch.run(s.solutions[5], c=D + "c.ab.2")("HB")[0]
    if pre:
        print("rows 0")
        return
    if name in ("tor", "ab"):
        d = ch.run(start, c=D + B.DEMO_CASES[name]["constants"], **over)
    elif name == "lor":
        from coathanger.problems.lor import write_starting_orbit
        write_starting_orbit(Path(workdir) / "lor.dat")
        shutil.copy(DEMOS / "c.lor.1", Path(workdir) / "c.lor.1")
        d = ch.run("lor", c=str(Path(workdir) / "c.lor.1"), **over)
    else:
        dat = Path(workdir) / "chain.dat"
        B.write_chain_orbit(dat, ndim)
        d = ch.run(B.chain_model(ndim), dat=dat, **dict(B.CHAIN_CONSTANTS, NTST=ntst))
    print(f"rows {len(d.branches[0])}")


def inclusive(outfile, function):
    """Instructions inside ``function`` (inclusive) from a callgrind output file."""
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", outfile],
                          capture_output=True, text=True, check=True).stdout
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+)\s+\(.*\)\s+\S*:" + re.escape(function) + r"\s", line)
        if m:
            return int(m.group(1).replace(",", ""))
    raise RuntimeError(f"{function} not in {outfile}")


def coathanger_count(name, ntst, ndim, pre, workdir):
    out = Path(workdir) / f"cg.ch.{name}.{ntst}.{ndim}.{int(pre)}"
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", "--collect-atstart=no",
           "--toggle-collect=__continuation_MOD_run_branch", sys.executable, __file__, "--child",
           name, str(ntst), str(ndim), str(int(pre)), str(workdir)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    m = re.search(r"rows (\d+)", res.stdout)
    if res.returncode != 0 or not m:
        raise RuntimeError(f"coathanger {name} failed:\n{res.stdout[-2000:]}\n{res.stderr[-2000:]}")
    m2 = re.search(r"Collected : (\d+)", res.stderr)
    return int(m2.group(1)), int(m.group(1))


def auto_count(name, ntst, ndim, root):
    if name == "chain":
        a = B.auto_chain_dir(ndim, root)
    else:
        a = B.auto_demo_dirs(root)[name]
    exe, real = a.dir / f"{a.name}.exe", a.dir / f"{a.name}.real"
    exe.rename(real)
    out = Path(root) / f"cg.auto.{name}.{ntst}.{ndim}"
    exe.write_text(f"#!/bin/sh\nexec valgrind --tool=callgrind --callgrind-out-file={out} {real} \"$@\"\n")
    exe.chmod(0o755)
    if name == "chain":
        rows = B.auto_chain(a, ndim, ntst)["points"]
    else:
        over = {**B.demo_overrides(name, ntst, None), "JAC": 1}
        start = {"ab": "loadbd('hb')('HB1'), ", "tor": "loadbd('hb')('HB1'), ", "lor": "e='lor', "}[name]
        d, _ = a.timed(start, B.DEMO_CASES[name]["constants"][2:], over)
        rows = len(d.branches[0])
    return inclusive(str(out), "__bvp_MOD_cnrlbv"), rows


def main(argv=None):
    if argv is None and len(sys.argv) > 1 and sys.argv[1] == "--child":
        name, ntst, ndim, pre, workdir = sys.argv[2:7]
        return child(name, int(ntst), int(ndim), pre == "1", workdir)
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("cases", nargs="+", help="demo:NTST (ab, lor, tor) or chain:NTST:NDIM")
    p.add_argument("--no-auto", action="store_true", help="coathanger only")
    a = p.parse_args(argv)
    if shutil.which("valgrind") is None:
        p.error("valgrind not found")
    ok, why = (False, "--no-auto") if a.no_auto else B._auto07p.available()
    print(f"# instructions per point (callgrind); load {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs "
          "(counts do not depend on it)")
    if not ok:
        print(f"# AUTO-07p not run: {why}")
    root = Path(tempfile.mkdtemp(prefix="cyc-callgrind-"))
    print(f"{'case':>14}  {'coathanger M/pt':>15}  {'AUTO M/pt':>9}  {'ratio':>5}")
    for case in a.cases:
        parts = case.split(":")
        name, ntst = parts[0], int(parts[1])
        ndim = int(parts[2]) if name == "chain" else 0
        if name not in ("ab", "lor", "tor", "chain"):
            p.error(f"unknown case {case!r}")
        work = Path(tempfile.mkdtemp(dir=root))
        total, rows = coathanger_count(name, ntst, ndim, False, work)
        pre = coathanger_count(name, ntst, ndim, True, work)[0] if name in ("ab", "tor") else 0
        ch_pp = (total - pre) / rows / 1e6
        au = ""
        if ok:
            t, r = auto_count(name, ntst, ndim, Path(tempfile.mkdtemp(dir=root)))
            au_pp = t / r / 1e6
            au = f"{au_pp:9.2f}  {ch_pp / au_pp:5.2f}"
        print(f"{case:>14}  {ch_pp:15.2f}  {au}", flush=True)
    shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
