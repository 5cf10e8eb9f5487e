"""Benchmark: the whole analysis (locate, link, strain, photoelastic) of full-size frames.

The paper's pack: ~2,200 disks of d = 2 mm in the 10.6 cm cell, drawn at 0.1 mm/px (frames of
1077 x 1077 px, d = 20 px), moved by the pressurised-cylinder field ramped over the frames,
with darkfield frames (F = 2e-3 counts/Pa, force-chain texture). Never run as a test.

Three runs in one process, each timed per stage (wall and CPU time; the machine may be shared:
CPU time of the process, all threads, is the fairer figure):

1. frame 0 alone, cold: the first frame a user pays for (numba cache loads, the detector
   choice on the first frame, template learning);
2. all ``--frames`` frames (``--workers`` frames located and processed in parallel);
3. frame 0 alone again, warm; "per later frame" = (run 2 - run 3) / (frames - 1).

The imports and the drawing of the synthetic frames are timed separately and not counted.
Targets (issue 8): one frame <= 0.5 s end to end; 100 frames <= 60 s on 2 cores
(``--workers 2``).

    python benchmarks/bench_analysis.py [--frames 100] [--workers 2] [--appearance lens]

``--sizes``: locating alone, one row per frame size and disk size (issue 19: cost per frame at
most linear in the pixels for any d; 3840 x 2160 at d = 170 px <= 3 s, 1077^2 at d = 20 px
<= 0.3 s, one core). Synthetic photographs (light-field fringes, JPEG 80) at each size, and
the shared real frames where ``../shared/data/real-photoelastic`` is present. Columns: the
one-off channel choice on the first frame (``channel="auto"``), the per-frame locate with the
channel fixed (CPU s, best of 3, after a warm-up), that per megapixel, the features on the
first frame (n) and, on the synthetic frames, the fraction of the disks drawn with a feature
within d/4 (hit) and of the features with no disk within d/4 (false).

    python benchmarks/bench_analysis.py --sizes
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import time

import numpy as np
from scipy.spatial import cKDTree

STAGES = ("locate", "link", "strain", "photoelastic")


def _cpu() -> float:
    """CPU time of this process, all threads [s]."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


class Stage:
    """Wall and CPU time of a block, stored as table[name] = (wall, cpu)."""

    def __init__(self, name, table):
        self.name, self.table = name, table

    def __enter__(self):
        self.w, self.c = time.perf_counter(), _cpu()
        return self

    def __exit__(self, *exc):
        self.table[self.name] = (time.perf_counter() - self.w, _cpu() - self.c)


def analyse(E, exp, n_frames, a, d, R, px):
    """The analysis of the first ``n_frames`` frames; (stage times, outputs)."""
    from photoporo.experiment.radial import radial_bin_edges
    from photoporo.experiment.stress_tables import photoelastic_tables

    times: dict = {}
    info: dict = {}
    bright, dark = exp.brightfield[:n_frames], exp.darkfield[:n_frames]
    with Stage("locate", times):
        feats = E.locate_particles(bright, particle_diameter_m=d, pixel_size_m=px,
                                   invert=a.appearance == "dark", detector=a.detector,
                                   workers=a.workers, info=info)
    with Stage("link", times):
        tracks = E.link_particles(feats, particle_diameter_px=d / px, memory=1)
    with Stage("strain", times):
        disp = E.displacements(tracks, centre_px=exp.centre_px, pixel_size_m=px,
                               frame_rate_hz=exp.frame_rate_hz)
        st = E.best_fit_strain(disp, particle_diameter_m=d)
    with Stage("photoelastic", times):
        p = disp.merge(st, on=["particle", "frame"]).assign(d_m=d)
        photoelastic_tables(dark, p, centre_px=exp.centre_px, pixel_size_m=px,
                            frame_rate_hz=exp.frame_rate_hz, particle_diameter_px=d / px,
                            channel="blue", radius_fraction=0.7, F_per_pa=2e-3, sign="auto",
                            background_frame=None,
                            bin_edges_m=radial_bin_edges(r_max_m=R, bin_width_m=2 * d),
                            workers=a.workers)
    return times, (info, feats, tracks, disp, st)


