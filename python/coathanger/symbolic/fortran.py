"""Fortran generator: a :class:`~coathanger.symbolic.model.Model` -> module ``problem_NAME``.

The module implements the engine's problem interface (docs/interfaces.md,
section 1): three ``bind(c)`` routines ``NAME_func``, ``NAME_bcnd`` and
``NAME_icnd`` with exact derivatives (sympy differentiation), common
subexpressions eliminated per routine and per ``ijac`` level (``sympy.cse``),
printed by sympy's Fortran printer (2003 standard, free form), real literals
in double precision.  Generated code has no global state, never stops and
never prints.
"""

from __future__ import annotations

import math
import re

import sympy
from sympy.printing.fortran import FCodePrinter

from .model import Model

__all__ = ["generate_fortran", "FortranPrinter", "wrap_line", "MAX_LINE"]

#: generated lines are wrapped to at most this many characters (free form allows 132)
MAX_LINE = 100



def float_literal(x: float) -> str:
    """Shortest round-trip decimal of a double, as a Fortran double literal."""
    if not math.isfinite(x):
        raise ValueError(f"non-finite number {x!r} in a generated expression")
    r = repr(float(x))
    if "e" in r:
        mant, exp = r.split("e")
        if "." not in mant:
            mant += ".0"
        return f"{mant}d{int(exp)}"
    if "." not in r:
        r += ".0"
    return r + "d0"


class FortranPrinter(FCodePrinter):
    """FCodePrinter with symbol -> array element names and double literals everywhere.

    Integers print as double literals (so ``merge`` arms agree in type and no
    integer division can arise) except integer exponents, which stay integer
    (``x**2``, valid for negative x).

    Parameters
    ----------
    names : dict {sympy.Symbol: str}
        The Fortran text of each symbol (e.g. ``u(3)``, ``par(1)``).
    settings : dict, optional
        Settings of sympy's printer over the defaults (standard 2003, free
        form, 17 digits).
    """

    def __init__(self, names, settings=None):
        base = {"standard": 2003, "source_format": "free", "precision": 17}
        base.update(settings or {})
        super().__init__(base)
        self._names = dict(names)
        self._number_symbols = set()

    def doprint_expr(self, expr):
        """One expression as a single-line Fortran string (no assignment, no wrapping).

        Parameters
        ----------
        expr : sympy.Expr

        Returns
        -------
        str
        """
        return self._print(expr)

    def _print_Symbol(self, expr):
        try:
            return self._names[expr]
        except KeyError:
            return super()._print_Symbol(expr)

    _print_Dummy = _print_Symbol

    def _print_NumberSymbol(self, expr):
        return float_literal(float(expr.evalf(30)))

    _print_Pi = _print_NumberSymbol
    _print_Exp1 = _print_NumberSymbol
    _print_EulerGamma = _print_NumberSymbol
    _print_GoldenRatio = _print_NumberSymbol
    _print_Catalan = _print_NumberSymbol

    def _print_Integer(self, expr):
        return float_literal(float(int(expr)))

    _print_Zero = _print_Integer
    _print_One = _print_Integer
    _print_NegativeOne = _print_Integer

    def _print_Rational(self, expr):
        p, q = int(expr.p), int(expr.q)
        return f"{float_literal(float(p))}/{float_literal(float(q))}"

    _print_Half = _print_Rational

    def _print_Float(self, expr):
        return float_literal(float(expr))

    def _print_Pow(self, expr):
        b, e = expr.base, expr.exp
        PREC = sympy.printing.precedence.precedence(expr)
        if e == sympy.S.Half:
            return f"sqrt({self._print(b)})"
        if e == -sympy.S.Half:
            return f"1.0d0/sqrt({self._print(b)})"
        if e == -1:
            return f"1.0d0/{self.parenthesize(b, PREC)}"
        if e.is_Integer:
            ei = int(e)
            if abs(ei) > 2**31 - 1:
                return f"{self.parenthesize(b, PREC)}**{float_literal(float(ei))}"
            if ei < 0:
                return f"1.0d0/{self.parenthesize(b, PREC)}**{-ei}"
            return f"{self.parenthesize(b, PREC)}**{ei}"
        return f"{self.parenthesize(b, PREC)}**{self.parenthesize(e, PREC)}"

    def _print_sign(self, expr):
        a = self._print(expr.args[0])
        return f"merge(0.0d0, sign(1.0d0, {a}), {a} == 0.0d0)"

    def _print_Heaviside(self, expr):
        a = self._print(expr.args[0])
        return f"merge(1.0d0, 0.0d0, {a} > 0.0d0)"

    def _print_Piecewise(self, expr):
        if expr.args[-1].cond != True:  # noqa: E712  (sympy boolean)
            raise ValueError("a Piecewise must end with a (value, True) default branch to be printed")
        code = self._print(expr.args[-1].expr)
        for e, c in reversed(expr.args[:-1]):
            code = f"merge({self._print(e)}, {code}, {self._print(c)})"
        return code


