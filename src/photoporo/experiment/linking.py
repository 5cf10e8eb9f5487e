"""Linking located features into tracks: first-link prediction, search range from the data,
trackpy linking with memory, per-frame located/linked/lost counts and gap flags, and the
positions a user already has (:func:`read_positions`)."""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from ..parameters import check_positive as _check_positive
from .trackpy_import import trackpy_module


def _require(df: pd.DataFrame, cols: Sequence[str], name: str) -> None:
    missing = [c for c in cols if c not in df.columns]
    if missing:
        msg = (f"{name} lacks column(s) {', '.join(missing)}; it must have "
               f"{', '.join(cols)}.")
        raise ValueError(msg)



def first_link(xy0: np.ndarray, xy1: np.ndarray, d_px: float) -> tuple[np.ndarray, np.ndarray]:
    """Displacement field between two frames from a first, unambiguous link.

    The global shift comes from the cross-correlation of the two point sets drawn as images
    blurred by d (:func:`skimage.registration.phase_cross_correlation` without
    normalisation: the blur washes out the near-periodic order of a dense pack, whose lattice
    would otherwise give equally good shifts one particle apart, and leaves the pack's
    outline and density). Then, twice, features are paired by mutual nearest neighbours
    closer than 0.5 d to their predicted position, and every feature of the first frame gets
    the median displacement of its 8 nearest paired features (a local, smooth estimate that
    follows a radial expansion as well as a translation).

    Returns:
        (predicted displacement (n0, 2) [px], residual |u - prediction| of the pairs [px]).
    """
    from skimage.registration import phase_cross_correlation

    lo = np.minimum(xy0.min(axis=0), xy1.min(axis=0)) - d_px
    hi = np.maximum(xy0.max(axis=0), xy1.max(axis=0)) + d_px
    scale = max(1.0, 0.25 * d_px)  # rasterise at d/4 per cell: fast, still sub-d
    shape = tuple(np.ceil((hi - lo) / scale).astype(int)[::-1] + 1)

    def raster(xy):
        img = np.zeros(shape)
        ij = np.clip(np.rint((xy - lo) / scale).astype(int), 0, np.array(shape[::-1]) - 1)
        np.add.at(img, (ij[:, 1], ij[:, 0]), 1.0)
        from scipy import ndimage
        return ndimage.gaussian_filter(img, d_px / scale)

    shift, _, _ = phase_cross_correlation(raster(xy1), raster(xy0), upsample_factor=4,
                                          normalization=None)
    pred = np.tile(np.asarray(shift)[::-1] * scale, (len(xy0), 1))  # (dx, dy): 0 -> 1
    t1 = cKDTree(xy1)
    resid = np.array([np.inf])
    for _ in range(2):
        dist, j = t1.query(xy0 + pred)
        back = cKDTree(xy0 + pred).query(xy1[j])[1]
        pair = (back == np.arange(len(xy0))) & (dist < 0.5 * d_px)
        if pair.sum() < 3:
            return pred, np.array([np.inf])
        u = xy1[j[pair]] - xy0[pair]
        k = min(8, int(pair.sum()))
        _, nb = cKDTree(xy0[pair]).query(xy0, k=k)
        nb = nb.reshape(len(xy0), -1)
        pred = np.median(u[nb], axis=1)
        resid = np.hypot(*(u - pred[pair]).T)
    return pred, resid


