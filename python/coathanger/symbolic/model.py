"""Symbolic problem declaration: the single source of truth of a problem.

A :class:`Model` holds a boundary value problem of AUTO's IPS=4 kind::

    u'(s) = f(u, par),   b(u(0), u(1), par) = 0,   int_0^1 q(u, par) ds = 0

as sympy expressions, together with names, parameter slots and defaults, a
starting solution and optional named measures.  The Fortran generator
(:mod:`coathanger.symbolic.fortran`) turns it into a module ``problem_NAME``;
the AUTO-07p emitter (:mod:`coathanger.symbolic.auto07p`) into an AUTO
equations file.

Symbols are created from the declared names, so they can be had before the
model exists (:func:`symbols_for`) or from the model itself::

    m = Model('bratu', unames=['u', 'v'], parnames=['lam'],
              f=lambda u, p: [u.v, -p.lam * sympy.exp(u.u)],
              bc=lambda u0, u1, p: [u0.u, u1.u],
              start=[0, 0], start_par={'lam': 0})
    m.u.u, m.u0.u, m.u1.u, m.p.lam, m.s      # the model's symbols
"""

from __future__ import annotations

import ast
import re
from collections.abc import Mapping, Sequence

import numpy as np
import sympy

__all__ = ["Model", "SymbolSet", "symbols_for", "reference_symbols", "S_NAME", "parse_expression",
           "ExpressionError"]

#: name of the independent variable of the starting solution
S_NAME = "s"

#: a Fortran identifier (letter, then letters, digits, underscores)
FORTRAN_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_MAX_NAME = 63
#: the longest affix the generated modules put around a model's name: the
#: linearisation's NAME_lin_vname (problem_NAME, NAME_func, linear_NAME are shorter)
_NAME_AFFIX = "_lin_vname"
#: a model name whose every generated Fortran name fits the 63 characters
MAX_MODEL_NAME = _MAX_NAME - len(_NAME_AFFIX)


def _state_symbol(name):
    return sympy.Symbol(name, real=True)


def _end_symbol(name, end):
    # "x(0)" / "x(1)": cannot collide with any declared (identifier) name
    return sympy.Symbol(f"{name}({end})", real=True)


def _ref_symbol(name):
    # "x(ref)": the last accepted solution's x, in integral conditions
    return sympy.Symbol(f"{name}(ref)", real=True)


def _par_symbol(name):
    return sympy.Symbol(name, real=True)


def _s_symbol():
    return sympy.Symbol(S_NAME, real=True)


#: Functions a string expression may call (the names a user writes -> sympy).
_STRING_FUNCTIONS = {
    name: getattr(sympy, name) for name in (
        "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
        "asinh", "acosh", "atanh", "exp", "log", "sqrt", "sign", "Abs", "Min", "Max")
}
_STRING_FUNCTIONS["abs"] = sympy.Abs
_STRING_CONSTANTS = {"pi": sympy.pi, "E": sympy.E}
_BINARY_OPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b,
               ast.Mult: lambda a, b: a * b, ast.Div: lambda a, b: a / b,
               ast.Pow: lambda a, b: a ** b}
_UNARY_OPS = {ast.UAdd: lambda a: +a, ast.USub: lambda a: -a}


class ExpressionError(ValueError):
    """A string expression that is not plain arithmetic of declared names."""


