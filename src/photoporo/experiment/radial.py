"""Azimuthal averages in radial bins, of per-particle tables and of image fields (Figs. 5b-8b).

Every profile row holds the bin (``r_m`` centre, ``r_lo_m``, ``r_hi_m`` [m]) and, per averaged
quantity, its mean, standard deviation (the spread over the bin, ddof = 1; NaN for one value) and
count of finite values.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
import pandas as pd


def radial_bin_edges(*, r_max_m: float, bin_width_m: float, r_min_m: float = 0.0) -> np.ndarray:
    """Equal-width bin edges [m] from r_min_m to (at least) r_max_m."""
    if not (np.isfinite(bin_width_m) and bin_width_m > 0):
        msg = f"bin_width_m = {bin_width_m!r} m is out of range; valid range is (0, inf) m."
        raise ValueError(msg)
    if not (np.isfinite(r_max_m) and r_max_m > r_min_m >= 0):
        msg = (f"r_max_m = {r_max_m!r} m is out of range; valid is r_max_m > r_min_m = "
               f"{r_min_m!r} m >= 0.")
        raise ValueError(msg)
    n = int(np.ceil((r_max_m - r_min_m) / bin_width_m - 1e-9))
    return r_min_m + bin_width_m * np.arange(n + 1)


def _check_edges(bin_edges_m) -> np.ndarray:
    e = np.asarray(bin_edges_m, dtype=float)
    if e.ndim != 1 or e.size < 2 or not np.all(np.diff(e) > 0) or not np.all(np.isfinite(e)):
        msg = "bin_edges_m is not valid; give at least two finite, increasing edges [m]."
        raise ValueError(msg)
    return e


def radial_average(df: pd.DataFrame, columns: Sequence[str], *, bin_edges_m,
                   r_column: str = "r_m", by: Sequence[str] = ("frame",)) -> pd.DataFrame:
    """Azimuthal average of per-particle quantities in radial bins.

    Args:
        df: one row per particle (and frame), with ``r_column`` [m] and ``columns``.
        columns: the quantities to average (e.g. ``["u_r_m", "eps_kk"]``).
        bin_edges_m: bin edges [m] (see :func:`radial_bin_edges`); rows outside are dropped.
        r_column: the radius to bin on: ``r_m`` (current) or ``r_ref_m`` (reference).
        by: grouping columns kept in the output (default ``frame``; ``t_s`` is carried along
            when present and constant per frame).

    Returns:
        One row per group and non-empty bin: the ``by`` columns (and ``t_s``), ``r_m``,
        ``r_lo_m``, ``r_hi_m`` [m], then for each column c: ``c_mean``, ``c_std``, ``c_count``.
    """
    edges = _check_edges(bin_edges_m)
    by = [b for b in by if b in df.columns]
    missing = [c for c in [r_column, *columns] if c not in df.columns]
    if missing:
        msg = f"df lacks column(s) {', '.join(missing)}; give columns present in the table."
        raise ValueError(msg)
    b = np.searchsorted(edges, df[r_column].to_numpy(float), side="right") - 1
    keep = (b >= 0) & (b < len(edges) - 1)
    sub = df.loc[keep, [*by, *columns] + (["t_s"] if "t_s" in df.columns and "t_s" not in by
                                          else [])].copy()
    sub["_bin"] = b[keep]
    g = sub.groupby([*by, "_bin"], sort=True)
    parts = []
    for c in columns:
        a = g[c].agg(["mean", "std", "count"])
        a.columns = [f"{c}_mean", f"{c}_std", f"{c}_count"]
        parts.append(a)
    if "t_s" in sub.columns and "t_s" not in by:
        parts.insert(0, g["t_s"].first().to_frame())
    out = pd.concat(parts, axis=1).reset_index()
    k = out.pop("_bin").to_numpy()
    out["r_m"] = 0.5 * (edges[k] + edges[k + 1])
    out["r_lo_m"] = edges[k]
    out["r_hi_m"] = edges[k + 1]
    head = [*by] + (["t_s"] if "t_s" in out.columns and "t_s" not in by else [])
    head += ["r_m", "r_lo_m", "r_hi_m"]
    return out[head + [c for c in out.columns if c not in head]]


def pixel_radii_m(shape: tuple[int, int], *, centre_px: tuple[float, float],
                  pixel_size_m: float) -> np.ndarray:
    """Distance of every pixel centre from the centre [m] (rows, cols)."""
    rows, cols = np.indices(tuple(shape[:2]), dtype=float)
    return np.hypot(cols - centre_px[0], rows - centre_px[1]) * pixel_size_m


@functools.lru_cache(maxsize=2)
def _pixel_bins(shape: tuple[int, int], cx: float, cy: float, pixel_size_m: float,
                edges: bytes) -> np.ndarray:
    """Bin index of every pixel centre (-1 outside the edges), read-only: computed once per
    frame geometry (shape, centre, pixel size, bins) and shared by every field averaged."""
    e = np.frombuffer(edges, dtype=float)
    r = pixel_radii_m(shape, centre_px=(cx, cy), pixel_size_m=pixel_size_m)
    b = np.searchsorted(e, r, side="right") - 1
    b[(b < 0) | (b >= len(e) - 1)] = -1
    b = b.astype(np.int32)
    b.flags.writeable = False
    return b


def radial_average_image(image: np.ndarray, *, centre_px: tuple[float, float],
                         pixel_size_m: float, bin_edges_m, mask: np.ndarray | None = None,
                         name: str = "value", compiled: bool = True) -> pd.DataFrame:
    """Azimuthal average of a 2-D field (e.g. blue intensity or delta sigma') in radial bins.

    Args:
        image: (rows, cols) field.
        centre_px: (x_px, y_px) centre [px]. pixel_size_m: [m/px].
        bin_edges_m: bin edges [m].
        mask: optional boolean (rows, cols); only True (and finite) pixels count.
        name: prefix of the value columns.
        compiled: the per-bin sums in one compiled pass (:mod:`.radial_numba`, the same
            sums in the same order); else numpy's bincount (the reference).

    Returns:
        One row per bin (empty bins included, count 0): ``r_m``, ``r_lo_m``, ``r_hi_m`` [m],
        ``{name}_mean``, ``{name}_std`` (spread over the pixels, ddof = 1), ``{name}_count``.
    """
    image = np.asarray(image, dtype=float)
    if image.ndim != 2:
        msg = f"image has shape {image.shape}; give a 2-D field (select a channel first)."
        raise ValueError(msg)
    edges = _check_edges(bin_edges_m)
    bins = _pixel_bins(image.shape, float(centre_px[0]), float(centre_px[1]),
                       float(pixel_size_m), edges.tobytes())
    nb = len(edges) - 1
    if compiled:
        from .radial_numba import binned_moments

        m = np.zeros((0, 0), bool) if mask is None else np.ascontiguousarray(mask, bool)
        n, s1, s2 = binned_moments(np.ascontiguousarray(image), m, bins, nb)
    else:
        ok = np.isfinite(image)
        if mask is not None:
            ok &= np.asarray(mask, bool)
        ok &= bins >= 0
        b, v = bins[ok], image[ok]
        n = np.bincount(b, minlength=nb).astype(float)
        s1 = np.bincount(b, weights=v, minlength=nb)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = np.where(n > 0, s1 / np.where(n > 0, n, 1), np.nan)
            dev = v - mean[b]
        s2 = np.bincount(b, weights=dev * dev, minlength=nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(n > 0, s1 / np.where(n > 0, n, 1), np.nan)
        std = np.where(n > 1, np.sqrt(s2 / np.where(n > 1, n - 1, 1)), np.nan)
    return pd.DataFrame({"r_m": 0.5 * (edges[:-1] + edges[1:]), "r_lo_m": edges[:-1],
                         "r_hi_m": edges[1:], f"{name}_mean": mean, f"{name}_std": std,
                         f"{name}_count": n.astype(int)})


def annulus_mean(func, r_lo_m, r_hi_m, *, n_nodes: int = 16) -> np.ndarray:
    """Area-weighted mean of ``func(r)`` over annuli [r_lo, r_hi] (Gauss-Legendre in r).

    .. math::
        \\bar f = \\int_{r_{lo}}^{r_{hi}} f(r)\\, r\\, dr
                 \\Big/ \\int_{r_{lo}}^{r_{hi}} r\\, dr

    This is what a bin average of a radial field measures, as opposed to f at the bin centre.
    """
    x, w = np.polynomial.legendre.leggauss(n_nodes)
    lo = np.asarray(r_lo_m, float)[..., None]
    hi = np.asarray(r_hi_m, float)[..., None]
    r = 0.5 * (hi - lo) * x + 0.5 * (hi + lo)
    f = np.asarray(func(r), float)
    return (f * r * w).sum(-1) / (r * w).sum(-1)
