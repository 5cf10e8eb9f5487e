"""The shape of a run's saturation profile: where S_w(r) peaks (the paper's non-monotonic S_w).

The paper (Fig. 4c and its text) says that after breakthrough "the radial profile of water
saturation is nonmonotonic, exhibiting an increase of S_w with r and then a decrease", with a
local maximum that moves inward and grows. :func:`saturation_maxima` tests exactly that, with
one definition used by ``examples/reproduce_paper.py`` and docs/reproduction.md:

    S_w(r) is non-monotonic in the paper's sense at a time t when its largest value over r lies
    away from the first cell (r > r[0]) and exceeds the first cell's by more than ``tol``.

It also counts the cell-to-cell increases of S_w(r) larger than ``tol`` anywhere (``rises``),
so a grid-scale wiggle (one cell lower than its neighbours) is reported but not mistaken for
the paper's profile.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import xarray as xr


def saturation_maxima(ds: xr.Dataset, *, after: float | None = None,
                      tol: float = 1e-3, rise_tol: float = 1e-9) -> pd.DataFrame:
    """Where S_w(r) peaks at each output time.

    Args:
        ds: a run (:func:`photoporo.simulate`).
        after: only times t > ``after`` [s] (default: the breakthrough time, or all times if
            none).
        tol: how far [-] the maximum must exceed the first cell's value to count as an
            interior maximum (default 1e-3: 0.1 % of the saturation range, far below what the
            paper's Fig. 4c shows on its 0-1 axis).
        rise_tol: the cell-to-cell increase [-] counted as a rise (default 1e-9, above
            round-off: every rise is reported).

    Returns:
        One row per output time: ``t`` [s], ``r_max`` [m] (where S_w is largest), ``S_max``,
        ``S_first`` (S_w in the first cell), ``rises`` (number of cell-to-cell increases
        > ``rise_tol``), ``rise_cells`` (the indices i with S_w[i+1] - S_w[i] > ``rise_tol``,
        as a string), ``largest_rise`` (the largest S_w[i+1] - S_w[i]; negative if S_w
        decreases everywhere), ``peak_in_first_cell``, ``interior_maximum`` (the paper's
        non-monotonic profile, definition above).
    """
    if after is None:
        bt = float(ds.attrs.get("breakthrough_time_s", np.nan))
        after = bt if np.isfinite(bt) else -np.inf
    sel = ds.S_w.sel(t=ds.t > after)
    r = ds.r.values
    rows = []
    for t, s in zip(sel.t.values, sel.values, strict=True):
        i = int(np.argmax(s))
        d = np.diff(s)
        up = np.nonzero(d > rise_tol)[0]
        rows.append({
            "t": float(t), "r_max": float(r[i]), "S_max": float(s[i]), "S_first": float(s[0]),
            "rises": len(up), "rise_cells": ",".join(str(k) for k in up),
            "largest_rise": float(d.max()) if d.size else 0.0, "peak_in_first_cell": i == 0,
            "interior_maximum": bool(i > 0 and s[i] - s[0] > tol),
        })
    return pd.DataFrame(rows, columns=["t", "r_max", "S_max", "S_first", "rises", "rise_cells",
                                       "largest_rise", "peak_in_first_cell", "interior_maximum"])


def describe_saturation_shape(ds: xr.Dataset, *, tol: float = 1e-3) -> str:
    """One sentence on the paper's non-monotonic S_w claim for a run (script and docs)."""
    m = saturation_maxima(ds, tol=tol)
    if m.empty:
        return "no output time after breakthrough"
    r0 = float(ds.r.values[0])  # for the message
    cells = sorted({c for rc in m.rise_cells if rc for c in rc.split(",")}, key=int)
    sent = (f"S_w(r) has an interior maximum (largest away from the first cell and above it by "
            f"> {tol:g}) at {int(m.interior_maximum.sum())} of {len(m)} output times after "
            f"breakthrough; the largest S_w is in the first cell (r = {r0 * 1e3:.2f} mm) at "
            f"{int(m.peak_in_first_cell.sum())} of them")
    if cells:
        sent += (f"; S_w rises from cell to cell only at cell index {', '.join(cells)} "
                 f"(at {int((m.rises > 0).sum())} times, by at most {m.largest_rise.max():.2g})")
    else:
        sent += "; S_w(r) never rises from cell to cell"
    return sent
