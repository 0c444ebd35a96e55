"""The errors of a run, in a module of their own so that the code the runner
calls (the two-parameter handlers, the engine wrappers) can raise them
without importing the runner."""

from __future__ import annotations

__all__ = ["RunError", "NoConvergence", "NoConvergenceWarning"]


class RunError(RuntimeError):
    """A run could not be carried out; ``diagram`` holds what was computed.

    Parameters
    ----------
    message : str
        What went wrong, naming the problem.
    diagram : BifurcationDiagram or None
        What was computed before the run stopped (kept as ``diagram``).
    """

    def __init__(self, message, diagram=None):
        super().__init__(message)
        self.diagram = diagram


class NoConvergence(RunError):
    """Newton failed at DSMIN (an MX stop) and the caller asked to be told."""


class NoConvergenceWarning(UserWarning):
    """A branch ended in an MX point; the branch so far is kept."""
