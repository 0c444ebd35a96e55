"""Command line: coathanger run (AUTO-style runs), scene, spectrum, simulate and problems.

    coathanger run PROBLEM [-c CONSTANTS] [-s SOLUTIONS] [--out DIR] [KEY=VALUE ...]
    coathanger scene NAME --out DIR [--set KEY=VALUE ...]
    coathanger scene --list
    coathanger spectrum --branch straight|bN --out DIR [--count K] [--set KEY=VALUE ...]
    coathanger simulate --branch straight|bN --out DIR [--perturb K] [--amplitude A] [--t-end T] [--dt DT] [--set KEY=VALUE ...]
    coathanger problems
"""

from __future__ import annotations

import argparse
import errno
import importlib
import importlib.util
import os
import pkgutil
import re
import signal
import sys
import time
import warnings

import numpy as np

from .termination import terminate_as_interrupt


class CLIError(Exception):
    """A failure the command line reports in one line.

    Parameters
    ----------
    message : str
        The line.
    code : int, optional
        The exit status (2: bad input).

    Attributes
    ----------
    code : int
        The exit status.
    """

    def __init__(self, message, code=2):
        super().__init__(message)
        self.code = code


def _load_problem(name: str):
    """A built-in problem name, or a Python file defining ``model()``."""
    if name.endswith(".py"):
        if not os.path.exists(name):
            raise FileNotFoundError(errno.ENOENT, "no such problem file", name)
        spec = importlib.util.spec_from_file_location("user_problem", name)
        mod = importlib.util.module_from_spec(spec)
        try:
            spec.loader.exec_module(mod)
        except SyntaxError as exc:
            raise CLIError(f"{name}, line {exc.lineno}: {exc.msg}") from None
        if not hasattr(mod, "model"):
            raise CLIError(f"{name} defines no model() function")
        return mod.model()
    return name


def cmd_run(args) -> int:
    """``coathanger run``: one AUTO-style run, its b., s. and d. files written to --out.

    The output directory is checked before computing; a run that fails or is
    interrupted after computing points still writes them, then the error is
    raised.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (with ``termination``, the
        :func:`terminate_as_interrupt` record).

    Returns
    -------
    int
        The exit status: 0 when the run ended normally, 1 otherwise.

    Raises
    ------
    CLIError
        If no point was computed (no file is written then).
    RunError, Interrupted
        If the run failed or was interrupted.
    OSError
        If --out cannot be written.
    """
    from .autofiles import check_output_directory, save
    from .constants import parse_overrides
    from .runner import RunError, run
    # Refuse an unwritable --out before computing, not after.
    check_output_directory(args.out)
    problem = _load_problem(args.problem)
    name = args.problem if isinstance(problem, str) else problem.name
    constants = args.constants
    if constants is None and os.path.exists(f"c.{name}"):
        constants = f"c.{name}"
    overrides = dict(parse_overrides(args.overrides))
    from .engine import Interrupted
    try:
        diagram = run(problem, c=constants, s=args.solutions, **overrides)
    except (RunError, Interrupted) as exc:
        # write what was computed (if anything), then report the reason
        if exc.diagram is not None and len(exc.diagram[0]):
            with args.termination.deferred():
                _write(exc.diagram, name, args.out, save)
            if isinstance(exc, Interrupted):
                print(f"coathanger: interrupted: the {len(exc.diagram[0])} points computed are in "
                      f"{args.out}", file=sys.stderr)
        raise
    b = diagram[0]
    if not len(b):
        # nothing computed: say why, and leave any earlier b./s./d. alone
        raise CLIError(f"{name}: no point computed, no files written: "
                       f"{diagram.message or 'the engine returned an empty branch'}", code=1)
    with args.termination.deferred():
        _write(diagram, name, args.out, save)
    print(f"{name}: {len(b)} points, labels {b.labels()}, {b.stats.seconds:.3f} s"
          + (f" -- {diagram.message}" if diagram.message else ""))
    return 0 if diagram.status == 0 else 1


