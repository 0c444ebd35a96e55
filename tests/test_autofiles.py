"""AUTO-07p b./s./d. files and the result objects.

- round trips: coathanger writes, coathanger reads, same numbers to printed
  precision (ES19.10E3: 11 significant digits);
- AUTO-07p's files: when Debian's auto-07p, gfortran and the AUTO venv
  (tools/setup_auto07p_venv.sh) are installed, AUTO runs its demos exp and bvp
  in a temporary folder; coathanger reads what AUTO wrote (and writes it back
  byte for byte), and AUTO restarts from an s-file coathanger wrote;
- acceptance: AUTO-07p's own parseB/parseS (in the venv) read the files
  coathanger writes and return the same labels, types, parameter values and
  solution arrays.
"""

import json
import math
import os
import shutil

import numpy as np
import pytest

from coathanger.autofiles import (AutoFileError, b_columns, format19_10E3,
                                  fortran_es, load, read_b, read_d,
                                  read_diagram, read_s, save, write_b,
                                  write_d, write_s)
from coathanger.constants import Constants, parse_constants, validate
from coathanger.results import (BifurcationDiagram, Branch, Solution,
                                auto_integral, auto_l2norm,
                                newton_cotes_weights, parse_label_spec,
                                ty_code, ty_name)

from auto07p import run_python, run_script

#: the AUTO-07p side-by-side tests skip (with the reason) without AUTO-07p or
#: its venv: the fixtures of conftest.py
need_parsers = pytest.mark.usefixtures("auto07p_python")
need_auto = pytest.mark.usefixtures("auto07p")
RTOL = 1e-10        # ES19.10: relative rounding <= 5e-11


# ------------------------------------------------------------ synthetic data
def make_solution(label, ty, pt, ndim=2, npar=3, ntst=3, ncol=4, icp=(1,),
                  direction=True, seed=0, branch=1):
    rng = np.random.default_rng(seed)
    mesh = np.concatenate([[0.0], np.sort(rng.uniform(0, 1, ntst - 1)), [1.0]])
    t = np.concatenate([mesh[j] + (mesh[j + 1] - mesh[j]) * np.arange(ncol)
                        / ncol for j in range(ntst)] + [[1.0]])
    u = rng.normal(size=(len(t), ndim)) * 10.0 ** rng.integers(-3, 4, ndim)
    par = rng.normal(size=npar)
    kw = {}
    if direction:
        kw = dict(udot=rng.normal(size=u.shape),
                  pardot=rng.normal(size=len(icp)))
    return Solution(label=label, ty=ty, pt=pt, branch=branch, ntst=ntst,
                    ncol=ncol, t=t, u=u, par=par, icp=list(icp), **kw)


def make_branch(number=1, n=12, ndim=2, npar=3, icp=(1, 3), parnames=None,
                unames=None, seed=1, direction=True):
    rng = np.random.default_rng(seed)
    ty = np.zeros(n, int)
    lab = np.zeros(n, int)
    marks = {0: 9, 3: -4, 5: 6, 8: 5, n - 1: 9}
    for k, (i, code) in enumerate(sorted(marks.items())):
        ty[i], lab[i] = code, k + 1
    par = rng.normal(size=(n, npar)) * 3
    par[:, 0] = np.linspace(-2.5e-3, 7.5e4, n)
    sols = []
    for i in np.flatnonzero(lab):
        s = make_solution(int(lab[i]), int(ty[i]), i + 1, ndim=ndim,
                          npar=npar, icp=icp[:1], seed=seed * 100 + int(i),
                          direction=direction, branch=number)
        s.par[:] = par[i]
        sols.append(s)
    umax = rng.normal(size=(n, ndim))
    return Branch(number=number, icp=list(icp), pt=np.arange(1, n + 1), ty=ty,
                  lab=lab, par=par, l2norm=np.abs(rng.normal(size=n)) * 1e3,
                  umax=umax, umin=umax - 1, u0=rng.normal(size=(n, ndim)),
                  u1=rng.normal(size=(n, ndim)), solutions=sols,
                  parnames=parnames or {}, unames=unames or {},
                  constants=Constants(NDIM=ndim, IPS=4, ICP=list(icp),
                                      NBC=ndim, NINT=0, NPAR=npar,
                                      NTST=3, NCOL=4))


