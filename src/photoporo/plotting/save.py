"""Saving figures: one format option (png, pdf, svg) for every command that draws.

PNG is written at 300 dpi by default (sharp on a slide); pdf and svg are vector formats for
papers and talks. Files are written atomically (:mod:`photoporo.io.files`). Nothing here chooses a
matplotlib backend: :meth:`~matplotlib.figure.Figure.savefig` renders with the format's own
canvas whatever the backend is.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from photoporo.io.files import write_atomic

FIGURE_FORMATS = ("png", "pdf", "svg")
DEFAULT_FORMAT = "png"
DEFAULT_DPI = 300  # [dots per inch] for png


def check_format(fmt: str) -> str:
    """``fmt`` lower-cased if it is a known figure format, else a one-line ValueError."""
    f = str(fmt).lower().lstrip(".")
    if f not in FIGURE_FORMATS:
        valid = ", ".join(FIGURE_FORMATS)
        msg = f"figure format = {fmt!r} is not valid; valid formats are {valid}."
        raise ValueError(msg)
    return f


def save_figure(fig, path: str | Path, *, fmt: str | None = None, dpi: float = DEFAULT_DPI,
                tight: bool | None = None, palette: bool = False, close: bool = True,
                **kwargs: Any) -> Path:
    """Save ``fig`` atomically as ``path`` with the suffix of ``fmt``; return the final path.

    Args:
        fig: a matplotlib Figure.
        path: the file name; its suffix is replaced by ``fmt`` (``out / "fig4.png"`` with
            ``fmt="pdf"`` writes ``out / "fig4.pdf"``).
        fmt: png, pdf or svg (default: the suffix of ``path`` if it is one of them, else png).
        dpi: resolution of a png [dots per inch] (300 by default).
        tight: crop to the drawn content (``bbox_inches="tight"``, which draws the figure
            twice). ``None`` (default) crops only figures without a layout engine that were
            not laid out by hand; pass ``False`` for a figure with a fixed layout.
        palette: write a png as a 256-colour palette image (line drawings: a third of the
            size and faster to encode; not for photographs or smooth colour fields).
        close: release the figure from pyplot's registry if it is there (figures made
            with :class:`~matplotlib.figure.Figure` directly are not).
    """
    path = Path(path)
    if fmt is None:
        suffix = path.suffix.lower().lstrip(".")
        fmt = suffix if suffix in FIGURE_FORMATS else DEFAULT_FORMAT
    fmt = check_format(fmt)
    path = path.with_suffix("." + fmt) if path.suffix else Path(f"{path}.{fmt}")
    if tight is None:
        tight = fig.get_layout_engine() is None
    if tight:
        kwargs.setdefault("bbox_inches", "tight")
    if fmt == "png":
        kwargs.setdefault("dpi", dpi)
    if fmt == "png" and palette and not tight:
        write_atomic(path, lambda p: _save_palette_png(fig, p, kwargs.pop("dpi")))
    else:
        write_atomic(path, lambda p: fig.savefig(p, format=fmt, **kwargs))
    if close:
        _close(fig)
    return path


def _save_palette_png(fig, path: Path, dpi: float) -> None:
    """Render with Agg at ``dpi`` and write a 256-colour (no dithering) png."""
    import io

    from PIL import Image

    raw = io.BytesIO()
    fig.savefig(raw, format="rgba", dpi=dpi)
    w, h = (int(v * dpi) for v in fig.get_size_inches())
    data = raw.getvalue()
    if len(data) != 4 * w * h:  # rounding of the canvas size: fall back to the plain route
        fig.savefig(path, format="png", dpi=dpi)
        return
    img = Image.frombuffer("RGBA", (w, h), data, "raw", "RGBA", 0, 1).convert("RGB")
    img = img.quantize(256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    img.save(path, format="png", dpi=(dpi, dpi))


def _close(fig) -> None:
    import sys

    plt = sys.modules.get("matplotlib.pyplot")  # only if the caller uses pyplot already
    if plt is not None and plt.fignum_exists(getattr(fig, "number", -1)):
        plt.close(fig)


def add_figure_format_option(parser) -> None:
    """Add ``--figure-format png|pdf|svg`` (default png at 300 dpi) to an argparse parser."""
    parser.add_argument("--figure-format", default=DEFAULT_FORMAT, choices=FIGURE_FORMATS,
                        help="format of the figures (default png at 300 dpi; pdf, svg: vector)")


def figure_format(args) -> str:
    """The ``--figure-format`` of parsed arguments (png if the command has no such option)."""
    return getattr(args, "figure_format", None) or DEFAULT_FORMAT
