"""AUTO-07p constants files (``c.NAME``) and command-line overrides.

A constants file is a list of ``KEY = value`` pairs separated by commas,
spaces or line breaks; values are numbers, quoted strings, lists ``[...]`` and
dicts ``{...}`` (Python-literal syntax, which may span lines).  Comments start
with ``#`` or ``!`` (AUTO's Python layer also skips lines starting with
``_``).  AUTO's old numeric format (ten fixed lines: ``NDIM IPS IRS ILP``,
``NICP ICP...``, ...) is read too.  Values are parsed safely (no ``eval``):
``ast.literal_eval`` first, then a small parser for what AUTO accepts beyond
Python literals (Fortran ``1.0d-7`` exponents, unquoted names such as
``ICP = [lambda]`` or ``{PAR(1): 0.5}``, space-separated lists).

Every key that AUTO-07p 0.9 accepts (its Fortran reader ``READC``/``INSTRHO``
and its Python ``parseC``) is accepted; any other key is an error that names
the key and the file and suggests the closest valid key.  Keys that the
coathanger engine does not use (HomCont's) are accepted and ignored: see
:data:`IGNORED_KEYS`.

``Constants`` maps every key to its value, falling back to AUTO-07p's default
(``DEFAULTS``, from AUTO's ``main.f90``/``INIT`` and the manual's default
constants file). The keys, kinds, defaults and ranges are those of the
options table, :mod:`coathanger.options` (docs/constants.md).  ``validate()`` checks a set of constants against a problem
and returns a resolved copy (parameter names turned into 1-based indices).
"""

from __future__ import annotations

import ast
import copy
import difflib
import math
import os
import re
from collections.abc import MutableMapping
from typing import Any, Iterable, Mapping, Optional, Sequence, Union

from .options import CONSTANTS, HUGE

__all__ = [
    "ConstantsError", "Constants", "KEY_KINDS", "ALL_KEYS", "OWN_KEYS", "DEFAULTS",
    "IGNORED_KEYS", "read_constants", "parse_constants", "parse_override",
    "parse_overrides", "validate", "suggest_key", "resolve_parameter",
    "write_constants",
]


class ConstantsError(ValueError):
    """A bad AUTO constant: unknown key, bad value, or inconsistent with the
    problem.  ``key``, ``value``, ``expected`` and ``source`` (the file) are
    kept as attributes; the message names all that are known."""

    def __init__(self, message: str, key: Optional[str] = None,
                 value: Any = None, expected: Any = None,
                 source: Optional[str] = None, line: Optional[int] = None):
        super().__init__(message)
        self.key, self.value, self.expected = key, value, expected
        self.source, self.line = source, line


# --------------------------------------------------------------------------
# the keys AUTO-07p 0.9 accepts, their kinds and defaults
# --------------------------------------------------------------------------

_INT = "int"
_REAL = "real"
#: Every key a constants file may set and its kind (coathanger.options).
KEY_KINDS: dict[str, str] = {name: o.kind for name, o in CONSTANTS.items()}
ALL_KEYS: tuple[str, ...] = tuple(KEY_KINDS)
#: The keys that are coathanger's own (AUTO-07p would refuse them).
OWN_KEYS: tuple[str, ...] = tuple(name for name, o in CONSTANTS.items() if o.own)

#: Keys AUTO accepts that the coathanger BVP engine ignores.
IGNORED_KEYS = frozenset(name for name, o in CONSTANTS.items() if o.ignored)

_HUGE = HUGE   # AUTO: HUGE(1d0)*0.99995

#: AUTO-07p's defaults (src/main.f90 INIT, src/homcont.f90 INSTRHO, and the
#: manual's default constants file).
DEFAULTS: dict[str, Any] = {name: o.default for name, o in CONSTANTS.items()}

#: The least value of an integer constant (validate() refuses a smaller one;
#: the engine's check_settings refuses them again).
INT_MINIMA: dict[str, int] = {name: o.minimum for name, o in CONSTANTS.items()
                              if o.kind == _INT and o.minimum is not None}
#: The largest value of an integer constant.
INT_MAXIMA: dict[str, int] = {name: o.maximum for name, o in CONSTANTS.items()
                              if o.kind == _INT and o.maximum is not None}
#: Real constants that must be > 0 (all reals must be finite: see _real).
POSITIVE_REALS = tuple(name for name, o in CONSTANTS.items() if o.kind == _REAL and o.positive)
#: ISW values the engine supports: 1 (continue) and -1 (switch at a BP).
SUPPORTED_ISW = (1, -1)
#: Problem types whose folds ISW = 2 continues (equilibria, BVPs: coathanger.equilibria, .folds).
FOLD_IPS = (1, 2, 4)
#: The engine's integers are 32-bit.
_INT32_MAX = 2**31 - 1

_TY_NAMES = ("BP", "LP", "HB", "HH", "UZ", "PD", "TR", "EP", "MX", "RG", "BT", "CP",
             "ZH", "GH", "R1", "R2", "R3", "R4", "LPD", "LTR", "PTR", "TTR")


def suggest_key(key: str) -> Optional[str]:
    """The valid key closest to a misspelt one (case first, then difflib)."""
    for k in ALL_KEYS:
        if k.lower() == key.lower():
            return k
    m = difflib.get_close_matches(key, ALL_KEYS, n=1, cutoff=0.6)
    if not m:
        m = difflib.get_close_matches(key.upper(), ALL_KEYS, n=1, cutoff=0.6)
    return m[0] if m else None


def _where(source: Optional[str], line: Optional[int]) -> str:
    s = source or "<constants>"
    return f"{s}, line {line}" if line else s


