"""Locating particles in brightfield frames: the detectors, their automatic choice, size classes.

Detectors (``detector=``):

``"template"``
    :mod:`photoporo.experiment.detection.detect`: a template matched to the particles' own measured
    radial profile, refined by least squares against a model of the whole frame. Works for
    any radially symmetric look (lens spot, flat disk, dark rim, dark particle with
    ``invert``) and several size classes.
    Template features with a symmetry score below ``MIN_SYMMETRY`` = 0.3 are dropped (true
    disks score 0.9-1.0 on clean frames; pores between disks and gaps score near 0).
``"trackpy"``
    ``trackpy.locate`` with a mask of 0.65 d: good for a bright spot that decays inside the
    disk (the paper's backlit spheres), wrong for evenly lit disks (features land on rims).
``"rim"``
    :mod:`photoporo.experiment.detection.rim`: circular Hough transform on a Canny edge map
    (PeGS's ``imfindcircles`` route), refined on rays to sub-pixel: sees the rim whatever the
    interior looks like (fringes, scratches, JPEG, dark interiors). Keep/reject thresholds in
    :class:`~photoporo.experiment.detection.rim.RimSettings` (``rim=``).
``"auto"`` (default)
    every detector on the first frame, keeping the one with the highest quality score
    Q = f_rim x (1 - f_close) x min(1, n / (0.9 n_max)), where f_rim is the fraction of
    features whose circle about them (of a radius within the class's range) is supported by
    the image's rims
    (:func:`~photoporo.experiment.detection.rim.rim_support` >= ``min_rim_support``: a feature
    on a rim, in a gap or on a fringe is not), f_close the fraction closer than 0.7 d to
    another feature, n the detector's count and n_max the largest count (detectors differ by a
    few % in how they treat disks cut by the frame: the count only penalises one that misses
    more than 10 %). Another detector is
    taken over the template only if its Q exceeds the template's by more than 0.02 (the
    template detector also follows a change of look along the sequence). The template of the
    opposite polarity (``not invert``) is one of the detectors tried: on light-field photos
    of small disks (green disks with dark outlines on a bright background, d = 20 px) the
    template of the given polarity matches the bright background between the disks (0 of
    1310 disks found, every feature in a gap, rim support 0.001), the other finds all
    (rim support 1.0, median error 0.01 px). The polarity used is ``info["invert"]``.

The rim detector takes part from d = ``AUTO_RIM_MIN_PX`` = 40 px on: below, a rim spans too
few pixels for the ray fit (measured on synthetic packs of 12-20 px disks: median errors
0.15-0.28 px against the template's 0.02-0.04 px, and circles in the gaps between three or four
small disks pass the support test). From d = ``AUTO_RIM_ONLY_PX`` = 64 px on, ``"auto"`` is the
rim detector alone: the template's and trackpy's cost per frame grows with d (44.5 s for a
3840 x 2160 frame at d = 170 px, against under 3 s for the rim detector, whose cost is
independent of d), and at such sizes a rim spans
hundreds of pixels, so the ray fit is as precise as the template's (see docs/experiment.md).

No feature is dropped for an asymmetric interior: ``symmetry`` (centrosymmetry of the disk about
the feature) is reported as a diagnostic only (real disks have scratches, JPEG blocks and
asymmetric fringes; a filter on it threw most real disks away). Template features closer than
(1 - ``max_overlap``) d to a stronger one are dropped (disks do not interpenetrate).

``channel="auto"``: a greyscale frame is its own channel; of a colour frame, the channel (gray,
red, green, blue) on which the rim detector's kept disks have the largest total rim support on
the first frame, downsampled as the Hough stage does (the channel that shows the rims best,
measured); "gray" where the rim detector takes no part (d < ``AUTO_RIM_MIN_PX``).
"""

from __future__ import annotations

import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from ...parameters import check_positive as _check_positive
from ...progress import progress_bar
from ..frames import CHANNELS, FrameSequence, select_channel
from ..trackpy_import import trackpy_module
from .detect import detect_template, detect_with_profiles
from .refine import symmetry_score
from .rim import RimSettings, detect_rims, rim_support

DETECTORS = ("auto", "template", "trackpy", "rim")
AUTO_RIM_MIN_PX = 40.0  # from this d on, "auto" tries the rim detector [px]
AUTO_RIM_ONLY_PX = 64.0  # from this d on, "auto" runs the rim detector only [px]
FLIPPED = "template (inverted)"  # the template of the opposite polarity, tried by "auto"
FEATURE_COLUMNS = ("frame", "x_px", "y_px", "d_m", "size_class", "symmetry", "rim_support",
                   "r_px", "mass", "size_px", "ecc", "signal", "score")