# --------------------------------------------------------------- formatting
def test_fortran_formats():
    assert format19_10E3(0.0) == "  0.0000000000E+000"
    assert format19_10E3(-1.0) == " -1.0000000000E+000"
    assert format19_10E3(1.23456789012345e-300) == "  1.2345678901E-300"
    assert format19_10E3(-0.0) == " -0.0000000000E+000"
    assert fortran_es(1e-7, 11, 4) == " 1.0000E-07"
    assert fortran_es(-1.7976e308, 12, 4) == " -1.7976+308"
    assert fortran_es(float("nan"), 19, 10, 3).strip() == "NaN"


def test_ty_names():
    assert [ty_name(c) for c in (0, 4, -4, 5, 6, 9, -9, 1, 2, 3)] == \
        ["", "RG", "UZ", "LP", "BP", "EP", "MX", "BP", "LP", "HB"]
    assert ty_name(65) == "LP" and ty_name(-24) == "UZ" and ty_name(-32) == "GH"
    assert ty_code("BP") == 6 and ty_code("LP") == 5 and ty_code("BP", False) == 1
    assert ty_code("UZ") == -4 and ty_code("") == 0
    assert parse_label_spec("BP1") == ("BP", 1)
    assert parse_label_spec("uz") == ("UZ", None)
    assert parse_label_spec("LPD2") == ("LPD", 2)
    with pytest.raises(ValueError):
        parse_label_spec("XY1")


def test_newton_cotes_weights_are_autos():
    # src/mesh.f90 WINT
    np.testing.assert_allclose(newton_cotes_weights(4),
                               np.array([7, 32, 12, 32, 7]) / 90.0, rtol=1e-15)
    np.testing.assert_allclose(newton_cotes_weights(7)[:4],
                               [751 / 17280, 3577 / 17280, 49 / 640,
                                2989 / 17280], rtol=1e-14)


# --------------------------------------------------------------- round trips
@pytest.mark.parametrize("ndim,npar,icp", [(2, 3, (1, 3)), (9, 12, (2, 5, 11)),
                                           (1, 1, (1,)), (3, 10, tuple(range(1, 9)))])
def test_b_round_trip(tmp_path, ndim, npar, icp):
    b = make_branch(ndim=ndim, npar=npar, icp=icp,
                    unames={1: "x"} if ndim > 1 else {})
    p = tmp_path / "b.t"
    write_b(p, b)
    (r,) = read_b(p)
    assert r.number == b.number
    np.testing.assert_array_equal(r.pt, b.pt)
    np.testing.assert_array_equal(r.ty, b.ty)
    np.testing.assert_array_equal(r.lab, b.lab)
    for i in icp:
        np.testing.assert_allclose(r.par[:, i - 1], b.par[:, i - 1], rtol=RTOL)
    np.testing.assert_allclose(r.l2norm, b.l2norm, rtol=RTOL)
    n2 = 0 if len(icp) > 7 else min(ndim, 7 - len(icp))
    np.testing.assert_allclose(r.umax[:, :n2], b.umax[:, :n2], rtol=RTOL)
    assert np.isnan(r.umax[:, n2:]).all()
    assert r.icp == list(icp)
    assert r.constants["NDIM"] == ndim and r.constants["NPAR"] == npar
    heads, _ = b_columns(b)
    assert len(r.columns) == len(heads) == 1 + 1 + n2 + len(icp) - 1


@pytest.mark.parametrize("ndim,npar,nfpr", [(2, 3, 1), (9, 12, 3), (7, 7, 2),
                                            (14, 1, 21)])
@pytest.mark.parametrize("direction", [True, False])
def test_s_round_trip(tmp_path, ndim, npar, nfpr, direction):
    sols = [make_solution(k + 1, ty, 10 * k + 1, ndim=ndim, npar=max(npar, nfpr),
                          icp=tuple(range(1, nfpr + 1)), seed=k,
                          direction=direction)
            for k, ty in enumerate((9, -4, 6, 5))]
    p = tmp_path / "s.t"
    write_s(p, sols)
    back = read_s(p)
    assert len(back) == len(sols)
    for a, b in zip(sols, back):
        assert (b.label, b.ty, b.pt, b.branch, b.ntst, b.ncol, b.isw, b.ips) \
            == (a.label, a.ty, a.pt, a.branch, a.ntst, a.ncol, a.isw, a.ips)
        np.testing.assert_allclose(b.t, a.t, rtol=RTOL, atol=1e-300)
        np.testing.assert_allclose(b.u, a.u, rtol=RTOL)
        np.testing.assert_allclose(b.par, a.par, rtol=RTOL)
        if direction:
            assert b.icp == a.icp
            np.testing.assert_allclose(b.udot, a.udot, rtol=RTOL)
            np.testing.assert_allclose(b.pardot, a.pardot, rtol=RTOL)
        else:
            assert b.udot is None and b.pardot is None and b.icp == []


