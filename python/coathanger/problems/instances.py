"""The one shared instance of each built-in model and linearisation.

Building a model runs sympy (the rod's: seconds), and the caches of compiled
and extended problems know a model by the object, so every caller gets the
same instance: ``shared(factory, *args)`` calls ``factory(*args)`` once.
A module of its own, importing nothing, so that the problem modules and
the registries built from them (:mod:`coathanger.problems`) both use it.
"""

from __future__ import annotations

import threading

__all__ = ["shared"]

_INSTANCES: dict = {}
# reentrant: a model built from another (rod_eig42 from the rod) asks for that one inside
_LOCK = threading.RLock()


def shared(factory, *args):
    """``factory(*args)``, made on the first call and the same object after.

    Parameters
    ----------
    factory : callable
        A module-level function (kept as the key, so it cannot alias).
    *args : hashable
        Its arguments (a shared model: hashed by identity).

    Returns
    -------
    object
        What ``factory(*args)`` returned the first time.
    """
    key = (factory, args)
    with _LOCK:
        if key not in _INSTANCES:
            _INSTANCES[key] = factory(*args)
        return _INSTANCES[key]