def _write(diagram, name, out, save):
    b = diagram[0]
    nit = b.columns.get("NEWTON", np.zeros(len(b), int))
    step = b.columns.get("STEP", np.full(len(b), np.nan))
    from .autofiles import hopf_lyapunov
    log = [dict(BR=b.number, PT=int(pt), TY=int(ty), LAB=int(lab), NIT=int(n), DS=float(ds),
                lyapunov=hopf_lyapunov(b, r))
           for r, (pt, ty, lab, n, ds) in enumerate(zip(b.pt, b.ty, b.lab, nit, step))]
    save(diagram, name, b.constants, directory=out, log=log)


def scene_names() -> list[str]:
    """The names of the scenes, the public modules of :mod:`coathanger.scenes`.

    Returns
    -------
    list of str
        Sorted.
    """
    from . import scenes
    return sorted(m.name for m in pkgutil.iter_modules(scenes.__path__) if not m.name.startswith("_"))


def cmd_scene(args) -> int:
    """``coathanger scene``: compute one scene (figure and JSON), or list them.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (with ``termination``, the
        :func:`terminate_as_interrupt` record).

    Returns
    -------
    int
        0.

    Raises
    ------
    CLIError
        If no scene or an unknown one is named, or a --set item is invalid.
    """
    if args.list:
        for name in scene_names():
            mod = importlib.import_module(f"coathanger.scenes.{name}")
            print(f"{name:8s} {mod.DESCRIPTION}")
        return 0
    if not args.name:
        raise CLIError("scene: give a scene NAME (see --list)")
    if args.name not in scene_names():
        raise CLIError(f"scene: unknown scene {args.name!r}; known: {', '.join(scene_names())}")
    from . import scenes
    if not args.quiet:
        # one line per continuation run: progress on long scenes
        import logging
        logging.basicConfig(level=logging.INFO, format="  %(message)s")
    mod = importlib.import_module(f"coathanger.scenes.{args.name}")
    try:
        settings = scenes.parse_settings(args.set or [], getattr(mod, "SETTINGS", None))
    except ValueError as exc:
        raise CLIError(f"scene: {exc}") from None
    t0 = time.perf_counter()
    summary = scenes.run_scene(mod, args.out, settings)
    print(f"{args.name}: wrote {summary['figure']} and {summary['json']} "
          f"({time.perf_counter() - t0:.2f} s)")
    return 0


#: --set aliases of the spectrum command (Fortran names are case-blind: the rod calls it damping)
SPECTRUM_ALIASES = {"gamma": "damping"}


def linbc_values() -> dict:
    """What each value of LINBC selects: the linearisation's last condition at s = 1.

    Returns
    -------
    dict of int to str
        {LINBC: what it means}.
    """
    from .rod import linearisation as lin
    return {lin.LINBC_AS_ENDBC: "as ENDBC", lin.LINBC_PIN: "pinned", lin.LINBC_CENTRE: "centred",
            lin.LINBC_SLIDE: "sliding", lin.LINBC_CENTRE_M1: "centred, M1 perturbed"}


def linbc_centring() -> tuple:
    """The LINBC values whose condition vanishes identically on the straight rod.

    Returns
    -------
    tuple of int
        The two centring conditions.
    """
    from .rod import linearisation as lin
    return lin.LINBC_CENTRE, lin.LINBC_CENTRE_M1