def test_s_header_layout(tmp_path):
    s = make_solution(3, -4, 12345, ndim=2, npar=1, ntst=10, ncol=4)
    p = tmp_path / "s.h"
    write_s(p, [s])
    head = p.read_text().splitlines()[0]
    # (6I6,I8,I6,I8,7I5): PT wraps after 9999 like AUTO's MOD(NTOT-1,9999)+1
    assert head == ("     1  2346    -4     3     1     1      41     3"
                    "      85   10    4    1    0    2    4    0")


def test_diagram_round_trip_and_save_load(tmp_path):
    d = BifurcationDiagram([make_branch(1, parnames={1: "lambda", 3: "mu"},
                                        unames={1: "u", 2: "v"}),
                            make_branch(2, seed=5)])
    d = d.relabel()
    paths = save(d, "rt", directory=tmp_path,
                 log=["start", {"branch": 1, "pt": 2, "iterations": 3,
                                "newton": [(0.1, 0.2, 1e-3), 1e-9],
                                "ds": 0.01, "next_ds": 0.015,
                                "tests": {"LP": 0.5, "BP": -1.0},
                                "ty": 6, "lab": 2}])
    assert [os.path.basename(p) for p in paths] == ["b.rt", "s.rt", "d.rt"]
    r = load("rt", directory=tmp_path)
    assert r.labels() == d.labels() == list(range(1, 11))
    assert [len(b.solutions) for b in r] == [5, 5]
    for sa, sb in zip(d.solutions, r.solutions):
        assert sa.label == sb.label and sa.ty == sb.ty
        np.testing.assert_allclose(sb.u, sa.u, rtol=RTOL)
    assert r.solution("BP1").label == 3 and r["LP2"].label == 9
    assert r[0].column("lambda")[0] == pytest.approx(-2.5e-3, rel=RTOL)
    assert r[0].solutions[0].parnames == {1: "lambda", 3: "mu"}
    text = read_d(paths[2])
    assert text[0] == "start" and any("Fold Function" in ln for ln in text)
    assert any("Iterations   :   3" in ln for ln in text)


# --------------------------------------------------------------- results
def test_branch_columns_and_selection():
    b = make_branch(parnames={1: "lambda"}, unames={1: "u", 2: "v"})
    np.testing.assert_array_equal(b.column("lambda"), b.par[:, 0])
    np.testing.assert_array_equal(b.column("PAR(3)"), b.par[:, 2])
    np.testing.assert_array_equal(b.column(3), b.par[:, 2])
    np.testing.assert_array_equal(b.column("L2-NORM"), b.l2norm)
    np.testing.assert_array_equal(b.column("MAX v"), b.umax[:, 1])
    np.testing.assert_array_equal(b.column("MAX U(1)"), b.umax[:, 0])
    np.testing.assert_array_equal(b.column("MIN u"), b.umin[:, 0])
    np.testing.assert_array_equal(b.column("u(0)"), b.u0[:, 0])
    np.testing.assert_array_equal(b.column("v(1)"), b.u1[:, 1])
    with pytest.raises(KeyError, match="no column"):
        b.column("omega")
    bps = b.points_of_type("BP")
    assert [p.lab for p in bps] == [3] and bps[0].ty_name == "BP"
    assert bps[0].solution is b.solutions[2]
    assert bps[0]["lambda"] == b.par[5, 0]
    assert [p.ty_name for p in b.points_of_type("EP")] == ["EP", "EP"]
    assert b.solution("EP2").label == 5 and b.solution(2).ty == -4
    assert b.labels() == [1, 2, 3, 4, 5]


