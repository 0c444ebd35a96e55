"""Built-in problems: each module defines ``model()`` returning a Model.

``BUILTIN`` maps a problem name to its model factory; the Fortran module of
each (``problem_NAME``) is generated at build time (tools/generate_problems.py)
and compiled into the extension.  ``LINEARISATIONS`` maps a problem name to
a factory ``f(model) -> Linearisation``; its module ``linear_NAME`` is
generated into the same file and gives the problem a spectrum
(:func:`coathanger.spectrum`).

Importing this package (and its problem modules) imports no sympy: that
comes with building a model. Running a built-in problem needs none (its
dimensions, names and starting solution are compiled with it, module
``problem_info_NAME``), which saves a scene like fig04 about 0.7 s of
start-up.
"""

from . import ab, bvp, exp, gyrostring, lin, lor, rod, rod_eigen, tor

BUILTIN = {
    "exp": exp.model,
    "bvp": bvp.model,
    "lin": lin.model,
    "rod": rod.model,
    "rod_int": rod.model_int,
    "gyrostring": gyrostring.model,
    "rod_eig30": rod_eigen.model30,
    "rod_eig30q": rod_eigen.model30q,
    "rod_eig42": rod_eigen.model42,
    "ab": ab.model,
    "lor": lor.model,
    "tor": tor.model,
}


def _rod_linearisation(model):
    # imported on use: coathanger.rod.linearisation imports this package
    from ..rod.linearisation import linearisation
    return linearisation(model)


LINEARISATIONS = {
    "rod": _rod_linearisation,
    "rod_int": _rod_linearisation,
    "gyrostring": gyrostring.linearisation,
}

#: the complex eigen-system (coathanger.symbolic.eigensystem.complex_system) of a
#: problem's linearisation, in which ISW = 2 at an HB continues the Hopf point
HOPF_SYSTEMS = {"rod": "rod_eig42"}

_CACHE = {}


def names():
    """Names of the built-in problems."""
    return list(BUILTIN)


def get_model(name):
    """The Model of a built-in problem (one shared instance per name)."""
    try:
        factory = BUILTIN[name]
    except KeyError:
        raise ValueError(f"unknown built-in problem {name!r}; known: {', '.join(BUILTIN)}") from None
    if name not in _CACHE:
        _CACHE[name] = factory()
    return _CACHE[name]


def get_linearisation(name):
    """The Linearisation of a built-in problem (one shared instance), or None if it declares none."""
    model = get_model(name)
    if name not in LINEARISATIONS:
        return None
    key = ("linearisation", name)
    if key not in _CACHE:
        _CACHE[key] = LINEARISATIONS[name](model)
    return _CACHE[key]


__all__ = ["BUILTIN", "LINEARISATIONS", "HOPF_SYSTEMS", "get_model", "get_linearisation", "names"]
