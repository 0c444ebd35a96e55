"""The coathanger half of benchmarks/rod_dynamics_vs_pyelastica.py at a tiny size (not a timing).

The straight rod under tension T = 10 along its lowest bending and torsion
modes: the frequency fitted from the trajectory converges to Section 5.2's
closed form at order 2 in dt, and equals the implicit midpoint rule's
(2/dt) atan(mu dt/2) of it up to the collocation's error in s.
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import rod_dynamics_vs_pyelastica as bench  # noqa: E402


def test_fit_frequency_of_exact_damped_sinusoids():
    t = np.linspace(0.0, 1.3, 60)
    s = np.linspace(0.0, 1.0, 7)
    for lam in (-0.3 + 11.0j, 0.2 + 4.0j):
        z = np.exp(lam * t + 0.7j)
        q = 0.01 + 1e-5 * (np.outer(z.real, np.sin(np.pi * s)) + np.outer(z.imag, s ** 2))
        assert abs(bench.fit_frequency(t, q) - lam) < 1e-9 * abs(lam)


@pytest.mark.parametrize("mode", bench.MODES)
def test_coathanger_frequency_converges_at_order_two_in_dt(mode):
    period = 2 * math.pi / bench.exact_frequency(mode, 10.0)
    rows = [bench.run_coathanger(mode, T=10.0, dt=period / m, ntst=8, ncol=4, periods=1.5) for m in (25, 50)]
    e = [r["error"] for r in rows]
    order = math.log(e[0] / e[1]) / math.log(2.0)
    # the midpoint rule's phase error (mu dt)^2 / 12 (1 - (mu dt)^2 / 10 + ...): 1.99 here
    assert 1.95 < order < 2.05, (e, order)
    for r in rows:
        # measured 1.6e-10 (bending), 2.2e-11 (torsion) at NTST 8, NCOL 4: the collocation's
        # error in s; the bound leaves 60x for it and the fit's roundoff
        assert abs(r["mu"] - r["midpoint_mu"]) < 1e-8 * r["mu_exact"], r
        assert abs(r["sigma"]) < 1e-8 * r["mu_exact"]      # undamped: no growth or decay


def test_benchmark_runs_and_skips_pyelastica_when_missing(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(bench, "have_pyelastica", lambda: False)
    out = tmp_path / "rod_dynamics.json"
    bench.main(["--modes", "torsion", "--steps-per-period", "25", "--ntst", "8", "--periods", "1.5",
                "--json", str(out)])
    text = capsys.readouterr().out
    assert "load average" in text and "PyElastica: skipped, not installed" in text
    res = json.loads(out.read_text())
    assert res["pyelastica"] == [] and res["pyelastica_skipped"] == "not installed"
    assert len(res["coathanger"]) == 1 and res["coathanger"][0]["error"] < 1e-2
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_simulate_starts_a_torsion_mode_by_its_directors():
    # the torsion mode leaves the centreline in place: sized by its directors (max |d_ij| of the
    # mode = amplitude), and simulate's own linear fit follows the directors
    import coathanger
    mu = bench.exact_frequency("torsion", 10.0)
    K = bench.coathanger_mode_index("torsion", 10.0, 8, 4, 0.002)
    sim = coathanger.simulate("straight", {"T": 10.0}, perturb=K, amplitude=1e-6, t_end=0.2, dt=0.002,
                              constants={"NTST": 8, "NCOL": 4})
    assert sim.summary["status"] == "completed"
    assert np.max(abs(sim.states[:, :, 0:2])) < 1e-15          # x, y stay on the axis
    assert 1e-7 < np.max(abs(sim.states[:, :, 10])) <= 1e-6 * (1 + 1e-6)
    fit = complex(*sim.summary["linear_fit"]["lambda"])
    lam = complex(*sim.summary["linear_fit"]["spectrum"])
    assert abs(lam - 1j * mu) < 1e-6 * mu
    assert abs(fit - lam) < 1e-5 * abs(lam), (fit, lam)
