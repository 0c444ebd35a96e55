"""What the chart scenes (chart_omega_B, chart_R_B) share: their own --set keys, the
executor (a process pool, a thread pool, in-process, or Dask), the loci and the
known points drawn over the chart, the figure."""

from __future__ import annotations

import ast
import contextlib
import math

import numpy as np

from coathanger.rod import charts


def number(text):
    """A --set value as a finite number.

    Parameters
    ----------
    text : str
        The value as typed.

    Returns
    -------
    float
        The number.

    Raises
    ------
    ValueError
        If it is not a finite number.
    """
    try:
        v = ast.literal_eval(text)
    except (ValueError, SyntaxError):
        raise ValueError("not a number") from None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError("not a finite number")
    return float(v)


def count(text):
    """A --set value as a positive integer.

    Parameters
    ----------
    text : str
        The value as typed.

    Returns
    -------
    int
        The count.

    Raises
    ------
    ValueError
        If it is not a positive integer.
    """
    v = number(text)
    if v != int(v) or v < 1:
        raise ValueError("not a positive integer")
    return int(v)


def executor_name(text):
    """A --set executor's name.

    Parameters
    ----------
    text : str
        The value as typed.

    Returns
    -------
    str
        'process', 'thread' or 'serial'.

    Raises
    ------
    ValueError
        For anything else.
    """
    if text not in ("process", "thread", "serial"):
        raise ValueError("give process, thread or serial")
    return text


def path(text):
    """A --set path (not empty).

    Parameters
    ----------
    text : str
        The value as typed.

    Returns
    -------
    str
        The path.

    Raises
    ------
    ValueError
        If it is empty.
    """
    if not text:
        raise ValueError("empty path")
    return text


#: the --set keys every chart scene takes besides its grid
COMMON_SETTINGS = {
    "workers": count,           # processes (or threads) of a new pool; default: the CPUs
    "executor": executor_name,  # process (default), thread, serial (in this process)
    "dask": path,               # a Dask scheduler's address, or 'local' (a LocalCluster of `workers`)
    "loci": path,               # fig15.json / fig20.json: loci drawn over the chart and checked
}


def pop_own(settings, own):
    """The scene's own settings apart from the rest.

    Parameters
    ----------
    settings : mapping
        The --set values.
    own : iterable of str
        The scene's own keys.

    Returns
    -------
    own : dict
        The scene's settings.
    rest : dict
        The rest: rod parameters and constants.
    """
    mine = {k: settings[k] for k in own if k in settings}
    return mine, {k: v for k, v in settings.items() if k not in own}


def grid(lo, hi, n, name, geometric=False):
    """One axis of a chart's grid.

    Parameters
    ----------
    lo, hi : float
        Its ends.
    n : int
        Its points.
    name : str
        The axis, for the message.
    geometric : bool, optional
        Geometric spacing (then lo > 0).

    Returns
    -------
    list of float
        The n values (lo alone when n = 1).

    Raises
    ------
    ValueError
        If n < 1, lo >= hi with n > 1, or lo <= 0 for a geometric grid.
    """
    if n < 1 or (n > 1 and not hi > lo) or (geometric and lo <= 0):
        raise ValueError(f"{name} grid: need {name}_min < {name}_max{' and min > 0' if geometric else ''}"
                         f" and n >= 1 (got {lo:g}, {hi:g}, {n})")
    if n == 1:
        return [float(lo)]
    return [float(v) for v in (np.geomspace(lo, hi, n) if geometric else np.linspace(lo, hi, n))]