def _unknown_key(key: str, source: Optional[str],
                 line: Optional[int] = None) -> ConstantsError:
    hint = suggest_key(key)
    msg = f"{_where(source, line)}: unknown AUTO constant {key!r}"
    msg += f" (did you mean {hint!r}?)" if hint else \
        " (not a key AUTO-07p accepts)"
    return ConstantsError(msg, key=key, source=source, line=line,
                          expected=hint)


# --------------------------------------------------------------------------
# value parsing
# --------------------------------------------------------------------------

_FORTRAN_D = re.compile(r"(?<=[0-9.])[dD](?=[+-]?\d)")
_FORTRAN_NOE = re.compile(r"^([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d{3})$")


def auto_float(text: str) -> float:
    """A float as AUTO writes or accepts it: '1e-7', '1.0D-07', '1.7976+308'
    (Fortran drops the E for 3-digit exponents)."""
    s = text.strip()
    try:
        return float(s)
    except ValueError:
        pass
    s2 = _FORTRAN_D.sub("e", s)
    m = _FORTRAN_NOE.match(s2)
    if m:
        s2 = m.group(1) + "e" + m.group(2)
    return float(s2)


class _Scanner:
    """Parser for AUTO values beyond Python literals."""

    STOP = set(" \t\r\n,:]})[{")

    def __init__(self, text: str):
        self.s, self.i = text, 0

    def ws(self):
        while self.i < len(self.s) and self.s[self.i] in " \t\r\n":
            self.i += 1

    def seps(self):
        while self.i < len(self.s) and self.s[self.i] in " \t\r\n,":
            self.i += 1

    def value(self):
        self.ws()
        if self.i >= len(self.s):
            raise ValueError("missing value")
        c = self.s[self.i]
        if c in "[(":
            close = "]" if c == "[" else ")"
            self.i += 1
            out = []
            while True:
                self.seps()
                if self.i >= len(self.s):
                    raise ValueError(f"missing {close!r}")
                if self.s[self.i] == close:
                    self.i += 1
                    return out
                out.append(self.value())
        if c == "{":
            self.i += 1
            out = {}
            while True:
                self.seps()
                if self.i >= len(self.s):
                    raise ValueError("missing '}'")
                if self.s[self.i] == "}":
                    self.i += 1
                    return out
                k = self.value()
                self.ws()
                if self.i >= len(self.s) or self.s[self.i] != ":":
                    raise ValueError(f"missing ':' after dict key {k!r}")
                self.i += 1
                if isinstance(k, list):
                    k = tuple(k)
                out[k] = self.value()
        if c in "'\"":
            j = self.i + 1
            buf = []
            while True:
                if j >= len(self.s):
                    raise ValueError("unterminated string")
                if self.s[j] == c:
                    if j + 1 < len(self.s) and self.s[j + 1] == c:
                        buf.append(c)       # '' inside '...' (Fortran)
                        j += 2
                        continue
                    break
                buf.append(self.s[j])
                j += 1
            self.i = j + 1
            return "".join(buf)
        if c in "]}):":
            raise ValueError(f"unexpected {c!r}")
        j, depth = self.i, 0
        while j < len(self.s):
            ch = self.s[j]
            if ch == "(":
                depth += 1
            elif ch == ")":
                if depth == 0:
                    break
                depth -= 1
            elif ch in self.STOP and depth == 0:
                break
            j += 1
        tok = self.s[self.i:j]
        self.i = j
        if re.fullmatch(r"[+-]?\d+", tok):
            return int(tok)
        try:
            return auto_float(tok)
        except ValueError:
            return tok


def _parse_value_text(text: str) -> Any:
    t = text.strip()
    if t == "":
        raise ValueError("missing value")
    try:
        v = ast.literal_eval(t)
        if not isinstance(v, (set, frozenset, complex, bytes)):
            return v
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
        pass
    sc = _Scanner(t)
    v = sc.value()
    sc.seps()
    if sc.i != len(t):
        raise ValueError(f"unexpected text {t[sc.i:]!r} after the value")
    return v


def _key_of(k: Any, what: str) -> Union[int, str]:
    if isinstance(k, bool):
        raise ValueError(f"{what} {k!r} is not a parameter index or name")
    if isinstance(k, int):
        return k
    if isinstance(k, float) and k.is_integer():
        return int(k)
    if isinstance(k, str):
        s = k.strip()
        if re.fullmatch(r"[+-]?\d+", s):
            return int(s)
        if s:
            return s
    raise ValueError(f"{what} {k!r} is not an index or a name")


def _pairs(v: Any, key: str):
    if isinstance(v, Mapping):
        return list(v.items())
    if isinstance(v, (list, tuple)):
        out = []
        for x in v:
            if isinstance(x, Mapping) and "PAR index" in x:
                out.append((x["PAR index"], x["PAR value"]))
            elif isinstance(x, (list, tuple)) and len(x) == 2:
                out.append((x[0], x[1]))
            else:
                raise ValueError(f"expected {{index: value}} pairs, got {x!r}")
        return out
    raise ValueError(f"expected a dict such as {{1: 0.5}}, got {v!r}")