def estimate_search_range(features: pd.DataFrame, *, particle_diameter_px: float,
                          first_links: dict | None = None) -> float:
    """Search range for linking [px] from the data: 5 x the 99th percentile of the residual
    motion left after the first-link prediction (:func:`first_link`) over all frame pairs,
    within [0.15 d, 0.45 d]. With a dict ``first_links``, each pair's (positions of the
    earlier frame, predicted displacement) is stored under (f0, f1) for the linking."""
    d = float(particle_diameter_px)
    res = []
    frames = np.sort(features["frame"].unique())
    for f0, f1 in zip(frames[:-1], frames[1:], strict=True):
        a = features.loc[features["frame"] == f0, ["x_px", "y_px"]].to_numpy(float)
        b = features.loc[features["frame"] == f1, ["x_px", "y_px"]].to_numpy(float)
        if len(a) >= 3 and len(b) >= 3:
            pred, resid = first_link(a, b, d)
            res.append(resid)
            if first_links is not None:
                first_links[(f0, f1)] = (a, pred)
    if not res:
        return 0.45 * d
    r = np.concatenate(res)
    r = r[np.isfinite(r)]
    est = 5.0 * float(np.percentile(r, 99)) if len(r) else 0.45 * d
    return float(np.clip(est, 0.15 * d, 0.45 * d))


def link_particles(features: pd.DataFrame, *, search_range_px: float | None = None,
                   memory: int = 0, particle_diameter_px: float | None = None,
                   predict: bool = True) -> pd.DataFrame:
    """Link features into tracks with trackpy (no drift subtraction).

    With ``predict`` (default) each frame's features are first moved by the displacement
    field predicted from a first link to the next frame (:func:`first_link`: phase
    correlation plus a local median of unambiguous pairs), and trackpy links the predicted
    positions, so that a translation or a steady radial expansion of up to 0.45 d per frame
    links without any neighbour in range. trackpy's ``memory`` keeps a particle's identity
    through frames where it was missed (the gap is flagged by :func:`track_gaps`).

    Args:
        features: ``frame``, ``x_px``, ``y_px`` (as :func:`locate_particles` returns).
        search_range_px: largest residual motion between consecutive frames after the
            prediction [px] (default :func:`estimate_search_range`, needs
            ``particle_diameter_px``).
        memory: frames a particle may vanish for and still keep its identity.
        particle_diameter_px: d [px] (for the prediction and the default search range).
        predict: use the first-link prediction.

    Returns:
        ``features`` with an int column ``particle``, sorted by frame then particle.
    """
    _require(features, ("frame", "x_px", "y_px"), "features")
    if search_range_px is None and particle_diameter_px is None:
        msg = "search_range_px = None needs particle_diameter_px to estimate it; give one."
        raise ValueError(msg)
    if particle_diameter_px is not None:
        _check_positive("particle_diameter_px", particle_diameter_px, "px")
    first_links: dict = {}
    srange = (estimate_search_range(features, particle_diameter_px=particle_diameter_px,
                                    first_links=first_links)
              if search_range_px is None
              else _check_positive("search_range_px", search_range_px, "px"))
    tp = trackpy_module()
    df = features.copy().reset_index(drop=True)
    frames = np.sort(df["frame"].unique())
    if predict and particle_diameter_px is not None and len(frames) > 1:
        # link frame pairs on predicted positions, one pair at a time, then chain the labels
        return _link_predicted(df, frames, srange, int(memory), float(particle_diameter_px),
                               first_links=first_links)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="trackpy")
        t = tp.link(df, srange, pos_columns=["x_px", "y_px"], t_column="frame",
                    memory=int(memory))
    t = t.reset_index(drop=True)
    t["particle"] = t["particle"].astype(int)
    return t.sort_values(["frame", "particle"], ignore_index=True)


