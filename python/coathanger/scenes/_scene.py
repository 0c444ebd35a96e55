"""What every scene shares: --set parsing, timing, the JSON summary, the figure.

A scene module defines ``NAME``, ``DESCRIPTION`` (one line),
``compute(settings) -> dict`` (the numbers its figure needs, computed and
nothing more) and ``draw(result, path)``. ``run_scene`` times ``compute``,
writes ``NAME.json`` (machine-readable numbers) and ``NAME.png``.
"""

from __future__ import annotations

import ast
import json
import os
import time

from coathanger.autofiles import check_output_directory
from coathanger.tempfiles import Temporaries
from coathanger.rod.driver import DEFAULT_CONSTANTS, DEFAULT_PARAMS, ROD_PARAMS

CONSTANT_KEYS = ("NTST", "NCOL", "IAD", "EPSL", "EPSU", "EPSS", "ITNW", "NWTN", "DSMAX", "DS", "NPR",
                 "DSMIN", "NMX", "THL", "THU")


def parse_settings(items, own=None) -> dict:
    """The values of --set KEY=VALUE items.

    Parameters
    ----------
    items : list of str
        The items.
    own : mapping, optional
        A scene's own keys, {key: converter(text) -> value} (its SETTINGS); a
        converter raises ValueError with what it expected.

    Returns
    -------
    dict
        The values by key (rod parameters and constants as Python literals).

    Raises
    ------
    ValueError
        If an item is not KEY=VALUE, the key is unknown, or the value is
        invalid (the message names the item).
    """
    own = own or {}
    out = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"--set {item!r}: expected KEY=VALUE")
        key, text = (x.strip() for x in item.split("=", 1))
        if key in own:
            try:
                out[key] = own[key](text)
            except ValueError as exc:
                raise ValueError(f"--set {key}={text}: {exc}") from None
            continue
        if key not in ROD_PARAMS and key not in CONSTANT_KEYS:
            mine = f", nor one of this scene's ({', '.join(own)})" if own else ""
            raise ValueError(f"--set {key}: not a rod parameter ({', '.join(ROD_PARAMS)}) "
                             f"nor a constant ({', '.join(CONSTANT_KEYS)}){mine}")
        try:
            out[key] = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            raise ValueError(f"--set {key}={text}: not a number") from None
    return out


def split(settings, scene_params=None, scene_constants=None):
    """The rod parameters and constants of a scene: the defaults, the scene's own, then --set.

    Parameters
    ----------
    settings : mapping
        The --set values.
    scene_params : mapping, optional
        The scene's own parameter defaults.
    scene_constants : mapping, optional
        The scene's own constants.

    Returns
    -------
    params : dict
        The rod parameters.
    consts : dict
        The engine constants.
    """
    params = {**DEFAULT_PARAMS, **(scene_params or {})}
    consts = {**DEFAULT_CONSTANTS, **(scene_constants or {})}
    for k, v in settings.items():
        (params if k in ROD_PARAMS else consts)[k] = v
    return params, consts


def pyplot():
    """matplotlib.pyplot on the Agg backend (scenes draw to files, never to a screen).

    Returns
    -------
    module
        ``matplotlib.pyplot``.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, path, dpi=130, tight=True):
    """Write a scene's figure and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or os.PathLike
        The image file (its suffix chooses the format).
    dpi : int, optional
    tight : bool, optional
        Lay it out with ``tight_layout`` first (False: the scene placed the axes).
    """
    import matplotlib.pyplot as plt
    if tight:
        fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def run_scene(module, out, settings) -> dict:
    """Compute a scene, time it, and write NAME.json and NAME.png into a directory.

    The output directory is checked before the computation. Both files are made
    in full under temporary names, then renamed into place.

    Parameters
    ----------
    module : module
        The scene (NAME, compute, draw).
    out : str or os.PathLike
        The output directory (made if needed).
    settings : dict
        The --set values, for ``compute``.

    Returns
    -------
    dict
        'figure' and 'json' (the paths) and 'seconds' (of ``compute``).

    Raises
    ------
    OSError
        If the directory cannot be written.
    """
    # An unwritable --out is refused before the computation, not after it.
    check_output_directory(out)
    t0 = time.perf_counter()
    result = module.compute(settings)
    seconds = time.perf_counter() - t0
    result = {"scene": module.NAME, **result, "seconds": seconds}
    fig = os.path.join(out, f"{module.NAME}.png")
    js = os.path.join(out, f"{module.NAME}.json")
    # Both files are made in full under temporary names, then renamed into
    # place: a kill or a full disk leaves the old pair, not a 0-byte JSON or
    # a JSON beside the PNG of another run.
    text = json.dumps(result, indent=1, default=float)
    with Temporaries() as made:
        tmp_fig = made.beside(fig, ".png")
        module.draw(result, tmp_fig)
        tmp_js = made.beside(js, ".json")
        with open(tmp_js, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp_fig, fig)
        os.replace(tmp_js, js)
    return {"figure": fig, "json": js, "seconds": seconds}


def main(module, argv=None):
    """Command line of a scene script: ``python -m coathanger.scenes.NAME --out DIR --set K=V``."""
    import argparse
    p = argparse.ArgumentParser(description=module.DESCRIPTION)
    p.add_argument("--out", default="out")
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE")
    a = p.parse_args(argv)
    from coathanger.termination import terminate_as_interrupt
    with terminate_as_interrupt():
        s = run_scene(module, a.out, parse_settings(a.set, getattr(module, "SETTINGS", None)))
    print(f"{module.NAME}: wrote {s['figure']} and {s['json']} ({s['seconds']:.2f} s)")
