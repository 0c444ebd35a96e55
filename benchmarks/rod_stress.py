#!/usr/bin/env python3
"""Stress runs of the rod (the issue's list), each checked against Appendix B:
runs and prints the cases of tests/rod_stress_cases.py (where they are defined,
beside tests/test_rod_stress.py, which asserts on them).

    python benchmarks/rod_stress.py                 # everything (a few minutes)
    python benchmarks/rod_stress.py --only whirl tension --json out/rod_stress.json
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from _common import write_json  # noqa: E402
from rod_stress_cases import (_t, anisotropy, b1_at, b6_far, errors, ntst_scan, straight,  # noqa: E402
                              tension, tolerances, whirl, whirl_bp)

CASES = {"b6_far": b6_far, "whirl": whirl, "whirl_bp": whirl_bp, "anisotropy": anisotropy,
         "tension": tension, "tolerances": tolerances, "ntst": ntst_scan, "errors": errors}


# ---------------------------------------------------------------------------
# printing
# ---------------------------------------------------------------------------

def _p(x, f=".2e"):
    return "-" if x is None else format(x, f)


def report(name, r):
    """Print one case's result.

    Parameters
    ----------
    name : str
        The case (a key of CASES).
    r : dict
        What the case returned.
    """
    print(f"\n== {name}")
    if name == "b6_far":
        print(f"  b6 from BP6 = {r['BP6']:.6f} to B = {r['B_end']:.1f} ({r['B_end_over_BP6']:.2f} x BP6), "
              f"{r['steps']} steps, {r['engine']:.2f} s engine; max | r - r_6(B) | = {r['err']:.2e}; "
              f"6 pi r at the end = {r['r_end_times_6pi']:.6f} (exact {r['r_end_exact_times_6pi']:.6f}); "
              f"closest other curve {r['other']:.2e}; {r['warnings'] or 'no warnings'}")
    elif name == "whirl":
        for k in ("rod", "rod_int"):
            x = r[k]
            print(f"  b1 (B = {r['B']}) in omega, {k}: to omega = {x['omega_end']:.3f} ({x['end']}), {x['steps']} steps, "
                  f"max | r - r_1(B, omega) | = {x['err']:.2e}, pi r at the end = {x['r_end_times_pi']:.6f} "
                  f"(exact {x['exact_r_end_times_pi']:.6f}); BPs at omega = {['%.6f' % w for w in x['bps']]}")
        for k, x in r.items():
            if k.startswith("straight_"):
                print(f"  {k}: BPs at omega = {['%.6f' % w for w in x['bps']]}; formula (B) for n = "
                      + ", ".join(f"{n}: {w:.6f}" for n, w in x["formula"].items()))
    elif name == "whirl_bp":
        print(f"  shooting (independent): det of the linearised rod/ENDBC=1 BVP along the exact b1 helix "
              f"vanishes at omega* = {r['omega_star_shooting']:.8f}")
        for w, row in r["relative_smallest_sv"].items():
            print(f"    omega = {w}: smallest/largest singular value, endbc 0/1/2/int: "
                  + ", ".join(f"{k}: {v:.1e}" for k, v in row.items()))
        if "second_branch" in r:
            print(f"  kernel int(dy) = {r['kernel_int_dy']:.3f} (a non-centring mode); second branch (solve_bvp):")
            for s in r["second_branch"]:
                print(f"    omega = {s['omega']:.5f} (start helix + {s['eps']:+g} kernel): int y = {s['int_y']:+.3e}, "
                      f"r0 = {s['r0']:.8f} vs helix {s['r_helix']:.8f}, F(1).e2 = {s['F_e2_1']:+.2e}")
        for x in r["coathanger_located"]:
            print(f"  coathanger, {x['weights']} THL/THU, NWTN={x['NWTN']}, DSMAX={x['DSMAX']}: BP at omega = "
                  f"{['%.7f' % w for w in x['omega_bp']]}")
        for k, s in r.get("switch", {}).items():
            where = "the non-centred branch" if s["max_abs_y0_plus_y1"] > 1e-6 else "back on the centred helix"
            print(f"  ISW=-1 at the BP found with {k} weights (omega = {s['omega_bp']:.6f}): 20 steps to omega = "
                  f"{s['omega_end']:.4f}, max | r - helix | = {s['err_vs_helix']:.1e}, max |y(0)+y(1)| = "
                  f"{s['max_abs_y0_plus_y1']:.1e}: {where}")
    elif name == "anisotropy":
        for R, x in r.items():
            print(f"  R = {R}: BP1..{x['found']} rel. error vs (n pi)^3 sqrt(R): {[_p(e) for e in x['rel_err']]}")
    elif name == "tension":
        for k in ("B0_down", "B0_up"):
            x = r[k]
            print(f"  B = 0, T continued {k[3:]} to {x['T_end']:.1f}: {x['steps']} steps, BPs {x['bps']}")
        print(f"  Euler loads -(n pi)^2 = {['%.6f' % v for v in r['euler'].values()]}; formula B_n(T) there "
              f"= {[_p(v, '.1e') for v in r['formula_at_euler'].values()]}, B_-n(T) = "
              f"{[_p(v, '.1e') for v in r['formula_minus_n_at_euler'].values()]} (double root)")
        for n, s in r["B0_smallest_sv_at_euler"].items():
            print(f"    shooting matrix at B = 0, T = -({n} pi)^2: three smallest relative singular values {[_p(v, '.1e') for v in s]}")
        for k in ("B1_dsmax0.05", "B1_dsmax2"):
            if k in r:
                x = r[k]
                print(f"  B = 1, DSMAX = {k.split('dsmax')[1]}: BPs at T = {['%.6f' % v for v in x['bps']]}"
                      + (f"; predicted (n, -n) {['%.6f' % v for v in x['predicted']]}, errors "
                         f"{[_p(e) for e in x['err']] if x.get('err') else '-'}" if "predicted" in x else ""))
        for T in (-5.0, 20.0):
            x = r[f"B_at_T{T:g}"]
            print(f"  straight rod in B at T = {T:g}: BP rel. errors vs formula (B): {[_p(e) for e in x['rel_err']]}")
    elif name == "tolerances":
        for eps, x in r.items():
            bad = {n: b.get("message") for n, b in x["branches"].items() if not b.get("reached", False)}
            print(f"  EPSL = EPSU = {eps:.0e}: complete={x['complete']}, {x['steps']} steps, {x['engine']:.2f} s engine, "
                  f"max r error {_p(x['max_err'])}; straight {x['straight']['end']} with {x['straight']['bps']} BPs"
                  + (f"; failed: {bad}" if bad else ""))
            for m in x["messages"][:2]:
                print(f"      warning: {m[:160]}")
    elif name == "ntst":
        print(f"  {'NCOL':>4} {'NTST':>4} {'r error':>9} {'BP1 err':>9} {'b1 s':>7} {'straight s':>10}")
        for x in r:
            print(f"  {x['NCOL']:>4} {x['NTST']:>4} {x['r_err']:>9.2e} {x['bp_err']:>9.2e} "
                  f"{x['engine_b1']:>7.3f} {x['engine_straight']:>10.3f}")
    elif name == "errors":
        for k, x in r.items():
            print(f"  {k}: {x and x['type']}: {x and x['message']}")


def main(argv=None):
    """Run the cases (all, or those of --only) and print their results.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``): --only, --json.

    Returns
    -------
    dict
        The results by case, with the git state.
    """
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--only", nargs="*", choices=list(CASES), help="run only these cases")
    p.add_argument("--json", metavar="PATH")
    a = p.parse_args(argv)
    names = a.only or list(CASES)
    from rod_work_precision import git_state
    out = {"git": git_state()}
    shared = {}
    for name in names:
        t0 = _t()
        if name in ("b6_far",):
            shared.setdefault("st6", straight(6))
            r = CASES[name](shared["st6"])
        elif name in ("whirl", "whirl_bp"):
            shared.setdefault("s35", b1_at(35.0))
            r = CASES[name](s35=shared["s35"])
        else:
            r = CASES[name]()
        out[name] = r
        report(name, r)
        print(f"  ({_t() - t0:.1f} s)")
    if a.json:
        write_json(a.json, out)
    return out


if __name__ == "__main__":
    main()
