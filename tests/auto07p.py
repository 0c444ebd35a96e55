"""Debian's AUTO-07p side by side: where it is, whether it is usable, how to run it.

The one definition for the tests (through the fixtures of ``conftest.py``) and
the benchmarks (``benchmarks/_auto07p.py`` adds timing on top).

AUTO-07p 0.9.2's Python layer needs numpy < 1.24, so it runs in its own
virtual environment, apart from the project's numpy:

* ``COATHANGER_AUTO07P_VENV``: that environment (default ``.venv-auto07p`` in
  the clone, made by ``tools/install.sh`` / ``tools/setup_auto07p_venv.sh``);
* ``COATHANGER_AUTO07P_DIR``: AUTO-07p's installation (default
  ``/usr/lib/auto-07p``, Debian's package ``auto-07p``).

Results never come back through a tool's stdout, which the tool writes to as
well (in a numpy-only venv AUTO's Python layer prints "Could not import
plotting modules..." there): a script writes its result to a file named by the
caller, and the caller reads that file.
"""

from __future__ import annotations

import functools
import json
import os
import re
import shutil
import subprocess
import tempfile
import textwrap
from pathlib import Path
from typing import Optional

REPO = Path(__file__).resolve().parents[1]
AUTO_DIR = Path(os.environ.get("COATHANGER_AUTO07P_DIR", "/usr/lib/auto-07p"))
AUTO_VENV = Path(os.environ.get("COATHANGER_AUTO07P_VENV", str(REPO / ".venv-auto07p")))
AUTO_PYTHON = AUTO_VENV / "bin" / "python"
AUTO_PYTHON_DIR = AUTO_DIR / "python"                       # holds the package ``auto``
AUTO_BINDINGS = AUTO_PYTHON_DIR / "auto" / "interactiveBindings.py"
#: set (CI does) to make a missing AUTO-07p a test failure instead of a skip
REQUIRE_ENV = "COATHANGER_REQUIRE_AUTO07P"


class AutoUnavailable(RuntimeError):
    """AUTO-07p (or its Python environment) is not installed here."""


class AutoFailed(RuntimeError):
    """An AUTO-07p script ran and failed, or wrote no result."""


@functools.lru_cache(maxsize=None)
def why_no_python() -> Optional[str]:
    """Why AUTO's Python layer (its parsers) cannot run here, or None if it can."""
    if not AUTO_BINDINGS.exists():
        return f"AUTO-07p's Python layer not found at {AUTO_BINDINGS} (Debian: apt-get install auto-07p)"
    if not os.access(AUTO_PYTHON, os.X_OK):
        return (f"AUTO-07p's Python environment {AUTO_VENV} not found (COATHANGER_AUTO07P_VENV): "
                "create it with tools/setup_auto07p_venv.sh (AUTO 0.9.2 needs numpy<1.24)")
    res = subprocess.run([str(AUTO_PYTHON), "-c", "import numpy; print(numpy.__version__)"],
                         capture_output=True, text=True, env=env(), timeout=120)
    version = res.stdout.strip().split(".")
    if res.returncode != 0 or len(version) < 2:
        return f"numpy does not import in {AUTO_VENV}: {res.stderr.strip()[-300:]}"
    if tuple(int(x) for x in version[:2]) >= (1, 24):
        return f"{AUTO_VENV} has numpy {res.stdout.strip()}; AUTO-07p 0.9.2 needs numpy<1.24"
    return None


@functools.lru_cache(maxsize=None)
def why_no_auto() -> Optional[str]:
    """Why AUTO-07p cannot compile and run a problem here, or None if it can."""
    why = why_no_python()
    if why:
        return why
    if not (AUTO_DIR / "lib" / "bvp.o").exists():
        return f"AUTO-07p's library not found under {AUTO_DIR / 'lib'}"
    if shutil.which("gfortran") is None:
        return "gfortran not on PATH (AUTO-07p compiles the equations file)"
    return None


def available() -> tuple[bool, str]:
    """(True, '') if AUTO-07p and its Python environment are usable, else (False, why)."""
    why = why_no_auto()
    return why is None, why or ""


def env() -> dict:
    """The environment AUTO runs in: one thread (its OpenMP build spins on small
    machines otherwise), none of the project's Python path."""
    e = dict(os.environ)
    e["OMP_NUM_THREADS"] = "1"
    e.pop("PYTHONPATH", None)
    e.pop("PYTHONHOME", None)
    e.pop("AUTO_DIR", None)
    return e


def _check(res: subprocess.CompletedProcess, what: str, result: Optional[Path] = None):
    if res.returncode != 0 or (result is not None and not result.exists()):
        missing = f", no result file {result}" if result is not None and not result.exists() else ""
        raise AutoFailed(f"{what} failed (exit {res.returncode}{missing}):\n"
                         f"--- stdout\n{res.stdout[-3000:]}\n--- stderr\n{res.stderr[-3000:]}")


def run_script(workdir, script: str, timeout: float = 600.0,
               name: str = "script.auto") -> subprocess.CompletedProcess:
    """Run an AUTO-07p script (AUTO's Python commands: run, load, save, ...) in
    ``workdir``; its files (b., s., d., and what the script writes) stay there.
    Raises :class:`AutoFailed` if it exits non-zero."""
    why = why_no_auto()
    if why:
        raise AutoUnavailable(why)
    workdir = Path(workdir)
    (workdir / name).write_text(script)
    res = subprocess.run([str(AUTO_PYTHON), str(AUTO_BINDINGS), name], cwd=workdir, env=env(),
                         capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=timeout)
    _check(res, f"AUTO-07p script {workdir / name}")
    return res


def run_python(code: str, *args, timeout: float = 300.0):
    """Run ``code`` with AUTO's Python layer importable (``from auto import
    parseB, parseS, parseC``) and return what it stored with ``result(obj)``
    (JSON, written to a temporary file). ``sys.argv[1:]`` are ``args``."""
    why = why_no_python()
    if why:
        raise AutoUnavailable(why)
    with tempfile.TemporaryDirectory(prefix="auto07p-py-") as tmp:
        out = Path(tmp) / "result.json"
        prelude = textwrap.dedent(f"""
            import json, sys
            sys.path[:0] = [{str(AUTO_PYTHON_DIR)!r}, {str(AUTO_PYTHON_DIR / 'auto')!r}]
            def result(obj):
                with open({str(out)!r}, "w") as fh:
                    json.dump(obj, fh)
        """)
        res = subprocess.run([str(AUTO_PYTHON), "-c", prelude + textwrap.dedent(code),
                              *(str(a) for a in args)], cwd=tmp, env=env(), capture_output=True,
                             text=True, stdin=subprocess.DEVNULL, timeout=timeout)
        _check(res, "AUTO-07p's Python layer", out)
        return json.loads(out.read_text())


_MULTIPLIER = re.compile(r"\s*(-?\d+)\s+(\d+)\s+Multiplier\s+(\d+)\s+(\S+)\s+(\S+)")


def d_file_multipliers(d_file, branch: int, pt: int):
    """AUTO-07p's printed Floquet multipliers of point ``pt`` of branch
    ``branch`` (the d-file's last block for it; 6 significant digits), as a
    complex array in AUTO's order (the trivial one first)."""
    import numpy as np
    found = []
    for ln in Path(d_file).read_text().splitlines():
        m = _MULTIPLIER.match(ln)
        if m and abs(int(m.group(1))) == abs(branch) and int(m.group(2)) == pt:
            if int(m.group(3)) == 1:
                found = []
            found.append(complex(float(m.group(4)), float(m.group(5))))
    return np.array(found)
