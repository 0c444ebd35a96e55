"""Command line: ``coathanger run`` (AUTO-style runs) and ``coathanger scene``.

    coathanger run PROBLEM [-c CONSTANTS] [-s SOLUTIONS] [--out DIR] [KEY=VALUE ...]
    coathanger scene NAME --out DIR [--set KEY=VALUE ...]
    coathanger scene --list
    coathanger problems
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import os
import pkgutil
import sys
import time


def _load_problem(name: str):
    """A built-in problem name, or a Python file defining ``model()``."""
    if name.endswith(".py") and os.path.exists(name):
        spec = importlib.util.spec_from_file_location("user_problem", name)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        if not hasattr(mod, "model"):
            raise SystemExit(f"coathanger: {name} defines no model() function")
        return mod.model()
    return name


def cmd_run(args) -> int:
    from .autofiles import save
    from .constants import ConstantsError, parse_overrides
    from .runner import RunError, run
    problem = _load_problem(args.problem)
    name = args.problem if isinstance(problem, str) else problem.name
    constants = args.constants
    if constants is None and os.path.exists(f"c.{name}"):
        constants = f"c.{name}"
    try:
        overrides = dict(parse_overrides(args.overrides))
        diagram = run(problem, c=constants, s=args.solutions, **overrides)
    except ConstantsError as exc:
        print(f"coathanger: {exc}", file=sys.stderr)
        return 2
    except RunError as exc:
        print(f"coathanger: {exc}", file=sys.stderr)
        if exc.diagram is not None:
            _write(exc.diagram, name, args.out, save)
        return 1
    _write(diagram, name, args.out, save)
    b = diagram[0]
    print(f"{name}: {len(b)} points, labels {b.labels()}, {b.stats.seconds:.3f} s"
          + (f" -- {diagram.message}" if diagram.message else ""))
    return 0 if diagram.status == 0 else 1


def _write(diagram, name, out, save):
    os.makedirs(out, exist_ok=True)
    b = diagram[0]
    log = [dict(BR=b.number, PT=int(pt), TY=int(ty), LAB=int(lab), NIT=int(nit), DS=float(ds))
           for pt, ty, lab, nit, ds in zip(b.pt, b.ty, b.lab, b.columns["NEWTON"], b.columns["STEP"])]
    save(diagram, name, b.constants, directory=out, log=log)


def scene_names() -> list[str]:
    from . import scenes
    return sorted(m.name for m in pkgutil.iter_modules(scenes.__path__) if not m.name.startswith("_"))


def cmd_scene(args) -> int:
    if args.list:
        for name in scene_names():
            mod = importlib.import_module(f"coathanger.scenes.{name}")
            print(f"{name:8s} {mod.DESCRIPTION}")
        return 0
    if not args.name:
        print("coathanger scene: give a scene NAME (see --list)", file=sys.stderr)
        return 2
    if args.name not in scene_names():
        print(f"coathanger scene: unknown scene {args.name!r}; known: {', '.join(scene_names())}",
              file=sys.stderr)
        return 2
    from .scenes import _scene
    if not args.quiet:
        # one line per continuation run: progress on long scenes
        import logging
        logging.basicConfig(level=logging.INFO, format="  %(message)s")
    mod = importlib.import_module(f"coathanger.scenes.{args.name}")
    try:
        settings = _scene.parse_settings(args.set or [])
    except ValueError as exc:
        print(f"coathanger scene: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    summary = _scene.run_scene(mod, args.out, settings)
    print(f"{args.name}: wrote {summary['figure']} and {summary['json']} "
          f"({time.perf_counter() - t0:.2f} s)")
    return 0


def cmd_problems(args) -> int:
    from .problems import BUILTIN, get_model
    for name in BUILTIN:
        m = get_model(name)
        print(f"{name:8s} NDIM={m.ndim} NBC={m.nbc} NINT={m.nint}  {m.doc}")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="coathanger", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a problem with AUTO-style constants")
    r.add_argument("problem", help="built-in problem name, or a .py file defining model()")
    r.add_argument("-c", "--constants", help="AUTO constants file (default: c.PROBLEM if present)")
    r.add_argument("-s", "--solutions", help="s-file to restart from (with IRS=...)")
    r.add_argument("--out", default=".", help="directory for b./s./d. files")
    r.add_argument("overrides", nargs="*", help="KEY=VALUE constants, AUTO syntax")
    r.set_defaults(func=cmd_run)
    sc = sub.add_parser("scene", help="compute a figure of the paper")
    sc.add_argument("name", nargs="?")
    sc.add_argument("--out", default="out")
    sc.add_argument("--set", nargs="*", metavar="KEY=VALUE",
                    help="rod parameters (B, omega, T, chi, P, R, Gamma) or constants (NTST, DSMAX, ...)")
    sc.add_argument("--list", action="store_true", help="list the scenes")
    sc.add_argument("--quiet", action="store_true", help="no progress lines")
    sc.set_defaults(func=cmd_scene)
    pr = sub.add_parser("problems", help="list the built-in problems")
    pr.set_defaults(func=cmd_problems)
    # KEY=VALUE overrides may also follow the options (AUTO users write them last).
    args, extra = p.parse_known_args(argv)
    if extra:
        if args.command != "run" or any(x.startswith("-") for x in extra):
            p.error(f"unrecognized arguments: {' '.join(extra)}")
        args.overrides = list(args.overrides) + extra
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
