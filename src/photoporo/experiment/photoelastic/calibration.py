"""Calibration of F in I = F |delta sigma'| against the pressurised cylinder (the paper's appendix,
Fig. 7): the theory, the weighted fit with its confidence interval, fits from profiles or frames."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import stats

from ...exact import pressurised_cylinder
from ...progress import progress_bar
from ..frames import FrameSequence, select_channel
from ..radial import annulus_mean, pixel_radii_m, radial_average_image, radial_bin_edges
from .intensity import squared_gradient

MEASURES = ("intensity", "G2")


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
                          confidence: float = 0.95, measure: str = "intensity",
                          quiet: bool = True) -> Calibration:
    """:func:`calibrate_F` from darkfield calibration frames (per-pixel radial averages).

    Args:
        frames: darkfield frames; ``table["frame"]`` indexes into them.
        table: ``frame``, ``P_inj_pa`` [Pa], ``r_inner_m`` [m].
        centre_px: centre (x_px, y_px) [px]. pixel_size_m: [m/px].
        R_m, K_pa, nu: the pack (outer radius [m], drained bulk modulus [Pa], Poisson ratio).
        bin_width_m: radial bin width [m].
        background: optional unloaded-pack intensity (rows, cols), subtracted.
        measure: ``"intensity"`` (I = F |delta sigma'|, F in counts/Pa) or ``"G2"`` (the
            squared gradient of :func:`~.intensity.squared_gradient`, G2 = F_G |delta sigma'|,
            F_G in counts^2/px^2/Pa; linear in the stress only below the first fringe, as in
            Howell, Behringer & Veje 1999: check the profiles' residuals).

    F from per-pixel averages includes the dark gaps between the disks: use it with per-pixel
    fields (as the paper's Fig. 8); per-particle disk means need an F calibrated the same way.
    """
    if measure not in MEASURES:
        msg = f"measure = {measure!r} is not valid; valid are {', '.join(MEASURES)}."
        raise ValueError(msg)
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
            if measure == "G2":
                img = squared_gradient(img)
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