def parse_expression(text, names, ends=None):
    """A sympy expression from a string, without evaluating any Python.

    The string is parsed by :mod:`ast` and only numbers, the operators
    ``+ - * / **``, the names in ``names``, ``pi``, ``E`` and calls of the
    functions in ``_STRING_FUNCTIONS`` are accepted. sympy's ``sympify`` is not
    used on strings: it runs ``eval`` (``__import__('os')...`` would execute).

    Parameters
    ----------
    text : str
        The expression.
    names : dict {str: sympy.Symbol}
        The names it may use.
    ends : dict {str: (sympy.Symbol, sympy.Symbol)}, optional
        State name: (symbol at 0, symbol at 1); allows ``x(0)``, ``x(1)``,
        ``u0.x`` and ``u1.x`` in boundary conditions.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    ExpressionError
        Anything else (attribute access, subscripts, keywords, strings, complex
        literals, unknown names, a huge numeric power), naming it.
    """
    ends = ends or {}
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"{text!r} is not an expression: {exc.msg}") from None

    def fail(node, what):
        piece = ast.get_source_segment(text.strip(), node) or type(node).__name__
        raise ExpressionError(f"{text!r}: {what} {piece!r} is not allowed (only numbers, "
                              f"+ - * / **, declared names, pi, E and the functions "
                              f"{', '.join(sorted(_STRING_FUNCTIONS))})")

    def build(node):
        if isinstance(node, ast.Expression):
            return build(node.body)
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, (int, float, complex)):
                fail(node, "the literal")
            if isinstance(node.value, complex):
                raise ExpressionError(f"{text!r}: complex literal {node.value!r}: a model is real")
            return sympy.Integer(node.value) if isinstance(node.value, int) else sympy.Float(node.value)
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY_OPS:
            left, right = build(node.left), build(node.right)
            if isinstance(node.op, ast.Pow) and left.is_Number and right.is_Number \
                    and abs(right) > 1024:
                # 9**9**9 would be computed exactly (a hang, not an error)
                fail(node, "the numeric power")
            return _BINARY_OPS[type(node.op)](left, right)
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY_OPS:
            return _UNARY_OPS[type(node.op)](build(node.operand))
        if isinstance(node, ast.Name):
            if node.id in names:
                return names[node.id]
            if node.id in _STRING_CONSTANTS:
                return _STRING_CONSTANTS[node.id]
            if node.id in ends:
                raise ExpressionError(f"{text!r}: state {node.id!r} in a boundary condition: "
                                      f"write {node.id}(0) or {node.id}(1)")
            if node.id in ("I", "j", "J"):
                raise ExpressionError(f"{text!r}: {node.id} (the imaginary unit) is not allowed: a model is real")
            fail(node, "the undeclared name")
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                and node.value.id in ("u0", "u1") and node.attr in ends:
            return ends[node.attr][node.value.id == "u1"]
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            fname = node.func.id
            if fname in ends and len(node.args) == 1 and isinstance(node.args[0], ast.Constant) \
                    and node.args[0].value in (0, 1) and not isinstance(node.args[0].value, bool):
                return ends[fname][int(node.args[0].value)]
            if fname in _STRING_FUNCTIONS:
                return _STRING_FUNCTIONS[fname](*[build(a) for a in node.args])
            fail(node.func, "the function")
        fail(node, "the construct")

    try:
        return build(tree)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ExpressionError):
            raise
        raise ExpressionError(f"{text!r}: {exc}") from None


class SymbolSet(Sequence):
    """Ordered named symbols: ``ss.x``, ``ss['x']``, ``ss[0]``, ``a, b = ss``.

    Read-only; an unknown name raises AttributeError (KeyError by subscript)
    listing the known ones.

    Parameters
    ----------
    names : sequence of str
    symbols : sequence of sympy.Symbol
        One per name.
    """

    def __init__(self, names, symbols):
        object.__setattr__(self, "_names", tuple(names))
        object.__setattr__(self, "_symbols", tuple(symbols))
        object.__setattr__(self, "_byname", dict(zip(self._names, self._symbols)))

    @property
    def names(self):
        """The names, in order (tuple of str)."""
        return self._names

    def __getattr__(self, name):
        try:
            return self.__dict__["_byname"][name]
        except KeyError:
            raise AttributeError(
                f"no symbol named {name!r}; known: {', '.join(self.__dict__['_names'])}"
            ) from None

    def __setattr__(self, name, value):
        raise AttributeError("SymbolSet is read-only")

    def __getitem__(self, key):
        if isinstance(key, str):
            try:
                return self._byname[key]
            except KeyError:
                raise KeyError(f"no symbol named {key!r}; known: {', '.join(self._names)}") from None
        return self._symbols[key]

    def __len__(self):
        return len(self._symbols)

    def __iter__(self):
        return iter(self._symbols)

    def __contains__(self, item):
        return item in self._byname or item in self._symbols

    def __dir__(self):
        return list(self._names) + ["names"]

    def __repr__(self):
        return f"SymbolSet({', '.join(self._names)})"


def _normalise_parnames(model_name, parnames, npar):
    """Return (slot -> name dict, npar). parnames: list (slot i+1) or {slot: name}."""
    if parnames is None:
        parnames = []
    if isinstance(parnames, Mapping):
        slots = {}
        for k, v in parnames.items():
            try:
                k = int(k)
            except (TypeError, ValueError):
                raise ValueError(f"model {model_name!r}: parameter slot {k!r} is not an integer") from None
            if k < 1:
                raise ValueError(f"model {model_name!r}: parameter slot {k} for {v!r} must be >= 1 (PAR(i) is 1-based)")
            slots[k] = v
    elif isinstance(parnames, str):
        raise ValueError(f"model {model_name!r}: parnames must be a list or a dict, not a string")
    else:
        slots = {i + 1: n for i, n in enumerate(parnames)}
    used = max(slots) if slots else 0
    if npar is None:
        npar = used
    npar = int(npar)
    if npar < used:
        raise ValueError(f"model {model_name!r}: npar={npar} is smaller than the highest named slot PAR({used})")
    return dict(sorted(slots.items())), npar


