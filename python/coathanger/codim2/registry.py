"""Which handler continues which special point in two parameters (ISW = 2).

:data:`HANDLERS` maps (IPS, point type) to a handler,
``handler(request) -> ExtendedRun`` (:class:`coathanger.codim2.Request`,
:class:`coathanger.codim2.ExtendedRun`). A new one is one line of the table
(and the import of its module), e.g. ``(2, "PD"): periodic_loci.pd_locus,``.
"""

from __future__ import annotations

from .. import branch_points, cycle_loci, equilibria, folds, hopf_bvp
from ..errors import RunError

__all__ = ["HANDLERS", "handler", "extended_run"]

#: (IPS, point type) -> handler(request) -> ExtendedRun
HANDLERS = {
    (1, "LP"): equilibria.special_point_locus,
    (1, "HB"): equilibria.special_point_locus,
    (4, "LP"): folds.fold_locus,
    (4, "BP"): branch_points.bp_locus,
    (4, "HB"): hopf_bvp.hopf_locus,
    (2, "LP"): cycle_loci.cycle_locus,
    (2, "PD"): cycle_loci.cycle_locus,
    (2, "TR"): cycle_loci.cycle_locus,
}

#: the problem types as the messages name them
PROBLEM_TYPES = {1: "for equilibria", 2: "for periodic orbits", 4: "for a BVP"}


def _with_article(kind: str) -> str:
    # the letters whose name starts with a vowel sound: "an LP", "a BP"
    return ("an " if kind[:1] in "AEFHILMNORSX" else "a ") + kind


def handler(ips: int, point):
    """The handler of a point of a run of problem type ``ips``.

    Parameters
    ----------
    ips : int
        The run's IPS.
    point : coathanger.results.Solution or None
        The point to continue (None: a fresh start).

    Returns
    -------
    callable
        ``handler(request) -> ExtendedRun``.

    Raises
    ------
    coathanger.errors.RunError
        No handler for that problem and point type: the message lists the
        point types that have one.
    """
    # a point of a locus (locus_of: the kind continued) goes on with that locus' handler
    kind = None if point is None else getattr(point, "locus_of", None) or point.ty_name
    found = HANDLERS.get((ips, kind))
    if found is not None:
        return found
    what = PROBLEM_TYPES.get(ips, f"for IPS = {ips}")
    kinds = [_with_article(k) for (i, k) in HANDLERS if i == ips]
    if not kinds:
        raise RunError(f"ISW = 2 {what}: no special point of IPS = {ips} is continued in two parameters")
    listing = kinds[0] if len(kinds) == 1 else ", ".join(kinds[:-1]) + " or " + kinds[-1]
    given = "a fresh start" if point is None else _with_article(kind) if kind else "a regular point"
    if getattr(point, "label", None) is not None:
        given += f" (label {point.label})"
    raise RunError(f"ISW = 2 {what} continues a special point in two parameters: restart from "
                   f"{listing} (IRS = its label), not {given}")


def extended_run(request):
    """The run that continues ``request.point`` (its handler's :class:`~coathanger.codim2.ExtendedRun`).

    Parameters
    ----------
    request : coathanger.codim2.Request

    Returns
    -------
    coathanger.codim2.ExtendedRun

    Raises
    ------
    coathanger.errors.RunError
        No handler for the point, or the handler's refusal.
    """
    return handler(int(request.constants["IPS"]), request.point)(request)