def parse_diameters(value) -> list[float]:
    """One diameter or a comma-separated list / sequence of size classes [m], each > 0."""
    if isinstance(value, str):
        parts = [v.strip() for v in value.split(",") if v.strip()]
        out = []
        for v in parts:
            try:
                out.append(float(v))
            except ValueError:
                msg = (f"particle_diameter_m = {value!r} is not valid; give a number or a "
                       "comma-separated list of positive numbers [m].")
                raise ValueError(msg) from None
    else:
        out = [float(v) for v in np.atleast_1d(value)]
    if not out or not all(np.isfinite(v) and v > 0 for v in out):
        msg = (f"particle_diameter_m = {value!r} is out of range; every size must be in "
               "(0, inf) m.")
        raise ValueError(msg)
    return sorted(out)


def feature_diameter_px(particle_diameter_px: float) -> int:
    """trackpy's mask diameter: the largest odd integer <= 0.65 d (at least 3) [px]."""
    n = int(np.floor(0.65 * particle_diameter_px))
    if n % 2 == 0:
        n -= 1
    return max(n, 3)


def _locate_trackpy(img, d_px, *, invert, minmass, diameter_px, separation_px, percentile,
                    engine="auto"):
    """trackpy.locate; ``engine="python"`` gives the same features as the numba engine
    without its compilation (about 1 s per process, trackpy does not cache it): used for
    the one frame the automatic choice tries."""
    tp = trackpy_module()
    diameter = feature_diameter_px(d_px) if diameter_px is None else int(diameter_px)
    if diameter < 3 or diameter % 2 == 0:
        msg = f"diameter_px = {diameter_px!r} is not valid; give an odd integer >= 3."
        raise ValueError(msg)
    sep = 0.8 * d_px if separation_px is None else float(separation_px)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="trackpy")
        f = tp.locate(img, diameter, minmass=minmass, separation=sep, invert=invert,
                      percentile=percentile, engine=engine)
    f = f.rename(columns={"x": "x_px", "y": "y_px", "size": "size_px"})
    f["size_class"] = 0
    return f.reset_index(drop=True)


def _locate_template(img, ds_px, *, invert, profiles):
    res = (detect_template(img, ds_px, invert=invert) if profiles is None
           else detect_with_profiles(img, ds_px, profiles, invert=invert))
    f = pd.DataFrame({"x_px": res["x_px"], "y_px": res["y_px"],
                      "size_class": res["size_class"], "score": res["score"]})
    return f, res["profiles"]


def _locate_rim(img, ds_px, rim):
    res = detect_rims(img, ds_px, settings=rim)
    return pd.DataFrame({"x_px": res["x_px"], "y_px": res["y_px"],
                         "size_class": res["size_class"], "r_px": res["r_px"],
                         "rim_support": res["support"]})


def _drop_overlaps(f: pd.DataFrame, ds_px, max_overlap: float) -> pd.DataFrame:
    """Of features closer than (1 - max_overlap) (d_i + d_j)/2, keep the higher ``score``."""
    if len(f) < 2:
        return f
    xy = f[["x_px", "y_px"]].to_numpy(float)
    d = np.asarray(ds_px, float)[f["size_class"].to_numpy(int)]
    order = np.argsort(-f["score"].to_numpy(float), kind="stable")
    tree = cKDTree(xy)
    keep = np.ones(len(f), bool)
    for i in order:
        if not keep[i]:
            continue
        for j in tree.query_ball_point(xy[i], (1 - max_overlap) * float(d.max())):
            if j != i and keep[j] and np.hypot(*(xy[i] - xy[j])) < (1 - max_overlap) * 0.5 * (
                    d[i] + d[j]):
                keep[j] = False
    return f[keep].reset_index(drop=True)


def choose_channel(frame: np.ndarray, ds_px, rim: RimSettings) -> tuple[str, dict]:
    """The channel that shows the rims best (module docstring) and the total support of each."""
    if np.asarray(frame).ndim == 2:
        return "gray", {}
    from .rim import downsample

    s = max(1, int(np.floor(min(ds_px) / rim.downsample_d_px)))  # as the Hough stage does
    total = {}
    for ch in CHANNELS:
        res = detect_rims(downsample(select_channel(frame, ch), s),
                          [d / s for d in ds_px], settings=rim)
        total[ch] = float(np.sum(res["support"]))
    return max(total, key=lambda k: (total[k], -CHANNELS.index(k))), total


