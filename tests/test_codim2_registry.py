"""The ISW = 2 registry (coathanger.codim2.registry): the lookup by (IPS, point
type), its refusals, and a handler registered in the table run by the runner
with its check."""

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import coathanger as ch
from coathanger import equilibria, runner
from coathanger.codim2 import ExtendedRun, Request
from coathanger.codim2.registry import HANDLERS, handler
from coathanger.errors import RunError

DEMOS = Path(__file__).resolve().parents[1] / "demos"
C1, C2 = DEMOS / "c.ab.1", DEMOS / "c.ab.2"


def point(kind):
    return SimpleNamespace(ty_name=kind)


def test_lookup_by_problem_and_point_type():
    assert handler(4, point("LP")) is HANDLERS[(4, "LP")]
    assert handler(1, point("HB")) is HANDLERS[(1, "HB")]


@pytest.mark.parametrize("ips, given, text", [
    (4, None, "ISW = 2 for a BVP continues a special point in two parameters: restart from an LP, "
              "a BP or an HB (IRS = its label), not a fresh start"),
    (4, point(""), "not a regular point"),
    (4, point("UZ"), "not a UZ"),
    (1, point("BP"), "ISW = 2 for equilibria continues a special point in two parameters: restart "
                     "from an LP or an HB (IRS = its label), not a BP"),
    (3, point("LP"), "ISW = 2 for IPS = 3: no special point of IPS = 3 is continued"),
])
def test_refusals_name_what_is_continued(ips, given, text):
    with pytest.raises(RunError) as info:
        handler(ips, given)
    assert text in str(info.value)


@pytest.fixture(scope="module")
def ab_lp():
    start = ch.run("ab", c=str(C1))
    return ch.run(start.solutions[5], c=str(C2))("LP")[0]


def test_a_registered_handler_is_run_with_its_check(ab_lp, monkeypatch):
    """A handler put in the table (as a new one is) gets the runner's loader
    and run, and the runner carries out its run and then its check."""
    seen = {}

    def wrapped(request):
        assert isinstance(request, Request) and request.point is ab_lp
        assert request.load_problem is runner.problem and request.run is runner.run
        ext = equilibria.special_point_locus(request)
        return ext._replace(check=lambda d: seen.setdefault("diagram", d))

    kw = dict(c=str(C2), ISW=2, ICP=[1, 2], NMX=20, STOP=[])
    plain = ch.run(ab_lp, **kw)
    monkeypatch.setitem(HANDLERS, (1, "LP"), wrapped)
    got = ch.run(ab_lp, **kw)
    assert seen["diagram"] is got
    np.testing.assert_array_equal(got[0].par, plain[0].par)
    np.testing.assert_array_equal(got[0].u0, plain[0].u0)


def test_a_failing_check_raises_with_the_diagram(ab_lp, monkeypatch):
    def refuse(d):
        raise RunError("not on the locus", d)

    monkeypatch.setitem(HANDLERS, (1, "LP"),
                        lambda request: equilibria.special_point_locus(request)._replace(check=refuse))
    with pytest.raises(RunError, match="not on the locus") as info:
        ch.run(ab_lp, c=str(C2), ISW=2, ICP=[1, 2], NMX=5, STOP=[])
    assert len(info.value.diagram[0]) == 5


def test_extended_run_fields():
    assert ExtendedRun._fields == ("problem", "start", "constants", "check")
    assert ExtendedRun(1, 2, 3).check is None
