"""Figures of a model run (:mod:`.run_figures`: Fig. 4, 5b, 6b, 8b) and saving any figure
(:mod:`.save`: --figure-format png | pdf | svg, atomic).

The names below are the package's plotting API (``from photoporo.plotting import
write_run_figures``), loaded on first use (PEP 562): importing :mod:`.save` for the
``--figure-format`` option, as every command's parser does, imports neither xarray nor
matplotlib. Importing them never selects a matplotlib backend.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    **dict.fromkeys(("INTERIOR_R_OVER_R", "PROFILE_COUNT", "SNAPSHOT_TIMES", "case_label",
                     "figure_pressure_saturation", "figure_profiles", "profile_times",
                     "sign_rule_flips", "write_run_figures"), ".run_figures"),
    **dict.fromkeys(("DEFAULT_DPI", "DEFAULT_FORMAT", "FIGURE_FORMATS",
                     "add_figure_format_option", "check_format", "figure_format",
                     "save_figure"), ".save"),
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name], __name__), name)
    msg = f"module {__name__!r} has no attribute {name!r}"
    raise AttributeError(msg)


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