def test_diagram_labels_concat_relabel_json():
    b1, b2 = make_branch(1), make_branch(2, seed=3)
    d = BifurcationDiagram([b1]) + b2
    assert isinstance(d, BifurcationDiagram) and len(d) == 2
    assert len(b1 + b2) == 2 and len(d + d) == 4
    assert d.labels() == [1, 2, 3, 4, 5] * 2
    assert [s.label for s in d("EP")] == [1, 5, 1, 5]
    assert d("EP3") is b2.solutions[0]          # counted across branches
    assert d.solution(3) is b1.solutions[2]      # first match in order
    assert d([2, "LP2"]) == [b1.solutions[1], b2.solutions[3]]
    r = d.relabel()
    assert r.labels() == list(range(1, 11))
    assert [s.label for s in r.solutions] == list(range(1, 11))
    assert d.labels() == [1, 2, 3, 4, 5] * 2     # relabel returns a copy
    assert r["BP2"].label == 8 and r(8).ty_name == "BP"
    with pytest.raises(KeyError):
        r.solution("BP3")
    data = json.loads(r.to_json())
    br = data["branches"][1]
    assert [p["label"] for p in br["labelled"]] == [6, 7, 8, 9, 10]
    assert br["columns"]["TY name"][5] == "BP"
    assert br["columns"]["PAR(1)"][0] == pytest.approx(-2.5e-3)
    with_sols = r.to_dict(solutions=True)
    assert len(with_sols["branches"][0]["solutions"][0]["t"]) == 13


def test_solution_access_and_measures():
    s = make_solution(1, 9, 1, ndim=2, npar=2, ntst=5, ncol=4)
    s.unames, s.parnames = {1: "u", 2: "v"}, {2: "mu"}
    np.testing.assert_array_equal(s["u"], s.u[:, 0])
    np.testing.assert_array_equal(s["U(2)"], s.u[:, 1])
    assert s["mu"] == s.par[1] and s["PAR(1)"] == s.par[0]
    assert s["TY"] == "EP" and s["LAB"] == 1
    # quadrature exact for polynomials of degree <= NCOL
    t = s.t
    u = np.column_stack([t ** 2, 3 * t ** 4])
    assert auto_integral(t, u, 4, 2) == pytest.approx(0.6, rel=1e-13)
    assert auto_l2norm(t, np.column_stack([t, t]), 4) == \
        pytest.approx(math.sqrt(2 / 3), rel=1e-13)


def test_write_d(tmp_path):
    p = tmp_path / "d.x"
    write_d(p, ["free text", {"branch": 2, "pt": 7, "residual": 1e-12,
                              "par": 0.5, "l2norm": 2.0, "message": "MX"}])
    write_d(p, ["more"], append=True)
    lines = read_d(p)
    assert lines[0] == "free text" and lines[-1] == "more"
    assert "   2     7         Residual     :   1.00000E-12" in lines
    assert any(ln.endswith("MX") for ln in lines)


def test_read_errors(tmp_path):
    p = tmp_path / "s.bad"
    p.write_text("not a header\n")
    with pytest.raises(AutoFileError, match="s.bad, line 1"):
        read_s(p)
    s = make_solution(1, 9, 1)
    write_s(p, [s])
    lines = p.read_text().splitlines()
    p.write_text("\n".join(lines[:-3]) + "\n")
    with pytest.raises(AutoFileError, match="ends after"):
        read_s(p)


# ------------------------------------------------ AUTO-07p's own parsers
_AUTO_READ = """
    from auto import parseB, parseS
    from numpy import atleast_1d
    kind, path = sys.argv[1], sys.argv[2]
    out = []
    if kind == 'b':
        for br in parseB.parseBR(path):
            labels = []
            for i, l in br.labels.sortByIndex():
                for k, v in l.items():
                    if 'LAB' in v:
                        labels.append([int(i), k, int(v['TY number']),
                                       int(v['LAB'])])
            out.append({'BR': int(br['BR']), 'names': list(br.coordnames),
                        'data': br.coordarray.T.tolist(), 'labels': labels,
                        'PT': [int(br.getIndex(i)['PT'])
                               for i in range(len(br))],
                        'ICP': br.c['ICP'], 'NDIM': br.c['NDIM'],
                        'parnames': br.c.get('parnames'),
                        'unames': br.c.get('unames')})
    else:
        for s in parseS.parseS(path):
            d = {k: s[k] for k in ('LAB', 'TY number', 'TY name', 'PT', 'BR',
                                   'NTST', 'NCOL', 'ISW', 'IPS', 'NDIM')}
            d['t'] = s.indepvararray.tolist()
            d['u'] = s.coordarray.T.tolist()
            d['PAR'] = [float(x) for x in atleast_1d(s.PAR.toarray())]
            if 'Active ICP' in s.data:
                d['icp'] = [int(x) for x in s['Active ICP']]
                d['rldot'] = [float(x) for x in atleast_1d(s['rldot'])]
                d['udot'] = s['udotps'].coordarray.T.tolist()
            out.append(d)
    result(out)
"""


