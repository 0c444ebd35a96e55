"""AUTO-07p constants files: parsing, defaults, errors, validation, overrides.

Demo constants files of AUTO-07p are embedded below; when the environment
variable COATHANGER_AUTO07P_SRC points to an AUTO-07p source tree (with its
demos/ folder), every demo constants file there is parsed too.  When Debian's
auto-07p and the AUTO venv (tools/setup_auto07p_venv.sh) are installed,
AUTO's own parseC reads the same files and must agree.
"""

import glob
import os

import pytest

from coathanger.constants import (ALL_KEYS, IGNORED_KEYS, OWN_KEYS,
                                  Constants, ConstantsError, parse_constants,
                                  parse_override, parse_overrides,
                                  read_constants, validate, write_constants)

from auto07p import run_python

# ---------------------------------------------------------------- demo files
DEMOS = {
    "c.exp": """\
unames = {1: 'u', 2: 'v'}
parnames = {1: 'lambda'}
NDIM=   2, IPS =   4, IRS =   0, ILP =   1
ICP =  ['lambda']
NTST=  10, NCOL=   4, IAD =   3, ISP =   1, ISW = 1, IPLT= 3, NBC= 2, NINT= 0
NMX=  100, NPR=  100, MXBF=  10, IID =   2, ITMX= 8, ITNW= 5, NWTN= 3, JAC= 0
EPSL= 1e-07, EPSU = 1e-07, EPSS =0.0001
DS  =  0.01, DSMIN= 0.001, DSMAX=   0.2, IADS=   1
NPAR = 1, THL =  {}, THU =  {}
UZR =  {'lambda': [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]}
""",
    "c.exp.2": """\
NDIM=   2, IPS =   4, IRS =  15, ILP =   1
ICP =  ['lambda']
NTST=  20, NCOL=   4, IAD =   3, ISP =   1, ISW = 1, IPLT= 3, NBC= 2, NINT= 0
NMX=  100, NPR=  100, MXBF=  10, IID =   2, ITMX= 8, ITNW= 5, NWTN= 3, JAC= 0
EPSL= 1e-07, EPSU = 1e-07, EPSS =0.0001
DS  =  0.01, DSMIN= 0.001, DSMAX=   0.2, IADS=   1
NPAR = 1, THL =  {}, THU =  {}
UZR =  {'lambda': [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]}
""",
    "c.bvp": """\
NDIM=   2, IPS =   4, IRS =   0, ILP =   1
ICP =  [1, 2]
NTST=  20, NCOL=   4, IAD =   3, ISP =   2, ISW = 1, IPLT= 0, NBC= 2, NINT= 1
NMX=  200, NPR=  200, MXBF=  10, IID =   2, ITMX= 8, ITNW= 5, NWTN= 3, JAC= 0
EPSL= 1e-07, EPSU = 1e-07, EPSS = 1e-05
DS  =   0.2, DSMIN= 0.001, DSMAX=   0.2, IADS=   1
NPAR = 2, THL =  {}, THU =  {}
UZSTOP = {1: [0.0, 5.5]}
""",
    "c.bvp.2": """\
NDIM=   2, IPS =   4, IRS =   2, ILP =   1
ICP =  [1, 2]
NTST=  20, NCOL=   4, IAD =   3, ISP =   2, ISW =-1, IPLT= 0, NBC= 2, NINT= 1
NMX=  200, NPR=  200, MXBF=  10, IID =   2, ITMX= 8, ITNW= 5, NWTN= 3, JAC= 0
EPSL= 1e-07, EPSU = 1e-07, EPSS = 1e-05
DS  =   0.2, DSMIN= 0.001, DSMAX=  10.0, IADS=   1
NPAR = 2, THL =  {}, THU =  {}
UZR =  {2: [-3.0, -6.0, 3.0, 6.0]}
UZSTOP={1: [0.0, 5.5], 2: [-9.0, 9.0]}
""",
    # demos/fnc/attr/c.attr: a dict spanning two lines, STOP, gaps in parnames
    "c.attr": """\
unames = {1:'v', 2:'h', 3:'s'}
parnames = {1: 'epsilon', 2: 'gamma', 3: 'delta',
 4: 'va0', 5: 'sa1', 6: 'sa0', 7: 'ha0', 8: 'va1', 9: 'ha1', 11: 'Ta'}
NDIM=   3, IPS =   4, IRS =   0, ILP =   0
ICP =  ['Ta', 'va0', 'sa0', 'ha0']
NTST= 100, NCOL=   4, IAD =   3, ISP =   1, ISW = 1, IPLT= 0, NBC= 6, NINT= 0
NMX=  1200, NPR= 1200, MXBF=   0, IID =   2, ITMX= 8, ITNW= 5, NWTN= 3, JAC= 0
EPSL= 1e-09, EPSU = 1e-09, EPSS = 1e-07
DS  = 0.1, DSMIN= 5e-05, DSMAX=  10.0, IADS=   1
NPAR = 11, THL =  {}, THU =  {}
UZR =  {'sa0': 0.6}, STOP = ['UZ1']
""",
    # the manual's "default AUTO constants file" (every key, with comments)
    "c.default": """\
# Default AUTO Constants file
e = '', s='', dat='', sv=''
unames = {}, parnames = {}
U = {}, PAR = {}
NDIM=   2, IPS =   1, IRS =   0, ILP =   1
ICP =  [1]
NTST=  20, NCOL=   4, IAD =   3, ISP =   2, ISW = 1, IPLT= 0, NBC= 0, NINT= 0
NMX=    0, NPR=    0, MXBF=  10, IID =   2, ITMX= 9, ITNW= 5, NWTN= 3, JAC= 0
EPSL= 1e-07, EPSU = 1e-07, EPSS = 1e-05
DS  =  0.01, DSMIN= 0.005, DSMAX=   0.1, IADS=   1
NPAR=  36, THL =  {}, THU =  {}
RL0=-1.7976e+308, RL1=1.7976e+308, A0=-1.7976e+308, A1=1.7976e+308,
UZR = {}, UZSTOP = {}, SP = [], STOP = []
IIS = 3, IBR=0, LAB=0, TY=''
NUNSTAB = -1, NSTAB = -1, IEQUIB = 1, ITWIST = 0, ISTART = 5
IREV = [], IFIXED = [], IPSI = []
""",
    # AUTO's old numeric format (fixed lines, trailing comments)
    "c.old": """\
2 4 0 1                 NDIM,IPS,IRS,ILP
1 1                     NICP,(ICP(I),I=1 NICP)
10 4 3 1 1 3 2 0        NTST,NCOL,IAD,ISP,ISW,IPLT,NBC,NINT
100 -1e10 1e10 0 1e10   NMX,RL0,RL1,A0,A1
100 10 2 8 5 3 0        NPR,MXBF,IID,ITMX,ITNW,NWTN,JAC
1e-7 1e-7 1e-4          EPSL,EPSU,EPSS
0.01 0.001 0.2 1        DS,DSMIN,DSMAX,IADS
0                       NTHL,(/,I,THL(I)),I=1,NTHL)
0                       NTHU,(/,I,THU(I)),I=1,NTHU)
2                       NUZR,(/,I,PAR(I)),I=1,NUZR)
1 0.5
1 1.0
""",
}