def parse_spectrum_settings(items):
    """The rod parameters and engine constants of --set KEY=VALUE items.

    The keys are the scenes' (rod parameters and constants), damping (or its
    alias gamma) and LINBC.

    Parameters
    ----------
    items : list of str
        The KEY=VALUE items.

    Returns
    -------
    params : dict of str to float
        The rod parameters.
    constants : dict
        The rest, engine constants.

    Raises
    ------
    CLIError
        If an item is malformed, a parameter is not a finite number, or LINBC
        is not one of :func:`linbc_values`; the message names the key as typed.
    """
    import ast
    from . import scenes
    typed, rest = {}, []
    for item in items:
        given, eq, text = item.partition("=")
        key = SPECTRUM_ALIASES.get(given.strip(), given.strip())
        typed[key] = f"--set {given.strip()}={text.strip()}"
        if eq and key != given.strip():
            try:        # an alias: its error names the key as typed
                ast.literal_eval(text.strip())
            except (ValueError, SyntaxError):
                raise CLIError(f"spectrum: {typed[key]}: not a number") from None
        rest.append(f"{key}={text}" if eq else item)   # the alias resolved
    try:
        settings = scenes.parse_settings(rest)
    except ValueError as exc:
        raise CLIError(f"spectrum: {exc}") from None
    params = {k: v for k, v in settings.items() if k in scenes.ROD_PARAMS}
    for key, value in params.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise CLIError(f"spectrum: {typed[key]}: not a finite number")
    if "LINBC" in params and params["LINBC"] not in linbc_values():
        raise CLIError(f"spectrum: {typed['LINBC']}: LINBC must be one of "
                       + ", ".join(f"{v} ({what})" for v, what in linbc_values().items()))
    constants = {k: v for k, v in settings.items() if k not in scenes.ROD_PARAMS}
    return params, constants


def cmd_spectrum(args) -> int:
    """``coathanger spectrum``: the rod's eigenvalues on a branch, spectrum.png and spectrum.json in --out.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (with ``termination``, the
        :func:`terminate_as_interrupt` record).

    Returns
    -------
    int
        0.

    Raises
    ------
    CLIError
        If --count, --branch or a --set item is invalid, a centring LINBC is
        asked on the straight rod, or --count exceeds the discrete problem's
        order.
    SpectrumError, RunError
        If the computation fails.
    """
    import json
    from .autofiles import check_output_directory
    from .rod import stability
    from .tempfiles import Temporaries
    if args.count < 1:
        raise CLIError(f"spectrum: --count must be a positive integer, got {args.count}")
    try:
        stability.parse_branch(args.branch)
    except ValueError as exc:
        raise CLIError(f"spectrum: {exc}") from None
    params, constants = parse_spectrum_settings(args.set or [])
    if args.branch == "straight" and params.get("LINBC") in linbc_centring():
        raise CLIError(f"spectrum: --set LINBC={params['LINBC']}: the centring condition "
                       "vanishes identically on the straight rod; use LINBC = -1, 0 or 2 there")
    check_output_directory(args.out)
    t0 = time.perf_counter()
    from .spectral import SpectrumError
    try:
        result = stability.spectrum_on_branch(args.branch, params, args.count, constants)
    except SpectrumError as exc:
        order = re.search(r"exceeds the order of the problem, (\d+)", str(exc))
        if order is None:
            raise
        raise CLIError(f"spectrum: --count {args.count} is too large for this mesh: the "
                       f"problem has {order.group(1)} eigenvalues in all ({exc}); lower --count "
                       "or raise NTST") from None
    result["seconds"] = time.perf_counter() - t0
    png, js = (os.path.join(args.out, f"spectrum.{e}") for e in ("png", "json"))
    with Temporaries() as made:
        tmp_png, tmp_js = made.beside(png, ".png"), made.beside(js, ".json")
        stability.draw_spectrum(result, tmp_png)
        with open(tmp_js, "w") as f:
            json.dump(result, f, indent=1)
        os.replace(tmp_png, png)
        os.replace(tmp_js, js)
    lam = result["eigenvalues"]
    for text in result["warnings"]:
        print(f"coathanger: warning: spectrum: {text}", file=sys.stderr)
    verdict = (f"{result['verdict']}, max Re = {result['max_re']:.3g}" if result["max_re"] is not None
               else result["verdict"])
    print(f"spectrum {result['branch']}: {len(lam)} eigenvalues, {verdict}, "
          f"wrote {png} and {js} ({result['seconds']:.2f} s)")
    return 0


