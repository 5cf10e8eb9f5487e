"""Injection-pressure traces: reading them, smoothing them, and the fracture-onset peak."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy import ndimage


def read_pressure_trace(path: str | Path, *, time_column: str = "time_s",
                        pressure_column: str = "pressure_Pa") -> pd.DataFrame:
    """Read an injection-pressure trace from a CSV file.

    Args:
        path: CSV file with a header row.
        time_column: name of the time column [s].
        pressure_column: name of the pressure column [Pa].

    Returns:
        DataFrame with columns ``time_s`` [s] and ``pressure_Pa`` [Pa], sorted by time, with
        rows holding a non-finite value dropped.
    """
    path = Path(path)
    try:
        raw = pd.read_csv(path)
    except FileNotFoundError:
        msg = f"trace = {str(path)!r} does not exist; give the path of a CSV pressure trace."
        raise ValueError(msg) from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        msg = f"trace = {str(path)!r} is not a readable CSV file: {exc}."
        raise ValueError(msg) from None
    for opt, col in (("time_column", time_column), ("pressure_column", pressure_column)):
        if col not in raw.columns:
            msg = (f"{opt} = {col!r} is not a column of {path.name}; valid columns are "
                   f"{', '.join(map(str, raw.columns))}.")
            raise ValueError(msg)
    out = pd.DataFrame({
        "time_s": pd.to_numeric(raw[time_column], errors="coerce"),
        "pressure_Pa": pd.to_numeric(raw[pressure_column], errors="coerce"),
    })
    out = out[np.isfinite(out["time_s"]) & np.isfinite(out["pressure_Pa"])]
    out = out.sort_values("time_s", kind="stable").reset_index(drop=True)
    if len(out) < 5:
        msg = (f"trace = {str(path)!r} has {len(out)} numeric rows; valid range is at least 5 "
               "rows of time and pressure.")
        raise ValueError(msg)
    return out


@dataclass(frozen=True)
class FractureOnset:
    """Fracture onset found in an injection-pressure trace.

    Attributes:
        found: whether a significant peak followed by a drop was found (False for a
            monotonic fingering trace; the other fields are then NaN).
        time_s: time of the onset peak [s].
        pressure_Pa: P_inj^frac, the smoothed pressure at the peak [Pa].
        prominence_Pa: drop from the peak to the higher of the surrounding minima [Pa].
        noise_Pa: estimated standard deviation of the sensor noise [Pa].
        threshold_Pa: prominence a peak needed to count [Pa].
        window_s: length of the smoothing window [s].
    """

    found: bool
    time_s: float
    pressure_Pa: float
    prominence_Pa: float
    noise_Pa: float
    threshold_Pa: float
    window_s: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def smooth_trace(time_s, pressure_Pa, *, window_s: float | None = None,
                 ) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Resample a trace uniformly and smooth it (median filter, then Savitzky--Golay).

    Returns:
        (t [s], smoothed P [Pa], noise std [Pa], window [s]). The noise is 1.4826 x the median
        absolute deviation of the raw-minus-smoothed residual (robust to spikes).
    """
    t = np.asarray(time_s, dtype=float)
    p = np.asarray(pressure_Pa, dtype=float)
    order = np.argsort(t, kind="stable")
    t, p = t[order], p[order]
    t, idx = np.unique(t, return_index=True)
    p = p[idx]
    if t.size < 5:
        msg = f"trace has {t.size} distinct times; valid range is at least 5."
        raise ValueError(msg)
    dt = float(np.median(np.diff(t)))
    n = int(round((t[-1] - t[0]) / dt)) + 1
    tu = t[0] + dt * np.arange(n)
    pu = np.interp(tu, t, p)
    if window_s is None:
        window_s = max(5 * dt, 0.02 * (t[-1] - t[0]))
    if not (math.isfinite(window_s) and window_s > 0):
        msg = f"window_s = {window_s!r} is out of range; valid range is (0, inf) s."
        raise ValueError(msg)
    w = max(5, int(round(window_s / dt)))
    w += 1 - w % 2  # odd number of samples
    if w > n:
        w = n if n % 2 else n - 1
    med = ndimage.median_filter(pu, size=5, mode="nearest")
    from scipy import signal  # imported here: scipy.signal is slow to import

    smooth = signal.savgol_filter(med, window_length=w, polyorder=3, mode="interp")
    resid = pu - smooth
    noise = 1.4826 * float(np.median(np.abs(resid - np.median(resid))))
    return tu, smooth, noise, w * dt


