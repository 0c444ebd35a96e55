"""AUTO-07p's output files for boundary value problems: b. (fort.7),
s. (fort.8) and d. (fort.9).

The layouts are AUTO-07p 0.9's (src/io.f90 STHD/HEADNG/WRLINE, src/bvp.f90
WRTBV8), checked against files written by Debian's auto-07p 0.9.2, and the
files written here are read back by AUTO's own ``parseB``/``parseS``:

b-file, per branch: a header block of lines starting with ``'   0'`` (RL0 RL1
A0 A1; EPSL..; DS..; NDIM IPS IRS ILP; NTST NCOL IAD ISP; ISW IPLT NBC NINT;
NMX NPR MXBF IID IADS; ITMX ITNW NWTN JAC NUZR; NPAR THL THU; UZR; UZSTOP;
e/s/dat/sv; parnames; unames; PAR; U; SP; STOP; "User-specified
parameter(s)"; "Active continuation parameter(s)"; a line ``'   0'``; the
column header ``'   0    PT  TY  LAB '`` + 19-character columns), then one row
per point: ``(I4,I6,I4,I5, n ES19.10E3)`` = BR, PT, TY, LAB, PAR(ICP(1)), the
IPLT measure (L2-NORM by default), MAX of the first N2 components, PAR(ICP(2..))
where N2 = NDIM limited so that at most 7 columns besides PAR(ICP(1)) are
"measure + MAX" columns: N2 = NDIM, or 7-NICP if NICP+NDIM > 7, or 0 if
NICP > 7.

s-file, per labelled solution: a header of 16 integers ``(6I6,I8,I6,I8,7I5)``
IBR NTOT ITP LAB NFPR ISW NTPL NAR NROWPR NTST NCOL NPAR NPARI NDIM IPS IPRIV
(AUTO before 0.9 wrote the first 12), NTPL = NTST*NCOL+1 rows ``t u1..u6`` (7
numbers per line, ``(4X,7ES19.10E3)``, continuation lines for NDIM > 6), then
when the direction is stored: the NFPR free parameter indices ``(20I5)``, their
derivatives, NTPL rows of udot (7 per line), and finally PAR(1..NPAR), 7 per
line.  NROWPR counts the lines after the header.

d-file: free-form diagnostics; coathanger writes a per-step log (see
:func:`write_d`).
"""

from __future__ import annotations

import codecs
import collections
import errno
import functools
import math
import os
import re
from typing import Any, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from .constants import (Constants, ConstantsError, KEY_KINDS, auto_float,
                        bom_message, parse_header_constants, resolve_parameter)
from .results import (BifurcationDiagram, Branch, Solution, normalize_names,
                      ty_name)
from .tempfiles import Temporaries, remove_stale

__all__ = [
    "fortran_es", "format19_10E3", "write_b", "write_s", "write_d",
    "read_b", "read_s", "read_d", "read_diagram", "save", "load",
    "format_d_record", "b_columns", "AutoFileError", "b_text", "s_text",
    "d_text", "eigenvalue_records", "check_output_directory",
]

PathLike = Union[str, os.PathLike]


class AutoFileError(ValueError):
    """A b./s. file that cannot be read (message names file and line)."""


# --------------------------------------------------------------------------
# Numbers read whole
# --------------------------------------------------------------------------

#: A real as a Fortran E/ES/D edit descriptor writes it: mantissa with a
#: point, then an exponent (E or D with a sign, or a sign and 3 digits when
#: Fortran drops the E), or a non-finite word (refused later, by line). A
#: field cut short loses its exponent first, so this refuses it.
_REAL = r"[+-]?(?:\d+\.\d*|\.\d+)(?:[EeDd]{}|[+-]\d{{3}})|[+-]?(?:NaN|Inf|Infinity)"
_WHOLE_REAL = re.compile(_REAL.format(r"([+-]?\d+)"), re.IGNORECASE)
_FIRST_EXPONENT = re.compile(r"(?<=[0-9.])[EeDd][+-]?(\d+)")


@functools.lru_cache(maxsize=8)
def _whole_reals(digits: int) -> re.Pattern:
    """Tokens joined by single blanks, each a whole real whose E exponent has
    ``digits`` digits: the check of a whole block in one match."""
    one = _REAL.format(rf"[+-]?\d{{{digits}}}")
    return re.compile(rf"(?:{one})(?: (?:{one}))*", re.IGNORECASE)


def _parse_reals(tokens: Sequence[str], lines: Sequence[int], source: str,
                 what: str) -> np.ndarray:
    """The numbers of a b./s. file's data fields, every one parsed whole.

    ``lines`` gives each token's line number. A token that is not a whole
    Fortran real (no exponent: '1.4890752' cut from '1.4890752858E-001'), or
    whose exponent has fewer digits than the file's other numbers (an 'E-00'
    cut from 'E-001'), raises AutoFileError naming the file, the line and
    the field."""
    joined = " ".join(tokens)
    first = _FIRST_EXPONENT.search(joined)
    if not tokens or _whole_reals(len(first.group(1)) if first else 3).fullmatch(joined):
        try:
            return np.array(tokens, dtype=float)
        except ValueError:      # Fortran's D exponent or a dropped E
            return np.array([auto_float(t) for t in tokens], dtype=float)
    digits: list[int] = []
    for k, tok in enumerate(tokens):
        m = _WHOLE_REAL.fullmatch(tok)
        if m is None:
            raise AutoFileError(
                f"{source}, line {lines[k]}: {what}: {tok!r} is not a whole "
                "number as AUTO writes it (mantissa and exponent, e.g. "
                "1.4890752858E-001): is the file truncated or damaged?")
        digits.append(len(m.group(1).lstrip("+-")) if m.group(1) else 0)
    written = collections.Counter(d for d in digits if d)
    if written:
        usual = written.most_common(1)[0][0]      # a tie: the first number's
        for k, d in enumerate(digits):
            if d and d != usual:
                raise AutoFileError(
                    f"{source}, line {lines[k]}: {what}: {tokens[k]!r} has a "
                    f"{d}-digit exponent, the file's other numbers {usual}: "
                    "is the file truncated or damaged?")
    return np.array([auto_float(t) for t in tokens], dtype=float)


def _read_lines(source: str) -> list[str]:
    """The lines of a b- or s-file (ASCII; a byte-order mark is refused by name)."""
    with open(source, "r", encoding="ascii", errors="replace", newline=None) as f:
        lines = f.readlines()
    with open(source, "rb") as f:
        if f.read(len(codecs.BOM_UTF8)) == codecs.BOM_UTF8:
            raise AutoFileError(bom_message(source))
    return lines


def _refuse_nonfinite(data: np.ndarray, lines: Sequence[int], source: str,
                      what: str) -> None:
    bad = np.flatnonzero(~np.isfinite(data))
    if bad.size:
        k = int(bad[0])
        raise AutoFileError(f"{source}, line {lines[k]}: {what}: value "
                            f"{float(data[k])!r} is not a finite number")


# --------------------------------------------------------------------------
# Fortran number formatting
# --------------------------------------------------------------------------

def fortran_es(x: float, w: int, d: int, e: Optional[int] = None) -> str:
    """A number as Fortran's ``ESw.d`` (``ESw.dEe`` when e is given) prints it with gfortran.

    ``fortran_es(1e-7, 11, 4) == ' 1.0000E-07'``; without Ee a 3-digit exponent
    drops the E (``-1.7976+308``), as Fortran does. Non-finite values print as
    'NaN', 'Infinity' or '-Infinity' ('Inf' when the field is too narrow).

    Parameters
    ----------
    x : float
        The number.
    w : int
        The field width (the result is right-justified in it, wider only if the
        number does not fit).
    d : int
        The digits after the point.
    e : int, optional
        The digits of the exponent (more when it needs more).

    Returns
    -------
    str
        The field.
    """
    x = float(x)
    if not math.isfinite(x):
        s = "NaN" if math.isnan(x) else ("Infinity" if x > 0 else "-Infinity")
        if len(s) > w:
            s = "Inf" if x > 0 else "-Inf"
        return s.rjust(w)
    m = "%.*E" % (d, x)
    mant, ex = m.split("E")
    ex = int(ex)
    if e is not None:
        digits = max(e, len(str(abs(ex))))
        es = "E" + ("-" if ex < 0 else "+") + str(abs(ex)).zfill(digits)
    elif abs(ex) <= 99:
        es = "E" + ("-" if ex < 0 else "+") + str(abs(ex)).zfill(2)
    else:
        es = ("-" if ex < 0 else "+") + str(abs(ex)).zfill(3)
    s = mant + es
    return s.rjust(w)


