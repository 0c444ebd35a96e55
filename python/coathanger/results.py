"""Result objects of a continuation: labelled solutions, branches, diagrams.

The data model follows ``docs/interfaces.md`` section 3 and AUTO-07p's
conventions, so that AUTO users find what they expect:

- :class:`Solution` is one labelled solution (what AUTO stores in an s-file):
  the mesh nodes ``t`` (mesh points plus NCOL-1 equally spaced interior points
  per interval, ``nnodes = NTST*NCOL + 1``), the profile ``u`` (nnodes, ndim),
  all parameters ``par`` (``par[i-1]`` is PAR(i)), the free parameter indices
  ``icp`` (1-based), and the tangent (``udot``, ``pardot``) when known.
- :class:`Branch` is one branch of a bifurcation diagram (what AUTO stores in a
  b-file section), with a row per computed point: ``pt``, ``ty``, ``lab``,
  ``par`` (npoints, npar), ``l2norm``, ``umax``, ``umin``, ``u0``, ``u1``
  (npoints, ndim), plus the labelled ``solutions``.
- :class:`BifurcationDiagram` is an ordered list of branches, with AUTO-style
  label access (``d(3)``, ``d("BP1")``, ``d("BP")``), concatenation
  (``d1 + d2``) and relabelling (``d.relabel()``, AUTO's ``rl``).

TY codes are AUTO-07p's (``TY_NAMES``); for boundary value problems the ones
that occur are 0 (regular, unlabelled), 4 (regular labelled every NPR steps,
``RG``), 5 (``LP``), 6 (``BP``), -4 (``UZ``), 9 (``EP``), -9 (``MX``).  On
branches continued in extended systems AUTO adds ``10*ITPST`` (e.g. 65); the
name is taken from the last digit, as AUTO does.

This module is pure Python + numpy and never imports the compiled engine.
"""

from __future__ import annotations

import copy
import json
import math
import re
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Iterable, Iterator, Mapping, Optional, Sequence, Union

import numpy as np

__all__ = [
    "TY_NAMES", "TY_REGULAR", "TY_RG", "TY_UZ", "TY_LP", "TY_BP", "TY_EP",
    "TY_MX", "ty_name", "ty_code", "parse_label_spec", "normalize_names",
    "newton_cotes_weights", "auto_l2norm", "auto_integral",
    "auto_l2norm_component", "NamedComponents", "Solution", "Point", "Branch",
    "BifurcationDiagram",
]

# --------------------------------------------------------------------------
# TY codes (AUTO-07p, src/support.f90 ATYPES/LBTYPE and python parseB.py)
# --------------------------------------------------------------------------

TY_REGULAR = 0   #: regular point, not labelled (b-file only)
TY_RG = 4        #: regular point labelled every NPR steps (AUTO prints no name)
TY_UZ = -4       #: user-requested point (UZR, UZSTOP)
TY_LP = 5        #: fold of a BVP (AUTO's "LP (ODE)")
TY_BP = 6        #: branch point of a BVP
TY_EP = 9        #: end point, normal begin or end
TY_MX = -9       #: abnormal termination (no convergence)

#: AUTO-07p's short names by TY code.  4 is "RG" in AUTO's Python layer
#: (the Fortran screen output prints blanks for it).  1/2 are BP/LP of
#: algebraic problems, 5/6 LP/BP of differential equations.
TY_NAMES: dict[int, str] = {
    0: "", 1: "BP", 2: "LP", 3: "HB", 4: "RG", -4: "UZ", 5: "LP", 6: "BP",
    7: "PD", 8: "TR", 9: "EP", -9: "MX", -1: "BT", -2: "CP", -3: "ZH",
    -5: "R1", -6: "R2", -7: "R3", -8: "R4", -32: "GH",
    23: "LTR", 83: "LTR", 77: "PTR", 87: "PTR", 28: "LPD", 78: "LPD",
    88: "TTR",
    # coathanger's own: Hamiltonian-Hopf (two imaginary pairs collide and
    # leave the axis; AUTO has no code, and would read 13 as an HB on a
    # branch with ITPST = 1).
    13: "HH",
}

TY_HB = 3        #: Hopf bifurcation (a complex pair crosses Re lambda = 0)
TY_HH = 13       #: Hamiltonian-Hopf (coathanger's code)

_ALL_TY_NAMES = sorted({n for n in TY_NAMES.values() if n}, key=len,
                       reverse=True)


def ty_name(code: int) -> str:
    """AUTO's short name of a TY code.

    Codes of special points on branches of extended systems (``10*ITPST``
    added, e.g. 65 or -24) are named after their last digit, as AUTO does.

    Parameters
    ----------
    code : int
        A TY code (``TY_NAMES``'s keys, possibly plus ``10*ITPST``).

    Returns
    -------
    str
        '' for 0, 'RG' for 4, 'BP' for 6 or 1, ...; '??' for a code AUTO
        does not know.
    """
    code = int(code)
    if code in (-32, 23, 83, 77, 87, 28, 78, 88, 13):
        return TY_NAMES[code]
    reduced = code % 10 if code >= 0 else -((-code) % 10)
    return TY_NAMES.get(reduced, "??")


def ty_code(name: str, bvp: bool = True) -> int:
    """The basic TY code of a short name.

    Parameters
    ----------
    name : str
        An AUTO type name ('BP', 'LP', 'UZ', 'EP', 'MX', 'RG', 'HB', ..., or ''),
        case and surrounding blanks ignored.
    bvp : bool, optional
        Whether the point is of a differential equation: 'BP' is then 6 and 'LP'
        5, otherwise (algebraic problems) 1 and 2.

    Returns
    -------
    int
        The code: 'UZ' -> -4, 'EP' -> 9, 'MX' -> -9, 'RG' -> 4, '' -> 0, ...

    Raises
    ------
    ValueError
        If the name is not one of AUTO's.
    """
    name = name.strip().upper()
    if name == "":
        return 0
    if name == "BP":
        return 6 if bvp else 1
    if name == "LP":
        return 5 if bvp else 2
    for code, n in TY_NAMES.items():
        if n == name:
            return code
    raise ValueError(f"unknown AUTO point type {name!r}")


def _ty_matches(code: int, name: str) -> bool:
    return int(code) != 0 and ty_name(code) == name


def parse_label_spec(spec: str) -> tuple[str, Optional[int]]:
    """Split an AUTO label string into its type and count.

    Parameters
    ----------
    spec : str
        A type name of two or three letters, optionally followed by a count:
        'BP1', 'UZ', 'LPD2'.

    Returns
    -------
    name : str
        The type name in upper case ('BP', 'UZ', 'LPD').
    count : int or None
        The count (1 = the first point of that type), None when not given.

    Raises
    ------
    ValueError
        If the name is not an AUTO type name, or the count is 0.
    """
    s = spec.strip()
    m = re.fullmatch(r"([A-Za-z]{2,3})(\d*)", s)
    if not m or m.group(1).upper() not in _ALL_TY_NAMES:
        raise ValueError(
            f"{spec!r} is not an AUTO label: use a number, a type name "
            f"({', '.join(sorted(_ALL_TY_NAMES))}) or a type name with a "
            f"count such as 'BP1'")
    count = int(m.group(2)) if m.group(2) else None
    if count == 0:
        raise ValueError(f"{spec!r}: counts start at 1 as in AUTO "
                         f"({m.group(1).upper()}1 is the first)")
    return m.group(1).upper(), count


