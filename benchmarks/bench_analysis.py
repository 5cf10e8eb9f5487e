"""Benchmark: locate + link + strain on the full-size synthetic sequence (never run as a test).

The paper's pack: ~2,300 disks of d = 2 mm in the 10.6 cm cell, drawn at 0.1 mm/px (frames of
1077 x 1077 px, d = 20 px), moved by the pressurised-cylinder field ramped over the frames.
Prints a table of the times and of the errors against the known truth.

    python benchmarks/bench_analysis.py [--frames 100] [--pixel-size-m 1e-4] [--seed 1]
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np
from scipy.spatial import cKDTree

from photoporo.experiment import (
    best_fit_strain,
    displacements,
    link_particles,
    locate_particles,
    synthetic,
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=100)
    ap.add_argument("--pixel-size-m", type=float, default=1e-4)
    ap.add_argument("--pressure-pa", type=float, default=10e3)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    d, R, px = 2e-3, 0.053, a.pixel_size_m
    field = synthetic.CylinderField(P_pa=a.pressure_pa, r0_m=4e-3, R_m=R, K_pa=200e3, nu=0.4)
    t0 = time.perf_counter()
    exp = synthetic.synthetic_experiment(field, amplitudes=np.linspace(0, 1, a.frames),
                                         pixel_size_m=px, cell_radius_m=R, colour=False,
                                         rng=np.random.default_rng(a.seed))
    t_gen = time.perf_counter() - t0
    t0 = time.perf_counter()
    feats = locate_particles(exp.brightfield, particle_diameter_m=d, pixel_size_m=px)
    t_loc = time.perf_counter() - t0
    t0 = time.perf_counter()
    tracks = link_particles(feats, search_range_px=0.4 * d / px)
    t_link = time.perf_counter() - t0
    disp = displacements(tracks, centre_px=exp.centre_px, pixel_size_m=px,
                         frame_rate_hz=exp.frame_rate_hz)
    t0 = time.perf_counter()
    st = best_fit_strain(disp, particle_diameter_m=d)
    t_strain = time.perf_counter() - t0

    # accuracy against the truth, matched on the reference positions
    truth = exp.truth
    t_last = truth[truth["frame"] == a.frames - 1].reset_index(drop=True)
    last = disp[disp["frame"] == a.frames - 1].merge(st, on=["particle", "frame"])
    _, idx = cKDTree(t_last[["X_m", "Y_m"]].to_numpy()).query(last[["X_m", "Y_m"]].to_numpy())
    tt = t_last.iloc[idx]
    f0 = feats[feats["frame"] == 0][["x_px", "y_px"]].to_numpy()
    t0_ = truth[truth["frame"] == 0][["x_px", "y_px"]].to_numpy()
    dist, _ = cKDTree(t0_).query(f0)
    r = np.hypot(tt["X_m"], tt["Y_m"]).to_numpy()
    full = (r > 4e-3 + 3 * d) & (r < R - 3 * d)
    err_ur = (last["u_r_m"].to_numpy() - tt["u_r_m"].to_numpy()) / px
    err_kk = last["eps_kk"].to_numpy() - tt["eps_kk"].to_numpy()
    n_tracks_full = int(tracks.groupby("particle").size().eq(a.frames).sum())

    print(f"photoporo experiment benchmark  ({platform.processor() or platform.machine()}, "
          f"python {platform.python_version()})")
    print(f"{'frames':>8} {'particles':>10} {'frame px':>10} {'render s':>9} {'locate s':>9} "
          f"{'link s':>8} {'strain s':>9}")
    print(f"{a.frames:>8} {len(truth[truth['frame'] == 0]):>10} "
          f"{exp.brightfield.shape[1]:>5}x{exp.brightfield.shape[2]:<4} {t_gen:>9.1f} "
          f"{t_loc:>9.1f} {t_link:>8.1f} {t_strain:>9.2f}")
    print(f"per frame: locate {1e3 * t_loc / a.frames:.0f} ms, link "
          f"{1e3 * t_link / a.frames:.0f} ms, strain {1e3 * t_strain / a.frames:.1f} ms")
    print(f"tracks over all frames: {n_tracks_full} of {len(t0_)}")
    print(f"location error (frame 0): rms {np.sqrt(np.mean(dist**2)):.3f} px, "
          f"max {dist.max():.3f} px")
    print(f"u_r error (last frame): rms {np.sqrt(np.mean(err_ur**2)):.3f} px, "
          f"max {np.abs(err_ur).max():.3f} px; max |u_r| {np.abs(tt['u_r_m']).max() / px:.1f} px")
    print(f"eps_kk error (last frame, full neighbourhoods): rms "
          f"{np.sqrt(np.nanmean(err_kk[full] ** 2)):.2e}, true eps_kk = "
          f"{tt['eps_kk'].iloc[0]:.2e}")


if __name__ == "__main__":
    main()