def format19_10E3(x: float) -> str:
    """A number in AUTO's format of b- and s-files, ``ES19.10E3``.

    Parameters
    ----------
    x : float
        The number.

    Returns
    -------
    str
        19 characters.
    """
    return fortran_es(x, 19, 10, 3)


def _ival(v: int, w: int) -> str:
    # Fortran would print w asterisks when the value does not fit; widen
    # instead (AUTO's readers split on blanks, so a wider field still reads).
    s = str(int(v))
    return s.rjust(w) if len(s) <= w else " " + s


def _wrap_pt(pt: int) -> int:
    pt = int(pt)
    if pt > 0:
        return (pt - 1) % 9999 + 1
    if pt < 0:
        return -((-pt - 1) % 9999) - 1
    return 0


# --------------------------------------------------------------------------
# b-file
# --------------------------------------------------------------------------

def _as_constants(*sources: Any) -> Constants:
    c = Constants(source="<b-file>")
    for src in sources:
        if src is None:
            continue
        items = src.explicit().items() if isinstance(src, Constants) else \
            dict(src).items()
        for k, v in items:
            if k in KEY_KINDS:
                try:
                    c[k] = v
                except ConstantsError:
                    pass
    return c


def _writecol(i: int, s: str, n: Optional[int] = None) -> str:
    """HEADNG's WRITECOL: put s (and '(n)') into a 19-character column at
    1-based position i, or centred when i == -1."""
    if i == -1:
        i = max(7 - (len(s.rstrip()) - 1) // 2, 2)
    text = s.rstrip() + (f"({n})" if n is not None else "")
    col = (" " * (i - 1) + text)[:19]
    return col.ljust(19)


def _list_value(v: float) -> str:
    if float(v).is_integer() and abs(v) < 1e18:
        return str(int(v))
    return format19_10E3(v).strip()


def _index_str(k: Any) -> str:
    if isinstance(k, (int, np.integer)):
        return str(int(k))
    return f"'{k}'"


def _writelist(name: str, items: Mapping) -> str:
    body = ", ".join(f"{_index_str(k)}: {_list_value(v)}"
                     for k, v in items.items())
    return f"{name}{{{body}}}"


def _writeuzr(name: str, items: Mapping) -> str:
    parts = []
    for k, vals in items.items():
        vals = list(vals) if isinstance(vals, (list, tuple)) else [vals]
        s = ", ".join(_list_value(v) for v in vals)
        if len(vals) > 1:
            s = f"[{s}]"
        parts.append(f"{_index_str(k)}: {s}")
    return f"{name}{{{', '.join(parts)}}}"


def _writestrlist(name: str, names: Mapping[int, str]) -> str:
    body = ", ".join(f"{k}: '{v}'" for k, v in names.items())
    return f"{name}{{{body}}}"


def _icp_indices(icp: Sequence, parnames: Mapping[int, str]) -> list[int]:
    out = []
    for k in icp:
        i = resolve_parameter(k, parnames, "PAR")
        if i is None or i < 1:
            raise ValueError(f"ICP entry {k!r} is not a parameter index or "
                             f"one of the names {list(parnames.values())}")
        out.append(i)
    return out


def _amplitude(branch: Branch, iplt: int, ndm: int, unames: Mapping[int, str]
               ) -> tuple[str, np.ndarray]:
    """(header column, values) of the IPLT measure (HEADNG/STPLBV rules)."""
    def named(prefix_named: str, prefix_u: str, pos_u: int, i: int):
        nm = unames.get(i)
        if nm:
            return _writecol(-1, f"{prefix_named}{nm}"), f"{prefix_named}{nm}"
        return _writecol(pos_u, prefix_u, i), f"{prefix_u}({i})"

    iab = abs(iplt)
    if iplt == 0 or iab > 3 * ndm:
        return _writecol(4, "L2-NORM"), branch.l2norm
    if 1 <= iplt <= ndm:
        col, name = named("MAX ", "MAX U", 4, iplt)
        return col, branch.umax[:, iplt - 1]
    if -ndm <= iplt <= -1:
        col, name = named("MIN ", "MIN U", 4, iab)
        return col, branch.umin[:, iab - 1]
    if ndm < iplt <= 2 * ndm:
        col, name = named("INTEGRAL ", "INTEGRAL U", 2, iplt - ndm)
    else:
        col, name = named("L2-NORM ", "L2-NORM U", 2, iplt - 2 * ndm)
    for key in (name, name.strip()):
        if key in branch.columns:
            return col, np.asarray(branch.columns[key], dtype=float)
    # measure not supplied: fall back to the L2-NORM (and say so)
    return _writecol(4, "L2-NORM"), branch.l2norm


def b_columns(branch: Branch, constants: Any = None
              ) -> tuple[list[str], np.ndarray]:
    """The b-file columns AUTO writes for a branch.

    PAR(ICP(1)), the IPLT measure (L2-NORM by default), MAX of the first N2
    components (their values for equilibria, IPS=1), then PAR(ICP(2..)); N2 is
    NDIM limited so that at most 7 columns besides PAR(ICP(1)) are printed.

    Parameters
    ----------
    branch : Branch
        The branch.
    constants : Constants or mapping, optional
        Applied on top of the branch's own constants (IPLT, IPS, names).

    Returns
    -------
    heads : list of str
        The 19-character header fields, one per column.
    values : ndarray, shape (npoints, ncols)
        The columns' values (NaN for parameters the branch does not have).
    """
    c = _as_constants(branch.constants, constants)
    parnames = branch.parnames or c["parnames"]
    unames = branch.unames or c["unames"]
    icp = _icp_indices(branch.icp, parnames)
    nicp = len(icp)
    ndm = branch.ndim
    n2 = ndm
    if nicp > 7:
        n2 = 0
    elif nicp + n2 > 7:
        n2 = 7 - nicp
    iplt = c["IPLT"] if c.is_set("IPLT") else 0

    def parcol(i: int) -> str:
        nm = parnames.get(i)
        return _writecol(-1, nm) if nm else _writecol(4, "PAR", i)

    def par_values(i: int) -> np.ndarray:
        if i > branch.npar:
            return np.full(len(branch), np.nan)
        return branch.par[:, i - 1]

    heads = [parcol(icp[0])]
    cols = [par_values(icp[0])]
    h, v = _amplitude(branch, iplt, ndm, unames)
    heads.append(h)
    cols.append(v)
    # Equilibria (IPS=1): the components themselves, U(j) (max = value).
    equilibria = c.is_set("IPS") and c["IPS"] == 1
    for j in range(1, n2 + 1):
        nm = unames.get(j)
        if equilibria:
            heads.append(_writecol(-1, nm) if nm else _writecol(6, "U", j))
        else:
            heads.append(_writecol(-1, f"MAX {nm}") if nm else
                         _writecol(4, "MAX U", j))
        cols.append(branch.umax[:, j - 1])
    for i in icp[1:]:
        heads.append(parcol(i))
        cols.append(par_values(i))
    data = np.column_stack(cols) if cols else np.zeros((len(branch), 0))
    return heads, data


def _header_lines(branch: Branch, c: Constants, parnames, unames,
                  nfpr: int) -> list[str]:
    L = []
    L.append(f"{0:4d} " + "".join(fortran_es(c[k], 12, 4)
                                  for k in ("RL0", "RL1", "A0", "A1")))

    def a8(s): return s.rjust(8)

    def d3(pairs):
        return "   0" + "".join(a8(k) + fortran_es(v, 11, 4) for k, v in pairs)

    def i4(pairs):
        return "   0" + "".join(a8(k) + _ival(v, 4) for k, v in pairs)

    L.append(d3([("EPSL=", c["EPSL"]), ("EPSU =", c["EPSU"]),
                 ("EPSS =", c["EPSS"])]))
    L.append(d3([("DS  =", c["DS"]), ("DSMIN=", c["DSMIN"]),
                 ("DSMAX=", c["DSMAX"])]))
    ndim = c["NDIM"] if c.is_set("NDIM") else branch.ndim
    irs = c["IRS"]
    irs_s = _ival(irs, 4) if isinstance(irs, int) else f" '{irs}'"
    L.append("   0" + a8("NDIM=") + _ival(ndim, 4) + a8("IPS =")
             + _ival(c["IPS"] if c.is_set("IPS") else 4, 4) + a8("IRS =")
             + irs_s + a8("ILP =") + _ival(c["ILP"], 4))
    L.append(i4([("NTST=", c["NTST"]), ("NCOL=", c["NCOL"]),
                 ("IAD =", c["IAD"]), ("ISP =", c["ISP"])]))
    L.append(i4([("ISW =", c["ISW"]), ("IPLT=", c["IPLT"]),
                 ("NBC =", c["NBC"]), ("NINT=", c["NINT"])]))
    L.append("   0" + " NMX=".rjust(7) + _ival(c["NMX"], 5) + "NPR=".rjust(7)
             + _ival(c["NPR"], 5) + a8("MXBF=") + _ival(c["MXBF"], 4)
             + a8("IID =") + _ival(c["IID"], 4) + a8("IADS=")
             + _ival(c["IADS"], 4))
    nuzr = sum(len(v) for v in c["UZR"].values()) + \
        sum(len(v) for v in c["UZSTOP"].values())
    L.append(i4([("ITMX=", c["ITMX"]), ("ITNW=", c["ITNW"]),
                 ("NWTN=", c["NWTN"]), ("JAC =", c["JAC"]),
                 ("  NUZR=", nuzr)]))
    if c["IBR"] > 0 or c["LAB"] > 0 or c["TY"] or c["IIS"] < 3:
        s = "   0"
        if c["IIS"] < 3:
            s += a8("IIS =") + _ival(c["IIS"], 4)
        if c["IBR"] > 0:
            s += a8("IBR =") + _ival(c["IBR"], 4)
        if c["LAB"] > 0:
            s += a8("LAB =") + _ival(c["LAB"], 4)
        if c["TY"]:
            s += "TY = '".rjust(9) + c["TY"] + "'"
        L.append(s)
    npar = c["NPAR"] if c.is_set("NPAR") else branch.npar
    L.append("   0   NPAR=" + _ival(npar, 4) + _writelist("   THL = ", c["THL"])
             + _writelist("    THU = ", c["THU"]))
    if c["UZR"]:
        L.append(_writeuzr("   0   UZR = ", c["UZR"]))
    if c["UZSTOP"]:
        L.append(_writeuzr("   0   UZSTOP = ", c["UZSTOP"]))
    files = [(k, c[k]) for k in ("e", "s", "dat", "sv") if c[k]]
    if files:
        L.append("   0  " + "".join(f" {k} = '{v}'" for k, v in files))
    if parnames:
        L.append(_writestrlist("   0   parnames = ", parnames))
    if unames:
        L.append(_writestrlist("   0   unames   = ", unames))
    if c["PAR"]:
        L.append(_writelist("   0   PAR     = ", c["PAR"]))
    if c["U"]:
        L.append(_writelist("   0   U       = ", c["U"]))
    if c["SP"]:
        L.append("   0   SP=[" + ", ".join(f"'{x}'" for x in c["SP"]) + "]")
    if c["STOP"]:
        L.append("   0   STOP=[" + ", ".join(f"'{x}'" for x in c["STOP"]) + "]")
    icu = list(branch.icp)
    s = "   0   User-specified parameter" + (":       " if len(icu) == 1
                                             else "s:      ")
    for k in icu:
        if isinstance(k, (int, np.integer)):
            s += "   " + str(int(k))
        else:
            s += f" '{k}'"
    L.append(s)
    icp = _icp_indices(icu, parnames)
    s = "   0   Active continuation parameter" + (":  " if nfpr == 1 else "s: ")
    for i in icp[:nfpr]:
        nm = parnames.get(i)
        s += f" '{nm}'" if nm else "   " + str(i)
    L.append(s)
    return L


def _branch_nfpr(branch: Branch, c: Constants) -> int:
    for s in branch.solutions:
        return s.nfpr
    if all(c.is_set(k) for k in ("NBC", "NDIM")):
        n = c["NBC"] + c["NINT"] - c["NDIM"] + 1
        if 1 <= n <= len(branch.icp):
            return n
    return len(branch.icp)


def _branches_of(obj) -> list[Branch]:
    if isinstance(obj, Branch):
        return [obj]
    if isinstance(obj, BifurcationDiagram):
        return list(obj.branches)
    out = list(obj)
    for b in out:
        if not isinstance(b, Branch):
            raise TypeError(f"expected branches, got {type(b).__name__}")
    return out


def _write_text(path: PathLike, text: str, *, append: bool = False,
                encoding: str = "ascii") -> None:
    """Write text to path; a new file appears whole (temporary file + rename),
    so a kill or a full disk leaves the old file, never a partial one."""
    path = os.fspath(path)
    if append:
        with open(path, "a", encoding=encoding) as f:
            f.write(text)
        return
    _replace_all([(path, text, encoding)])


def _replace_all(items: Sequence[tuple[str, str, str]]) -> None:
    """Write every (path, text, encoding) to a temporary file first, then
    rename them into place one after another: a failure while writing leaves
    every old file untouched. (The renames themselves are not one atomic
    step; :func:`read_diagram` detects a b./s. pair from different runs.)"""
    for d in {os.path.dirname(os.path.abspath(path)) for path, _, _ in items}:
        remove_stale(d)
    temps: list[str] = []
    with Temporaries() as made:
        for path, text, encoding in items:
            try:
                tmp = made.beside(path)
                temps.append(tmp)
                with open(tmp, "w", encoding=encoding) as f:
                    f.write(text)
                    f.flush()
                    os.fsync(f.fileno())
            except OSError as exc:
                raise _naming_target(exc, path) from None
        for (path, _, _), tmp in zip(items, temps):
            try:
                os.replace(tmp, path)
            except OSError as exc:
                raise _naming_target(exc, path) from None


def _naming_target(exc: OSError, path: str) -> OSError:
    """``exc`` (about a temporary file beside ``path``) as an error naming
    ``path``, the file the user asked for."""
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        return FileNotFoundError(errno.ENOENT, f"no directory {d!r} to write "
                                 "the file in", path)
    if os.path.isdir(path):
        return IsADirectoryError(errno.EISDIR, "cannot write the file: a "
                                 "directory has its name", path)
    return type(exc)(exc.errno, f"cannot write the file: {exc.strerror}", path)


def _check_name(name: Any) -> str:
    """A run name as save/load use it: the suffix of b.NAME, s.NAME, d.NAME
    in ``directory``, so neither empty nor a path that leaves it."""
    if not isinstance(name, str):
        raise TypeError(f"a run name is a string such as 'exp', not "
                        f"{name!r} ({type(name).__name__})")
    seps = {os.sep, os.altsep, "\0"} - {None}
    if not name.strip() or any(c in name for c in seps):
        raise ValueError(f"run name {name!r}: give a non-empty name without "
                         f"'{os.sep}' (the files are b.NAME, s.NAME and d.NAME "
                         "in directory=)")
    return name


def check_output_directory(directory: PathLike) -> str:
    """Make a directory if needed and prove it writable.

    A file is created and removed in it, so that a run is refused before it
    computes.

    Parameters
    ----------
    directory : str or os.PathLike
        The directory.

    Returns
    -------
    str
        The directory as a string.

    Raises
    ------
    OSError
        PermissionError, NotADirectoryError, ... naming the directory.
    """
    d = os.fspath(directory)
    try:
        os.makedirs(d, exist_ok=True)
        with Temporaries() as probe:
            probe.beside(os.path.join(d, "write-test"))
    except OSError as exc:
        raise type(exc)(exc.errno, f"output directory {d!r} is not writable: "
                        f"{exc.strerror}") from None
    remove_stale(d)
    return d


def _text_of(lines: list[str]) -> str:
    return "\n".join(lines) + ("\n" if lines else "")


def write_b(path: PathLike, diagram_or_branch, constants: Any = None, *,
            append: bool = False) -> None:
    """Write a b-file (fort.7 layout) for one branch, a list of branches or a diagram.

    Each branch gets AUTO's header block, built from its own ``constants`` with
    ``constants`` (if given) applied on top; names come from the branch's
    parnames/unames (else the constants'). A new file appears whole (written to
    a temporary file, then renamed), so a kill or a full disk leaves the old one.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    diagram_or_branch : BifurcationDiagram, Branch or iterable of Branch
        What to write.
    constants : Constants or mapping, optional
        Applied on top of every branch's constants.
    append : bool, optional
        Append to the file instead of replacing it.

    Raises
    ------
    TypeError
        If an item is not a Branch.
    OSError
        If the file cannot be written (naming it).
    """
    _write_text(path, b_text(diagram_or_branch, constants), append=append)


def b_text(diagram_or_branch, constants: Any = None) -> str:
    """The text :func:`write_b` writes.

    Parameters
    ----------
    diagram_or_branch : BifurcationDiagram, Branch or iterable of Branch
        What to write.
    constants : Constants or mapping, optional
        Applied on top of every branch's constants.

    Returns
    -------
    str
        The b-file's text, a newline after every line.

    Raises
    ------
    TypeError
        If an item is not a Branch.
    """
    lines: list[str] = []
    for branch in _branches_of(diagram_or_branch):
        c = _as_constants(branch.constants, constants)
        parnames = normalize_names(branch.parnames or c["parnames"])
        unames = normalize_names(branch.unames or c["unames"])
        nfpr = _branch_nfpr(branch, c)
        lines.extend(_header_lines(branch, c, parnames, unames, nfpr))
        heads, data = b_columns(branch, c)
        lines.append("   0")
        lines.append("   0    PT  TY  LAB " + "".join(heads))
        # AUTO writes the branch number negative for periodic orbits (IPS=2)
        br = -abs(branch.number) if c.is_set("IPS") and c["IPS"] == 2 else branch.number
        for r in range(len(branch)):
            row = "%4d%6d%4d%5d" % (br, _wrap_pt(branch.pt[r]),
                                    branch.ty[r], branch.lab[r])
            row += "".join(format19_10E3(v) for v in data[r])
            lines.append(row)
    return _text_of(lines)


def _is_int_token(s: str) -> bool:
    return re.fullmatch(r"[+-]?\d+", s) is not None


def _parse_b_header(header: list[tuple[int, str]], source: str) -> dict:
    """Constants, ICP, active ICP and RL0.. from a b-file header block
    ((line number, line) pairs)."""
    info: dict[str, Any] = {"icp": None, "active": None}
    body: dict[int, str] = {}
    skipping = False
    colheads = None
    for ln, raw in header:
        s = raw.rstrip("\n")
        rest = s.split(None, 1)[1] if len(s.split(None, 1)) > 1 else ""
        if re.match(r"\s*0\s+PT\s+TY\s+LAB\s", s):
            colheads = s
            info["colheads_line"] = ln
            continue
        words = rest.split()
        if not words:
            continue
        if len(words) == 4 and not body and all(
                re.fullmatch(r"[+-]?[\d.]+(?:[EeDd]?[+-]?\d+)?", w)
                for w in words):
            info["limits"] = list(_parse_reals(words, [ln] * 4, source,
                                               "RL0, RL1, A0, A1"))
            continue
        if words[-1] in ("constants:", "above:"):
            skipping = True
            continue
        if words[0] == "Branch" and len(words) > 2 and words[1] == "type:":
            continue
        if words[0] in ("User-specified", "Active"):
            skipping = False
            idx = next((i + 1 for i, w in enumerate(words)
                        if w in ("parameter:", "parameters:")), len(words))
            vals = []
            for w in words[idx:]:
                if _is_int_token(w):
                    vals.append(int(w))
                else:
                    vals.append(w.strip("'\""))
            info["icp" if words[0] == "User-specified" else "active"] = vals
            info["icp_line" if words[0] == "User-specified" else "active_line"] = ln
            continue
        if skipping:
            continue
        body[ln] = rest
    first = min(body, default=1)
    text = "\n".join(body.get(k, "") for k in range(first, max(body, default=0) + 1))
    c = parse_header_constants(text, source=source, first_line=first)
    # AUTO-07p and coathanger write both lines in every header with constants
    if body and info["icp"] is None:
        raise AutoFileError(f"{source}, lines {header[0][0]}-{header[-1][0]}: "
                            "the header has no 'User-specified parameter' "
                            "line: is the file damaged?")
    if body and colheads is None:
        raise AutoFileError(f"{source}, lines {header[0][0]}-{header[-1][0]}: "
                            "the header has no column line '0 PT TY LAB ...': "
                            "is the file damaged?")
    if "limits" in info:
        for k, v in zip(("RL0", "RL1", "A0", "A1"), info["limits"]):
            c[k] = v
    if info["icp"] is not None:
        c["ICP"] = info["icp"]
    info["constants"] = c
    info["colheads"] = colheads
    return info


#: The b-file's second column: AUTO's IPLT measure (HEADNG's names).
_MEASURE_NAME = re.compile(r"L2-NORM|(?:MAX|MIN|INTEGRAL|L2-NORM) ?\S.*")


def _column_names(colheads: Optional[str], row: str, ncols: int) -> list[str]:
    names: list[str] = []
    if colheads is not None:
        width = (len(row.rstrip("\r\n")) - 19) // ncols if ncols else 19
        width = width if width > 0 else 19
        start = len(row.rstrip("\r\n")) - width * ncols
        for i in range(ncols):
            names.append(colheads[start + i * width:
                                  start + (i + 1) * width].strip())
    if len(names) != ncols or any(not n for n in names):
        names = [f"COLUMN({i + 1})" for i in range(ncols)]
    seen: dict[str, int] = {}
    out = []
    for n in names:
        if n in seen:
            seen[n] += 1
            n = n + " " * seen[n]
        else:
            seen[n] = 0
        out.append(n)
    return out


def _make_branch(rows: list[tuple[int, str]], info: Optional[dict],
                 source: str) -> Branch:
    """A branch from its data rows ((line number, line) pairs), every
    number parsed whole."""
    table = [ln_row[1].split() for ln_row in rows]
    lines = [ln for ln, _ in rows]
    if len(table[0]) < 5:
        raise AutoFileError(f"{source}, line {lines[0]}: a b-file row needs "
                            "BR, PT, TY, LAB and at least one number, found "
                            f"{len(table[0])} fields")
    for ln, w in zip(lines, table):
        if len(w) != len(table[0]):
            raise AutoFileError(f"{source}, line {ln}: {len(w)} fields, the "
                                f"row at line {lines[0]} {len(table[0])}: is "
                                "the file truncated or damaged?")
        bad = next((t for t in w[:4] if not _is_int_token(t)), None)
        if bad is not None:
            raise AutoFileError(f"{source}, line {ln}: {bad!r} is not an "
                                "integer (BR, PT, TY, LAB)")
    ints = np.array([[int(t) for t in w[:4]] for w in table], dtype=int)
    ncols = len(table[0]) - 4
    flat_lines = np.repeat(lines, ncols)
    flat = _parse_reals([t for w in table for t in w[4:]], flat_lines, source,
                        "branch row")
    _refuse_nonfinite(flat, flat_lines, source, "branch row")
    vals = flat.reshape(len(rows), ncols)
    rows = [r for _, r in rows]
    info = info or {"constants": Constants(source=source), "icp": None,
                    "active": None, "colheads": None}
    c: Constants = info["constants"]
    names = _column_names(info.get("colheads"), rows[0], ncols)
    if info.get("colheads") is not None and (
            names[0] == "COLUMN(1)" or (ncols > 1 and not _MEASURE_NAME.fullmatch(names[1].strip()))):
        raise AutoFileError(f"{source}, line {info['colheads_line']}: the column "
                            f"line does not name the {ncols} columns of the "
                            f"rows below it (the second must be the IPLT "
                            f"measure, such as L2-NORM): is the file damaged?")
    parnames = c["parnames"]
    unames = c["unames"]
    columns = {n: vals[:, j] for j, n in enumerate(names)}
    icp_raw = info["icp"]
    icp_idx: Optional[list[int]] = None
    if icp_raw:
        try:
            icp_idx = _icp_indices(icp_raw, parnames)
        except ValueError as exc:
            raise AutoFileError(f"{source}, line {info['icp_line']}: {exc}: is "
                                "the file damaged?") from None
    n = len(rows)
    ndim = c["NDIM"] if c.is_set("NDIM") else None
    nicp = len(icp_idx) if icp_idx else 1
    n2 = max(ncols - 1 - nicp, 0)
    if ndim is None:
        ndim = n2
    npar = c["NPAR"] if c.is_set("NPAR") else 0
    if icp_idx:
        npar = max([npar] + icp_idx)
    par = np.full((n, npar), np.nan)
    umax = np.full((n, ndim), np.nan)
    umin = np.full((n, ndim), np.nan)
    l2 = np.full(n, np.nan)
    if icp_idx and ncols >= 1:
        par[:, icp_idx[0] - 1] = vals[:, 0]
        for k, i in enumerate(icp_idx[1:]):
            j = 2 + n2 + k
            if j < ncols:
                par[:, i - 1] = vals[:, j]
    for j in range(1, min(ncols, 2 + n2)):
        name = names[j].strip()
        if name == "L2-NORM":
            l2 = vals[:, j]
            continue
        m = re.fullmatch(r"(MAX|MIN)\s+(.+)", name)
        if m:
            i = resolve_parameter(m.group(2), unames, "U")
            if i is not None and 1 <= i <= ndim:
                (umax if m.group(1) == "MAX" else umin)[:, i - 1] = vals[:, j]
    # (negative for periodic orbits in AUTO's files; the s-file's is not)
    number = abs(int(ints[0, 0])) if n else 0
    return Branch(number=number, icp=list(icp_raw) if icp_raw else [1],
                  pt=ints[:, 1], ty=ints[:, 2], lab=ints[:, 3], par=par,
                  l2norm=l2, umax=umax, umin=umin, constants=c,
                  parnames=parnames, unames=unames, columns=columns)


def read_b(path: PathLike) -> list[Branch]:
    """Read a b-file (or fort.7), AUTO's or coathanger's, into branches.

    A new branch starts at a header block or, as in AUTO's parseB, at a row
    with PT = 1 or -1 (not counting point numbers that wrap after 9999).
    Each branch keeps the header's constants, its column names (``columns``)
    and fills ``par`` for the ICP columns, ``l2norm`` and ``umax``/``umin``
    from 'L2-NORM' and 'MAX x' columns; everything else is NaN.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    list of Branch
        The branches, in file order (without solutions).

    Raises
    ------
    AutoFileError
        If a line is not a b-file row or header, a number is damaged or not
        finite, or the file starts with a byte-order mark (the message names the
        file and line).
    OSError
        If the file cannot be read.
    """
    source = os.fspath(path)
    lines = _read_lines(source)
    branches: list[Branch] = []
    header: list[tuple[int, str]] = []
    info: Optional[dict] = None
    last_info: Optional[dict] = None
    rows: list[tuple[int, str]] = []

    def flush():
        nonlocal rows
        if rows:
            branches.append(_make_branch(rows, info if info else last_info,
                                         source))
        rows = []

    for ln, line in enumerate(lines, 1):
        words = line.split(None, 2)
        if not words:
            continue
        if words[0] == "0":
            if rows:
                flush()
                info = None
            header.append((ln, line))
            continue
        if header:
            info = _parse_b_header(header, source)
            last_info = info
            header = []
        if len(words) < 3:
            raise AutoFileError(f"{source}, line {ln}: not a b-file row")
        if rows and words[1] in ("1", "-1"):
            prev = rows[-1][1].split(None, 2)[1]
            if prev not in ("9999", "-9999"):
                flush()
                info = None
        rows.append((ln, line))
    flush()
    return branches


# --------------------------------------------------------------------------
# s-file
# --------------------------------------------------------------------------

def _fmt7(values: Sequence[float]) -> list[str]:
    vals = list(values)
    out = []
    for i in range(0, len(vals), 7):
        out.append("    " + "".join(format19_10E3(v) for v in vals[i:i + 7]))
    return out if out else ["    "]


def _solutions_of(obj) -> list[Solution]:
    if isinstance(obj, Solution):
        return [obj]
    if isinstance(obj, BifurcationDiagram):
        return obj.solutions
    if isinstance(obj, Branch):
        return list(obj.solutions)
    out = []
    for x in obj:
        if isinstance(x, Solution):
            out.append(x)
        elif isinstance(x, Branch):
            out.extend(x.solutions)
        else:
            raise TypeError(f"expected solutions, got {type(x).__name__}")
    return out


def _solution_lines(s: Solution) -> list[str]:
    ndim, ntpl, npar = s.ndim, s.nnodes, s.npar
    direction = s.has_direction
    nfpr = s.nfpr or 1
    nrowpr = (ndim // 7 + 1) * ntpl + (npar + 6) // 7
    if direction:
        nrowpr += (nfpr + 19) // 20 + (nfpr + 6) // 7 + ((ndim + 6) // 7) * ntpl
    head = ("%6d%6d%6d%6d%6d%6d%8d%6d%8d%5d%5d%5d%5d%5d%5d%5d" % (
        s.branch, _wrap_pt(s.pt), s.ty, s.label, nfpr, s.isw, ntpl, ndim + 1,
        nrowpr, s.ntst, s.ncol, npar, s.npari, ndim, s.ips, s.ipriv))
    L = [head]
    for j in range(ntpl):
        row = [s.t[j]] + list(s.u[j, :6])
        L.append("    " + "".join(format19_10E3(v) for v in row))
        for k in range(1, ndim // 7 + 1):
            chunk = s.u[j, 7 * k - 1:7 * k + 6]
            L.append("    " + "".join(format19_10E3(v) for v in chunk))
    if direction:
        for i in range(0, nfpr, 20):
            L.append("".join("%5d" % k for k in s.icp[i:i + 20]))
        L.extend(_fmt7(s.pardot))
        for j in range(ntpl):
            for k in range(0, ndim, 7):
                L.append("    " + "".join(format19_10E3(v)
                                          for v in s.udot[j, k:k + 7]))
    L.extend(_fmt7(s.par))
    assert len(L) - 1 == nrowpr
    return L


def write_s(path: PathLike, solutions, *, append: bool = False) -> None:
    """Write an s-file (fort.8 layout) for solutions.

    The direction block is written when ``udot`` and ``pardot`` are present.
    A new file appears whole, as with :func:`write_b`.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    solutions : Solution, Branch, BifurcationDiagram or iterable of them
        The solutions (those of a branch or diagram: its stored ones).
    append : bool, optional
        Append to the file instead of replacing it.

    Raises
    ------
    ValueError
        If a solution's ``pardot`` does not have one entry per free parameter.
    TypeError
        If an item is neither a Solution nor a Branch.
    OSError
        If the file cannot be written (naming it).
    """
    _write_text(path, s_text(solutions), append=append)


def s_text(solutions) -> str:
    """The text :func:`write_s` writes.

    Parameters
    ----------
    solutions : Solution, Branch, BifurcationDiagram or iterable of them
        The solutions.

    Returns
    -------
    str
        The s-file's text.

    Raises
    ------
    ValueError
        If a solution's ``pardot`` does not have one entry per free parameter.
    TypeError
        If an item is neither a Solution nor a Branch.
    """
    lines: list[str] = []
    for s in _solutions_of(solutions):
        if s.has_direction and len(s.icp) != len(s.pardot):
            raise ValueError(f"solution {s.label}: pardot has "
                             f"{len(s.pardot)} entries for the "
                             f"{len(s.icp)} free parameters {s.icp}")
        lines.extend(_solution_lines(s))
    return _text_of(lines)


def read_s(path: PathLike, unames: Any = None, parnames: Any = None
           ) -> list[Solution]:
    """Read an s-file (or fort.8), AUTO's or coathanger's.

    A run can then restart from a solution AUTO computed. Headers of 16
    integers (AUTO 0.9) or 12 (older AUTO; IPS is then taken as 4) are read.
    Solutions stored without direction get ``icp = []`` and
    ``udot = pardot = None``. Empty placeholder entries (NTPL = 0, which AUTO
    writes to carry the largest label) are skipped.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    unames, parnames : mapping or sequence, optional
        Names attached to every solution (s-files carry none); any form
        :func:`~coathanger.results.normalize_names` takes.

    Returns
    -------
    list of Solution
        The solutions, in file order.

    Raises
    ------
    AutoFileError
        If a header, a row or a number is damaged or missing, the nodes are
        not the mesh NTST and NCOL describe (from 0 to 1, increasing, NCOL-1
        equally spaced nodes per interval), or the file starts with a
        byte-order mark (the message names the file and line).
    OSError
        If the file cannot be read.
    """
    source = os.fspath(path)
    lines = _read_lines(source)
    unames = normalize_names(unames)
    parnames = normalize_names(parnames)
    out: list[Solution] = []
    i = 0
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        words = lines[i].split()
        try:
            h = [int(w) for w in words]
        except ValueError:
            raise AutoFileError(f"{source}, line {i + 1}: expected a solution "
                                f"header of 12 or 16 integers, got "
                                f"{lines[i].strip()[:60]!r}") from None
        if len(h) < 10:
            raise AutoFileError(f"{source}, line {i + 1}: solution header has "
                                f"{len(h)} integers (expected 12 or 16)")
        if len(h) < 12:
            h = h + [20] * (12 - len(h))     # AUTO94: NPAR not written
        if len(h) < 16:
            h = h + [0, 0, 0, 0][:16 - len(h)]
            h[14] = h[14] or 4
        (ibr, ntot, itp, lab, nfpr, isw, ntpl, nar, nrowpr, ntst, ncol,
         npar, npari, ndimu, ips, ipriv) = h[:16]
        start = i + 1
        block = lines[start:start + nrowpr]
        if len(block) < nrowpr:
            raise AutoFileError(f"{source}, line {i + 1}: solution {lab} "
                                f"needs {nrowpr} lines, the file ends after "
                                f"{len(block)}")
        i = start + nrowpr
        if ntpl == 0:
            continue
        if ntst > 0 and ntst * ncol + 1 != ntpl:
            raise AutoFileError(f"{source}, line {start}: solution {lab}: "
                                f"NTST={ntst}, NCOL={ncol} need "
                                f"NTST*NCOL+1 = {ntst * ncol + 1} mesh nodes, "
                                f"the header says NTPL = {ntpl}")
        n = nar
        ndim = n - 1
        small = (ndim // 7 + 1) * ntpl + (npar + 6) // 7
        direction = ntst != 0 and nrowpr > small
        words_per_line = [ln.split() for ln in block]
        line_of = np.repeat(np.arange(start + 1, start + 1 + len(block)),
                            [len(w) for w in words_per_line])
        # the direction's free parameter indices are integers (20I5)
        icp_lines = range((ndim // 7 + 1) * ntpl,
                          (ndim // 7 + 1) * ntpl + ((nfpr + 19) // 20 if direction else 0))
        is_int = np.repeat([k in icp_lines for k in range(len(block))],
                           [len(w) for w in words_per_line])
        tokens = [t for w in words_per_line for t in w]
        data = np.empty(len(tokens))
        for k in np.flatnonzero(is_int):
            if not _is_int_token(tokens[k]):
                raise AutoFileError(f"{source}, line {line_of[k]}: solution {lab}: "
                                    f"{tokens[k]!r} is not a parameter index")
            data[k] = int(tokens[k])
        reals = np.flatnonzero(~is_int)
        data[reals] = _parse_reals([tokens[k] for k in reals], line_of[reals],
                                   source, f"solution {lab}")
        _refuse_nonfinite(data, line_of, source, f"solution {lab}")
        total = n * ntpl + npar + ((2 * nfpr + ndim * ntpl) if direction else 0)
        if len(data) != total:
            raise AutoFileError(f"{source}, line {i - nrowpr}: solution {lab} "
                                f"has {len(data)} numbers, its header needs "
                                f"{total}")
        ups = data[:n * ntpl].reshape(ntpl, n)
        if ntst > 0 and ncol > 0:     # NCOL = 0: an equilibrium, one node
            _check_mesh(ups[:, 0], ntst, ncol, lab, source,
                        line_of[np.arange(ntpl) * n])
        j = n * ntpl
        icp: list[int] = []
        pardot = udot = None
        if direction:
            icp = [int(round(x)) for x in data[j:j + nfpr]]
            j += nfpr
            pardot = data[j:j + nfpr].copy()
            j += nfpr
            udot = data[j:j + ndim * ntpl].reshape(ntpl, ndim).copy()
            j += ndim * ntpl
        par = data[j:j + npar].copy()
        out.append(Solution(
            label=lab, ty=itp, pt=ntot, branch=ibr, ntst=ntst, ncol=ncol,
            t=ups[:, 0].copy(), u=ups[:, 1:].copy(), par=par, icp=icp,
            udot=udot, pardot=pardot, unames=unames, parnames=parnames,
            isw=isw, ips=ips, npari=npari, ipriv=ipriv, header_nfpr=nfpr))
    return out


#: How far a stored node may be from where NTST, NCOL put it: the s-file
#: prints 11 significant digits, so t in [0, 1] is good to ~5e-11.
_MESH_TOL = 1e-8


def _check_mesh(t: np.ndarray, ntst: int, ncol: int, lab: int, source: str,
                lines: np.ndarray) -> None:
    """The time column must be the nodes NTST, NCOL describe: mesh points
    (every NCOL-th node) increasing from 0 to 1, NCOL-1 equally spaced nodes
    inside each interval. A header whose NTST/NCOL were changed but whose
    node count still fits is caught here unless the mesh is uniform (then
    every factorisation describes the same nodes)."""
    def fail(j, what):
        raise AutoFileError(f"{source}, line {int(lines[j])}: solution {lab}:"
                            f" t = {t[j]!r}: {what} (NTST={ntst}, NCOL={ncol})")
    if abs(t[0]) > _MESH_TOL:
        fail(0, "the mesh must start at t = 0")
    if abs(t[-1] - 1.0) > _MESH_TOL:
        fail(len(t) - 1, "the mesh must end at t = 1")
    steps = np.diff(t)
    if np.any(steps <= 0.0):
        fail(int(np.flatnonzero(steps <= 0.0)[0]) + 1,
             "the mesh is not increasing")
    mesh = t[::ncol]
    h = np.diff(mesh)
    inner = mesh[:-1, None] + h[:, None] * (np.arange(ncol) / ncol)[None, :]
    off = np.abs(np.append(inner.ravel(), mesh[-1]) - t)
    worst = int(np.argmax(off))
    if off[worst] > _MESH_TOL:
        fail(worst, f"not where NTST, NCOL put node {worst} (off by "
                    f"{off[worst]:.3g}): NCOL-1 equally spaced nodes inside "
                    "each mesh interval; is the header's NTST/NCOL right?")


# --------------------------------------------------------------------------
# d-file
# --------------------------------------------------------------------------

_TEST_NAMES = {"LP": "Fold Function", "BP": "BP   Function",
               "UZ": "User Func.", }


def format_d_record(rec: Mapping[str, Any]) -> list[str]:
    """The lines of one continuation step, in the spirit of AUTO's fort.9.

    Parameters
    ----------
    rec : mapping
        The step. Keys (all optional; AUTO-style aliases BR, PT, TY, LAB,
        NIT/IT, DS, PAR, L2-NORM, RESIDUAL are accepted): ``branch``, ``pt``,
        ``newton`` (a list of (par, l2norm, residual) per Newton iteration, or of
        residuals), ``iterations``, ``residual``, ``par`` (the value of the
        first free parameter), ``l2norm``, ``ds`` (the step taken), ``next_ds``,
        ``tests`` ({name: value}), ``ty``, ``lab``, ``message``,
        ``eigenvalues`` or ``multipliers`` with ``stable``, ``lyapunov`` (the
        first Lyapunov coefficient at a Hopf point, printed after its
        eigenvalues).

    Returns
    -------
    list of str
        The lines, without newlines.
    """
    aliases = {"BR": "branch", "PT": "pt", "TY": "ty", "LAB": "lab",
               "NIT": "iterations", "IT": "iterations", "DS": "ds",
               "PAR": "par", "L2-NORM": "l2norm", "RESIDUAL": "residual"}
    rec = {aliases.get(k, k): v for k, v in rec.items()}
    br = int(rec.get("branch", 0))
    pt = int(rec.get("pt", 0))
    L = ["=" * 47]
    newton = rec.get("newton")
    if newton:
        L.append("")
        L.append("  BR    PT  IT         PAR           L2-NORM      RESIDUAL")
        for it, item in enumerate(newton):
            if isinstance(item, (tuple, list)):
                vals = "".join(fortran_es(v, 14, 5) for v in item)
            else:
                vals = " " * 28 + fortran_es(item, 14, 5)
            L.append("%4d%6d%4d     %s" % (br, pt, it, vals))
    L.append("")
    if "ds" in rec:
        L.append("%4d%6d         Step size    : %s" % (
            br, pt, fortran_es(rec["ds"], 13, 5)))
    if "par" in rec or "l2norm" in rec:
        L.append("%4d%6d         PAR, L2-NORM : %s%s" % (
            br, pt, fortran_es(rec.get("par", float("nan")), 13, 5),
            fortran_es(rec.get("l2norm", float("nan")), 14, 5)))
    if "residual" in rec:
        L.append("%4d%6d         Residual     : %s" % (
            br, pt, fortran_es(rec["residual"], 13, 5)))
    for name, value in (rec.get("tests") or {}).items():
        label = _TEST_NAMES.get(name, str(name))
        L.append("%4d%6d         %-13s: %s" % (br, pt, label,
                                              fortran_es(value, 13, 5)))
    if rec.get("ty"):
        L.append("%4d%6d         Point type   :  %s  LAB %d" % (
            br, pt, ty_name(int(rec["ty"])) or int(rec["ty"]),
            int(rec.get("lab", 0))))
    if "iterations" in rec:
        L.append("%4d%6d         Iterations   : %3d" % (
            br, pt, int(rec["iterations"])))
    if "next_ds" in rec:
        L.append("%4d%6d         Next Step    : %s" % (
            br, pt, fortran_es(rec["next_ds"], 13, 5)))
    if rec.get("message"):
        L.append("%4d%6d         %s" % (br, pt, rec["message"]))
    mult = rec.get("multipliers")
    if mult is not None:
        # AUTO's layout for Floquet multipliers (periodic.f90 PVSPBV):
        # Stable = the trivial one and those with |mu| <= 1 + 1e-5.
        L.append("%4d%6d         Multipliers:     Stable:%4d" % (br, pt, int(rec.get("stable", 0))))
        for i, x in enumerate((complex(v) for v in mult), start=1):
            L.append("%4d%6d         Multiplier%3d %s%s  Abs. Val.%s" % (
                br, pt, i, fortran_es(x.real, 14, 5), fortran_es(x.imag, 14, 5),
                fortran_es(abs(x), 14, 5)))
    eig = rec.get("eigenvalues")
    if eig is not None:
        # AUTO's layout for an equilibrium's eigenvalues (ae.f90 PRINTEIG):
        # Stable = how many are not unstable.
        eig = [complex(x) for x in eig]
        L.append("")
        L.append("%4d%6d         Eigenvalues  :   Stable:%4d" % (br, pt, int(rec.get("stable", 0))))
        for i, x in enumerate(eig, start=1):
            L.append("%4d%6d         Eigenvalue%3d:%s%s" % (br, pt, i, fortran_es(x.real, 14, 5),
                                                        fortran_es(x.imag, 14, 5)))
    if rec.get("lyapunov") is not None:
        # a Hopf point's criticality (coathanger.lyapunov; AUTO prints none)
        L.append("%4d%6d         First Lyapunov coefficient:%s" % (br, pt, fortran_es(rec["lyapunov"], 14, 5)))
    return L


def eigenvalue_records(diagram) -> list[dict]:
    """d-file records of every point that has eigenvalues (NEIG > 0 runs).

    They print as AUTO's Eigenvalues/Eigenvalue (or Multipliers) lines, with
    |PT| and Stable = the number found minus the unstable ones; a labelled Hopf
    point of equilibria also gets its first Lyapunov coefficient.

    Parameters
    ----------
    diagram : BifurcationDiagram, Branch or iterable of Branch
        The branches.

    Returns
    -------
    list of dict
        One record per point, for :func:`format_d_record`.
    """
    out = []
    for b in _branches_of(diagram):
        if getattr(b, "eigenvalues", None) is None:
            continue
        for r in range(len(b)):
            lam = b.eigenvalues[r]
            lam = lam[np.isfinite(lam)]
            if not len(lam):
                continue
            nun = int(b.nunstable[r]) if b.nunstable is not None else 0
            kind = "multipliers" if b.periodic else "eigenvalues"
            rec = {"branch": b.number, "pt": abs(int(b.pt[r])), kind: lam,
                   "stable": len(lam) - max(nun, 0)}
            l1 = hopf_lyapunov(b, r)
            if l1 is not None:
                rec["lyapunov"] = l1
            out.append(rec)
    return out


def hopf_lyapunov(branch, row) -> Optional[float]:
    """The first Lyapunov coefficient of a row if it is a labelled Hopf point of equilibria.

    Parameters
    ----------
    branch : Branch
        The branch.
    row : int
        The row, 0-based.

    Returns
    -------
    float or None
        :attr:`Solution.lyapunov <coathanger.results.Solution.lyapunov>` of the
        row's stored solution; None for an unlabelled row, a branch of periodic
        orbits, a row without a stored solution, or a solution that is not an HB
        of IPS=1.
    """
    if not branch.lab[row] or getattr(branch, "periodic", False):
        return None
    sol = next((x for x in branch.solutions if x.label == branch.lab[row]), None)
    return None if sol is None else sol.lyapunov


def write_d(path: PathLike, log_lines: Iterable[Any], *,
            append: bool = False) -> None:
    """Write a d-file.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    log_lines : iterable
        Each item is a line of text (written as is) or a mapping describing one
        step (formatted by :func:`format_d_record`).
    append : bool, optional
        Append to the file instead of replacing it.

    Raises
    ------
    OSError
        If the file cannot be written (naming it).
    """
    _write_text(path, d_text(log_lines), append=append, encoding="utf-8")


def d_text(log_lines: Iterable[Any]) -> str:
    """The text :func:`write_d` writes.

    Parameters
    ----------
    log_lines : iterable
        Lines of text or step records (mappings).

    Returns
    -------
    str
        The d-file's text.
    """
    out: list[str] = []
    for item in log_lines:
        if isinstance(item, Mapping):
            out.extend(format_d_record(item))
        else:
            out.append(str(item).rstrip("\n"))
    return _text_of(out)


def read_d(path: PathLike) -> list[str]:
    """The lines of a d-file (AUTO's fort.9 is free-form text).

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    list of str
        The lines, without newlines (undecodable bytes replaced).

    Raises
    ------
    OSError
        If the file cannot be read.
    """
    with open(path, "r", encoding="utf-8", errors="replace") as f:
        return [ln.rstrip("\n") for ln in f]


# --------------------------------------------------------------------------
# diagrams: b + s together
# --------------------------------------------------------------------------

def _fill_from_solution(b: Branch, row: int, s: Solution) -> None:
    n = min(b.npar, s.npar)
    if n:
        b.par[row, :n] = s.par[:n]
    if s.ndim and b.ndim:
        m = min(b.ndim, s.ndim)
        b.u0[row, :m] = s.u[0, :m]
        b.u1[row, :m] = s.u[-1, :m]
        b.umin[row, :m] = s.u[:, :m].min(axis=0)
        mx = s.u[:, :m].max(axis=0)
        b.umax[row, :m] = np.where(np.isnan(b.umax[row, :m]), mx,
                                   b.umax[row, :m])
        if np.isnan(b.l2norm[row]) and s.ntst > 0:
            b.l2norm[row] = s.l2norm()


def read_diagram(b_path: PathLike, s_path: Optional[PathLike] = None
                 ) -> BifurcationDiagram:
    """A diagram from a b-file and, optionally, its s-file.

    Every solution is attached to the branch row with its label, matched in
    file order; for those rows the parameters, u0/u1, umin (and missing values)
    are filled from the solution.

    Parameters
    ----------
    b_path : str or os.PathLike
        The b-file.
    s_path : str or os.PathLike, optional
        The s-file.

    Returns
    -------
    BifurcationDiagram
        The branches with their solutions.

    Raises
    ------
    AutoFileError
        If either file cannot be read, or the two are not from the same run (a
        solution without a row, a labelled row without a solution, or a row whose
        branch, type or parameters differ from its solution's).
    """
    branches = read_b(b_path)
    sols = read_s(s_path) if s_path is not None else []
    pair = f"{os.fspath(b_path)} and {os.fspath(s_path)}" if s_path is not None else ""

    def mismatch(what):
        raise AutoFileError(f"{pair} are not from the same run: {what} "
                            "(a save interrupted between the files, or files "
                            "of two runs side by side?)")
    if sols and not any(b.npoints for b in branches):
        mismatch(f"the b-file has no points, the s-file {len(sols)} "
                 "solutions")
    used: set[tuple[int, int]] = set()
    cur = 0
    for s in sols:
        found = None
        order = list(range(cur, len(branches))) + list(range(0, cur))
        for bi in order:
            b = branches[bi]
            rows = [r for r in np.flatnonzero(b.lab == s.label)
                    if (bi, int(r)) not in used]
            if rows:
                found = (bi, int(rows[0]))
                if b.number == s.branch:
                    break
        if found is None and any(b.npoints for b in branches):
            mismatch(f"solution {s.label} ({s.ty_name or 'TY ' + str(s.ty)}, "
                     f"branch {s.branch}) of the s-file has no row in the b-file")
        if found is None:
            if not branches or branches[-1].npoints:
                branches.append(Branch(number=s.branch, icp=s.icp or [1],
                                       parnames=s.parnames, unames=s.unames))
            branches[-1].solutions.append(s)
            continue
        bi, r = found
        used.add(found)
        cur = bi
        b = branches[bi]
        _check_row(b, r, s, mismatch)
        if not s.parnames and b.parnames:
            s.parnames = dict(b.parnames)
        if not s.unames and b.unames:
            s.unames = dict(b.unames)
        b.solutions.append(s)
        _fill_from_solution(b, r, s)
    if sols:
        for bi, b in enumerate(branches):
            for r in np.flatnonzero(b.lab != 0):
                if (bi, int(r)) not in used:
                    mismatch(f"label {int(b.lab[r])} of branch {b.number} "
                             f"(PT {int(b.pt[r])}) in the b-file has no "
                             "solution in the s-file")
    return BifurcationDiagram(branches)


def _check_row(b: Branch, r: int, s: Solution, mismatch) -> None:
    """The b-file row of label s.label must describe solution s: same branch,
    point number, type and value of the first continuation parameter."""
    what = f"label {s.label}"
    if b.number != s.branch:
        mismatch(f"{what} is on branch {b.number} in the b-file, {s.branch} "
                 "in the s-file")
    if int(b.ty[r]) != s.ty:
        mismatch(f"{what} is {ty_name(b.ty[r]) or b.ty[r]} in the b-file, "
                 f"{s.ty_name or s.ty} in the s-file")
    # the b-file's PT is negative at a stable point, the s-file's is not
    if _wrap_pt(abs(int(b.pt[r]))) != _wrap_pt(abs(s.pt)):
        mismatch(f"{what} is point {int(b.pt[r])} in the b-file, {s.pt} in "
                 "the s-file")
    for i in range(min(b.npar, s.npar)):
        v = b.par[r, i]
        # both files print the same double with 11 significant digits
        if np.isfinite(v) and not math.isclose(v, s.par[i], rel_tol=1e-9,
                                               abs_tol=1e-300):
            mismatch(f"{what} has {b.parname(i + 1)} = {v!r} in the b-file, "
                     f"{s.par[i]!r} in the s-file")


def save(diagram, name: str, constants: Any = None, *,
         directory: PathLike = ".", log: Optional[Iterable[Any]] = None
         ) -> tuple[str, str, str]:
    """AUTO's ``save(r, 'name')``: write b.name, s.name and d.name.

    The three texts are made first (an error formatting one touches no file),
    then the three files are written to temporary files and renamed into place.

    Parameters
    ----------
    diagram : BifurcationDiagram, Branch or iterable of Branch
        What to save.
    name : str
        The run name, the suffix of the files (no path separator).
    constants : Constants or mapping, optional
        Applied on top of every branch's constants in the b-file's headers.
    directory : str or os.PathLike, optional
        Where to write them.
    log : iterable, optional
        The d-file's lines or step records; by default
        :func:`eigenvalue_records` of the diagram.

    Returns
    -------
    tuple of str
        The paths of the b-, s- and d-file.

    Raises
    ------
    TypeError, ValueError
        If the name is not a string, is empty or holds a path separator.
    OSError
        If a file cannot be written (naming it).
    """
    d = os.fspath(directory)
    paths = tuple(os.path.join(d, f"{p}.{_check_name(name)}") for p in "bsd")
    # All three texts first (an error formatting one touches no file), then
    # all three files as one unit (see _replace_all).
    if log is None:
        log = eigenvalue_records(diagram)
    texts = (b_text(diagram, constants), s_text(diagram), d_text(log))
    _replace_all([(p, t, "ascii" if p is not paths[2] else "utf-8")
                  for p, t in zip(paths, texts)])
    return paths  # type: ignore[return-value]


def load(name: str, *, directory: PathLike = ".") -> BifurcationDiagram:
    """AUTO's ``loadbd('name')``: read b.name and, if present, s.name.

    Parameters
    ----------
    name : str
        The run name (no path separator).
    directory : str or os.PathLike, optional
        Where the files are.

    Returns
    -------
    BifurcationDiagram
        As :func:`read_diagram` reads it.

    Raises
    ------
    TypeError, ValueError
        If the name is not a string, is empty or holds a path separator.
    AutoFileError
        If the files cannot be read or are not from the same run.
    FileNotFoundError
        If there is no b.name.
    """
    d = os.fspath(directory)
    b = os.path.join(d, f"b.{_check_name(name)}")
    s = os.path.join(d, f"s.{name}")
    return read_diagram(b, s if os.path.exists(s) else None)