def auto_read(kind, path):
    """What AUTO-07p's own parseB ('b') or parseS ('s') reads from ``path``."""
    return run_python(_AUTO_READ, kind, path, timeout=120)


@need_parsers
def test_autos_parsers_read_our_files(tmp_path):
    b1 = make_branch(1, ndim=2, npar=3, icp=(1, 3),
                     parnames={1: "lambda", 3: "mu"}, unames={1: "u", 2: "v"})
    b2 = make_branch(2, ndim=2, npar=3, icp=(1, 3), seed=4, direction=False,
                     parnames={1: "lambda", 3: "mu"}, unames={1: "u", 2: "v"})
    b2.pt[:] = -b2.pt          # signed PT (stability) survives too
    d = (BifurcationDiagram([b1]) + b2).relabel()
    write_b(tmp_path / "b.x", d)
    write_s(tmp_path / "s.x", d)
    ab = auto_read("b", tmp_path / "b.x")
    assert len(ab) == 2
    for br, mine in zip(ab, d):
        assert br["BR"] == mine.number
        assert br["names"] == ["lambda", "L2-NORM", "MAX u", "MAX v", "mu"]
        assert br["ICP"] == [1, 3]          # as given (indices, not names)
        assert br["parnames"] == [[1, "lambda"], [3, "mu"]]
        assert br["unames"] == [[1, "u"], [2, "v"]]
        assert br["PT"] == mine.pt.tolist()
        got = [(i, name, ty, lab) for i, name, ty, lab in br["labels"]]
        want = [(int(i), mine.ty_names[i], int(mine.ty[i]), int(mine.lab[i]))
                for i in np.flatnonzero(mine.lab)]
        assert got == want
        data = np.array(br["data"])
        np.testing.assert_allclose(data[:, 0], mine.column("lambda"), rtol=RTOL)
        np.testing.assert_allclose(data[:, 1], mine.l2norm, rtol=RTOL)
        np.testing.assert_allclose(data[:, 2:4], mine.umax, rtol=RTOL)
        np.testing.assert_allclose(data[:, 4], mine.column("mu"), rtol=RTOL)
    asol = auto_read("s", tmp_path / "s.x")
    assert len(asol) == len(d.solutions) == 10
    for a, s in zip(asol, d.solutions):
        assert (a["LAB"], a["TY number"], a["TY name"], a["PT"], a["BR"]) == \
            (s.label, s.ty, s.ty_name, s.pt, s.branch)
        assert (a["NTST"], a["NCOL"], a["ISW"], a["IPS"], a["NDIM"]) == \
            (s.ntst, s.ncol, s.isw, s.ips, s.ndim)
        np.testing.assert_allclose(a["t"], s.t, rtol=RTOL)
        np.testing.assert_allclose(np.array(a["u"]), s.u, rtol=RTOL)
        np.testing.assert_allclose(a["PAR"], s.par, rtol=RTOL)
        if s.has_direction:
            assert a["icp"] == s.icp
            np.testing.assert_allclose(a["rldot"], s.pardot, rtol=RTOL)
            np.testing.assert_allclose(np.array(a["udot"]), s.udot, rtol=RTOL)
        else:
            assert "icp" not in a


@need_parsers
def test_autos_parsers_read_wide_solutions(tmp_path):
    sols = [make_solution(1, 9, 1, ndim=9, npar=12, icp=(1, 2, 3), seed=7),
            make_solution(2, 6, 40, ndim=9, npar=12, icp=(1, 2, 3), seed=8,
                          direction=False)]
    write_s(tmp_path / "s.w", sols)
    asol = auto_read("s", tmp_path / "s.w")
    for a, s in zip(asol, sols):
        np.testing.assert_allclose(np.array(a["u"]), s.u, rtol=RTOL)
        np.testing.assert_allclose(a["PAR"], s.par, rtol=RTOL)
    np.testing.assert_allclose(np.array(asol[0]["udot"]), sols[0].udot,
                               rtol=RTOL)