_TOKEN = re.compile(
    r"""\s+|(?:\d+\.?\d*|\.\d+)(?:[dDeE][+-]?\d+)?|[A-Za-z_][A-Za-z0-9_]*|\*\*|==|/=|<=|>=|"[^"]*"|'[^']*'|."""
)


_BREAK_AFTER = {",", "+", "-", "*", "/", "**", "==", "/=", "<=", ">=", "<", ">"}


def name_routine(rname, names):
    """A routine returning names(i) blank padded into name(1:length) (blank when out of range).

    Parameters
    ----------
    rname : str
        The routine's name (``bind(c)``).
    names : sequence of str

    Returns
    -------
    list of str
        The routine's lines.
    """
    width = max([len(v) for v in names] + [1])
    return sub_header(rname, "i, name, length") + [
        "    integer(c_int), value :: i, length",
        "    character(kind=c_char), intent(out) :: name(length)",
        f"    character(len={width}), parameter :: names({len(names)}) = [character(len={width}) :: "
        + ", ".join(f"'{v}'" for v in names) + "]",
        "    integer :: k",
        "    name = ' '",
        "    if (i < 1 .or. i > size(names)) return",
        "    do k = 1, min(int(length), len_trim(names(i)))",
        "      name(k) = names(i)(k:k)",
        "    end do",
        f"  end subroutine {rname}", ""]


def wrap_lines(lines) -> list[str]:
    """Every statement of ``lines`` longer than MAX_LINE wrapped (comments kept as they are).

    Parameters
    ----------
    lines : iterable of str

    Returns
    -------
    list of str
    """
    return [x for ln in lines for x in (wrap_line(ln.strip(), ln[:len(ln) - len(ln.lstrip())])
                                        if len(ln) > MAX_LINE and not ln.lstrip().startswith("!") else [ln])]


def wrap_line(line: str, indent: str, width: int = MAX_LINE) -> list[str]:
    """Wrap a free-form Fortran statement at token boundaries with ``&``.

    Tokens (names, real literals such as ``1.5d-3``, ``**``) are never split;
    breaks go after a comma or an operator where possible.

    Parameters
    ----------
    line : str
        The statement, without its indentation.
    indent : str
        Its indentation; continuation lines get four more spaces.
    width : int, optional
        Largest line length.

    Returns
    -------
    list of str
    """
    if len(indent) + len(line) <= width:
        return [indent + line]
    tokens = [t for t in _TOKEN.findall(line)]
    out, cur, lead = [], [], indent
    cont = indent + "    "

    def length(toks):
        return sum(len(t) for t in toks)

    for tok in tokens:
        if cur and len(lead) + length(cur) + len(tok) + 2 > width:
            # prefer a break after a comma/operator in the second half of the line
            k = len(cur)
            for j in range(len(cur) - 1, 0, -1):
                if length(cur[:j + 1]) < (width - len(lead)) // 2:
                    break
                if cur[j].strip() in _BREAK_AFTER or (cur[j].isspace() and j + 1 < len(cur)):
                    k = j + 1
                    break
            head, rest = cur[:k], cur[k:]
            out.append(lead + "".join(head).rstrip() + " &")
            lead = cont
            while rest and rest[0].isspace():
                rest = rest[1:]
            cur = rest
            if tok.isspace() and not cur:
                continue
        cur.append(tok)
    if "".join(cur).strip():
        out.append(lead + "".join(cur).rstrip())
    return out