def quality_score(img, f: pd.DataFrame, ds_px, rim: RimSettings | None = None, *,
                  with_symmetry: bool = True) -> tuple[float, float, int, float]:
    """(f_rim, f_close, n, f_sym) of a detector's features on a frame (module docstring);
    f_sym (a diagnostic) is NaN without ``with_symmetry``. Stores the features' rim support
    in their ``rim_support`` column where it is not there (the rim detector's own)."""
    rim = RimSettings() if rim is None else rim
    ds = np.atleast_1d(np.asarray(ds_px, float))
    if len(f) == 0:
        return 0.0, 1.0, 0, 0.0
    cls = f["size_class"].to_numpy(int) if "size_class" in f else np.zeros(len(f), int)
    if "rim_support" not in f.columns:
        f["rim_support"] = rim_support(img, f["x_px"], f["y_px"], 0.5 * ds[cls], settings=rim)
    sup = f["rim_support"].to_numpy(float)
    sym = (symmetry_score(img, f["x_px"], f["y_px"], d_px=float(ds[0])) if with_symmetry
           else np.full(len(f), np.nan))
    xy = f[["x_px", "y_px"]].to_numpy(float)
    close = 0.0
    if len(xy) > 1:
        dist, _ = cKDTree(xy).query(xy, k=2)
        close = float(np.mean(dist[:, 1] < 0.7 * ds[cls]))
    return (float(np.mean(sup >= rim.min_rim_support)), close, len(f),
            float(np.mean(sym >= 0.5)))


def _auto_choice(quality: dict) -> str:
    """The automatic choice among the detectors tried (module docstring): the highest Q,
    the template unless another's Q exceeds its by more than 0.02 (the template of the
    opposite polarity, ``FLIPPED``, is another)."""
    n_max = max(q[2] for q in quality.values()) or 1
    score = {k: q[0] * (1 - q[1]) * min(1.0, q[2] / (0.9 * n_max)) for k, q in quality.items()}
    best = max(score, key=score.get)
    return best if score[best] > score["template"] + 0.02 else "template"