def cmd_simulate(args) -> int:
    """``coathanger simulate``: the rod in time from a branch solution plus a mode.

    simulation.npz and simulation.json are written to --out.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (with ``termination``, the
        :func:`terminate_as_interrupt` record).

    Returns
    -------
    int
        0 when the simulation completed or was interrupted, 1 otherwise.

    Raises
    ------
    CLIError
        If a --set item is invalid.
    """
    from .autofiles import check_output_directory
    from .simulation import simulate
    params, constants = parse_spectrum_settings(args.set or [])
    check_output_directory(args.out)
    sim = simulate(args.branch, params, perturb=None if args.perturb == 0 else args.perturb,
                   amplitude=args.amplitude, t_end=args.t_end, dt=args.dt, save_every=args.save_every,
                   constants=constants, out=args.out, progress=not args.quiet)
    sm = sim.summary
    fit = sm["linear_fit"]
    fit_text = "" if fit is None else (f", fitted lambda = {fit['lambda'][0]:.6g}{fit['lambda'][1]:+.10g}i "
                                       f"(spectrum {fit['spectrum'][0]:.6g}{fit['spectrum'][1]:+.10g}i)")
    print(f"simulate {args.branch}: {sm['status']} at t = {sm['t_reached']:.6g}, {sm['steps']} steps"
          f"{fit_text}; wrote {os.path.join(args.out, 'simulation.npz')} and "
          f"{os.path.join(args.out, 'simulation.json')} ({sm['seconds']:.2f} s)")
    return 0 if sm["status"] in ("completed", "interrupted") else 1


def cmd_problems(args) -> int:
    """``coathanger problems``: list the built-in problems with their dimensions.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (with ``termination``, the
        :func:`terminate_as_interrupt` record).

    Returns
    -------
    int
        0.
    """
    from .problems import BUILTIN, get_model
    for name in BUILTIN:
        m = get_model(name)
        print(f"{name:8s} NDIM={m.ndim} NBC={m.nbc} NINT={m.nint}  {m.doc}")
    return 0


def main(argv=None) -> int:
    """The command line's entry point.

    Every error becomes one line on stderr (``--debug`` shows the traceback
    instead); SIGTERM is taken as Ctrl-C (:func:`terminate_as_interrupt`).

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0 success, 1 a computation that failed, 2 bad input, 3
        an internal error, 128 + the signal when interrupted.
    """
    with terminate_as_interrupt() as termination:
        return _command(argv, termination)


