"""coathanger.run_many: runs in threads give the diagrams of sequential runs, in order."""

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import coathanger as ch
from coathanger.constants import ConstantsError

C_EXP = Path(__file__).resolve().parents[1] / "demos" / "c.exp"


def test_run_many_equals_sequential_runs_in_order():
    base = ch.run("exp", c=C_EXP, NMX=40)
    starts = base[0].solutions[:3]
    assert len(starts) == 3
    kw = dict(NMX=15, DS=0.05)
    sequential = [ch.run(s, **kw) for s in starts]
    # Repeated: concurrent calls into a BLAS that is not thread-safe (the
    # machine's serial OpenBLAS) differ from sequential ones in about half
    # of such rounds, by 1 ulp to O(1) (docs/performance.md).
    for executor in [None, ThreadPoolExecutor(max_workers=2), ThreadPoolExecutor(max_workers=3)] * 6:
        many = ch.run_many(starts, executor=executor, **kw)
        assert len(many) == len(starts)
        for a, b in zip(sequential, many):
            np.testing.assert_array_equal(a[0].par, b[0].par)
            np.testing.assert_array_equal(a[0].u0, b[0].u0)
            assert a[0].stats.factorisations == b[0].stats.factorisations


def test_run_many_reraises_a_failed_run():
    with pytest.raises(ConstantsError, match="NTST"):
        ch.run_many(["exp", "exp"], c=C_EXP, NTST=0)
