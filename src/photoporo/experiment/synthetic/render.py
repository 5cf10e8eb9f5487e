"""Rendering of synthetic frames: disk splatting, brightfield/darkfield images, blur, noise."""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from .packing import pixels_to_metres

AMBER = (235.0, 160.0, 50.0)  # particle colour in brightfield [counts]
OIL = (12.0, 12.0, 14.0)  # black-dyed silicone oil
WATER = (150.0, 205.0, 240.0)  # light-blue-dyed water
LENS_SPOT_SIGMA = 0.3  # width of the bright spot / disk radius
DISK_BASE = 0.12  # brightness of the disk body relative to its spot


def _splat(shape, x_px, y_px, radius_px, profile, values=None):
    """Sum ``profile(rho / radius) * value`` of every disk into an image, vectorised."""
    h = int(math.ceil(radius_px)) + 1
    off = np.arange(-h, h + 1)
    oy, ox = np.meshgrid(off, off, indexing="ij")
    xi = np.rint(x_px).astype(int)
    yi = np.rint(y_px).astype(int)
    cols = xi[:, None, None] + ox[None]
    rows = yi[:, None, None] + oy[None]
    rho = np.hypot(cols - x_px[:, None, None], rows - y_px[:, None, None]) / radius_px
    val = profile(rho)
    if values is not None:
        val = val * np.asarray(values, dtype=float)[:, None, None]
    ok = (rows >= 0) & (rows < shape[0]) & (cols >= 0) & (cols < shape[1]) & (val != 0)
    flat = rows[ok] * shape[1] + cols[ok]
    return np.bincount(flat, weights=val[ok], minlength=shape[0] * shape[1]).reshape(shape)


def _lens_spot(rho):
    """Bright central spot of a backlit transparent sphere (a ball lens), zero at the edge."""
    return np.where(rho < 1.0, np.exp(-(rho**2) / (2.0 * LENS_SPOT_SIGMA**2)), 0.0)


def _coverage_profile(radius_px: float, support_px: float):
    """Anti-aliased disk indicator (one-pixel edge) as a profile of rho / support_px."""

    def profile(rho):
        return np.clip(0.5 - (rho * support_px - radius_px), 0.0, 1.0)

    return profile


def particle_mask(shape, x_px, y_px, *, radius_px: float) -> np.ndarray:
    """Fractional coverage [0, 1] of disks of ``radius_px`` centred at (x_px, y_px)."""
    support = radius_px + 1.0
    cov = _splat(shape, np.asarray(x_px, float), np.asarray(y_px, float), support,
                 _coverage_profile(radius_px, support))
    return np.clip(cov, 0.0, 1.0)


def _finish(img, *, blur_sigma_px, noise_std, rng, dtype=np.uint8):
    if blur_sigma_px > 0:
        axes = (blur_sigma_px, blur_sigma_px) + (0,) * (img.ndim - 2)
        img = ndimage.gaussian_filter(img, axes)
    if noise_std > 0:
        img = img + rng.normal(0.0, noise_std, img.shape)
    info = np.iinfo(dtype)
    return np.clip(np.rint(img), info.min, info.max).astype(dtype)


def render_brightfield(x_px, y_px, *, shape: tuple[int, int], particle_diameter_px: float,
                       blur_sigma_px: float = 1.0, noise_std: float = 2.0,
                       invaded: np.ndarray | None = None, colour: bool = True,
                       rng: np.random.Generator | None = None) -> np.ndarray:
    """A brightfield frame: backlit amber disks on black oil or light-blue water.

    A backlit transparent sphere acts as a ball lens: each disk is drawn as a dim body
    (``DISK_BASE`` of full brightness) with a bright Gaussian central spot of width
    ``LENS_SPOT_SIGMA`` times its radius, so the spot decays to nothing inside the disk and
    touching disks stay separable. The image is then blurred (optics), given Gaussian noise
    (sensor) and quantised to uint8.

    Args:
        x_px, y_px: disk centres [px] (column, row).
        shape: (rows, cols) of the frame.
        particle_diameter_px: d [px].
        blur_sigma_px: Gaussian blur [px]. noise_std: noise standard deviation [counts of 255].
        invaded: optional boolean (rows, cols) mask of water-filled pores (drawn light blue).
        colour: RGB (rows, cols, 3) if True, else the greyscale mean (rows, cols).
        rng: random generator for the noise.
    """
    rng = np.random.default_rng() if rng is None else rng
    x_px, y_px = np.asarray(x_px, float), np.asarray(y_px, float)
    a = 0.5 * particle_diameter_px
    spot = np.clip(_splat(shape, x_px, y_px, a, _lens_spot), 0.0, 1.0)
    cov = particle_mask(shape, x_px, y_px, radius_px=a)
    pore = np.empty(tuple(shape) + (3,))
    pore[:] = OIL
    if invaded is not None:
        pore[np.asarray(invaded, bool)] = WATER
    body = DISK_BASE * cov + (1.0 - DISK_BASE) * spot
    img = body[..., None] * np.asarray(AMBER) + (1.0 - cov)[..., None] * pore
    if not colour:
        img = img.mean(axis=-1)
    return _finish(img, blur_sigma_px=blur_sigma_px, noise_std=noise_std, rng=rng)