def _command(argv, termination) -> int:
    from . import __version__
    p = argparse.ArgumentParser(prog="coathanger", description=__doc__.splitlines()[0])
    p.add_argument("--version", action="version", version=f"coathanger {__version__}")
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
                    help="rod parameters (B, omega, T, chi, P, R, Gamma) or constants (NTST, DSMAX, ...), "
                         "or a scene's own keys (chart scenes: the grid, workers, loci, ...)")
    sc.add_argument("--list", action="store_true", help="list the scenes")
    sc.add_argument("--quiet", action="store_true", help="no progress lines")
    sc.set_defaults(func=cmd_scene)
    pr = sub.add_parser("problems", help="list the built-in problems")
    pr.set_defaults(func=cmd_problems)
    spc = sub.add_parser("spectrum", help="eigenvalues of the rod on a branch (spectrum.json, .png)")
    spc.add_argument("--branch", required=True, help="straight, or bN (the N-th helical branch)")
    spc.add_argument("--out", default=".")
    spc.add_argument("--count", type=int, default=10, help="eigenvalues with Im >= 0 (default 10)")
    spc.add_argument("--set", nargs="*", metavar="KEY=VALUE",
                     help="B, omega, T, chi, P, R, Gamma, damping (or gamma), LINBC, or constants (NTST, NCOL, ...)")
    spc.set_defaults(func=cmd_spectrum)
    sim = sub.add_parser("simulate", help="the rod in time from a branch solution plus a mode "
                         "(simulation.npz, .json)")
    sim.add_argument("--branch", required=True, help="straight, or bN (the N-th helical branch)")
    sim.add_argument("--out", default=".")
    sim.add_argument("--perturb", type=int, default=1,
                     help="K: the K-th eigenvalue (Im >= 0) of the start's spectrum, rightmost first; 0: none")
    sim.add_argument("--amplitude", type=float, default=1e-6)
    sim.add_argument("--t-end", type=float, default=10.0)
    sim.add_argument("--dt", type=float, default=0.02)
    sim.add_argument("--save-every", type=int, default=1)
    sim.add_argument("--quiet", action="store_true", help="no progress lines")
    sim.add_argument("--set", nargs="*", metavar="KEY=VALUE",
                     help="B, omega, T, chi, P, R, Gamma, damping (or gamma), LINBC, or constants (NTST, NCOL, ...)")
    sim.set_defaults(func=cmd_simulate)
    for sp in (r, sc, pr, spc, sim):
        sp.add_argument("--debug", action="store_true",
                        help="show the Python traceback of an error")
    # KEY=VALUE overrides may also follow the options (AUTO users write them last).
    args, extra = p.parse_known_args(argv)
    if extra:
        if args.command != "run" or any(x.startswith("-") for x in extra):
            p.error(f"unrecognized arguments: {' '.join(extra)}")
        args.overrides = list(args.overrides) + extra
    args.termination = termination
    if args.debug:
        return args.func(args)
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        try:
            return args.func(args)
        except KeyboardInterrupt:
            print(f"coathanger: {'terminated' if termination.signal else 'interrupted'}", file=sys.stderr)
            return 128 + (termination.signal or signal.SIGINT)
        except Exception as exc:  # noqa: BLE001 -- every error becomes one line
            text, code = error_line(exc)
            print(f"coathanger: {text}", file=sys.stderr)
            return code


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"coathanger: warning: {message}", file=sys.stderr)


def error_line(exc: BaseException) -> tuple[str, int]:
    """One line for the user and the exit status of an exception.

    Parameters
    ----------
    exc : BaseException
        The error.

    Returns
    -------
    text : str
        The line (whitespace collapsed).
    code : int
        2 for bad input (constants, files, expressions, parameters), 1 for a
        computation that failed, 3 for anything unexpected (a bug: rerun with
        --debug).
    """
    from .autofiles import AutoFileError
    from .constants import ConstantsError
    from .engine import EngineError
    from .runner import NoConvergence, RunError
    from .spectral import SpectrumError
    from .status import SPECTRUM
    text = " ".join(str(exc).split()) or type(exc).__name__
    if isinstance(exc, CLIError):
        return text, exc.code
    if isinstance(exc, (ConstantsError, AutoFileError)):
        return text, 2
    if isinstance(exc, NoConvergence):
        return f"no convergence: {text}", 1
    if isinstance(exc, SpectrumError) and SPECTRUM[exc.status].bad_input:
        return text, 2
    if isinstance(exc, (RunError, EngineError)):
        return text, 1
    if isinstance(exc, OSError):
        name = f": {exc.filename!r}" if exc.filename else ""
        return (f"{exc.strerror}{name}" if exc.strerror else text), 2
    if isinstance(exc, ValueError):
        return text, 2
    if isinstance(exc, (RuntimeError, ArithmeticError)):
        # the scenes' own failures (a branch that does not reach its target...)
        return text, 1
    return (f"internal error ({type(exc).__name__}: {text}); "
            "rerun with --debug for the traceback"), 3


if __name__ == "__main__":
    sys.exit(main())
