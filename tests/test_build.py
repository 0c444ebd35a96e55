"""Smoke test of the build: the extension, the f90wrap shadow module, the
exported problem routines and the installed pure-Python layout."""

import ctypes
import importlib
import os

import pytest

PROBLEMS = ("exp", "bvp", "lin", "rod")


def test_extension_imports():
    core = importlib.import_module("coathanger._core")
    assert os.path.basename(core.__file__).startswith("_core")
    # f2py-level entry of the wrapped Fortran routine
    assert hasattr(core, "f90wrap_coathanger_api__run_continuation")


def test_shadow_module_exposes_api():
    import coathanger._core
    import coathanger.core as shadow

    api = shadow.coathanger_api
    assert hasattr(api, "continuation_run")
    assert hasattr(api, "run_continuation")
    # the shadow module sits next to the extension it imports
    assert os.path.dirname(shadow.__file__) == os.path.dirname(coathanger._core.__file__)
    run = api.continuation_run()
    assert run.status == 0
    # the settings cross by name (no positional counts); the memory estimate is wrapped too
    nbytes, limit = api.workspace_estimate(2, 2, 0, 1, 10, 4)
    assert 0 < nbytes < limit


def test_not_the_source_tree():
    """Tests must exercise the installed package, not ./python."""
    import coathanger._core

    here = os.path.dirname(os.path.abspath(__file__))
    source_pkg = os.path.join(os.path.dirname(here), "python", "coathanger")
    assert os.path.dirname(os.path.abspath(coathanger._core.__file__)) != source_pkg


@pytest.mark.parametrize("name", PROBLEMS)
def test_problem_routines_exported(name):
    import coathanger._core

    lib = ctypes.CDLL(coathanger._core.__file__)
    for part in ("func", "bcnd", "icnd"):
        routine = getattr(lib, "%s_%s" % (name, part))  # AttributeError if not exported
        assert ctypes.cast(routine, ctypes.c_void_p).value


@pytest.mark.parametrize("module", ["coathanger.symbolic", "coathanger.problems",
                                    "coathanger.rod", "coathanger.scenes",
                                    "coathanger.cli"])
def test_pure_python_installed(module):
    assert importlib.util.find_spec(module) is not None


def test_console_script_target():
    from coathanger.cli import main

    assert callable(main)