# ------------------------------------------------ AUTO-07p runs its demos
EXP_F90 = """\
      SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
      IMPLICIT NONE
      INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
      DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
      DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
      DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)
       F(1)= U(2)
       F(2)=-PAR(1) * EXP(U(1))
      END SUBROUTINE FUNC
      SUBROUTINE STPNT(NDIM,U,PAR,T)
      IMPLICIT NONE
      INTEGER, INTENT(IN) :: NDIM
      DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM),PAR(*)
      DOUBLE PRECISION, INTENT(IN) :: T
       PAR(1)=0
       U(1)=0.0
       U(2)=0.0
      END SUBROUTINE STPNT
      SUBROUTINE BCND(NDIM,PAR,ICP,NBC,U0,U1,FB,IJAC,DBC)
      IMPLICIT NONE
      INTEGER, INTENT(IN) :: NDIM, ICP(*), NBC, IJAC
      DOUBLE PRECISION, INTENT(IN) :: PAR(*), U0(NDIM), U1(NDIM)
      DOUBLE PRECISION, INTENT(OUT) :: FB(NBC)
      DOUBLE PRECISION, INTENT(INOUT) :: DBC(NBC,*)
       FB(1)=U0(1)
       FB(2)=U1(1)
      END SUBROUTINE BCND
      SUBROUTINE ICND
      END SUBROUTINE ICND
      SUBROUTINE FOPT
      END SUBROUTINE FOPT
      SUBROUTINE PVLS
      END SUBROUTINE PVLS
"""

BVP_F90 = """\
SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, IJAC, ICP(*)
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,*), DFDP(NDIM,*)
  DOUBLE PRECISION pi
  pi = 4.d0*ATAN(1.d0)
  F(1) = U(2)
  F(2) = -( PAR(1)*pi )**2 * U(1) + U(1)**2
END SUBROUTINE FUNC
SUBROUTINE STPNT(NDIM,U,PAR,T)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T
  PAR(1:2) = 0.0d0
  U = 0.0d0
END SUBROUTINE STPNT
SUBROUTINE BCND(NDIM,PAR,ICP,NBC,U0,U1,FB,IJAC,DBC)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), NBC, IJAC
  DOUBLE PRECISION, INTENT(IN) :: PAR(*), U0(NDIM), U1(NDIM)
  DOUBLE PRECISION, INTENT(OUT) :: FB(NBC)
  DOUBLE PRECISION, INTENT(INOUT) :: DBC(NBC,*)
  FB = (/ U0(1), U1(1) /)
END SUBROUTINE BCND
SUBROUTINE ICND(NDIM,PAR,ICP,NINT,U,UOLD,UDOT,UPOLD,FI,IJAC,DINT)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), NINT, IJAC
  DOUBLE PRECISION, INTENT(IN) :: PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), UOLD(NDIM), UDOT(NDIM), UPOLD(NDIM)
  DOUBLE PRECISION, INTENT(OUT) :: FI(NINT)
  DOUBLE PRECISION, INTENT(INOUT) :: DINT(NINT,*)
  FI = (/ U(1)-PAR(2) /)
END SUBROUTINE ICND
SUBROUTINE FOPT
END SUBROUTINE FOPT
SUBROUTINE PVLS
END SUBROUTINE PVLS
"""

# AUTO-07p's demo constants, as the project ships them (tests/test_engine.py
# checks that they hold AUTO's values).
_DEMOS_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "demos")
C_EXP = open(os.path.join(_DEMOS_DIR, "c.exp")).read()
C_BVP = open(os.path.join(_DEMOS_DIR, "c.bvp")).read()

EXP_AUTO = """\
r1 = run(e='exp', c='exp')
r2 = run(r1, NTST=20)
save(r1 + r2, 'exp')
r3 = run(e='exp', c='exp', IPLT=0, NMX=40, NPR=10, UZR={})
save(r3, 'expl2')
"""