@pytest.fixture
def demo_dir(tmp_path):
    for name, text in DEMOS.items():
        (tmp_path / name).write_text(text)
    return tmp_path


def test_every_embedded_demo_parses(demo_dir):
    for name in DEMOS:
        c = read_constants(demo_dir / name)
        assert c.source.endswith(name)
        assert c["NDIM"] in (2, 3)


def test_exp_values(demo_dir):
    c = read_constants(demo_dir / "c.exp")
    assert c["NDIM"] == 2 and c["IPS"] == 4 and c["NTST"] == 10
    assert c["ICP"] == ["lambda"]
    assert c["UZR"] == {"lambda": [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]}
    assert c["unames"] == {1: "u", 2: "v"} and c["parnames"] == {1: "lambda"}
    assert c["EPSS"] == 1e-4 and c["DSMAX"] == 0.2
    assert c["THL"] == {} and c["NPAR"] == 1
    # not in the file: AUTO's defaults
    assert c.is_set("EPSL")
    assert not c.is_set("UZSTOP") and c["UZSTOP"] == {}
    assert c["IIS"] == 3 and c["SP"] == []
    assert c.line_of("NTST") == 5


def test_multiline_value_and_gaps(demo_dir):
    c = read_constants(demo_dir / "c.attr")
    assert c["parnames"][11] == "Ta" and len(c["parnames"]) == 10
    assert c["UZR"] == {"sa0": [0.6]} and c["STOP"] == ["UZ1"]
    v = validate(c, ndim=3, nbc=6, nint=0, npar=11)
    assert v["ICP"] == [11, 4, 6, 7]
    assert v["UZR"] == {6: [0.6]}


