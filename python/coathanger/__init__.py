"""coathanger: AUTO-style continuation of boundary value problems with a
compiled Fortran engine; its flagship problem is the conducting rod under
coat hanger boundary conditions.

The compiled extension is imported lazily (the build imports this package
to generate the problem modules before the extension exists).
"""

__version__ = "0.1.0"

__all__ = ["run", "run_many", "save", "load", "problem", "Model", "compile_problem", "spectrum", "simulate",
           "read_constants", "BifurcationDiagram", "Branch", "Solution"]


#: the public names imported on first use, and the module that defines each
_LAZY = {
    **dict.fromkeys(("run", "run_many", "problem", "NoConvergence", "RunError"), "runner"),
    **dict.fromkeys(("save", "load"), "autofiles"),
    **dict.fromkeys(("spectrum", "Spectrum", "SpectrumError", "SingularShiftError"), "spectral"),
    **dict.fromkeys(("simulate", "Simulation"), "simulation"),
    "Model": "symbolic",
    "compile_problem": "compile",
    "read_constants": "constants",
    **dict.fromkeys(("BifurcationDiagram", "Branch", "Solution"), "results"),
}


def __getattr__(name):
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module 'coathanger' has no attribute {name!r}")


def __dir__():
    # the lazy names too, for completion (IPython, Jupyter)
    return sorted(set(globals()) | set(_LAZY))
