"""The options table: every AUTO constant and every engine setting, once.

Each :class:`Option` holds a name, its kind, its default, its range and its
meaning. From :data:`OPTIONS` come the keys a constants file may set and
their kinds (:data:`coathanger.constants.KEY_KINDS`), AUTO-07p's defaults
(:data:`coathanger.constants.DEFAULTS`), the ranges ``validate`` enforces,
the settings sent to the engine by name (:data:`ENGINE_INT_KEYS`,
:data:`ENGINE_REAL_KEYS`) and the reference page of the constants
(docs/constants.md, :func:`constants_markdown`).

The engine reads the same settings in ``settings_t`` and guards them again in
``check_settings`` (fortran/engine/settings.f90); tools/check_options.py
compares that file with this table at build time and names the field where
they disagree.

This module imports nothing from the package: the build imports it by path.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any, Optional

__all__ = ["Option", "OPTIONS", "CONSTANTS", "ENGINE_OPTIONS", "ENGINE_INT_KEYS", "ENGINE_REAL_KEYS",
           "RELATIONS", "KIND_MEANINGS", "HUGE", "option", "constants_markdown"]

#: AUTO's "no bound": HUGE(1d0)*0.99995, the default of RL0, RL1, A0, A1.
HUGE = sys.float_info.max * 0.99995

#: What each kind of value is, as a constants file writes it.
KIND_MEANINGS = {
    "int": "an integer",
    "real": "a finite real",
    "irs": "a label number or a label such as 'UZ1'",
    "icp": "a list of parameter indices or names",
    "indexed": "{index or name: real}",
    "multi": "{index or name: [reals]}",
    "strlist": "a list of point types, e.g. ['LP0', 'BP']",
    "names": "{index: 'name'}",
    "str": "a string",
    "intlist": "a list of integers",
}

_UNSET = object()


@dataclass(frozen=True, eq=False)
class Option:
    """One constant of a constants file or one setting of the engine.

    Parameters
    ----------
    name : str
        The key, as AUTO spells it (case-sensitive).
    kind : str
        One of :data:`KIND_MEANINGS`.
    default : object
        AUTO-07p's default (main.f90 INIT, homcont.f90 INSTRHO, the manual's
        default constants file); a mutable default is copied on every use.
    meaning : str
        One sentence for the reference page.
    minimum, maximum : int or None
        Integers: the range a constants file may give (``validate``).
    positive : bool
        Reals: must be > 0 (every real must be finite).
    nonzero : bool
        Must not be 0.
    engine : bool
        Sent to the engine by name (a field of ``settings_t``).
    engine_minimum : int or None
        The engine's least value where it is stricter than a file's.
    engine_default : object
        The value a direct engine call takes when the setting is not given,
        where it differs from ``default``.
    constant : bool
        False for an engine setting the runner derives (not a key of a file).
    ignored : bool
        Accepted in a file and not used by coathanger (HomCont's keys).
    own : bool
        coathanger's own key (AUTO-07p would refuse it).
    range_text : str
        The range in words where it is more than a bound (the reference page).
    """

    name: str
    kind: str
    default: Any
    meaning: str
    minimum: Optional[int] = None
    maximum: Optional[int] = None
    positive: bool = False
    nonzero: bool = False
    engine: bool = False
    engine_minimum: Optional[int] = None
    engine_default: Any = _UNSET
    constant: bool = True
    ignored: bool = False
    own: bool = False
    range_text: str = ""

    @property
    def engine_low(self) -> Optional[int]:
        """The least value the engine accepts (integers)."""
        return self.minimum if self.engine_minimum is None else self.engine_minimum

    @property
    def engine_fallback(self) -> Any:
        """The value the engine gets when a run does not give this setting."""
        return self.default if self.engine_default is _UNSET else self.engine_default

    @property
    def range(self) -> str:
        """The range in words ('' when any value of the kind will do)."""
        if self.range_text:
            return self.range_text
        parts = []
        if self.minimum is not None and self.maximum is not None:
            parts.append(f"{self.minimum} <= {self.name} <= {self.maximum}")
        elif self.minimum is not None:
            parts.append(f">= {self.minimum}")
        if self.positive:
            parts.append("> 0")
        if self.nonzero:
            parts.append("!= 0")
        if self.engine and self.engine_minimum is not None:
            parts.append(f"the engine runs only with >= {self.engine_minimum}")
        return "; ".join(parts)


_I, _R = "int", "real"

#: Every option; a file's keys in AUTO's order (READC, then parseC's, then HomCont's).
OPTIONS: tuple[Option, ...] = (
    # --- the problem
    Option("NDIM", _I, 2, "Dimension of the system u' = f(u, p); taken from the problem, a file's "
           "value must agree."),
    Option("IPS", _I, 1, "Problem type: 1 equilibria (algebraic), 2 periodic orbits of u' = f, "
           "4 boundary value problem. validate sets 4 for a BVP when the file does not say.",
           engine=True, engine_default=4, range_text="1, 2 or 4 (the problem's types)"),
    Option("ILP", _I, 1, "Fold (LP) detection: 0 off, otherwise on.", engine=True),
    Option("NTST", _I, 20, "Number of mesh intervals.", minimum=1, engine=True),
    Option("NCOL", _I, 4, "Collocation points per mesh interval (Gauss points).", minimum=2, maximum=7,
           engine=True),
    Option("IAD", _I, 3, "Adapt the mesh every IAD steps; 0: a fixed mesh.", minimum=0, engine=True),
    Option("IADS", _I, 1, "Adapt the step size every IADS steps; 0: a fixed step.", minimum=0,
           engine=True),
    Option("ISP", _I, 2, "Bifurcation detection, 0 none. Equilibria: BP for ISP /= 0, HB also "
           "unless ISP = 3. BVPs: BP from the determinant for abs(ISP) >= 2 except 4; with "
           "NEIG > 0, HB and HH. Periodic orbits: PD and TR for ISP = 2 or 4.", engine=True),
    Option("ISW", _I, 1, "Branch switching: 1 continue the branch of the start, -1 switch branches "
           "at a BP, 2 continue the start's special point in two parameters (an LP or HB of "
           "equilibria, an LP, BP or HB of a BVP).", range_text="1, -1, or 2 with IPS 1 or 4"),
    Option("IPLT", _I, 0, "The solution measure AUTO prints (written to the b-file header, "
           "not used by the engine)."),
    Option("NBC", _I, 0, "Number of boundary conditions; taken from the problem, a file's value "
           "must agree."),
    Option("NINT", _I, 0, "Number of integral conditions; taken from the problem, a file's value "
           "must agree."),
    Option("NMX", _I, 0, "Most steps of a run. AUTO's default 0 stops at once: the engine refuses "
           "it, a run must give NMX.", minimum=0, engine=True, engine_minimum=1),
    Option("NPR", _I, 0, "Label and store a solution every NPR steps; 0: only special points.",
           minimum=0, engine=True),
    Option("MXBF", _I, 10, "AUTO's automatic branch switching limit (kept in files, not used)."),
    Option("IID", _I, 2, "AUTO's diagnostic level (kept in files, not used)."),
    Option("ITMX", _I, 9, "Iterations to locate a special point (bisection / secant on its test).",
           minimum=0, engine=True),
    Option("ITNW", _I, 5, "Most Newton iterations of a step's corrector.", minimum=1, engine=True),
    Option("NWTN", _I, 3, "Newton iterations with a fresh Jacobian; the later ones reuse its "
           "factorisation (chord).", minimum=0, engine=True),
    Option("JAC", _I, 0, "AUTO: whether derivatives are supplied (coathanger generates them from "
           "the model; kept in files)."),
    Option("NPAR", _I, 36, "Number of parameters; at least the problem's (validate sets it)."),
    Option("IBR", _I, 0, "Number of the branch the run computes; 0: derived from the start.",
           minimum=0),
    Option("LAB", _I, 0, "AUTO's first label of a run (kept in files).", minimum=0),
    Option("IIS", _I, 3, "AUTO's Floquet-multiplier setting (kept in files, not used)."),
    Option("NEIG", _I, 0, "coathanger's own: eigenvalues of the problem's declared linearisation "
           "computed at every point of a BVP (nearest 0), giving stability in PT's sign and HB/HH "
           "events; 0 off. Equilibria always have all of F_u's and refuse NEIG > 0.",
           minimum=0, engine=True, own=True),
    # --- reals
    Option("DS", _R, 0.01, "First step (its sign sets the direction); DS='-' reverses it. A DS "
           "above DSMAX starts at DSMAX.", nonzero=True, engine=True,
           range_text="DSMIN <= abs(DS); != 0"),
    Option("DSMIN", _R, 0.005, "Least step: a step that fails at DSMIN ends the run (MX).",
           positive=True, engine=True),
    Option("DSMAX", _R, 0.1, "Largest step.", positive=True, engine=True,
           range_text="> 0; DSMIN <= DSMAX"),
    Option("RL0", _R, -HUGE, "Lower bound of the principal parameter PAR(ICP(1)): the run ends "
           "there (EP).", engine=True, range_text="RL0 < RL1"),
    Option("RL1", _R, HUGE, "Upper bound of the principal parameter.", engine=True,
           range_text="RL0 < RL1"),
    Option("A0", _R, -HUGE, "Lower bound of the principal solution measure (the L2 norm).",
           engine=True, range_text="A0 < A1"),
    Option("A1", _R, HUGE, "Upper bound of the principal solution measure.", engine=True,
           range_text="A0 < A1"),
    Option("EPSL", _R, 1e-7, "Newton's relative tolerance on the parameters.", positive=True,
           engine=True),
    Option("EPSU", _R, 1e-7, "Newton's relative tolerance on the solution.", positive=True,
           engine=True),
    Option("EPSS", _R, 1e-5, "Relative tolerance of the location of a special point.",
           positive=True, engine=True),
    # --- structured
    Option("IRS", "irs", 0, "The solution to start from: its label or a label such as 'UZ1' "
           "in the s-file; 0: the problem's own starting solution."),
    Option("ICP", "icp", [1], "The continuation parameters; the first NBC + NINT - NDIM + 1 "
           "(BVP; equilibria 1, or 2 with ISW = 2) are free, the rest printed."),
    Option("THL", "indexed", {}, "Weights of the parameters in the arclength (default 1).",
           range_text="every weight >= 0"),
    Option("THU", "indexed", {}, "Weights of the solution components in the arclength (default 1).",
           range_text="every weight >= 0"),
    Option("U", "indexed", {}, "Values that replace components of the starting solution."),
    Option("PAR", "indexed", {}, "Values that replace parameters of the starting solution."),
    Option("UZR", "multi", {}, "Parameter values where a point is labelled (UZ); a negative "
           "index (AUTO's '-name') stops there."),
    Option("UZSTOP", "multi", {}, "Parameter values where the run is labelled (UZ) and stops."),
    Option("SP", "strlist", [], "Detection per point type: 'LP0' / 'BP0' turn fold / branch "
           "point detection off, 'BP3' stops at the third BP (LP, BP, UZ, EP, MX only)."),
    Option("STOP", "strlist", [], "As SP: 'LP2' stops at the second LP, 'BP0' turns BPs off."),
    Option("unames", "names", {}, "Names of the solution components (merged with the problem's)."),
    Option("parnames", "names", {}, "Names of the parameters (merged with the problem's)."),
    Option("e", "str", "", "The equations' name (AUTO's e-file)."),
    Option("s", "str", "", "The s-file to restart from (IRS)."),
    Option("dat", "str", "", "A data file with a starting solution (AUTO's dat-file)."),
    Option("sv", "str", "", "Where to save the run's b-, s- and d-files."),
    Option("TY", "str", "", "AUTO's type of the restart label (kept in files)."),
    # --- HomCont's keys (INSTRHO): accepted, not used by coathanger
    Option("NUNSTAB", _I, -1, "HomCont: unstable eigenvalues of the saddle (ignored).", ignored=True),
    Option("NSTAB", _I, -1, "HomCont: stable eigenvalues of the saddle (ignored).", ignored=True),
    Option("IEQUIB", _I, 1, "HomCont: how the equilibrium is given (ignored).", ignored=True),
    Option("ITWIST", _I, 0, "HomCont: compute the orientation (ignored).", ignored=True),
    Option("ISTART", _I, 5, "HomCont: how the start is built (ignored).", ignored=True),
    Option("IREV", "intlist", [], "HomCont: reversible components (ignored).", ignored=True),
    Option("IFIXED", "intlist", [], "HomCont: fixed test functions (ignored).", ignored=True),
    Option("IPSI", "intlist", [], "HomCont: activated test functions (ignored).", ignored=True),
    # --- engine settings the runner derives (not keys of a file)
    Option("STOP_BP", _I, 0, "Stop at the n-th BP (0: never), from SP or STOP 'BPn'.",
           minimum=0, engine=True, constant=False),
    Option("STOP_LP", _I, 0, "Stop at the n-th LP (0: never), from SP or STOP 'LPn'.",
           minimum=0, engine=True, constant=False),
)

#: The keys of a constants file, by name.
CONSTANTS: dict[str, Option] = {o.name: o for o in OPTIONS if o.constant}
#: The settings the engine takes by name.
ENGINE_OPTIONS: dict[str, Option] = {o.name: o for o in OPTIONS if o.engine}
ENGINE_INT_KEYS: tuple[str, ...] = tuple(o.name for o in OPTIONS if o.engine and o.kind == _I)
ENGINE_REAL_KEYS: tuple[str, ...] = tuple(o.name for o in OPTIONS if o.engine and o.kind == _R)

#: Relations between settings: (left, operator, right), where a name in
#: abs() is its absolute value, and whether a file's constants are held to
#: it (``validate``) and the engine (``check_settings``). A DS above DSMAX
#: is a file's right (AUTO's demo ab has one): the runner clips it.
RELATIONS: tuple[tuple[str, str, str, bool, bool], ...] = (
    ("DSMIN", "<=", "DSMAX", True, True),
    ("DSMIN", "<=", "abs(DS)", True, True),
    ("abs(DS)", "<=", "DSMAX", False, True),
    ("RL0", "<", "RL1", True, True),
    ("A0", "<", "A1", True, True),
)

assert len(CONSTANTS) + sum(not o.constant for o in OPTIONS) == len(OPTIONS)
assert all(o.kind in KIND_MEANINGS for o in OPTIONS)


def option(name: str) -> Option:
    """The :class:`Option` named ``name``.

    Parameters
    ----------
    name : str
        A key of a constants file or an engine setting (STOP_BP).

    Returns
    -------
    Option

    Raises
    ------
    KeyError
        If the table has no such option.
    """
    for o in OPTIONS:
        if o.name == name:
            return o
    raise KeyError(name)


def _format_default(o: Option) -> str:
    v = o.default
    if o.kind == _R and abs(v) == HUGE:
        return "-HUGE" if v < 0 else "HUGE"
    return repr(v)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def constants_markdown() -> str:
    """The reference page of the constants, docs/constants.md (generated).

    Returns
    -------
    str
        A Markdown page with one table row per option of :data:`OPTIONS`.
    """
    out = [
        "# Constants and engine settings",
        "",
        "<!-- Generated from python/coathanger/options.py by "
        "`python tools/check_options.py --write-docs`: edit the table there. -->",
        "",
        "Every key of an AUTO constants file (`c.NAME`) that coathanger accepts, and the",
        "settings its engine takes. One table in `coathanger.options` gives the kinds, the",
        "defaults (AUTO-07p's), the ranges `constants.validate` enforces and the settings",
        "sent to the engine; the build checks it against `settings_t` and `check_settings`",
        "in fortran/engine/settings.f90. HUGE is AUTO's `HUGE(1d0)*0.99995` (1.7976e308).",
        "A value out of range is a `ConstantsError` naming the key, the file and the line",
        "([auto-compat.md](auto-compat.md)).",
        "",
        "Engine: `yes` sent to the engine by name; `derived` an engine setting the runner",
        "derives (not a key of a file); `ignored` accepted and not used (HomCont's keys).",
        "",
        "| Key | Kind | Default | Range | Engine | Meaning |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for o in OPTIONS:
        engine = "derived" if not o.constant else "ignored" if o.ignored else "yes" if o.engine else ""
        if o.engine and o.engine_default is not _UNSET:
            engine += f" (default {o.engine_default!r} in a direct engine call)"
        meaning = o.meaning + (" (coathanger's own key)" if o.own else "")
        out.append(f"| {o.name} | {KIND_MEANINGS[o.kind]} | `{_format_default(o)}` | "
                   f"{_cell(o.range)} | {engine} | {_cell(meaning)} |")
    out += ["", "Relations between settings (checked by `validate` and by the engine):", ""]
    for left, op, right, in_file, in_engine in RELATIONS:
        who = "both" if in_file and in_engine else "the engine only (the runner clips DS)" \
            if in_engine else "validate only"
        out.append(f"- {left} {op} {right}: {who}")
    return "\n".join(out) + "\n"
