"""AUTO-07p's demos exp and bvp, run by coathanger as AUTO's scripts run them.

    python3 -m coathanger.scenes.auto_demos --out DIR

writes DIR/b.exp, s.exp, d.exp (exp.auto: the branch, then its restart with
NTST=20) and DIR/b.bvp, s.bvp, d.bvp (bvp.auto: the trivial branch, then a
branch switch at each of its branch points in both directions, relabelled),
and prints a short table. The constants are AUTO's own (demos/c.exp,
demos/c.bvp); AUTO's scripts, for comparison:

    exp.auto:  r1 = run(e='exp', c='exp')
               r2 = run(r1, NTST=20)
               save(r1 + r2, 'exp')
    bvp.auto:  bvp = run(e='bvp', c='bvp')
               for bp in bvp('BP'):
                   solution = load(bp, ISW=-1, DSMAX=10, UZR={2: [-6.0, -3.0, 3.0, 6.0]},
                                   UZSTOP={1: [0.0, 5.5], 2: [-9.0, 9.0]})
                   bvp = bvp + run(solution)
                   bvp = bvp + run(solution, DS='-')
               bvp = rl(bvp)
               save(bvp, 'bvp')

Also a scene (``coathanger scene auto_demos --out DIR``: the two diagrams
as a figure and the table's numbers as JSON).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

NAME = "auto_demos"
DESCRIPTION = "AUTO-07p demos exp (Bratu fold) and bvp (branch points, switching) with AUTO's constants"

FOLD = 3.513830719125161


def demo_constants(name):
    """AUTO's constants file demos/c.NAME: installed beside the scenes, or in the source tree.

    Parameters
    ----------
    name : str
        The demo's name after ``c.`` (``"exp"``, ``"ab.1"``).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    FileNotFoundError
        Neither place holds it (naming both).
    """
    for folder in (HERE, HERE.parents[2] / "demos"):
        if (folder / f"c.{name}").is_file():
            return folder / f"c.{name}"
    raise FileNotFoundError(f"c.{name}: not installed beside {HERE} nor in the source tree's demos/")


def rl(diagram):
    """AUTO's rl(): the labels renumbered 1, 2, ... over all branches.

    Parameters
    ----------
    diagram : BifurcationDiagram
        The diagram.

    Returns
    -------
    BifurcationDiagram
        A relabelled copy.
    """
    return diagram.relabel()


def exp_script():
    """AUTO's exp.auto: the Bratu branch, then run(r1, NTST=20) from r1's last label.

    Returns
    -------
    BifurcationDiagram
        r1 + r2.
    """
    from coathanger import run
    r1 = run("exp", c=demo_constants("exp"))
    r2 = run(r1, NTST=20)
    return r1 + r2


def bvp_script():
    """AUTO's bvp.auto: the trivial branch, then a switch at each BP in both directions, relabelled.

    Returns
    -------
    BifurcationDiagram
        All branches, labels 1, 2, ...
    """
    from coathanger import run
    bvp = run("bvp", c=demo_constants("bvp"))
    for bp in bvp("BP"):
        switch = dict(ISW=-1, DSMAX=10, UZR={2: [-6.0, -3.0, 3.0, 6.0]},
                      UZSTOP={1: [0.0, 5.5], 2: [-9.0, 9.0]})
        bvp = bvp + run(bp, **switch)
        bvp = bvp + run(bp, DS="-", **switch)
    return rl(bvp)


def _log(diagram):
    """d-file entries: one per point (branch, point, type, label, Newton iterations, step)."""
    items = []
    for b in diagram:
        cols = b.columns
        for i in range(len(b)):
            item = dict(BR=b.number, PT=int(b.pt[i]), TY=int(b.ty[i]), LAB=int(b.lab[i]))
            if "NEWTON" in cols and "STEP" in cols:
                item.update(NIT=int(cols["NEWTON"][i]), DS=float(cols["STEP"][i]))
            items.append(item)
    return items


def summary(exp, bvp) -> dict:
    """The numbers of the table.

    Parameters
    ----------
    exp, bvp : BifurcationDiagram
        The results of :func:`exp_script` and :func:`bvp_script`.

    Returns
    -------
    dict
        'exp' (the fold's lambda, its error against :data:`FOLD`, its PT, the
        labels, the restart's NTST) and 'bvp' (the BPs' PAR(1), and per branch
        its points, PAR(1) range, PAR(2) at the end, end type, labels and
        largest L2-NORM).
    """
    from coathanger.results import ty_name
    lp = exp("LP1")
    branches = []
    for b in bvp:
        i1 = b.icp[0] - 1
        branches.append(dict(BR=b.number, points=len(b), start=float(b.par[0, i1]),
                             end=float(b.par[-1, i1]), par2_end=float(b.par[-1, 1]),
                             end_type=ty_name(int(b.ty[-1])),
                             labels=[int(x) for x in b.lab[b.lab > 0]],
                             l2_max=float(b.l2norm.max())))
    return dict(exp=dict(lp=float(lp["lambda"]), lp_error=float(lp["lambda"] - FOLD),
                         lp_pt=int(lp.pt), labels=exp.labels(),
                         restart_ntst=int(exp[1].solutions[-1].ntst)),
                bvp=dict(bp=[float(s["PAR(1)"]) for s in bvp("BP")], branches=branches))


def table(result) -> str:
    """The table printed by :func:`main`.

    Parameters
    ----------
    result : dict
        What :func:`summary` returns.

    Returns
    -------
    str
        Its lines.
    """
    e, b = result["exp"], result["bvp"]
    lines = [f"exp: LP at lambda = {e['lp']:.12f} (PT {e['lp_pt']}, error {e['lp_error']:+.1e}); "
             f"labels {e['labels'][0]}..{e['labels'][-1]}; restart with NTST={e['restart_ntst']}",
             "bvp: BP at PAR(1) = " + ", ".join(f"{x:.8f}" for x in b["bp"]),
             f"  {'BR':>2} {'pts':>4} {'PAR(1) from':>12} {'to':>10} {'PAR(2) end':>11} "
             f"{'end':>3} {'max L2':>8}  labels"]
    for r in b["branches"]:
        lines.append(f"  {r['BR']:>2} {r['points']:>4} {r['start']:>12.6f} {r['end']:>10.6f} "
                     f"{r['par2_end']:>11.6f} {r['end_type']:>3} {r['l2_max']:>8.4f}  "
                     f"{r['labels'][0]}..{r['labels'][-1]}")
    return "\n".join(lines)


def run_demos(out=None):
    """Run both scripts and, with ``out``, save their b., s. and d. files there.

    Parameters
    ----------
    out : str or os.PathLike, optional
        The directory (made if needed).

    Returns
    -------
    exp, bvp : BifurcationDiagram
        The two results.
    summary : dict
        :func:`summary` of them.

    Raises
    ------
    FileNotFoundError
        If AUTO's constants files are neither installed nor in the source tree.
    """
    from coathanger.autofiles import save
    exp, bvp = exp_script(), bvp_script()
    if out is not None:
        os.makedirs(out, exist_ok=True)
        save(exp, "exp", directory=out, log=_log(exp))
        save(bvp, "bvp", directory=out, log=_log(bvp))
    return exp, bvp, summary(exp, bvp)


# ---------------------------------------------------------------- scene interface
def compute(settings):
    """The numbers of the scene: the table's and the two diagrams'.

    Parameters
    ----------
    settings : dict
        Unused (AUTO's constants are run unchanged).

    Returns
    -------
    dict
        :func:`summary`'s, plus 'diagram' (exp: lambda and L2-NORM per branch;
        bvp: PAR(1) and PAR(2) per branch).
    """
    exp, bvp, result = run_demos()
    result["diagram"] = dict(
        exp=[dict(lam=b.par[:, 0].tolist(), l2=b.l2norm.tolist()) for b in exp],
        bvp=[dict(p1=b.par[:, 0].tolist(), p2=b.par[:, 1].tolist()) for b in bvp])
    return result


def draw(result, path):
    """Draw the two diagrams: exp's L2-NORM against lambda, bvp's PAR(2) against PAR(1).

    Parameters
    ----------
    result : dict
        What :func:`compute` returns.
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for br in result["diagram"]["exp"]:
        a.plot(br["lam"], br["l2"], lw=1)
    a.axvline(FOLD, ls=":", c="grey")
    a.set(xlabel="lambda", ylabel="L2-NORM", title="exp (Bratu)")
    for br in result["diagram"]["bvp"]:
        b.plot(br["p1"], br["p2"], lw=1)
    b.set(xlabel="PAR(1)", ylabel="PAR(2)", title="bvp")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    """``python -m coathanger.scenes.auto_demos --out DIR``: run, save and print the table.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0.
    """
    p = argparse.ArgumentParser(description=DESCRIPTION)
    p.add_argument("--out", default="out", help="directory for b./s./d. files")
    a = p.parse_args(argv)
    _, _, result = run_demos(a.out)
    print(table(result))
    print(f"wrote b., s., d.exp and b., s., d.bvp in {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