def locate_particles(frames, *, particle_diameter_m, pixel_size_m: float,
                     channel: str = "auto", invert: bool = False, detector: str = "auto",
                     minmass: float | None = None, diameter_px: int | None = None,
                     separation_px: float | None = None, percentile: float = 64.0,
                     workers: int = 1, quiet: bool = True, info: dict | None = None,
                     rim: RimSettings | None = None) -> pd.DataFrame:
    """Locate the particles in every brightfield frame.

    Args:
        frames: a folder, file list, video, array (n, rows, cols[, 3]) or :class:`FrameSequence`.
        particle_diameter_m: d [m], or the size classes' diameters (sequence or "d1,d2").
        pixel_size_m: size of a pixel [m/px].
        channel: image channel: "auto" (module docstring), "gray", "red", "green" or "blue".
        invert: particles darker than the background (``detector="auto"`` also tries the
            template of the opposite polarity; ``info["invert"]`` reports the one used).
        detector: "auto", "template", "trackpy" or "rim" (see the module docstring).
        minmass, diameter_px, separation_px, percentile: trackpy's settings (trackpy only).
        workers: frames located in parallel (threads; the FFTs release the GIL).
        quiet: no progress bar.
        info: if a dict, receives ``detector`` (the one used), ``invert`` (the polarity
            used), ``channel`` (the one used),
            ``quality`` (per detector) and ``channel_support`` (with ``channel="auto"``).
        rim: the rim detector's thresholds and the overlap rule of every detector
            (:class:`~photoporo.experiment.detection.rim.RimSettings`; default its defaults).

    Returns:
        One row per feature: ``frame``, ``x_px``, ``y_px`` [px], ``d_m`` [m] (the size class's
        diameter), ``size_class`` (index into the sorted classes), ``symmetry`` [-] (see
        :func:`~photoporo.experiment.detection.refine.symmetry_score`; a diagnostic),
        ``rim_support`` [-] (:func:`~photoporo.experiment.detection.rim.rim_support`; with
        the template or trackpy on the first frame only, where the detector is chosen and
        the centring warning measured, NaN on later frames: on 20-px disks it costs 4 x the
        locating itself), with
        the rim detector ``r_px`` (fitted radius) [px], and the detector's own columns.

    Raises:
        ValueError: bad sizes, unreadable frames, or no particles found in a frame.
    """
    ds_m = parse_diameters(particle_diameter_m)
    px = _check_positive("pixel_size_m", pixel_size_m, "m")
    ds_px = [d / px for d in ds_m]
    if ds_px[0] < 3:
        msg = (f"particle_diameter_m / pixel_size_m = {ds_px[0]:.3g} px is too small; particles "
               "must span at least 3 px.")
        raise ValueError(msg)
    if detector not in DETECTORS:
        msg = f"detector = {detector!r} is not valid; valid are {', '.join(DETECTORS)}."
        raise ValueError(msg)
    if int(workers) < 1:
        msg = f"workers = {workers!r} is out of range; valid range is >= 1."
        raise ValueError(msg)
    rim = RimSettings() if rim is None else rim
    if channel != "auto" and channel not in CHANNELS:
        msg = (f"channel = {channel!r} is not valid; valid channels are auto, "
               f"{', '.join(CHANNELS)}.")
        raise ValueError(msg)
    seq = FrameSequence.open(frames)
    tp_kw = {"invert": invert, "minmass": minmass, "diameter_px": diameter_px,
             "separation_px": separation_px, "percentile": percentile}
    ch_support = {}
    if channel == "auto" and (detector == "rim" or min(ds_px) >= AUTO_RIM_MIN_PX):
        channel, ch_support = choose_channel(seq[0], ds_px, rim)
    elif channel == "auto":  # the rim detector takes no part: the mean of the channels
        channel = "gray"
    img0 = select_channel(seq[0], channel)
    chosen, profiles, quality, found = detector, None, {}, {}
    if detector == "auto" and min(ds_px) >= AUTO_RIM_ONLY_PX:
        chosen = detector = "rim"
    if detector in ("auto", "template"):
        found["template"], profiles = _locate_template(img0, ds_px, invert=invert,
                                                       profiles=None)
    flipped = None  # the template of the opposite polarity ("auto": features in the gaps)
    if detector == "auto":
        found[FLIPPED], flipped = _locate_template(img0, ds_px, invert=not invert,
                                                   profiles=None)
    if detector == "trackpy" or (detector == "auto" and len(ds_px) == 1):
        found["trackpy"] = _locate_trackpy(img0, ds_px[0], **tp_kw,
                                           engine="python" if detector == "auto" else "auto")
    if detector == "rim" or (detector == "auto" and min(ds_px) >= AUTO_RIM_MIN_PX):
        found["rim"] = _locate_rim(img0, ds_px, rim)
    for k in ("template", FLIPPED):
        if k in found:
            found[k] = _drop_overlaps(found[k], ds_px, rim.max_overlap)
    for k, f in found.items():
        quality[k] = quality_score(img0, f, ds_px, rim, with_symmetry=len(found) > 1)
    if detector == "auto":
        chosen = _auto_choice(quality)
        if chosen == FLIPPED:
            invert, profiles, chosen = not invert, flipped, "template"
            found["template"] = found[FLIPPED]
            tp_kw["invert"] = invert
    elif detector == "rim" and "rim" in found and info is not None:
        info["auto_rim_only"] = min(ds_px) >= AUTO_RIM_ONLY_PX
    first = found[chosen]
    if info is not None:
        info["detector"] = chosen
        info["invert"] = invert
        info["channel"] = channel
        info["quality"] = {k: {"f_rim_supported": q[0], "f_close": q[1], "n": q[2],
                               "f_symmetric": q[3]} for k, q in quality.items()}
        if ch_support:
            info["channel_support"] = ch_support

    def one(i):
        if i == 0:
            f = first
        else:
            img = select_channel(seq[i], channel)
            if chosen == "template":
                f = _drop_overlaps(
                    _locate_template(img, ds_px, invert=invert, profiles=profiles)[0],
                    ds_px, rim.max_overlap)
            elif chosen == "rim":
                f = _locate_rim(img, ds_px, rim)
            else:
                f = _locate_trackpy(img, ds_px[0], **tp_kw)
        if len(f) == 0:
            msg = (f"no particles found in frame {i} ({seq.names[i]}); check "
                   f"particle_diameter_m = {ds_m}, pixel_size_m = {px:g}, invert = {invert}.")
            raise ValueError(msg)
        img = img0 if i == 0 else select_channel(seq[i], channel)
        cls = f["size_class"].to_numpy(int)
        sym = np.full(len(f), np.nan)  # a diagnostic, never a rejection rule; the rim
        for c in np.unique(cls) if chosen != "rim" else []:  # detector reports rim_support
            sel = cls == c
            sym[sel] = symmetry_score(img, f["x_px"].to_numpy()[sel],
                                      f["y_px"].to_numpy()[sel], d_px=ds_px[c])
        f["symmetry"] = sym
        if "rim_support" not in f.columns:  # later frames of the template or trackpy
            f["rim_support"] = np.nan
        f["d_m"] = np.asarray(ds_m)[cls]
        f["frame"] = i
        return f[[c for c in FEATURE_COLUMNS if c in f.columns]]

    out = []
    with progress_bar(total=len(seq), desc="locate", quiet=quiet, unit="frame") as bar:
        if int(workers) == 1:
            for i in range(len(seq)):
                out.append(one(i))
                bar.update(1)
        else:
            with ThreadPoolExecutor(int(workers)) as ex:
                for f in ex.map(one, range(len(seq))):
                    out.append(f)
                    bar.update(1)
    return pd.concat(out, ignore_index=True)
