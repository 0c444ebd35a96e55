"""The straight rod in pieces with growing steps (driver.step_pieces): the
same branch points as one run at a small DSMAX, each alone in its piece's
steps, against the exact values of Appendix B."""

import math

import pytest

from coathanger.rod import checks, driver


@pytest.mark.parametrize("settings", [{}, {"T": -40.0}, {"chi": 0.3}])
def test_pieces_bound_the_step_by_the_gaps(settings):
    params = {**driver.DEFAULT_PARAMS, **settings}
    ahead = [B for _, B in checks.expected_branch_points(params, 0.0, 7)]
    plan = driver.step_pieces(0.0, ahead, 1.1 * ahead[5])
    assert plan[-1][0] == 1.1 * ahead[5]
    ends = [0.0] + [end for end, _ in plan]
    assert ends == sorted(ends)
    for (lo, hi), (_, dsmax) in zip(zip(ends, ends[1:]), plan):
        # no step inside a piece reaches from one BP to the next
        inside = [B for B in ahead if lo < B <= hi]
        gaps = [b - a for a, b in zip(ahead, ahead[1:]) if a in inside or b in inside]
        assert dsmax <= 0.5 * min(gaps) * (1 + 1e-12)
        # a boundary lies halfway between two BPs, never on one
        assert all(abs(hi - B) > 0.25 * min(gaps) for B in ahead) or hi == ends[-1]


@pytest.mark.parametrize("settings,nbp", [({}, 6), ({"T": -40.0}, 6), ({"chi": 0.3}, 7)])
def test_pieces_find_the_branch_points_of_one_run(settings, nbp):
    params = {**driver.DEFAULT_PARAMS, **settings}
    consts = dict(driver.DEFAULT_CONSTANTS)
    report = checks.Report("test")
    one, m1 = checks.checked_straight_branch(params, dict(consts), nbp, report)
    pieces, m2 = checks.checked_straight_branch(params, dict(consts), nbp, report, pieces=True)
    assert report.warnings == []
    assert [m["n"] for m in m1] == [m["n"] for m in m2] and len(m2) == nbp
    for a, b in zip(m1, m2):
        # both within the location's accuracy of the exact value (NTST 16, NCOL 6: ~4e-12)
        assert abs(b["B"] - b["B_exact"]) <= 1e-10 * abs(b["B_exact"]) + 1e-12
        assert abs(a["B"] - b["B"]) <= 1e-10 * abs(a["B"]) + 1e-12
    assert pieces.diagram[0].par[-1, 0] == pytest.approx(m2[-1]["B"], rel=1e-14)
    # fewer steps, B increasing along the joined branch
    B = pieces.diagram[0].par[:, 0]
    assert all(x < y for x, y in zip(B, B[1:]))
    assert len(B) < len(one.diagram[0].par)
