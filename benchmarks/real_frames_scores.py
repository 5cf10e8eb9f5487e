"""Scores of the detection on every shared real photograph (issue 19's targets), as a table.

Reads ``<repo>/../shared/data/real-photoelastic`` (another lab's light-field RGB photographs
and its PeGS-derived ``imfindcircles`` answers; see its SOURCE.md; never copied into the
repository). Every frame is run blind, as a new user would: the nominal diameter(s) only
(2 x the median reference radius of each size class), ``channel="auto"``, ``detector="auto"``,
every other setting at its default. Columns:

- ``found``: fraction of the reference disks with a detection within d/4 (target >= 95 %),
  d the nominal diameter of the reference disk's size class;
- ``false``: fraction of the detections with no reference disk within d/4 (<= 3 %); on
  static_IMG_0765, whose reference labels only part of the disks in view (also inside its
  hull), only the detections that conflict with it (a circle whose centre is closer than
  0.75 (r + r_ref) to a reference disk it does not match);
- ``err/d``: median centre error / d of the disks found (<= 0.03);
- ``class``: size classes right, by the radius the rim fit measures (>= 95 %; bidisperse
  frames only);
- ``g2 rho``: Spearman rank correlation of ``G2_pegs`` at our detections (each disk's own
  measured radius, capped by its class's) with the reference g2 (>= 0.9; frames with >= 3
  disks with g2), the force image processed as that reference's was where it is known
  (``real_frames.REFERENCE_PEGS``), else PeGS's;
- ``cpu s``: CPU time of the locate call (one core), and the detector and channel chosen.

The video_trial frames other than 181 have no reference (the pack rearranges): their row
gives the count only. The reference is that pipeline's answer, not ground truth
(tests/experiment/real_frames.py drops the circles SOURCE.md and the photo show are not disks,
and merges static_IMG_0765's duplicate pairs).

    python benchmarks/real_frames_scores.py [--frames NAME ...] [--no-video]
"""

from __future__ import annotations

import argparse
import resource
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "experiment"))

from real_frames import (  # noqa: E402
    FRAMES,
    REFERENCE_PEGS,
    ROOT,
    nominal_diameters_px,
    read_truth,
    score,
)

PX = 1e-4  # any pixel size: the diameters are given in px through it [m/px]
PARTIAL_REFERENCE = ("static_IMG_0765",)


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def run_one(image: np.ndarray, ds_px: list[float]):
    """Blind detection on one frame: (features, info, cpu s)."""
    from photoporo.experiment import locate_particles

    info: dict = {}
    c0 = _cpu()
    f = locate_particles(image[None], particle_diameter_m=[d * PX for d in ds_px],
                         pixel_size_m=PX, channel="auto", info=info)
    return f, info, _cpu() - c0


def row(name: str, image: np.ndarray, t, ds_px) -> dict:
    f, info, cpu = run_one(image, ds_px)
    out = {"frame": name, "size": f"{image.shape[1]}x{image.shape[0]}",
           "d_px": "/".join(f"{d:.0f}" for d in ds_px), "n_ref": len(t) if t is not None else "",
           "n_det": len(f), "detector": info.get("detector", ""),
           "channel": info.get("channel", ""), "cpu_s": cpu}
    if t is None:
        return out
    s = score(f["x_px"], f["y_px"], t, r_px=f["r_px"] if "r_px" in f else None,
              partial=name in PARTIAL_REFERENCE)
    out.update(found=s["found"], false=s["false"], err_d=s["median_error_d"])
    if len(ds_px) > 1 and s["ok"].any():
        pred = f["size_class"].to_numpy()[s["idx"]][s["ok"]]
        out["class"] = float(np.mean(pred == (t["color"] == "r").to_numpy()[s["ok"]]))
    if "g2" in t and (t["g2"] > 0).sum() >= 3 and s["ok"].any():  # static_IMG_0765's are 0
        out["g2_rho"] = g2_rank(image, f, t, s, ds_px, name.strip())
    return out


def g2_rank(image, f, t, s, ds_px, name) -> float:
    """Spearman rank correlation of G2_pegs at the detections with the reference g2."""
    from scipy.stats import spearmanr

    from photoporo.experiment.photoelastic import particle_intensity
    from photoporo.experiment.photoelastic.pegs import PegsSettings

    f = f.assign(particle=np.arange(len(f)))
    res = particle_intensity(image[None], f, particle_diameter_m=ds_px[0] * PX, pixel_size_m=PX,
                             channel="green", pegs=PegsSettings(**REFERENCE_PEGS.get(name, {})))
    g = res["G2_pegs"].to_numpy()[s["idx"]][s["ok"]]
    ref = t["g2"].to_numpy()[s["ok"]]
    fin = np.isfinite(g) & np.isfinite(ref)
    return float(spearmanr(g[fin], ref[fin]).statistic)


def main(argv=None) -> int:
    import imageio.v3 as iio

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", nargs="*", default=None, help="folders to score (default all)")
    p.add_argument("--no-video", action="store_true",
                   help="skip the 19 video_trial frames without a reference")
    a = p.parse_args(argv)
    if not ROOT.is_dir():
        print(f"real photographs not available: {ROOT} is absent")
        return 0
    names = a.frames or list(FRAMES)
    rows = []
    head = (f"{'frame':<24}{'size':>10}{'d px':>9}{'ref':>5}{'det':>5}{'found':>7}"
            f"{'false':>7}{'err/d':>7}{'class':>7}{'g2 rho':>7}{'cpu s':>7}  detector/channel")
    print(head)
    print("-" * len(head))

    def show(r):
        def pct(k):
            return f"{100 * r[k]:6.1f}%" if k in r else f"{'':>7}"
        err = f"{r['err_d']:7.4f}" if "err_d" in r else f"{'':>7}"
        rho = f"{r['g2_rho']:7.3f}" if "g2_rho" in r else f"{'':>7}"
        print(f"{r['frame']:<24}{r['size']:>10}{r['d_px']:>9}{r['n_ref']!s:>5}{r['n_det']:>5}"
              f"{pct('found')}{pct('false')}{err}{pct('class')}{rho}{r['cpu_s']:7.2f}  "
              f"{r['detector']}/{r['channel']}", flush=True)

    for name in names:
        t = read_truth(name)
        ds = nominal_diameters_px(t)
        r = row(name, np.asarray(iio.imread(ROOT / name / FRAMES[name])), t, ds)
        rows.append(r)
        show(r)
        if name == "video_trial" and not a.no_video:
            for path in sorted((ROOT / name).glob("frame_*.jpg")):
                if path.name == FRAMES[name]:
                    continue
                r = row(f"  {path.stem}", np.asarray(iio.imread(path)), None, ds)
                rows.append(r)
                show(r)
    scored = [r for r in rows if "found" in r]
    if scored:
        print("-" * len(head))
        print(f"least found {min(r['found'] for r in scored):.1%}, most false "
              f"{max(r['false'] for r in scored):.1%}, largest median error "
              f"{max(r['err_d'] for r in scored):.4f} d, least class right "
              f"{min((r['class'] for r in scored if 'class' in r), default=float('nan')):.2%}, "
              f"least g2 rho "
              f"{min((r['g2_rho'] for r in scored if 'g2_rho' in r), default=float('nan')):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
