"""Kills lose nothing: SIGTERM in the command line is taken as Ctrl-C (the points
computed so far are written, exit 143), no temporary file stays after a TERM or
an INT, and the temporaries a SIGKILL leaves are removed by the next write in
that directory, never a file that is not one of ours.

The signals go to real processes (``subprocess``); every wait is bounded and a
child still running at the end of a test is killed.
"""

import os
import select
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from coathanger import autofiles, cli, tempfiles
from test_engine_contract import C_EXP, LONG, _wait_for_extension

#: exit status of a command stopped by a signal: 128 + its number
STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}


def test_sigterm_in_the_cli_writes_the_points_computed(tmp_path):
    out = tmp_path / "out"
    args = [sys.executable, "-m", "coathanger.cli", "run", "exp", "-c", str(C_EXP), "--out", str(out)]
    args += [f"{k}={v}" for k, v in LONG.items() if k != "c"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_extension(proc)   # start-up (imports) over: slow on a loaded machine
        time.sleep(5.0)             # then well into the long run
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=30)
    assert proc.returncode == 143, err
    assert "terminated" in err and "Traceback" not in err
    b = (out / "b.exp").read_text()
    assert (out / "s.exp").stat().st_size > 0 and len(b.splitlines()) > 10
    assert sorted(os.listdir(out)) == ["b.exp", "d.exp", "s.exp"]


# A child that stops where a kill leaves temporaries: in the middle of a write, until
# the file GO exists (made by the test once it has sent its signal) or 60 s have passed.
# ``where``: "save" (a finished run's b./s./d. files: the first os.fsync waits),
# "scene" (fig04's figure: its draw waits, the computation replaced by nothing).
_CHILD = textwrap.dedent("""
    import os, signal, sys, time
    signal.signal(signal.SIGINT, signal.default_int_handler)
    from coathanger import cli
    where, out, c, go = sys.argv[1:5]
    def wait():
        print("writing", flush=True)
        t0 = time.monotonic()
        while not os.path.exists(go) and time.monotonic() - t0 < 60:
            time.sleep(0.05)
    if where == "save":
        real_fsync, waited = os.fsync, []
        def fsync(fd):
            if not waited:
                waited.append(True)
                wait()
            real_fsync(fd)
        os.fsync = fsync
        argv = ["run", "exp", "-c", c, "--out", out, "NMX=5"]
    else:
        from coathanger.scenes import fig04
        fig04.compute = lambda settings: {}
        def draw(result, path):
            with open(path, "wb") as f:
                f.write(b"part of a figure")
            wait()
        fig04.draw = draw
        argv = ["scene", "fig04", "--out", out, "--quiet"]
    sys.exit(cli.main(argv))
""")


def _killed_while_writing(tmp_path, where, sig):
    """(exit status, stderr, files in --out) of the child stopped by ``sig`` mid-write."""
    out, go = tmp_path / "out", tmp_path / "go"
    script = tmp_path / "child.py"
    script.write_text(_CHILD)
    proc = subprocess.Popen([sys.executable, str(script), where, str(out), str(C_EXP), str(go)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # start-up (imports, a rebuild of the extension) is slow on a loaded machine
        ready, _, _ = select.select([proc.stdout], [], [], 600)
        line = proc.stdout.readline() if ready else ""
        proc.send_signal(sig)
        go.touch()                         # the child sees it after the signal
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=30)
    assert line.strip() == "writing", err
    return proc.returncode, err, sorted(os.listdir(out))


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["TERM", "INT"])
def test_a_kill_during_a_scene_write_leaves_no_temporary(tmp_path, sig):
    code, err, files = _killed_while_writing(tmp_path, "scene", sig)
    assert code == STATUS[sig], err
    assert "Traceback" not in err
    # neither the half-drawn figure under a temporary name nor a figure without its JSON
    assert files == [], files


def test_sigterm_during_the_save_of_a_finished_run_completes_it(tmp_path):
    code, err, files = _killed_while_writing(tmp_path, "save", signal.SIGTERM)
    assert code == 143 and "terminated" in err and "Traceback" not in err, err
    # the write finished first: the whole run is there, no temporary beside it
    assert files == ["b.exp", "d.exp", "s.exp"], files
    b = autofiles.load("exp", directory=tmp_path / "out")
    assert len(b[0]) == 5


