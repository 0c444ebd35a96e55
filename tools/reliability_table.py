"""Render docs/reliability.md from tests/reliability_cases.py.

    python tools/reliability_table.py           # run the cases' tests, write the table
    python tools/reliability_table.py --check   # is the document rendered from the list?

The "Observed" column is what pytest reported for each case's test when the
table was rendered (a case naming a function without [...] covers all its
parameters: passed only if every one passed).
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "reliability.md"
BEGIN, END = "<!-- table: begin -->", "<!-- table: end -->"
COLUMNS = ("Area", "Case", "Command", "Expected outcome", "Test")


def cases():
    """The reliability cases, tests/reliability_cases.py's ``CASES``.

    Returns
    -------
    list
        The cases (area, case, command, expected, test).
    """
    spec = importlib.util.spec_from_file_location("reliability_cases", ROOT / "tests" / "reliability_cases.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.CASES


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def rows(observed=None) -> list[str]:
    """The table's lines.

    Parameters
    ----------
    observed : dict of str to str, optional
        {test id: outcome}; when given, an Observed column is added.

    Returns
    -------
    list of str
        The header, the rule and one line per case (Markdown pipe table).
    """
    head = COLUMNS + (("Observed",) if observed is not None else ())
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for c in cases():
        cells = [c.area, c.case, f"`{c.command}`", c.expected, f"`{c.test}`"]
        if observed is not None:
            cells.append(observed.get(c.test, "not run"))
        out.append("| " + " | ".join(_cell(x) for x in cells) + " |")
    return out


def _strip_observed(line: str) -> str:
    # the table without its last column, for --check
    if not line.startswith("|"):
        return line
    cells = line.strip().strip("|").split(" | ") if not line.startswith("|-") else None
    if cells is None:
        return "|" + "---|" * len(COLUMNS)
    return "| " + " | ".join(cells[:len(COLUMNS)]).strip() + " |"


def run_tests() -> dict[str, str]:
    """Run every case's test once with pytest and collect the outcomes.

    A case naming a function without [...] covers all its parameters: passed
    only if every one passed.

    Returns
    -------
    dict of str to str
        {case test id: outcome} ('passed', 'FAILED', 'skipped (why)', 'not
        collected', or a count of those that did not pass).
    """
    ids = sorted({c.test for c in cases()})
    with tempfile.TemporaryDirectory() as tmp:
        xml = os.path.join(tmp, "junit.xml")
        subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                        f"--junitxml={xml}", *ids], cwd=ROOT)
        results = {}
        for tc in ET.parse(xml).getroot().iter("testcase"):
            module = tc.get("classname").replace(".", "/") + ".py"
            node = f"{module}::{tc.get('name')}"
            kind = next((child.tag for child in tc if child.tag in ("failure", "error", "skipped")), "passed")
            if kind == "skipped":
                child = tc.find("skipped")
                kind = f"skipped ({child.get('message', '').removeprefix('Skipped: ')})"
            elif kind != "passed":
                kind = "FAILED"
            results[node] = kind
    observed = {}
    for test in ids:
        if "[" in test:
            observed[test] = results.get(test, "not collected")
            continue
        got = [v for k, v in results.items() if k == test or k.startswith(test + "[")]
        if not got:
            observed[test] = "not collected"
        elif len(got) == 1:
            observed[test] = got[0]
        elif all(v == "passed" for v in got):
            observed[test] = "passed" + (f" ({len(got)} cases)" if len(got) > 1 else "")
        else:
            bad = sum(v != "passed" for v in got)
            observed[test] = f"{len(got) - bad} passed, {bad} not: " + \
                ", ".join(sorted({v for v in got if v != 'passed'}))
    return observed


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def render(observed) -> str:
    """The document with its table rendered from the cases and their outcomes.

    Parameters
    ----------
    observed : dict of str to str
        {test id: outcome}, as :func:`run_tests` returns.

    Returns
    -------
    str
        The whole of docs/reliability.md, the table between its markers stamped
        with the date and commit.
    """
    text = DOC.read_text() if DOC.exists() else f"# Reliability\n\n{BEGIN}\n{END}\n"
    before, rest = text.split(BEGIN, 1)
    _, after = rest.split(END, 1)
    stamp = (f"Rendered {datetime.date.today().isoformat()} at commit {_commit()} by "
             "`python tools/reliability_table.py`; do not edit the table by hand.")
    table = "\n".join([stamp, ""] + rows(observed))
    return f"{before}{BEGIN}\n{table}\n{END}{after}"


def check() -> list[str]:
    """The differences between the document's table and the case list (Observed ignored).

    Returns
    -------
    list of str
        One line per difference; empty when the document is rendered from the
        list.
    """
    text = DOC.read_text()
    if BEGIN not in text or END not in text:
        return [f"{DOC}: no {BEGIN} ... {END} block"]
    block = text.split(BEGIN, 1)[1].split(END, 1)[0]
    have = [_strip_observed(ln) for ln in block.splitlines() if ln.startswith("|")]
    want = rows()
    if have == want:
        return []
    missing = [w for w in want if w not in have]
    extra = [h for h in have if h not in want]
    return [f"not in {DOC.name}: {m}" for m in missing] + [f"not in the case list: {e}" for e in extra] \
        or ["the rows are in another order"]


def main(argv=None) -> int:
    """Render docs/reliability.md, or with --check compare it with the case list.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0; with --check 1 when the document differs.
    """
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="only check the document against the case list")
    a = p.parse_args(argv)
    if a.check:
        problems = check()
        for line in problems:
            print(line)
        return 1 if problems else 0
    DOC.write_text(render(run_tests()))
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
