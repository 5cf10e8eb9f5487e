"""Photoelastic stress: intensity, the stress-optic law I = F delta sigma', its calibration
(the paper's appendix, Fig. 7) and the sign of delta sigma' from the force-chain direction.

Intensity is the blue channel of darkfield frames, in the frames' own units (counts). F is in
counts per pascal (``F_per_pa``); the paper's "F = 0.29" gives no units (it is most likely per
kPa, i.e. 2.9e-4 counts/Pa for 8-bit frames) - always calibrate your own.

The photoelastic response measures the magnitude of the principal stress difference only; the
paper's sign convention (positive for circumferential/hoop force chains, negative for radial
ones) has to come from elsewhere: a sign given by the user, or :func:`chain_anisotropy`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import ndimage, stats

from ..exact import pressurised_cylinder
from ..progress import progress_bar
from .frames import FrameSequence, select_channel
from .radial import annulus_mean, pixel_radii_m, radial_average_image, radial_bin_edges


# ---- intensity -------------------------------------------------------------------------------
def disk_stencil(radius_px: float) -> tuple[np.ndarray, np.ndarray]:
    """Integer (row, col) offsets of the pixels within ``radius_px`` of a pixel centre."""
    h = int(math.floor(radius_px))
    off = np.arange(-h, h + 1)
    dr, dc = np.meshgrid(off, off, indexing="ij")
    inside = dr**2 + dc**2 <= radius_px**2
    return dr[inside], dc[inside]


def sample_disks(image: np.ndarray, x_px, y_px, *, radius_px: float) -> np.ndarray:
    """Mean of ``image`` over a disk of ``radius_px`` about each (x_px, y_px) (NaN off-frame)."""
    dr, dc = disk_stencil(radius_px)
    r = np.rint(np.asarray(y_px, float)).astype(int)[:, None] + dr[None]
    c = np.rint(np.asarray(x_px, float)).astype(int)[:, None] + dc[None]
    ok = (r >= 0) & (r < image.shape[0]) & (c >= 0) & (c < image.shape[1])
    vals = np.where(ok, image[np.clip(r, 0, image.shape[0] - 1),
                              np.clip(c, 0, image.shape[1] - 1)], 0.0)
    n = ok.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, vals.sum(axis=1) / np.where(n > 0, n, 1), np.nan)


def particle_intensity(frames, positions: pd.DataFrame, *, particle_diameter_m: float,
                       pixel_size_m: float, disk_fraction: float = 0.7, channel: str = "blue",
                       background: np.ndarray | None = None, quiet: bool = True
                       ) -> pd.DataFrame:
    """Mean darkfield intensity over each particle's disk, per particle and frame.

    Args:
        frames: darkfield frames (folder, files, array or :class:`FrameSequence`), registered
            with the brightfield frames the positions come from (same pixel grid).
        positions: ``particle``, ``frame`` (index into ``frames``), ``x_px``, ``y_px`` [px].
        particle_diameter_m: d [m]. pixel_size_m: [m/px].
        disk_fraction: averaging disk radius as a fraction of d/2 (keeps the dark gaps and the
            disk's edge out).
        channel: the channel read ("blue", the paper's).
        background: optional (rows, cols) intensity of the unloaded pack, subtracted first.
        quiet: no progress bar.

    Returns:
        ``particle``, ``frame``, ``intensity`` [counts].
    """
    if not 0.0 < disk_fraction <= 1.0:
        msg = f"disk_fraction = {disk_fraction!r} is out of range; valid range is (0, 1]."
        raise ValueError(msg)
    seq = FrameSequence.open(frames)
    radius = disk_fraction * 0.5 * particle_diameter_m / pixel_size_m
    out = []
    groups = positions.groupby("frame", sort=True)
    with progress_bar(total=groups.ngroups, desc="intensity", quiet=quiet, unit="frame") as bar:
        for f, g in groups:
            if not 0 <= int(f) < len(seq):
                msg = (f"positions frame = {f} has no darkfield frame; the darkfield sequence "
                       f"has {len(seq)} frames.")
                raise ValueError(msg)
            img = select_channel(seq[int(f)], channel)
            if background is not None:
                img = img - background
            out.append(pd.DataFrame({
                "particle": g["particle"].to_numpy(), "frame": int(f),
                "intensity": sample_disks(img, g["x_px"], g["y_px"], radius_px=radius)}))
            bar.update(1)
    return pd.concat(out, ignore_index=True)


def delta_sigma_from_intensity(intensity, *, F_per_pa: float, sign=1.0) -> np.ndarray:
    """Stress-optic law inverted: delta sigma' = sign * I / F [Pa].

    Args:
        intensity: I [counts] (array, any shape).
        F_per_pa: F [counts/Pa], > 0.
        sign: +1 (circumferential chains), -1 (radial chains), or an array of signs
            broadcastable to ``intensity`` (e.g. from :func:`chain_sign`).
    """
    if not (np.isfinite(F_per_pa) and F_per_pa > 0):
        msg = f"F_per_pa = {F_per_pa!r} counts/Pa is out of range; valid range is (0, inf)."
        raise ValueError(msg)
    sign = np.asarray(sign, float)
    if not np.all(np.isin(sign[np.isfinite(sign)], (-1.0, 0.0, 1.0))):
        msg = "sign is not valid; give +1, -1 (or 0 for unknown), or an array of them."
        raise ValueError(msg)
    return sign * np.asarray(intensity, float) / F_per_pa


# ---- calibration -----------------------------------------------------------------------------
def theoretical_delta_sigma(r_m, *, P_inj_pa: float, r_inner_m: float, R_m: float, K_pa: float,
                            nu: float) -> np.ndarray:
    """Signed delta sigma' [Pa] of the drained pressurised cylinder with fixed outer wall.

    The appendix's calibration theory: the membrane of radius ``r_inner_m`` pushes the pack
    with ``P_inj_pa``; the pack (drained, K, nu) is held at R. Outside [r_inner, R]: NaN.
    """
    r = np.asarray(r_m, float)
    sol = pressurised_cylinder(np.clip(r, r_inner_m, R_m), P=P_inj_pa, r0=r_inner_m, R=R_m,
                               K=K_pa, nu=nu)
    return np.where((r >= r_inner_m) & (r <= R_m), sol.delta_sigma_eff, np.nan)


@dataclass(frozen=True)
class Calibration:
    """Result of the F calibration.

    Attributes:
        F_per_pa: the fitted F [counts/Pa]; F_std_per_pa: its standard error.
        ci_low_per_pa, ci_high_per_pa: the two-sided confidence interval (Student t).
        confidence: the interval's level. n_points: bins fitted. dof: degrees of freedom.
        intercept: fitted intensity offset [counts] (0 unless fitted); intercept_std.
        rms_residual: weighted rms residual [counts].
        profiles: per frame and bin: ``frame``, ``P_inj_pa``, ``r_inner_m``, ``r_m``,
            ``r_lo_m``, ``r_hi_m`` [m], ``intensity_mean``, ``intensity_std`` [counts],
            ``intensity_count``, ``delta_sigma_theory_pa`` (signed, bin-averaged) [Pa],
            ``delta_sigma_measured_pa`` (sign of the theory times (I - intercept)/F) [Pa],
            ``used`` (bool: inside the fitted annulus).
    """

    F_per_pa: float
    F_std_per_pa: float
    ci_low_per_pa: float
    ci_high_per_pa: float
    confidence: float
    n_points: int
    dof: int
    intercept: float
    intercept_std: float
    rms_residual: float
    profiles: pd.DataFrame = field(repr=False)

    def to_dict(self) -> dict:
        """The scalars (for JSON)."""
        return {k: getattr(self, k) for k in (
            "F_per_pa", "F_std_per_pa", "ci_low_per_pa", "ci_high_per_pa", "confidence",
            "n_points", "dof", "intercept", "intercept_std", "rms_residual")}


def fit_F(intensity, delta_sigma_pa, *, weights=None, intercept: bool = False,
          confidence: float = 0.95) -> dict:
    """Weighted least squares of I = F |delta sigma'| (+ c): F, its standard error and CI.

    .. math:: \\hat F = \\frac{\\sum w I |\\delta\\sigma'|}{\\sum w\\,\\delta\\sigma'^2},\\qquad
              s^2 = \\frac{\\sum w (I - \\hat F|\\delta\\sigma'|)^2}{n - p},\\qquad
              \\mathrm{Var}\\,\\hat F = s^2 (A^T W A)^{-1}

    With bin means as data, weights = pixel (or particle) counts make s^2 the per-pixel
    variance and the interval honest when the noise is independent between pixels.

    Returns:
        dict with F, F_std, ci_low, ci_high, intercept, intercept_std, dof, n, rms.
    """
    I_ = np.asarray(intensity, float).ravel()
    th = np.abs(np.asarray(delta_sigma_pa, float)).ravel()
    w = np.ones_like(I_) if weights is None else np.asarray(weights, float).ravel()
    ok = np.isfinite(I_) & np.isfinite(th) & np.isfinite(w) & (w > 0)
    I_, th, w = I_[ok], th[ok], w[ok]
    p = 2 if intercept else 1
    if len(I_) <= p or not np.any(th > 0):
        msg = (f"calibration has {len(I_)} usable points; need more than {p} with non-zero "
               "theoretical delta sigma' (check the table's pressures and radii).")
        raise ValueError(msg)
    A = np.c_[th, np.ones_like(th)] if intercept else th[:, None]
    AtWA = A.T @ (w[:, None] * A)
    beta = np.linalg.solve(AtWA, A.T @ (w * I_))
    res = I_ - A @ beta
    dof = len(I_) - p
    s2 = float((w * res**2).sum() / dof)
    cov = s2 * np.linalg.inv(AtWA)
    F, F_std = float(beta[0]), float(math.sqrt(cov[0, 0]))
    tq = float(stats.t.ppf(0.5 * (1.0 + confidence), dof))
    return {"F": F, "F_std": F_std, "ci_low": F - tq * F_std, "ci_high": F + tq * F_std,
            "intercept": float(beta[1]) if intercept else 0.0,
            "intercept_std": float(math.sqrt(cov[1, 1])) if intercept else 0.0,
            "dof": dof, "n": len(I_), "rms": float(math.sqrt((w * res**2).sum() / w.sum()))}


def _check_table(table: pd.DataFrame) -> pd.DataFrame:
    need = ("frame", "P_inj_pa", "r_inner_m")
    missing = [c for c in need if c not in table.columns]
    if missing:
        msg = (f"calibration table lacks column(s) {', '.join(missing)}; it must have "
               "frame, P_inj_pa [Pa], r_inner_m [m].")
        raise ValueError(msg)
    t = table[list(need)].copy()
    if not np.all(np.isfinite(t[["P_inj_pa", "r_inner_m"]].to_numpy(float))) or (
            t["r_inner_m"] <= 0).any():
        msg = "calibration table has non-finite pressures or non-positive radii; fix the table."
        raise ValueError(msg)
    t["frame"] = t["frame"].astype(int)
    return t


def calibrate_F(profiles: pd.DataFrame, table: pd.DataFrame, *, R_m: float, K_pa: float,
                nu: float, intercept: bool = False, confidence: float = 0.95,
                r_max_m: float | None = None) -> Calibration:
    """Fit F from radially averaged intensities of calibration frames (the appendix).

    For each calibration frame (known injection pressure and membrane radius) the theory is the
    bin average of |delta sigma'(r)| of :func:`theoretical_delta_sigma`; bins that reach inside
    the membrane or beyond ``r_max_m`` (default R) are left out of the fit.

    Args:
        profiles: ``frame``, ``r_lo_m``, ``r_hi_m`` [m], ``intensity_mean`` [counts] and
            ``intensity_count`` (the weights), e.g. from :func:`radial_average_image` with
            ``name="intensity"`` or :func:`radial_average` of :func:`particle_intensity`.
            An optional ``delta_sigma_theory_pa`` column (the theory averaged over the same
            pixels or particles) replaces the continuous annulus average.
        table: ``frame``, ``P_inj_pa`` [Pa], ``r_inner_m`` [m].
        R_m: outer (fixed) radius [m]. K_pa: drained bulk modulus [Pa]. nu: Poisson ratio.
        intercept: also fit an intensity offset (an unloaded pack that is not black).
        confidence: level of the confidence interval.
    """
    t = _check_table(table)
    prof = profiles.merge(t, on="frame", how="inner")
    if prof.empty:
        msg = "calibration profiles share no frame with the table; check the table's frames."
        raise ValueError(msg)
    r_max = R_m if r_max_m is None else r_max_m
    if "delta_sigma_theory_pa" in prof.columns:  # averaged over the very same pixels
        theory = prof["delta_sigma_theory_pa"].to_numpy(float)
    else:
        theory = np.empty(len(prof))
        for i, (P, r0, lo, hi) in enumerate(prof[["P_inj_pa", "r_inner_m", "r_lo_m",
                                                  "r_hi_m"]].to_numpy(float)):
            lo_c, hi_c = max(lo, r0), min(hi, R_m)
            theory[i] = annulus_mean(lambda r, P=P, r0=r0: theoretical_delta_sigma(
                r, P_inj_pa=P, r_inner_m=r0, R_m=R_m, K_pa=K_pa, nu=nu), lo_c, hi_c) \
                if hi_c > lo_c else np.nan
    used = (prof["r_lo_m"] >= prof["r_inner_m"]) & (prof["r_hi_m"] <= r_max) & np.isfinite(
        theory) & (prof["intensity_count"] > 0)
    fit = fit_F(prof.loc[used, "intensity_mean"], theory[used.to_numpy()],
                weights=prof.loc[used, "intensity_count"], intercept=intercept,
                confidence=confidence)
    prof = prof.assign(delta_sigma_theory_pa=theory,
                       delta_sigma_measured_pa=np.sign(theory) * (prof["intensity_mean"]
                                                                  - fit["intercept"]) / fit["F"],
                       used=used.to_numpy())
    return Calibration(F_per_pa=fit["F"], F_std_per_pa=fit["F_std"],
                       ci_low_per_pa=fit["ci_low"], ci_high_per_pa=fit["ci_high"],
                       confidence=confidence, n_points=fit["n"], dof=fit["dof"],
                       intercept=fit["intercept"], intercept_std=fit["intercept_std"],
                       rms_residual=fit["rms"], profiles=prof)


def calibrate_from_frames(frames, table: pd.DataFrame, *, centre_px: tuple[float, float],
                          pixel_size_m: float, R_m: float, K_pa: float, nu: float,
                          bin_width_m: float = 1.0e-3, channel: str = "blue",
                          background: np.ndarray | None = None, intercept: bool = False,
                          confidence: float = 0.95, quiet: bool = True) -> Calibration:
    """:func:`calibrate_F` from darkfield calibration frames (per-pixel radial averages).

    Args:
        frames: darkfield frames; ``table["frame"]`` indexes into them.
        table: ``frame``, ``P_inj_pa`` [Pa], ``r_inner_m`` [m].
        centre_px: centre (x_px, y_px) [px]. pixel_size_m: [m/px].
        R_m, K_pa, nu: the pack (outer radius [m], drained bulk modulus [Pa], Poisson ratio).
        bin_width_m: radial bin width [m].
        background: optional unloaded-pack intensity (rows, cols), subtracted.

    F from per-pixel averages includes the dark gaps between the disks: use it with per-pixel
    fields (as the paper's Fig. 8); per-particle disk means need an F calibrated the same way.
    """
    t = _check_table(table)
    seq = FrameSequence.open(frames)
    edges = radial_bin_edges(r_max_m=R_m, bin_width_m=bin_width_m)
    r_px = None
    parts = []
    with progress_bar(total=len(t), desc="calibrate", quiet=quiet, unit="frame") as bar:
        for f in t["frame"]:
            if not 0 <= f < len(seq):
                msg = (f"calibration table frame = {f} is out of range; valid range is "
                       f"[0, {len(seq) - 1}].")
                raise ValueError(msg)
            img = select_channel(seq[f], channel)
            if background is not None:
                img = img - background
            if r_px is None:
                r_px = pixel_radii_m(img.shape, centre_px=centre_px, pixel_size_m=pixel_size_m)
            p = radial_average_image(img, centre_px=centre_px, pixel_size_m=pixel_size_m,
                                     bin_edges_m=edges, name="intensity")
            row = t.loc[t["frame"] == f].iloc[0]
            theo = theoretical_delta_sigma(r_px, P_inj_pa=row["P_inj_pa"],
                                           r_inner_m=row["r_inner_m"], R_m=R_m, K_pa=K_pa, nu=nu)
            q = radial_average_image(np.abs(theo), centre_px=centre_px,
                                     pixel_size_m=pixel_size_m, bin_edges_m=edges, name="t")
            sgn = radial_average_image(np.sign(theo), centre_px=centre_px,
                                       pixel_size_m=pixel_size_m, bin_edges_m=edges, name="s")
            p["delta_sigma_theory_pa"] = np.sign(sgn["s_mean"]) * q["t_mean"]
            p.insert(0, "frame", f)
            parts.append(p)
            bar.update(1)
    return calibrate_F(pd.concat(parts, ignore_index=True), t, R_m=R_m, K_pa=K_pa, nu=nu,
                       intercept=intercept, confidence=confidence)


# ---- sign from the force-chain direction -----------------------------------------------------
def polar_structure_tensor(image: np.ndarray, *, centre_px: tuple[float, float],
                           gradient_sigma_px: float, integration_sigma_px: float,
                           weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed squared radial and hoop intensity gradients <g_r^2>, <g_t^2> per pixel.

    The diagonal of the structure tensor in polar axes: the gradient (derivative of a Gaussian
    of ``gradient_sigma_px``) is projected on e_r and e_theta at each pixel before the products
    are averaged with a Gaussian of ``integration_sigma_px`` (projecting first keeps the
    average meaningful near the centre, where e_r turns within the window). With ``weights``
    (e.g. a pack mask) the average is a normalised convolution over the weighted pixels.
    """
    img = np.asarray(image, float)
    g_row = ndimage.gaussian_filter(img, gradient_sigma_px, order=(1, 0))
    g_col = ndimage.gaussian_filter(img, gradient_sigma_px, order=(0, 1))
    rows, cols = np.indices(img.shape, dtype=float)
    dy, dx = rows - centre_px[1], cols - centre_px[0]
    rho = np.hypot(dx, dy)
    rho[rho == 0] = 1.0
    er_r, er_c = dy / rho, dx / rho
    g_r = g_row * er_r + g_col * er_c
    g_t = -g_row * er_c + g_col * er_r
    if weights is None:
        return (ndimage.gaussian_filter(g_r**2, integration_sigma_px),
                ndimage.gaussian_filter(g_t**2, integration_sigma_px))
    w = np.asarray(weights, float)
    den = ndimage.gaussian_filter(w, integration_sigma_px)
    den = np.where(den > 0, den, 1.0)
    return (ndimage.gaussian_filter(g_r**2 * w, integration_sigma_px) / den,
            ndimage.gaussian_filter(g_t**2 * w, integration_sigma_px) / den)


def pack_mask(shape: tuple[int, int], x_px, y_px, *, particle_diameter_px: float,
              reach: float = 0.75) -> np.ndarray:
    """Pixels within ``reach`` x d of a particle centre: the pack, with its pores, without the
    port, the wall gap and the outside of the cell."""
    seeds = np.ones(tuple(shape[:2]), bool)
    r = np.clip(np.rint(np.asarray(y_px, float)).astype(int), 0, shape[0] - 1)
    c = np.clip(np.rint(np.asarray(x_px, float)).astype(int), 0, shape[1] - 1)
    seeds[r, c] = False
    return ndimage.distance_transform_edt(seeds) <= reach * particle_diameter_px


def normalised_texture(image: np.ndarray, *, sigma_px: float, mask: np.ndarray | None = None,
                       min_fraction: float = 0.05) -> np.ndarray:
    """Relative intensity fluctuation I / <I>_local - 1 inside the pack, 0 outside.

    The local mean <I> is a normalised Gaussian convolution of width ``sigma_px`` over the
    ``mask`` (default: where the smoothed intensity exceeds ``min_fraction`` of its maximum),
    so that the smooth radial decay of |delta sigma'| and the edges of the pack (the port, the
    wall) leave no gradient behind: only the texture at the scale of a few particles remains.
    """
    img = np.asarray(image, float)
    if mask is None:
        sm = ndimage.gaussian_filter(img, sigma_px)
        mask = sm > min_fraction * max(float(sm.max()), 1e-300)
    m = np.asarray(mask, float)
    num = ndimage.gaussian_filter(img * m, sigma_px)
    den = ndimage.gaussian_filter(m, sigma_px)
    with np.errstate(invalid="ignore", divide="ignore"):
        local = num / den
        out = np.where((m > 0) & (local > 0), img / np.where(local > 0, local, 1.0) - 1.0, 0.0)
    return out


def chain_anisotropy(image: np.ndarray, *, centre_px: tuple[float, float],
                     gradient_sigma_px: float = 2.0, integration_sigma_px: float = 10.0,
                     normalise_sigma_px: float | None = None, mask: np.ndarray | None = None
                     ) -> np.ndarray:
    """Force-chain orientation index a in [-1, 1] per pixel, from the intensity texture.

    .. math:: a = \\frac{\\langle g_r^2\\rangle - \\langle g_\\theta^2\\rangle}
                        {\\langle g_r^2\\rangle + \\langle g_\\theta^2\\rangle}

    computed on the relative fluctuation :func:`normalised_texture` (so the overall radial
    decay of the intensity and the pack's edges do not count). Bright chains vary across, not
    along, themselves: a > 0 means the texture varies along the radius, i.e. the chains run
    circumferentially (the paper's positive delta sigma'); a < 0 means radial chains
    (negative). |a| near 0: no preferred direction (the sign is then unreliable).

    Args:
        image: darkfield intensity (rows, cols) [counts].
        centre_px: injection centre (x_px, y_px).
        gradient_sigma_px: scale of the gradient [px], about 0.3 d: it keeps the isotropic
            texture of the disks themselves (which holds a near 0 where there are no chains);
            much larger scales wash it out and leave only faint lattice and edge artefacts,
            whose direction is arbitrary.
        integration_sigma_px: averaging window [px], one to a few particle diameters.
        normalise_sigma_px: window of the local mean [px] (default 1.5 x integration / 2).
        mask: the pack's pixels, e.g. :func:`pack_mask` of the particle positions (default:
            where the smoothed intensity exceeds 5 % of its maximum, which lets the dark port
            and wall into the window and biases a towards +1 near them: give a mask).
    """
    norm = 0.75 * integration_sigma_px if normalise_sigma_px is None else normalise_sigma_px
    if mask is None:
        sm = ndimage.gaussian_filter(np.asarray(image, float), norm)
        mask = sm > 0.05 * max(float(sm.max()), 1e-300)
    mask = np.asarray(mask, bool)
    tex = normalised_texture(image, sigma_px=norm, mask=mask)
    # gradients within 2 sigma of the mask's edge see the edge, not the chains: leave them out
    inner = ndimage.distance_transform_edt(mask) > 2.0 * gradient_sigma_px
    m = inner.astype(float)
    Jr, Jt = polar_structure_tensor(tex, centre_px=centre_px,
                                    gradient_sigma_px=gradient_sigma_px,
                                    integration_sigma_px=integration_sigma_px, weights=m)
    tot = Jr + Jt
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where((tot > 0) & mask, (Jr - Jt) / np.where(tot > 0, tot, 1.0), 0.0)


def chain_sign(anisotropy, *, threshold: float = 0.0) -> np.ndarray:
    """+1 where a > threshold (circumferential chains), -1 where a < -threshold, else 0."""
    a = np.asarray(anisotropy, float)
    return np.where(a > threshold, 1.0, np.where(a < -threshold, -1.0, 0.0))


def particle_chain_anisotropy(image: np.ndarray, positions: pd.DataFrame, *,
                              centre_px: tuple[float, float], particle_diameter_px: float,
                              integration_diameters: float = 2.0) -> np.ndarray:
    """:func:`chain_anisotropy` of one frame sampled at its particles' centres.

    Args:
        image: darkfield blue intensity (rows, cols) [counts].
        positions: the frame's particles: ``x_px``, ``y_px`` [px] (also build the pack mask).
        centre_px: injection centre. particle_diameter_px: d [px].
        integration_diameters: averaging window in diameters (gradient scale 0.3 d).

    Returns:
        a per row of ``positions``.
    """
    x, y = positions["x_px"].to_numpy(float), positions["y_px"].to_numpy(float)
    mask = pack_mask(np.shape(image), x, y, particle_diameter_px=particle_diameter_px)
    a = chain_anisotropy(image, centre_px=centre_px,
                         gradient_sigma_px=max(0.3 * particle_diameter_px, 1.0),
                         integration_sigma_px=integration_diameters * particle_diameter_px,
                         mask=mask)
    r = np.clip(np.rint(y).astype(int), 0, a.shape[0] - 1)
    c = np.clip(np.rint(x).astype(int), 0, a.shape[1] - 1)
    return a[r, c]


def delta_sigma_field(image: np.ndarray, *, F_per_pa: float, sign="auto",
                      centre_px: tuple[float, float] | None = None,
                      particle_diameter_px: float | None = None,
                      integration_diameters: float = 2.0, background: np.ndarray | None = None,
                      mask: np.ndarray | None = None) -> np.ndarray:
    """Per-pixel delta sigma' [Pa] of a darkfield blue-channel field (Fig. 8a).

    Args:
        image: blue intensity (rows, cols) [counts].
        F_per_pa: F [counts/Pa].
        sign: ``"auto"`` (from :func:`chain_anisotropy`; needs ``centre_px`` and
            ``particle_diameter_px``), +1, -1 or a (rows, cols) array of signs.
        background: unloaded intensity subtracted first.
        mask: the pack's pixels for the sign (see :func:`chain_anisotropy`, :func:`pack_mask`).
    """
    img = np.asarray(image, float)
    if background is not None:
        img = img - background
    if isinstance(sign, str):
        if sign != "auto":
            msg = f"sign = {sign!r} is not valid; valid are 'auto', +1, -1 or an array."
            raise ValueError(msg)
        if centre_px is None or particle_diameter_px is None:
            msg = "sign = 'auto' needs centre_px and particle_diameter_px."
            raise ValueError(msg)
        sign = chain_sign(chain_anisotropy(
            img, centre_px=centre_px, gradient_sigma_px=max(0.3 * particle_diameter_px, 1.0),
            integration_sigma_px=integration_diameters * particle_diameter_px, mask=mask))
    return delta_sigma_from_intensity(img, F_per_pa=F_per_pa, sign=sign)


__all__ = [
    "Calibration", "calibrate_F", "calibrate_from_frames", "chain_anisotropy", "chain_sign",
    "normalised_texture", "pack_mask",
    "delta_sigma_field", "delta_sigma_from_intensity", "disk_stencil", "fit_F",
    "particle_chain_anisotropy", "particle_intensity", "polar_structure_tensor",
    "sample_disks", "theoretical_delta_sigma",
]