def detect_fracture_onset(time_s, pressure_Pa, *, window_s: float | None = None,
                          min_prominence_Pa: float | None = None, noise_factor: float = 5.0,
                          relative_prominence: float = 0.02,
                          select: str = "first") -> FractureOnset:
    """Find the fracture-onset pressure P_inj^frac: the peak before the drop to the plateau.

    Method (robust to sensor noise and isolated spikes):

    1. resample the trace on a uniform grid (median time step) and smooth it with a 5-point
       median filter (removes spikes) and a cubic Savitzky--Golay filter of ``window_s``
       (default: the larger of 5 samples and 2 % of the record), which keeps the height of a
       peak wider than the window;
    2. estimate the noise sigma_n as 1.4826 MAD of the raw-minus-smoothed residual;
    3. find the peaks of the smoothed trace (:func:`scipy.signal.find_peaks`) whose prominence
       -- the drop to the higher of the minima on either side -- is at least
       max(``noise_factor`` sigma_n, ``relative_prominence`` x the trace's range,
       ``min_prominence_Pa``); noise wiggles on the ramp or the plateau do not qualify;
    4. take the first such peak (``select="first"``: bonds break at the first significant
       drop) or the highest one (``select="highest"``) and report the smoothed pressure there,
       refined by a parabola through the three samples around the peak.

    A trace that rises monotonically to its plateau (fingering) has no qualifying peak:
    ``found`` is False.

    Args:
        time_s: times [s].
        pressure_Pa: injection pressures P_inj [Pa].
        window_s: smoothing window [s].
        min_prominence_Pa: smallest prominence of the onset peak [Pa].
        noise_factor: prominence threshold in units of the noise sigma [-].
        relative_prominence: prominence threshold as a fraction of max(P) - min(P) [-].
        select: "first" or "highest".

    Returns:
        :class:`FractureOnset`. (The paper's section "Phase Diagram", Fig. 9c.)
    """
    if select not in ("first", "highest"):
        msg = f"select = {select!r} is not valid; choose one of first, highest."
        raise ValueError(msg)
    tu, smooth, noise, window = smooth_trace(time_s, pressure_Pa, window_s=window_s)
    span = float(np.ptp(smooth))
    threshold = max(noise_factor * noise, relative_prominence * span, min_prominence_Pa or 0.0)
    if threshold <= 0:
        threshold = np.finfo(float).tiny
    from scipy import signal

    peaks, props = signal.find_peaks(smooth, prominence=threshold)
    nan = math.nan
    if peaks.size == 0:
        return FractureOnset(found=False, time_s=nan, pressure_Pa=nan, prominence_Pa=nan,
                             noise_Pa=noise, threshold_Pa=threshold, window_s=window)
    k = 0 if select == "first" else int(np.argmax(smooth[peaks]))
    i = int(peaks[k])
    t_peak, p_peak = float(tu[i]), float(smooth[i])
    if 0 < i < smooth.size - 1:
        y0, y1, y2 = smooth[i - 1], smooth[i], smooth[i + 1]
        den = y0 - 2 * y1 + y2
        if den < 0:
            delta = 0.5 * (y0 - y2) / den
            t_peak = float(tu[i] + delta * (tu[1] - tu[0]))
            p_peak = float(y1 - 0.25 * (y0 - y2) * delta)
    return FractureOnset(found=True, time_s=t_peak, pressure_Pa=p_peak,
                         prominence_Pa=float(props["prominences"][k]), noise_Pa=noise,
                         threshold_Pa=threshold, window_s=window)
