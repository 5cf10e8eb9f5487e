"""Tracking reports: a track for every disk in every frame where it is found, the links not made
and why (a jump beyond the search range, a disk missing from a frame), and steps longer than
``max_step_d`` x d flagged and left out of the strain fits.

Synthetic: a hexagonal pack (d = 20 px, touching) under a known imposed motion (a uniform
dilation by e per frame about a centre plus a translation), with one disk left out of one frame,
one disk jumping 0.8 d into a vacancy, or one moving 0.55 d into a vacancy. Real: the shared
``video_trial`` sequence (20 frames of 3840 x 2160, the pack rearranges), slow.
"""

import numpy as np
import pandas as pd
import pytest

from photoporo.experiment import analyze_experiment

D_PX = 20.0
PX = 1e-4  # [m/px]
E = 0.004  # imposed dilation per frame [-]
T = np.array([2.0, -1.0])  # imposed translation per frame [px]
C = np.array([200.0, 200.0])  # the dilation's centre [px]


def _lattice():
    pts = []
    for j in range(-8, 9):
        for i in range(-8, 9):
            p = C + D_PX * np.array([i + 0.5 * (j % 2), j * np.sqrt(3) / 2])
            if np.hypot(*(p - C)) < 120:
                pts.append(p)
    return np.array(pts)


def _imposed(X, k):
    return C + (1 + E * k) * (X - C) + k * T


def _sequence(n_frames=6, *, missing=None, jump=None):
    """Positions table (frame, x_px, y_px; no ids) and the truth (site index per row).
    ``missing``: (site, frame) left out. ``jump``: (site, frame, vacancy site, fraction of d):
    the vacancy is empty in every frame and the site moves that fraction of d towards it from
    that frame on."""
    X = _lattice()
    sites = np.arange(len(X))
    rows = []
    for k in range(n_frames):
        for s in sites:
            if jump is not None and s == jump[2]:
                continue
            if missing is not None and (s, k) == missing:
                continue
            p = X[s].copy()
            if jump is not None and s == jump[0] and k >= jump[1]:
                u = X[jump[2]] - X[s]
                p = p + jump[3] * D_PX * u / np.hypot(*u)
            q = _imposed(p, k)
            rows.append({"frame": k, "x_px": q[0], "y_px": q[1], "site": s})
    return pd.DataFrame(rows), X


def _pick(X):
    """A site near the centre and its right-hand neighbour (the vacancy)."""
    a = int(np.argmin(np.hypot(*(X - C).T)))
    b = int(np.argmin(np.hypot(*(X - (X[a] + [D_PX, 0])).T)))
    return a, b


def _analyze(df, **kw):
    return analyze_experiment(positions=df.drop(columns="site"), pixel_size_m=PX,
                              frame_rate_hz=1.0, particle_diameter_m=D_PX * PX,
                              centre_px=tuple(C), **kw)


def test_missing_disk_and_jump_are_reported_with_their_reason():
    X = _lattice()
    a, b = _pick(X)
    miss = int(np.argmin(np.hypot(*(X - (C + [-40.0, 20.0])).T)))
    df, _ = _sequence(missing=(miss, 2), jump=(a, 3, b, 0.8))
    res = _analyze(df, search_range_m=0.3 * D_PX * PX, memory=1)
    # a track for every disk found, in every frame where it is found
    assert len(res.tracks) == len(df) and res.tracks["particle"].notna().all()
    f = res.link_failures.sort_values("frame")
    assert list(f["reason"]) == ["missing", "jump"], f
    m, j = f.iloc[0], f.iloc[1]
    assert (m["frame"], m["next_frame"], bool(m["recovered"])) == (1, 2, True)
    assert (j["frame"], j["next_frame"], bool(j["recovered"])) == (2, 3, False)
    # the jump's residual: 0.8 d scaled by the imposed dilation (1 + 3 E), up to the
    # prediction's error (the median displacement of neighbours within ~2 d differs from the
    # disk's own by at most E x 2 d)
    assert j["nearest_unlinked_px"] == pytest.approx(0.8 * D_PX * (1 + 3 * E),
                                                     abs=2 * E * D_PX)
    links = res.meta["links"]
    per_frame = df.groupby("frame").size()
    assert links["links"] + links["unlinked"] == per_frame.iloc[:-1].sum()
    assert (links["jump"], links["missing"], links["recovered"], links["appeared"]) == \
        (1, 1, 1, 1)
    # the missing disk kept its identity through the gap (memory 1): one track, flagged
    tr = res.tracks.merge(df, on=["frame", "x_px", "y_px"])
    assert tr.loc[tr["site"] == miss, "particle"].nunique() == 1
    assert tr.loc[tr["site"] == a, "particle"].nunique() == 2  # the jump starts a new track
    gap = res.particles.loc[res.particles["particle"].isin(
        tr.loc[tr["site"] == miss, "particle"]), "track_gap"]
    assert gap.all()
    w = " ".join(res.meta["warnings"])
    assert "--search-range-m" in w and "--memory 1" in w