def test_old_format(demo_dir):
    c = read_constants(demo_dir / "c.old")
    assert c["NDIM"] == 2 and c["IPS"] == 4 and c["ICP"] == [1]
    assert c["NTST"] == 10 and c["IPLT"] == 3 and c["NBC"] == 2
    assert c["RL0"] == -1e10 and c["DSMAX"] == 0.2 and c["IADS"] == 1
    assert c["UZR"] == {1: [0.5, 1.0]}


def test_defaults_are_autos(demo_dir):
    c = Constants()
    expected = {"NDIM": 2, "IPS": 1, "IRS": 0, "ILP": 1, "ICP": [1],
                "NTST": 20, "NCOL": 4, "IAD": 3, "ISP": 2, "ISW": 1,
                "IPLT": 0, "NBC": 0, "NINT": 0, "NMX": 0, "NPR": 0,
                "MXBF": 10, "IID": 2, "ITMX": 9, "ITNW": 5, "NWTN": 3,
                "JAC": 0, "EPSL": 1e-7, "EPSU": 1e-7, "EPSS": 1e-5,
                "DS": 0.01, "DSMIN": 0.005, "DSMAX": 0.1, "IADS": 1,
                "NPAR": 36, "IIS": 3, "IBR": 0, "LAB": 0, "TY": "",
                "NUNSTAB": -1, "NSTAB": -1, "IEQUIB": 1, "ITWIST": 0,
                "ISTART": 5}
    for k, v in expected.items():
        assert c[k] == v, k
    assert c["RL0"] < -1e308 and c["A1"] > 1e308
    # the manual's default file gives the same values
    d = read_constants(demo_dir / "c.default")
    for k in expected:
        assert d[k] == c[k], k
    # it lists every key but coathanger's own (NEIG)
    assert set(d.explicit()) == set(ALL_KEYS) - set(OWN_KEYS)
    assert dict(c) == {k: c[k] for k in ALL_KEYS}
    # mutable defaults are not shared
    c["ICP"].append(5)
    assert Constants()["ICP"] == [1]


def test_ignored_keys_are_accepted():
    c = parse_constants("NUNSTAB=1, NSTAB=1, IEQUIB=0, ITWIST=1, ISTART=4,"
                        " IREV=[1], IFIXED=[2, 3], IPSI=[]")
    assert set(c.ignored()) == IGNORED_KEYS
    assert c["IFIXED"] == [2, 3]


@pytest.mark.parametrize("bad,suggest", [("NTSt", "NTST"),
                                         ("DSMAXX", "DSMAX"),
                                         ("ntst", "NTST"),
                                         ("UZSTP", "UZSTOP"),
                                         ("parname", "parnames")])
def test_misspelt_key_names_key_file_and_suggestion(tmp_path, bad, suggest):
    p = tmp_path / "c.mine"
    p.write_text(f"NDIM=2, IPS=4\n{bad} = 10\n")
    with pytest.raises(ConstantsError) as ei:
        read_constants(p)
    msg = str(ei.value)
    assert repr(bad) in msg and str(p) in msg and repr(suggest) in msg
    assert "line 2" in msg
    assert ei.value.key == bad and ei.value.source == str(p)


def test_unknown_key_without_suggestion():
    with pytest.raises(ConstantsError, match="'FOO'.*not a key AUTO"):
        parse_constants("FOO = 1", source="c.x")


@pytest.mark.parametrize("text,key", [("NTST = 1.5", "NTST"),
                                      ("ICP = [1,", "ICP"),
                                      ("UZR = {1: [1, 2]", "UZR"),
                                      ("DS = 'abc'", "DS"),
                                      ("unames = {'a': 'u'}", "unames"),
                                      ("NDIM 2", "NDIM")])
def test_bad_values(text, key):
    with pytest.raises(ConstantsError) as ei:
        parse_constants(text, source="c.bad")
    assert key in str(ei.value) and "c.bad" in str(ei.value)


def test_auto_syntax_beyond_python_literals():
    c = parse_constants("EPSL = 1.0d-8, ICP = [lambda 2], "
                        "THL = {PAR(1): 0.0}, IRS = 'UZ1'  # comment\n"
                        "! a comment line\n_ skipped by AUTO's parser\n"
                        "UZR = {\n  'lambda': [1, 2]  # values\n}\n")
    assert c["EPSL"] == 1e-8
    assert c["ICP"] == ["lambda", 2]
    assert c["THL"] == {"PAR(1)": 0.0}
    assert c["IRS"] == "UZ1"
    assert c["UZR"] == {"lambda": [1.0, 2.0]}


