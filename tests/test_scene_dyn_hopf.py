"""Scene dyn_hopf on a tiny setting: the JSON's layout, the Hopf point, decay below and growth above it."""

import importlib
import json

import numpy as np
import pytest

TINY = {"NTST": 16, "NCOL": 6, "dt": 0.05, "readings": ("kappa1",), "offsets": (0.3, 0.6),
        "t_end": 6.0, "amplitude": 1e-3, "below": 0.3, "t_below": 4.0}


@pytest.fixture(scope="module")
def scene():
    mod = importlib.import_module("coathanger.scenes.dyn_hopf")
    return mod, json.loads(json.dumps(mod.compute(dict(TINY)), default=float))


def test_json_layout(scene):
    _, res = scene
    assert res["B"] == 35.0 and res["gamma"] == 0.05
    assert [r["name"] for r in res["readings"]] == ["kappa1"]
    r = res["readings"][0]
    assert r["LINBC"] == 1 and len(r["lambda_H"]) == 2
    assert [run["delta"] for run in r["runs"]] == [0.3, 0.6]
    for run in r["runs"]:
        assert run["omega"] == pytest.approx(r["omega_H"] + run["delta"], rel=1e-14)
        assert len(run["t"]) == len(run["A"]) > 100
        assert len(run["envelope_t"]) == len(run["envelope"]) >= 2
        assert run["status"] == "completed" and isinstance(run["saturated"], bool)
    assert "exponent" in r and "prefactor" in r
    assert len(r["below"]["t"]) == len(r["below"]["A"])


def test_the_hopf_point_is_a_crossing_of_the_axis(scene):
    """The secant's omega_H has Re lambda = 0 to the spectrum's accuracy, Im lambda the pair's."""
    _, res = scene
    lam = complex(*res["readings"][0]["lambda_H"])
    assert abs(lam.real) < 1e-8 * abs(lam) and lam.imag > 3


def test_below_the_hopf_the_perturbation_decays_at_the_spectrum_rate(scene):
    """A 1e-6 perturbation along the rightmost mode decays with that eigenvalue (fitted
    through the midpoint rule's multiplier) to 1e-3 relative."""
    _, res = scene
    b = res["readings"][0]["below"]
    lam, fit = complex(*b["lambda"]), complex(*b["fit"])
    assert lam.real < 0
    assert abs(fit - lam) < 1e-3 * abs(lam), (fit, lam)
    assert abs(fit.real - lam.real) < 1e-3 * abs(lam.real), (fit, lam)
    assert b["A"][-1] < b["A"][0]


def test_above_the_hopf_the_perturbation_grows(scene):
    _, res = scene
    for run in res["readings"][0]["runs"]:
        lam = complex(*run["lambda"])
        assert lam.real > 0
        E = np.array(run["envelope"])
        assert E[-1] > E[0]


def test_bad_setting_is_refused():
    mod = importlib.import_module("coathanger.scenes.dyn_hopf")
    from coathanger.scenes import _scene
    with pytest.raises(ValueError, match="readings"):
        _scene.parse_settings(["readings=kappa2"], mod.SETTINGS)
    with pytest.raises(ValueError, match="offsets"):
        _scene.parse_settings(["offsets=a,b"], mod.SETTINGS)
