"""The options table (coathanger.options) is the one home of every constant.

- constants.py's kinds, defaults and ranges and the engine's keys are the
  table's; validate enforces every range the table gives, naming the key;
- the table agrees with settings.f90 (settings_t's fields, the names
  settings_from_names reads, check_settings' ranges), and a disagreement is
  reported naming the field (the same check fails the build);
- docs/constants.md is the page the table gives;
- the status table agrees with the engine's codes.
"""

import importlib.util
import math
import sys
from pathlib import Path

import pytest

from coathanger import constants, engine, options, status
from coathanger.constants import Constants, ConstantsError, validate

ROOT = Path(__file__).resolve().parents[1]
SETTINGS = (ROOT / "fortran" / "engine" / "settings.f90").read_text(encoding="utf-8")


def _tool():
    spec = importlib.util.spec_from_file_location("check_options", ROOT / "tools" / "check_options.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


check = _tool()


# ------------------------------------------------------------------ one home
def test_constants_are_derived_from_the_table():
    table = [o for o in options.OPTIONS if o.constant]
    assert constants.ALL_KEYS == tuple(o.name for o in table)
    assert constants.KEY_KINDS == {o.name: o.kind for o in table}
    assert constants.DEFAULTS == {o.name: o.default for o in table}
    assert set(constants.OWN_KEYS) == {"NEIG"}
    assert constants.IGNORED_KEYS == {"NUNSTAB", "NSTAB", "IEQUIB", "ITWIST", "ISTART", "IREV", "IFIXED",
                                      "IPSI"}
    # AUTO-07p's values (main.f90 INIT)
    assert (constants.DEFAULTS["NTST"], constants.DEFAULTS["DSMIN"], constants.DEFAULTS["ITMX"],
            constants.DEFAULTS["EPSS"]) == (20, 0.005, 9, 1e-5)
    assert constants.DEFAULTS["RL1"] == -constants.DEFAULTS["RL0"] == sys.float_info.max * 0.99995


def test_the_engine_keys_are_the_tables():
    assert set(engine.INT_KEYS) == {o.name for o in options.OPTIONS if o.engine and o.kind == "int"}
    assert set(engine.REAL_KEYS) == {o.name for o in options.OPTIONS if o.engine and o.kind == "real"}
    # the settings the runner derives are not keys of a file
    assert {"STOP_BP", "STOP_LP"} <= set(engine.INT_KEYS)
    assert not {"STOP_BP", "STOP_LP"} & set(constants.KEY_KINDS)
    assert engine._setting({}, "IPS") == 4 and constants.DEFAULTS["IPS"] == 1


BVP = dict(ndim=2, nbc=2, nint=0, npar=1)


def _too_small():
    for o in options.OPTIONS:
        if o.constant and o.kind == "int" and o.minimum is not None:
            yield o.name, o.minimum - 1
        if o.constant and o.kind == "int" and o.maximum is not None:
            yield o.name, o.maximum + 1
        if o.constant and o.kind == "real" and o.positive:
            yield o.name, 0.0


@pytest.mark.parametrize("key, value", list(_too_small()))
def test_validate_enforces_every_range_of_the_table(key, value):
    c = Constants({"NMX": 10, key: value}, source="c.test")
    with pytest.raises(ConstantsError) as info:
        validate(c, **BVP)
    assert info.value.key == key and f"{key} = " in str(info.value) and "c.test" in str(info.value)


def test_the_range_ends_are_accepted():
    for o in options.OPTIONS:
        if o.constant and o.kind == "int" and o.minimum is not None and o.name != "NCOL":
            validate(Constants({o.name: o.minimum}), **BVP)
    validate(Constants({"NCOL": 2}), **BVP)
    validate(Constants({"NCOL": 7}), **BVP)


RELATION_BREAKERS = {   # constants that break each relation of the table, all else in range
    ("DSMIN", "<=", "DSMAX"): dict(DSMIN=0.2, DSMAX=0.1, DS=0.3),
    ("DSMIN", "<=", "abs(DS)"): dict(DSMIN=0.01, DS=-0.001),
    ("abs(DS)", "<=", "DSMAX"): dict(DS=-0.5, DSMAX=0.1),
    ("RL0", "<", "RL1"): dict(RL0=2.0, RL1=1.0),
    ("A0", "<", "A1"): dict(A0=1.0, A1=1.0),
}


@pytest.mark.parametrize("relation", options.RELATIONS, ids=lambda r: " ".join(r[:3]))
def test_validate_holds_a_file_to_the_relations_the_table_says(relation):
    left, op, right, in_file, _ = relation
    c = Constants(dict(NMX=10, **RELATION_BREAKERS[(left, op, right)]), source="c.test")
    if not in_file:
        validate(c, **BVP)      # the runner clips DS to DSMAX
        return
    with pytest.raises(ConstantsError) as info:
        validate(c, **BVP)
    assert info.value.key in (left, right, "DS") and "c.test" in str(info.value)


def test_every_option_has_a_meaning_and_a_valid_default():
    for o in options.OPTIONS:
        assert o.meaning.strip() and o.kind in options.KIND_MEANINGS, o.name
        if o.kind == "real":
            assert math.isfinite(o.default), o.name
    # the defaults pass the kinds' own checks
    c = Constants({k: constants.DEFAULTS[k] for k in constants.ALL_KEYS})
    assert dict(c) == constants.DEFAULTS


# ------------------------------------------------------------------ against settings.f90
def test_the_table_agrees_with_settings_f90():
    assert check.disagreements(options, SETTINGS) == []
    assert set(check.settings_fields(SETTINGS)) == {k.lower() for k in options.ENGINE_OPTIONS}


@pytest.mark.parametrize("change, field", [
    (("st%ntst < 1", "st%ntst < 2"), "ntst"),                       # a minimum
    (("st%ncol > 7", "st%ncol > 8"), "ncol"),                       # a maximum
    (("st%nmx < 1", "st%nmx < 0"), "nmx"),                          # the engine's own minimum
    ((".not. st%epsu > 0.0_dp", ".not. st%epsu >= 0.0_dp"), "epsu"),  # > 0 for a real
    (("st%rl0 < st%rl1", "st%rl0 <= st%rl1"), "rl0"),               # a relation
    (("abs(st%ds) > st%dsmax", "abs(st%ds) > 2*st%dsmax"), "ds"),   # |DS| <= DSMAX
    (("else if (st%iads < 0) then", "else if (.false.) then"), "iads"),   # a check removed
    (("integer :: neig", "integer :: neig, nfoo"), "nfoo"),         # a field the table lacks
    (("real(dp) :: ds, dsmin,", "real(dp) :: dsmin,"), "ds"),       # a field missing
    (("take_int('NWTN', st%nwtn)", "take_int('NWTN', st%itnw)"), "nwtn"),   # read into another field
    (("; call take_real('EPSS', st%epss)", ""), "EPSS"),           # not read
    ((".not. ieee_is_finite(st%epss) .or. ", ""), "epss"),          # finiteness not checked
    (("call refuse_int('NPR', st%npr", "call refuse_int('NMX', st%npr"), "npr"),   # message names another key
])
def test_a_disagreement_names_the_field(change, field):
    old, new = change
    assert old in SETTINGS
    found = check.disagreements(options, SETTINGS.replace(old, new, 1))
    assert found and all(field in p for p in found), found


def test_the_build_runs_the_check(tmp_path):
    bad = tmp_path / "settings.f90"
    bad.write_text(SETTINGS.replace("st%ntst < 1", "st%ntst < 2"), encoding="utf-8")
    stamp = tmp_path / "stamp"
    assert check.main(["--settings", str(bad), "--stamp", str(stamp)]) == 1 and not stamp.exists()
    assert check.main(["--stamp", str(stamp)]) == 0 and stamp.exists()
    meson = (ROOT / "meson.build").read_text(encoding="utf-8")
    assert "tools/check_options.py" in meson and "build_by_default: true" in meson


def _engine_breakers():
    """(settings, key named) just outside every engine range of the table."""
    for o in options.ENGINE_OPTIONS.values():
        if o.kind == "int" and o.engine_low is not None:
            yield {o.name: o.engine_low - 1}, "STOP" if o.name.startswith("STOP_") else o.name
        if o.kind == "int" and o.maximum is not None:
            yield {o.name: o.maximum + 1}, o.name
        if o.kind == "real" and o.positive:
            yield {o.name: 0.0, **({"DSMIN": 0.0} if o.name == "DSMAX" else {})}, \
                "DSMIN" if o.name == "DSMAX" else o.name
        if o.nonzero:
            yield {o.name: 0.0}, o.name
    for left, op, right, _, in_engine in options.RELATIONS:
        if in_engine:
            yield RELATION_BREAKERS[(left, op, right)], None


@pytest.mark.parametrize("change, key", list(_engine_breakers()), ids=str)
def test_the_engine_refuses_what_the_table_says_it_refuses(change, key):
    from test_engine_contract import run_direct
    branch, stats, status, message = run_direct(**change)
    assert status == engine.STATUS_INPUT, (change, message)
    if key:
        assert message.startswith(key) or (key == "STOP" and "STOP counts" in message), message


def test_the_record_crosses_whole():
    """A run's record reaches Python as the engine's branch_record_t, not copied field by field."""
    core = engine._core_api()
    run = core.coathanger_api.continuation_run()
    assert run.status == 0 and run.record.npoints == 0 and run.record.nsol == 0
    api = (ROOT / "fortran" / "engine" / "api.f90").read_text(encoding="utf-8")
    assert "type(branch_record_t) :: record" in api and "run%record%pt" not in api
    contract = __import__("test_engine_contract")
    branch, stats, status, message = contract.run_direct()
    # NMX points, the steps counted by the record (its last PT), the end labelled and stored
    assert status == engine.STATUS_OK and len(branch) == contract.GOOD["NMX"]
    assert stats.steps == abs(int(branch.pt[-1])) and branch.solutions[-1].label == branch.lab[-1] > 0


# ------------------------------------------------------------------ the documentation
def test_docs_constants_md_is_the_tables_page():
    page = (ROOT / "docs" / "constants.md").read_text(encoding="utf-8")
    assert page == options.constants_markdown(), "run: python tools/check_options.py --write-docs"
    for o in options.OPTIONS:
        assert f"\n| {o.name} | " in page


# ------------------------------------------------------------------ the status table
def test_the_status_tables_agree_with_the_engine():
    assert check.status_disagreements(status) == []
    assert (engine.STATUS_OK, engine.STATUS_MX, engine.STATUS_NAN, engine.STATUS_INPUT,
            engine.STATUS_SINGULAR, engine.STATUS_CANCELLED) == (0, 1, 2, 3, 4, 5)
    assert status.RUN[engine.STATUS_INPUT].bad_input and not status.RUN[engine.STATUS_MX].bad_input
    assert status.SPECTRUM[3].bad_input and status.TIME_STEP[2].bad_input


def test_a_status_disagreement_names_the_code(tmp_path):
    for table in status.TABLES:
        (tmp_path / table.source).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / table.source).write_text((ROOT / table.source).read_text(encoding="utf-8"),
                                             encoding="utf-8")
    path = tmp_path / status.TIME_STEP.source
    path.write_text(path.read_text(encoding="utf-8").replace("step_input = 2", "step_input = 3"),
                    encoding="utf-8")
    assert check.status_disagreements(status, tmp_path) == [
        "fortran/engine/time_stepping.f90: step_input = 3, the status table says 2"]


def test_a_status_message_falls_back_to_its_meaning():
    assert status.RUN.message(engine.STATUS_CANCELLED, b"   ") == "interrupted"
    assert status.RUN.message(engine.STATUS_MX, b"no convergence at DS = 1e-4  ") == \
        "no convergence at DS = 1e-4"
    assert "unknown status 99" in status.SPECTRUM.message(99)