def test_validate_resolves_names():
    c = parse_constants("NDIM=2, NBC=2, NINT=1, ICP=['mu', 'PAR(3)', 2], "
                        "UZR={'mu': [1, 2], '-nu': 5}, UZSTOP={'PAR(3)': 9},"
                        " THL={'nu': 0}, THU={'v': 0.5}, PAR={3: 1.5}",
                        source="c.t")
    v = validate(c, ndim=2, nbc=2, nint=1, npar=3,
                 parnames={1: "mu", 2: "nu"}, unames=["u", "v"])
    assert v["ICP"] == [1, 3, 2]
    assert v["UZR"] == {1: [1.0, 2.0]}
    assert v["UZSTOP"] == {3: [9.0], 2: [5.0]}      # '-nu' means stop
    assert v["THL"] == {2: 0.0} and v["THU"] == {2: 0.5}
    assert v["PAR"] == {3: 1.5}
    assert v["parnames"] == {1: "mu", 2: "nu"}
    assert v["unames"] == {1: "u", 2: "v"}
    assert v["NPAR"] == 3 and v["IPS"] == 4


def test_validate_fills_problem_dimensions():
    v = validate(parse_constants("ICP=[1]"), ndim=2, nbc=2, nint=0, npar=1)
    assert (v["NDIM"], v["NBC"], v["NINT"], v["NPAR"]) == (2, 2, 0, 1)


def test_ndim_mismatch_names_both_values(demo_dir):
    c = read_constants(demo_dir / "c.exp")
    with pytest.raises(ConstantsError) as ei:
        validate(c, ndim=3, nbc=2, nint=0, npar=1)
    msg = str(ei.value)
    assert "NDIM = 2" in msg and "NDIM = 3" in msg and "c.exp" in msg
    assert (ei.value.key, ei.value.value, ei.value.expected) == ("NDIM", 2, 3)


@pytest.mark.parametrize("key,kw", [("NBC", dict(nbc=3)),
                                    ("NINT", dict(nint=1))])
def test_nbc_nint_mismatch(demo_dir, key, kw):
    args = dict(ndim=2, nbc=2, nint=0, npar=1)
    args.update(kw)
    with pytest.raises(ConstantsError) as ei:
        validate(read_constants(demo_dir / "c.exp"), **args)
    assert ei.value.key == key and "c.exp" in str(ei.value)


def test_icp_unknown_name_and_range():
    with pytest.raises(ConstantsError, match="ICP.*'omega'.*'lambda'"):
        validate(parse_constants("ICP=['omega']", "c.a"), 2, 2, 0, 1,
                 parnames={1: "lambda"})
    with pytest.raises(ConstantsError, match=r"ICP entry 4 .*1\.\.3"):
        validate(parse_constants("ICP=[4]", "c.a"), 2, 2, 0, 3)
    with pytest.raises(ConstantsError, match="UZR.*'kappa'"):
        validate(parse_constants("UZR={'kappa': 1}", "c.a"), 2, 2, 0, 1)
    with pytest.raises(ConstantsError, match="THU.*'w'"):
        validate(parse_constants("THU={'w': 1}", "c.a"), 2, 2, 0, 1,
                 unames={1: "u", 2: "v"})


def test_too_few_free_parameters(demo_dir):
    c = read_constants(demo_dir / "c.bvp").updated(ICP=[1])
    with pytest.raises(ConstantsError) as ei:
        validate(c, ndim=2, nbc=2, nint=1, npar=2)
    msg = str(ei.value)
    assert "ICP" in msg and "NBC + NINT - NDIM + 1" in msg and "2" in msg
    assert "c.bvp" in msg and ei.value.expected == 2
    with pytest.raises(ConstantsError, match="twice"):
        validate(c.updated(ICP=[1, 1]), ndim=2, nbc=2, nint=1, npar=2)
    # extra ICP entries (printed only) are fine
    v = validate(c.updated(ICP=[1, 2]), ndim=2, nbc=2, nint=1, npar=2)
    assert v["ICP"] == [1, 2]


def test_other_checks():
    with pytest.raises(ConstantsError, match="IPS = 1"):
        validate(parse_constants("IPS=1"), 2, 2, 0, 1)
    with pytest.raises(ConstantsError, match="NPAR = 1.*3"):
        validate(parse_constants("NPAR=1"), 2, 2, 0, 3)
    with pytest.raises(ConstantsError, match="NCOL"):
        validate(parse_constants("NCOL=9"), 2, 2, 0, 1)
    with pytest.raises(ConstantsError, match="STOP.*'XX1'"):
        validate(parse_constants("STOP=['XX1']"), 2, 2, 0, 1)
    with pytest.raises(ConstantsError, match="parnames"):
        validate(parse_constants("parnames={1: 'a'}"), 2, 2, 0, 1,
                 parnames={1: "b"})