BVP_AUTO = """\
bvp = run(e='bvp', c='bvp')
for bp in bvp('BP'):
    solution = load(bp, ISW=-1, DSMAX=10, UZR={2: [-6.0, -3.0, 3.0, 6.0]},
                    UZSTOP={1: [0.0, 5.5], 2: [-9.0, 9.0]})
    bvp = bvp + run(solution)
    bvp = bvp + run(solution, DS='-')
bvp = rl(bvp)
save(bvp, 'bvp')
"""


@pytest.fixture(scope="module")
def auto_demos(auto07p, tmp_path_factory):
    """AUTO-07p's runs of the demos exp and bvp (their b., s., d. files)."""
    root = tmp_path_factory.mktemp("auto07p")
    exp = root / "exp"
    exp.mkdir()
    (exp / "exp.f90").write_text(EXP_F90)
    (exp / "c.exp").write_text(C_EXP)
    run_script(exp, EXP_AUTO)
    bvp = root / "bvp"
    bvp.mkdir()
    (bvp / "bvp.f90").write_text(BVP_F90)
    (bvp / "c.bvp").write_text(C_BVP)
    run_script(bvp, BVP_AUTO)
    return root


@need_auto
def test_read_autos_exp(auto_demos):
    d = read_diagram(auto_demos / "exp" / "b.exp", auto_demos / "exp" / "s.exp")
    assert len(d) == 2                       # the run and its restart
    b1, b2 = d
    assert b1.number == b2.number == 1
    assert len(b1) == 100 and list(b1.pt) == list(range(1, 101))
    # first point EP (label 1), last point EP (NMX reached), UZ at the UZR
    # values, one LP; the restart's first point is not labelled
    assert b1.labels() == list(range(1, 16)) and b2.labels() == [16]
    assert [ty_name(t) for t in b1.ty[b1.lab > 0]] == \
        ["EP"] + ["UZ"] * 6 + ["LP"] + ["UZ"] * 6 + ["EP"]
    assert b1.ty[0] == 9 and b1.ty[-1] == 9 and b2.ty[0] == 0 and b2.ty[-1] == 9
    assert list(b1.columns) == ["lambda", "INTEGRAL u", "MAX u", "MAX v"]
    uz = b1.column("lambda")[b1.ty == -4]
    np.testing.assert_allclose(sorted(uz), [0.5, 0.5, 1, 1, 1.5, 1.5, 2, 2,
                                            2.5, 2.5, 3, 3], atol=1e-4)
    assert d.solution("LP1")["lambda"] == pytest.approx(3.51383, rel=1e-5)
    assert len(d.solutions) == 16
    c = b1.constants
    assert (c["NTST"], c["IPLT"], c["ICP"], c["unames"]) == \
        (10, 3, ["lambda"], {1: "u", 2: "v"})
    assert b2.constants["NTST"] == 20 and b2.constants["IRS"] == 15
    # INTEGRAL u (IPLT=3) and MAX from the stored solutions
    for s in d.solutions:
        b = b1 if s.label < 16 else b2
        row = int(np.flatnonzero(b.lab == s.label)[0])
        assert s.integral("u") == pytest.approx(
            b.columns["INTEGRAL u"][row], rel=1e-9, abs=1e-12)
        assert s.u[:, 1].max() == pytest.approx(b.column("MAX v")[row],
                                                rel=1e-9, abs=1e-12)
        assert s.ntst == (10 if s.label < 16 else 20)
        assert s.has_direction and s.icp == [1]
    # the restart solution (label 15) is where branch 2 starts
    assert b2.column("lambda")[0] == pytest.approx(d(15)["lambda"], rel=1e-9)


@need_auto
def test_autos_l2norm_is_ours(auto_demos):
    (b,) = read_diagram(auto_demos / "exp" / "b.expl2",
                        auto_demos / "exp" / "s.expl2")
    assert "L2-NORM" in b.columns
    # NPR=10: every 10th point is labelled with TY 4 ('RG'); the LP is
    # labelled where found; at PT = NMX = 40 EP wins over RG
    assert [ty_name(t) for t in b.ty[b.lab > 0]] == ["EP", "RG", "RG", "RG",
                                                     "LP", "EP"]
    assert list(b.pt[b.lab > 0]) == [1, 10, 20, 30, 31, 40]
    for s in b.solutions:
        row = int(np.flatnonzero(b.lab == s.label)[0])
        assert s.l2norm() == pytest.approx(b.columns["L2-NORM"][row],
                                           rel=1e-9, abs=1e-12)