def test_without_memory_a_missing_disk_starts_a_new_track():
    X = _lattice()
    miss = int(np.argmin(np.hypot(*(X - C).T)))
    df, _ = _sequence(missing=(miss, 2))
    res = _analyze(df, search_range_m=0.3 * D_PX * PX, memory=0)
    f = res.link_failures
    assert list(f["reason"]) == ["missing"] and not f["recovered"].iloc[0]
    assert res.meta["links"]["appeared"] == 1


def test_long_step_is_flagged_and_left_out_of_the_strain_fits():
    """A disk moves 0.55 d into a vacancy at frame 3 and is linked (search range 0.6 d): the
    step is flagged (> 0.5 d), its rows from then on have no strain, and its neighbours'
    strain is the imposed one, exactly: about the reference frame (k = 0) the imposed map is
    (1 + E k) I plus a translation, so eps_kk = 2 E k (affine: the best fit is exact)."""
    X = _lattice()
    a, b = _pick(X)
    df, _ = _sequence(jump=(a, 3, b, 0.55))
    res = _analyze(df, search_range_m=0.6 * D_PX * PX, memory=0)
    p = res.particles.merge(df, on=["frame", "x_px", "y_px"])
    assert len(res.link_failures) == 0
    moved = p[p["site"] == a].sort_values("frame")
    assert moved["particle"].nunique() == 1
    assert list(moved["step_flagged"]) == [False, False, False, True, False, False]
    assert list(moved["after_flagged_step"]) == [False] * 3 + [True] * 3
    assert moved.loc[moved["frame"] >= 3, "eps_kk"].isna().all()
    near = np.hypot(*(X - X[a]).T) < 3 * D_PX * 1.05 + 1e-9
    later = p[p["site"].isin(np.flatnonzero(near)) & (p["site"] != a) & (p["frame"] >= 3)]
    expected = 2 * E * later["frame"].to_numpy()  # trace of (1 + E k) I - I
    assert np.nanmax(np.abs(later["eps_kk"].to_numpy() - expected)) < 1e-9
    assert res.meta["links"]["flagged_steps"] == 1
    assert any("--max-step-d 0.5" in w for w in res.meta["warnings"])
    # used in the fits (the option raised), the same neighbours are off the imposed strain
    loose = _analyze(df, search_range_m=0.6 * D_PX * PX, memory=0, max_step_d=2.0)
    q = loose.particles.merge(df, on=["frame", "x_px", "y_px"])
    q = q[q["site"].isin(np.flatnonzero(near)) & (q["site"] != a) & (q["frame"] >= 3)]
    assert np.nanmax(np.abs(q["eps_kk"].to_numpy() - 2 * E * q["frame"].to_numpy())) > 1e-3
    assert loose.meta["links"]["flagged_steps"] == 0


# ---- the shared real sequence ----------------------------------------------------------------
@pytest.mark.slow
def test_video_trial_tracks_every_disk_and_reports_every_unmade_link():
    from real_frames import ROOT, need_data

    need_data()
    files = sorted((ROOT / "video_trial").glob("frame_*.jpg"))
    assert len(files) == 20
    res = analyze_experiment([str(f) for f in files], pixel_size_m=PX, frame_rate_hz=1.0,
                             particle_diameter_m=172 * PX, memory=1)
    feats_per_frame = res.tracks.groupby("frame").size()
    assert feats_per_frame.min() >= 0.95 * 65  # the reference frame 181 has 65 disks
    assert res.tracks["particle"].notna().all()
    links = res.meta["links"]
    assert links["links"] + links["unlinked"] == feats_per_frame.iloc[:-1].sum()
    assert links["jump"] + links["missing"] == links["unlinked"]
    assert links["jump"] >= 1  # the pack rearranges
    # every unmade link is explained in the table and in a warning naming the option
    assert set(res.link_failures["reason"]) <= {"jump", "missing"}
    w = " ".join(res.meta["warnings"])
    assert "--search-range-m" in w
    # no step longer than max_step_d x d is used in a strain fit
    flagged = res.particles["after_flagged_step"]
    assert res.particles.loc[flagged, "eps_kk"].isna().all()
    assert (res.tracks["step_d"].dropna() <= 0.5).all() or links["flagged_steps"] > 0