class Block:
    """Assignments of one ijac level, after cse, with their own temporaries.

    Parameters
    ----------
    printer : FortranPrinter
        Prints the expressions; the temporaries' names are added to it.
    prefix : str
        Prefix of the temporaries' names (``tf`` gives tf0, tf1, ...).
    targets : sequence of str
        What each expression is assigned to (``f(1)``, ``dfdu(2, 3)``).
    exprs : sequence of sympy.Expr
        One per target.

    Attributes
    ----------
    temps, logicals : list of str
        The real and the logical temporaries (cse of Piecewise conditions).
    lines : list of str
        The assignments, temporaries first, unwrapped and unindented.
    """

    def __init__(self, printer, prefix, targets, exprs):
        self.prefix = prefix
        self.targets = targets
        self.temps = []        # real temporaries
        self.logicals = []     # logical temporaries (cse of Piecewise conditions)
        self.lines = []
        if not exprs:
            return
        syms = sympy.numbered_symbols(prefix, real=True)
        repl, reduced = sympy.cse(list(exprs), symbols=syms, order="canonical")
        for sym, e in repl:
            name = sym.name
            printer._names[sym] = name
            if isinstance(e, sympy.logic.boolalg.Boolean) and not isinstance(e, sympy.Expr):
                self.logicals.append(name)
            else:
                self.temps.append(name)
        for sym, e in repl:
            self.lines.append(f"{sym.name} = {printer.doprint_expr(e)}")
        for tgt, e in zip(targets, reduced):
            self.lines.append(f"{tgt} = {printer.doprint_expr(e)}")


def level_blocks(printer, levels):
    """One :class:`Block` per ijac level: the value, its state derivatives, its parameter ones.

    Parameters
    ----------
    printer : FortranPrinter
    levels : sequence of (str, (list of str, list of sympy.Expr))
        Per level 0, 1, ...: the temporaries' prefix and the (targets, exprs).

    Returns
    -------
    dict of int to list of Block
        {level: [its block]}, built in level order (the printer learns the
        temporaries' names as they come).
    """
    return {lev: [Block(printer, prefix, list(tg), list(ex))] for lev, (prefix, (tg, ex)) in enumerate(levels)}


def nonzeros(matrix, name, col_offset=0):
    """The nonzero entries of a matrix as assignments to a Fortran array.

    Parameters
    ----------
    matrix : sympy.Matrix, shape (m, n)
    name : str
        The array's name.
    col_offset : int, optional
        Added to each column index (a block of a wider array).

    Returns
    -------
    targets : list of str
        ``name(i, j)``, 1-based.
    exprs : list of sympy.Expr
        The entries, in the same (row-major) order.
    """
    tg, ex = [], []
    for i in range(matrix.rows):
        for j in range(matrix.cols):
            e = matrix[i, j]
            if e != 0:
                tg.append(f"{name}({i + 1}, {j + 1 + col_offset})")
                ex.append(e)
    return tg, ex


def declarations(names, indent="  ", kind="real(c_double)"):
    """Declarations of ``names``, eight to a statement.

    Parameters
    ----------
    names : sequence of str
    indent : str, optional
    kind : str, optional
        The type (``real(c_double)``, ``logical``, ``DOUBLE PRECISION``).

    Returns
    -------
    list of str
    """
    out = []
    for k in range(0, len(names), 8):
        out.append(f"{indent}{kind} :: " + ", ".join(names[k:k + 8]))
    return out


#: the spelling of the statements a routine's body needs: the engine's modules
#: (lower case, iso_c_binding kinds) and AUTO-07p's user files (upper case)
STYLES = {
    "c": {"real": "real(c_double)", "logical": "logical", "if": "if (ijac >= {}) then", "end": "end if"},
    "auto07p": {"real": "DOUBLE PRECISION", "logical": "LOGICAL", "if": "IF (IJAC >= {}) THEN",
                "end": "END IF"},
}


def block_declarations(blocks_by_level, indent="  ", style="c"):
    """The declarations of every temporary of the blocks, real then logical.

    Parameters
    ----------
    blocks_by_level : dict of int to list of Block
    indent : str, optional
    style : {'c', 'auto07p'}, optional
        See :data:`STYLES`.

    Returns
    -------
    list of str
    """
    temps, logicals = [], []
    for lev in (0, 1, 2):
        for b in blocks_by_level.get(lev, []):
            temps += b.temps
            logicals += b.logicals
    return (declarations(temps, indent, STYLES[style]["real"])
            + declarations(logicals, indent, STYLES[style]["logical"]))


def block_body(blocks_by_level, zero_fills, indent="  ", style="c"):
    """The statements of the blocks: level 0 always, level k under ``ijac >= k``.

    Parameters
    ----------
    blocks_by_level : dict of int to list of Block
        {0: [blocks], 1: [...], 2: [...]}.
    zero_fills : dict of int to list of str
        Arrays (or sections) set to zero before a level's assignments.
    indent : str, optional
    style : {'c', 'auto07p'}, optional
        See :data:`STYLES`.

    Returns
    -------
    list of str
        Wrapped to :data:`MAX_LINE`; a derivative level with nothing to do is left out.
    """
    words = STYLES[style]
    body = []
    for lev in (0, 1, 2):
        blocks = blocks_by_level.get(lev, [])
        fills = zero_fills.get(lev, [])
        inner = indent if lev == 0 else indent + "  "
        if lev > 0:
            if not any(b.lines for b in blocks) and not fills:
                continue
            body.append(indent + words["if"].format(lev))
        for z in fills:
            body.append(f"{inner}{z} = 0.0d0")
        for b in blocks:
            for ln in b.lines:
                body += wrap_line(ln, inner)
        if lev > 0:
            body.append(indent + words["end"])
    return body