def _label_of(label: Any) -> Union[int, str]:
    """A label as given to ``solution``/``__call__``: an int (or a string of
    digits), or an AUTO label string; anything else is a TypeError."""
    if isinstance(label, (int, np.integer)) and not isinstance(label, bool):
        return int(label)
    if isinstance(label, str):
        return int(label) if label.strip().lstrip("-").isdigit() else label
    raise TypeError(f"a label is a number such as 3 or a string such as "
                    f"'BP1', not {label!r} ({type(label).__name__})")


def normalize_names(names: Any) -> dict[int, str]:
    """unames or parnames as AUTO's ``{index: name}`` mapping (1-based).

    Parameters
    ----------
    names : mapping, sequence or None
        A mapping (keys ints or digit strings), a list of names (index =
        position + 1, None or '' skipped), a list of ``(index, name)`` pairs,
        or None.

    Returns
    -------
    dict of int to str
        The names by index, sorted by index (empty for None).
    """
    if names is None:
        return {}
    out: dict[int, str] = {}
    if isinstance(names, Mapping):
        items = names.items()
    else:
        names = list(names)
        if names and all(isinstance(x, (tuple, list)) and len(x) == 2
                         for x in names):
            items = names
        else:
            items = [(i + 1, n) for i, n in enumerate(names)]
    for k, v in items:
        if v is None or v == "":
            continue
        out[int(k)] = str(v)
    return dict(sorted(out.items()))


# --------------------------------------------------------------------------
# AUTO's solution measures (src/mesh.f90: WINT, RNRMSQ, RINTG, RNRM2)
# --------------------------------------------------------------------------

_NC_CACHE: dict[int, np.ndarray] = {}


def newton_cotes_weights(ncol: int) -> np.ndarray:
    """Weights of the closed Newton-Cotes rule on NCOL+1 equally spaced points of [0, 1].

    This is AUTO's WINT. The weights are solved for in exact rationals (e.g.
    7/90, 32/90, 12/90, 32/90, 7/90 for NCOL = 4) and kept per NCOL.

    Parameters
    ----------
    ncol : int
        The number of collocation points per mesh interval, >= 1.

    Returns
    -------
    ndarray, shape (ncol + 1,)
        The weights (a copy; they sum to 1).

    Raises
    ------
    ValueError
        If ``ncol < 1``.
    """
    if ncol < 1:
        raise ValueError("ncol must be >= 1")
    if ncol not in _NC_CACHE:
        n = ncol
        # solve sum_k w_k (k/n)^j = 1/(j+1), j = 0..n, exactly
        a = [[Fraction(k, n) ** j for k in range(n + 1)] for j in range(n + 1)]
        b = [Fraction(1, j + 1) for j in range(n + 1)]
        m = len(b)
        for col in range(m):
            piv = next(r for r in range(col, m) if a[r][col] != 0)
            a[col], a[piv] = a[piv], a[col]
            b[col], b[piv] = b[piv], b[col]
            for r in range(m):
                if r != col and a[r][col] != 0:
                    f = a[r][col] / a[col][col]
                    a[r] = [x - f * y for x, y in zip(a[r], a[col])]
                    b[r] -= f * b[col]
        _NC_CACHE[n] = np.array([float(b[k] / a[k][k]) for k in range(m)])
    return _NC_CACHE[ncol].copy()


def _interval_data(t: np.ndarray, ncol: int) -> tuple[np.ndarray, int]:
    t = np.asarray(t, dtype=float)
    if (len(t) - 1) % ncol != 0:
        raise ValueError(f"{len(t)} nodes do not fit NCOL={ncol} "
                         "(need NTST*NCOL+1 nodes)")
    ntst = (len(t) - 1) // ncol
    dtm = t[ncol::ncol] - t[:-1:ncol]
    return dtm, ntst


def auto_l2norm(t, u, ncol: int, thu=None) -> float:
    """AUTO's L2-NORM of a BVP solution (the b-file column for IPLT = 0).

    ``sqrt( sum_j dtm_j * sum_k w_k * sum_i THU(i) u_i(t_jk)^2 )`` with the
    Newton-Cotes weights of :func:`newton_cotes_weights` on the NCOL+1 stored
    nodes of each mesh interval (not the Gauss points).

    Parameters
    ----------
    t : array_like, shape (nnodes,)
        The nodes, ``nnodes = NTST*NCOL + 1``.
    u : array_like, shape (nnodes, ndim) or (nnodes,)
        The profile at the nodes (one component when 1-D).
    ncol : int
        NCOL.
    thu : array_like, shape (ndim,), optional
        AUTO's THU weights of the components; all 1 by default.

    Returns
    -------
    float
        The norm.

    Raises
    ------
    ValueError
        If the number of nodes is not a multiple of NCOL plus one.
    """
    u = np.asarray(u, dtype=float)
    if u.ndim == 1:
        u = u[:, None]
    dtm, ntst = _interval_data(t, ncol)
    w = newton_cotes_weights(ncol)
    thu = np.ones(u.shape[1]) if thu is None else np.asarray(thu, float)
    sq = (u ** 2) @ thu
    total = 0.0
    for j in range(ntst):
        total += dtm[j] * float(w @ sq[j * ncol:(j + 1) * ncol + 1])
    return math.sqrt(total)


def auto_integral(t, u, ncol: int, i: int) -> float:
    """AUTO's INTEGRAL U(i) (IPLT = NDIM + i): the integral of component i over [0, 1].

    The quadrature is that of :func:`auto_l2norm`.

    Parameters
    ----------
    t : array_like, shape (nnodes,)
        The nodes, ``nnodes = NTST*NCOL + 1``.
    u : array_like, shape (nnodes, ndim)
        The profile at the nodes.
    ncol : int
        NCOL.
    i : int
        The component, 1-based.

    Returns
    -------
    float
        The integral.

    Raises
    ------
    ValueError
        If the number of nodes is not a multiple of NCOL plus one.
    """
    u = np.asarray(u, dtype=float)
    dtm, ntst = _interval_data(t, ncol)
    w = newton_cotes_weights(ncol)
    c = u[:, i - 1]
    return float(sum(dtm[j] * (w @ c[j * ncol:(j + 1) * ncol + 1])
                     for j in range(ntst)))


