"""Built-in problems: each module defines ``model()`` returning a Model.

``BUILTIN`` maps a problem name to its model factory; the Fortran module of
each (``problem_NAME``) is generated at build time (tools/generate_problems.py)
and compiled into the extension.  Each module declares its own problems in
``MODELS`` (and ``LINEARISATIONS``, ``HOPF_SYSTEMS`` likewise): the tables
here are built from the modules.  ``LINEARISATIONS`` maps a problem name to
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
from .instances import shared

#: the modules that declare built-in problems, in the order of the listings
MODULES = (exp, bvp, lin, rod, gyrostring, rod_eigen, ab, lor, tor)


def _declared(attribute):
    """{name: entry} of every module's table ``attribute`` (MODELS, ...); a
    name declared twice is an error here, not a silent override."""
    out = {}
    for module in MODULES:
        for name, entry in getattr(module, attribute, {}).items():
            if name in out:
                raise ValueError(f"{module.__name__}.{attribute}: {name!r} is declared twice")
            out[name] = entry
    return out


BUILTIN = _declared("MODELS")
LINEARISATIONS = _declared("LINEARISATIONS")
#: the complex eigen-system (coathanger.symbolic.eigensystem.complex_system) of a
#: problem's linearisation, in which ISW = 2 at an HB continues the Hopf point
HOPF_SYSTEMS = _declared("HOPF_SYSTEMS")


def names():
    """Names of the built-in problems.

    Returns
    -------
    list of str
    """
    return list(BUILTIN)


def get_model(name):
    """The Model of a built-in problem (one shared instance per name).

    Parameters
    ----------
    name : str
        A key of :data:`BUILTIN`.

    Returns
    -------
    coathanger.symbolic.model.Model

    Raises
    ------
    ValueError
        An unknown name (the known ones are listed).
    """
    try:
        factory = BUILTIN[name]
    except KeyError:
        raise ValueError(f"unknown built-in problem {name!r}; known: {', '.join(BUILTIN)}") from None
    return shared(factory)


def get_linearisation(name):
    """The Linearisation of a built-in problem (one shared instance).

    Parameters
    ----------
    name : str
        A key of :data:`BUILTIN`.

    Returns
    -------
    coathanger.symbolic.linear.Linearisation or None
        None if the problem declares none (not in :data:`LINEARISATIONS`).

    Raises
    ------
    ValueError
        An unknown name.
    """
    model = get_model(name)
    if name not in LINEARISATIONS:
        return None
    return shared(LINEARISATIONS[name], model)


__all__ = ["BUILTIN", "LINEARISATIONS", "HOPF_SYSTEMS", "get_model", "get_linearisation", "names"]
