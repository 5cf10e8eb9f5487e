"""Whole synthetic experiments and calibrations: frames plus the exact per-particle truth."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ...exact import pressurised_cylinder
from .packing import disk_packing, image_geometry, metres_to_pixels
from .render import _finish, render_appearance, render_brightfield, render_darkfield
from .textures import chain_texture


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
                         appearance: str | None = None, size_fractions=None,
                         translation_m=None, margin_px: int = 8,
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
        appearance: None (the lens-spot frames of :func:`render_brightfield`) or a look of
            :func:`render_appearance` ("lens", "flat", "rim", "dark"; greyscale frames).
            Several diameters (a sequence ``particle_diameter_m``) need an appearance.
        size_fractions: number fraction of each diameter (see :func:`disk_packing`).
        translation_m: optional (n_frames, 2) rigid shift (x, y) [m] added to every
            particle in each frame (moves no strain; tests linking of large motions).
        margin_px: frame margin around the cell [px].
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
    shape, centre = image_geometry(cell_radius_m, pixel_size_m, margin_px=margin_px)
    X, Y = pack["X_m"].to_numpy(), pack["Y_m"].to_numpy()
    ux, uy = displacement_field.displacement(X, Y)
    exx, exy, eyy = displacement_field.strain(X, Y)
    dsig = np.asarray(displacement_field.delta_sigma(X, Y), dtype=float)
    texture = chain_texture(X, Y, np.sign(np.nan_to_num(dsig)), contrast=chain_contrast,
                            wavelength_m=chain_wavelength_m or 3.0 * float(
                                np.max(particle_diameter_m)),
                            cell_radius_m=cell_radius_m)
    d_each_px = pack["d_m"].to_numpy() / pixel_size_m
    d_px = float(d_each_px.max())
    if appearance is None and np.ptp(d_each_px) > 0:
        appearance = "lens"
    shifts = (np.zeros((len(amplitudes), 2)) if translation_m is None
              else np.asarray(translation_m, float).reshape(len(amplitudes), 2))
    r_pix = np.hypot(*(np.indices(shape, dtype=float) - np.array(centre)[::-1, None, None])) \
        * pixel_size_m
    rows, bright, dark = [], [], []
    for k, s in enumerate(amplitudes):
        x, y = X + s * ux + shifts[k, 0], Y + s * uy + shifts[k, 1]
        xp, yp = metres_to_pixels(x, y, centre_px=centre, pixel_size_m=pixel_size_m)
        invaded = None if invasion_radii_m is None else r_pix <= invasion_radii_m[k]
        if appearance is None:
            bright.append(render_brightfield(xp, yp, shape=shape, particle_diameter_px=d_px,
                                             blur_sigma_px=blur_sigma_px,
                                             noise_std=noise_std, invaded=invaded,
                                             colour=colour, rng=rng))
        else:
            bright.append(render_appearance(xp, yp, d_each_px, shape=shape,
                                            appearance=appearance,
                                            blur_sigma_px=blur_sigma_px,
                                            noise_std=noise_std, rng=rng))
        inten = (np.nan_to_num(F_per_pa * np.abs(s * dsig)) * texture
                 if F_per_pa is not None else None)
        if F_per_pa is not None:
            dark.append(render_darkfield(xp, yp, inten, shape=shape, particle_diameter_px=d_px,
                                         rng=rng))
        rr = np.hypot(x - shifts[k, 0], y - shifts[k, 1]) - np.hypot(X, Y)
        rows.append(pd.DataFrame({
            "particle": pack["particle"].to_numpy(), "frame": k, "t_s": k / frame_rate_hz,
            "d_m": pack["d_m"].to_numpy(),
            "X_m": X, "Y_m": Y, "x_m": x, "y_m": y, "x_px": xp, "y_px": yp,
            "u_x_m": s * ux, "u_y_m": s * uy, "u_r_m": rr,
            "eps_xx": s * exx, "eps_xy": s * exy, "eps_yy": s * eyy, "eps_kk": s * (exx + eyy),
            "delta_sigma_eff_pa": s * dsig,
            "intensity": inten if inten is not None else np.nan,
        }))
    return SyntheticExperiment(
        brightfield=np.stack(bright), darkfield=np.stack(dark) if dark else None,
        truth=pd.concat(rows, ignore_index=True), centre_px=centre, pixel_size_m=pixel_size_m,
        frame_rate_hz=frame_rate_hz, particle_diameter_m=float(np.max(particle_diameter_m)),
        amplitudes=amplitudes,
        meta={"cell_radius_m": cell_radius_m, "port_radius_m": port_radius_m,
              "packing_fraction": packing_fraction, "n_particles": len(pack),
              "appearance": appearance or "lens"})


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
