"""Scene scripts (one per figure or table), installed as coathanger.scenes."""

# what the command line needs of the scenes' shared machinery
from ._scene import ROD_PARAMS, parse_settings, run_scene  # noqa: E402

__all__ = ["ROD_PARAMS", "parse_settings", "run_scene"]