@contextlib.contextmanager
def executor_for(own):
    """The executor of a chart from the scene's settings; a Dask client made here is closed at the end.

    Parameters
    ----------
    own : mapping
        The scene's own settings (workers, executor, dask).

    Yields
    ------
    tuple
        (executor: a name or a concurrent.futures executor, workers or None, a
        description).

    Raises
    ------
    ValueError
        If dask and executor are both set, or Dask is not installed.
    """
    workers = own.get("workers")
    if "dask" not in own:
        yield own.get("executor", "process"), workers, own.get("executor", "process")
        return
    if "executor" in own:
        raise ValueError("--set dask=... and executor=... exclude each other")
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ValueError("--set dask=...: Dask is not installed (pip install \".[dask]\")") from None
    address = own["dask"]
    if address == "local":
        cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        cluster, client = None, Client(address)
    try:
        yield client.get_executor(), None, f"dask ({address})"
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def result(params, grid, how, chart, known=None, loci=None):
    """A chart scene's JSON: its parameters, the chart, the known points, the loci checked.

    Parameters
    ----------
    params : dict
        The scene's parameters.
    grid : dict
        Its grid keys.
    how : str
        Where the chart ran (:func:`executor_for`).
    chart : dict
        The chart (:func:`coathanger.rod.charts.chart_omega_B` or ``chart_R_B``).
    known : list, optional
        Known points to check (:func:`known_checks`); None: no 'known_points'.
    loci : list, optional
        The loci read from a figure's JSON; with them, 'loci' and 'check'
        (:func:`coathanger.rod.charts.check_boundary`).

    Returns
    -------
    dict
        'params' (with 'grid' and 'run_on'), 'chart', and 'known_points',
        'loci', 'check' when given.
    """
    out = {"params": {**params, "grid": grid, "run_on": how}, "chart": chart}
    if known is not None:
        out["known_points"] = known_checks(chart, known)
    if loci is not None:
        out["loci"] = loci
        out["check"] = charts.check_boundary(chart, loci)
    return out


def chart_title(result, head, locus):
    """A chart's title: what it shows, its cells, how many are unstable or failed, the check.

    Parameters
    ----------
    result : dict
        What the scene's compute returned.
    head : str
        What the chart shows.
    locus : str
        What the boundary was checked against ('HH loci', 'Hopf locus').

    Returns
    -------
    str
    """
    c = result["chart"]
    n_unst = sum(bool(v) for row in c["unstable"] for v in row)
    text = f"{head} ({c['cells']} cells, {n_unst} unstable, {len(c['failures'])} failed)"
    if "check" in result:
        text += f"\nsign changes on the {locus} within {result['check']['tol']:g} cell: {result['check']['ok']}"
    return text


def known_checks(chart, points):
    """Each known point with whether the chart's neighbouring cells bracket it along an axis.

    Parameters
    ----------
    chart : dict
        The chart (its 'X' and 'Y' grids).
    points : list of tuple
        (name, (x, y), axis 'x' or 'y').

    Returns
    -------
    list of dict
        'name', 'x', 'y', 'axis', 'bracketed' (None when the point lies outside
        the grid).
    """
    X, Y = np.asarray(chart["X"], float), np.asarray(chart["Y"], float)
    out = []
    for name, (x, y), axis in points:
        inside = X.min() <= x <= X.max() and Y.min() <= y <= Y.max()
        out.append({"name": name, "x": x, "y": y, "axis": axis,
                    "bracketed": charts.brackets(chart, (x, y), axis) if inside else None})
    return out


def _edges(v, geometric=False):
    """Cell edges around the centres v (midpoints; geometric means for a geometric grid)."""
    v = np.asarray(v, float)
    if len(v) == 1:
        return np.array([v[0] * 0.8, v[0] * 1.25]) if geometric else np.array([v[0] - 0.5, v[0] + 0.5])
    if geometric:
        e = np.exp(_edges(np.log(v)))
        return e
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def _cell_edges(chart, ykind):
    """(XE, YE): the corners of the cells, (n_x + 1) by (n_y + 1): for (R, B) the cells follow
    B = pi^3 sqrt(R) + dB, so each is a quadrilateral between two R and two dB edges."""
    X = np.asarray(chart["X"], float)
    xe = _edges(X[:, 0])
    if chart["kind"] == "R_B":
        de = _edges(chart["dB"], geometric=True)
        XE = np.repeat(xe[:, None], len(de), axis=1)
        YE = np.repeat(de[None, :], len(xe), axis=0)
        if ykind == "B":
            YE = YE + np.pi ** 3 * np.sqrt(np.clip(XE, 0.0, None))
        return XE, YE
    ye = _edges(np.asarray(chart["Y"], float)[0])
    return np.meshgrid(xe, ye, indexing="ij")


