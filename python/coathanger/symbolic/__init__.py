"""Problems declared symbolically (sympy) and generated into Fortran.

- :class:`Model` / :func:`symbols_for`: declare a BVP once (model.py).
- :class:`Linearisation`: a model's linearisation, a polynomial eigenvalue
  problem in lambda (linear.py).
- :func:`generate_fortran`: the engine's ``problem_NAME`` module (fortran.py).
- :func:`generate_auto07p` / :func:`auto07p_constants`: the same equations as
  an AUTO-07p user file and constants file (auto07p.py).
"""

from .model import Model, SymbolSet, symbols_for
from .linear import Linearisation
from .fortran import generate_fortran
from .auto07p import generate_auto07p, auto07p_constants

__all__ = ["Model", "SymbolSet", "symbols_for", "Linearisation", "generate_fortran",
           "generate_auto07p", "auto07p_constants"]