def auto_l2norm_component(t, u, ncol: int, i: int) -> float:
    """AUTO's L2-NORM U(i) (IPLT = 2*NDIM + i): the L2 norm of component i over [0, 1].

    The quadrature is that of :func:`auto_l2norm`.

    Parameters
    ----------
    t : array_like, shape (nnodes,)
        The nodes, ``nnodes = NTST*NCOL + 1``.
    u : array_like, shape (nnodes, ndim)
        The profile at the nodes.
    ncol : int
        NCOL.
    i : int
        The component, 1-based.

    Returns
    -------
    float
        The norm.

    Raises
    ------
    ValueError
        If the number of nodes is not a multiple of NCOL plus one.
    """
    u = np.asarray(u, dtype=float)
    dtm, ntst = _interval_data(t, ncol)
    w = newton_cotes_weights(ncol)
    c = u[:, i - 1] ** 2
    return math.sqrt(sum(dtm[j] * (w @ c[j * ncol:(j + 1) * ncol + 1])
                         for j in range(ntst)))


# --------------------------------------------------------------------------
# helpers for names
# --------------------------------------------------------------------------

_INDEXED = re.compile(r"^\s*(PAR|U)\s*\(\s*(\d+)\s*\)\s*$", re.IGNORECASE)


def _resolve(key: Union[int, str], names: Mapping[int, str], kind: str,
             n: Optional[int] = None) -> Optional[int]:
    """1-based index of key (int, 'PAR(i)'/'U(i)' or a name), or None."""
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        i = int(key)
    else:
        s = str(key)
        m = _INDEXED.match(s)
        if m and m.group(1).upper() == kind:
            i = int(m.group(2))
        else:
            i = next((k for k, v in names.items() if v == s), None)
            if i is None:
                return None
    if i < 1 or (n is not None and i > n):
        return None
    return i


def _jsonable(x: Any) -> Any:
    """Plain Python numbers/lists for JSON (NaN and infinities -> None)."""
    if isinstance(x, np.ndarray):
        return [_jsonable(v) for v in x.tolist()]
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    return x


# --------------------------------------------------------------------------
# Solution
# --------------------------------------------------------------------------

class NamedComponents:
    """Components and parameters by name: what a Solution and a Branch share.

    For a class with ``unames`` and ``parnames`` ({1-based index: name}),
    ``ndim`` and ``npar``.
    """

    def uname(self, i: int) -> str:
        """The name of a component.

        Parameters
        ----------
        i : int
            The component, 1-based.

        Returns
        -------
        str
            Its uname, or 'U(i)' when it has none.
        """
        return self.unames.get(i, f"U({i})")

    def parname(self, i: int) -> str:
        """The name of a parameter.

        Parameters
        ----------
        i : int
            The parameter, 1-based.

        Returns
        -------
        str
            Its parname, or 'PAR(i)' when it has none.
        """
        return self.parnames.get(i, f"PAR({i})")

    def component_index(self, key: Union[int, str]) -> int:
        """The 1-based index of a component.

        Parameters
        ----------
        key : int or str
            A 1-based index, 'U(i)' or a uname.

        Returns
        -------
        int
            The index, in 1..ndim.

        Raises
        ------
        KeyError
            If no component has that index or name.
        """
        i = _resolve(key, self.unames, "U", self.ndim)
        if i is None:
            raise KeyError(f"no solution component {key!r} (components: "
                           f"{[self.uname(k) for k in range(1, self.ndim + 1)]})")
        return i

    def parameter_index(self, key: Union[int, str]) -> int:
        """The 1-based index of a parameter.

        Parameters
        ----------
        key : int or str
            A 1-based index, 'PAR(i)' or a parname.

        Returns
        -------
        int
            The index, in 1..npar.

        Raises
        ------
        KeyError
            If no parameter has that index or name.
        """
        i = _resolve(key, self.parnames, "PAR", self.npar)
        if i is None:
            raise KeyError(f"no parameter {key!r} (parameters: "
                           f"{[self.parname(k) for k in range(1, self.npar + 1)]})")
        return i