@need_auto
def test_read_autos_bvp(auto_demos):
    d = read_diagram(auto_demos / "bvp" / "b.bvp", auto_demos / "bvp" / "s.bvp")
    assert len(d) == 11
    assert d.labels() == list(range(1, 40))
    assert [s.label for s in d("BP")] == [2, 3, 4, 5, 6]
    assert [round(s["PAR(1)"], 5) for s in d("BP")] == [1, 2, 3, 4, 5]
    assert d[0].ty[0] == 9 and d[0].ty[-1] == -4      # UZSTOP ends with UZ
    assert all(b.ty[0] == 0 for b in d.branches[1:])  # switched: unlabelled
    assert d[1].number == 2
    assert list(d[0].columns) == ["PAR(1)", "L2-NORM", "MAX U(1)",
                                  "MAX U(2)", "PAR(2)"]
    for s in d.solutions:
        b = next(b for b in d if s in b.solutions)
        row = int(np.flatnonzero(b.lab == s.label)[0])
        assert s.l2norm() == pytest.approx(b.l2norm[row], rel=1e-9, abs=1e-12)
        np.testing.assert_allclose(b.par[row], s.par, rtol=1e-9)


@need_auto
@pytest.mark.parametrize("demo", ["exp", "expl2", "bvp"])
def test_rewrite_autos_files_byte_for_byte(auto_demos, tmp_path, demo):
    folder = auto_demos / ("bvp" if demo == "bvp" else "exp")
    d = read_diagram(folder / f"b.{demo}", folder / f"s.{demo}")
    write_b(tmp_path / "b", d)
    write_s(tmp_path / "s", d)
    assert (tmp_path / "b").read_text() == (folder / f"b.{demo}").read_text()
    assert (tmp_path / "s").read_text() == (folder / f"s.{demo}").read_text()


@need_auto
def test_auto_restarts_from_our_s_file(auto_demos, tmp_path):
    """AUTO's Fortran reads an s-file coathanger wrote from scratch (no
    direction stored) and continues from it."""
    for name in ("exp.f90", "c.exp"):
        shutil.copy(auto_demos / "exp" / name, tmp_path / name)
    ntst, ncol = 10, 4
    t = np.linspace(0.0, 1.0, ntst * ncol + 1)
    start = Solution(label=1, ty=9, pt=1, branch=1, ntst=ntst, ncol=ncol, t=t,
                     u=np.zeros((len(t), 2)), par=[0.0], icp=[1])
    write_s(tmp_path / "s.ours", [start])
    run_script(tmp_path, "r = run(e='exp', c='exp', s='ours', IRS=1, UZR={},"
                       " NMX=60)\nsave(r, 'fromours')\n")
    d = read_diagram(tmp_path / "b.fromours", tmp_path / "s.fromours")
    ref = read_diagram(auto_demos / "exp" / "b.exp", auto_demos / "exp" / "s.exp")
    assert d("LP1")["lambda"] == pytest.approx(ref("LP1")["lambda"], rel=1e-6)
    assert d[0].ty[0] == 0 and d[0].ty[-1] == 9


@need_auto
def test_autos_parsers_read_our_exp_diagram(auto_demos, tmp_path):
    """Round trip through both: AUTO writes, we read, we write (relabelled,
    with engine-like arrays), AUTO's parsers read it back."""
    d = read_diagram(auto_demos / "exp" / "b.exp",
                     auto_demos / "exp" / "s.exp").relabel(start=1)
    c = validate(parse_constants(C_EXP, "c.exp"), ndim=2, nbc=2, nint=0,
                 npar=1)
    write_b(tmp_path / "b.e", d, c)
    write_s(tmp_path / "s.e", d)
    ab = auto_read("b", tmp_path / "b.e")
    assert [x["labels"][0][3] for x in ab] == [1, 16]
    assert ab[0]["names"] == ["lambda", "INTEGRAL u", "MAX u", "MAX v"]
    np.testing.assert_allclose(np.array(ab[1]["data"])[:, 0],
                               d[1].column("lambda"), rtol=RTOL)
    asol = auto_read("s", tmp_path / "s.e")
    assert [a["LAB"] for a in asol] == list(range(1, 17))
    for a, s in zip(asol, d.solutions):
        np.testing.assert_allclose(np.array(a["u"]), s.u, rtol=RTOL,
                                   atol=1e-300)
