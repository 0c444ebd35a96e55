"""Check the options table (python/coathanger/options.py) against the engine.

The engine declares its settings in fortran/engine/settings.f90: the fields
of ``settings_t``, the names ``settings_from_names`` reads them by, and the
ranges ``check_settings`` refuses. This script parses the three and compares
them with the table, naming the field wherever they disagree; it also checks
that docs/constants.md is the page the table gives.

    python tools/check_options.py                 # check (exit 1 and the disagreements)
    python tools/check_options.py --write-docs    # rewrite docs/constants.md
    python tools/check_options.py --stamp FILE    # the build's: settings.f90 only, FILE written if it agrees

The build runs it (meson.build, options-check); tests/test_options.py too.
The table is imported by path: nothing of the package is needed.
"""

from __future__ import annotations

import argparse
import importlib.util
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OPTIONS_PY = ROOT / "python" / "coathanger" / "options.py"
STATUS_PY = ROOT / "python" / "coathanger" / "status.py"
SETTINGS_F90 = ROOT / "fortran" / "engine" / "settings.f90"
CONSTANTS_MD = ROOT / "docs" / "constants.md"


def load_options(path: Path = OPTIONS_PY, name: str = "coathanger_options_table"):
    """Import a module of the package that imports none of it, from its file.

    Parameters
    ----------
    path : Path
        The module's file (python/coathanger/options.py or status.py).
    name : str
        The name it is registered under in ``sys.modules``.

    Returns
    -------
    module
    """
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module       # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


# ------------------------------------------------------------------ reading Fortran
def _logical_lines(text: str) -> list[str]:
    """Free-form source as statements: comments dropped, '&' continuations joined."""
    out, pending = [], ""
    for raw in text.splitlines():
        line = _strip_comment(raw).rstrip()
        stripped = line.lstrip()
        if pending and stripped.startswith("&"):
            stripped = stripped[1:]
        if stripped.endswith("&"):
            pending += stripped[:-1] + " "
            continue
        out.append((pending + stripped).strip())
        pending = ""
    return [line for line in out if line]


def _strip_comment(line: str) -> str:
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "!":
            return line[:i]
    return line


def _block(lines: list[str], start: re.Pattern, end: re.Pattern, what: str) -> list[str]:
    for i, line in enumerate(lines):
        if start.match(line):
            for j in range(i + 1, len(lines)):
                if end.match(lines[j]):
                    return lines[i + 1:j]
            break
    raise ValueError(f"settings.f90: {what} not found")


def settings_fields(text: str) -> dict[str, str]:
    """The scalar fields of ``settings_t`` (allocatable ones left out).

    Parameters
    ----------
    text : str
        What settings.f90 holds.

    Returns
    -------
    dict
        Each field's name, lower case, and its kind, 'int' or 'real'.
    """
    lines = _logical_lines(text)
    body = _block(lines, re.compile(r"type\s*,\s*public\s*::\s*settings_t\b", re.I),
                  re.compile(r"end\s+type\b", re.I), "type settings_t")
    fields = {}
    for line in body:
        m = re.match(r"(integer|real\s*\(\s*dp\s*\))\s*(,[^:]*)?::\s*(.*)$", line, re.I)
        if not m or (m.group(2) and "allocatable" in m.group(2).lower()):
            continue
        kind = "int" if m.group(1).lower() == "integer" else "real"
        for name in m.group(3).split(","):
            fields[name.split("=")[0].strip().lower()] = kind
    return fields


def _settings_names(text: str) -> dict[str, tuple[str, str]]:
    """settings_from_names' reads: {NAME: ('int' or 'real', field)}."""
    out = {}
    for kind, name, field in re.findall(r"call\s+take_(int|real)\s*\(\s*'(\w+)'\s*,\s*st%(\w+)\s*\)",
                                        text, re.I):
        out[name] = (kind.lower(), field.lower())
    return out


