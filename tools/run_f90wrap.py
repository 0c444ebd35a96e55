#!/usr/bin/env python3
"""Run f90wrap (or f90wrap's f2py) inside an output directory, checking its outputs.

f90wrap 0.3.0 writes into the current directory and may fail yet exit 0 (for
example with a bad kind-map file), leaving no outputs. meson needs every
output named in advance, so this wrapper:

  1. turns every argument that names an existing file by a path (or a
     Fortran source) into an absolute path (meson passes paths relative to
     the build directory),
  2. runs ``python -m f90wrap ARGS...`` with the output directory as cwd,
  3. fails unless every ``--expect`` file exists afterwards and is newer than
     the start of the run.

``--kind-map NAME`` first writes the project's kind map (KIND_MAP below, in
f2py's f2cmap format, used by f90wrap ``-k`` and by f2py ``--f2cmap``) to
NAME inside the output directory; refer to it by that bare name.

Two edits make long engine calls behave (both checked, the build fails if
f90wrap's output no longer has what they edit):

``--threadsafe ROUTINE`` (f90wrap stage, repeatable): adds ``!f2py
threadsafe`` to the generated wrapper of ROUTINE in f90wrap_*.f90, so that
f2py's C wrapper releases the GIL around the Fortran call (other Python
threads run meanwhile).

``--python-sigint`` (f2py stage): f90wrap's f2py installs, around every
Fortran call, a SIGINT handler that longjmps out of the Fortran code (leaking
its allocations, and undefined from a worker thread with the GIL released).
This removes it from _coremodule.c, so Ctrl-C stays Python's: a flag that
the waiting main thread turns into KeyboardInterrupt (coathanger.engine then
asks the engine to stop between steps). ``--threadsafe ROUTINE`` there checks
that ROUTINE's C wrapper releases the GIL.

Usage (from meson.build; one f90wrap_FILE.f90 per wrapped source, all
expected):
  run_f90wrap.py --outdir DIR --kind-map kind_map --expect core.py \
      --expect f90wrap_api.f90 --expect f90wrap_spectrum_api.f90 \
      -- --f90wrap -m core -k kind_map ... api.f90 spectrum_api.f90
  run_f90wrap.py --outdir DIR --kind-map kind_map --expect _coremodule.c ... \
      -- --f2py-f90wrap f90wrap_api.f90 f90wrap_spectrum_api.f90 -m _core --lower --f2cmap kind_map
"""

import argparse
import os
import re
import subprocess
import sys
import time

# real(dp) -> double (dp = c_double in coathanger_kinds); integer(kind=8)
# (the routine addresses) -> long long. Keys are lower case, as f2py wants.
KIND_MAP = {
    "real": {"dp": "double", "8": "double", "c_double": "double"},
    "integer": {"8": "long_long", "c_int": "int", "c_intptr_t": "long_long"},
}


SOURCE_SUFFIXES = (".f90", ".f", ".F90", ".F", ".f95", ".f03", ".f08")


def _is_path(arg):
    """True for an existing file given as a path or a Fortran source name
    (not for option values such as `-m core` that happen to name a file)."""
    if arg.startswith("-") or not os.path.isfile(arg):
        return False
    return os.sep in arg or arg.endswith(SOURCE_SUFFIXES)


