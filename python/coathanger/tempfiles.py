"""Temporary files beside the files a run writes, renamed into place when whole.

Each is named ``.BASE.coathanger-HOST-PID-RANDOM.SUFFIX`` (BASE the file it
becomes, HOST a hash of the host name, PID the writing process), so that it is
known for ours. A :class:`Temporaries` removes every one it made when left,
normally or by an exception (Ctrl-C; in the command line a SIGTERM too); only a
SIGKILL or a crash leaves one, and :func:`remove_stale` (called by the next write
in that directory) removes those whose process has ended.
"""

from __future__ import annotations

import hashlib
import os
import re
import secrets
import socket
import stat
import time

#: a temporary's name: ours by its marker, host hash, process id and suffix
_NAME = re.compile(r"^\..+\.coathanger-(?P<host>[0-9a-f]{6})-(?P<pid>[0-9]+)-[0-9a-f]{8}"
                   r"\.(tmp|png|json)$")
#: one made on another host (a shared file system) whose process cannot be asked:
#: removed once it is this old (seconds), as no write takes that long
FOREIGN_AGE = 24 * 3600.0


def _host() -> str:
    return hashlib.sha256(socket.gethostname().encode()).hexdigest()[:6]


class Temporaries:
    """Temporary files beside outputs, all removed on leaving the ``with`` block
    (a renamed one is gone already).  A name is recorded before its file is
    created, so an interrupt at any moment leaves nothing behind."""

    def __init__(self):
        self._paths: list[str] = []

    def beside(self, path, suffix: str = ".tmp") -> str:
        """A new empty file in ``path``'s directory, to be renamed onto it.

        It is on the same file system, so the rename is atomic, with mode 0666
        less the umask as for any output file. Its name is recorded before the file
        is created.

        Parameters
        ----------
        path : str or os.PathLike
            The output the temporary stands in for.
        suffix : {'.tmp', '.png', '.json'}, optional
            The name's ending (matplotlib chooses the format from it).

        Returns
        -------
        str
            The temporary file's path.

        Raises
        ------
        ValueError
            If the suffix is not one of those.
        OSError
            If the file cannot be created.
        """
        d, base = os.path.split(os.path.abspath(os.fspath(path)))
        tmp = os.path.join(d, f".{base}.coathanger-{_host()}-{os.getpid()}-"
                              f"{secrets.token_hex(4)}{suffix}")
        if not _NAME.match(os.path.basename(tmp)):
            raise ValueError(f"temporary suffix {suffix!r}: expected .tmp, .png or .json")
        self._paths.append(tmp)
        os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        return tmp

    def __enter__(self) -> "Temporaries":
        return self

    def __exit__(self, *exc) -> None:
        for tmp in self._paths:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:       # another user's process
        return True
    return True


def remove_stale(directory) -> list[str]:
    """Remove the temporaries a killed run left in a directory.

    Only names of :class:`Temporaries`' pattern are removed, regular files
    owned by this user, made on this host by a process that has ended (or on
    another host, older than :data:`FOREIGN_AGE`). Errors are ignored: a
    temporary never stands in for an output, so one left is harmless.

    Parameters
    ----------
    directory : str or os.PathLike
        The directory.

    Returns
    -------
    list of str
        The paths removed.
    """
    removed = []
    host, now = _host(), time.time()
    try:
        entries = list(os.scandir(os.fspath(directory)))
    except OSError:
        return removed
    for entry in entries:
        m = _NAME.match(entry.name)
        if m is None:
            continue
        try:
            st = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        if not stat.S_ISREG(st.st_mode) or st.st_uid != os.geteuid():
            continue
        if m["host"] == host:
            if _running(int(m["pid"])):
                continue
        elif now - st.st_mtime < FOREIGN_AGE:
            continue
        try:
            os.unlink(entry.path)
            removed.append(entry.path)
        except OSError:
            pass
    return removed