@dataclass(eq=False)
class Solution(NamedComponents):
    """One labelled solution, as in an AUTO s-file.

    The constructor converts the arrays to float and checks their sizes; the
    names are normalised by :func:`normalize_names`.

    Attributes
    ----------
    label, ty, pt, branch : int
        The label, TY code, point number and branch number (``pt`` positive, as
        in AUTO's s-file; the branch's row has the stability sign).
    ntst, ncol : int
        The mesh intervals and collocation points per interval (``ntst = 0`` for
        a solution without a mesh, e.g. an equilibrium).
    t : ndarray, shape (nnodes,)
        The nodes in [0, 1]: the mesh points plus NCOL-1 equally spaced interior
        points per interval, ``nnodes = NTST*NCOL + 1`` when ``ntst > 0``.
    u : ndarray, shape (nnodes, ndim)
        The profile at the nodes.
    par : ndarray, shape (npar,)
        All parameters, ``par[i-1] = PAR(i)``.
    icp : list of int
        The free parameters (1-based, NFPR of them).
    udot : ndarray, shape (nnodes, ndim), or None
        The profile's part of the branch direction.
    pardot : ndarray, shape (nfpr,), or None
        The free parameters' part of the branch direction.
    unames, parnames : dict of int to str
        Names of components and parameters by 1-based index.
    isw, ips, npari, ipriv : int
        The remaining fields of AUTO's s-file header.
    header_nfpr : int
        The header's NFPR, kept for a solution read without direction (whose
        icp AUTO does not store).
    problem : object or None
        The compiled problem it solves (set by :func:`coathanger.run`; None for
        a solution read from a file).
    constants : mapping or None
        The validated constants of its run (None when read from a file).
    max_label : int or None
        The largest label of that run (a restart numbers its labels after it).
    eigenvalues : ndarray, shape (neig,), complex, or None
        With NEIG > 0 the NEIG eigenvalues nearest 0 of the linearisation, for
        equilibria (IPS=1) all NDIM of F_u, for periodic orbits (IPS=2) the NDIM
        Floquet multipliers; None if not computed or failed.

    Raises
    ------
    ValueError
        If ``u`` does not have a row per node, or the nodes do not number
        ``NTST*NCOL + 1``.
    """

    label: int
    ty: int
    pt: int
    branch: int
    ntst: int
    ncol: int
    t: np.ndarray
    u: np.ndarray
    par: np.ndarray
    icp: list = field(default_factory=lambda: [1])
    udot: Optional[np.ndarray] = None
    pardot: Optional[np.ndarray] = None
    unames: dict = field(default_factory=dict)
    parnames: dict = field(default_factory=dict)
    isw: int = 1
    ips: int = 4
    npari: int = 0
    ipriv: int = 0
    header_nfpr: int = 0
    problem: Any = None
    constants: Optional[Mapping] = None
    max_label: Optional[int] = None
    #: The eigenvalues at this solution (complex; None if not computed or
    #: failed): with NEIG > 0 the NEIG nearest 0 of the linearisation, for
    #: equilibria (IPS=1) all NDIM of F_u, for periodic orbits (IPS=2) the
    #: NDIM Floquet multipliers. Its stability is the sign of its
    #: row's PT in the branch (< 0 stable); ``pt`` here stays positive, as in
    #: AUTO's s-file.
    eigenvalues: Optional[np.ndarray] = None

    def __post_init__(self):
        self.label, self.ty, self.pt = int(self.label), int(self.ty), int(self.pt)
        self.branch, self.ntst, self.ncol = (int(self.branch), int(self.ntst),
                                             int(self.ncol))
        self.t = np.asarray(self.t, dtype=float).reshape(-1)
        u = np.asarray(self.u, dtype=float)
        if u.ndim == 1:
            u = u.reshape(len(self.t), -1) if len(self.t) else u[None, :]
        self.u = u
        if u.shape[0] != len(self.t):
            raise ValueError(f"Solution {self.label}: u has {u.shape[0]} rows "
                             f"but t has {len(self.t)} nodes")
        if self.ntst > 0 and len(self.t) != self.ntst * self.ncol + 1:
            raise ValueError(
                f"Solution {self.label}: {len(self.t)} nodes, but NTST={self.ntst}"
                f" NCOL={self.ncol} need NTST*NCOL+1 = "
                f"{self.ntst * self.ncol + 1}")
        self.par = np.asarray(self.par, dtype=float).reshape(-1)
        self.icp = [int(i) for i in np.atleast_1d(self.icp)]
        if self.udot is not None:
            self.udot = np.asarray(self.udot, dtype=float).reshape(u.shape)
        if self.pardot is not None:
            self.pardot = np.asarray(self.pardot, dtype=float).reshape(-1)
        self.unames = normalize_names(self.unames)
        self.parnames = normalize_names(self.parnames)

    # --- sizes and names
    @property
    def ndim(self) -> int:
        """NDIM, the number of components of ``u``."""
        return self.u.shape[1]

    @property
    def npar(self) -> int:
        """The number of parameters stored in ``par``."""
        return len(self.par)

    @property
    def nnodes(self) -> int:
        """The number of nodes, ``len(t)``."""
        return len(self.t)

    @property
    def nfpr(self) -> int:
        """Number of free parameters: len(icp), or the NFPR of the s-file
        header this solution came from when its icp is not known."""
        return len(self.icp) if self.icp else self.header_nfpr

    @property
    def ty_name(self) -> str:
        """AUTO's short name of the TY code ('BP', 'UZ', ...; '' for 0)."""
        return ty_name(self.ty)

    @property
    def multipliers(self) -> Optional[np.ndarray]:
        """A periodic orbit's (IPS=2) Floquet multipliers (NDIM,) complex,
        the trivial one first, the others by the distance of |mu| from 1
        (AUTO's order); None for other solutions."""
        return self.eigenvalues if self.ips == 2 else None

    @property
    def lyapunov(self) -> Optional[float]:
        """The first Lyapunov coefficient l1 at a Hopf point of equilibria
        (an HB of IPS=1; :func:`coathanger.lyapunov.first_lyapunov_coefficient`):
        < 0 supercritical, > 0 subcritical. None for other solutions and for
        one read from a file (no problem to differentiate). Computed on first
        use (it needs sympy, also for a built-in problem) and kept."""
        if self.ips != 1 or self.ty != TY_HB or self.problem is None:
            return None
        if "_lyapunov" not in self.__dict__:
            from .lyapunov import first_lyapunov_coefficient
            self.__dict__["_lyapunov"] = first_lyapunov_coefficient(self.problem, self.u[0], self.par)
        return self.__dict__["_lyapunov"]

    @property
    def has_direction(self) -> bool:
        """Whether the branch direction (``udot`` and ``pardot``) is known."""
        return self.udot is not None and self.pardot is not None

    def __repr__(self) -> str:
        return (f"Solution(label={self.label}, {self.ty_name or self.ty!r}, "
                f"branch={self.branch}, pt={self.pt}, ntst={self.ntst}, "
                f"ncol={self.ncol}, ndim={self.ndim}, npar={self.npar})")

    def component(self, key: Union[int, str]) -> np.ndarray:
        """One component of the profile.

        Parameters
        ----------
        key : int or str
            A 1-based index, 'U(i)' or a uname.

        Returns
        -------
        ndarray, shape (nnodes,)
            Its values at the nodes (a view of ``u``).

        Raises
        ------
        KeyError
            If no component has that index or name.
        """
        return self.u[:, self.component_index(key) - 1]

    def parameter(self, key: Union[int, str]) -> float:
        """The value of one parameter.

        Parameters
        ----------
        key : int or str
            A 1-based index, 'PAR(i)' or a parname.

        Returns
        -------
        float
            PAR(i).

        Raises
        ------
        KeyError
            If no parameter has that index or name.
        """
        return float(self.par[self.parameter_index(key) - 1])

    def __getitem__(self, key):
        """AUTO-like access: 't', a component name ('u', 'U(1)') -> array;
        a parameter name ('lambda', 'PAR(1)') -> value; 'LAB', 'TY',
        'TY name', 'PT', 'BR', 'NTST', 'NCOL', 'ISW' -> header fields."""
        simple = {"t": lambda: self.t, "LAB": lambda: self.label,
                  "TY": lambda: self.ty_name, "TY number": lambda: self.ty,
                  "TY name": lambda: self.ty_name, "PT": lambda: self.pt,
                  "BR": lambda: self.branch, "NTST": lambda: self.ntst,
                  "NCOL": lambda: self.ncol, "ISW": lambda: self.isw,
                  "IPS": lambda: self.ips}
        if isinstance(key, str) and key in simple:
            return simple[key]()
        if isinstance(key, str):
            m = _INDEXED.match(key)
            if m:
                if m.group(1).upper() == "U":
                    return self.component(key)
                return self.parameter(key)
            if key in self.unames.values():
                return self.component(key)
            if key in self.parnames.values():
                return self.parameter(key)
        raise KeyError(key)

    # --- measures
    def l2norm(self, thu=None) -> float:
        """AUTO's L2-NORM of this solution (see :func:`auto_l2norm`).

        Parameters
        ----------
        thu : array_like, shape (ndim,), optional
            AUTO's THU weights of the components; all 1 by default.

        Returns
        -------
        float
            The norm.
        """
        return auto_l2norm(self.t, self.u, self.ncol, thu)

    def integral(self, key: Union[int, str]) -> float:
        """AUTO's INTEGRAL of one component over [0, 1] (see :func:`auto_integral`).

        Parameters
        ----------
        key : int or str
            A 1-based index, 'U(i)' or a uname.

        Returns
        -------
        float
            The integral.

        Raises
        ------
        KeyError
            If no component has that index or name.
        """
        return auto_integral(self.t, self.u, self.ncol,
                             self.component_index(key))

    @property
    def mesh(self) -> np.ndarray:
        """The NTST+1 mesh points (every NCOL-th node)."""
        return self.t[::self.ncol] if self.ncol > 0 else self.t.copy()

    def copy(self) -> "Solution":
        """A deep copy.

        Returns
        -------
        Solution
            The copy (arrays, names and provenance copied).
        """
        return copy.deepcopy(self)

    def to_dict(self, arrays: bool = True) -> dict:
        """Machine-readable numbers of this solution, for JSON.

        Parameters
        ----------
        arrays : bool, optional
            Whether to include ``t``, ``u`` (by component name) and, when known,
            ``udot`` and ``pardot``.

        Returns
        -------
        dict
            The header fields, the parameters by name and the L2-NORM (None without
            a mesh), as plain Python numbers and lists (NaN and infinities as None).
        """
        d = {"label": self.label, "ty": self.ty, "ty_name": self.ty_name,
             "pt": self.pt, "branch": self.branch, "ntst": self.ntst,
             "ncol": self.ncol, "ndim": self.ndim, "npar": self.npar,
             "isw": self.isw, "icp": list(self.icp),
             "par": {self.parname(i + 1): float(v)
                     for i, v in enumerate(self.par)},
             "l2norm": self.l2norm() if self.ntst > 0 else None}
        if arrays:
            d["t"] = self.t
            d["u"] = {self.uname(i + 1): self.u[:, i] for i in range(self.ndim)}
            if self.udot is not None:
                d["udot"] = {self.uname(i + 1): self.udot[:, i]
                             for i in range(self.ndim)}
            if self.pardot is not None:
                d["pardot"] = self.pardot
        return _jsonable(d)


