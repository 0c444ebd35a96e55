"""Count the public names of coathanger with and without a numpydoc docstring.

A public name is a module-level function or class, or a method of a public
class, whose name does not start with an underscore, defined in a module whose
path has no component starting with an underscore (``__init__.py`` counts as
its package). The source is read with ``ast`` (nothing is imported).

A docstring counts as numpydoc when it exists and, for a function, has a
``Parameters`` section if the function takes arguments (beyond ``self`` /
``cls``) and a ``Returns`` or ``Yields`` section if it returns or yields a
value; for a class, has a ``Parameters`` or ``Attributes`` section if its
``__init__`` takes arguments or it declares annotated fields (a dataclass or
NamedTuple). Properties need a docstring only.

Usage: ``python tools/docstring_census.py [-v] [-m] [-i] [-p] [paths...]``
(default: the package):

- ``-v`` lists the names that do not count and why (no docstring, no
  Parameters, no Returns, no Attributes);
- ``-m`` prints one line per module: its counts and the names that do not
  count; ``-i`` only the modules with such names;
- ``-p`` lists the functions whose Parameters section leaves out an argument
  or names one they do not take (tests/test_docstrings.py requires none).

Paths outside the package (tools/, benchmarks/) are named relative to the
repository.
"""

import ast
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent / "python" / "coathanger"


def _section(doc, *names):
    return any(re.search(rf"^\s*{n}\s*\n\s*-{{3,}}\s*$", doc, re.M) for n in names)


def _arguments(fn):
    a = fn.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
    if names and names[0] in ("self", "cls"):
        names = names[1:]
    return names or a.vararg or a.kwarg


def _nested_nodes(fn):
    """Nodes of fn's own body, not of functions defined inside it."""
    stack = list(fn.body)
    while stack:
        node = stack.pop()
        yield node
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        stack.extend(ast.iter_child_nodes(node))


def _returns(fn):
    for node in _nested_nodes(fn):
        if isinstance(node, ast.Return) and node.value is not None:
            if not (isinstance(node.value, ast.Constant) and node.value.value is None):
                return True
        if isinstance(node, (ast.Yield, ast.YieldFrom)):
            return True
    return False


def _is_property(fn):
    return any(isinstance(d, ast.Name) and d.id in ("property", "cached_property")
               or isinstance(d, ast.Attribute) and d.attr in ("setter", "cached_property")
               for d in fn.decorator_list)


def documented_parameters(doc):
    """The names a docstring's Parameters section documents.

    Parameters
    ----------
    doc : str
        The docstring (as ``ast.get_docstring`` gives it: dedented).

    Returns
    -------
    set of str
        The names, stars stripped ('a, b : int' gives 'a' and 'b').
    """
    m = re.search(r"^Parameters\s*\n-{3,}\s*\n(.*?)(?=^\S[^\n]*\n-{3,}[ \t]*$|\Z)", doc, re.M | re.S)
    if not m:
        return set()
    names = set()
    for line in m.group(1).splitlines():
        if line and not line[0].isspace():
            head = line.split(" : ")[0]
            names.update(n.strip().lstrip("*") for n in head.split(",") if n.strip())
    return names


def parameter_mismatch(fn, method=False):
    """The arguments a function's Parameters section leaves out and the names it has in excess.

    Parameters
    ----------
    fn : ast.FunctionDef or ast.AsyncFunctionDef
        The function.
    method : bool, optional
        Whether it is a method (its first argument, self or cls, is not
        documented).

    Returns
    -------
    str
        '' when they agree (or there is no Parameters section), else e.g.
        'undocumented: x; not arguments: y'.
    """
    doc = ast.get_docstring(fn)
    if not doc or not _section(doc, "Parameters"):
        return ""
    a = fn.args
    args = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
    if method and args and args[0] in ("self", "cls"):
        args = args[1:]
    args += [x.arg for x in (a.vararg, a.kwarg) if x is not None]
    have = documented_parameters(doc)
    out = []
    missing = [x for x in args if x not in have]
    extra = sorted(have - set(args))
    if missing:
        out.append("undocumented: " + ", ".join(missing))
    if extra:
        out.append("not arguments: " + ", ".join(extra))
    return "; ".join(out)


def function_problem(fn):
    """What a function's docstring lacks.

    Parameters
    ----------
    fn : ast.FunctionDef or ast.AsyncFunctionDef
        The function.

    Returns
    -------
    str
        '' when it counts, else 'no docstring' or 'no Parameters, Returns'
        (what is missing).
    """
    doc = ast.get_docstring(fn)
    if not doc:
        return "no docstring"
    if _is_property(fn):
        return ""
    missing = []
    if _arguments(fn) and not _section(doc, "Parameters"):
        missing.append("Parameters")
    if _returns(fn) and not _section(doc, "Returns", "Yields"):
        missing.append("Returns")
    return "no " + ", ".join(missing) if missing else ""


def class_problem(cls):
    """What a class's docstring lacks.

    Parameters
    ----------
    cls : ast.ClassDef
        The class.

    Returns
    -------
    str
        '' when it counts, else 'no docstring' or 'no Parameters/Attributes'.
    """
    doc = ast.get_docstring(cls)
    if not doc:
        return "no docstring"
    init = next((n for n in cls.body if isinstance(n, ast.FunctionDef) and n.name == "__init__"), None)
    fields = any(isinstance(n, ast.AnnAssign) for n in cls.body)
    if ((init is not None and _arguments(init)) or fields) and not _section(doc, "Parameters", "Attributes"):
        return "no Parameters/Attributes"
    return ""


