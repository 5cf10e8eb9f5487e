"""Best-fit local strain of a particle's neighbourhood (Falk & Langer 1998; paper section 4.1).

For the reference particle 0 and its neighbours n within the sampling radius r_s (default 3 d)
in the reference frame, the paper minimises

.. math::
    D^2 = \\sum_n \\big(x_n - x_0 - (1+\\epsilon_{11})(X_n - X_0)
                 - \\epsilon_{12}(Y_n - Y_0)\\big)^2
        + \\big(y_n - y_0 - (1+\\epsilon_{22})(Y_n - Y_0) - \\epsilon_{21}(X_n - X_0)\\big)^2

over the four components of the local deformation gradient J = I + E. Writing dX_n, dx_n for the
reference and current positions relative to particle 0, the minimiser is

.. math:: J = \\Big(\\sum_n dx_n\\, dX_n^T\\Big)\\Big(\\sum_n dX_n\\, dX_n^T\\Big)^{-1}

(Falk & Langer's X Y^{-1}); the small strain is eps = (E + E^T)/2, eps_kk = eps_11 + eps_22, and
D^2_min is D^2 at the minimiser. Neighbour lists come from a KD-tree on the reference positions
(once), and the 2x2 normal equations of all particles of a frame are solved at once.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

STRAIN_COLUMNS = ("particle", "frame", "eps_xx", "eps_xy", "eps_yy", "eps_kk", "eps_rr",
                  "eps_tt", "rotation_rad", "D2_min_m2", "n_neighbours")


def fit_affine(dX: np.ndarray, dx: np.ndarray, weights: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """Batched least-squares deformation gradients.

    Args:
        dX: (..., k, 2) reference offsets of the k neighbours [m].
        dx: (..., k, 2) current offsets [m].
        weights: (..., k) 0/1 (or any non-negative) weights; None for all ones.

    Returns:
        J (..., 2, 2) minimising sum_n w_n |dx_n - J dX_n|^2 (NaN where the neighbours do not
        span the plane), and D2_min (...,) [m^2].
    """
    dX = np.asarray(dX, float)
    dx = np.asarray(dx, float)
    w = np.ones(dX.shape[:-1]) if weights is None else np.asarray(weights, float)
    B = np.einsum("...k,...ki,...kj->...ij", w, dX, dX)
    A = np.einsum("...k,...ki,...kj->...ij", w, dx, dX)
    det = B[..., 0, 0] * B[..., 1, 1] - B[..., 0, 1] * B[..., 1, 0]
    scale = (B[..., 0, 0] + B[..., 1, 1]) ** 2
    ok = det > 1e-12 * scale
    det_safe = np.where(ok, det, 1.0)
    Binv = np.empty_like(B)
    Binv[..., 0, 0] = B[..., 1, 1] / det_safe
    Binv[..., 1, 1] = B[..., 0, 0] / det_safe
    Binv[..., 0, 1] = -B[..., 0, 1] / det_safe
    Binv[..., 1, 0] = -B[..., 1, 0] / det_safe
    J = A @ Binv
    J[~ok] = np.nan
    res = dx - np.einsum("...ij,...kj->...ki", J, dX)
    D2 = np.einsum("...k,...ki,...ki->...", w, np.nan_to_num(res), np.nan_to_num(res))
    D2 = np.where(ok, D2, np.nan)
    return J, D2


def best_fit_strain(disp: pd.DataFrame, *, particle_diameter_m: float | None = None,
                    sampling_radius_m: float | None = None, min_neighbours: int = 3
                    ) -> pd.DataFrame:
    """Best-fit local strain of every particle in every frame (Falk & Langer; r_s = 3 d).

    Args:
        disp: ``particle``, ``frame``, ``x_m``, ``y_m`` [m] and ``X_m``, ``Y_m`` [m] (reference
            positions, about the injection centre), as :func:`displacements` returns.
        particle_diameter_m: d [m]; the sampling radius defaults to 3 d (the paper's).
        sampling_radius_m: r_s [m], overrides 3 d.
        min_neighbours: fewest neighbours present in a frame for a fit (>= 2; default 3).

    Returns:
        One row per (particle, frame) of ``disp``: ``particle``, ``frame``, ``eps_xx``,
        ``eps_xy``, ``eps_yy``, ``eps_kk`` [-] (symmetric small strain and its trace),
        ``eps_rr``, ``eps_tt`` [-] (radial and hoop components, about the centre at the
        particle's reference position), ``rotation_rad`` (local rotation (E_21 - E_12)/2),
        ``D2_min_m2`` [m^2] (the residual D^2 at the minimum) and ``n_neighbours``. NaN where
        fewer than ``min_neighbours`` neighbours are present or they are collinear.
    """
    if sampling_radius_m is None:
        if particle_diameter_m is None:
            msg = "sampling_radius_m = None and particle_diameter_m = None; give one of them."
            raise ValueError(msg)
        sampling_radius_m = 3.0 * float(particle_diameter_m)
    r_s = float(sampling_radius_m)
    if not np.isfinite(r_s) or r_s <= 0:
        msg = f"sampling_radius_m = {sampling_radius_m!r} m is out of range; valid is (0, inf) m."
        raise ValueError(msg)
    if int(min_neighbours) < 2:
        msg = f"min_neighbours = {min_neighbours!r} is out of range; valid is >= 2."
        raise ValueError(msg)
    missing = [c for c in ("particle", "frame", "x_m", "y_m", "X_m", "Y_m")
               if c not in disp.columns]
    if missing:
        msg = f"disp lacks column(s) {', '.join(missing)}; pass the output of displacements()."
        raise ValueError(msg)
    if disp.empty:
        return pd.DataFrame({c: [] for c in STRAIN_COLUMNS})

    pcode, pids = pd.factorize(disp["particle"], sort=True)
    fcode, fids = pd.factorize(disp["frame"], sort=True)
    n_p, n_f = len(pids), len(fids)
    ref = np.full((n_p, 2), np.nan)
    ref[pcode] = disp[["X_m", "Y_m"]].to_numpy(float)
    pos = np.full((n_f, n_p, 2), np.nan)
    pos[fcode, pcode] = disp[["x_m", "y_m"]].to_numpy(float)

    tree = cKDTree(ref)
    counts = tree.query_ball_point(ref, r_s, return_length=True)
    k = int(counts.max())  # includes the particle itself
    _, idx = tree.query(ref, k=max(k, 2), distance_upper_bound=r_s)
    idx = idx[:, 1:]  # drop self (distance 0, first)
    valid = idx < n_p
    idx = np.where(valid, idx, 0)
    dX = ref[idx] - ref[:, None, :]
    dX[~valid] = 0.0

    th = np.arctan2(ref[:, 1], ref[:, 0])
    c, s = np.cos(th), np.sin(th)
    out = np.full((n_f, n_p, 8), np.nan)
    for f in range(n_f):
        p = pos[f]
        dx = p[idx] - p[:, None, :]
        w = valid & np.isfinite(dx).all(axis=-1) & np.isfinite(p).all(axis=-1)[:, None]
        dx = np.where(w[..., None], dx, 0.0)
        J, D2 = fit_affine(dX, dx, w)
        n = w.sum(axis=1)
        exx = J[:, 0, 0] - 1.0
        eyy = J[:, 1, 1] - 1.0
        exy = 0.5 * (J[:, 0, 1] + J[:, 1, 0])
        rot = 0.5 * (J[:, 1, 0] - J[:, 0, 1])
        err = exx * c**2 + 2 * exy * s * c + eyy * s**2
        ett = exx * s**2 - 2 * exy * s * c + eyy * c**2
        res = np.stack([exx, exy, eyy, exx + eyy, err, ett, rot, D2], axis=-1)
        res[(n < int(min_neighbours)) | ~np.isfinite(p).all(axis=-1)] = np.nan
        out[f] = res
    vals = out[fcode, pcode]
    nn = np.zeros((n_f, n_p), int)
    for f in range(n_f):  # neighbour counts (cheap, kept out of the float block)
        p = pos[f]
        nn[f] = (valid & np.isfinite(p[idx]).all(axis=-1)).sum(axis=1)
    result = pd.DataFrame(vals, columns=list(STRAIN_COLUMNS[2:10]))
    result.insert(0, "frame", disp["frame"].to_numpy())
    result.insert(0, "particle", disp["particle"].to_numpy())
    result["n_neighbours"] = nn[fcode, pcode]
    return result