def symbols_for(unames, parnames):
    """The symbols a model with these names uses.

    Parameters
    ----------
    unames : sequence of str
        State names.
    parnames : list of str or dict {slot: name}
        Parameter names (as :class:`Model` takes them).

    Returns
    -------
    u, u0, u1, p : SymbolSet
        The states, their values u(0) and u(1), the parameters.
    s : sympy.Symbol
        The independent variable of the starting solution.

    Raises
    ------
    ValueError
        A parameter slot that is not an integer >= 1.
    """
    unames = list(unames)
    slots, _ = _normalise_parnames("?", parnames, None)
    pnames = list(slots.values())
    return (
        SymbolSet(unames, [_state_symbol(n) for n in unames]),
        SymbolSet(unames, [_end_symbol(n, 0) for n in unames]),
        SymbolSet(unames, [_end_symbol(n, 1) for n in unames]),
        SymbolSet(pnames, [_par_symbol(n) for n in pnames]),
        _s_symbol(),
    )


def reference_symbols(unames):
    """The symbols of the last accepted solution's states, for integral
    conditions that pick one solution of a family against it (as the phase
    condition of periodic orbits picks the phase).

    Parameters
    ----------
    unames : sequence of str
        State names.

    Returns
    -------
    SymbolSet
        ``NAME(ref)`` for each state (a model's ``uref``).
    """
    unames = list(unames)
    return SymbolSet(unames, [_ref_symbol(n) for n in unames])


