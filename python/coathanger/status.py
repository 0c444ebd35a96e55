"""How the engine's calls end: one table from status code to name and message.

Each compiled entry point returns a status code and a message: a
continuation run (``coathanger_api.run_continuation``, codes in
fortran/engine/branch_record.f90), a spectrum (``spectrum_api``, codes in
spectrum.f90) and a time step (``coathanger_time_step``, codes in
time_stepping.f90). The wrappers (:mod:`coathanger.engine`,
:mod:`coathanger.spectral`, :mod:`coathanger.dynamics`) read the codes and
the fallback messages here; tools/check_options.py checks the codes against
the Fortran parameters at build time.

This module imports nothing from the package: the build imports it by path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Status", "StatusTable", "RUN", "SPECTRUM", "TIME_STEP", "TABLES", "fortran_text"]


@dataclass(frozen=True)
class Status:
    """One way an engine call ends.

    Parameters
    ----------
    code : int
        The value the engine returns.
    name : str
        The Fortran parameter's name without its prefix (``status_mx``: 'mx').
    meaning : str
        The message when the engine gives none.
    bad_input : bool
        The caller's input was refused (the command line's exit status 2),
        rather than a computation that failed.
    """

    code: int
    name: str
    meaning: str
    bad_input: bool = False


class StatusTable:
    """The statuses of one engine entry point, by code and by name.

    Parameters
    ----------
    call : str
        What the entry point computes ('continuation run').
    source : str
        The Fortran file that declares the codes.
    prefix : str
        The prefix of the Fortran parameters' names (``status_``).
    statuses : sequence of Status
    """

    def __init__(self, call: str, source: str, prefix: str, statuses):
        self.call, self.source, self.prefix = call, source, prefix
        self.statuses = tuple(statuses)
        self._by_code = {s.code: s for s in self.statuses}
        self._by_name = {s.name: s for s in self.statuses}
        assert len(self._by_code) == len(self._by_name) == len(self.statuses)

    def __getitem__(self, code: int) -> Status:
        code = int(code)
        if code in self._by_code:
            return self._by_code[code]
        return Status(code, "unknown", f"the {self.call} ended with an unknown status {code}")

    def __iter__(self):
        return iter(self.statuses)

    def code(self, name: str) -> int:
        """The code of a status.

        Parameters
        ----------
        name : str
            The status's name ('ok', 'input', ...).

        Returns
        -------
        int
            Its code (KeyError if the table has no such status).
        """
        return self._by_name[name].code

    def message(self, code: int, text="") -> str:
        """What to tell the user of a call that ended with ``code``.

        Parameters
        ----------
        code : int
            The status the engine returned.
        text : bytes, array of bytes or str
            The engine's message (a Fortran character value).

        Returns
        -------
        str
            The message, stripped, or the status's meaning if it is empty.
        """
        text = fortran_text(text).strip()
        return text or self[code].meaning


def fortran_text(value) -> str:
    """A Fortran character value as a str.

    Parameters
    ----------
    value : bytes, array of bytes or str
        As f90wrap returns a character component.

    Returns
    -------
    str
        Decoded (undecodable bytes replaced), trailing blanks kept.
    """
    if isinstance(value, bytes):
        return value.decode(errors="replace")
    if isinstance(value, np.ndarray):
        return b"".join(value.ravel().tolist()).decode(errors="replace")
    return str(value)


#: A continuation run (branch_record.f90 status_*).
RUN = StatusTable("continuation run", "fortran/engine/branch_record.f90", "status_", (
    Status(0, "ok", "the run ended normally"),
    Status(1, "mx", "no convergence at the least step (MX)"),
    Status(2, "nan", "the solution or its residual is not finite (MX)"),
    Status(3, "input", "the engine refused its input", bad_input=True),
    Status(4, "singular", "the Jacobian could not be factored"),
    Status(5, "cancelled", "interrupted"),
))

#: A spectrum (spectrum.f90 spec_*).
SPECTRUM = StatusTable("spectrum", "fortran/engine/spectrum.f90", "spec_", (
    Status(0, "ok", "the eigenvalues were found"),
    Status(3, "input", "the spectrum's input was refused", bad_input=True),
    Status(4, "singular", "the shift is an eigenvalue: P(shift) is singular"),
    Status(5, "not_converged", "the eigenvalue iteration did not converge"),
    Status(6, "lapack", "LAPACK failed"),
))

#: A time step (time_stepping.f90 step_*).
TIME_STEP = StatusTable("time step", "fortran/engine/time_stepping.f90", "step_", (
    Status(0, "ok", "the steps were taken"),
    Status(1, "failed", "Newton did not converge, the step halved as often as allowed"),
    Status(2, "input", "the time step's input was refused", bad_input=True),
))

TABLES = (RUN, SPECTRUM, TIME_STEP)
