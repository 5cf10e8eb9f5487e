"""The water invasion front from brightfield frames (the paper dyes water light blue, oil black).

A pixel is water where it is blue and bright (the oil is black, the particles amber, so neither
has a blue excess). The water is only seen in the pores, between the particles (10-25 % of the
pixels of an invaded region): the fraction of water pixels is smoothed with a Gaussian of half a
particle diameter and thresholded, holes are filled, and only the parts connected to the
injection port are kept.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import ndimage

from ..progress import progress_bar
from .frames import FrameSequence
from .pattern import image_pattern_metrics

FRONT_COLUMNS = ("frame", "t_s", "area_m2", "r_mean_m", "r_max_m", "r_equiv_m", "finger_count",
                 "fractal_dimension")


def water_pixels(frame: np.ndarray, *, blue_excess: float = 0.05, min_blue: float = 0.3
                 ) -> np.ndarray:
    """Boolean mask of light-blue pixels of an RGB frame.

    A pixel is water where B - R > ``blue_excess`` and B > ``min_blue`` (fractions of the
    frame's full scale, 255 for uint8).
    """
    frame = np.asarray(frame)
    if frame.ndim != 3 or frame.shape[-1] < 3:
        msg = (f"frame has shape {frame.shape}; the invasion front needs RGB brightfield frames "
               "(rows, cols, 3).")
        raise ValueError(msg)
    full = float(np.iinfo(frame.dtype).max) if np.issubdtype(frame.dtype, np.integer) else 1.0
    rgb = frame[..., :3].astype(float) / full
    return (rgb[..., 2] - rgb[..., 0] > blue_excess) & (rgb[..., 2] > min_blue)


def invaded_region(frame: np.ndarray, *, centre_px: tuple[float, float],
                   particle_diameter_px: float, seed_radius_px: float | None = None,
                   blue_excess: float = 0.05, min_blue: float = 0.3,
                   min_fraction: float = 0.05) -> np.ndarray:
    """Boolean mask of the water-invaded region of a brightfield frame.

    The fraction of water pixels (:func:`water_pixels`), smoothed with a Gaussian of d/2, must
    exceed ``min_fraction``; holes are filled, and only the connected parts that reach within
    ``seed_radius_px`` (default 3 d) of the centre are kept (the water enters at the port).
    """
    water = water_pixels(frame, blue_excess=blue_excess, min_blue=min_blue)
    frac = ndimage.gaussian_filter(water.astype(float), 0.5 * particle_diameter_px)
    closed = ndimage.binary_fill_holes(frac > min_fraction)
    lab, n = ndimage.label(closed)
    if n == 0:
        return closed
    seed = 3.0 * particle_diameter_px if seed_radius_px is None else seed_radius_px
    rows, cols = np.indices(closed.shape)
    near = np.hypot(cols - centre_px[0], rows - centre_px[1]) <= seed
    keep = np.unique(lab[near & closed])
    return np.isin(lab, keep[keep > 0])


def front_metrics(mask: np.ndarray, *, centre_px: tuple[float, float], pixel_size_m: float
                  ) -> dict:
    """Area [m^2], mean and maximum front radius [m] and equivalent radius sqrt(A/pi) [m].

    The front is the region's outer boundary (pixels of the region with a neighbour outside);
    r_mean_m is its mean distance from the centre, r_max_m the farthest invaded pixel's.
    """
    area = float(mask.sum()) * pixel_size_m**2
    if not mask.any():
        return {"area_m2": 0.0, "r_mean_m": 0.0, "r_max_m": 0.0, "r_equiv_m": 0.0}
    rows, cols = np.indices(mask.shape)
    r = np.hypot(cols - centre_px[0], rows - centre_px[1]) * pixel_size_m
    edge = mask & ~ndimage.binary_erosion(mask, border_value=0)
    return {"area_m2": area, "r_mean_m": float(r[edge].mean()), "r_max_m": float(r[mask].max()),
            "r_equiv_m": float(np.sqrt(area / np.pi))}


def invasion_front(frames, *, centre_px: tuple[float, float], pixel_size_m: float,
                   frame_rate_hz: float, particle_diameter_m: float,
                   seed_radius_m: float | None = None, blue_excess: float = 0.05,
                   min_blue: float = 0.3, min_fraction: float = 0.05,
                   port_radius_m: float = 0.0, cell_radius_m: float | None = None,
                   quiet: bool = True) -> pd.DataFrame:
    """The invaded region's area and radii over time.

    Args:
        frames: RGB brightfield frames (folder, files, array or :class:`FrameSequence`).
        centre_px: injection centre (x_px, y_px). pixel_size_m: [m/px]. frame_rate_hz: [1/s].
        particle_diameter_m: d [m] (the closing scale).
        seed_radius_m: water must connect to within this radius of the centre (default 3 d).
        blue_excess, min_blue: colour thresholds (:func:`water_pixels`).
        min_fraction: smoothed water-pixel fraction of the invaded region.
        port_radius_m, cell_radius_m: r0 and R [m] of the plane model's pattern metrics
            (:func:`.pattern.image_pattern_metrics`; defaults: the centre, the farthest
            invaded pixel).

    Returns:
        ``frame``, ``t_s`` [s] (frame / frame_rate_hz), ``area_m2`` [m^2], ``r_mean_m``,
        ``r_max_m``, ``r_equiv_m`` [m], and the plane model's ``finger_count`` and
        ``fractal_dimension`` [-] of the invaded region.
    """
    seq = FrameSequence.open(frames)
    d_px = particle_diameter_m / pixel_size_m
    seed = None if seed_radius_m is None else seed_radius_m / pixel_size_m
    rows = []
    with progress_bar(total=len(seq), desc="invasion", quiet=quiet, unit="frame") as bar:
        for i in range(len(seq)):
            mask = invaded_region(seq[i], centre_px=centre_px, particle_diameter_px=d_px,
                                  seed_radius_px=seed, blue_excess=blue_excess,
                                  min_blue=min_blue, min_fraction=min_fraction)
            rows.append({"frame": i, "t_s": i / frame_rate_hz,
                         **front_metrics(mask, centre_px=centre_px, pixel_size_m=pixel_size_m),
                         **image_pattern_metrics(mask, centre_px=centre_px,
                                                 pixel_size_m=pixel_size_m,
                                                 port_radius_m=port_radius_m,
                                                 cell_radius_m=cell_radius_m)})
            bar.update(1)
    return pd.DataFrame(rows, columns=list(FRONT_COLUMNS))
