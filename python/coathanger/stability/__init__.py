"""Stability: eigenvalues of linearisations (the paper's homotopy, toy problems)."""
