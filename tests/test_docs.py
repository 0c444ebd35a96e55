"""The API reference (docs/) builds with Sphinx with warnings as errors.

The sources are copied to a temporary directory (autosummary writes its
generated pages beside them), the installed package is documented, and the
build must neither compile a problem nor run a computation: the problem
cache it is given stays empty, and the pages of the public API exist.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parent.parent / "docs"

for _module in ("sphinx", "numpydoc", "myst_parser"):
    pytest.importorskip(_module, reason=f"{_module} not installed (the 'docs' extra: pip install '.[docs]')")


def test_reference_builds_without_warnings(tmp_path):
    src = tmp_path / "docs"
    shutil.copytree(DOCS, src, ignore=shutil.ignore_patterns("_build", "generated"))
    out = tmp_path / "html"
    cache = tmp_path / "cache"
    cache.mkdir()
    env = dict(os.environ, COATHANGER_CACHE=str(cache), MPLBACKEND="Agg")
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", "-q", str(src), str(out)],
        capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, f"sphinx-build failed:\n{proc.stdout}\n{proc.stderr}"
    # numpydoc reports a docstring it cannot parse (an unknown section) as a Python
    # warning, which -W does not catch
    assert "numpydoc" not in proc.stderr, proc.stderr
    assert list(cache.iterdir()) == [], "building the reference compiled a problem"

    generated = out / "api" / "generated"
    for page, anchor in [
            ("coathanger.runner.html", 'id="coathanger.runner.run"'),
            ("coathanger.autofiles.html", 'id="coathanger.autofiles.save"'),
            ("coathanger.autofiles.html", 'id="coathanger.autofiles.load"'),
            ("coathanger.symbolic.model.html", 'id="coathanger.symbolic.model.Model"'),
            ("coathanger.results.html", 'id="coathanger.results.BifurcationDiagram"'),
            ("coathanger.sweep.html", 'id="coathanger.sweep.sweep"'),
            ("coathanger.rod.exact.html", 'id="coathanger.rod.exact.helix"'),
            ("coathanger.cli.html", 'id="module-coathanger.cli"'),
            ("coathanger.scenes.fig04.html", 'id="module-coathanger.scenes.fig04"')]:
        assert anchor in (generated / page).read_text(encoding="utf-8"), (page, anchor)
    for note in DOCS.glob("*.md"):
        assert (out / note.with_suffix(".html").name).is_file(), note.name
