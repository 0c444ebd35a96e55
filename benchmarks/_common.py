"""What the benchmark scripts share: machine load and JSON output."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path


def busy_fraction(interval=0.5):
    """Fraction of the machine's CPU time that was busy over `interval` seconds (/proc/stat).

    On these small VMs the vCPUs share a physical core: a busy neighbour slows even the CPU
    time of a benchmark (by up to 2x here), so the tables record it."""
    def snap():
        with open("/proc/stat") as fh:
            v = [int(x) for x in fh.readline().split()[1:]]
        return sum(v[:8]), v[3] + (v[4] if len(v) > 4 else 0)
    try:
        t0, i0 = snap()
        time.sleep(interval)
        t1, i1 = snap()
    except OSError:
        return None
    return 1.0 - (i1 - i0) / max(t1 - t0, 1)


def write_json(path, out):
    """Every number of a benchmark, machine-readable (numpy scalars as numbers), written
    atomically (a temporary file beside it, then renamed)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1, default=lambda x: x.item() if hasattr(x, "item") else str(x))
    os.replace(tmp, path)
    print(f"wrote {path}")