def test_overrides():
    assert parse_override("UZR={2: [3.0]}") == ("UZR", {2: [3.0]})
    assert parse_override("IRS=2") == ("IRS", 2)
    assert parse_override("ICP=[1, 'omega']") == ("ICP", [1, "omega"])
    assert parse_override("IRS=UZ1") == ("IRS", "UZ1")
    assert parse_override(" NTST = 50 ") == ("NTST", 50)
    assert parse_override("THL={'PAR(11)': 0}") == ("THL", {"PAR(11)": 0.0})
    assert parse_override("DS=-") == ("DS", "-")
    assert parse_overrides(["NTST=5", "NTST=6", "DS=0.1"]) == \
        {"NTST": 6, "DS": 0.1}


@pytest.mark.parametrize("text,match", [
    ("NTST", "expected KEY=VALUE"), ("=5", "expected KEY=VALUE"),
    ("NTST=", "no value"), ("NTSX=5", "did you mean 'NTST'"),
    ("UZR={2: [3.0]", "bad value for UZR"), ("NTST=abc", "bad value for NTST"),
    ("ICP=[]", "bad value for ICP")])
def test_bad_override_syntax(text, match):
    with pytest.raises(ConstantsError, match=match) as ei:
        parse_override(text)
    assert "<command line>" in str(ei.value)


def test_updated_validates_and_reverses_ds(demo_dir):
    c = read_constants(demo_dir / "c.exp")
    d = c.updated(NTST=20, DS="-")
    assert d["NTST"] == 20 and d["DS"] == -0.01 and c["NTST"] == 10
    assert d.source == c.source
    with pytest.raises(ConstantsError, match="'NTSTT'.*'NTST'"):
        c.updated(NTSTT=1)
    with pytest.raises(ConstantsError, match="NMX"):
        c.updated(NMX="many")


def test_write_and_read_back(tmp_path, demo_dir):
    for name in DEMOS:
        c = read_constants(demo_dir / name)
        p = tmp_path / ("w." + name)
        write_constants(p, c)
        assert read_constants(p).explicit() == c.explicit(), name


def test_c_prefix_lookup(demo_dir):
    assert read_constants(demo_dir / "exp")["NTST"] == 10


# ------------------------------------------- AUTO's demos and AUTO's parser
def _auto_demo_files():
    root = os.environ.get("COATHANGER_AUTO07P_SRC")
    if not root:
        return []
    return sorted(glob.glob(os.path.join(root, "demos", "*", "c.*"))
                  + glob.glob(os.path.join(root, "demos", "*", "*", "c.*")))


def test_all_auto_demo_constants_parse():
    files = _auto_demo_files()
    if not files:
        pytest.skip("set COATHANGER_AUTO07P_SRC to an AUTO-07p source tree")
    for f in files:
        read_constants(f)


_PARSEC = """
    from auto import parseC
    out = {}
    for f in sys.argv[1:]:
        c = parseC.parseC(f)
        out[f] = {k: v for k, v in c.items() if v is not None and k != 'new'}
    result(out)
"""


def _norm_auto(key, v):
    if key in ("THL", "THU", "UZR", "UZSTOP", "U", "PAR"):
        out = {}
        for a, b in v:     # AUTO keeps a list of pairs; merge repeats
            if key in ("UZR", "UZSTOP"):
                out.setdefault(str(a), []).extend(
                    b if isinstance(b, list) else [b])
            else:
                out[str(a)] = b
        return out
    if key in ("unames", "parnames"):
        return {str(a): b for a, b in v}
    return v


@pytest.mark.usefixtures("auto07p_python")
def test_agrees_with_autos_parseC(demo_dir):
    files = [str(demo_dir / n) for n in DEMOS] + _auto_demo_files()
    ref = run_python(_PARSEC, *files)
    assert len(ref) == len(files)
    for f in files:
        mine = read_constants(f).explicit()
        auto = ref[f]
        assert set(mine) == set(auto), f
        for k, v in auto.items():
            m = mine[k]
            if isinstance(m, dict):
                m = {str(a): b for a, b in m.items()}
            assert m == _norm_auto(k, v), (f, k)