def function_ok(fn):
    """Whether a function's docstring counts as numpydoc.

    Parameters
    ----------
    fn : ast.FunctionDef or ast.AsyncFunctionDef
        The function.

    Returns
    -------
    bool
        True when :func:`function_problem` finds nothing missing.
    """
    return not function_problem(fn)


def class_ok(cls):
    """Whether a class's docstring counts as numpydoc.

    Parameters
    ----------
    cls : ast.ClassDef
        The class.

    Returns
    -------
    bool
        True when :func:`class_problem` finds nothing missing.
    """
    return not class_problem(cls)


def _relative(path):
    """``path`` relative to python/ (the package), else to the repository (tools/, benchmarks/)."""
    for base in (ROOT.parent, ROOT.parent.parent):
        try:
            return path.relative_to(base)
        except ValueError:
            continue
    return Path(path.name)


def module_name(path):
    """The dotted module name of a source file.

    Parameters
    ----------
    path : pathlib.Path
        The file (absolute).

    Returns
    -------
    str
        e.g. 'coathanger.results', 'coathanger.rod' for its ``__init__.py``,
        'tools.docstring_census'.
    """
    rel = _relative(path)
    module = ".".join(rel.with_suffix("").parts)
    return module[: -len(".__init__")] if module.endswith(".__init__") else module


def census(path):
    """The public names of one file and whether each counts.

    Parameters
    ----------
    path : pathlib.Path
        The source file (read with ``ast``; nothing is imported).

    Yields
    ------
    tuple
        (qualified name, kind: 'function', 'class' or 'method', problem: ''
        when the name counts, else what it lacks, has a docstring: bool).
    """
    module = module_name(path)
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not node.name.startswith("_"):
            yield f"{module}.{node.name}", "function", function_problem(node), bool(ast.get_docstring(node))
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            yield f"{module}.{node.name}", "class", class_problem(node), bool(ast.get_docstring(node))
            for m in node.body:
                if isinstance(m, (ast.FunctionDef, ast.AsyncFunctionDef)) and not m.name.startswith("_"):
                    yield (f"{module}.{node.name}.{m.name}", "method", function_problem(m),
                           bool(ast.get_docstring(m)))


def public_functions(path):
    """The public functions and methods of one file.

    Parameters
    ----------
    path : pathlib.Path
        The source file (read with ``ast``).

    Yields
    ------
    tuple
        (qualified name, node, whether it is a method taking self or cls).
    """
    module = module_name(path)
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not node.name.startswith("_"):
            yield f"{module}.{node.name}", node, False
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            for m in node.body:
                if isinstance(m, (ast.FunctionDef, ast.AsyncFunctionDef)) and not m.name.startswith("_"):
                    yield f"{module}.{node.name}.{m.name}", m, not _is_static(m)


def _is_static(fn):
    return any(isinstance(d, ast.Name) and d.id == "staticmethod" for d in fn.decorator_list)


def files(paths):
    """The source files to count under some paths.

    Files in a private module or package (a path component starting with an
    underscore, ``__init__.py`` excepted) and f90wrap's generated core.py are
    left out.

    Parameters
    ----------
    paths : iterable of str or os.PathLike
        Files or directories (searched recursively).

    Yields
    ------
    pathlib.Path
        The files, sorted within each directory.
    """
    for p in paths:
        p = Path(p).resolve()
        for f in sorted(p.rglob("*.py")) if p.is_dir() else [p]:
            parts = _relative(f).parts
            if any(s.startswith("_") and s != "__init__.py" for s in parts):
                continue
            if f.name in ("core.py",):  # f90wrap's generated shadow module
                continue
            yield f


def main(argv):
    """Print the counts (with -v, -m or -i the names that do not count; with -p the
    Parameters sections that do not match their signatures, instead).

    Parameters
    ----------
    argv : list of str
        The options and paths (the package by default).
    """
    verbose = "-v" in argv
    check_parameters = "-p" in argv
    by_module = "-m" in argv or "-i" in argv
    incomplete = "-i" in argv
    paths = [a for a in argv if a not in ("-v", "-m", "-i", "-p")] or [ROOT]
    if check_parameters:
        for f in files(paths):
            for name, node, method in public_functions(f):
                bad = parameter_mismatch(node, method)
                if bad:
                    print(f"  {name}: {bad}")
        return
    ok = bad = documented = 0
    for f in files(paths):
        missing = []
        total = 0
        for name, kind, problem, has_doc in census(f):
            total += 1
            ok += not problem
            bad += bool(problem)
            documented += has_doc
            if problem:
                missing.append(name.rsplit(".", 1)[-1] if kind != "method" else ".".join(name.split(".")[-2:]))
                if verbose:
                    print(f"  {kind:8s} {name}  ({problem})")
        if by_module and total and (missing or not incomplete):
            print(f"{module_name(f):45s} {total - len(missing):3d}/{total:<3d} {' '.join(missing)}")
    print(f"public names: {ok + bad}; with a docstring: {documented}; "
          f"with a numpydoc docstring: {ok}; without one: {bad}")


if __name__ == "__main__":
    main(sys.argv[1:])
