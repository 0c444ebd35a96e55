"""docs/reliability.md is rendered from tests/reliability_cases.py, and every
case names a test that exists."""

import ast
import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load(path, name):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


TABLE = _load(ROOT / "tools" / "reliability_table.py", "reliability_table")
CASES = TABLE.cases()


def test_the_document_is_rendered_from_the_case_list():
    problems = TABLE.check()
    assert not problems, "re-render with `python tools/reliability_table.py`:\n" + "\n".join(problems)


@pytest.mark.parametrize("case", CASES, ids=[c.test.split("::")[-1] for c in CASES])
def test_every_case_names_an_existing_test(case):
    """The file and the test function exist (parameter ids are checked when
    the table is rendered: a case whose test was not collected reads 'not
    collected' there)."""
    path, _, name = case.test.partition("::")
    assert name, f"{case.test}: give a node id file::test"
    source = ROOT / path
    assert source.exists(), case.test
    func = name.split("[", 1)[0]
    defined = {n.name for n in ast.walk(ast.parse(source.read_text())) if isinstance(n, ast.FunctionDef)}
    assert func in defined, f"{case.test}: no function {func} in {path}"
    assert case.area and case.case and case.command and case.expected


def test_the_rendered_table_reports_no_failure():
    """The outcomes written into the document are all passes (or skips with a reason)."""
    text = (ROOT / "docs" / "reliability.md").read_text()
    block = text.split(TABLE.BEGIN, 1)[1].split(TABLE.END, 1)[0]
    rows = [ln for ln in block.splitlines() if ln.startswith("| ") and not ln.startswith("| Area")]
    assert len(rows) == len(CASES)
    for row in rows:
        observed = row.rstrip(" |").rsplit(" | ", 1)[-1]
        assert observed.startswith(("passed", "skipped (")), row