_OPERAND = r"(?:abs\s*\(\s*st%\w+\s*\)|st%\w+\b(?!\s*[*/+-])|(?<![\w*/])[-+]?\d+(?:\.\d*)?(?:_dp)?(?![\w.*/]))"
_COMPARISON = re.compile(rf"({_OPERAND})\s*(<=|>=|==|/=|<|>)\s*({_OPERAND})", re.I)
_NEGATE = {"<": ">=", "<=": ">", ">": "<=", ">=": "<", "==": "/=", "/=": "=="}
_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "/=": "/="}


def _operand(text: str):
    text = re.sub(r"\s+", "", text)
    m = re.fullmatch(r"abs\(st%(\w+)\)", text, re.I)
    if m:
        return f"abs({m.group(1).upper()})"
    m = re.fullmatch(r"st%(\w+)", text, re.I)
    if m:
        return m.group(1).upper()
    return float(text.lower().replace("_dp", ""))


def _negated_spans(cond: str) -> list[tuple[int, int]]:
    """Spans of cond under a '.not.': a parenthesised group, or the comparison after it."""
    spans = []
    for m in re.finditer(r"\.not\.\s*", cond, re.I):
        j = m.end()
        if j < len(cond) and cond[j] == "(":
            depth = 0
            for k in range(j, len(cond)):
                depth += {"(": 1, ")": -1}.get(cond[k], 0)
                if depth == 0:
                    spans.append((j, k + 1))
                    break
        else:
            c = _COMPARISON.match(cond, j)
            spans.append((j, c.end() if c else j))
    return spans


def _requirement(left, op, right):
    """A requirement in one form: a setting on the left of a number, and
    between two settings the smaller on the left ('<' or '<=')."""
    if isinstance(left, float) and not isinstance(right, float):
        left, op, right = right, _FLIP[op], left
    if isinstance(right, float) and right.is_integer():
        right = int(right)
    if isinstance(right, str) and op in (">", ">="):
        left, op, right = right, _FLIP[op], left
    return left, op, right


def check_settings_requirements(text: str) -> dict[tuple, str]:
    """What ``check_settings`` requires of the scalar settings.

    A branch ``if (COND)`` refuses when COND holds: a comparison in it is
    the negation of a requirement, one under ``.not.`` the requirement itself.
    Comparisons about the start (``ntst0``, ``t0``...) and the arrays (ICP,
    THL, UZR) are left out.

    Parameters
    ----------
    text : str
        The source of settings.f90.

    Returns
    -------
    dict
        {(left, operator, right): the condition it came from}, a setting's
        name upper case (``abs(DS)`` for its absolute value), the right a
        number or a setting; between two settings the smaller is on the left.
    """
    lines = _logical_lines(text)
    body = _block(lines, re.compile(r"subroutine\s+check_settings\b", re.I),
                  re.compile(r"(contains\b|end\s+subroutine\b)", re.I), "subroutine check_settings")
    scalars = {name.upper() for name in settings_fields(text)}
    found = {}
    for line in body:
        m = re.match(r"(?:else\s+)?if\s*\((.*)\)\s*then$", line, re.I)
        if not m:
            continue
        cond = m.group(1)
        negated = _negated_spans(cond)
        for c in _COMPARISON.finditer(cond):
            if "st%" not in c.group(0).lower():
                continue
            left, op, right = _operand(c.group(1)), c.group(2), _operand(c.group(3))
            names = {re.sub(r"^abs\((\w+)\)$", r"\1", x) for x in (left, right) if isinstance(x, str)}
            if not names <= scalars:
                continue      # the arrays (ICP, THL, UZR): checked elementwise, not options
            under_not = any(a <= c.start() and c.end() <= b for a, b in negated)
            if not under_not:
                op = _NEGATE[op]
            found[_requirement(left, op, right)] = cond
    return found