def test_ctrl_c_during_a_save_leaves_no_temporary(tmp_path):
    code, err, files = _killed_while_writing(tmp_path, "save", signal.SIGINT)
    assert code == 130 and "Traceback" not in err, err
    assert files == [], files


# ------------------------------------------------------------- stale temporaries
def _dead_pid():
    """The id of a process that has ended (reaped, so not a zombie)."""
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait(timeout=60)
    return proc.pid


def _ours(directory, target, pid, suffix=".tmp"):
    name = f".{target}.coathanger-{tempfiles._host()}-{pid}-0123abcd{suffix}"
    path = directory / name
    path.write_bytes(b"x" * 4096)
    return path


def test_a_run_removes_the_temporaries_a_sigkill_left(tmp_path):
    dead = _dead_pid()
    left = [_ours(tmp_path, "b.exp", dead), _ours(tmp_path, "fig04.png", dead, ".png"),
            _ours(tmp_path, "fig04.json", dead, ".json")]
    # not ours, or not stale: a running process's (this one's), a user's file of a
    # similar name, a directory: each must stay
    alive = _ours(tmp_path, "b.exp", os.getpid())
    users = [tmp_path / n for n in (".b.exp.abc123xy.tmp", ".b.exp.coathanger-tmp",
                                    f".b.exp.coathanger-{tempfiles._host()}-{dead}-0123abcd.txt",
                                    "b.exp.coathanger-000000-1-0123abcd.tmp")]
    for p in users:
        p.write_text("the user's\n")
    os.mkdir(tmp_path / f".d.coathanger-{tempfiles._host()}-{dead}-0123abcd.tmp")
    code = cli.main(["run", "exp", "-c", str(C_EXP), "--out", str(tmp_path), "NMX=5"])
    assert code == 0
    assert not any(p.exists() for p in left)
    assert alive.exists() and all(p.read_text() == "the user's\n" for p in users)
    assert (tmp_path / f".d.coathanger-{tempfiles._host()}-{dead}-0123abcd.tmp").is_dir()
    assert len(autofiles.load("exp", directory=tmp_path)[0]) == 5


def test_a_stale_temporary_is_ignored_by_load_and_by_save(tmp_path):
    import coathanger as ch
    d = ch.run("exp", c=str(C_EXP), NMX=5)
    save_dir = tmp_path / "saved"
    save_dir.mkdir()
    # a temporary of a run on another host (a shared file system): its process cannot
    # be asked, so it stays until FOREIGN_AGE old
    other = save_dir / ".b.exp.coathanger-ffffff-1-0123abcd.tmp"
    other.write_text("garbage\n")
    ch.save(d, "exp", directory=save_dir)
    assert other.exists() and len(ch.load("exp", directory=save_dir)[0]) == 5
    old = time.time() - tempfiles.FOREIGN_AGE - 60
    os.utime(other, (old, old))
    ch.save(d, "exp", directory=save_dir)
    assert not other.exists()


def test_temporaries_are_removed_whatever_stops_the_write(tmp_path, monkeypatch):
    """An interrupt at any point after a temporary's name was chosen leaves no file:
    here between the file's creation and the return of its name."""
    real_open = os.open

    def open_then_interrupt(*args, **kw):
        os.close(real_open(*args, **kw))
        raise KeyboardInterrupt
    monkeypatch.setattr(tempfiles.os, "open", open_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        autofiles._replace_all([(str(tmp_path / "b.x"), "text\n", "ascii")])
    monkeypatch.undo()
    assert os.listdir(tmp_path) == []


def test_the_library_installs_no_sigterm_handler(monkeypatch):
    import coathanger as ch
    before = signal.getsignal(signal.SIGTERM)
    ch.run("exp", c=str(C_EXP), NMX=3)
    assert signal.getsignal(signal.SIGTERM) is before
    # the command line installs its own for the command only, and none where TERM is ignored
    seen = []
    monkeypatch.setattr(cli, "cmd_problems", lambda args: seen.append(signal.getsignal(signal.SIGTERM)) or 0)
    assert cli.main(["problems"]) == 0
    assert signal.getsignal(signal.SIGTERM) is before
    try:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        assert cli.main(["problems"]) == 0
        assert signal.getsignal(signal.SIGTERM) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGTERM, before)
    assert seen[0] not in (before, signal.SIG_IGN) and seen[1] is signal.SIG_IGN
