"""Synthetic ground truth: disk packings, known displacement fields, brightfield/darkfield frames.

Use it to test an analysis set-up before trusting it on real frames: draw a packing like the
paper's (about 2,300 disks of d = 2 mm in a cell of 10.6 cm diameter, 2-D packing fraction 0.83),
move it with a field whose displacement and strain are known exactly, render the frames at your
pixel size with your blur and noise, run the analysis and compare with the truth.

Coordinates: metric positions (``X_m``, ``Y_m``, ``x_m``, ``y_m``) are relative to the injection
centre with y pointing *up*; pixel positions (``x_px`` = column, ``y_px`` = row) have y pointing
down, as in the image. :func:`metres_to_pixels` and :func:`pixels_to_metres` convert.

Example::

    from photoporo.experiment import synthetic as syn
    field = syn.CylinderField(P_pa=2e3, r0_m=4e-3, R_m=53e-3, K_pa=200e3, nu=0.4)
    exp = syn.synthetic_experiment(field, amplitudes=[0, 0.5, 1.0], pixel_size_m=1e-4)
    exp.brightfield   # (3, rows, cols, 3) uint8 frames
    exp.truth         # the exact positions, displacements and strains of every particle
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import ndimage

from ..exact import pressurised_cylinder

AMBER = (235.0, 160.0, 50.0)  # particle colour in brightfield [counts]
OIL = (12.0, 12.0, 14.0)  # black-dyed silicone oil
WATER = (150.0, 205.0, 240.0)  # light-blue-dyed water
LENS_SPOT_SIGMA = 0.3  # width of the bright spot / disk radius
DISK_BASE = 0.12  # brightness of the disk body relative to its spot


# ---- geometry --------------------------------------------------------------------------------
def image_geometry(cell_radius_m: float, pixel_size_m: float, *, margin_px: int = 8
                   ) -> tuple[tuple[int, int], tuple[float, float]]:
    """Frame shape (rows, cols) and centre (x_px, y_px) of a square frame holding the cell."""
    half = math.ceil(cell_radius_m / pixel_size_m) + margin_px
    n = 2 * half + 1
    return (n, n), (float(half), float(half))


def metres_to_pixels(x_m, y_m, *, centre_px: tuple[float, float], pixel_size_m: float):
    """(x_px, y_px) image coordinates of metric positions (y up) about ``centre_px``."""
    return (centre_px[0] + np.asarray(x_m) / pixel_size_m,
            centre_px[1] - np.asarray(y_m) / pixel_size_m)


def pixels_to_metres(x_px, y_px, *, centre_px: tuple[float, float], pixel_size_m: float):
    """Metric positions (x_m, y_m), y up, of image coordinates about ``centre_px``."""
    return ((np.asarray(x_px) - centre_px[0]) * pixel_size_m,
            (centre_px[1] - np.asarray(y_px)) * pixel_size_m)


def disk_packing(*, cell_radius_m: float = 0.053, particle_diameter_m: float = 2.0e-3,
                 port_radius_m: float = 4.0e-3, packing_fraction: float = 0.83,
                 rng: np.random.Generator | None = None) -> pd.DataFrame:
    """A dense monolayer of equal disks filling the annulus port_radius < r < cell_radius.

    A triangular lattice with the spacing that gives ``packing_fraction``, rotated and shifted at
    random, each disk jittered inside its free space (so disks never overlap). With the paper's
    numbers this gives about 2,300 disks.

    Args:
        cell_radius_m: cell radius R [m]. particle_diameter_m: disk diameter d [m].
        port_radius_m: injection-port radius r0 [m], kept free of disks.
        packing_fraction: 2-D packing fraction, in (0, 0.9069) (the triangular lattice's).
        rng: numpy random generator (seeded for reproducibility).

    Returns:
        DataFrame with columns ``particle`` (int), ``X_m``, ``Y_m`` [m] (about the centre, y up).
    """
    hex_max = math.pi / (2.0 * math.sqrt(3.0))
    if not 0.0 < packing_fraction < hex_max:
        msg = (f"packing_fraction = {packing_fraction:g} is out of range; valid range is "
               f"(0, {hex_max:.4f}).")
        raise ValueError(msg)
    rng = np.random.default_rng() if rng is None else rng
    d = particle_diameter_m
    a = d * math.sqrt(hex_max / packing_fraction)  # lattice spacing
    n = math.ceil(cell_radius_m / a) + 2
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    x = a * (i + 0.5 * j) + rng.uniform(0, a)
    y = a * (math.sqrt(3.0) / 2.0) * j + rng.uniform(0, a)
    th = rng.uniform(0, 2 * math.pi)
    X = (x * math.cos(th) - y * math.sin(th)).ravel()
    Y = (x * math.sin(th) + y * math.cos(th)).ravel()
    jitter = 0.5 * (a - d) * np.sqrt(rng.uniform(0, 1, X.size))
    phi = rng.uniform(0, 2 * math.pi, X.size)
    X = X + jitter * np.cos(phi)
    Y = Y + jitter * np.sin(phi)
    r = np.hypot(X, Y)
    keep = (r >= port_radius_m + d / 2) & (r <= cell_radius_m - d / 2)
    return pd.DataFrame({"particle": np.arange(int(keep.sum())), "X_m": X[keep], "Y_m": Y[keep]})


# ---- known fields ----------------------------------------------------------------------------
@dataclass(frozen=True)
class AffineField:
    """A uniform displacement gradient: u = E X (X about the centre), so eps = sym(E) exactly.

    Args:
        E: 2x2 displacement gradient [[du_x/dX, du_x/dY], [du_y/dX, du_y/dY]] [-].
    """

    E: tuple[tuple[float, float], tuple[float, float]]

    def displacement(self, X_m, Y_m):
        """(u_x, u_y) [m] at reference positions [m]."""
        E = np.asarray(self.E, dtype=float)
        return E[0, 0] * X_m + E[0, 1] * Y_m, E[1, 0] * X_m + E[1, 1] * Y_m

    def strain(self, X_m, Y_m):
        """(eps_xx, eps_xy, eps_yy) [-] of the linearised strain sym(E)."""
        E = np.asarray(self.E, dtype=float)
        one = np.ones_like(np.asarray(X_m, dtype=float))
        return E[0, 0] * one, 0.5 * (E[0, 1] + E[1, 0]) * one, E[1, 1] * one

    def delta_sigma(self, X_m, Y_m):
        return np.full_like(np.asarray(X_m, dtype=float), np.nan)


def uniform_dilation(eps: float) -> AffineField:
    """Uniform isotropic dilation u = eps X: eps_xx = eps_yy = eps, eps_kk = 2 eps."""
    return AffineField(((eps, 0.0), (0.0, eps)))


@dataclass(frozen=True)
class CylinderField:
    """The drained pressurised cylinder with a fixed outer wall (exact.pressurised_cylinder).

    Inside the port (r < r0) the displacement is continued as the r0 value times r/r0.
    """

    P_pa: float
    r0_m: float
    R_m: float
    K_pa: float
    nu: float

    def _sol(self, r):
        r = np.clip(np.asarray(r, dtype=float), self.r0_m, None)
        return pressurised_cylinder(r, P=self.P_pa, r0=self.r0_m, R=self.R_m, K=self.K_pa,
                                    nu=self.nu)

    def displacement(self, X_m, Y_m):
        """(u_x, u_y) [m]: u_r(r) e_r, zero at the outer wall."""
        X_m, Y_m = np.asarray(X_m, dtype=float), np.asarray(Y_m, dtype=float)
        r = np.hypot(X_m, Y_m)
        u = self._sol(r).u_r * np.minimum(r / self.r0_m, 1.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            ur_over_r = np.where(r > 0, u / np.where(r > 0, r, 1.0), 0.0)
        return ur_over_r * X_m, ur_over_r * Y_m

    def strain(self, X_m, Y_m):
        """(eps_xx, eps_xy, eps_yy) [-] from eps_rr, eps_tt rotated to x, y."""
        X_m, Y_m = np.asarray(X_m, dtype=float), np.asarray(Y_m, dtype=float)
        th = np.arctan2(Y_m, X_m)
        s = self._sol(np.hypot(X_m, Y_m))
        c2, s2, cs = np.cos(th) ** 2, np.sin(th) ** 2, np.sin(th) * np.cos(th)
        return (s.eps_rr * c2 + s.eps_tt * s2, (s.eps_rr - s.eps_tt) * cs,
                s.eps_rr * s2 + s.eps_tt * c2)

    def delta_sigma(self, X_m, Y_m):
        """Signed delta sigma' [Pa] (the paper's eq. 17)."""
        return self._sol(np.hypot(X_m, Y_m)).delta_sigma_eff


# ---- rendering -------------------------------------------------------------------------------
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


def stripe_texture(shape: tuple[int, int], centre_px: tuple[float, float], *,
                   orientation: str, wavelength_px: float = 12.0) -> np.ndarray:
    """A stripe pattern in [0, 1] imitating force chains: concentric rings or radial spokes.

    ``"circumferential"`` draws rings (chains along the hoop direction, the paper's positive
    delta sigma'); ``"radial"`` draws spokes with the given wavelength at mid radius
    (chains along the radius, negative delta sigma').
    """
    rows, cols = np.indices(shape, dtype=float)
    dx, dy = cols - centre_px[0], rows - centre_px[1]
    rho = np.hypot(dx, dy)
    if orientation == "circumferential":
        return 0.5 * (1.0 + np.cos(2 * math.pi * rho / wavelength_px))
    if orientation == "radial":
        n = max(4, round(2 * math.pi * (0.5 * min(shape) / 2) / wavelength_px))
        return 0.5 * (1.0 + np.cos(n * np.arctan2(dy, dx)))
    msg = (f"orientation = {orientation!r} is not valid; valid are 'circumferential', "
           "'radial'.")
    raise ValueError(msg)


def chain_texture(X_m, Y_m, sign, *, contrast: float = 0.5, wavelength_m: float = 6e-3,
                  cell_radius_m: float = 0.053) -> np.ndarray:
    """Per-particle brightness factor 1 + c cos(phi) imitating force chains.

    Where ``sign`` > 0 the chains are circumferential rings, phi = 2 pi r / wavelength; where
    ``sign`` < 0 they are radial spokes, phi = n theta with n = round(pi R / wavelength) (the
    wavelength at mid radius R/2). The factor averages to 1 over a ring, so it leaves the mean
    intensity at a radius unchanged.
    """
    if not 0.0 <= contrast < 1.0:
        msg = f"contrast = {contrast!r} is out of range; valid range is [0, 1)."
        raise ValueError(msg)
    X_m, Y_m = np.asarray(X_m, float), np.asarray(Y_m, float)
    r, th = np.hypot(X_m, Y_m), np.arctan2(Y_m, X_m)
    n = max(1, round(math.pi * cell_radius_m / wavelength_m))
    phi = np.where(np.asarray(sign) < 0, n * th, 2 * math.pi * r / wavelength_m)
    return 1.0 + contrast * np.cos(phi)


# ---- whole experiments -----------------------------------------------------------------------
@dataclass
class SyntheticExperiment:
    """Frames and exact truth of a synthetic experiment.

    Attributes:
        brightfield: (n_frames, rows, cols, 3) uint8 (or (n_frames, rows, cols) if greyscale).
        darkfield: (n_frames, rows, cols, 3) uint8 or None.
        truth: one row per particle and frame: ``particle``, ``frame``, ``t_s`` [s], ``X_m``,
            ``Y_m``, ``x_m``, ``y_m`` [m], ``x_px``, ``y_px`` [px], ``u_x_m``, ``u_y_m``,
            ``u_r_m`` [m], ``eps_xx``, ``eps_xy``, ``eps_yy``, ``eps_kk`` [-] (linearised strain
            of the field at the reference position, times the frame's amplitude),
            ``delta_sigma_eff_pa`` [Pa], ``intensity`` [counts] (darkfield truth per disk).
        centre_px: injection centre (x_px, y_px). pixel_size_m [m]. frame_rate_hz [1/s].
        particle_diameter_m [m]. amplitudes: field amplitude per frame [-].
    """

    brightfield: np.ndarray
    darkfield: np.ndarray | None
    truth: pd.DataFrame
    centre_px: tuple[float, float]
    pixel_size_m: float
    frame_rate_hz: float
    particle_diameter_m: float
    amplitudes: np.ndarray
    meta: dict = field(default_factory=dict)


def synthetic_experiment(displacement_field, *, amplitudes, pixel_size_m: float = 1.0e-4,
                         frame_rate_hz: float = 10.0, cell_radius_m: float = 0.053,
                         particle_diameter_m: float = 2.0e-3, port_radius_m: float = 4.0e-3,
                         packing_fraction: float = 0.83, blur_sigma_px: float = 1.0,
                         noise_std: float = 2.0, F_per_pa: float | None = None,
                         chain_contrast: float = 0.5, chain_wavelength_m: float | None = None,
                         invasion_radii_m=None, colour: bool = True,
                         rng: np.random.Generator | None = None) -> SyntheticExperiment:
    """Render a sequence in which a packing is moved by ``amplitudes[k] * displacement_field``.

    Args:
        displacement_field: an :class:`AffineField`, :class:`CylinderField` or any object with
            ``displacement(X_m, Y_m)``, ``strain(X_m, Y_m)`` and ``delta_sigma(X_m, Y_m)``.
        amplitudes: the field's scale in each frame [-] (0 for the reference frame). The
            displacement, strain and delta sigma' of frame k are amplitudes[k] times the field's.
        pixel_size_m: [m/px]. frame_rate_hz: [1/s]. cell_radius_m, particle_diameter_m,
            port_radius_m, packing_fraction: the packing (see :func:`disk_packing`).
        blur_sigma_px, noise_std: image quality (see :func:`render_brightfield`).
        F_per_pa: if given, also render darkfield frames with blue intensity
            I = F |delta sigma'| (1 + c cos phi) [counts] per disk: the stress-optic law with
            a force-chain texture of contrast c = ``chain_contrast`` (see :func:`chain_texture`).
        chain_contrast: c in [0, 1). chain_wavelength_m: chain spacing [m] (default 3 d).
        invasion_radii_m: optional radius [m] of a circular water-invaded region per frame
            (pores drawn light blue, oil black elsewhere).
        colour: RGB brightfield frames if True, else greyscale.
        rng: random generator (packing and noise).
    """
    rng = np.random.default_rng() if rng is None else rng
    amplitudes = np.asarray(amplitudes, dtype=float)
    pack = disk_packing(cell_radius_m=cell_radius_m, particle_diameter_m=particle_diameter_m,
                        port_radius_m=port_radius_m, packing_fraction=packing_fraction, rng=rng)
    shape, centre = image_geometry(cell_radius_m, pixel_size_m)
    X, Y = pack["X_m"].to_numpy(), pack["Y_m"].to_numpy()
    ux, uy = displacement_field.displacement(X, Y)
    exx, exy, eyy = displacement_field.strain(X, Y)
    dsig = np.asarray(displacement_field.delta_sigma(X, Y), dtype=float)
    texture = chain_texture(X, Y, np.sign(np.nan_to_num(dsig)), contrast=chain_contrast,
                            wavelength_m=chain_wavelength_m or 3.0 * particle_diameter_m,
                            cell_radius_m=cell_radius_m)
    d_px = particle_diameter_m / pixel_size_m
    r_pix = np.hypot(*(np.indices(shape, dtype=float) - np.array(centre)[::-1, None, None])) \
        * pixel_size_m
    rows, bright, dark = [], [], []
    for k, s in enumerate(amplitudes):
        x, y = X + s * ux, Y + s * uy
        xp, yp = metres_to_pixels(x, y, centre_px=centre, pixel_size_m=pixel_size_m)
        invaded = None if invasion_radii_m is None else r_pix <= invasion_radii_m[k]
        bright.append(render_brightfield(xp, yp, shape=shape, particle_diameter_px=d_px,
                                         blur_sigma_px=blur_sigma_px, noise_std=noise_std,
                                         invaded=invaded, colour=colour, rng=rng))
        inten = (np.nan_to_num(F_per_pa * np.abs(s * dsig)) * texture
                 if F_per_pa is not None else None)
        if F_per_pa is not None:
            dark.append(render_darkfield(xp, yp, inten, shape=shape, particle_diameter_px=d_px,
                                         rng=rng))
        rr = np.hypot(x, y) - np.hypot(X, Y)
        rows.append(pd.DataFrame({
            "particle": pack["particle"].to_numpy(), "frame": k, "t_s": k / frame_rate_hz,
            "X_m": X, "Y_m": Y, "x_m": x, "y_m": y, "x_px": xp, "y_px": yp,
            "u_x_m": s * ux, "u_y_m": s * uy, "u_r_m": rr,
            "eps_xx": s * exx, "eps_xy": s * exy, "eps_yy": s * eyy, "eps_kk": s * (exx + eyy),
            "delta_sigma_eff_pa": s * dsig,
            "intensity": inten if inten is not None else np.nan,
        }))
    return SyntheticExperiment(
        brightfield=np.stack(bright), darkfield=np.stack(dark) if dark else None,
        truth=pd.concat(rows, ignore_index=True), centre_px=centre, pixel_size_m=pixel_size_m,
        frame_rate_hz=frame_rate_hz, particle_diameter_m=particle_diameter_m,
        amplitudes=amplitudes,
        meta={"cell_radius_m": cell_radius_m, "port_radius_m": port_radius_m,
              "packing_fraction": packing_fraction, "n_particles": len(pack)})


@dataclass
class SyntheticCalibration:
    """Darkfield calibration frames with known F.

    Attributes:
        darkfield: (n_frames, rows, cols, 3) frames; blue = F |delta sigma'(r)| + noise.
        table: ``frame``, ``P_inj_pa`` [Pa], ``r_inner_m`` [m] per frame.
        centre_px, pixel_size_m, F_per_pa [counts/Pa], R_m, K_pa, nu: the truth.
    """

    darkfield: np.ndarray
    table: pd.DataFrame
    centre_px: tuple[float, float]
    pixel_size_m: float
    F_per_pa: float
    R_m: float
    K_pa: float
    nu: float


def synthetic_calibration(*, pressures_pa, inner_radii_m, F_per_pa: float,
                          R_m: float = 0.053, K_pa: float = 200e3, nu: float = 0.4,
                          pixel_size_m: float = 2.5e-4, noise_std: float = 3.0,
                          dark_level: float = 10.0, dtype=np.uint8,
                          rng: np.random.Generator | None = None
                          ) -> SyntheticCalibration:
    """Calibration frames: a continuous photoelastic field I = F |delta sigma'(r)| in the annulus.

    delta sigma'(r) is the pressurised cylinder's for each frame's pressure and inner radius;
    outside the annulus the frame is dark. A camera black level of ``dark_level`` counts is
    added to every pixel (so that the noise, ``noise_std`` counts per pixel, is not clipped at
    zero, which would bias the dim outer bins): subtract a background or fit an intercept.
    """
    rng = np.random.default_rng() if rng is None else rng
    shape, centre = image_geometry(R_m, pixel_size_m)
    rows, cols = np.indices(shape, dtype=float)
    r = np.hypot(cols - centre[0], rows - centre[1]) * pixel_size_m
    frames = []
    for P, r0 in zip(pressures_pa, inner_radii_m, strict=True):
        inside = (r >= r0) & (r <= R_m)
        sol = pressurised_cylinder(np.clip(r, r0, R_m), P=P, r0=r0, R=R_m, K=K_pa, nu=nu)
        blue = dark_level + np.where(inside, F_per_pa * np.abs(sol.delta_sigma_eff), 0.0)
        img = np.stack([0.4 * blue, 0.7 * blue, blue], axis=-1)
        frames.append(_finish(img, blur_sigma_px=0.0, noise_std=noise_std, rng=rng, dtype=dtype))
    table = pd.DataFrame({"frame": np.arange(len(frames)), "P_inj_pa": np.asarray(pressures_pa,
                                                                                     float),
                          "r_inner_m": np.asarray(inner_radii_m, float)})
    return SyntheticCalibration(darkfield=np.stack(frames), table=table, centre_px=centre,
                                pixel_size_m=pixel_size_m, F_per_pa=F_per_pa, R_m=R_m,
                                K_pa=K_pa, nu=nu)
