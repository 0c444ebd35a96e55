"""fig04 end to end: `coathanger scene fig04` as a user runs it (a fresh
process, wall clock and the process's CPU time), and the same steps split
in a fresh process: interpreter start, imports (coathanger, the extension,
the scene), the computation, drawing (matplotlib import included),
writing the JSON (and whether the scene imported sympy: a built-in
problem needs none).

    python benchmarks/fig04_end_to_end.py [--repeat N]

CPU seconds are the better measure on a loaded machine; the load average is
printed with each run."""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

SPLIT = r"""
import json, os, sys, time
t = {}
c0, w0 = time.process_time(), time.perf_counter()
def mark(name):
    global c0, w0
    c, w = time.process_time(), time.perf_counter()
    t[name] = (c - c0, w - w0)
    c0, w0 = c, w
import coathanger, coathanger.core
mark("import coathanger + extension")
from coathanger.scenes import fig04, _scene
mark("import the scene")
result = fig04.compute({})
mark("compute")
sympy_used = "sympy" in sys.modules
out = sys.argv[1]
fig04.draw(result, os.path.join(out, "fig04.png"))
mark("draw (matplotlib import included)")
with open(os.path.join(out, "fig04.json"), "w") as f:
    json.dump(result, f, default=float)
mark("write JSON")
print(json.dumps({"parts": t, "sympy": sympy_used}))
"""


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(cmd):
    c0, w0 = children_cpu(), time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return time.perf_counter() - w0, children_cpu() - c0, p.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args()
    exe = os.path.join(os.path.dirname(sys.executable), "coathanger")
    with tempfile.TemporaryDirectory() as out:
        for rep in range(a.repeat):
            load = os.getloadavg()[0]
            wall, cpu, _ = timed([exe, "scene", "fig04", "--out", out, "--quiet"])
            print(f"run {rep}: `coathanger scene fig04`: wall {wall:.2f} s, CPU {cpu:.2f} s (load {load:.1f})")
            wall, cpu, txt = timed([sys.executable, "-c", SPLIT, out])
            base, _, _ = timed([sys.executable, "-c", "pass"])
            res = json.loads(txt.strip().splitlines()[-1])
            print(f"  split (fresh process: wall {wall:.2f} s, CPU {cpu:.2f} s; bare interpreter {base:.2f} s wall; "
                  f"sympy imported: {res['sympy']}):")
            for k, (c, w) in res["parts"].items():
                print(f"    {k:38s} CPU {c:6.2f} s  wall {w:6.2f} s")


if __name__ == "__main__":
    main()
