"""The numpydoc docstrings agree with the signatures they document.

tools/docstring_census.py reads the package with ``ast`` (nothing is
imported): every public function or method whose docstring has a Parameters
section must document each of its arguments there, and nothing else, so that
a renamed or added argument cannot leave a docstring that lies.
"""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("docstring_census", ROOT / "tools" / "docstring_census.py")
census = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(census)


def test_parameters_sections_name_the_arguments():
    bad = [f"{name}: {problem}"
           for path in census.files([census.ROOT])
           for name, node, method in census.public_functions(path)
           if (problem := census.parameter_mismatch(node, method))]
    assert bad == [], "\n".join(bad)


def test_parameter_check_sees_a_wrong_section(tmp_path):
    src = tmp_path / "m.py"
    src.write_text('def f(a, b, *args, c=1, **kw):\n'
                   '    """X.\n\n    Parameters\n    ----------\n    a, b : int\n        x\n'
                   '    c : int\n        y\n    d : int\n        z\n    """\n')
    (_, node, method), = census.public_functions(src)
    assert census.parameter_mismatch(node, method) == "undocumented: args, kw; not arguments: d"


def test_census_counts_sections():
    import ast
    tree = ast.parse('def f(x):\n    """Doc."""\n    return x\n\n'
                     'def g(x):\n    """Doc.\n\n    Parameters\n    ----------\n    x : int\n        y\n\n'
                     '    Returns\n    -------\n    int\n        z\n    """\n    return x\n')
    f, g = tree.body
    assert census.function_problem(f) == "no Parameters, Returns"
    assert census.function_problem(g) == ""