def draw(result, path, title, *, boundary="max_re", xlabel, panels=(("B", "linear"),)):
    """Draw the chart coloured by max Re lambda, its stability boundary, the buckling curve, the loci or known points.

    Parameters
    ----------
    result : dict
        The scene's result ('chart', and optionally 'loci' and
        'known_points').
    path : str or os.PathLike
        The image file.
    title : str
        The figure's title.
    boundary : {'max_re', 'indicator'}, optional
        The 0 contour of max Re (damped charts), or the 1/2 contour of the
        unstable indicator (undamped spectra are on the axis to rounding when
        stable).
    xlabel : str
        The x axis' label.
    panels : tuple of tuple, optional
        (y, scale) per panel, y 'B' or 'dB' (B minus the buckling load).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt
    c = result["chart"]
    X = np.asarray(c["X"], float)
    Yb = np.asarray(c["Y"], float)
    V = np.array([[np.nan if v is None else v for v in row] for row in c["max_re"]], float)
    U = np.array([[np.nan if v is None else float(v) for v in row] for row in c["unstable"]], float)
    lim = max(float(np.nanmax(np.abs(V))) if np.isfinite(V).any() else 1.0, 1e-6)
    norm = mcolors.TwoSlopeNorm(vmin=-lim, vcenter=0.0, vmax=lim)
    cmap = plt.get_cmap("RdBu_r").with_extremes(bad="0.85")
    fig, axes = plt.subplots(1, len(panels), figsize=(6.0 * len(panels) + 1.2, 5.4), squeeze=False)
    for ax, (ykind, scale) in zip(axes[0], panels):
        Y = Yb if ykind == "B" else Yb - _buckling_at(result, X)
        XE, YE = _cell_edges(c, ykind)
        mesh = ax.pcolormesh(XE, YE, np.ma.masked_invalid(V), cmap=cmap, norm=norm, shading="flat")
        ax.plot(X.ravel(), Y.ravel(), ".", color="0.3", ms=1.5)
        if X.shape[0] > 1 and X.shape[1] > 1:
            field, level = (V, 0.0) if boundary == "max_re" else (U, 0.5)
            ax.contour(X, Y, np.ma.masked_invalid(field), levels=[level], colors="k", linewidths=1.6)
            ax.plot([], [], "k-", lw=1.6, label="stability boundary (" + (
                "max Re $\\lambda$ = 0)" if boundary == "max_re" else "between stable and unstable cells)"))
        for f in c["failures"]:
            for i, j in f["cells"]:
                ax.plot([X[i, j]], [Y[i, j]], "x", color="m", ms=6)
        if c["failures"]:
            ax.plot([], [], "x", color="m", label="failed cell (see JSON)")
        if ykind == "B":
            xs = np.linspace(XE.min(), XE.max(), 200)
            ax.plot(xs, _buckling_at(result, xs), ":", color="0.2", lw=1.2, label=c["buckling"]["name"])
        for k, loc in enumerate(result.get("loci", [])):
            lx, ly = np.asarray(loc["x"], float), np.asarray(loc["y"], float)
            if ykind != "B":
                ly = ly - _buckling_at(result, lx)
            ax.plot(lx, ly, "-", color=f"C{(k + 2) % 10}", lw=1.4, label=f"locus {loc['name']}")
        for pt in result.get("known_points", []):
            py = pt["y"] if ykind == "B" else pt["y"] - _buckling_at(result, np.array([pt["x"]]))[0]
            ax.plot([pt["x"]], [py], "*", mfc="gold", mec="k", ms=11, label=pt["name"])
        ax.set_yscale(scale)
        ax.set_xlim(XE.min(), XE.max())
        ax.set_ylim(YE.min(), YE.max())
        ax.set_xlabel(xlabel)
        ax.set_ylabel("B" if ykind == "B" else f"B - {c['buckling']['name'].split(' (')[0]}  ({scale} scale)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.subplots_adjust(bottom=0.24, top=0.88, left=0.08, right=0.86, wspace=0.25)
    cax = fig.add_axes([0.89, 0.24, 0.018, 0.64])
    fig.colorbar(mesh, cax=cax, label="max Re $\\lambda$ (red: unstable; grey: not computed)")
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=7.5, frameon=False)
    fig.suptitle(title, fontsize=9.5)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _buckling_at(result, x):
    """The first buckling load at x: pi^3 sqrt(R) (R_B), formula (B) (omega_B)."""
    c = result["chart"]
    x = np.asarray(x, float)
    if c["kind"] == "R_B":
        return np.pi ** 3 * np.sqrt(x)
    from coathanger.problems import rod as rod_model
    from coathanger.rod import exact
    p = {**rod_model.DEFAULTS, **c["params"]}
    return np.vectorize(lambda w: exact.branch_point(1, T=p["T"], omega=float(w), chi=p["chi"], P=p["P"],
                                                     Gamma=p["Gamma"]))(x)