def _finite_checks(text: str) -> set[str]:
    """The settings check_settings requires to be finite (ieee_is_finite(st%x))."""
    lines = _logical_lines(text)
    body = " ".join(_block(lines, re.compile(r"subroutine\s+check_settings\b", re.I),
                           re.compile(r"(contains\b|end\s+subroutine\b)", re.I), "check_settings"))
    return {m.upper() for m in re.findall(r"ieee_is_finite\s*\(\s*st%(\w+)\s*\)", body, re.I)}


def _refusal_names(text: str) -> list[tuple[str, str]]:
    """(key named in the message, field in the call) of every refuse_int/refuse_real."""
    return [(name, field.upper()) for name, field in
            re.findall(r"call\s+refuse_(?:int|real)\s*\(\s*'(\w+)'\s*,\s*st%(\w+)", text, re.I)]


# ------------------------------------------------------------------ the comparison
def _expected_requirements(opts) -> dict[tuple, str]:
    """What the table says check_settings must require: {(left, op, right): the option}."""
    want = {}
    implied_positive = {right for left, op, right, _, in_engine in opts.RELATIONS
                        if in_engine and left in opts.ENGINE_OPTIONS and opts.ENGINE_OPTIONS[left].positive}
    for o in opts.ENGINE_OPTIONS.values():
        if o.kind == "int":
            if o.engine_low is not None:
                want[(o.name, ">=", o.engine_low)] = o.name
            if o.maximum is not None:
                want[(o.name, "<=", o.maximum)] = o.name
        else:
            if o.positive and o.name not in implied_positive:
                want[(o.name, ">", 0)] = o.name
            if o.nonzero:
                want[(o.name, "/=", 0)] = o.name
    for left, op, right, _, in_engine in opts.RELATIONS:
        if in_engine:
            want[_requirement(left, op, right)] = left
    return want


def _field(name) -> str:
    return re.sub(r"^abs\((\w+)\)$", r"\1", str(name)).lower()


def _says(req) -> str:
    left, op, right = req
    return f"{left} {op} {right}"


def disagreements(opts, settings_text: str) -> list[str]:
    """Every way settings.f90 and the options table differ.

    Parameters
    ----------
    opts : module
        The options table, :mod:`coathanger.options`.
    settings_text : str
        The source of settings.f90.

    Returns
    -------
    list of str
        One sentence per disagreement, naming the field (empty: they agree).
    """
    out = []
    fields = settings_fields(settings_text)
    for name, o in opts.ENGINE_OPTIONS.items():
        field = name.lower()
        if field not in fields:
            out.append(f"settings_t has no field {field} for the engine setting {name} ({o.kind}) "
                       "of the options table")
        elif fields[field] != o.kind:
            out.append(f"settings_t field {field} is {fields[field]}, the options table's {name} "
                       f"is {o.kind}")
    for field, kind in fields.items():
        if field.upper() not in opts.ENGINE_OPTIONS:
            out.append(f"settings_t field {field} ({kind}) is not an engine setting of the options "
                       "table (add it to python/coathanger/options.py with engine=True)")
    names = _settings_names(settings_text)
    for name, o in opts.ENGINE_OPTIONS.items():
        if name not in names:
            out.append(f"settings_from_names does not read {name} (take_{o.kind}('{name}', "
                       f"st%{name.lower()}))")
        elif names[name] != (o.kind, name.lower()):
            kind, field = names[name]
            out.append(f"settings_from_names reads {name} as take_{kind} into st%{field}, the options "
                       f"table has {name} {o.kind} (field {name.lower()})")
    for name, (kind, field) in names.items():
        if name not in opts.ENGINE_OPTIONS:
            out.append(f"settings_from_names reads {name} into st%{field}, not an engine setting of the "
                       "options table")
    have = check_settings_requirements(settings_text)
    want = _expected_requirements(opts)
    for req, name in want.items():
        if req not in have:
            other = sorted(_says(r) for r in have if r[0] == req[0] and r[1][0] == req[1][0])
            also = f" (it checks {', '.join(other)})" if other else ""
            out.append(f"check_settings does not check {_says(req)} for field {_field(name)}, as the "
                       f"options table says{also}")
    for req, cond in have.items():
        if req not in want:
            out.append(f"check_settings checks {_says(req)} for field {_field(req[0])} "
                       f"({cond.strip()}), which the options table does not say")
    finite = _finite_checks(settings_text)
    for name in opts.ENGINE_REAL_KEYS:
        if name not in finite:
            out.append(f"check_settings does not check that field {name.lower()} is finite")
    for key, field in _refusal_names(settings_text):
        if key != field:
            out.append(f"check_settings refuses field {field.lower()} with a message naming {key}")
    return out


