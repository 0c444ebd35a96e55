"""Run Debian's installed AUTO-07p on a problem in a temporary directory and time it.

Used by the benchmarks only (not part of the package); where AUTO-07p and its
venv are and how a script runs is tests/auto07p.py's (one definition, shared
with the tests). Nothing of AUTO-07p is
built or copied here: the equations file is either coathanger's own emitted
file (:func:`coathanger.symbolic.generate_auto07p`) or, optionally, an AUTO
demo file the caller reads from a local AUTO-07p checkout; AUTO's Python layer
compiles it with AUTO's own make rules against the installed library
``/usr/lib/auto-07p/lib/*.o`` (which bundles its own reference BLAS/LAPACK).

Two ways of timing are offered:

* :func:`run_script` runs an AUTO Python script with the numpy<1.24 virtual
  environment (AUTO 0.9.2's Python layer needs it for restarts):
  ``VENV/bin/python /usr/lib/auto-07p/python/auto/interactiveBindings.py
  script.auto``. The script times each ``run()`` with ``time.time()`` and
  collects AUTO's own "Total Time" lines; its numbers come back through a file
  (``bench.json``, written by ``_emit``), never through AUTO's stdout (AUTO's stopwatch around its
  continuation, ``omp_get_wtime``; printed with 3 significant digits).
* :func:`time_executable` runs the compiled ``NAME.exe`` directly with the
  constants in ``fort.2`` (a fresh run, IRS=0) and times the process
  (process start, the run and writing fort.7/8/9; no Python, no compile).

Always with ``OMP_NUM_THREADS=1`` (AUTO's OpenMP build otherwise spins on
these 2-core machines).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

# where AUTO-07p and its venv are, availability, environment, running a script:
# one definition, tests/auto07p.py (the tests use it too)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from auto07p import (AUTO_BINDINGS, AUTO_DIR, AUTO_PYTHON, AutoFailed,  # noqa: E402,F401
                     AutoUnavailable, available)
from auto07p import env as auto_env  # noqa: E402
from auto07p import run_script as _run_auto_script  # noqa: E402

#: where a local checkout of auto-07p/auto-07p may be (for its demo constants/equations)
AUTO_REPO_CANDIDATES = [os.environ.get("COATHANGER_AUTO07P_REPO", ""),
                        "/work/.mirror/auto-07p+auto-07p/repo"]

#: the file a script's ``_emit`` writes its numbers to (in its workdir), never stdout
RESULT_FILE = "bench.json"
_TOTAL = re.compile(r"Total Time\s+([0-9.Ee+-]+)")


def auto_repo() -> Optional[Path]:
    """A local git checkout of auto-07p/auto-07p, if there is one."""
    for c in AUTO_REPO_CANDIDATES:
        if c and ((Path(c) / "HEAD").exists() or (Path(c) / ".git").exists()):
            return Path(c)
    return None


def repo_file(path: str) -> Optional[str]:
    """Text of ``path`` (e.g. 'demos/exp/c.exp') from the local AUTO-07p checkout, or None."""
    repo = auto_repo()
    if repo is None:
        return None
    try:
        where = ["--git-dir", str(repo)] if (repo / "HEAD").exists() else ["-C", str(repo)]
        res = subprocess.run(["git", *where, "show", f"HEAD:{path}"], capture_output=True, text=True,
                             timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return res.stdout if res.returncode == 0 else None


def prepare(name: str, equations: str, constants: str, workdir: Optional[str] = None,
            extra: Optional[dict] = None) -> Path:
    """A directory holding ``NAME.f90`` and ``c.NAME`` (and ``extra`` {filename: text})."""
    d = Path(workdir) if workdir else Path(tempfile.mkdtemp(prefix=f"auto07p-{name}-"))
    d.mkdir(parents=True, exist_ok=True)
    (d / f"{name}.f90").write_text(equations)
    (d / f"c.{name}").write_text(constants)
    for fn, text in (extra or {}).items():
        (d / fn).write_text(text)
    return d


_PRELUDE = '''
import json, time
_bench = {"runs": []}
def _timed(*args, **kw):
    t0 = time.time()
    r = run(*args, **kw)
    _bench["runs"].append(time.time() - t0)
    return r
def _emit(**kw):
    _bench.update(kw)
    with open(''' + repr(RESULT_FILE) + ''', "w") as fh:
        json.dump(_bench, fh)
'''


def run_script(workdir: Path, body: str, timeout: float = 600.0) -> dict:
    """Run an AUTO Python script (``body``) in ``workdir``.

    The body may call ``_timed(...)`` instead of ``run(...)`` (wall time of each
    call kept in order) and must end with ``_emit(key=value, ...)``. Returns
    the emitted dict plus ``runs`` (seconds of each ``_timed`` call),
    ``total_times`` (AUTO's "Total Time" lines, in order, seconds), ``stdout``
    and ``wall`` (the whole script).
    """
    result = Path(workdir) / RESULT_FILE
    result.unlink(missing_ok=True)
    t0 = time.perf_counter()
    res = _run_auto_script(workdir, _PRELUDE + "\n" + body + "\n", timeout=timeout, name="bench.auto")
    wall = time.perf_counter() - t0
    out = res.stdout
    if not result.exists():
        raise AutoFailed(f"AUTO script in {workdir} wrote no {RESULT_FILE} (no _emit?):\n"
                         f"{out[-3000:]}\n{res.stderr[-3000:]}")
    data = json.loads(result.read_text())
    data["total_times"] = [float(x) for x in _TOTAL.findall(out)]
    data["stdout"] = out
    data["wall"] = wall
    return data


def time_executable(workdir: Path, name: str, constants: Optional[str] = None, repeat: int = 5) -> dict:
    """Run ``./NAME.exe`` (already built by a script run) with ``fort.2`` = constants; best of ``repeat``.

    Returns {'best_wall', 'walls', 'best_total_time', 'total_times'}.
    """
    workdir = Path(workdir)
    exe = workdir / f"{name}.exe"
    if not exe.exists():
        raise RuntimeError(f"{exe} does not exist: run a script first (it builds the executable)")
    text = constants if constants is not None else (workdir / f"c.{name}").read_text()
    walls, totals = [], []
    for _ in range(repeat):
        for fn in ("fort.7", "fort.8", "fort.9"):
            try:
                (workdir / fn).unlink()
            except FileNotFoundError:
                pass
        (workdir / "fort.2").write_text(text)
        t0 = time.perf_counter()
        res = subprocess.run([str(exe)], cwd=workdir, env=auto_env(), capture_output=True, text=True,
                             stdin=subprocess.DEVNULL, timeout=600)
        walls.append(time.perf_counter() - t0)
        if res.returncode != 0:
            raise RuntimeError(f"{exe} failed (exit {res.returncode}): {res.stdout[-2000:]}{res.stderr[-2000:]}")
        totals += [float(x) for x in _TOTAL.findall(res.stdout)]
    (workdir / "fort.2").unlink()
    return {"best_wall": min(walls), "walls": walls,
            "best_total_time": min(totals) if totals else None, "total_times": totals}


def auto_blas_note() -> str:
    """Which BLAS AUTO uses: its library bundles reference BLAS/LAPACK (blas.o, lapack.o)."""
    lib = Path(AUTO_DIR) / "lib"
    bundled = [p.name for p in (lib / "blas.o", lib / "lapack.o") if p.exists()]
    if bundled:
        return (f"AUTO-07p links its own bundled {' + '.join(bundled)} from {lib} "
                "(reference Fortran BLAS/LAPACK compiled -O2), not the system BLAS")
    return "AUTO-07p: BLAS unknown"
