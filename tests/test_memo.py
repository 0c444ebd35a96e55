"""coathanger.memo.PerObject: one value per live object, never another object's."""

import gc
import threading
import time

from coathanger.memo import PerObject


class Thing:
    pass


def test_a_value_per_object_and_key():
    cache, a, b = PerObject(), Thing(), Thing()
    assert cache.get(a, lambda: "a") == "a"
    assert cache.get(a, lambda: "other") == "a"            # computed once
    assert cache.get(b, lambda: "b") == "b"                # another object, its own value
    assert cache.get(a, lambda: "a2", key=2) == "a2"       # another key
    assert len(cache) == 3


def test_a_dead_objects_value_is_not_handed_on():
    # an id() key would alias here: CPython reuses the address of a freed object
    cache = PerObject()
    seen = set()
    for k in range(50):
        t = Thing()
        seen.add(id(t))
        assert cache.get(t, lambda k=k: k) == k
        del t
        gc.collect()
    assert len(cache) == 0
    assert len(seen) < 50      # addresses were reused, values were not


def test_threads_compute_once_and_in_parallel_for_different_objects():
    cache, a, b = PerObject(), Thing(), Thing()
    calls, inside, overlap = [], [], []
    lock = threading.Lock()

    def compute(name):
        with lock:
            calls.append(name)
            inside.append(name)
            if len(set(inside)) > 1:
                overlap.append(True)
        time.sleep(0.2)
        with lock:
            inside.remove(name)
        return name

    results = []
    threads = [threading.Thread(target=lambda o=o, n=n: results.append(cache.get(o, lambda: compute(n))))
               for o, n in [(a, "a"), (b, "b")] * 4]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(calls) == ["a", "b"]
    assert sorted(results) == ["a"] * 4 + ["b"] * 4
    assert overlap, "different objects were computed one after the other"


def test_a_failed_computation_is_tried_again():
    cache, a = PerObject(), Thing()

    def fail():
        raise RuntimeError("no")
    try:
        cache.get(a, fail)
    except RuntimeError:
        pass
    assert cache.get(a, lambda: 1) == 1