def render_darkfield(x_px, y_px, intensity, *, shape: tuple[int, int],
                     particle_diameter_px: float, blur_sigma_px: float = 0.5,
                     noise_std: float = 1.0, rng: np.random.Generator | None = None,
                     dtype=np.uint8) -> np.ndarray:
    """A darkfield (polariscope) frame whose blue channel is ``intensity`` inside the disks.

    Args:
        x_px, y_px: disk centres [px].
        intensity: per-disk blue intensity [counts] (array like x_px), or a per-pixel field
            (rows, cols) multiplied by the disks' coverage.
        shape, particle_diameter_px, blur_sigma_px, noise_std, rng: as for brightfield.

    Returns:
        RGB frame (rows, cols, 3); red and green carry 40 % and 70 % of the blue.
    """
    rng = np.random.default_rng() if rng is None else rng
    x_px, y_px = np.asarray(x_px, float), np.asarray(y_px, float)
    cov = particle_mask(shape, x_px, y_px, radius_px=0.5 * particle_diameter_px)
    intensity = np.asarray(intensity, float)
    if intensity.shape == tuple(shape):
        blue = intensity * cov
    else:
        a = 0.5 * particle_diameter_px
        blue = _splat(shape, x_px, y_px, a + 1.0, _coverage_profile(a, a + 1.0), intensity)
    img = np.stack([0.4 * blue, 0.7 * blue, blue], axis=-1)
    return _finish(img, blur_sigma_px=blur_sigma_px, noise_std=noise_std, rng=rng, dtype=dtype)


def intensity_field(func, *, shape: tuple[int, int], centre_px: tuple[float, float],
                    pixel_size_m: float) -> np.ndarray:
    """Evaluate ``func(x_m, y_m)`` on every pixel (metric coordinates about the centre)."""
    rows, cols = np.indices(shape, dtype=float)
    x, y = pixels_to_metres(cols, rows, centre_px=centre_px, pixel_size_m=pixel_size_m)
    return np.asarray(func(x, y), dtype=float)


APPEARANCES = ("lens", "flat", "rim", "dark")


def _appearance_profile(appearance: str, radius_px: float, support_px: float):
    """(profile of rho / support, background, amplitude) of a particle look [counts]."""
    edge = max(0.6, 0.04 * radius_px)  # soft edge half-width [px]

    def cover(rho):
        return np.clip(0.5 - (rho * support_px - radius_px) / (2 * edge), 0.0, 1.0)

    if appearance == "lens":
        def prof(rho):
            return cover(rho) * (DISK_BASE + (1 - DISK_BASE) * _lens_spot(rho * support_px
                                                                          / radius_px))
        return prof, OIL[0], 200.0
    if appearance == "flat":
        return cover, 20.0, 180.0
    if appearance == "rim":
        def prof(rho):
            r = rho * support_px / radius_px
            rim = np.clip((r - 0.72) / 0.08, 0.0, 1.0)  # dark ring over the outer ~25 %
            return cover(rho) * (1.0 - 1.3 * rim)
        return prof, 120.0, 100.0
    if appearance == "dark":
        def prof(rho):
            r = np.clip(rho * support_px / radius_px, 0.0, 1.0)
            return -cover(rho) * (0.75 + 0.2 * r**2)  # darker towards the rim
        return prof, 225.0, 200.0
    msg = f"appearance = {appearance!r} is not valid; valid are {', '.join(APPEARANCES)}."
    raise ValueError(msg)


def render_appearance(x_px, y_px, diameter_px, *, shape: tuple[int, int],
                      appearance: str = "flat", blur_sigma_px: float = 1.0,
                      noise_std: float = 2.0, rng: np.random.Generator | None = None
                      ) -> np.ndarray:
    """A greyscale brightfield frame of disks of a given look (uint8).

    Looks: ``"lens"`` (a bright spot in a dim disk, like :func:`render_brightfield`),
    ``"flat"`` (evenly lit disks with a soft edge on a dark background), ``"rim"`` (bright
    disks with a dark rim on mid-grey), ``"dark"`` (dark particles, darkest at the rim, on a
    bright background: analyse with ``invert``).

    Args:
        x_px, y_px: centres [px]. diameter_px: d [px], one value or one per disk.
        shape: (rows, cols). blur_sigma_px, noise_std, rng: as :func:`render_brightfield`.
    """
    rng = np.random.default_rng() if rng is None else rng
    x_px, y_px = np.asarray(x_px, float), np.asarray(y_px, float)
    d_each = np.broadcast_to(np.asarray(diameter_px, float), x_px.shape)
    img = None
    for d in np.unique(d_each):
        sel = d_each == d
        a = 0.5 * d
        support = a + 2.0
        prof, bg, amp = _appearance_profile(appearance, a, support)
        layer = _splat(shape, x_px[sel], y_px[sel], support, prof)
        img = (np.full(tuple(shape), bg) if img is None else img) + amp * layer
    return _finish(img, blur_sigma_px=blur_sigma_px, noise_std=noise_std, rng=rng)