def _best_cpu(fn, repeat=3):
    fn()  # warm-up: imports, numba cache loads
    best = np.inf
    for _ in range(repeat):
        c0 = _cpu()
        fn()
        best = min(best, _cpu() - c0)
    return best


def bench_sizes() -> None:
    """One row per frame size and disk size: channel choice and per-frame locate (CPU s)."""
    from pathlib import Path

    import imageio.v3 as iio

    from photoporo.experiment import locate_particles, synthetic
    from photoporo.experiment.detection.locate import AUTO_RIM_MIN_PX, choose_channel
    from photoporo.experiment.detection.rim import RimSettings

    px = 1e-4
    rows = []
    for (h, w), d in (((1077, 1077), 20), ((1077, 1077), 40), ((1077, 1077), 80),
                      ((1080, 1920), 80), ((2160, 3840), 85), ((2160, 3840), 170)):
        rng = np.random.default_rng(0)
        n = int(0.6 * h * w / d**2)
        xy = np.c_[rng.uniform(d, w - d, 4 * n), rng.uniform(d, h - d, 4 * n)]
        keep = []
        for p in xy:  # random sequential packing, no overlaps
            if all(np.hypot(*(p - q)) >= 1.02 * d for q in keep):
                keep.append(p)
            if len(keep) >= n:
                break
        xy = np.array(keep)
        img = synthetic.render_photo(xy[:, 0], xy[:, 1], d, shape=(h, w), look="lightfield",
                                     rng=rng, jpeg=80)
        rows.append((f"synthetic {w}x{h}", d, img, xy))
    root = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "real-photoelastic"
    for name, file, d in (("video_trial", "frame_181.jpg", 172.0),
                          ("static_IMG_0765", "IMG_0765.jpg", 151.0)):
        if (root / name / file).is_file():
            rows.append((f"real {name}", d, np.asarray(iio.imread(root / name / file)), None))
    rows[-1:] = [(lab, (151.0, 190.0) if "static" in lab else d, im, t)
                 for lab, d, im, t in rows[-1:]]
    print(f"locate per frame, CPU s (one core; load average {os.getloadavg()[0]:.2f})")
    print(f"{'frame':<26}{'size':>10}{'d px':>8}{'detector':>9}{'channel':>8}{'choice s':>9}"
          f"{'frame 0 s':>10}{'later s':>9}{'s/Mpx':>7}{'n':>6}{'hit':>6}{'false':>6}")
    for label, d, img, truth in rows:
        ds = list(np.atleast_1d(d))
        c0 = _cpu()
        ch = (choose_channel(img, ds, RimSettings())[0] if min(ds) >= AUTO_RIM_MIN_PX
              else "gray")  # what channel="auto" does
        t_choice = _cpu() - c0
        cell = {}

        def run(n, img=img, ds=ds, ch=ch, cell=cell):
            cell["info"] = {}
            cell["f"] = locate_particles(np.repeat(img[None], n, axis=0),
                                         particle_diameter_m=[v * px for v in ds],
                                         pixel_size_m=px, channel=ch, info=cell["info"])

        t1 = _best_cpu(lambda run=run: run(1))
        t3 = _best_cpu(lambda run=run: run(3), repeat=1)
        later = (t3 - t1) / 2
        mpx = img.shape[0] * img.shape[1] / 1e6
        size = f"{img.shape[1]}x{img.shape[0]}"
        dd = "/".join(f"{v:.0f}" for v in ds)
        f0 = cell["f"][cell["f"]["frame"] == 0]
        hit = false = "-"  # synthetic rows: truth within d/4 of a feature, and the reverse
        if truth is not None:
            got = f0[["x_px", "y_px"]].to_numpy()
            hit = f"{np.mean(cKDTree(got).query(truth)[0] < min(ds) / 4):.2f}"
            false = f"{np.mean(cKDTree(truth).query(got)[0] >= min(ds) / 4):.2f}"
        print(f"{label:<26}{size:>10}{dd:>8}{cell['info']['detector']:>9}{ch:>8}"
              f"{t_choice:>9.2f}{t1:>10.2f}{later:>9.2f}{later / mpx:>7.3f}{len(f0):>6}"
              f"{hit:>6}{false:>6}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--pixel-size-m", type=float, default=1e-4)
    ap.add_argument("--pressure-pa", type=float, default=10e3)
    ap.add_argument("--appearance", default=None, choices=(None, "lens", "flat", "rim", "dark"))
    ap.add_argument("--detector", default="auto")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sizes", action="store_true",
                    help="locating alone: a row per frame size and disk size")
    a = ap.parse_args()
    if a.sizes:
        bench_sizes()
        return
    w0, c0 = time.perf_counter(), _cpu()
    import photoporo.experiment as E

    t_import = (time.perf_counter() - w0, _cpu() - c0)
    d, R, px = 2e-3, 0.053, a.pixel_size_m
    field = E.synthetic.CylinderField(P_pa=a.pressure_pa, r0_m=4e-3, R_m=R, K_pa=200e3,
                                      nu=0.4)
    w0 = time.perf_counter()
    exp = E.synthetic.synthetic_experiment(field, amplitudes=np.linspace(0, 1, a.frames),
                                           pixel_size_m=px, cell_radius_m=R, colour=False,
                                           F_per_pa=2e-3, appearance=a.appearance,
                                           rng=np.random.default_rng(a.seed))
    t_draw = time.perf_counter() - w0
    cold, _ = analyse(E, exp, 1, a, d, R, px)
    load0 = os.getloadavg()[0]
    run, (info, feats, tracks, disp, st) = analyse(E, exp, a.frames, a, d, R, px)
    load1 = os.getloadavg()[0]
    warm, _ = analyse(E, exp, 1, a, d, R, px)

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
          f"workers {a.workers}; load average {load0:.2f} before, {load1:.2f} after the "
          f"{a.frames}-frame run")
    print(f"{a.frames} frames of {exp.brightfield.shape[2]}x{exp.brightfield.shape[1]} px, "
          f"{n_true} particles, d = {d / px:.0f} px; not counted below: importing "
          f"photoporo.experiment {t_import[1]:.2f} s CPU ({t_import[0]:.2f} s wall), drawing "
          f"the frames {t_draw:.1f} s wall")
    n_later = max(a.frames - 1, 1)
    print(f"{'stage':<14}{'frame 0':>12}{'frame 0':>12}{'per later':>12}"
          f"{f'{a.frames} frames':>12}{f'{a.frames} frames':>12}")
    print(f"{'':<14}{'cold, cpu s':>12}{'warm, cpu s':>12}{'frame, cpu s':>12}{'wall s':>12}"
          f"{'cpu s':>12}")
    tot = np.zeros(5)
    for name in STAGES:
        row = np.array([cold[name][1], warm[name][1],
                        (run[name][1] - warm[name][1]) / n_later, run[name][0], run[name][1]])
        tot += row
        print(f"{name:<14}{row[0]:>12.3f}{row[1]:>12.3f}{row[2]:>12.3f}{row[3]:>12.2f}"
              f"{row[4]:>12.2f}")
    print(f"{'analysis':<14}{tot[0]:>12.3f}{tot[1]:>12.3f}{tot[2]:>12.3f}{tot[3]:>12.2f}"
          f"{tot[4]:>12.2f}")
    print(f"a cold {a.frames}-frame run (one process) ~ {tot[3] + tot[0] - tot[1]:.1f} s wall, "
          f"{tot[4] + tot[0] - tot[1]:.1f} s CPU (the run above plus the first frame's "
          "one-off cost, cold minus warm)")
    print(f"tracks through all frames: {whole} of {n_true}; location error (frame 0): median "
          f"{np.median(dist):.3f} px, rms {np.sqrt(np.mean(dist**2)):.3f} px")
    rel = (100 * (np.median(kk) / np.median(kk_true) - 1) if np.median(kk_true) != 0
           else float("nan"))
    print(f"u_r error (last frame): rms {np.sqrt(np.mean(err_ur**2)):.3f} px; eps_kk (full "
          f"neighbourhoods): median {np.median(kk):.4e} vs true {np.median(kk_true):.4e} "
          f"({rel:+.2f} %)")


if __name__ == "__main__":
    main()