def _fortran_parameters(text: str, prefix: str) -> dict[str, int]:
    """The integer parameters named prefix* in a Fortran source: {name without prefix: value}."""
    out = {}
    for line in _logical_lines(text):
        m = re.match(r"integer\s*,\s*parameter\b[^:]*::\s*(.*)$", line, re.I)
        if not m:
            continue
        for name, value in re.findall(r"(\w+)\s*=\s*([-+]?\d+)", m.group(1)):
            if name.lower().startswith(prefix):
                out[name.lower()[len(prefix):]] = int(value)
    return out


def status_disagreements(status_module, root: Path = ROOT) -> list[str]:
    """Where the status tables and the engine's status codes differ.

    Parameters
    ----------
    status_module : module
        :mod:`coathanger.status`.
    root : Path
        The source tree the tables' Fortran files are read from.

    Returns
    -------
    list of str
        One sentence per disagreement, naming the code (empty: they agree).
    """
    out = []
    for table in status_module.TABLES:
        source = root / table.source
        codes = _fortran_parameters(source.read_text(encoding="utf-8"), table.prefix)
        for s in table:
            name = table.prefix + s.name
            if s.name not in codes:
                out.append(f"{table.source} has no parameter {name} (the {table.call}'s status {s.code})")
            elif codes[s.name] != s.code:
                out.append(f"{table.source}: {name} = {codes[s.name]}, the status table says {s.code}")
        known = {s.name for s in table}
        for name, code in codes.items():
            if name not in known:
                out.append(f"{table.source}: {table.prefix}{name} = {code} is not in the status table "
                           f"of the {table.call} (python/coathanger/status.py)")
    return out


def _docs_disagreement(opts, path: Path = CONSTANTS_MD) -> list[str]:
    """docs/constants.md against the page the table gives."""
    text = path.read_text(encoding="utf-8") if path.exists() else ""
    if text != opts.constants_markdown():
        return [f"{path.relative_to(ROOT)} is not the options table's page "
                "(python tools/check_options.py --write-docs)"]
    return []


def main(argv=None) -> int:
    """The command line (see the module's docstring).

    Parameters
    ----------
    argv : list of str or None
        The arguments (None: ``sys.argv[1:]``).

    Returns
    -------
    int
        0 when everything agrees, else 1 (the disagreements on stderr).
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write-docs", action="store_true", help="rewrite docs/constants.md")
    ap.add_argument("--stamp", help="write this file when everything agrees (the build's target)")
    ap.add_argument("--options", default=str(OPTIONS_PY))
    ap.add_argument("--settings", default=str(SETTINGS_F90))
    ap.add_argument("--status", default=str(STATUS_PY))
    ap.add_argument("--root", default=str(ROOT), help="the source tree (the status codes' files)")
    args = ap.parse_args(argv)
    opts = load_options(Path(args.options))
    if args.write_docs:
        CONSTANTS_MD.write_text(opts.constants_markdown(), encoding="utf-8")
    problems = disagreements(opts, Path(args.settings).read_text(encoding="utf-8"))
    problems += status_disagreements(load_options(Path(args.status), "coathanger_status_table"),
                                     Path(args.root))
    if not args.stamp:
        problems += _docs_disagreement(opts)
    for p in problems:
        print(f"options table vs engine: {p}", file=sys.stderr)
    if problems:
        return 1
    if args.stamp:
        Path(args.stamp).write_text("the options table agrees with settings.f90\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
