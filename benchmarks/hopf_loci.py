#!/usr/bin/env python3
"""Hopf loci on b1 (coathanger.rod.loci): time per locus point, error against the direct
spectrum, and AUTO-07p on the same extended system.

(a) coathanger: the locus of gamma = 0.05 (default LINBC) from its Hopf point at B = 35
    (direct spectrum) up to B = 45 on rod_eig42 (ICP = omega, B, lam_i; lam_r = 0;
    NTST 16, NCOL 6, DS 0.2, DSMAX 3, EPSL = EPSU = 1e-9), timed (minimum of --repeat);
    at every point the direct spectrum of the base helix (the first 18 components) must
    have the eigenvalue i lam_i: max |lam - i lam_i| and max |Re lam| are printed.
(b) AUTO-07p (Debian, OMP_NUM_THREADS = 1, its numpy<1.24 venv): the emitted
    rod_eig42.f90 (coathanger.symbolic.generate_auto07p), the same start written as an
    s-file, the same constants and ICP = [omega, B, lam_i], UZSTOP B = 45; omega at B = 45
    compared with coathanger's.  AUTO's time is its run() call (the compile excluded).

    python benchmarks/hopf_loci.py [--repeat 2] [--no-auto] [--json out/hopf_loci.json]
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import _auto07p  # noqa: E402
from _common import write_json  # noqa: E402

from coathanger.rod import loci  # noqa: E402

GAMMA, B_START, B_STOP = 0.05, 35.0, 45.0
RUN = {"DS": 0.2, "DSMAX": 3.0, "NMX": 400, "NPR": 1}


def start():
    """The start of the Hopf locus: b1 at B_START with its Hopf eigenpair, as a rod_eig42 solution.

    Returns
    -------
    Solution
        The extended start (:func:`coathanger.rod.loci.extended_start`).
    """
    (w, lam), = loci.hopf_points_at_B(B_START, GAMMA, [2.0, 3.0])
    base = loci.b1_solution(w, B_START, gamma=GAMMA)
    sp = loci.rod_spectrum(base, 6, loci.SHIFT, eigenfunctions=True)
    k = int(np.argmin(np.abs(sp.eigenvalues - lam)))
    return loci.extended_start(base, sp.eigenvalues[k], sp.eigenfunctions[k])


def constants():
    """The locus's engine constants: coathanger.rod.loci's, with EPSL = EPSU = 1e-9.

    Returns
    -------
    dict
        The constants.
    """
    return {**loci.CONSTANTS, "EPSL": 1e-9, "EPSU": 1e-9}


def ours(st, repeat):
    """coathanger's locus to B_STOP: the best wall time, and the direct spectrum checked along it.

    Parameters
    ----------
    st : Solution
        The start (:func:`start`).
    repeat : int
        How many timed runs.

    Returns
    -------
    dict
        'seconds', 'points', 'seconds_per_point', 'end_type', 'omega_at_B_stop',
        'lam_i_at_B_stop', 'max_dist_to_direct_eigenvalue', 'max_abs_re_direct'.
    """
    from coathanger.runner import run
    best, br = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        d = run(st, problem=loci.PROBLEM, ICP=["omega", "B", "lam_i"], UZSTOP={"B": [B_STOP]},
                **RUN, **constants())
        best = min(best, time.perf_counter() - t0)
        br = d[0]
    end = br.solutions[-1]
    worst_d, worst_re = 0.0, 0.0
    for s in br.solutions:
        li = float(s.parameter("lam_i"))
        lam = loci.rod_spectrum(loci.base_solution(s), 4, 1j * li + 0.05).eigenvalues
        k = int(np.argmin(np.abs(lam - 1j * li)))
        worst_d, worst_re = max(worst_d, abs(lam[k] - 1j * li)), max(worst_re, abs(lam[k].real))
    n = int(len(br.pt))
    out = {"seconds": best, "points": n, "seconds_per_point": best / n, "end_type": end.ty_name,
           "omega_at_B_stop": float(end.parameter("omega")), "lam_i_at_B_stop": float(end.parameter("lam_i")),
           "max_dist_to_direct_eigenvalue": worst_d, "max_abs_re_direct": worst_re}
    print(f"  coathanger: {n} points in {best:.2f} s ({1e3 * best / n:.0f} ms/point); "
          f"omega(B = {B_STOP:g}) = {out['omega_at_B_stop']:.10f}; direct spectrum along the locus: "
          f"max |lam - i lam_i| = {worst_d:.1e}, max |Re lam| = {worst_re:.1e}", flush=True)
    return out


def auto(st, repeat):
    """AUTO-07p's locus from the same start, on the equations coathanger emits.

    Parameters
    ----------
    st : Solution
        The start (written to AUTO's s-file).
    repeat : int
        How many timed runs (the build is untimed).

    Returns
    -------
    dict
        'seconds', 'points', 'seconds_per_point', 'end_type', 'omega_at_B_stop',
        'B_end', 'lam_i_at_B_stop', 'total_times', 'workdir'; only 'skipped'
        (why) when AUTO-07p is not available.
    """
    from coathanger.autofiles import write_s
    from coathanger.problems import get_model
    from coathanger.symbolic import auto07p_constants, generate_auto07p
    ok, why = _auto07p.available()
    if not ok:
        print(f"  AUTO-07p skipped: {why}")
        return {"skipped": why}
    m = get_model(loci.PROBLEM)
    c = {k: v for k, v in constants().items() if k in ("NTST", "NCOL", "IAD", "ISP", "ILP", "ISW",
                                                      "EPSL", "EPSU", "EPSS", "ITNW", "NWTN")}
    c.update({"ICP": ["omega", "B", "lam_i"], "IRS": 1, "UZSTOP": {"B": [B_STOP]}, "DS": RUN["DS"],
              "DSMAX": RUN["DSMAX"], "DSMIN": 1e-6, "NMX": RUN["NMX"], "NPR": 1000})
    work = Path(tempfile.mkdtemp(prefix="auto07p-hopf-locus-"))
    (work / f"{m.name}.f90").write_text(generate_auto07p(m))
    (work / f"c.{m.name}").write_text(auto07p_constants(m, c))
    st.label = 1
    write_s(work / "s.start", [st])
    body = f"""
r = _timed(e='{m.name}', c='{m.name}', s='start')
s = r()[-1]
_emit(points=len(r[0]), end=s['TY name'], omega=s['omega'], B=s['B'], lam_i=s['lam_i'])
"""
    _auto07p.run_script(work, body, timeout=1800)          # builds the executable (untimed)
    best = None
    for _ in range(repeat):
        d = _auto07p.run_script(work, body, timeout=1800)
        if best is None or d["runs"][0] < best["runs"][0]:
            best = d
    sec = best["runs"][0]
    out = {"seconds": sec, "points": best["points"], "seconds_per_point": sec / best["points"],
           "end_type": best["end"], "omega_at_B_stop": best["omega"], "B_end": best["B"],
           "lam_i_at_B_stop": best["lam_i"], "total_times": best["total_times"], "workdir": str(work)}
    print(f"  AUTO-07p:   {best['points']} points in {sec:.2f} s ({1e3 * sec / best['points']:.0f} ms/point); "
          f"omega(B = {best['B']:g}) = {best['omega']:.10f} ({best['end']})", flush=True)
    return out


def main(argv=None):
    """Run the benchmark and print its lines.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``): --repeat, --no-auto, --json.
    """
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeat", type=int, default=2)
    p.add_argument("--no-auto", action="store_true")
    p.add_argument("--json")
    a = p.parse_args(argv)
    warnings.simplefilter("ignore")
    print(f"Hopf locus, gamma = {GAMMA}, B = {B_START} -> {B_STOP} (rod_eig42, NTST {loci.NTST}, "
          f"NCOL {loci.NCOL})", flush=True)
    st = start()
    out = {"coathanger": ours(st, a.repeat)}
    if not a.no_auto:
        out["auto07p"] = auto(st, a.repeat)
        if "seconds" in out["auto07p"]:
            o, x = out["coathanger"], out["auto07p"]
            out["omega_difference"] = abs(o["omega_at_B_stop"] - x["omega_at_B_stop"])
            out["ratio_auto_over_coathanger_per_point"] = x["seconds_per_point"] / o["seconds_per_point"]
            print(f"  |omega_ours - omega_AUTO| at B = {B_STOP:g}: {out['omega_difference']:.1e}; "
                  f"AUTO / coathanger per point: {out['ratio_auto_over_coathanger_per_point']:.2f}")
    if a.json:
        write_json(a.json, out)


if __name__ == "__main__":
    main()
