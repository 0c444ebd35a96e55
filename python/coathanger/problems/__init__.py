"""Built-in problems: each module defines ``model()`` returning a Model.

``BUILTIN`` maps a problem name to its model factory; the Fortran module of
each (``problem_NAME``) is generated at build time (tools/generate_problems.py)
and compiled into the extension.
"""

from . import bvp, exp, lin, rod, rod_eigen

BUILTIN = {
    "exp": exp.model,
    "bvp": bvp.model,
    "lin": lin.model,
    "rod": rod.model,
    "rod_int": rod.model_int,
    "rod_eig30": rod_eigen.model30,
    "rod_eig42": rod_eigen.model42,
}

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


__all__ = ["BUILTIN", "get_model", "names"]
