"""Sphinx configuration of coathanger's reference: the API from the
docstrings (numpydoc) and the design notes, docs/*.md (myst-parser).

Build: ``python -m sphinx -W --keep-going -b html docs docs/_build/html``
(tests/test_docs.py builds it with warnings as errors). The package is
imported as installed: autodoc reads the installed modules, and nothing is
compiled or run when they are imported.
"""

import re

import coathanger

project = "coathanger"
author = "the coathanger authors"
copyright = "the coathanger authors"
release = version = coathanger.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_templates"]
templates_path = ["_templates"]

# One page per public module (api/generated/), found by walking the package.
autosummary_generate = True
autosummary_imported_members = False
# Package pages document what their modules define; what a package re-exports
# (its __all__) is documented once, where it is defined.
autodoc_default_options = {"members": True, "member-order": "bysource", "ignore-module-all": True}
autodoc_typehints = "none"       # the numpydoc Parameters sections say the types

# numpydoc: the class members are listed by autodoc itself (a second autosummary
# table per class would duplicate it); 'Parameters' types are not cross-referenced
# (they are prose: "array (n,)", "int or None").
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
numpydoc_class_members_toctree = False

# The design notes (CommonMark with pipe tables): headings get anchors, so a
# link "x.md#section" between them resolves.
myst_heading_anchors = 3

html_theme = "alabaster"       # Sphinx's own: no further dependency
html_title = f"coathanger {release}"


# The docstrings are plain text with a few reST roles, read here as their
# authors write them:
# - "|x|" is an absolute value or a norm, never a reST substitution (the
#   package defines none): a bar is escaped, except at the start of a line
#   block or a table row ("| ", "+").
# - an indented block after a paragraph ending in ":" is an example (a
#   command, a script): it is shown as a literal block, as "::" would.
_BAR = re.compile(r"(?<!\\)\|")


def _indent(line):
    return len(line) - len(line.lstrip())


def _plain_text(app, what, name, obj, options, lines):
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        if "|" in stripped and not stripped.startswith(("| ", "+")):
            lines[i] = line = _BAR.sub(r"\\|", line)
        if (line.endswith(":") and not line.endswith("::") and i + 2 < len(lines)
                and not lines[i + 1].strip() and lines[i + 2].strip()
                and _indent(lines[i + 2]) > _indent(line)):
            lines[i] = line + ":"


def setup(app):
    # before numpydoc (priority 500) reads the sections
    app.connect("autodoc-process-docstring", _plain_text, priority=100)
