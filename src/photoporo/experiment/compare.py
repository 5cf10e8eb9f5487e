"""Model profiles at the experiment's times, for the paper's comparison figures (5b, 6b, 8b).

The model ``run.nc`` is an xarray Dataset with coordinates ``t`` [s], ``r`` [m] (cell centres)
and ``r_node`` [m]; ``u_r`` lives on (t, r_node), ``eps_kk`` and ``delta_sigma_eff`` [Pa] on
(t, r). It is interpolated linearly in t to each experiment time (plus an offset).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
import xarray as xr

#: experiment column -> model variable
MODEL_VARIABLES: Mapping[str, str] = {
    "u_r_m": "u_r",
    "eps_kk": "eps_kk",
    "delta_sigma_eff_pa": "delta_sigma_eff",
}


def model_profiles(ds: xr.Dataset, frame_times_s: Mapping[int, float], *,
                   time_offset_s: float = 0.0,
                   columns: Sequence[str] = tuple(MODEL_VARIABLES)) -> pd.DataFrame:
    """Radial profiles of the model at each experiment frame's time.

    Args:
        ds: the model run (see the module docstring).
        frame_times_s: experiment frame -> its time t_s [s].
        time_offset_s: model time = experiment time + offset [s] (the two clocks may start at
            different instants).
        columns: experiment columns wanted (keys of :data:`MODEL_VARIABLES`); variables the
            run lacks are skipped.

    Returns:
        Long table: ``frame``, ``t_s`` (experiment) [s], ``t_model_s`` [s], ``r_m`` [m] and one
        column per experiment column (``u_r_m`` on the model's nodes, the others on its cell
        centres; each row holds NaN for the variables not on that grid). Frames whose model time
        is outside the run are left out.

    Raises:
        ValueError: if the run lacks ``t`` or no frame time falls inside it.
    """
    if "t" not in ds.coords:
        msg = "run lacks the coordinate t; give a photoporo run.nc."
        raise ValueError(msg)
    t = np.asarray(ds["t"], dtype=float)
    rows = []
    for f, te in frame_times_s.items():
        tm = float(te) + time_offset_s
        if not (t.min() - 1e-12 <= tm <= t.max() + 1e-12):
            continue
        snap = ds.interp(t=tm) if t.size > 1 else ds.isel(t=0)
        for col in columns:
            var = MODEL_VARIABLES.get(col)
            if var is None or var not in ds:
                continue
            da = snap[var]
            rdim = "r_node" if "r_node" in da.dims else "r"
            rows.append(pd.DataFrame({"frame": int(f), "t_s": float(te), "t_model_s": tm,
                                      "r_m": np.asarray(da[rdim], dtype=float),
                                      col: np.asarray(da, dtype=float)}))
    if not rows:
        msg = (f"no experiment time (+ offset {time_offset_s:g} s) is inside the run's "
               f"[{t.min():g}, {t.max():g}] s; check --time-offset-s.")
        raise ValueError(msg)
    return pd.concat(rows, ignore_index=True)


def run_radius(ds: xr.Dataset, default: float | None = None) -> float:
    """The cell radius R [m] of a run (its ``R`` attribute, or the last node)."""
    if "R" in ds.attrs:
        return float(ds.attrs["R"])
    if "r_node" in ds.coords:
        return float(np.max(ds["r_node"]))
    if default is None:
        msg = "run has no attribute R and no r_node; cannot scale r / R."
        raise ValueError(msg)
    return default


#: relative difference of the cell (or port) radii above which a comparison is refused [-]:
#: the analysis's R defaults to the farthest particle + d/2, a few per cent inside the wall
GEOMETRY_RTOL = 0.10


def check_geometry(ds: xr.Dataset, meta: Mapping, *, rtol: float = GEOMETRY_RTOL) -> None:
    """Refuse an experiment and a run of different cells (r / R would not mean the same).

    Compares the analysis's ``cell_radius_m`` (and ``port_radius_m`` when it has one) with the
    run's ``R`` (and ``r0``). One-line ValueError naming both values and the options of
    ``photoporo compare`` that override it (``--rescale`` or ``--allow-geometry-mismatch``).

    Args:
        ds: the model run.
        meta: the analysis's metadata (``analysis.json``).
        rtol: largest accepted relative difference [-].
    """
    pairs = (("cell radius", "cell_radius_m", "R"), ("port radius", "port_radius_m", "r0"))
    for what, exp_key, run_key in pairs:
        e, m = meta.get(exp_key), ds.attrs.get(run_key)
        if e is None or m is None:
            continue
        e, m = float(e), float(m)
        if not (np.isfinite(e) and np.isfinite(m)) or abs(e - m) > rtol * max(abs(e), abs(m)):
            msg = (f"the experiment's {what} {exp_key} = {e:g} m differs from the run's "
                   f"{run_key} = {m:g} m by more than {100 * rtol:g} %; compare a run of the "
                   "same cell, or give --rescale (model r and u_r scaled by the ratio of the "
                   "cell radii) or --allow-geometry-mismatch.")
            raise ValueError(msg)


def rescale_profiles(model: pd.DataFrame, factor: float) -> pd.DataFrame:
    """Model profiles of a geometrically similar cell ``factor`` times larger.

    Lengths (``r_m``, ``u_r_m``) are multiplied by ``factor``; strains and stresses are kept
    (their value at the same r / R is unchanged by a uniform scaling of the geometry when the
    flow is self-similar, which the caller asserts by asking for it).
    """
    if not (np.isfinite(factor) and factor > 0):
        msg = f"rescale factor = {factor!r} is out of range; valid range is (0, inf)."
        raise ValueError(msg)
    out = model.copy()
    for col in ("r_m", "u_r_m"):
        if col in out:
            out[col] = out[col] * factor
    return out