def main(argv=None):
    """Run f90wrap (or its f2py) in --outdir, check the expected outputs and apply the edits.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``); see the module's docstring.

    Returns
    -------
    int
        0 on success, 1 when the tool failed, an expected output is missing or
        stale, or an edit did not find what it expects (the reason on stderr).
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outdir", required=True, help="directory to run in")
    parser.add_argument("--expect", action="append", default=[],
                        help="output file (relative to --outdir) that must exist")
    parser.add_argument("--kind-map", metavar="NAME",
                        help="write the kind map to NAME in --outdir first")
    parser.add_argument("--log", help="file (relative to --outdir) for the tool's output")
    parser.add_argument("--threadsafe", action="append", default=[], metavar="ROUTINE",
                        help="release the GIL around ROUTINE (f90wrap stage: add the directive; "
                             "f2py stage: check it took effect)")
    parser.add_argument("--python-sigint", action="store_true",
                        help="remove f90wrap's SIGINT longjmp handler from _coremodule.c")
    parser.add_argument("args", nargs=argparse.REMAINDER,
                        help="arguments for `python -m f90wrap`, after --")
    opts = parser.parse_args(argv)
    args = opts.args[1:] if opts.args[:1] == ["--"] else opts.args
    if not args:
        parser.error("no f90wrap arguments given (put them after --)")

    args = [os.path.abspath(a) if _is_path(a) else a for a in args]
    outdir = os.path.abspath(opts.outdir)
    os.makedirs(outdir, exist_ok=True)
    if opts.kind_map:
        with open(os.path.join(outdir, opts.kind_map), "w") as fh:
            fh.write(repr(KIND_MAP) + "\n")

    # Remove stale outputs so that a silent failure cannot pass on old files.
    for name in opts.expect:
        path = os.path.join(outdir, name)
        if os.path.exists(path):
            os.remove(path)

    cmd = [sys.executable, "-m", "f90wrap"] + args
    start = time.time() - 1.0
    proc = subprocess.run(cmd, cwd=outdir, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    if opts.log:
        with open(os.path.join(outdir, opts.log), "w") as fh:
            fh.write(proc.stdout)

    missing = [name for name in opts.expect
               if not os.path.isfile(os.path.join(outdir, name))
               or os.path.getmtime(os.path.join(outdir, name)) < start]
    if proc.returncode != 0 or missing:
        sys.stderr.write(proc.stdout)
        sys.stderr.write("\nrun_f90wrap: command: %s\n" % " ".join(cmd))
        sys.stderr.write("run_f90wrap: in directory: %s\n" % outdir)
        if proc.returncode != 0:
            sys.stderr.write("run_f90wrap: f90wrap exited with status %d\n" % proc.returncode)
        if missing:
            sys.stderr.write("run_f90wrap: expected output(s) missing: %s\n" % ", ".join(missing))
        produced = sorted(os.listdir(outdir))
        sys.stderr.write("run_f90wrap: directory now holds: %s\n" % ", ".join(produced))
        return 1
    try:
        wrappers = [os.path.join(outdir, n) for n in opts.expect if n.endswith(".f90")]
        if wrappers and opts.threadsafe:
            mark_threadsafe(wrappers, opts.threadsafe)
        for name in opts.expect:
            if name.endswith("module.c"):
                path = os.path.join(outdir, name)
                if opts.python_sigint:
                    remove_sigint_trap(path)
                check_threadsafe(path, opts.threadsafe)
    except PatchError as exc:
        sys.stderr.write("run_f90wrap: %s\n" % exc)
        return 1
    return 0


class PatchError(RuntimeError):
    """The generated code does not have what an edit expects."""


def _subroutine_re(routine):
    # f90wrap names a module routine's wrapper f90wrap_<module>__<routine>.
    return re.compile(r"^(subroutine f90wrap_\w*__%s\b.*?\n)(.*?)^end subroutine" % re.escape(routine),
                      re.S | re.M | re.I)


def mark_threadsafe(paths, routines):
    """Add ``!f2py threadsafe`` after ``implicit none`` of each routine's wrapper.

    The wrapper is looked for in whichever of the generated files holds it; one
    already marked is left alone.

    Parameters
    ----------
    paths : list of str
        The generated f90wrap_*.f90 files (rewritten in place).
    routines : list of str
        The wrapped routines' names.

    Raises
    ------
    PatchError
        If a routine has no wrapper, or its wrapper no ``implicit none``.
    """
    texts = {}
    for path in paths:
        with open(path) as fh:
            texts[path] = fh.read()
    for routine in routines:
        for path, text in texts.items():
            match = _subroutine_re(routine).search(text)
            if match is not None:
                break
        else:
            raise PatchError("no wrapper of %s in %s" % (routine, ", ".join(paths)))
        body = match.group(2)
        if "!f2py threadsafe" in body:
            continue
        new_body, n = re.subn(r"^(\s*implicit none\s*\n)", r"\1    !f2py threadsafe\n", body,
                              count=1, flags=re.M | re.I)
        if n != 1:
            raise PatchError("no `implicit none` in the wrapper of %s in %s" % (routine, path))
        texts[path] = text[:match.start(2)] + new_body + text[match.end(2):]
    for path, text in texts.items():
        with open(path, "w") as fh:
            fh.write(text)


SIGINT_INSTALL = "_npy_sig_save = PyOS_setsig(SIGINT, f90wrap_abort_int_handler);"
SIGINT_RESTORE = "PyOS_setsig(SIGINT, _npy_sig_save);"


def remove_sigint_trap(path):
    """Remove f90wrap's SIGINT longjmp handler from the C wrapper module, so that Ctrl-C stays Python's.

    Parameters
    ----------
    path : str
        The generated _coremodule.c (rewritten in place).

    Raises
    ------
    PatchError
        If the handler is not installed and restored where expected.
    """
    with open(path) as fh:
        text = fh.read()
    installs = text.count(SIGINT_INSTALL)
    if installs == 0 or text.count(SIGINT_RESTORE) != 2 * installs:
        raise PatchError("f90wrap's SIGINT handler is not where expected in %s" % path)
    text = text.replace(SIGINT_INSTALL, "_npy_sig_save = NULL; (void)_npy_sig_save;"
                        " /* Ctrl-C stays Python's (tools/run_f90wrap.py) */")
    text = text.replace(SIGINT_RESTORE, "")
    with open(path, "w") as fh:
        fh.write(text)


def check_threadsafe(path, routines):
    """Check that each routine's C wrapper releases the GIL.

    Parameters
    ----------
    path : str
        The generated _coremodule.c.
    routines : list of str
        The routines' names.

    Raises
    ------
    PatchError
        If a routine has no C wrapper, or its wrapper does not release the GIL.
    """
    with open(path) as fh:
        text = fh.read()
    for routine in routines:
        match = re.search(r"static PyObject \*f2py_rout_\w*__%s\(.*?\n}\n" % re.escape(routine),
                          text, re.S)
        if match is None:
            raise PatchError("no C wrapper of %s in %s" % (routine, path))
        body = match.group(0)
        if "Py_BEGIN_ALLOW_THREADS" not in body or "Py_END_ALLOW_THREADS" not in body:
            raise PatchError("the C wrapper of %s does not release the GIL" % routine)


if __name__ == "__main__":
    sys.exit(main())
