"""Fixtures shared by the tests: AUTO-07p side by side (see ``auto07p.py``).

A test that runs AUTO-07p asks for the fixture ``auto07p`` (AUTO compiles and
runs a problem) or ``auto07p_python`` (only AUTO's Python parsers); both give
the module ``auto07p`` and skip the test, with the reason, when AUTO-07p or its
numpy<1.24 environment is missing -- unless COATHANGER_REQUIRE_AUTO07P is set
(CI sets it), where a missing AUTO-07p fails the test instead.
"""

import os

import pytest

import auto07p as _auto07p


def _need(why):
    if why is None:
        return _auto07p
    if os.environ.get(_auto07p.REQUIRE_ENV):
        pytest.fail(f"{_auto07p.REQUIRE_ENV} is set but {why}")
    pytest.skip(why)


@pytest.fixture(scope="session")
def auto07p():
    """The module auto07p, when AUTO-07p can compile and run a problem here."""
    return _need(_auto07p.why_no_auto())


@pytest.fixture(scope="session")
def auto07p_python():
    """The module auto07p, when AUTO-07p's Python layer (its parsers) runs here."""
    return _need(_auto07p.why_no_python())