# --------------------------------------------------------------------------
# Point (one row of a branch)
# --------------------------------------------------------------------------

@dataclass(eq=False)
class Point:
    """One computed point of a branch (a b-file row) and, when the point is labelled
    and stored, its :class:`Solution`.

    ``point["name"]`` is the value of the branch's column of that name at this
    point (see :meth:`Branch.column`).

    Attributes
    ----------
    branch : Branch
        The branch the point belongs to.
    index : int
        Its row in the branch (0-based).
    """

    branch: "Branch"
    index: int

    @property
    def pt(self) -> int:
        """The point number PT (negative: stable, as in AUTO's b-file)."""
        return int(self.branch.pt[self.index])

    @property
    def ty(self) -> int:
        """The TY code."""
        return int(self.branch.ty[self.index])

    @property
    def ty_name(self) -> str:
        """AUTO's short name of the TY code."""
        return ty_name(self.ty)

    @property
    def lab(self) -> int:
        """The label (0 when unlabelled); also ``label``."""
        return int(self.branch.lab[self.index])

    label = lab

    @property
    def par(self) -> np.ndarray:
        """The parameters at this point, shape (npar,) (a view of the branch's row)."""
        return self.branch.par[self.index]

    @property
    def l2norm(self) -> float:
        """The L2-NORM at this point."""
        return float(self.branch.l2norm[self.index])

    @property
    def solution(self) -> Optional[Solution]:
        """The stored :class:`Solution` of this point, or None when it is unlabelled or not stored.
        """
        if self.lab == 0:
            return None
        return self.branch._solution_by_label(self.lab)

    def __getitem__(self, name: str):
        return self.branch.column(name)[self.index]

    def __repr__(self) -> str:
        return (f"Point(BR={self.branch.number}, PT={self.pt}, "
                f"TY={self.ty_name or self.ty}, LAB={self.lab})")


# --------------------------------------------------------------------------
# Branch
# --------------------------------------------------------------------------

def _as_2d(a, n: int, width: Optional[int], what: str) -> np.ndarray:
    if a is None:
        return np.full((n, width or 0), np.nan)
    a = np.asarray(a, dtype=float)
    if a.ndim == 1:
        a = a.reshape(n, -1) if n else a.reshape(0, -1)
    if a.shape[0] != n:
        raise ValueError(f"Branch: {what} has {a.shape[0]} rows, expected {n}")
    return a


