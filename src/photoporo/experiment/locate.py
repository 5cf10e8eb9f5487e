"""Locating particles in brightfield frames: the detectors, their automatic choice, size classes.

Detectors (``detector=``):

``"template"``
    :mod:`photoporo.experiment.detect`: a template matched to the particles' own measured
    radial profile, refined by least squares against a model of the whole frame. Works for
    any radially symmetric look (lens spot, flat disk, dark rim, dark particle with
    ``invert``) and several size classes.
    Template features with a symmetry score below ``MIN_SYMMETRY`` = 0.3 are dropped (true
    disks score 0.9-1.0 on clean frames; pores between disks and gaps score near 0).
``"trackpy"``
    ``trackpy.locate`` with a mask of 0.65 d: good for a bright spot that decays inside the
    disk (the paper's backlit spheres), wrong for evenly lit disks (features land on rims).
``"auto"`` (default)
    both on the first frame, keeping the one with the higher quality score
    Q = f_sym x (1 - f_close) x min(1, n / (0.95 n_max)), where f_sym is the fraction of
    features whose disk is centrosymmetric about them (``modelfit.symmetry_score`` >= 0.5:
    any disk is symmetric under a half turn about its true centre, a rim or a gap is not),
    f_close the fraction closer than 0.7 d to another feature, n the detector's count
    and n_max the larger count. ``"trackpy"`` is taken only if its Q exceeds the template's by
    more than 0.02 (the template detector also follows a change of look along the sequence).
"""

from __future__ import annotations

import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from ..parameters import check_positive as _check_positive
from ..progress import progress_bar
from .detect import detect_template, detect_with_profiles
from .frames import FrameSequence, select_channel
from .modelfit import symmetry_score
from .trackpy_import import trackpy_module

DETECTORS = ("auto", "template", "trackpy")
MIN_SYMMETRY = 0.3  # template features less centrosymmetric than this are dropped [-]
FEATURE_COLUMNS = ("frame", "x_px", "y_px", "d_m", "size_class", "symmetry", "mass",
                   "size_px", "ecc", "signal", "score")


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


def quality_score(img, f: pd.DataFrame, d_px: float) -> tuple[float, float, float]:
    """(f_sym, f_close, n) of a detector's features on a frame (see the module docstring)."""
    if len(f) == 0:
        return 0.0, 1.0, 0
    sym = symmetry_score(img, f["x_px"], f["y_px"], d_px=d_px)
    xy = f[["x_px", "y_px"]].to_numpy(float)
    close = 0.0
    if len(xy) > 1:
        dist, _ = cKDTree(xy).query(xy, k=2)
        close = float(np.mean(dist[:, 1] < 0.7 * d_px))
    return float(np.mean(sym >= 0.5)), close, len(f)


def locate_particles(frames, *, particle_diameter_m, pixel_size_m: float,
                     channel: str = "gray", invert: bool = False, detector: str = "auto",
                     minmass: float | None = None, diameter_px: int | None = None,
                     separation_px: float | None = None, percentile: float = 64.0,
                     workers: int = 1, quiet: bool = True, info: dict | None = None
                     ) -> pd.DataFrame:
    """Locate the particles in every brightfield frame.

    Args:
        frames: a folder, file list, video, array (n, rows, cols[, 3]) or :class:`FrameSequence`.
        particle_diameter_m: d [m], or the size classes' diameters (sequence or "d1,d2").
        pixel_size_m: size of a pixel [m/px].
        channel: image channel: "gray", "red", "green" or "blue".
        invert: particles darker than the background.
        detector: "auto", "template" or "trackpy" (see the module docstring).
        minmass, diameter_px, separation_px, percentile: trackpy's settings (trackpy only).
        workers: frames located in parallel (threads; the FFTs release the GIL).
        quiet: no progress bar.
        info: if a dict, receives ``detector`` (the one used) and ``quality`` (per detector).

    Returns:
        One row per feature: ``frame``, ``x_px``, ``y_px`` [px], ``d_m`` [m] (the size class's
        diameter), ``size_class`` (index into the sorted classes), ``symmetry`` [-] (see
        :func:`~photoporo.experiment.modelfit.symmetry_score`) and the detector's own columns.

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
    seq = FrameSequence.open(frames)
    tp_kw = {"invert": invert, "minmass": minmass, "diameter_px": diameter_px,
             "separation_px": separation_px, "percentile": percentile}
    img0 = select_channel(seq[0], channel)
    chosen, profiles, quality = detector, None, {}
    first = None
    if detector in ("auto", "template"):
        first, profiles = _locate_template(img0, ds_px, invert=invert, profiles=None)
        quality["template"] = quality_score(img0, first, ds_px[0])
    if detector == "trackpy" or (detector == "auto" and len(ds_px) == 1):
        f_tp = _locate_trackpy(img0, ds_px[0], **tp_kw,
                               engine="python" if detector == "auto" else "auto")
        quality["trackpy"] = quality_score(img0, f_tp, ds_px[0])
        if detector == "trackpy":
            first = f_tp
    if detector == "auto":
        n_max = max(q[2] for q in quality.values()) or 1
        score = {k: q[0] * (1 - q[1]) * min(1.0, q[2] / (0.95 * n_max))
                 for k, q in quality.items()}
        chosen = "template" if score.get("trackpy", -1) <= score["template"] + 0.02 \
            else "trackpy"
        first = first if chosen == "template" else f_tp
    if info is not None:
        info["detector"] = chosen
        info["quality"] = {k: {"f_symmetric": q[0], "f_close": q[1], "n": q[2]}
                           for k, q in quality.items()}

    def one(i):
        if i == 0:
            f = first
        else:
            img = select_channel(seq[i], channel)
            f = (_locate_template(img, ds_px, invert=invert, profiles=profiles)[0]
                 if chosen == "template" else _locate_trackpy(img, ds_px[0], **tp_kw))
        if len(f) == 0:
            msg = (f"no particles found in frame {i} ({seq.names[i]}); check "
                   f"particle_diameter_m = {ds_m}, pixel_size_m = {px:g}, invert = {invert}.")
            raise ValueError(msg)
        img = img0 if i == 0 else select_channel(seq[i], channel)
        cls = f["size_class"].to_numpy(int)
        sym = np.empty(len(f))
        for c in np.unique(cls):
            sel = cls == c
            sym[sel] = symmetry_score(img, f["x_px"].to_numpy()[sel],
                                      f["y_px"].to_numpy()[sel], d_px=ds_px[c])
        f["symmetry"] = sym
        if chosen == "template":  # a gap or a pore is not centrosymmetric; a disk is
            keep = f["symmetry"].to_numpy() >= MIN_SYMMETRY
            f, cls = f[keep].reset_index(drop=True), cls[keep]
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
