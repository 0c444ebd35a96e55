"""The rod on the engine: branch points and helices against Appendix B."""

import math

import numpy as np
import pytest

import coathanger as ch
from coathanger.rod import driver, exact

TIGHT = dict(EPSL=1e-10, EPSU=1e-10, EPSS=1e-9, NWTN=1, ITNW=9, IAD=0)


def straight_bps(problem, par, nbp, ntst=16, ncol=6, **kw):
    d = ch.run(problem, ICP=["B"], PAR=par, ISP=2, ILP=0, STOP=[f"BP{nbp}"], NTST=ntst, NCOL=ncol,
               DS=1.0, DSMAX=150.0, NMX=500, RL1=1.2 * (nbp * math.pi) ** 3 + 100, **TIGHT, **kw)
    return [s.par[0] for s in d[0].solutions if s.ty_name == "BP"]


@pytest.mark.parametrize("R", [1.0, 0.5512, 0.2])
def test_branch_points_anisotropy(R):
    bps = straight_bps("rod", {"R": R, "ENDBC": 0.0}, 3)
    for n, b in enumerate(bps, 1):
        assert abs(b - (n * math.pi) ** 3 * math.sqrt(R)) <= 1e-8 * b


def test_branch_points_tension_and_whirl():
    # rod_int: the integral centring condition is regular on the straight rod.
    par = {"T": 5.0, "omega": 2.0}
    bps = straight_bps("rod_int", par, 3)
    for n, b in enumerate(bps, 1):
        want = exact.branch_point(n, T=5.0, omega=2.0)
        assert abs(b - want) <= 1e-8 * want


def test_pinned_end_moves_whirling_branch_points():
    # y(1) = 0 pins the end off the axis of a centred helix: with whirl the
    # branch points move (rod-model.md: 28.43 instead of 29.75 at omega = 2).
    b = straight_bps("rod", {"omega": 2.0, "ENDBC": 0.0}, 1)[0]
    assert abs(b - 28.43) < 0.01
    assert abs(b - exact.branch_point(1, omega=2.0)) > 1.0


def test_branch_points_twist():
    # chi /= 0 needs the sliding end condition F(1).e2 = 0 (ENDBC = 2).
    # The twisted rod also buckles in the n = 0 mode, at B = (1 - Gamma) chi^3.
    chi = 0.3
    bps = straight_bps("rod", {"chi": chi, "ENDBC": 2.0}, 3)
    for n, b in enumerate(bps, 0):
        want = exact.branch_point(n, chi=chi)
        assert abs(b - want) <= 1e-8 * abs(want)


def test_fig04_helices_exact():
    """Every point of b1..b6 lies on the exact helix of the same n."""
    sb = driver.straight_branch({}, {})
    assert len(sb.branch_points) == 6
    for n, bp in enumerate(sb.branch_points, 1):
        assert abs(bp.par[0] - exact.branch_point(n)) <= 1e-8 * exact.branch_point(n)
        d = driver.helical_branch(bp, n, B_stop=driver.stop_for_radius(n))
        b = d[0]
        B = b.par[:, 0]
        r = np.abs(driver.radius(b))
        r_exact = np.array([exact.radius(n, x) for x in B])
        assert len(b) > 20
        assert np.max(np.abs(r - r_exact)) < 1e-8
        # the branch reaches r within 1 % of 1/(n pi)
        assert r[-1] > 0.99 / (n * math.pi) - 1e-8


def test_helix_convergence_order_in_ntst():
    """Error of r along b3 falls like NTST^-(2 NCOL) (superconvergence at s = 0)."""
    sb = driver.straight_branch({}, {}, nbp=3)
    bp = sb.branch_points[2]
    errs = []
    for ntst in (8, 16):
        d = driver.helical_branch(bp, 3, B_stop=1.5 * bp.par[0], constants={"NTST": ntst, "NCOL": 4})
        b = d[0]
        r = np.abs(driver.radius(b))
        errs.append(np.max(np.abs(r - [exact.radius(3, x) for x in b.par[:, 0]])))
    order = math.log2(errs[0] / errs[1])
    assert 7.0 < order < 9.0, (errs, order)