@dataclass(eq=False)
class Branch(NamedComponents):
    """One branch: a row per computed point plus the labelled solutions.

    Unknown values are NaN (e.g. parameters that a b-file does not list). The
    constructor fills what is not given (``pt`` 1..n, ``ty`` and ``lab`` 0, the
    names and sizes from the first solution) and converts the arrays.

    Attributes
    ----------
    number : int
        The branch number BR.
    icp : list of int or str
        AUTO's user ICP list: the first NFPR entries are the free parameters,
        further ones are only printed.
    pt, ty, lab : ndarray, shape (npoints,), int
        Point numbers (< 0 = stable), TY codes and labels (0 = unlabelled).
    par : ndarray, shape (npoints, npar)
        The parameters at every point.
    l2norm : ndarray, shape (npoints,)
        AUTO's L2-NORM at every point.
    umax, umin, u0, u1 : ndarray, shape (npoints, ndim)
        The maximum and minimum of every component over [0, 1], and its values
        at t = 0 and t = 1.
    solutions : list of Solution
        The stored labelled solutions.
    constants : mapping or None
        The constants of the run (set by :func:`coathanger.run`).
    parnames, unames : dict of int to str
        Names of parameters and components by 1-based index.
    columns : dict of str to ndarray, shape (npoints,)
        Extra named columns, e.g. those read from a b-file ('INTEGRAL u') or
        measures the engine supplies; :meth:`column` finds them by name.
    stats : object or None
        The engine's RunStats (seconds, steps, Newton iterations,
        factorisations); None for a branch read from a file.
    status : int
        The engine's status code, 0 = finished normally.
    message : str
        Why it stopped, '' when it simply finished.
    eigenvalues : ndarray, shape (npoints, neig), complex, or None
        The eigenvalues at every point (NaN where fewer were found or the
        spectrum failed); for periodic orbits (IPS=2) the NDIM Floquet
        multipliers.
    nunstable : ndarray, shape (npoints,), int, or None
        The number of unstable eigenvalues (or multipliers) at every point, -1
        when unknown.

    Raises
    ------
    ValueError
        If an array does not have a row per point.
    """

    number: int = 1
    icp: Sequence[int] = (1,)
    pt: Optional[np.ndarray] = None
    ty: Optional[np.ndarray] = None
    lab: Optional[np.ndarray] = None
    par: Optional[np.ndarray] = None
    l2norm: Optional[np.ndarray] = None
    umax: Optional[np.ndarray] = None
    umin: Optional[np.ndarray] = None
    u0: Optional[np.ndarray] = None
    u1: Optional[np.ndarray] = None
    solutions: list = field(default_factory=list)
    constants: Optional[Mapping] = None
    parnames: dict = field(default_factory=dict)
    unames: dict = field(default_factory=dict)
    columns: dict = field(default_factory=dict)
    stats: Any = None
    status: int = 0
    message: str = ""
    #: With NEIG > 0 (or IPS=1: NEIG = NDIM, F_u's): (npoints, NEIG) complex
    #: eigenvalues at every point (NaN where fewer were found or the spectrum
    #: failed) and ``nunstable``
    #: (npoints,) the count with Re > tolerance (-1: unknown); pt < 0 = stable.
    #: For periodic orbits (IPS=2) the NDIM Floquet multipliers (also
    #: ``multipliers``), nunstable those outside the unit circle.
    eigenvalues: Optional[np.ndarray] = None
    nunstable: Optional[np.ndarray] = None

    def __post_init__(self):
        self.number = int(self.number)
        icp = self.icp
        icp = [icp] if isinstance(icp, (str, int, np.integer)) else list(icp)
        self.icp = [i if isinstance(i, str) else int(i) for i in icp]
        n = None
        for a in (self.pt, self.ty, self.lab, self.par, self.l2norm,
                  self.umax):
            if a is not None:
                n = len(a)
                break
        n = 0 if n is None else n
        self.pt = (np.arange(1, n + 1) if self.pt is None
                   else np.asarray(self.pt, dtype=int).reshape(-1))
        self.ty = (np.zeros(n, int) if self.ty is None
                   else np.asarray(self.ty, dtype=int).reshape(-1))
        self.lab = (np.zeros(n, int) if self.lab is None
                    else np.asarray(self.lab, dtype=int).reshape(-1))
        for name in ("pt", "ty", "lab"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"Branch {self.number}: {name} has "
                                 f"{len(getattr(self, name))} entries, expected {n}")
        self.parnames = normalize_names(self.parnames)
        self.unames = normalize_names(self.unames)
        sol0 = self.solutions[0] if self.solutions else None
        if not self.parnames and sol0 is not None:
            self.parnames = dict(sol0.parnames)
        if not self.unames and sol0 is not None:
            self.unames = dict(sol0.unames)
        npar = None
        if self.par is None:
            npar = max([sol0.npar if sol0 is not None else 0]
                       + [i for i in self.icp if isinstance(i, int)]
                       + list(self.parnames))
        self.par = _as_2d(self.par, n, npar, "par")
        ndim = None
        for a in (self.umax, self.umin, self.u0, self.u1):
            if a is not None:
                a = np.asarray(a)
                ndim = a.shape[1] if a.ndim == 2 else (a.size // n if n else 0)
                break
        if ndim is None:
            ndim = sol0.ndim if sol0 is not None else max([0] + list(self.unames))
        self.umax = _as_2d(self.umax, n, ndim, "umax")
        self.umin = _as_2d(self.umin, n, ndim, "umin")
        self.u0 = _as_2d(self.u0, n, ndim, "u0")
        self.u1 = _as_2d(self.u1, n, ndim, "u1")
        self.l2norm = (np.full(n, np.nan) if self.l2norm is None
                       else np.asarray(self.l2norm, dtype=float).reshape(-1))
        self.solutions = list(self.solutions)
        self.columns = {k: np.asarray(v) for k, v in self.columns.items()}

    # --- sizes and names
    def __len__(self) -> int:
        return len(self.pt)

    @property
    def npoints(self) -> int:
        """The number of computed points (rows), also ``len(branch)``."""
        return len(self.pt)

    @property
    def npar(self) -> int:
        """The number of parameters per row of ``par``."""
        return self.par.shape[1]

    @property
    def ndim(self) -> int:
        """NDIM, the number of components of ``umax`` and the like."""
        return self.umax.shape[1]

    @property
    def periodic(self) -> bool:
        """Whether this is a branch of periodic orbits (IPS=2)."""
        try:
            return int((self.constants or {}).get("IPS", 0)) == 2
        except (TypeError, ValueError):
            return False

    @property
    def multipliers(self) -> Optional[np.ndarray]:
        """Periodic orbits (IPS=2): (npoints, NDIM) complex Floquet multipliers
        of every point, the trivial one first (its distance from 1 is an
        accuracy check), the others by the distance of |mu| from 1 (AUTO's
        order); None for other branches."""
        return self.eigenvalues if self.periodic else None

    @property
    def ty_names(self) -> list[str]:
        """AUTO's short names of the TY codes, one per point."""
        return [ty_name(c) for c in self.ty]

    def __repr__(self) -> str:
        labs = ", ".join(f"{ty_name(t) or t}{l}" for t, l in
                         zip(self.ty, self.lab) if l != 0)
        return (f"Branch({self.number}, {self.npoints} points, icp={self.icp}, "
                f"labels: {labs or 'none'}, {len(self.solutions)} solutions)")

    def icp_indices(self) -> list[int]:
        """ICP as 1-based indices, names resolved through ``parnames``.

        Returns
        -------
        list of int
            One index per entry of ``icp``.

        Raises
        ------
        KeyError
            If an entry is not a known parameter.
        """
        out = []
        for k in self.icp:
            i = _resolve(k, self.parnames, "PAR")
            if i is None:
                raise KeyError(f"Branch {self.number}: ICP entry {k!r} is not "
                               f"a known parameter")
            out.append(i)
        return out

    # --- columns
    def column(self, name: Union[str, int]) -> np.ndarray:
        """A column of the branch by name.

        Parameters
        ----------
        name : str or int
            A parameter ('lambda', 'PAR(1)' or a 1-based index), 'L2-NORM',
            'MAX x' / 'MIN x' (x a uname or 'U(i)'), 'x(0)' / 'x(1)' (the value at
            t = 0 / t = 1), 'PT', 'TY', 'TY number', 'TY name', 'LAB', 'BR', or any
            name in ``columns`` (e.g. 'INTEGRAL u' read from a b-file).

        Returns
        -------
        ndarray, shape (npoints,)
            The column (object dtype for 'TY name').

        Raises
        ------
        KeyError
            If no column has that name; the message lists the known ones.
        """
        if isinstance(name, str):
            if name in self.columns:
                return self.columns[name]
            s = name.strip()
            if s in self.columns:
                return self.columns[s]
            fixed = {"PT": self.pt, "TY": self.ty, "TY number": self.ty,
                     "LAB": self.lab, "BR": np.full(len(self), self.number),
                     "L2-NORM": self.l2norm}
            if s in fixed:
                return fixed[s]
            if s == "TY name":
                return np.array(self.ty_names, dtype=object)
            m = re.fullmatch(r"(MAX|MIN)\s+(.+)", s)
            if m:
                i = _resolve(m.group(2), self.unames, "U", self.ndim)
                if i is not None:
                    arr = self.umax if m.group(1) == "MAX" else self.umin
                    return arr[:, i - 1]
            m = re.fullmatch(r"(.+)\(([01])\)", s)
            if m:
                i = _resolve(m.group(1), self.unames, "U", self.ndim)
                if i is not None:
                    return (self.u0 if m.group(2) == "0" else self.u1)[:, i - 1]
        i = _resolve(name, self.parnames, "PAR", self.npar)
        if i is not None:
            return self.par[:, i - 1]
        raise KeyError(f"Branch {self.number}: no column {name!r}; known: "
                       f"{self.column_names()}")

    def __getitem__(self, key):
        if isinstance(key, (int, np.integer)):
            return self.point(int(key))
        return self.column(key)

    def column_names(self) -> list[str]:
        """The names :meth:`column` knows, in b-file order.

        Returns
        -------
        list of str
            The parameters, 'L2-NORM', 'MAX x', 'MIN x', 'x(0)', 'x(1)' for every
            component, then the extra ``columns``.
        """
        names = [self.parname(i) for i in range(1, self.npar + 1)]
        names += ["L2-NORM"]
        names += [f"MAX {self.uname(i)}" for i in range(1, self.ndim + 1)]
        names += [f"MIN {self.uname(i)}" for i in range(1, self.ndim + 1)]
        names += [f"{self.uname(i)}(0)" for i in range(1, self.ndim + 1)]
        names += [f"{self.uname(i)}(1)" for i in range(1, self.ndim + 1)]
        return names + [k for k in self.columns if k not in names]

    # --- points and labels
    def point(self, index: int) -> Point:
        """One point of the branch.

        Parameters
        ----------
        index : int
            The row, 0-based; negative counts from the end.

        Returns
        -------
        Point
            The point.

        Raises
        ------
        IndexError
            If the branch has no such row.
        """
        n = len(self)
        if index < 0:
            index += n
        if not 0 <= index < n:
            raise IndexError(f"Branch {self.number} has {n} points")
        return Point(self, index)

    def points(self) -> list[Point]:
        """All points of the branch.

        Returns
        -------
        list of Point
            One per row, in order.
        """
        return [Point(self, i) for i in range(len(self))]

    def labels(self) -> list[int]:
        """The labels of the labelled points, in order.

        Returns
        -------
        list of int
            From the rows, or from the stored solutions for a branch without rows.
        """
        if len(self):
            return [int(l) for l in self.lab if l != 0]
        return [s.label for s in self.solutions]

    def indices_of_type(self, name: str) -> list[int]:
        """The rows whose TY has an AUTO name.

        Parameters
        ----------
        name : str
            A type name ('BP', 'LP', 'UZ', 'EP', 'MX', 'RG', ...), any case.

        Returns
        -------
        list of int
            The 0-based rows, in order (code 0 never matches).
        """
        name = name.upper()
        return [i for i, c in enumerate(self.ty) if _ty_matches(c, name)]

    def points_of_type(self, name: str) -> list[Point]:
        """The points whose TY has an AUTO name; AUTO's ``branch("BP")`` selection.

        Parameters
        ----------
        name : str
            A type name ('BP', 'LP', 'UZ', 'EP', 'MX', 'RG', ...), any case.

        Returns
        -------
        list of Point
            The points, in order.
        """
        return [Point(self, i) for i in self.indices_of_type(name)]

    def _solution_by_label(self, label: int) -> Optional[Solution]:
        for s in self.solutions:
            if s.label == label:
                return s
        return None

    def solution(self, label: Union[int, str]) -> Solution:
        """A stored solution of this branch.

        Parameters
        ----------
        label : int or str
            A label number, or an AUTO label string ('BP1' = the first BP of this
            branch).

        Returns
        -------
        Solution
            The solution.

        Raises
        ------
        KeyError
            If there is no such label or no stored solution for it, or the string
            names a type without a count ('BP').
        ValueError
            If the string is not an AUTO label.
        TypeError
            If the label is neither a number nor a string.
        """
        label = _label_of(label)
        if isinstance(label, str):
            name, count = parse_label_spec(label)
            if count is None:
                raise KeyError(f"{label!r} names a type, not one solution; "
                               f"use points_of_type or {label}1")
            lab = self._nth_label_of_type(name, count)
            if lab is None:
                raise KeyError(f"Branch {self.number}: no {label}")
            label = lab
        s = self._solution_by_label(int(label))
        if s is None:
            raise KeyError(f"Branch {self.number}: no stored solution with "
                           f"label {label}")
        return s

    def _labelled_of_type(self, name: str) -> list[int]:
        if len(self):
            return [int(self.lab[i]) for i in self.indices_of_type(name)
                    if self.lab[i] != 0]
        return [s.label for s in self.solutions if _ty_matches(s.ty, name)]

    def _nth_label_of_type(self, name: str, count: int) -> Optional[int]:
        labs = self._labelled_of_type(name)
        return labs[count - 1] if 1 <= count <= len(labs) else None

    def __call__(self, label=None):
        return BifurcationDiagram([self])(label)

    def __add__(self, other):
        return BifurcationDiagram([self]) + other

    def copy(self) -> "Branch":
        """A deep copy.

        Returns
        -------
        Branch
            The copy, with copies of its solutions.
        """
        return copy.deepcopy(self)

    def to_dict(self, solutions: bool = False) -> dict:
        """Machine-readable numbers of this branch, for JSON.

        Parameters
        ----------
        solutions : bool, optional
            Whether to include the stored solutions (:meth:`Solution.to_dict`).

        Returns
        -------
        dict
            ``number``, ``icp``, ``npoints``, the names, every column by name
            (``columns``) and the labelled points with their parameter values
            (``labelled``), as plain Python numbers and lists (NaN and infinities as
            None).
        """
        cols: dict[str, Any] = {"PT": self.pt, "TY": self.ty,
                                "TY name": self.ty_names, "LAB": self.lab}
        for i in range(1, self.npar + 1):
            cols[self.parname(i)] = self.par[:, i - 1]
        cols["L2-NORM"] = self.l2norm
        for i in range(1, self.ndim + 1):
            cols[f"MAX {self.uname(i)}"] = self.umax[:, i - 1]
            cols[f"MIN {self.uname(i)}"] = self.umin[:, i - 1]
            cols[f"{self.uname(i)}(0)"] = self.u0[:, i - 1]
            cols[f"{self.uname(i)}(1)"] = self.u1[:, i - 1]
        for k, v in self.columns.items():
            cols.setdefault(k, v)
        labelled = []
        for i in range(len(self)):
            if self.lab[i] == 0:
                continue
            labelled.append({
                "label": int(self.lab[i]), "ty": int(self.ty[i]),
                "ty_name": ty_name(self.ty[i]), "pt": int(self.pt[i]),
                "index": i,
                "par": {self.parname(j + 1): self.par[i, j]
                        for j in range(self.npar)},
                "l2norm": self.l2norm[i]})
        d = {"number": self.number, "icp": list(self.icp),
             "npoints": len(self), "parnames": self.parnames,
             "unames": self.unames, "columns": cols, "labelled": labelled}
        if solutions:
            d["solutions"] = [s.to_dict() for s in self.solutions]
        return _jsonable(d)


# --------------------------------------------------------------------------
# BifurcationDiagram
# --------------------------------------------------------------------------

class BifurcationDiagram:
    """An ordered list of :class:`Branch` objects with AUTO-style access.

    - ``d[i]`` the i-th branch, ``d["BP1"]`` / ``d.solution("BP1")`` the first
      BP solution across the diagram, ``d.solution(5)`` the solution with label
      5;
    - ``d("BP")`` all BP solutions, ``d([2, 'UZ3'])`` a list, ``d()`` all;
    - ``d1 + d2`` concatenation, ``d.relabel()`` labels renumbered 1..N in
      branch order (AUTO's ``rl``);
    - ``d.to_dict()``, ``d.to_json()`` machine-readable numbers.

    Parameters
    ----------
    branches : iterable of Branch, optional
        The branches, in order.
    status : int, optional
        How the run that made it ended (0 = normally).
    message : str, optional
        Why it ended, '' when it simply finished.
    start_solution : Solution or None, optional
        The solution the run was restarted from (None for a fresh start).

    Raises
    ------
    TypeError
        If an item of ``branches`` is not a Branch.
    """

    def __init__(self, branches: Iterable[Branch] = (), *, status: int = 0,
                 message: str = "", start_solution: Optional[Solution] = None):
        self.branches: list[Branch] = []
        for b in branches:
            self.append(b)
        self.status = int(status)
        self.message = str(message)
        self.start_solution = start_solution

    # --- list behaviour
    def append(self, branch: Branch) -> None:
        """Add a branch at the end.

        Parameters
        ----------
        branch : Branch
            The branch.

        Raises
        ------
        TypeError
            If it is not a Branch.
        """
        if not isinstance(branch, Branch):
            raise TypeError(f"expected a Branch, got {type(branch).__name__}")
        self.branches.append(branch)

    def extend(self, branches: Iterable[Branch]) -> None:
        """Add branches at the end, in order.

        Parameters
        ----------
        branches : iterable of Branch
            The branches.

        Raises
        ------
        TypeError
            If an item is not a Branch.
        """
        for b in branches:
            self.append(b)

    def __len__(self) -> int:
        return len(self.branches)

    def __iter__(self) -> Iterator[Branch]:
        return iter(self.branches)

    def __getitem__(self, key):
        if isinstance(key, slice):
            return BifurcationDiagram(self.branches[key])
        if isinstance(key, (int, np.integer)):
            return self.branches[int(key)]
        return self.solution(key)

    def __add__(self, other) -> "BifurcationDiagram":
        if isinstance(other, Branch):
            other = [other]
        elif isinstance(other, BifurcationDiagram):
            other = other.branches
        else:
            other = list(other)
        return BifurcationDiagram(self.branches + list(other))

    def __radd__(self, other) -> "BifurcationDiagram":
        if other == 0:      # sum([...])
            return BifurcationDiagram(self.branches)
        if isinstance(other, Branch):
            other = [other]
        return BifurcationDiagram(list(other) + self.branches)

    def __repr__(self) -> str:
        return (f"BifurcationDiagram({len(self)} branches, labels "
                f"{self.labels()})")

    # --- solutions and labels
    @property
    def solutions(self) -> list[Solution]:
        """All stored solutions, branch by branch in order."""
        return [s for b in self.branches for s in b.solutions]

    def labels(self) -> list[int]:
        """The labels of all branches, branch by branch in order.

        Returns
        -------
        list of int
            The labels.
        """
        return [l for b in self.branches for l in b.labels()]

    def points_of_type(self, name: str) -> list[Point]:
        """The points of all branches whose TY has an AUTO name.

        Parameters
        ----------
        name : str
            A type name ('BP', 'LP', 'UZ', 'EP', 'MX', 'RG', ...), any case.

        Returns
        -------
        list of Point
            The points, branch by branch in order.
        """
        return [p for b in self.branches for p in b.points_of_type(name)]

    def solution(self, label: Union[int, str]) -> Solution:
        """A solution by label number or AUTO label string; also ``getLabel``.

        Parameters
        ----------
        label : int or str
            A label number (the first match in branch order), or an AUTO label
            string ('BP1' = the first BP across the diagram, 'UZ3' the third UZ).

        Returns
        -------
        Solution
            The solution.

        Raises
        ------
        KeyError
            If there is no such label or no stored solution for it, or the string
            names a type without a count ('BP').
        ValueError
            If the string is not an AUTO label.
        TypeError
            If the label is neither a number nor a string.
        """
        label = _label_of(label)
        if isinstance(label, int):
            for b in self.branches:
                s = b._solution_by_label(label)
                if s is not None:
                    return s
            raise KeyError(f"no solution with label {label} "
                           f"(labels: {self.labels()})")
        name, count = parse_label_spec(label)
        if count is None:
            raise KeyError(f"{label!r} names a type, not one solution: use "
                           f"diagram({label!r}) for all of them or {label}1")
        n = count
        for b in self.branches:
            labs = b._labelled_of_type(name)
            if n <= len(labs):
                s = b._solution_by_label(labs[n - 1])
                if s is None:
                    raise KeyError(f"{label} (label {labs[n - 1]}) has no "
                                   "stored solution")
                return s
            n -= len(labs)
        raise KeyError(f"no {label}: the diagram has "
                       f"{count - n} {name} points")

    getLabel = solution   # AUTO's name

    def solutions_of_type(self, name: str) -> list[Solution]:
        """The stored solutions of the labelled points of one type.

        Parameters
        ----------
        name : str
            A type name ('BP', 'LP', 'UZ', ...), any case.

        Returns
        -------
        list of Solution
            Branch by branch in order; labelled points without a stored solution are
            skipped.
        """
        name = name.upper()
        out = []
        for b in self.branches:
            for lab in b._labelled_of_type(name):
                s = b._solution_by_label(lab)
                if s is not None:
                    out.append(s)
        return out

    def __call__(self, label=None):
        """AUTO's ``bd(label)``: None -> all solutions; an int or 'BP1' ->
        that solution; a type name 'BP' -> list of those solutions; a list ->
        list of the solutions named by its items."""
        if label is None:
            return self.solutions
        if isinstance(label, (list, tuple)):
            out = []
            for item in label:
                r = self(item)
                out.extend(r if isinstance(r, list) else [r])
            return out
        label = _label_of(label)
        if isinstance(label, str):
            name, count = parse_label_spec(label)
            if count is None:
                return self.solutions_of_type(name)
        return self.solution(label)

    # --- transformations
    def relabel(self, start: int = 1) -> "BifurcationDiagram":
        """A copy with the labels renumbered, AUTO's ``rl``.

        The labelled points get start, start+1, ... branch by branch in order;
        stored solutions get their point's new label.

        Parameters
        ----------
        start : int, optional
            The first new label.

        Returns
        -------
        BifurcationDiagram
            The relabelled copy (this diagram is unchanged).
        """
        new = copy.deepcopy(self)
        label = start
        for b in new.branches:
            mapping: dict[int, list[int]] = {}
            if len(b):
                for i in range(len(b)):
                    if b.lab[i] != 0:
                        mapping.setdefault(int(b.lab[i]), []).append(label)
                        b.lab[i] = label
                        label += 1
            for s in b.solutions:
                queue = mapping.get(s.label)
                if queue:
                    s.label = queue.pop(0)
                elif not len(b):
                    s.label = label
                    label += 1
        return new

    def copy(self) -> "BifurcationDiagram":
        """A deep copy.

        Returns
        -------
        BifurcationDiagram
            The copy, with copies of its branches.
        """
        return copy.deepcopy(self)

    def to_dict(self, solutions: bool = False) -> dict:
        """Machine-readable numbers of every branch, for JSON.

        Parameters
        ----------
        solutions : bool, optional
            Whether to include the stored solutions.

        Returns
        -------
        dict
            ``{"branches": [...]}``, one :meth:`Branch.to_dict` per branch.
        """
        return {"branches": [b.to_dict(solutions=solutions)
                             for b in self.branches]}

    def to_json(self, solutions: bool = False, **kw) -> str:
        """:meth:`to_dict` as a JSON string.

        Parameters
        ----------
        solutions : bool, optional
            Whether to include the stored solutions.
        **kw
            Passed to :func:`json.dumps` (``indent`` is 1 unless given).

        Returns
        -------
        str
            The JSON text.
        """
        kw.setdefault("indent", 1)
        return json.dumps(self.to_dict(solutions=solutions), **kw)
