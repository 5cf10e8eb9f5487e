"""What the linking could not do, and the steps the packing does not allow.

:func:`track_steps`: per feature, the step from the previous observation of its track and a
flag where it is longer than ``max_step_d`` x d per frame (a dense pack of disks of diameter d
cannot let one move half a diameter between two frames while its neighbours stay: such a link is
most likely two different disks); the flag is carried along the track from then on, because
every later displacement from the reference position includes that step.

:func:`link_failures`: every feature of a frame whose track does not continue into the next
frame, and why:

``"jump"``
    a feature of the next frame that no track reached lies within one diameter of where this
    disk was predicted to be (its position moved by the median displacement of its 8 nearest
    linked neighbours), but farther than the search range: the disk moved more than the
    search range allows;
``"missing"``
    no such feature: the disk was not found in the next frame (a missed detection, or it left
    the view). ``recovered`` says whether its track resumes later (linking memory).

The features of the next frame that start a track are ``appeared`` (the counterpart, counted in
:func:`link_summary`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from .linking import _require

FAILURE_COLUMNS = ("frame", "next_frame", "particle", "x_px", "y_px", "reason",
                   "nearest_unlinked_px", "recovered")


def _diameter_px(tracks: pd.DataFrame, particle_diameter_px: float, pixel_size_m):
    if "d_m" in tracks.columns and pixel_size_m is not None:
        return tracks["d_m"].to_numpy(float) / float(pixel_size_m)
    return np.full(len(tracks), float(particle_diameter_px))


def track_steps(tracks: pd.DataFrame, *, particle_diameter_px: float, max_step_d: float,
                pixel_size_m: float | None = None) -> pd.DataFrame:
    """Per feature of ``tracks``: ``step_px`` [px] (distance from the track's previous
    observation; NaN at its first), ``step_frames`` (frames elapsed), ``step_d`` [-] (step per
    frame / d), ``step_flagged`` (step_d > ``max_step_d``) and ``after_flagged_step`` (this or
    an earlier step of the track is flagged). d is each feature's ``d_m`` / ``pixel_size_m``
    when both are given, else ``particle_diameter_px`` [px].

    Returns ``tracks`` with those columns, in its order."""
    _require(tracks, ("frame", "particle", "x_px", "y_px"), "tracks")
    df = tracks.reset_index(drop=True)
    order = np.lexsort((df["frame"].to_numpy(), df["particle"].to_numpy()))
    s = df.iloc[order]
    same = s["particle"].to_numpy()[1:] == s["particle"].to_numpy()[:-1]
    step = np.full(len(s), np.nan)
    nfr = np.full(len(s), np.nan)
    dx = np.diff(s["x_px"].to_numpy(float))
    dy = np.diff(s["y_px"].to_numpy(float))
    step[1:] = np.where(same, np.hypot(dx, dy), np.nan)
    nfr[1:] = np.where(same, np.diff(s["frame"].to_numpy(float)), np.nan)
    d = _diameter_px(s, particle_diameter_px, pixel_size_m)
    with np.errstate(invalid="ignore"):
        step_d = step / nfr / d
        flagged = step_d > float(max_step_d)
    after = pd.Series(flagged).groupby(s["particle"].to_numpy()).cummax().to_numpy()
    out = df.copy()
    for name, v in (("step_px", step), ("step_frames", nfr), ("step_d", step_d),
                    ("step_flagged", flagged), ("after_flagged_step", after.astype(bool))):
        col = np.empty_like(v)
        col[order] = v
        out[name] = col
    return out


def link_failures(tracks: pd.DataFrame, *, search_range_px: float,
                  particle_diameter_px: float) -> pd.DataFrame:
    """Every feature whose track does not continue into the next frame, with the reason
    (module docstring): columns ``FAILURE_COLUMNS`` (``nearest_unlinked_px``: distance from
    the predicted position to the nearest feature of the next frame that starts a track [px],
    inf if none)."""
    _require(tracks, ("frame", "particle", "x_px", "y_px"), "tracks")
    d = float(particle_diameter_px)
    frames = np.sort(tracks["frame"].unique())
    by_frame = {f: g for f, g in tracks.groupby("frame")}
    last_frame = tracks.groupby("particle")["frame"].max()
    rows = []
    for f0, f1 in zip(frames[:-1], frames[1:], strict=True):
        a, b = by_frame[f0], by_frame[f1]
        pa, pb = a["particle"].to_numpy(), b["particle"].to_numpy()
        cont = np.isin(pa, pb)
        if cont.all():
            continue
        xy_a = a[["x_px", "y_px"]].to_numpy(float)
        b_idx = pd.Series(np.arange(len(b)), index=pb)
        new_b = ~np.isin(pb, pa)
        xy_new = b[["x_px", "y_px"]].to_numpy(float)[new_b]
        if cont.sum() >= 1:
            u = b[["x_px", "y_px"]].to_numpy(float)[b_idx[pa[cont]].to_numpy()] - xy_a[cont]
            k = min(8, int(cont.sum()))
            _, nb = cKDTree(xy_a[cont]).query(xy_a[~cont], k=k)
            pred = xy_a[~cont] + np.median(u[np.asarray(nb).reshape(int((~cont).sum()), -1)],
                                           axis=1)
        else:
            pred = xy_a[~cont]
        dist = (cKDTree(xy_new).query(pred)[0] if len(xy_new)
                else np.full(len(pred), np.inf))
        for j, p in enumerate(pa[~cont]):
            jump = bool(dist[j] > search_range_px and dist[j] <= d)
            rows.append({"frame": int(f0), "next_frame": int(f1), "particle": int(p),
                         "x_px": xy_a[~cont][j, 0], "y_px": xy_a[~cont][j, 1],
                         "reason": "jump" if jump else "missing",
                         "nearest_unlinked_px": float(dist[j]),
                         "recovered": bool(last_frame[p] > f1)})
    return pd.DataFrame(rows, columns=list(FAILURE_COLUMNS))


def link_summary(tracks: pd.DataFrame, failures: pd.DataFrame, steps: pd.DataFrame) -> dict:
    """Counts: ``links`` made (consecutive-frame continuations), ``unlinked`` (features whose
    track does not continue), of them ``jump`` and ``missing``, ``recovered`` (missing, then
    back through the memory), ``appeared`` (features after the first frame that start a
    track), ``tracks``, ``flagged_steps``, ``flagged_rows`` (features whose displacement
    includes a flagged step)."""
    frames = np.sort(tracks["frame"].unique())
    first = tracks.groupby("particle")["frame"].min()
    n_links = 0
    by_frame = {f: set(g["particle"]) for f, g in tracks.groupby("frame")}
    for f0, f1 in zip(frames[:-1], frames[1:], strict=True):
        n_links += len(by_frame[f0] & by_frame[f1])
    reasons = failures["reason"].value_counts() if len(failures) else {}
    return {
        "links": int(n_links), "unlinked": int(len(failures)),
        "jump": int(reasons.get("jump", 0)), "missing": int(reasons.get("missing", 0)),
        "recovered": int(failures["recovered"].sum()) if len(failures) else 0,
        "appeared": int((first > frames[0]).sum()) if len(frames) else 0,
        "tracks": int(tracks["particle"].nunique()),
        "flagged_steps": int(steps["step_flagged"].sum()),
        "flagged_rows": int(steps["after_flagged_step"].sum()),
    }


def link_warnings(summary: dict, *, search_range_m: float, max_step_d: float,
                  memory: int) -> list[str]:
    """One line per kind of link problem, naming the option to change and which way."""
    out = []
    if summary["jump"]:
        out.append(
            f"tracking: {summary['jump']} links not made: the disk moved farther from its "
            f"predicted position than the search range ({search_range_m:.3g} m); raise "
            "--search-range-m if that motion is real (link_failures table).")
    if summary["missing"]:
        out.append(
            f"tracking: {summary['missing']} times a disk was not found in the next frame "
            f"({summary['recovered']} recovered later through --memory {memory}; raise it to "
            "bridge longer gaps) (link_failures table).")
    if summary["flagged_steps"]:
        out.append(
            f"tracking: {summary['flagged_steps']} steps longer than --max-step-d "
            f"{max_step_d:g} x d between consecutive frames are flagged and the "
            f"{summary['flagged_rows']} displacements after them left out of the strain fits "
            "(column after_flagged_step); raise --max-step-d if such motion is real.")
    return out
