"""The photoelastic G^2 as PeGS computes it, and the imaging mode (light-field or darkfield).

PeGS (Kollmer, github.com/jekollmer/PEGS) and its descendants measure a disk's load by

.. math:: g^2 = \\sum_{|p - c| \\le r - 1} |\\nabla G(p)|^2,

the **sum** (not the mean) over the disk of radius r - 1 px, the gradient by central
differences (MATLAB ``gradient``: (G(x+1) - G(x-1)) / 2 per axis), of the processed force image

.. math:: G = \\mathrm{imadjust}(\\max(\\bar I_{\\rm force} - w\\,\\bar I_{\\rm sub}, 0)),

where the bar is the complement 1 - I / I_max (a light-field photograph: fringes dark on a
bright disk become bright), ``force`` the channel that carries the fringes (green), ``sub`` a
channel subtracted with weight w (red, w = 0.5: it removes what is dark in every channel, the
disk outline and shadows), and imadjust stretches the 1st-99th percentiles of G to [0, 1]
(``contrast_limits``; MATLAB's ``stretchlim`` of a double image: a 65536-bin histogram). In a
darkfield image the fringes are already bright on dark: no complement. The sum over r - 1 of
the whole frame's gradient is PeGS's own sum over its crop: PeGS masks the crop to radius r
before ``gradient`` and sums within r - 1, where every central difference stays inside r.

Gsq_Method (github.com/Joe-Lin2002/Gsq_Method, ``image_process.m``) first scales each pixel's
HSV saturation by ``saturation_gain`` (1.15) and the RGB by ``exposure_gain`` (1.2), unclipped:
c' = e (M - s (M - c)), M the pixel's largest channel; PeGS's defaults, 1 and 1, leave it.

:func:`particle_intensity` keeps the per-pixel mean G^2 of the paper's (Howell et al.)
definition; this is the other one, so that numbers compare with PeGS-derived pipelines.

Light-field intensity has the opposite sign of darkfield intensity: a loaded disk is darker.
:func:`imaging_mode` tells them apart by the background (bright between parallel polarisers,
dark between crossed ones); a stress ranking from the raw intensity of a light-field frame
would be upside down, so :func:`darkfield_equivalent` complements it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

IMAGING_MODES = ("auto", "lightfield", "darkfield")
PEGS_RADII = ("own", "nominal")
CHANNEL_INDEX = {"red": 0, "green": 1, "blue": 2}


def _check(name, value, valid):
    if value not in valid:
        msg = f"{name} = {value!r} is not valid; valid are {', '.join(map(str, valid))}."
        raise ValueError(msg)


def imadjust(image: np.ndarray, contrast_limits: tuple[float, float] = (0.01, 0.99)
             ) -> np.ndarray:
    """Map the ``contrast_limits`` quantiles of ``image`` to [0, 1], clipped: MATLAB's
    ``imadjust(I, stretchlim(I, limits))`` of a double image, whose quantiles come from a
    65536-bin histogram of I clipped to [0, 1] (the first bin whose cumulative fraction exceeds
    the low limit, the first that reaches the high one; [0, 1] if they coincide) [-]."""
    lo_q, hi_q = (float(v) for v in contrast_limits)
    if not 0.0 <= lo_q < hi_q <= 1.0:
        msg = (f"contrast_limits = {contrast_limits!r} is out of range; valid are two "
               "quantiles 0 <= low < high <= 1.")
        raise ValueError(msg)
    img = np.asarray(image, float)
    nbins = 65536
    counts = np.bincount(np.rint(np.clip(img, 0.0, 1.0) * (nbins - 1)).astype(np.int64).ravel(),
                         minlength=nbins)
    cdf = np.cumsum(counts) / max(counts.sum(), 1)
    i_lo, i_hi = int(np.argmax(cdf > lo_q)), int(np.argmax(cdf >= hi_q))
    if i_lo == i_hi:
        i_lo, i_hi = 0, nbins - 1
    lo, hi = i_lo / (nbins - 1), i_hi / (nbins - 1)
    if not hi > lo:
        return np.zeros_like(img)
    return (np.clip(img, lo, hi) - lo) / (hi - lo)


@dataclass(frozen=True)
class PegsSettings:
    """The processing of PeGS's force image (:func:`force_image`), defaults PeGS's.

    Attributes:
        force_channel: the channel that carries the fringes: "red", "green" (default) or
            "blue".
        subtract_channel: the channel subtracted, "red" (default), "green", "blue" or None.
        subtract_weight: its weight w [-], >= 0 (default 0.5).
        contrast_limits: imadjust's low and high quantiles [-], 0 <= low < high <= 1
            (default 0.01, 0.99: MATLAB's ``stretchlim``).
        saturation_gain: factor s on each pixel's HSV saturation before the complement [-],
            > 0 (default 1: PeGS; Gsq_Method's ``image_process`` uses 1.15).
        exposure_gain: factor e on the RGB values after it [-], > 0 (default 1: PeGS;
            Gsq_Method 1.2). Neither result is clipped, as in ``image_process``.
        radius: the radius r of each disk of summation (radius r - 1): "own" (default;
            each disk's own measured radius, :func:`.disk_radius.disk_radii`, at most its size
            class's nominal radius, the nominal where it cannot be measured) or "nominal"
            (the size class's radius, rounded to whole pixels); see :func:`summation_radii`.
    """

    force_channel: str = "green"
    subtract_channel: str | None = "red"
    subtract_weight: float = 0.5
    contrast_limits: tuple[float, float] = (0.01, 0.99)
    saturation_gain: float = 1.0
    exposure_gain: float = 1.0
    radius: str = "own"

    def __post_init__(self):
        _check("force_channel", self.force_channel, tuple(CHANNEL_INDEX))
        _check("radius", self.radius, PEGS_RADII)
        if self.subtract_channel is not None:
            _check("subtract_channel", self.subtract_channel, (*CHANNEL_INDEX, None))
        w = self.subtract_weight
        if not (isinstance(w, (int, float)) and np.isfinite(w) and w >= 0):
            msg = f"subtract_weight = {w!r} is out of range; valid range is [0, inf)."
            raise ValueError(msg)
        for name in ("saturation_gain", "exposure_gain"):
            g = getattr(self, name)
            if not (isinstance(g, (int, float)) and np.isfinite(g) and g > 0):
                msg = f"{name} = {g!r} is out of range; valid range is (0, inf)."
                raise ValueError(msg)
        try:
            lo, hi = (float(v) for v in self.contrast_limits)
        except (TypeError, ValueError):
            lo, hi = np.nan, np.nan
        if not 0.0 <= lo < hi <= 1.0:
            msg = (f"contrast_limits = {self.contrast_limits!r} is out of range; valid are two "
                   "quantiles 0 <= low < high <= 1.")
            raise ValueError(msg)
        object.__setattr__(self, "contrast_limits", (lo, hi))


def force_image(frame: np.ndarray, *, mode: str = "lightfield",
                settings: PegsSettings | None = None) -> np.ndarray:
    """PeGS's processed force image G in [0, 1] of an RGB frame (see the module) [-].

    Args:
        frame: (rows, cols, 3) [counts], or (rows, cols) (then no subtraction).
        mode: "lightfield" (complement the channels first) or "darkfield".
        settings: channels, weight, gains and contrast limits (default :class:`PegsSettings`).
    """
    _check("mode", mode, IMAGING_MODES[1:])
    s = PegsSettings() if settings is None else settings
    f = np.asarray(frame)
    full = float(np.iinfo(f.dtype).max) if np.issubdtype(f.dtype, np.integer) else 1.0
    scaled = f.astype(float) / full
    if scaled.ndim == 3 and (s.saturation_gain != 1.0 or s.exposure_gain != 1.0):
        # HSV saturation x s at fixed hue and value: each channel c -> M - s (M - c)
        top = scaled.max(axis=-1, keepdims=True)
        scaled = s.exposure_gain * (top - s.saturation_gain * (top - scaled))

    def chan(name):
        c = scaled if scaled.ndim == 2 else scaled[..., CHANNEL_INDEX[name]]
        return 1.0 - c if mode == "lightfield" else c

    g = chan(s.force_channel)
    if s.subtract_channel is not None and scaled.ndim == 3:
        g = np.maximum(g - s.subtract_weight * chan(s.subtract_channel), 0.0)
    return imadjust(g, s.contrast_limits)


def pegs_g2(G: np.ndarray, x_px, y_px, r_px) -> np.ndarray:
    """PeGS's g^2 of each disk: the sum of |grad G|^2 (central differences, MATLAB
    ``gradient``) over the pixels within r - 1 of the rounded centre, G the processed force
    image of the whole frame (:func:`force_image`; at the reference circles this reproduces the
    g2 of Gsq_Method's data to 1e-3 on the shared single-disk frames with PeGS's defaults and on
    color_comp and color_comp2 with its gains, see tests). NaN for a disk not wholly inside the
    frame [-]."""
    G = np.asarray(G, float)
    gy, gx = np.gradient(G)
    g2 = gx * gx + gy * gy
    x = np.rint(np.asarray(x_px, float)).astype(int)
    y = np.rint(np.asarray(y_px, float)).astype(int)
    r = np.broadcast_to(np.asarray(r_px, float), x.shape)
    out = np.full(len(x), np.nan)
    H, W = G.shape
    for j in range(len(x)):
        rr = float(r[j]) - 1.0
        h = int(np.floor(rr))
        if h < 1 or y[j] - h < 1 or x[j] - h < 1 or y[j] + h > H - 2 or x[j] + h > W - 2:
            continue  # central differences need a pixel beyond the disk
        off = np.arange(-h, h + 1)
        dr, dc = np.meshgrid(off, off, indexing="ij")
        m = dr**2 + dc**2 <= rr * rr
        out[j] = float(g2[y[j] + dr[m], x[j] + dc[m]].sum())
    return out


def summation_radii(image: np.ndarray, x_px, y_px, r_nominal_px, radius: str = "own"
                    ) -> np.ndarray:
    """The radius r of each disk of summation of :func:`pegs_g2` [px] (``PegsSettings.radius``).

    "nominal": the size class's radius rounded to whole pixels (PeGS's radii are whole). "own":
    :func:`.disk_radius.disk_radii` on ``image``, capped by that nominal radius, the nominal
    where unmeasured. The cap: in G the dark outline is bright, so a radius too large by ~1 px adds
    it to the sum, while one too small drops a thin annulus of interior; measured radii scatter
    by ~1 px about the reference's (docs/reproduction.md).
    """
    from .disk_radius import disk_radii

    _check("radius", radius, PEGS_RADII)
    nominal = np.rint(np.broadcast_to(np.asarray(r_nominal_px, float),
                                      np.shape(np.atleast_1d(x_px))))
    if radius == "nominal":
        return nominal
    own = disk_radii(image, x_px, y_px, nominal)
    return np.where(np.isfinite(own), np.minimum(own, nominal), nominal)


def imaging_mode(image: np.ndarray, x_px, y_px, r_px) -> str:
    """"lightfield" if the background (pixels farther than 1.1 r from every disk) is brighter
    than the disks' interiors (within 0.7 r), 90th percentiles compared (a dark region outside
    the illuminated cell does not count); else "darkfield".

    The physical definition: between parallel polarisers (light field) what carries no stress,
    the background, transmits; between crossed ones (darkfield) it is dark. One channel.
    """
    from scipy.spatial import cKDTree

    img = np.asarray(image, float)
    x, y = np.atleast_1d(np.asarray(x_px, float)), np.atleast_1d(np.asarray(y_px, float))
    if len(x) == 0:
        msg = "imaging_mode needs at least one disk (x_px, y_px, r_px)."
        raise ValueError(msg)
    r = np.broadcast_to(np.asarray(r_px, float), x.shape)
    step = max(1, int(min(img.shape) // 400))
    rows, cols = np.mgrid[0:img.shape[0]:step, 0:img.shape[1]:step]
    pts = np.c_[cols.ravel(), rows.ravel()].astype(float)
    dist, k = cKDTree(np.c_[x, y]).query(pts)
    rel = dist / r[k]
    vals = img[rows.ravel(), cols.ravel()]
    inside, outside = vals[rel <= 0.7], vals[rel > 1.1]
    if len(inside) == 0 or len(outside) == 0:
        msg = "imaging_mode needs both disk interiors and background in the frame."
        raise ValueError(msg)
    q_out, q_in = np.percentile(outside, 90), np.percentile(inside, 90)
    return "lightfield" if q_out > q_in else "darkfield"


def full_scale(frame: np.ndarray) -> float:
    """The full-scale value of a frame [counts]: the dtype's maximum for integers, 1 for
    floats within [0, 1], else the frame's maximum."""
    f = np.asarray(frame)
    if np.issubdtype(f.dtype, np.integer):
        return float(np.iinfo(f.dtype).max)
    m = float(np.nanmax(f)) if f.size else 1.0
    return 1.0 if m <= 1.0 else m


def darkfield_equivalent(image, mode: str, full: float) -> np.ndarray:
    """An intensity that grows with the load in either mode [counts]: ``full - I`` for a
    light-field frame (crossed and parallel polarisers transmit complementary fractions,
    I_light = I_0 - I_dark), ``I`` itself for darkfield."""
    _check("mode", mode, IMAGING_MODES[1:])
    i = np.asarray(image, float)
    return float(full) - i if mode == "lightfield" else i
