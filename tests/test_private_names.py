"""No module of the package uses another module's private name.

A name with a leading underscore is its module's own: what two modules share is
public and documented in its one home.  Checked on the source (ast): ``from X
import _name`` and ``X._name`` where ``X`` is a coathanger module imported
under that name.  Tests may use privates; the package may not.
"""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "coathanger"


def _private(name):
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _module_name(path):
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _package_module(package, name, current):
    """Whether ``package.name`` is a module private to a package that holds ``current``.

    A private module (``scenes/_scene.py``, the compiled ``coathanger._core``)
    is its package's: the modules inside that package may import it.
    """
    folder = PACKAGE.parent.joinpath(*package.split("."))
    exists = ((folder / f"{name}.py").is_file() or (folder / name).is_dir()
              or (package == "coathanger" and name == "_core"))
    return exists and (current == package or current.startswith(package + "."))


def _resolve(module, level, current, is_package):
    """The absolute name of ``from <level dots><module> import``."""

    if level == 0:
        return module or ""
    base = current.split(".")
    if not is_package:
        base = base[:-1]
    base = base[:len(base) - (level - 1)]
    return ".".join(base + ([module] if module else []))


def violations(path):
    """The uses of another module's private names in one file: list of str."""
    tree = ast.parse(path.read_text(), filename=str(path))
    current = _module_name(path)
    is_package = path.name == "__init__.py"
    modules = {}    # local name -> absolute coathanger module it stands for
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            source = _resolve(node.module, node.level, current, is_package)
            if not source.startswith("coathanger"):
                continue
            for alias in node.names:
                if (_private(alias.name) and source != current
                        and not _package_module(source, alias.name, current)):
                    found.append(f"{path.name}:{node.lineno}: from {source} import {alias.name}")
                modules[alias.asname or alias.name] = f"{source}.{alias.name}"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("coathanger"):
                    modules[alias.asname or alias.name] = alias.name
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _private(node.attr) and isinstance(node.value, ast.Name):
            target = modules.get(node.value.id)
            if target is not None and target != current:
                found.append(f"{path.name}:{node.lineno}: {node.value.id}.{node.attr} ({target})")
    return found


def test_the_check_sees_both_forms(tmp_path):
    pkg = tmp_path / "coathanger"
    (pkg / "sub").mkdir(parents=True)
    bad = pkg / "sub" / "mod.py"
    bad.write_text("from ..spectral import _STATUS\nfrom . import other\nx = other._helper\n"
                   "from .mod import _own\ny = other.__name__\n")
    global PACKAGE
    saved, PACKAGE = PACKAGE, pkg
    try:
        found = violations(bad)
    finally:
        PACKAGE = saved
    assert len(found) == 2, found
    assert "coathanger.spectral import _STATUS" in found[0] and "other._helper" in found[1]


#: (file, old name) -> its public name, which the old one is an alias of while a
#: module still uses it: none now
PENDING = {}


def _pending(violation):
    for (fname, old), new in PENDING.items():
        if violation.startswith(fname + ":") and (f"import {old}" in violation or f".{old} " in violation):
            return True
    return False


def test_no_private_name_crosses_a_module():
    found = [v for path in sorted(PACKAGE.rglob("*.py")) for v in violations(path) if not _pending(v)]
    assert not found, "private names used across modules:\n" + "\n".join(found)


def test_pending_names_are_aliases_of_public_ones():
    import importlib
    for (fname, old), (module, new) in PENDING.items():
        mod = importlib.import_module(module)
        assert getattr(mod, old) is getattr(mod, new), (fname, old)
        assert not new.startswith("_") and getattr(mod, new).__doc__, (module, new)