def _real(x: Any, what: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        if isinstance(x, str):
            try:
                x = auto_float(x)
            except ValueError:
                raise ValueError(f"{what} must be a number, got {x!r}") from None
        else:
            raise ValueError(f"{what} must be a number, got {x!r}")
    try:
        v = float(x)
    except OverflowError:
        raise ValueError(f"{what} must be a finite number, got {x!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{what} must be a finite number, got {x!r}")
    return v


def _coerce(key: str, v: Any) -> Any:
    """Check and normalise a value for key (raises ValueError)."""
    kind = KEY_KINDS[key]
    if kind == _INT:
        if isinstance(v, str) and re.fullmatch(r"\s*[+-]?\d+\s*", v):
            v = int(v)
        if isinstance(v, bool) or not isinstance(v, int):
            raise ValueError(f"must be an integer, got {v!r}")
        return int(v)
    if kind == _REAL:
        return _real(v, "value")
    if kind == "irs":
        try:
            k = _key_of(v, "IRS")
        except ValueError:
            k = None
        if isinstance(k, int):
            return k
        if isinstance(k, str) and re.fullmatch(r"[A-Za-z]{2,3}\d+", k) and \
                re.match(r"[A-Za-z]+", k).group(0).upper() in _TY_NAMES:
            return k
        raise ValueError(f"must be a label number or a label such as 'UZ1',"
                         f" got {v!r}")
    if kind == "icp":
        items = list(v) if isinstance(v, (list, tuple)) else [v]
        if not items:
            raise ValueError("ICP must list at least one parameter")
        return [_key_of(x, "ICP entry") for x in items]
    if kind == "intlist":
        items = list(v) if isinstance(v, (list, tuple)) else [v]
        out = []
        for x in items:
            if isinstance(x, bool) or not isinstance(x, int):
                raise ValueError(f"must be a list of integers, got {v!r}")
            out.append(int(x))
        return out
    if kind == "indexed":
        out = {}
        for k, x in _pairs(v, key):
            out[_key_of(k, f"{key} key")] = _real(x, f"{key}[{k!r}]")
        return out
    if kind == "multi":
        out: dict = {}
        for k, x in _pairs(v, key):
            vals = list(x) if isinstance(x, (list, tuple)) else [x]
            kk = _key_of(k, f"{key} key")
            out.setdefault(kk, []).extend(_real(y, f"{key}[{k!r}]")
                                          for y in vals)
        return out
    if kind == "names":
        out = {}
        for k, x in _pairs(v, key):
            kk = _key_of(k, f"{key} key")
            if not isinstance(kk, int):
                raise ValueError(f"{key} keys must be 1-based indices, got {k!r}")
            if not isinstance(x, str) or not x.strip():
                raise ValueError(f"{key}[{k}] must be a name string, got {x!r}")
            out[kk] = x.strip()
        return dict(sorted(out.items()))
    if kind == "str":
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            return str(v)
        if not isinstance(v, str):
            raise ValueError(f"must be a string, got {v!r}")
        return v
    if kind == "strlist":
        items = list(v) if isinstance(v, (list, tuple)) else [v]
        for x in items:
            if not isinstance(x, str):
                raise ValueError(f"must be a list of strings such as "
                                 f"['LP0', 'UZ1'], got {v!r}")
        return [x.strip() for x in items]
    raise AssertionError(kind)


# --------------------------------------------------------------------------
# Constants
# --------------------------------------------------------------------------

class Constants(MutableMapping):
    """AUTO constants: a mapping over every AUTO key, the explicit values
    first and AUTO-07p's defaults otherwise.

    ``c["NTST"]`` gives the value (set or default); ``c.explicit()`` the keys
    that were set; ``c.is_set(key)``; ``c.updated(**overrides)`` a validated
    copy with overrides (``DS='-'`` reverses DS, as in AUTO); ``c.source`` the
    file it came from (used in error messages); ``c.to_text()`` an AUTO
    constants file.  Setting an unknown key raises :class:`ConstantsError`.
    """

    def __init__(self, values: Optional[Mapping] = None,
                 source: str = "<constants>", **kw):
        self._values: dict[str, Any] = {}
        self._lines: dict[str, int] = {}
        # Where a key was set when not in self.source (an override).
        self._origins: dict[str, str] = {}
        self.source = source
        for k, v in dict(values or {}, **kw).items():
            self[k] = v

    # --- mapping protocol
    def __getitem__(self, key: str) -> Any:
        if key in self._values:
            return self._values[key]
        if key in DEFAULTS:
            return copy.deepcopy(DEFAULTS[key])
        raise KeyError(key)

    def __setitem__(self, key: str, value: Any) -> None:
        self._set(key, value, None)

    def _set(self, key: str, value: Any, line: Optional[int]) -> None:
        if key not in KEY_KINDS:
            raise _unknown_key(key, self.source, line)
        if key == "DS" and isinstance(value, str) and value.strip() == "-":
            value = -self["DS"]
        try:
            self._values[key] = _coerce(key, value)
        except ValueError as exc:
            raise ConstantsError(
                f"{_where(self.source, line)}: bad value for {key}: {exc}",
                key=key, value=value, source=self.source, line=line) from None
        if line is not None:
            self._lines[key] = line
        else:
            self._lines.pop(key, None)
        self._origins.pop(key, None)

    def __delitem__(self, key: str) -> None:
        if key not in KEY_KINDS:
            raise KeyError(key)
        self._values.pop(key, None)
        self._lines.pop(key, None)
        self._origins.pop(key, None)

    def __iter__(self):
        return iter(ALL_KEYS)

    def __len__(self) -> int:
        return len(ALL_KEYS)

    def __contains__(self, key) -> bool:
        return key in KEY_KINDS

    def __repr__(self) -> str:
        return f"Constants({self._values!r}, source={self.source!r})"

    def __eq__(self, other) -> bool:
        if isinstance(other, Constants):
            return dict(self) == dict(other)
        return NotImplemented

    # --- extras
    def is_set(self, key: str) -> bool:
        return key in self._values

    def explicit(self) -> dict[str, Any]:
        """The keys that were set (file order), with their values."""
        return copy.deepcopy(self._values)

    def line_of(self, key: str) -> Optional[int]:
        return self._lines.get(key)

    def source_of(self, key: str) -> str:
        """The file (or '<overrides>') a key's value came from."""
        return self._origins.get(key, self.source)

    def ignored(self) -> list[str]:
        """Explicit keys that AUTO accepts but coathanger's engine ignores."""
        return [k for k in self._values if k in IGNORED_KEYS]

    def copy(self) -> "Constants":
        new = Constants(source=self.source)
        new._values = copy.deepcopy(self._values)
        new._lines = dict(self._lines)
        new._origins = dict(self._origins)
        return new

    def updated(self, _source: Optional[str] = None,
                **overrides) -> "Constants":
        """A copy with keyword overrides applied (validated like a file:
        unknown keys and bad values raise ConstantsError)."""
        new = self.copy()
        saved = new.source
        new.source = _source or "<overrides>"
        try:
            for k, v in overrides.items():
                new[k] = v
                new._origins[k] = new.source
        finally:
            new.source = saved
        return new

    def to_text(self, explicit_only: bool = True) -> str:
        """AUTO-07p constants-file text (new style, parseC's layout)."""
        return _format_constants(self, explicit_only)


# --------------------------------------------------------------------------
# reading files
# --------------------------------------------------------------------------

_KEY_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _skip_comment_lines(text: str, i: int) -> int:
    return text.find("\n", i) if text.find("\n", i) >= 0 else len(text)


def _scan_value_end(text: str, i: int) -> int:
    """End index of the value starting at i (brackets and quotes balanced,
    comments inside brackets skipped)."""
    n = len(text)
    if i >= n:
        return i
    c = text[i]
    if c in "'\"":
        j = i + 1
        while j < n:
            if text[j] == c:
                if j + 1 < n and text[j + 1] == c:
                    j += 2
                    continue
                return j + 1
            if text[j] == "\n":
                break
            j += 1
        raise ValueError("unterminated string")
    if c in "[{(":
        depth, j, quote = 0, i, None
        while j < n:
            ch = text[j]
            if quote:
                if ch == quote:
                    quote = None
            elif ch in "'\"":
                quote = ch
            elif ch in "#!":
                j = _skip_comment_lines(text, j)
                continue
            elif ch in "[{(":
                depth += 1
            elif ch in "]})":
                depth -= 1
                if depth == 0:
                    return j + 1
            j += 1
        raise ValueError(f"unbalanced {c!r}: no closing bracket")
    j, depth = i, 0
    while j < n:
        ch = text[j]
        if ch == "(":
            depth += 1
        elif ch == ")" and depth > 0:
            depth -= 1
        elif depth == 0 and (ch in " \t\r\n," or ch in "#!"):
            break
        j += 1
    return j


def _strip_comments_inside(s: str) -> str:
    out, quote, i = [], None, 0
    while i < len(s):
        ch = s[i]
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch in "#!":
            j = s.find("\n", i)
            i = len(s) if j < 0 else j
            continue
        out.append(ch)
        i += 1
    return "".join(out)


def _parse_pairs(text: str, consts: Constants, lenient: bool,
                 first_line: int = 1) -> Optional[int]:
    """Parse 'KEY = value' pairs into consts.  Returns the index of the first
    line (0-based, relative to text) in AUTO's old numeric format, if any."""
    src = consts.source
    lines_starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def lineno(pos: int) -> int:
        lo, hi = 0, len(lines_starts) - 1
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if lines_starts[mid] <= pos:
                lo = mid
            else:
                hi = mid - 1
        return lo

    i, n = 0, len(text)
    line_start = True
    while i < n:
        ch = text[i]
        if ch == "\n":
            line_start = True
            i += 1
            continue
        if ch in " \t\r,":
            i += 1
            continue
        if ch in "#!" or (line_start and ch == "_"):
            i = _skip_comment_lines(text, i)
            continue
        ln = lineno(i)
        if line_start and ch.isdigit() or (line_start and ch in "+-." and
                                           i + 1 < n and text[i + 1].isdigit()):
            return ln
        line_start = False
        m = _KEY_RE.match(text, i)
        if not m:
            if lenient:
                i = _skip_comment_lines(text, i)
                continue
            raise ConstantsError(
                f"{_where(src, ln + first_line)}: expected KEY = value, "
                f"found {text[i:_skip_comment_lines(text, i)].strip()!r}",
                source=src, line=ln + first_line)
        key = m.group(0)
        j = m.end()
        while j < n and text[j] in " \t":
            j += 1
        if j >= n or text[j] != "=":
            if lenient:
                i = _skip_comment_lines(text, i)
                continue
            raise ConstantsError(
                f"{_where(src, ln + first_line)}: expected '=' after {key!r}",
                key=key, source=src, line=ln + first_line)
        j += 1
        while j < n and text[j] in " \t":
            j += 1
        if j < n and text[j] in "\r\n" and text[j - 1] == "=":
            # value on the next line(s)
            while j < n and text[j] in " \t\r\n":
                j += 1
        try:
            end = _scan_value_end(text, j)
        except ValueError as exc:
            raise ConstantsError(
                f"{_where(src, ln + first_line)}: bad value for {key}: {exc}",
                key=key, source=src, line=ln + first_line) from None
        raw = _strip_comments_inside(text[j:end])
        i = end
        if key not in KEY_KINDS:
            if lenient:
                continue
            raise _unknown_key(key, src, ln + first_line)
        try:
            value = _parse_value_text(raw)
        except ValueError as exc:
            raise ConstantsError(
                f"{_where(src, ln + first_line)}: bad value for {key}: "
                f"{raw.strip()!r} ({exc})", key=key, value=raw.strip(),
                source=src, line=ln + first_line) from None
        consts._set(key, value, ln + first_line)
    return None


_OLD_LINES = (("NDIM", "IPS", "IRS", "ILP"), None,
              ("NTST", "NCOL", "IAD", "ISP", "ISW", "IPLT", "NBC", "NINT"),
              ("NMX", "RL0", "RL1", "A0", "A1"),
              ("NPR", "MXBF", "IID", "ITMX", "ITNW", "NWTN", "JAC"),
              ("EPSL", "EPSU", "EPSS"),
              ("DS", "DSMIN", "DSMAX", "IADS"))


def _parse_old(lines: Sequence[str], start: int, consts: Constants) -> None:
    """AUTO's old numeric constants format (READOLDC / parseC.read)."""
    src = consts.source
    pos = start

    def nextline(what: str) -> list[str]:
        nonlocal pos
        if pos >= len(lines):
            raise ConstantsError(f"{src}: ends prematurely (expected {what} "
                                 f"on line {pos + 1})", source=src, line=pos + 1)
        words = lines[pos].split()
        pos += 1
        return words

    def conv(key, w, ln):
        try:
            v = int(w) if KEY_KINDS[key] == _INT else (
                auto_float(w) if KEY_KINDS[key] == _REAL else
                (int(w) if re.fullmatch(r"[+-]?\d+", w) else w))
        except ValueError:
            raise ConstantsError(f"{_where(src, ln)}: bad value for {key}: "
                                 f"{w!r}", key=key, value=w, source=src,
                                 line=ln) from None
        consts._set(key, v, ln)

    for keys in _OLD_LINES:
        ln = pos + 1
        if keys is None:
            words = nextline("NICP, ICP(1..NICP)")
            try:
                nicp = int(words[0])
                icp = [int(w) if re.fullmatch(r"[+-]?\d+", w) else w
                       for w in words[1:1 + nicp]]
            except (ValueError, IndexError):
                raise ConstantsError(f"{_where(src, ln)}: bad NICP/ICP line",
                                     key="ICP", source=src, line=ln) from None
            if len(icp) != nicp:
                raise ConstantsError(f"{_where(src, ln)}: NICP={nicp} but "
                                     f"{len(icp)} ICP entries", key="ICP",
                                     source=src, line=ln)
            consts._set("ICP", icp, ln)
            continue
        words = nextline(", ".join(keys))
        if len(words) < len(keys):
            raise ConstantsError(f"{_where(src, ln)}: expected {len(keys)} "
                                 f"values ({', '.join(keys)})", source=src,
                                 line=ln)
        for key, w in zip(keys, words):
            conv(key, w, ln)
    for key in ("THL", "THU", "UZR"):
        ln = pos + 1
        words = nextline(f"N{key}")
        try:
            count = int(words[0])
        except (ValueError, IndexError):
            raise ConstantsError(f"{_where(src, ln)}: bad N{key} line",
                                 key=key, source=src, line=ln) from None
        items: list = []
        for _ in range(count):
            ln = pos + 1
            w = nextline(f"{key} entry")
            try:
                k = int(w[0]) if re.fullmatch(r"[+-]?\d+", w[0]) else w[0]
                items.append([k, auto_float(w[1])])
            except (ValueError, IndexError):
                raise ConstantsError(f"{_where(src, ln)}: bad {key} entry",
                                     key=key, source=src, line=ln) from None
        consts._set(key, items, ln)


#: the UTF-8 byte-order mark some editors put first in a text file
BOM = "\ufeff"


def bom_message(source: str) -> str:
    """The error for a file (or text) that starts with a byte-order mark."""
    return (f"{source}, line 1: the file starts with a UTF-8 byte-order mark (BOM), "
            "which AUTO's files do not have: save it without the BOM")


def parse_constants(text: str, source: str = "<string>") -> Constants:
    """Parse the text of an AUTO constants file (new or old format)."""
    if text.startswith(BOM):
        raise ConstantsError(bom_message(source), source=source, line=1)
    consts = Constants(source=source)
    old = _parse_pairs(text, consts, lenient=False)
    if old is not None:
        _parse_old(text.splitlines(), old, consts)
    return consts


def read_constants(path: Union[str, os.PathLike]) -> Constants:
    """Read an AUTO constants file.  ``read_constants('exp')`` also finds
    ``c.exp`` when no file ``exp`` exists."""
    p = os.fspath(path)
    if not os.path.exists(p):
        d, b = os.path.split(p)
        alt = os.path.join(d, "c." + b)
        if not b.startswith("c.") and os.path.exists(alt):
            p = alt
    with open(p, "r", encoding="utf-8", errors="replace") as f:
        text = f.read()
    return parse_constants(text, source=p)


def parse_header_constants(text: str, source: str = "<b-file header>",
                           first_line: int = 1) -> Constants:
    """Lenient parse of 'KEY = value' text (b-file headers): keys AUTO writes
    there that are not constants (NUZR) and other text are skipped; a
    constant whose value does not parse is a damaged header, refused naming
    the line (``first_line`` is the line number of the text's first line)."""
    consts = Constants(source=source)
    _parse_pairs(text, consts, lenient=True, first_line=first_line)
    return consts


# --------------------------------------------------------------------------
# overrides (command line)
# --------------------------------------------------------------------------

def parse_override(text: str, source: str = "<command line>"
                   ) -> tuple[str, Any]:
    """Parse one override ``KEY=VALUE`` (AUTO syntax), e.g. ``"IRS=2"``,
    ``"UZR={2: [3.0]}"``, ``"ICP=[1, 'omega']"``, ``"DS=-"``.  Returns
    ``(key, value)`` with the value checked and normalised."""
    if not isinstance(text, str) or "=" not in text:
        raise ConstantsError(f"{source}: expected KEY=VALUE (e.g. NTST=50), "
                             f"got {text!r}", source=source)
    key, _, raw = text.partition("=")
    key = key.strip()
    if not _KEY_RE.fullmatch(key or "-"):
        raise ConstantsError(f"{source}: expected KEY=VALUE (e.g. NTST=50), "
                             f"got {text!r}", source=source)
    if key not in KEY_KINDS:
        raise _unknown_key(key, source)
    raw = raw.strip()
    if raw == "":
        raise ConstantsError(f"{source}: no value given for {key} in "
                             f"{text!r}", key=key, source=source)
    if key == "DS" and raw in ("-", "'-'", '"-"'):
        return key, "-"
    try:
        value = _parse_value_text(raw)
        value = _coerce(key, value)
    except ValueError as exc:
        raise ConstantsError(f"{source}: bad value for {key}: {raw!r} ({exc})",
                             key=key, value=raw, source=source) from None
    return key, value


def parse_overrides(items: Iterable[str], source: str = "<command line>"
                    ) -> dict[str, Any]:
    """Several overrides; later ones win."""
    out: dict[str, Any] = {}
    for it in items:
        k, v = parse_override(it, source)
        out[k] = v
    return out


# --------------------------------------------------------------------------
# validation against a problem
# --------------------------------------------------------------------------

_INDEXED = re.compile(r"^\s*(PAR|U)\s*\(\s*(\d+)\s*\)\s*$", re.IGNORECASE)


def resolve_parameter(key: Union[int, str], parnames: Mapping[int, str],
                      kind: str = "PAR") -> Optional[int]:
    """1-based index for an int, 'PAR(i)' (or 'U(i)'), a name, or 'PERIOD'
    (11, as AUTO); a leading '-' on a name gives a negative index (AUTO's
    NAMEIDX).  None when the name is unknown."""
    if isinstance(key, bool):
        return None
    if isinstance(key, int):
        return key
    s = str(key).strip()
    sign = 1
    if s.startswith("-") and not re.fullmatch(r"-\d+", s):
        sign, s = -1, s[1:].strip()
    for i, name in parnames.items():
        if name == s:
            return sign * int(i)
    m = _INDEXED.match(s)
    if m and m.group(1).upper() == kind:
        return sign * int(m.group(2))
    if kind == "PAR" and s == "PERIOD":
        return sign * 11
    if re.fullmatch(r"[+-]?\d+", s):
        return sign * int(s)
    return None


def _names_of(x: Any) -> dict[int, str]:
    if x is None:
        return {}
    if isinstance(x, Mapping):
        return {int(k): str(v) for k, v in x.items() if v}
    return {i + 1: str(v) for i, v in enumerate(x) if v}


def _merge_names(key: str, problem: dict[int, str], given: dict[int, str],
                 src: str) -> dict[int, str]:
    out = dict(problem)
    for i, name in given.items():
        if i in problem and problem[i] != name:
            raise ConstantsError(
                f"{src}: {key}[{i}] = {name!r}, but the problem names "
                f"{'PAR' if key == 'parnames' else 'U'}({i}) {problem[i]!r}",
                key=key, value={i: name}, expected={i: problem[i]}, source=src)
        out[i] = name
    return dict(sorted(out.items()))


def free_parameter_count(ips: int, ndim: int, nbc: int, nint: int, isw: int = 1) -> int:
    """How many ICP entries are free: for equilibria (IPS=1) one, two when
    a fold or a Hopf point is continued (ISW=2); NBC + NINT - NDIM + 1 for a BVP (IPS=4)."""
    if ips == 1:
        return 2 if isw == 2 else 1
    if ips == 2:
        # the periodic BVP: NBC = NDIM periodicity conditions, NINT = 1 phase condition
        # (and an extended one's own NINT integral conditions, cycle_loci)
        return 2 + nint
    return nbc + nint - ndim + 1


#: PAR(11): the slot AUTO-07p keeps for the period of periodic solutions.
AUTO_PERIOD_SLOT = 11


def validate(constants: Union[Constants, Mapping], ndim: int, nbc: int,
             nint: int, npar: int, parnames: Any = None, unames: Any = None,
             source: Optional[str] = None, *,
             supported_ips: Sequence[int] = (4,)) -> Constants:
    """Check constants against a BVP and return a resolved copy.

    Errors (:class:`ConstantsError`, naming key, value, expected value and
    file): NDIM/NBC/NINT set and different from the problem's; IPS not a
    supported problem type; NPAR smaller than the problem's parameter count;
    an ICP/UZR/UZSTOP/THL/PAR entry naming an unknown parameter or an index
    out of 1..npar (THU/U: components, 1..ndim); too few parameters in ICP
    (a BVP has NBC + NINT - NDIM + 1 free parameters: the first that many ICP
    entries); the same parameter twice among the free ones; NTST < 1; NCOL
    outside 2..7; a malformed SP/STOP/IRS label.

    The copy has NDIM, NBC, NINT, NPAR set (from the problem when the
    constants leave them out), ``parnames``/``unames`` merged with the
    problem's, ICP as 1-based ints, and THL/UZR/UZSTOP/PAR/THU/U keyed by
    1-based ints; UZR entries with a negative index ('-lambda', AUTO's
    old way of saying "stop here") are moved to UZSTOP.
    """
    c = constants.copy() if isinstance(constants, Constants) else \
        Constants(constants)
    src = source or c.source
    c.source = src
    pnames = _merge_names("parnames", _names_of(parnames), c["parnames"], src)
    unm = _merge_names("unames", _names_of(unames), c["unames"], src)

    def err(msg, key, value=None, expected=None):
        line = c.line_of(key) if key else None
        where = _where(src, line)
        if key and c.source_of(key) != c.source:
            where += f", overridden by {c.source_of(key)}"
        return ConstantsError(f"{where}: {msg}", key=key, value=value,
                              expected=expected, source=src, line=line)

    for key, actual in (("NDIM", ndim), ("NBC", nbc), ("NINT", nint)):
        if c.is_set(key) and c[key] != actual:
            raise err(f"{key} = {c[key]}, but the problem has {key} = "
                      f"{actual} (expected {key} = {actual})", key, c[key],
                      actual)
        c[key] = actual
    if c.is_set("IPS") and c["IPS"] not in supported_ips:
        kind = "equilibria and periodic orbits of a problem without boundary or integral " \
            "conditions" if 1 in supported_ips else "boundary value problems"
        raise err(f"IPS = {c['IPS']} is not supported (expected IPS = "
                  f"{' or '.join(map(str, supported_ips))}: {kind})", "IPS",
                  c["IPS"], tuple(supported_ips))
    if not c.is_set("IPS"):
        c["IPS"] = supported_ips[0]
    if c.is_set("NPAR") and c["NPAR"] < npar:
        raise err(f"NPAR = {c['NPAR']}, but the problem has {npar} "
                  f"parameters (expected NPAR >= {npar})", "NPAR", c["NPAR"],
                  npar)
    c["NPAR"] = max(npar, c["NPAR"]) if c.is_set("NPAR") else npar
    if c["IPS"] == 2:
        # periodic orbits: PAR(11) is the period (AUTO's slot), also named PERIOD
        if npar >= AUTO_PERIOD_SLOT and pnames.get(AUTO_PERIOD_SLOT) != "PERIOD":
            raise err(f"IPS = 2 keeps the period in PAR({AUTO_PERIOD_SLOT}), but the problem has "
                      f"{npar} parameters (expected at most {AUTO_PERIOD_SLOT - 1})", "IPS", 2,
                      f"NPAR <= {AUTO_PERIOD_SLOT - 1}")
        npar = max(npar, AUTO_PERIOD_SLOT)
        c["NPAR"] = max(c["NPAR"], npar)
        pnames = {AUTO_PERIOD_SLOT: "PERIOD", **pnames}
    _check_ranges(c, err)

    def known_par():
        named = ", ".join(f"{v!r}" for v in pnames.values())
        return f"1..{npar}" + (f" or one of {named}" if named else "")

    def par_index(key, entry, allow_negative=False):
        i = resolve_parameter(entry, pnames, "PAR")
        if i is None:
            raise err(f"{key} names an unknown parameter {entry!r} (expected "
                      f"{known_par()})", key, entry, known_par())
        if (i < 0 and not allow_negative) or not 1 <= abs(i) <= npar:
            raise err(f"{key} entry {entry!r} is out of range (expected a "
                      f"parameter index {known_par()})", key, entry,
                      known_par())
        return i

    def u_index(key, entry):
        i = resolve_parameter(entry, unm, "U")
        names = ", ".join(f"{v!r}" for v in unm.values())
        exp = f"1..{ndim}" + (f" or one of {names}" if names else "")
        if i is None or not 1 <= i <= ndim:
            raise err(f"{key} entry {entry!r} is not a solution component "
                      f"(expected {exp})", key, entry, exp)
        return i

    icp = [par_index("ICP", e) for e in c["ICP"]]
    nfree = free_parameter_count(c["IPS"], ndim, nbc, nint, c["ISW"])
    if nfree < 1:
        raise err(f"the problem has NBC + NINT - NDIM + 1 = {nbc} + {nint} - "
                  f"{ndim} + 1 = {nfree} free parameters: a BVP needs at "
                  "least NDIM - NINT boundary conditions", "NBC", nbc,
                  ndim - nint)
    if len(icp) < nfree and c["IPS"] == 1:
        raise err(f"ICP = {c['ICP']} gives {len(icp)} free parameter(s), but equilibria "
                  f"need {nfree} with ISW = {c['ISW']} (two to continue an LP or HB with ISW = 2)",
                  "ICP", c["ICP"], nfree)
    if len(icp) < nfree:
        raise err(f"ICP = {c['ICP']} gives {len(icp)} free parameter(s), but "
                  f"this BVP needs NBC + NINT - NDIM + 1 = {nbc} + {nint} - "
                  f"{ndim} + 1 = {nfree} (expected at least {nfree} ICP "
                  "entries)", "ICP", c["ICP"], nfree)
    free = icp[:nfree]
    if len(set(free)) != len(free):
        dup = next(i for i in free if free.count(i) > 1)
        raise err(f"ICP = {c['ICP']} lists parameter {dup} twice among the "
                  f"{nfree} free parameters (expected {nfree} different "
                  "parameters)", "ICP", c["ICP"], nfree)
    c["ICP"] = icp

    # AUTO's constants files weigh PAR(11), the period slot AUTO always
    # has, even for problems with fewer parameters (demo ab: THL = {11: 0}):
    # a parameter the problem lacks is never free, so its weight is moot.
    thl = {par_index("THL", k): v for k, v in c["THL"].items()
           if not (k == AUTO_PERIOD_SLOT and npar < AUTO_PERIOD_SLOT)}
    parv = {par_index("PAR", k): v for k, v in c["PAR"].items()}
    uzr: dict[int, list] = {}
    uzstop: dict[int, list] = {}
    for k, vals in c["UZR"].items():
        i = par_index("UZR", k, allow_negative=True)
        (uzstop if i < 0 else uzr).setdefault(abs(i), []).extend(vals)
    for k, vals in c["UZSTOP"].items():
        uzstop.setdefault(par_index("UZSTOP", k), []).extend(vals)
    thu = {u_index("THU", k): v for k, v in c["THU"].items()}
    uval = {u_index("U", k): v for k, v in c["U"].items()}
    for key in ("SP", "STOP"):
        for item in c[key]:
            m = re.fullmatch(r"([A-Za-z]{2,3})(-?\d*)", item)
            if not m or m.group(1).upper() not in _TY_NAMES:
                raise err(f"{key} entry {item!r} is not a point type with an "
                          f"optional number (expected e.g. 'LP', 'BP0', "
                          f"'UZ3')", key, item, "TYn")
    for key, val in (("THL", thl), ("PAR", parv), ("UZR", uzr),
                     ("UZSTOP", uzstop), ("THU", thu), ("U", uval)):
        line = c.line_of(key)
        c._set(key, val, line)
    c["parnames"] = pnames
    c["unames"] = unm
    return c


def _check_ranges(c: Constants, err) -> None:
    """Ranges of the numerical constants and their relations (DSMIN <= |DS|
    <= DSMAX, RL0 < RL1, A0 < A1); reals are finite already (_real)."""
    for key, kind in KEY_KINDS.items():
        if kind == _INT and abs(c[key]) > _INT32_MAX:
            raise err(f"{key} = {c[key]} does not fit the engine's 32-bit "
                      f"integers (expected |{key}| <= {_INT32_MAX})", key,
                      c[key], f"<= {_INT32_MAX}")
    for key, low in INT_MINIMA.items():
        if c[key] < low:
            raise err(f"{key} = {c[key]} (expected {key} >= {low})", key,
                      c[key], f">= {low}")
    for key, high in INT_MAXIMA.items():
        if c[key] > high:
            low = INT_MINIMA[key]
            raise err(f"{key} = {c[key]} (expected {low} <= {key} <= {high})", key,
                      c[key], f"{low}..{high}")
    if c["ISW"] not in SUPPORTED_ISW and not (c["ISW"] == 2 and c["IPS"] in FOLD_IPS):
        raise err(f"ISW = {c['ISW']} is not supported (expected ISW = 1, "
                  "-1 to switch branches at a BP, or 2 at an LP)", "ISW", c["ISW"],
                  SUPPORTED_ISW)
    for key in POSITIVE_REALS:
        if not c[key] > 0:
            raise err(f"{key} = {c[key]!r} (expected {key} > 0)", key, c[key],
                      "> 0")
    if c["DS"] == 0:
        raise err("DS = 0: the first step must not be 0 (expected DSMIN <= "
                  "|DS| <= DSMAX)", "DS", c["DS"], "!= 0")
    if c["DSMAX"] < c["DSMIN"]:
        raise err(f"DSMAX = {c['DSMAX']!r} is below DSMIN = {c['DSMIN']!r} "
                  "(expected DSMIN <= DSMAX)", "DSMAX", c["DSMAX"],
                  f">= {c['DSMIN']!r}")
    # |DS| > DSMAX is AUTO's too (its demo ab's c.ab.2: DS = 0.1, DSMAX =
    # 0.05): the runner starts with DS clipped to DSMAX.
    if not c["DSMIN"] <= abs(c["DS"]):
        raise err(f"DS = {c['DS']!r} is outside DSMIN = {c['DSMIN']!r} <= "
                  f"|DS| <= DSMAX = {c['DSMAX']!r}", "DS", c["DS"],
                  f"{c['DSMIN']!r} <= |DS| <= {c['DSMAX']!r}")
    for low, high in (("RL0", "RL1"), ("A0", "A1")):
        if not c[low] < c[high]:
            raise err(f"{low} = {c[low]!r} is not below {high} = "
                      f"{c[high]!r} (expected {low} < {high})", low, c[low],
                      f"< {c[high]!r}")
    for key in ("THL", "THU"):
        for i, w in c[key].items():
            if w < 0:
                raise err(f"{key}[{i!r}] = {w!r}: a weight must be >= 0",
                          key, c[key], ">= 0")


# --------------------------------------------------------------------------
# writing constants files
# --------------------------------------------------------------------------

_LINES = (("e", "s", "dat", "sv"), ("unames", "parnames"), ("U", "PAR"),
          ("NDIM", "IPS", "IRS", "ILP"), ("ICP",),
          ("NTST", "NCOL", "IAD", "ISP", "ISW", "IPLT", "NBC", "NINT"),
          ("NMX", "NPR", "MXBF", "IID", "ITMX", "ITNW", "NWTN", "JAC"),
          ("EPSL", "EPSU", "EPSS"), ("DS", "DSMIN", "DSMAX", "IADS"),
          ("NPAR", "THL", "THU"), ("IIS", "IBR", "LAB", "TY"), ("UZR",),
          ("UZSTOP",), ("STOP",), ("SP",), ("RL0", "RL1", "A0", "A1"),
          ("NUNSTAB", "NSTAB", "IEQUIB", "ITWIST", "ISTART"),
          ("IREV", "IFIXED", "IPSI"))


def _fmt_real(x: float) -> str:
    if x == _HUGE:
        return "1.7976e+308"
    if x == -_HUGE:
        return "-1.7976e+308"
    s = repr(float(x))
    g = "%.5g" % x
    return g if float(g) == x and "e" in g else s


def _fmt_value(key: str, v: Any) -> str:
    kind = KEY_KINDS[key]
    if kind == _REAL:
        return _fmt_real(v)
    if kind in ("indexed", "multi"):
        items = []
        for k, x in v.items():
            ks = repr(k)
            if isinstance(x, list):
                xs = "[" + ", ".join(_fmt_real(y) for y in x) + "]"
            else:
                xs = _fmt_real(x)
            items.append(f"{ks}: {xs}")
        return "{" + ", ".join(items) + "}"
    if kind == "names":
        return "{" + ", ".join(f"{k}: {x!r}" for k, x in v.items()) + "}"
    return repr(v)


def _format_constants(c: Constants, explicit_only: bool) -> str:
    out = []
    for group in _LINES:
        parts = []
        for key in group:
            if explicit_only and not c.is_set(key):
                continue
            parts.append(f"{key} = {_fmt_value(key, c[key])}")
        if parts:
            out.append(", ".join(parts))
    return "\n".join(out) + "\n"


def write_constants(path: Union[str, os.PathLike], constants: Constants,
                    explicit_only: bool = True) -> None:
    """Write an AUTO-07p constants file."""
    with open(path, "w", encoding="utf-8") as f:
        f.write(constants.to_text(explicit_only))
