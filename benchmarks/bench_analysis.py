"""Benchmark: the whole analysis (locate, link, strain, photoelastic) of full-size frames.

The paper's pack: ~2,200 disks of d = 2 mm in the 10.6 cm cell, drawn at 0.1 mm/px (frames of
1077 x 1077 px, d = 20 px), moved by the pressurised-cylinder field ramped over the frames,
with darkfield frames (F = 2e-3 counts/Pa, force-chain texture). Never run as a test.

Prints the time spent drawing the synthetic frames separately from the analysis, wall and CPU
time of each stage (the machine may be shared: CPU time is the fairer figure), and the errors
against the known truth. Targets (issue 8): one frame <= 0.5 s end to end; 100 frames <= 60 s
on 2 cores (``--workers 2``).

    python benchmarks/bench_analysis.py [--frames 100] [--workers 2] [--appearance lens]
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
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
from photoporo.experiment.radial import radial_bin_edges
from photoporo.experiment.stress_tables import photoelastic_tables


def _cpu() -> float:
    """CPU time of this process, all threads [s]."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


class Stage:
    """Wall and CPU time of a block."""

    def __init__(self, name, table):
        self.name, self.table = name, table

    def __enter__(self):
        self.w, self.c = time.perf_counter(), _cpu()
        return self

    def __exit__(self, *exc):
        self.table.append((self.name, time.perf_counter() - self.w, _cpu() - self.c))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--pixel-size-m", type=float, default=1e-4)
    ap.add_argument("--pressure-pa", type=float, default=10e3)
    ap.add_argument("--appearance", default=None, choices=(None, *synthetic.APPEARANCES))
    ap.add_argument("--detector", default="auto")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    d, R, px = 2e-3, 0.053, a.pixel_size_m
    field = synthetic.CylinderField(P_pa=a.pressure_pa, r0_m=4e-3, R_m=R, K_pa=200e3, nu=0.4)
    t0 = time.perf_counter()
    exp = synthetic.synthetic_experiment(field, amplitudes=np.linspace(0, 1, a.frames),
                                         pixel_size_m=px, cell_radius_m=R, colour=False,
                                         F_per_pa=2e-3, appearance=a.appearance,
                                         rng=np.random.default_rng(a.seed))
    t_draw = time.perf_counter() - t0
    stages: list = []
    info: dict = {}
    with Stage("locate", stages):
        feats = locate_particles(exp.brightfield, particle_diameter_m=d, pixel_size_m=px,
                                 invert=a.appearance == "dark", detector=a.detector,
                                 workers=a.workers, info=info)
    with Stage("link", stages):
        tracks = link_particles(feats, particle_diameter_px=d / px, memory=1)
    with Stage("strain", stages):
        disp = displacements(tracks, centre_px=exp.centre_px, pixel_size_m=px,
                             frame_rate_hz=exp.frame_rate_hz)
        st = best_fit_strain(disp, particle_diameter_m=d)
    with Stage("photoelastic", stages):
        p = disp.merge(st, on=["particle", "frame"]).assign(d_m=d)
        photoelastic_tables(exp.darkfield, p, centre_px=exp.centre_px, pixel_size_m=px,
                            frame_rate_hz=exp.frame_rate_hz, particle_diameter_px=d / px,
                            channel="blue", radius_fraction=0.7, F_per_pa=2e-3, sign="auto",
                            background_frame=None,
                            bin_edges_m=radial_bin_edges(r_max_m=R, bin_width_m=2 * d),
                            workers=a.workers)

    truth = exp.truth
    n_true = int((truth["frame"] == 0).sum())
    last_f = a.frames - 1
    t_last = truth[truth["frame"] == last_f].reset_index(drop=True)
    last = disp[disp["frame"] == last_f].merge(st, on=["particle", "frame"])
    _, idx = cKDTree(t_last[["X_m", "Y_m"]].to_numpy()).query(last[["X_m", "Y_m"]].to_numpy())
    tt = t_last.iloc[idx]
    dist, _ = cKDTree(truth[truth["frame"] == 0][["x_px", "y_px"]].to_numpy()).query(
        feats[feats["frame"] == 0][["x_px", "y_px"]].to_numpy())
    r = np.hypot(tt["X_m"], tt["Y_m"]).to_numpy()
    full = (r > 4e-3 + 3 * d) & (r < R - 3 * d)
    err_ur = (last["u_r_m"].to_numpy() - tt["u_r_m"].to_numpy()) / px
    kk = last["eps_kk"].to_numpy()[full]
    kk_true = tt["eps_kk"].to_numpy()[full]
    whole = int(tracks.groupby("particle").size().eq(a.frames).sum())

    print(f"photoporo analysis benchmark ({platform.machine()}, {os.cpu_count()} cpus, "
          f"python {platform.python_version()}); detector {info.get('detector')}, "
          f"workers {a.workers}")
    print(f"{a.frames} frames of {exp.brightfield.shape[2]}x{exp.brightfield.shape[1]} px, "
          f"{n_true} particles, d = {d / px:.0f} px; drawing the frames took {t_draw:.1f} s "
          "(not counted below)")
    print(f"{'stage':<14}{'wall s':>9}{'cpu s':>9}{'wall/frame':>12}{'cpu/frame':>11}")
    tw = tc = 0.0
    for name, w, c in stages:
        tw, tc = tw + w, tc + c
        print(f"{name:<14}{w:>9.2f}{c:>9.2f}{w / a.frames:>12.3f}{c / a.frames:>11.3f}")
    print(f"{'analysis':<14}{tw:>9.2f}{tc:>9.2f}{tw / a.frames:>12.3f}{tc / a.frames:>11.3f}")
    print(f"tracks through all frames: {whole} of {n_true}; location error (frame 0): median "
          f"{np.median(dist):.3f} px, rms {np.sqrt(np.mean(dist**2)):.3f} px")
    rel = (100 * (np.median(kk) / np.median(kk_true) - 1) if np.median(kk_true) != 0
           else float("nan"))
    print(f"u_r error (last frame): rms {np.sqrt(np.mean(err_ur**2)):.3f} px; eps_kk (full "
          f"neighbourhoods): median {np.median(kk):.4e} vs true {np.median(kk_true):.4e} "
          f"({rel:+.2f} %)")


if __name__ == "__main__":
    main()
