"""Values computed once per live object (a Model, a Linearisation), safe across threads.

A cache keyed by ``id(obj)`` can hand one object's value to another that
happens to reuse the address of a dead one. :class:`PerObject` keys by the
object itself through a weak reference: an entry goes when its object goes,
and a live object never shares an address. The chart executor runs threads,
so lookups are locked; each value is computed once, under a lock of its own,
so that two threads asking for different objects compile in parallel.
"""

from __future__ import annotations

import threading
import weakref

__all__ = ["PerObject"]


class PerObject:
    """A thread-safe cache of values computed from an object, kept while the object lives.

    The object must be weakly referenceable and hash by identity (the
    default of a class that does not define ``__eq__``), as Model and
    Linearisation do. A value that refers to its object keeps that object
    alive: as long as the cache itself, like a strong cache.

    Examples
    --------
    >>> cache = PerObject()
    >>> class Thing: pass
    >>> t = Thing()
    >>> cache.get(t, lambda: 42, key="a")
    42
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._entries = weakref.WeakKeyDictionary()   # obj -> {key: value}
        self._pending = weakref.WeakKeyDictionary()   # obj -> {key: lock of its computation}

    def get(self, obj, compute, key=()):
        """The value for ``(obj, key)``, computed by ``compute()`` the first time.

        Parameters
        ----------
        obj : object
            What the value is computed from (kept by weak reference).
        compute : callable
            ``compute()`` returns the value; called at most once per
            ``(obj, key)`` while ``obj`` lives, unless it raises.
        key : hashable, optional
            Further arguments the value depends on.

        Returns
        -------
        object
            The value.
        """
        with self._lock:
            values = self._entries.setdefault(obj, {})
            if key in values:
                return values[key]
            lock = self._pending.setdefault(obj, {}).setdefault(key, threading.Lock())
        with lock:
            with self._lock:
                if key in values:
                    return values[key]
            value = compute()
            with self._lock:
                values[key] = value
                self._pending.get(obj, {}).pop(key, None)
            return value

    def __len__(self):
        with self._lock:
            return sum(len(v) for v in self._entries.values())