def emit_routine(header, decl_lines, blocks_by_level, zero_fills, indent="  "):
    """A routine's lines after its ``subroutine`` statement: declarations, then the blocks.

    Parameters
    ----------
    header : sequence of str
        Lines put first.
    decl_lines : sequence of str
        The arguments' declarations (indented here).
    blocks_by_level : dict of int to list of Block
        See :func:`block_body`.
    zero_fills : dict of int to list of str
        See :func:`block_body`.
    indent : str, optional

    Returns
    -------
    list of str
    """
    return (list(header) + [indent + d for d in decl_lines] + block_declarations(blocks_by_level, indent)
            + block_body(blocks_by_level, zero_fills, indent))


def subroutine(name, args, decl_lines, blocks_by_level, zero_fills):
    """A whole ``bind(c)`` subroutine of a generated module.

    Parameters
    ----------
    name : str
        Its name, also its C name.
    args : str
        Its dummy arguments, comma separated.
    decl_lines, blocks_by_level, zero_fills
        See :func:`emit_routine`.

    Returns
    -------
    list of str
        Ending with a blank line.
    """
    return (sub_header(name, args) + emit_routine([], decl_lines, blocks_by_level, zero_fills, indent="    ")
            + [f"  end subroutine {name}", ""])


def routine_blocks(model, printer, jacobians, routine):
    """The blocks of a model's routine: its values, their state derivatives, their parameter ones.

    Parameters
    ----------
    model : Model
    printer : FortranPrinter
    jacobians : dict
        ``model.jacobians()``.
    routine : {'func', 'bcnd'}
        f(u) with df/du and df/dp, or the boundary conditions with their
        derivatives in u(0) and u(1) (one block) and in the parameters.

    Returns
    -------
    dict of int to list of Block
    """
    if routine == "func":
        levels = [("tf", ([f"f({i + 1})" for i in range(model.ndim)], model.f)),
                  ("tu", nonzeros(jacobians["dfdu"], "dfdu")), ("tp", nonzeros(jacobians["dfdp"], "dfdp"))]
    else:
        t0, e0 = nonzeros(jacobians["dbdu0"], "dbdu0")
        t1, e1 = nonzeros(jacobians["dbdu1"], "dbdu1")
        levels = [("tb", ([f"fb({i + 1})" for i in range(model.nbc)], model.bc)),
                  ("tv", (t0 + t1, e0 + e1)), ("tq", nonzeros(jacobians["dbdp"], "dbdp"))]
    return level_blocks(printer, levels)


def printer_for(model: Model, arrays, par="par", s=None):
    """A printer of the model's expressions that names its symbols as Fortran array entries.

    Parameters
    ----------
    model : Model
    arrays : dict of str to str
        Model attribute ('u', 'u0', 'u1', 'd', ...) -> the Fortran array its
        symbols are entries of.
    par : str, optional
        The parameter array.
    s : str, optional
        The Fortran name of the starting solution's variable ``model.s``.

    Returns
    -------
    FortranPrinter
    """
    names = {}
    for key, arr in arrays.items():
        for i, sym in enumerate(getattr(model, key)):
            names[sym] = f"{arr}({i + 1})"
    for slot, sym in model.par_symbols:
        names[sym] = f"{par}({slot})"
    if s is not None:
        names[model.s] = s
    return FortranPrinter(names)


def module_preamble(comments, module, iso_c_names, public):
    """Header comments (long ones wrapped) and the opening of a generated module up to ``contains``.

    Parameters
    ----------
    comments : sequence of str
        Comment lines (with their ``!``).
    module : str
        The module's name.
    iso_c_names : str
        The names imported from ``iso_c_binding``, comma separated.
    public : sequence of str
        The public routines.

    Returns
    -------
    list of str
    """
    lines = [ln if len(ln) <= MAX_LINE else _wrap_comment(ln) for ln in comments]
    return lines + [
        f"module {module}",
        f"  use iso_c_binding, only: {iso_c_names}",
        "  implicit none",
        "  private",
        # one statement per name: a list of long names would pass the line limit
        *(f"  public :: {name}" for name in public),
        "",
        "contains",
        "",
    ]