class Model:
    """A boundary value problem declared symbolically.

    Parameters
    ----------
    name : str
        Problem name (a Fortran identifier): the generated module is
        ``problem_NAME`` with routines ``NAME_func``, ``NAME_bcnd``, ``NAME_icnd``.
    unames : list of str
        State names, in the order of u(1), u(2), ...
    parnames : list of str or dict {slot: name}
        Parameter names; a list maps item i to PAR(i+1), a dict names slots
        explicitly (gaps allowed).
    f : list of expressions, or callable ``f(u, p)`` returning one
        Right-hand side of u' = f(u, par) (autonomous: no s). Expressions may
        be sympy expressions or strings (:func:`parse_expression`).
    bc : list, or callable ``bc(u0, u1, p)``
        Boundary conditions b(u(0), u(1), par) = 0.
    ic : list, or callable ``ic(u, p)``
        Integrands q(u, par) of the integral conditions int_0^1 q ds = 0.
    start : list of expressions in s (and parameters), or callable
        ``start(s, p)`` returning such a list, or a numeric callable
        ``start(s, par)`` taking a numpy array s (n,) and the parameter vector
        (npar,) and returning an (n, ndim) array (detected by calling it once;
        or say ``numeric_start=True``).
    defaults : dict {name: value} or sequence (by slot)
        Parameter defaults (unlisted slots are 0).
    start_par : dict {name: value}
        Parameter values of the starting solution (override ``defaults``).
    npar : int
        Number of parameter slots (>= highest named slot); reserves slots.
    measures : dict {name: callable(solution) -> float}
        Named functionals of a solution (anything with ``t``, ``u``, ``par``).
    doc : str
        One-line description, written into generated files.
    numeric_start : bool, optional
        Whether ``start`` is numeric (default: detected).
    datanames : list of str
        Names of data components: values given at each collocation point
        (and at the two ends) that f, bc and update may use but Newton does
        not solve for, such as the previous time step's state. With data, f
        is ``f(u, p, d)``, bc is ``bc(u0, u1, p, d0, d1)`` (``d0``, ``d1``
        the data at s = 0 and 1) and the Fortran comes from
        :func:`coathanger.symbolic.fortran_dynamic.generate_fortran_dynamic`.
    update : list, or callable ``update(u, p, d)``
        With data: the data after a solve, one expression per data component
        in the solved state, the data and the parameters (the next time
        step's data).

    Attributes
    ----------
    u, u0, u1, p : SymbolSet
        The model's symbols (states, their end values, parameters).
    s : sympy.Symbol
        The independent variable of the starting solution.
    f, bc, ic : tuple of sympy.Expr
        Lengths ndim, nbc, nint.
    defaults : ndarray, shape (npar,)

    Raises
    ------
    ValueError
        A name that is not a Fortran identifier, duplicated (case-blind) or
        reserved, an expression with undeclared or complex symbols, not finite,
        or of the wrong length; the message names the model and the item.
    """

    def __init__(self, name, unames, parnames=(), f=None, bc=(), ic=(), start=None,
                 defaults=None, start_par=None, npar=None, measures=None, doc="",
                 numeric_start=None, datanames=(), update=None):
        self.name = name
        if not isinstance(name, str) or not FORTRAN_NAME.match(name):
            raise ValueError(f"model name {name!r} is not a valid Fortran identifier "
                             "(letter first, then letters, digits or _)")
        if len(name) > MAX_MODEL_NAME:
            raise ValueError(f"model name {name!r} is too long: {len(name)} characters, at most "
                             f"{MAX_MODEL_NAME} (the generated Fortran name {name}{_NAME_AFFIX} "
                             f"must fit in {_MAX_NAME})")
        if isinstance(unames, str):
            raise ValueError(f"model {name!r}: unames must be a list of names, not a string")
        self.unames = tuple(unames)
        if isinstance(datanames, str):
            raise ValueError(f"model {name!r}: datanames must be a list of names, not a string")
        self.datanames = tuple(datanames)
        self.parslots, self.npar = _normalise_parnames(name, parnames, npar)
        self.doc = doc
        self._check_names()

        self.u, self.u0, self.u1, self.p, self.s = symbols_for(self.unames, self.parslots)
        self.d, self.d0, self.d1 = symbols_for(self.datanames, ())[:3]
        self.uref = reference_symbols(self.unames)
        # name -> canonical symbol, for expressions built from user-made symbols
        self._canon = {}
        for ss in (self.u, self.u0, self.u1, self.p, self.d, self.d0, self.d1, self.uref):
            for sym in ss:
                self._canon[sym.name] = sym
        self._canon[self.s.name] = self.s

        self.defaults = self._par_values(defaults, "defaults", base=np.zeros(self.npar))
        self.start_par = dict(start_par or {})
        self._par_values(self.start_par, "start_par", base=self.defaults.copy())  # validate names

        data = (self.d,) if self.datanames else ()
        ends = (self.d0, self.d1) if self.datanames else ()
        self.f = self._exprs(f, "f", (self.u, self.p) + data,
                             allowed=set(self.u) | set(self.p) | set(self.d))
        self.bc = self._exprs(bc, "bc", (self.u0, self.u1, self.p) + ends,
                              allowed=set(self.u0) | set(self.u1) | set(self.p) | set(self.d0) | set(self.d1))
        if update is not None and not self.datanames:
            raise ValueError(f"model {name!r}: update needs declared datanames")
        self.update = self._exprs(update, "update", (self.u, self.p, self.d),
                                  allowed=set(self.u) | set(self.p) | set(self.d))
        if self.datanames and len(self.update) != self.ndata:
            raise ValueError(f"model {name!r}: update has {len(self.update)} components but there are "
                             f"{self.ndata} data ({', '.join(self.datanames)})")
        self.ic = self._exprs(ic, "ic", (self.u, self.p), allowed=set(self.u) | set(self.p) | set(self.uref))
        #: the integral conditions use the last solution (``uref``): the engine
        #: gives it for periodic orbits (IPS=2) with conditions of their own
        self.ic_reference = any(e.free_symbols & set(self.uref) for e in self.ic)
        if len(self.f) != self.ndim:
            raise ValueError(f"model {name!r}: f has {len(self.f)} components but there are "
                             f"{self.ndim} states ({', '.join(self.unames)})")

        if numeric_start is None:
            numeric_start = self._looks_numeric(start)
        self.numeric_start = bool(numeric_start)
        if start is None:
            self.start = None
        elif self.numeric_start:
            if not callable(start):
                raise ValueError(f"model {name!r}: numeric_start=True needs a callable start(s, par)")
            self.start = start
        else:
            self.start = self._exprs(start, "start", (self.s, self.p),
                                     allowed={self.s} | set(self.p))
            if len(self.start) != self.ndim:
                raise ValueError(f"model {name!r}: start has {len(self.start)} components, "
                                 f"expected {self.ndim}")

        self.measures = dict(measures or {})
        for k, v in self.measures.items():
            if not isinstance(k, str) or not callable(v):
                raise ValueError(f"model {name!r}: measure {k!r} must be a name mapped to a callable")
        self._cache = {}

    def _looks_numeric(self, start):
        """A callable start that maps a numpy s array to an (n, ndim) array is numeric."""
        if start is None or not callable(start) or isinstance(start, sympy.Basic):
            return False
        try:
            out = start(np.linspace(0.0, 1.0, 3), self.start_par_vector())
        except Exception:
            return False
        return isinstance(out, np.ndarray) and out.shape == (3, self.ndim) and out.dtype.kind in "fi"

    # ------------------------------------------------------------------ checks
    def _check_names(self):
        seen = {}
        items = ([("state", n) for n in self.unames] + [("data", n) for n in self.datanames]
                 + [("parameter", n) for n in self.parslots.values()])
        if not self.unames:
            raise ValueError(f"model {self.name!r}: no states declared")
        for kind, n in items:
            if not isinstance(n, str) or not FORTRAN_NAME.match(n) or len(n) > _MAX_NAME:
                raise ValueError(f"model {self.name!r}: {kind} name {n!r} is not a valid Fortran identifier")
            if n == S_NAME:
                raise ValueError(f"model {self.name!r}: {kind} name {n!r} is reserved for the "
                                 "independent variable s")
            key = n.lower()
            if key in seen:
                raise ValueError(f"model {self.name!r}: name {n!r} ({kind}) duplicates {seen[key][1]!r} "
                                 f"({seen[key][0]}); names are compared case-insensitively")
            seen[key] = (kind, n)

    def _par_values(self, values, what, base):
        out = np.array(base, dtype=float)
        if values is None:
            return out
        def real(k, v):
            try:
                return float(v)
            except (TypeError, ValueError):
                raise ValueError(f"model {self.name!r}: {what}: {k} = {v!r} is not a real number") from None
        if isinstance(values, Mapping):
            for k, v in values.items():
                out[self.par_index(k, what) - 1] = real(k, v)
        else:
            values = list(values)
            if len(values) > self.npar:
                raise ValueError(f"model {self.name!r}: {what} has {len(values)} values for {self.npar} slots")
            out[: len(values)] = [real(f"PAR({i + 1})", v) for i, v in enumerate(values)]
        return out

    def _exprs(self, spec, what, args, allowed):
        if spec is None:
            spec = []
        if callable(spec) and not isinstance(spec, sympy.Basic):
            spec = spec(*args)
        if isinstance(spec, (sympy.MatrixBase,)):
            spec = list(spec)
        if isinstance(spec, (sympy.Basic, int, float)):
            spec = [spec]
        out = []
        for i, e in enumerate(spec):
            try:
                if isinstance(e, str):
                    e = parse_expression(e, self._string_names(what), self._string_ends(what))
                else:
                    # strict: no fallback to parsing str(e), which evaluates code
                    e = sympy.sympify(e, strict=True)
            except ExpressionError as exc:
                raise ValueError(f"model {self.name!r}: {what}[{i}]: {exc}") from None
            except (sympy.SympifyError, TypeError) as exc:
                raise ValueError(f"model {self.name!r}: {what}[{i}] is not a sympy expression: {e!r}") from exc
            if not isinstance(e, sympy.Expr):
                raise ValueError(f"model {self.name!r}: {what}[{i}] = {e!r} is not a scalar expression")
            # user-made symbols with a declared name -> the model's symbol
            repl = {}
            for sym in e.free_symbols:
                canon = self._canon.get(sym.name)
                if canon is not None and canon is not sym and canon != sym:
                    repl[sym] = canon
            if repl:
                e = e.xreplace(repl)
            bad = [sym for sym in e.free_symbols if sym not in allowed]
            if bad:
                names = ", ".join(sorted(str(b) for b in bad))
                hint = {
                    "f": "states, data and parameters",
                    "update": "states, data and parameters",
                    "ic": "states, their last solution uref.NAME and parameters",
                    "bc": "u0.NAME / u1.NAME end values (of states and data) and parameters",
                    "start": "s and parameters",
                }[what]
                raise ValueError(f"model {self.name!r}: {what}[{i}] = {e} uses undeclared symbol(s) {names}; "
                                 f"allowed here: {hint}")
            if e.has(sympy.I):
                raise ValueError(f"model {self.name!r}: {what}[{i}] = {e} is complex (contains I); "
                                 "the generated code is real and would drop the imaginary part")
            if e.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
                raise ValueError(f"model {self.name!r}: {what}[{i}] = {e} is not finite")
            if e.atoms(sympy.Derivative, sympy.Integral):
                raise ValueError(f"model {self.name!r}: {what}[{i}] contains unevaluated derivatives/integrals")
            out.append(e)
        return tuple(out)

    def _string_names(self, what):
        """{name: symbol} a string expression of ``what`` may use."""
        names = {sym.name: sym for sym in self.p}
        if what in ("f", "ic", "update"):
            names.update((sym.name, sym) for sym in self.u)
        if what in ("f", "update"):
            names.update((sym.name, sym) for sym in self.d)
        elif what == "start":
            names[self.s.name] = self.s
        return names

    def _string_ends(self, what):
        """{state name: (u(0) symbol, u(1) symbol)} for boundary conditions."""
        if what != "bc":
            return {}
        return {n: (a, b) for n, a, b in zip(self.unames + self.datanames, tuple(self.u0) + tuple(self.d0),
                                             tuple(self.u1) + tuple(self.d1))}

    # ------------------------------------------------------------- dimensions
    @property
    def ndim(self):
        """Number of states."""
        return len(self.unames)

    @property
    def ndata(self):
        """Number of data components."""
        return len(self.datanames)

    @property
    def nbc(self):
        """Number of boundary conditions."""
        return len(self.bc)

    @property
    def nint(self):
        """Number of integral conditions."""
        return len(self.ic)

    @property
    def parnames(self):
        """{slot: name}, slots 1-based (AUTO's ``parnames``)."""
        return dict(self.parslots)

    @property
    def unames_dict(self):
        """{index: name}, 1-based (AUTO's ``unames``)."""
        return {i + 1: n for i, n in enumerate(self.unames)}

    def par_index(self, name, what="parameter"):
        """1-based slot of a parameter given by name (or slot number).

        Parameters
        ----------
        name : str or int
        what : str, optional
            What is asked for, for the message.

        Returns
        -------
        int

        Raises
        ------
        ValueError
            An unknown name or a slot outside 1..npar.
        """
        if isinstance(name, (int, np.integer)):
            if not 1 <= int(name) <= self.npar:
                raise ValueError(f"model {self.name!r}: {what}: slot {name} outside 1..{self.npar}")
            return int(name)
        for k, v in self.parslots.items():
            if v == name:
                return k
        raise ValueError(f"model {self.name!r}: {what}: unknown parameter {name!r}; "
                         f"known: {', '.join(self.parslots.values())}")

    def state_index(self, name):
        """1-based index of a state given by name.

        Parameters
        ----------
        name : str

        Returns
        -------
        int

        Raises
        ------
        ValueError
            An unknown state.
        """
        try:
            return self.unames.index(name) + 1
        except ValueError:
            raise ValueError(f"model {self.name!r}: unknown state {name!r}; known: {', '.join(self.unames)}") from None

    def par_symbol(self, slot):
        """Symbol of PAR(slot).

        Parameters
        ----------
        slot : int
            1-based, a named slot.

        Returns
        -------
        sympy.Symbol

        Raises
        ------
        ValueError
            The slot has no name.
        """
        if slot not in self.parslots:
            raise ValueError(f"model {self.name!r}: PAR({slot}) has no name")
        return self.p[self.parslots[slot]]

    @property
    def par_symbols(self):
        """[(slot, symbol)] of the named parameters."""
        return [(k, self.p[v]) for k, v in self.parslots.items()]

    # ----------------------------------------------------------- parameters
    def par_vector(self, values=None, **kw):
        """Parameter vector: the defaults updated by ``values`` and keywords.

        Parameters
        ----------
        values : dict or sequence, optional
            By name, or by slot.
        **kw
            By name.

        Returns
        -------
        ndarray, shape (npar,)

        Raises
        ------
        ValueError
            An unknown name or a value that is not a real number.
        """
        out = self.defaults.copy()
        if values is not None:
            out = self._par_values(values, "par", base=out)
        if kw:
            out = self._par_values(kw, "par", base=out)
        return out

    def start_par_vector(self, values=None, **kw):
        """Parameter vector of the starting solution (defaults, start_par, then overrides).

        Parameters
        ----------
        values : dict or sequence, optional
            By name, or by slot.
        **kw
            By name.

        Returns
        -------
        ndarray, shape (npar,)
        """
        out = self._par_values(self.start_par, "start_par", base=self.defaults.copy())
        if values is not None:
            out = self._par_values(values, "par", base=out)
        if kw:
            out = self._par_values(kw, "par", base=out)
        return out

    # ------------------------------------------------------------ derivatives
    def jacobians(self):
        """The derivatives of f, b and q, symbolically (computed once).

        Returns
        -------
        dict of sympy.Matrix
            ``dfdu`` (ndim, ndim), ``dfdp`` (ndim, npar), ``dbdu0``, ``dbdu1``
            (nbc, ndim), ``dbdp`` (nbc, npar), ``didu`` (nint, ndim), ``didp``
            (nint, npar); unnamed parameter slots give zero columns.
        """
        if "jac" not in self._cache:
            u, u0, u1 = list(self.u), list(self.u0), list(self.u1)
            pcols = [self.p[self.parslots[k]] if k in self.parslots else None for k in range(1, self.npar + 1)]

            def jac(exprs, syms):
                return sympy.Matrix(len(exprs), len(syms),
                                    lambda i, j: sympy.S.Zero if syms[j] is None else sympy.diff(exprs[i], syms[j]))

            f, b, q = list(self.f), list(self.bc), list(self.ic)
            self._cache["jac"] = {
                "dfdu": jac(f, u), "dfdp": jac(f, pcols),
                "dbdu0": jac(b, u0), "dbdu1": jac(b, u1), "dbdp": jac(b, pcols),
                "didu": jac(q, u), "didp": jac(q, pcols),
            }
        return self._cache["jac"]

    def multilinear_forms(self):
        """Numeric second and third derivatives of f in u, as multilinear forms.

        Built with sympy once per model (directional derivatives of the
        Jacobian, not the full tensors) and lambdified.

        Returns
        -------
        B : callable
            ``B(u, par, x, y)``, shape (ndim,) complex: sum_jk d2f/du_j du_k x_j y_k
            at the state u (ndim,) and the parameters par (npar,); x, y (ndim,)
            may be complex.
        C : callable
            ``C(u, par, x, y, z)``, shape (ndim,) complex: sum_jkl d3f/du_j du_k
            du_l x_j y_k z_l.
        """
        if "multilinear" not in self._cache:
            n = self.ndim
            u = sympy.Matrix(list(self.u))
            x, y, z = (sympy.Matrix(sympy.symbols(f"{c}_0:{n}", seq=True)) for c in "xyz")
            bxy = (self.jacobians()["dfdu"] * x).jacobian(u) * y
            cxyz = bxy.jacobian(u) * z
            L = self._lambdified()
            args = list(self.u) + L.pars
            prepl = L.prepl
            b = sympy.lambdify(args + list(x) + list(y), list(bxy.xreplace(prepl)), modules="numpy",
                               dummify=True)
            c = sympy.lambdify(args + list(x) + list(y) + list(z), list(cxyz.xreplace(prepl)),
                               modules="numpy", dummify=True)

            def vec(vals):
                return np.array([complex(v) for v in vals])

            def form_b(uu, par, xx, yy):
                return vec(b(*uu, *self._par_arg(par), *xx, *yy))

            def form_c(uu, par, xx, yy, zz):
                return vec(c(*uu, *self._par_arg(par), *xx, *yy, *zz))

            self._cache["multilinear"] = (form_b, form_c)
        return self._cache["multilinear"]

    # --------------------------------------------------- numeric evaluation
    def _lambdified(self):
        """Numeric versions of the expressions, each built on first use
        (differentiating and lambdifying everything up front costs ~1 s on the rod)."""
        if "lam" not in self._cache:
            self._cache["lam"] = _LazyLambdas(self)
        return self._cache["lam"]

    def _par_arg(self, par):
        par = self.par_vector() if par is None else np.asarray(par, dtype=float)
        if par.shape != (self.npar,):
            raise ValueError(f"model {self.name!r}: parameter vector has shape {par.shape}, expected ({self.npar},)")
        return list(par)

    @staticmethod
    def _arr(vals, shape):
        return np.array([float(v) for v in vals], dtype=float).reshape(shape)

    def eval_f(self, u, par=None, ijac=0):
        """numpy evaluation (sympy.lambdify) of f and its derivatives.

        Parameters
        ----------
        u : array_like, shape (ndim,)
        par : array_like, shape (npar,), optional
            Parameter vector (default :meth:`par_vector`).
        ijac : {0, 1, 2}, optional
            0: the values; 1: and the state derivatives; 2: and the parameter
            derivatives.

        Returns
        -------
        f : ndarray, shape (ndim,)
            Alone for ijac = 0; else a tuple with dfdu (ndim, ndim) and, for
            ijac = 2, dfdp (ndim, npar).
        """
        L, n = self._lambdified(), self.ndim
        args = list(np.asarray(u, dtype=float)) + self._par_arg(par)
        out = [self._arr(L["f"](*args), (n,))]
        if ijac >= 1:
            out.append(self._arr(L["dfdu"](*args), (n, n)))
        if ijac >= 2:
            out.append(self._arr(L["dfdp"](*args), (n, self.npar)))
        return out[0] if ijac == 0 else tuple(out)

    def eval_bc(self, u0, u1, par=None, ijac=0):
        """numpy evaluation of b and its derivatives.

        Parameters
        ----------
        u0, u1 : array_like, shape (ndim,)
        par : array_like, shape (npar,), optional
            Parameter vector (default :meth:`par_vector`).
        ijac : {0, 1, 2}, optional
            0: the values; 1: and the state derivatives; 2: and the parameter
            derivatives.

        Returns
        -------
        b : ndarray, shape (nbc,)
            Alone for ijac = 0; else a tuple with dbdu0, dbdu1 (nbc, ndim) and,
            for ijac = 2, dbdp (nbc, npar).
        """
        L, n, m = self._lambdified(), self.ndim, self.nbc
        args = list(np.asarray(u0, dtype=float)) + list(np.asarray(u1, dtype=float)) + self._par_arg(par)
        out = [self._arr(L["bc"](*args), (m,))]
        if ijac >= 1:
            out += [self._arr(L["dbdu0"](*args), (m, n)), self._arr(L["dbdu1"](*args), (m, n))]
        if ijac >= 2:
            out.append(self._arr(L["dbdp"](*args), (m, self.npar)))
        return out[0] if ijac == 0 else tuple(out)

    def eval_ic(self, u, par=None, ijac=0):
        """numpy evaluation of q and its derivatives.

        Parameters
        ----------
        u : array_like, shape (ndim,)
        par : array_like, shape (npar,), optional
            Parameter vector (default :meth:`par_vector`).
        ijac : {0, 1, 2}, optional
            0: the values; 1: and the state derivatives; 2: and the parameter
            derivatives.

        Returns
        -------
        q : ndarray, shape (nint,)
            Alone for ijac = 0; else a tuple with didu (nint, ndim) and, for
            ijac = 2, didp (nint, npar).
        """
        if self.ic_reference:
            raise ValueError(f"model {self.name!r}: its integral conditions take the last solution "
                             "(uref) as well; they are evaluated by the engine only")
        L, n, m = self._lambdified(), self.ndim, self.nint
        args = list(np.asarray(u, dtype=float)) + self._par_arg(par)
        out = [self._arr(L["ic"](*args), (m,))]
        if ijac >= 1:
            out.append(self._arr(L["didu"](*args), (m, n)))
        if ijac >= 2:
            out.append(self._arr(L["didp"](*args), (m, self.npar)))
        return out[0] if ijac == 0 else tuple(out)

    def starting_solution(self, s, par=None, **kw):
        """The starting solution at the points s.

        Parameters
        ----------
        s : array_like, shape (m,)
            Points in [0, 1].
        par : dict or sequence, optional
            Overrides of the starting parameters.
        **kw
            Overrides by name (e.g. ``T=2``).

        Returns
        -------
        u : ndarray, shape (m, ndim)
        par : ndarray, shape (npar,)

        Raises
        ------
        ValueError
            No starting solution declared, or one of the wrong shape.
        """
        if self.start is None:
            raise ValueError(f"model {self.name!r} declares no starting solution")
        s = np.atleast_1d(np.asarray(s, dtype=float))
        pv = self.start_par_vector(par, **kw)
        if self.numeric_start:
            u = np.asarray(self.start(s, pv.copy()), dtype=float)
        else:
            vals = self._lambdified()["start"](s, *pv)
            u = np.column_stack([np.broadcast_to(np.asarray(v, dtype=float), s.shape) for v in vals])
        if u.shape != (s.size, self.ndim):
            raise ValueError(f"model {self.name!r}: starting solution has shape {u.shape}, "
                             f"expected ({s.size}, {self.ndim})")
        return u, pv

    def measure(self, name, solution):
        """Evaluate the named measure on a solution.

        Parameters
        ----------
        name : str
        solution : object
            Anything with ``t``, ``u``, ``par`` (e.g. a :class:`~coathanger.results.Solution`).

        Returns
        -------
        float

        Raises
        ------
        ValueError
            An unknown measure.
        """
        try:
            fn = self.measures[name]
        except KeyError:
            raise ValueError(f"model {self.name!r}: unknown measure {name!r}; "
                             f"known: {', '.join(self.measures) or '(none)'}") from None
        return fn(solution)

    def __repr__(self):
        return (f"Model({self.name!r}, ndim={self.ndim}, nbc={self.nbc}, nint={self.nint}, "
                f"npar={self.npar})")


