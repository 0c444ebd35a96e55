"""SIGTERM taken as Ctrl-C in the command lines (``coathanger ...`` and the
scene scripts), so that a run stopped by ``timeout`` or a batch scheduler
writes the points computed so far."""

from __future__ import annotations

import contextlib
import signal
import threading

__all__ = ["terminate_as_interrupt"]


class _Termination:
    """What :func:`terminate_as_interrupt` saw: ``signal``, the SIGTERM that stopped
    the command (None if none did)."""

    def __init__(self):
        self.signal = None
        self.closing = False
        self.writing = False

    def handle(self, signum, frame):
        # the first TERM stops the command; later ones, and one at its very end,
        # must not interrupt the writing of what was computed
        if self.signal is None and not self.closing:
            self.signal = signum
            if not self.writing:
                raise KeyboardInterrupt(f"signal {signum}")

    @contextlib.contextmanager
    def deferred(self):
        """A TERM that comes in the block stops the command at its end, so that the
        files being written are completed (Ctrl-C is not deferred)."""
        before = self.signal
        self.writing = True
        try:
            yield
        finally:
            self.writing = False
        if self.signal is not None and before is None:
            raise KeyboardInterrupt(f"signal {self.signal}")


@contextlib.contextmanager
def terminate_as_interrupt():
    """SIGTERM taken as Ctrl-C in the ``with`` block.

    SIGTERM is sent by ``timeout``, batch schedulers, ``kill``: a run stops and
    the points computed so far are written, a write under way removes its
    temporary files. For command lines only (the library leaves SIGTERM alone);
    nothing is installed off the main thread, nor where SIGTERM is ignored.

    Yields
    ------
    termination
        Its ``signal`` is the SIGTERM that stopped the command (None if none
        did); ``deferred()`` is a context in which a TERM waits for the block's
        end, so that files being written are completed.
    """
    termination = _Termination()
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGTERM) is signal.SIG_IGN):   # ignored by who started us
        yield termination
        return
    previous = signal.signal(signal.SIGTERM, termination.handle)
    try:
        yield termination
    finally:
        termination.closing = True
        signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)