def _link_predicted(df, frames, srange, memory, d_px, first_links=None, fast=True):
    """Chain pairwise links (frame k-m..k-1 -> k) made on predicted positions.

    The prediction of a pair already computed for the search range (``first_links``) is
    re-used when the live particles are exactly the earlier frame's features (the common
    case: nothing lost); ``fast``: see :func:`link_pair`."""
    pid = np.full(len(df), -1, int)
    idx = {f: np.flatnonzero(df["frame"].to_numpy() == f) for f in frames}
    xy = df[["x_px", "y_px"]].to_numpy(float)
    pid[idx[frames[0]]] = np.arange(len(idx[frames[0]]))
    nxt = len(idx[frames[0]])
    last_seen = {}  # particle -> (frame position k, xy)
    for p, i in zip(pid[idx[frames[0]]], idx[frames[0]], strict=True):
        last_seen[p] = (0, xy[i])
    for k in range(1, len(frames)):
        cur = idx[frames[k]]
        live = [(p, kk, pos) for p, (kk, pos) in last_seen.items() if k - kk <= memory + 1]
        if not live:
            pid[cur] = np.arange(nxt, nxt + len(cur))
            nxt += len(cur)
            continue
        ps = np.array([p for p, _, _ in live])
        prev = np.array([pos for _, _, pos in live])
        pred = _stored_prediction(first_links, (frames[k - 1], frames[k]), prev)
        if pred is None:
            pred, _ = first_link(prev, xy[cur], d_px)
        src = link_pair(prev + pred, xy[cur], srange, fast=fast)
        for j, s in enumerate(src):
            if s >= 0:
                pid[cur[j]] = ps[s]
            else:
                pid[cur[j]] = nxt
                nxt += 1
        for i in cur:
            last_seen[pid[i]] = (k, xy[i])
    out = df.assign(particle=pid)
    return out.sort_values(["frame", "particle"], ignore_index=True)


def _stored_prediction(first_links, key, prev):
    """The stored first-link prediction of ``key`` reordered to ``prev``, if the stored
    positions are exactly ``prev`` (as a set); else None."""
    if not first_links or key not in first_links:
        return None
    a, pred = first_links[key]
    if len(a) != len(prev):
        return None
    oa = np.lexsort((a[:, 1], a[:, 0]))
    op = np.lexsort((prev[:, 1], prev[:, 0]))
    if not np.array_equal(a[oa], prev[op]):
        return None
    out = np.empty_like(pred)
    out[op] = pred[oa]
    return out


def link_pair(a_xy: np.ndarray, b_xy: np.ndarray, search_range_px: float, *,
              fast: bool = True) -> np.ndarray:
    """For each point of ``b_xy``: the index of the point of ``a_xy`` it links to, or -1.

    The links are trackpy's (``trackpy.link`` of the two frames, no memory): it splits the
    candidate pairs (closer than the search range, + 1e-7 as trackpy queries) into subnets,
    the connected components, and solves each alone. ``fast``: components of a single pair
    are linked directly (trackpy links them too: the link costs less than leaving both
    unlinked) and only the points of the larger components go through trackpy; ``False``
    passes every point (the reference).
    """
    na_pts, nb_pts = len(a_xy), len(b_xy)
    out = np.full(nb_pts, -1, int)
    if na_pts == 0 or nb_pts == 0:
        return out
    if fast:
        r = float(search_range_px) + 1e-7
        m = cKDTree(a_xy).sparse_distance_matrix(cKDTree(b_xy), r, output_type="ndarray")
        m = m[m["v"] < r]
        i, j = m["i"].astype(int), m["j"].astype(int)
        deg_a = np.bincount(i, minlength=na_pts)
        deg_b = np.bincount(j, minlength=nb_pts)
        single = (deg_a[i] == 1) & (deg_b[j] == 1)
        out[j[single]] = i[single]
        a_sel, b_sel = np.unique(i[~single]), np.unique(j[~single])
    else:
        a_sel, b_sel = np.arange(na_pts), np.arange(nb_pts)
    if len(a_sel) and len(b_sel):
        out[b_sel] = _trackpy_pair(a_xy[a_sel], b_xy[b_sel], search_range_px, a_sel)
    return out