class _LazyLambdas(dict):
    """name -> lambdified function of a Model, made when first asked for."""

    _ARGS = {"f": "u", "dfdu": "u", "dfdp": "u", "ic": "u", "didu": "u", "didp": "u",
             "bc": "b", "dbdu0": "b", "dbdu1": "b", "dbdp": "b", "start": "s"}

    def __init__(self, model):
        super().__init__()
        self._m = model
        self.pars = [sympy.Symbol(f"PAR_{k}_", real=True) for k in range(1, model.npar + 1)]
        self.prepl = {model.p[v]: self.pars[k - 1] for k, v in model.parslots.items()}

    def __missing__(self, key):
        m = self._m
        if key not in self._ARGS:
            raise KeyError(key)
        if m.ndata and key != "start":
            raise ValueError(f"model {m.name!r} has data ({', '.join(m.datanames)}): its expressions "
                             "are evaluated by the compiled time step, not by eval_f/eval_bc/eval_ic")
        if key == "start":
            if m.start is None or m.numeric_start:
                self[key] = None
                return None
            args, exprs = [m.s], list(m.start)
        else:
            kind = self._ARGS[key]
            args = list(m.u) if kind == "u" else list(m.u0) + list(m.u1)
            base = {"f": m.f, "bc": m.bc, "ic": m.ic}
            exprs = list(base[key]) if key in base else list(m.jacobians()[key])
        exprs = [sympy.sympify(e).xreplace(self.prepl) for e in exprs]
        fn = sympy.lambdify(args + self.pars, exprs, modules="numpy", dummify=True)
        self[key] = fn
        return fn
