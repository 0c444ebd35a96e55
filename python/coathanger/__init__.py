"""coathanger: AUTO-style continuation of boundary value problems with a
compiled Fortran engine; its flagship problem is the conducting rod under
coat hanger boundary conditions.

The compiled extension is imported lazily (the build imports this package
to generate the problem modules before the extension exists).
"""

__version__ = "0.1.0"

__all__ = ["run", "run_many", "save", "load", "problem", "Model", "compile_problem", "spectrum",
           "read_constants", "BifurcationDiagram", "Branch", "Solution"]


def __getattr__(name):
    if name in ("run", "run_many", "problem", "NoConvergence", "RunError"):
        from . import runner
        return getattr(runner, name)
    if name in ("save", "load"):
        from . import autofiles
        return getattr(autofiles, name)
    if name in ("spectrum", "Spectrum", "SpectrumError", "SingularShiftError"):
        from . import spectral
        return getattr(spectral, name)
    if name == "Model":
        from .symbolic import Model
        return Model
    if name == "compile_problem":
        from .compile import compile_problem
        return compile_problem
    if name == "read_constants":
        from .constants import read_constants
        return read_constants
    if name in ("BifurcationDiagram", "Branch", "Solution"):
        from . import results
        return getattr(results, name)
    raise AttributeError(f"module 'coathanger' has no attribute {name!r}")