def _trackpy_pair(a_xy, b_xy, search_range_px, a_index):
    """trackpy.link of two frames: per point of ``b_xy``, its ``a_index`` partner or -1."""
    tp = trackpy_module()
    a = pd.DataFrame({"x": a_xy[:, 0], "y": a_xy[:, 1], "frame": 0, "src": a_index})
    b = pd.DataFrame({"x": b_xy[:, 0], "y": b_xy[:, 1], "frame": 1,
                      "src": -1 - np.arange(len(b_xy))})
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="trackpy")
        t = tp.link(pd.concat([a, b], ignore_index=True), search_range_px, t_column="frame",
                    memory=0)
    t0 = t[t["frame"] == 0].set_index("particle")["src"]
    t1 = t[t["frame"] == 1]
    lab = t1["particle"].map(t0).to_numpy()
    out = np.full(len(b_xy), -1, int)
    j = -1 - t1["src"].to_numpy().astype(int)
    ok = np.isfinite(lab)
    out[j[ok]] = lab[ok].astype(int)
    return out


def track_gaps(tracks: pd.DataFrame) -> pd.Series:
    """Per particle: True if its track misses a frame between its first and last one."""
    g = tracks.groupby("particle")["frame"]
    return (g.max() - g.min() + 1) > g.nunique()


def frame_counts(features: pd.DataFrame, tracks: pd.DataFrame,
                 reference_frame: int | None = None) -> pd.DataFrame:
    """Per frame: particles ``located``, ``linked`` to the reference frame, ``lost`` (in the
    reference frame but not in this one), ``new`` (tracks that start after the reference)."""
    f_ref = int(tracks["frame"].min()) if reference_frame is None else int(reference_frame)
    ref = set(tracks.loc[tracks["frame"] == f_ref, "particle"])
    rows = []
    for f, g in tracks.groupby("frame"):
        ids = set(g["particle"])
        linked = len(ids & ref)
        rows.append({"frame": int(f), "located": int((features["frame"] == f).sum()),
                     "linked": linked, "lost": len(ref) - linked, "new": len(ids - ref)})
    return pd.DataFrame(rows)


def read_positions(source, *, pixel_size_m: float | None = None,
                   search_range_px: float | None = None, memory: int = 0,
                   particle_diameter_px: float | None = None) -> pd.DataFrame:
    """Positions a user already has, from a CSV path or a DataFrame.

    Accepted columns: ``frame`` and ``x_px``, ``y_px`` [px] or ``x_m``, ``y_m`` [m]; trackpy's
    ``x``, ``y`` are taken as pixels. Without a ``particle`` column the positions are linked with
    :func:`link_particles` (``search_range_px`` needed; for metric positions ``pixel_size_m``;
    ``memory`` and ``particle_diameter_px`` [px] as there: with a diameter, the first-link
    prediction is used).
    """
    if isinstance(source, pd.DataFrame):
        df = source.copy()
    else:
        try:
            df = pd.read_csv(source)
        except (OSError, pd.errors.ParserError, UnicodeDecodeError) as exc:
            msg = f"positions = '{source}' is unreadable ({type(exc).__name__}); give a CSV file."
            raise ValueError(msg) from None
    if "x_px" not in df.columns and "x" in df.columns and "y" in df.columns:
        df = df.rename(columns={"x": "x_px", "y": "y_px"})
    _require(df, ("frame",), "positions")
    if not {"x_px", "y_px"} <= set(df.columns) and not {"x_m", "y_m"} <= set(df.columns):
        msg = "positions lacks coordinates; give columns x_px, y_px [px] or x_m, y_m [m]."
        raise ValueError(msg)
    df["frame"] = df["frame"].astype(int)
    if "particle" not in df.columns:
        if search_range_px is None:
            msg = "search_range_px = None; positions without a particle column must be linked."
            raise ValueError(msg)
        if "x_px" not in df.columns:
            px = _check_positive("pixel_size_m", pixel_size_m, "m")
            df["x_px"], df["y_px"] = df["x_m"] / px, -df["y_m"] / px
            df = link_particles(df, search_range_px=search_range_px, memory=memory,
                                particle_diameter_px=particle_diameter_px
                                ).drop(columns=["x_px", "y_px"])
        else:
            df = link_particles(df, search_range_px=search_range_px, memory=memory,
                                particle_diameter_px=particle_diameter_px)
    return df
