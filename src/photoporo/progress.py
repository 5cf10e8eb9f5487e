"""Progress bars on the terminal: silent when stderr is not a terminal or when asked."""

from __future__ import annotations

import sys
from typing import Any

from tqdm import tqdm  # the terminal bar (tqdm.auto warns in a notebook without ipywidgets)


def progress_bar(*, total: float | None, desc: str, quiet: bool = False, unit: str = "it",
                 **kwargs: Any) -> tqdm:
    """A tqdm bar on stderr, disabled when ``quiet`` or when stderr is not a terminal."""
    disable = quiet or not sys.stderr.isatty()
    return tqdm(total=total, desc=desc, unit=unit, disable=disable, file=sys.stderr,
                dynamic_ncols=True, leave=False, **kwargs)