def generate_fortran(model: Model) -> str:
    """Source of the Fortran module ``problem_NAME`` implementing the model.

    Parameters
    ----------
    model : coathanger.symbolic.model.Model

    Returns
    -------
    str

    Raises
    ------
    TypeError
        Not a Model.
    ValueError
        A non-finite number in an expression.
    """
    if not isinstance(model, Model):
        raise TypeError(f"generate_fortran needs a Model, got {type(model).__name__}")
    if model.ndata:
        raise ValueError(f"model {model.name!r} has data ({', '.join(model.datanames)}): "
                         "its module comes from generate_fortran_dynamic")
    n = model.name
    J = model.jacobians()
    out = module_preamble([
        f"! generated by coathanger from model {n}; do not edit",
        *([f"! {model.doc}"] if model.doc else []),
        f"! ndim = {model.ndim}, nbc = {model.nbc}, nint = {model.nint}, npar = {model.npar}",
        "! states: " + ", ".join(f"u({i + 1}) = {v}" for i, v in enumerate(model.unames)),
        "! parameters: " + (", ".join(f"par({k}) = {v}" for k, v in model.parslots.items()) or "(none)"),
    ], f"problem_{n}", "c_int, c_double", [f"{n}_func", f"{n}_bcnd", f"{n}_icnd"])

    out += subroutine(f"{n}_func", "ndim, u, npar, par, ijac, f, dfdu, dfdp", [
        "integer(c_int), value :: ndim, npar, ijac",
        "real(c_double), intent(in) :: u(ndim), par(npar)",
        "real(c_double), intent(out) :: f(ndim), dfdu(ndim, ndim), dfdp(ndim, npar)",
    ], routine_blocks(model, printer_for(model, {"u": "u"}), J, "func"), {1: ["dfdu"], 2: ["dfdp"]})
    out += subroutine(f"{n}_bcnd", "ndim, u0, u1, npar, par, nbc, ijac, fb, dbdu0, dbdu1, dbdp", [
        "integer(c_int), value :: ndim, npar, nbc, ijac",
        "real(c_double), intent(in) :: u0(ndim), u1(ndim), par(npar)",
        "real(c_double), intent(out) :: fb(nbc), dbdu0(nbc, ndim), dbdu1(nbc, ndim), dbdp(nbc, npar)",
    ], routine_blocks(model, printer_for(model, {"u0": "u0", "u1": "u1"}), J, "bcnd"),
        {1: ["dbdu0", "dbdu1"], 2: ["dbdp"]})
    # With reference states (Model.uref) icnd gets 2 NDIM states: the last
    # accepted solution's follow the current ones.
    ic_printer = printer_for(model, {"u": "u"})
    if model.ic_reference:
        ic_printer = FortranPrinter({**ic_printer._names,
                                     **{sym: f"u({model.ndim + i + 1})" for i, sym in enumerate(model.uref)}})
    blocks = level_blocks(ic_printer, [
        ("ti", ([f"fi({i + 1})" for i in range(model.nint)], model.ic)),
        ("tw", nonzeros(J["didu"], "didu")), ("tr", nonzeros(J["didp"], "didp"))])
    out += subroutine(f"{n}_icnd", "ndim, u, npar, par, nint, ijac, fi, didu, didp", [
        "integer(c_int), value :: ndim, npar, nint, ijac",
        f"real(c_double), intent(in) :: u({'2 * ndim' if model.ic_reference else 'ndim'}), par(npar)",
        "real(c_double), intent(out) :: fi(nint), didu(nint, ndim), didp(nint, npar)",
    ], blocks, {1: ["didu"], 2: ["didp"]} if model.nint else {})
    out += [f"end module problem_{n}", ""]
    return "\n".join(out)


def sub_header(rname, args):
    line = f"  subroutine {rname}({args}) bind(c, name=\"{rname}\")"
    if len(line) <= MAX_LINE:
        return [line]
    bind = f"      bind(c, name=\"{rname}\")"
    head = f"  subroutine {rname}({args}) &"
    if len(head) <= MAX_LINE:
        return [head, bind]
    return [f"  subroutine {rname}( &", f"      {args}) &", bind]


def _wrap_comment(line, width=MAX_LINE):
    words = line[1:].split(" ")
    lines, cur = [], "!"
    for w in words:
        if not w:
            continue
        if len(cur) + 1 + len(w) > width and cur != "!":
            lines.append(cur)
            cur = "!  "
        cur = (cur + " " + w) if cur not in ("!",) else "! " + w
    lines.append(cur)
    return "\n".join(lines)
