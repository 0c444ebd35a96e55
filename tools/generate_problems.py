#!/usr/bin/env python3
"""Generate the Fortran modules of the built-in problems.

    generate_problems.py OUTDIR [NAME ...]     write OUTDIR/problem_NAME.f90
    generate_problems.py --list                print the file names it writes

Without names, every problem of ``coathanger.problems.BUILTIN`` is written
(exp, bvp, lin, rod, rod_int, gyrostring, ab, lor, tor, rod_eig30, rod_eig30q, rod_eig42; meson builds
the last three in a target of their own), each with its description
``problem_info_NAME`` (dimensions, names, starting solution: running a
built-in problem needs no sympy); a problem with a linearisation
(``coathanger.problems.LINEARISATIONS``) gets its module ``linear_NAME`` in
the same file.  Each file is written atomically.  The package is
imported from ../python next to this script unless it is already importable
from PYTHONPATH (the build sets PYTHONPATH to the source tree).
"""

import os
import sys


def _import_package():
    here = os.path.dirname(os.path.abspath(__file__))
    src = os.path.join(os.path.dirname(here), "python")
    if os.path.isdir(os.path.join(src, "coathanger")) and src not in sys.path:
        sys.path.insert(0, src)
    from coathanger.problems import BUILTIN, get_linearisation, get_model
    from coathanger.symbolic import generate_fortran
    from coathanger.symbolic.fortran_info import generate_fortran_info
    from coathanger.symbolic.fortran_linear import generate_fortran_linear

    def generate(name):
        model = get_model(name)
        text = generate_fortran(model) + "\n" + generate_fortran_info(model)
        lin = get_linearisation(name)
        return text if lin is None else text + "\n" + generate_fortran_linear(lin)
    return BUILTIN, generate


def main(argv):
    """Write the generated Fortran of the built-in problems.

    ``generate_problems.py OUTDIR [NAME ...]`` writes problem_NAME.f90 for the
    named problems (default all) into OUTDIR; ``--list`` prints the file names.

    Parameters
    ----------
    argv : list of str
        ``sys.argv``: the program name, then the arguments.

    Returns
    -------
    int
        0, or 2 for a bad command line or an unknown problem (the reason on
        stderr).
    """
    BUILTIN, generate = _import_package()
    args = argv[1:]
    if args == ["--list"]:
        print("\n".join(f"problem_{n}.f90" for n in BUILTIN))
        return 0
    if not args or args[0].startswith("-"):
        sys.stderr.write(__doc__)
        return 2
    outdir, names = args[0], args[1:] or list(BUILTIN)
    unknown = [n for n in names if n not in BUILTIN]
    if unknown:
        sys.stderr.write(f"generate_problems.py: unknown problem(s) {', '.join(unknown)}; "
                         f"known: {', '.join(BUILTIN)}\n")
        return 2
    os.makedirs(outdir, exist_ok=True)
    for n in names:
        text = generate(n)
        path = os.path.join(outdir, f"problem_{n}.f90")
        tmp = path + ".tmp"
        with open(tmp, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
