"""Injection-pressure traces: reading them, smoothing them, and the fracture-onset peak."""

from __future__ import annotations

import csv
import math
import re
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

MIN_TRACE_POINTS = 5
"""Fewest samples a pressure trace may have."""

_TIME_NAMES = ("time", "t")
_PRESSURE_NAMES = ("P_inj", "pressure", "P", "p")
_SIGMA_NAMES = ("sigma_P_inj", "P_inj_std", "P_inj_sigma", "sigma", "std", "sd", "P_std")
_SUFFIX = re.compile(r"^(?P<name>.+?)_(?P<unit>[A-Za-z]+)$")
_BRACKET = re.compile(r"^(?P<name>.+?)\s*\[(?P<unit>[^\]]+)\]$")


@lru_cache(maxsize=1)
def _units():
    import pint  # imported on first use (building the registry costs ~0.3 s)

    return pint.UnitRegistry()


def unit_factor(unit: str, dimension: str, *, what: str) -> float:
    """The factor converting ``unit`` to SI (``dimension`` "s" or "Pa"), via pint.

    Raises a one-line ValueError naming ``what`` when the unit is unknown or of another kind.
    """
    import pint

    ureg = _units()
    try:
        q = ureg.Quantity(1.0, unit)
        return float(q.to(dimension).magnitude)
    except (pint.errors.UndefinedUnitError, pint.errors.DimensionalityError, AttributeError,
            TypeError, ValueError, AssertionError):
        kind = "time (s, ms, min, h)" if dimension == "s" else "pressure (Pa, kPa, MPa, bar, psi)"
        msg = f"{what} = {unit!r} is not a unit of {kind}; give one of those."
        raise ValueError(msg) from None


def _split_unit(col: str) -> tuple[str, str | None]:
    """(name, unit) of a column header ``name_unit`` or ``name [unit]``."""
    m = _BRACKET.match(col.strip())
    if m:
        return m["name"].strip(), m["unit"].strip()
    m = _SUFFIX.match(col.strip())
    if m:
        return m["name"], m["unit"]
    return col.strip(), None


def _find_column(columns, names: tuple[str, ...], exclude: set[str]) -> str | None:
    for want in names:
        for col in columns:
            if col in exclude:
                continue
            name, unit = _split_unit(str(col))
            if unit is not None and name.lower() == want.lower():
                return str(col)
    return None


def _read_table(path: Path) -> pd.DataFrame:
    sep = "\t" if path.suffix.lower() in (".tsv", ".tab") else None
    try:
        return pd.read_csv(path, sep=sep, engine="python", comment="#", skip_blank_lines=True)
    except FileNotFoundError:
        msg = f"trace = {str(path)!r} does not exist; give the path of a CSV pressure trace."
        raise ValueError(msg) from None
    except IsADirectoryError:
        msg = f"trace = {str(path)!r} is a folder; give the path of a CSV pressure trace."
        raise ValueError(msg) from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, csv.Error,
            OSError) as exc:
        text = " ".join(str(exc).split())
        msg = f"trace = {str(path)!r} is not a readable CSV file: {text}."
        raise ValueError(msg) from None


def read_pressure_trace(path: str | Path, *, time_column: str | None = None,
                        pressure_column: str | None = None, sigma_column: str | None = None,
                        time_unit: str | None = None, pressure_unit: str | None = None,
                        strict: bool = True) -> pd.DataFrame:
    """Read an injection-pressure trace P_inj(t) from a CSV or TSV file, converted to SI.

    The format (docs/fitting.md): a header row, optional ``#`` comment lines, comma, semicolon
    or tab separated (``.tsv`` files: tab). Columns are found by name, with the unit in the
    header, as ``name_unit`` or ``name [unit]``:

    - time: ``t_s``, ``t_ms``, ``t_min``, ``time_s``, ``t [s]``, ...;
    - pressure: ``P_inj_Pa``, ``P_inj_kPa``, ``P_inj_psi``, ``P_inj_bar``, ``pressure_Pa``, ...;
    - optional standard deviation of the sensor: ``sigma_Pa``, ``sigma_kPa``, ``P_inj_std_kPa``,
      ... (the same kinds of units).

    Any unit pint knows is accepted (converted with pint). ``time_column``,
    ``pressure_column`` and ``sigma_column`` name the columns explicitly; ``time_unit`` and
    ``pressure_unit`` give the units when the header does not (default s and Pa).

    Args:
        path: the trace file.
        time_column, pressure_column, sigma_column: column names (default: found as above).
        time_unit, pressure_unit: units overriding the header's [pint unit strings].
        strict: check that the time increases strictly and every value is finite (a one-line
            ValueError naming the first bad row); ``False`` drops non-numeric rows and sorts by
            time instead (the lenient reading of ``phase-diagram tensile``).

    Returns:
        DataFrame with columns ``time_s`` [s], ``pressure_Pa`` [Pa] and, when given,
        ``sigma_Pa`` [Pa]; ``attrs`` holds the source name and the units read.
    """
    path = Path(path)
    raw = _read_table(path)
    raw.columns = [str(c).strip() for c in raw.columns]
    cols = list(raw.columns)
    dup = sorted({c for c in cols if cols.count(c) > 1}
                 | {c.rsplit(".", 1)[0] for c in cols  # pandas renames a repeat to NAME.1
                    if re.fullmatch(r".+\.\d+", c) and c.rsplit(".", 1)[0] in cols})
    if dup:
        msg = f"trace = {str(path)!r} has duplicated columns {', '.join(dup)}; name each once."
        raise ValueError(msg)
    sig = sigma_column or _find_column(cols, _SIGMA_NAMES, set())
    tcol = time_column or _find_column(cols, _TIME_NAMES, {sig} if sig else set())
    pcol = pressure_column or _find_column(cols, _PRESSURE_NAMES,
                                           {c for c in (sig, tcol) if c})
    for opt, col, kind in (("time_column", tcol, "time (t_s, t_ms, ...)"),
                           ("pressure_column", pcol, "pressure (P_inj_Pa, P_inj_kPa, ...)"),
                           ("sigma_column", sigma_column, "")):
        if col is None and kind:
            msg = (f"trace {path.name} has no {kind} column; columns present are "
                   f"{', '.join(cols)} (or give {opt}).")
            raise ValueError(msg)
        if col is not None and col not in cols:
            msg = (f"{opt} = {col!r} is not a column of {path.name}; valid columns are "
                   f"{', '.join(cols)}.")
            raise ValueError(msg)
    t_unit = time_unit or _split_unit(tcol)[1] or "s"
    p_unit = pressure_unit or _split_unit(pcol)[1] or "Pa"
    s_unit = (pressure_unit or _split_unit(sig)[1] or "Pa") if sig else None
    t_f = unit_factor(t_unit, "s", what="time unit")
    p_f = unit_factor(p_unit, "Pa", what="pressure unit")
    data = {"time_s": pd.to_numeric(raw[tcol], errors="coerce") * t_f,
            "pressure_Pa": pd.to_numeric(raw[pcol], errors="coerce") * p_f}
    if sig:
        data["sigma_Pa"] = (pd.to_numeric(raw[sig], errors="coerce")
                            * unit_factor(s_unit, "Pa", what="sigma unit"))
    out = pd.DataFrame(data)
    finite = np.isfinite(out.to_numpy(dtype=float)).all(axis=1)
    if strict:
        _check_strict(out, finite, raw, path, (tcol, pcol, sig))
    else:
        out = out[finite].sort_values("time_s", kind="stable").reset_index(drop=True)
    if len(out) < MIN_TRACE_POINTS:
        msg = (f"trace = {str(path)!r} has {len(out)} numeric rows; valid range is at least "
               f"{MIN_TRACE_POINTS} rows of time and pressure.")
        raise ValueError(msg)
    out.attrs.update({"source": path.name, "time_unit": t_unit, "pressure_unit": p_unit,
                      "sigma_unit": s_unit or ""})
    return out


def _check_strict(out: pd.DataFrame, finite: np.ndarray, raw: pd.DataFrame, path: Path,
                  columns) -> None:
    if not finite.all():
        row = int(np.flatnonzero(~finite)[0])
        vals = ", ".join(f"{c} = {raw[c].iloc[row]!r}" for c in columns if c)
        msg = (f"trace {path.name}: row {row + 1} holds a value that is not a finite number "
               f"({vals}); remove or fix it.")
        raise ValueError(msg)
    t = out["time_s"].to_numpy()
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        i = int(bad[0])
        msg = (f"trace {path.name}: time does not increase at row {i + 2} ({t[i + 1]:g} s after "
               f"{t[i]:g} s); valid traces have strictly increasing time.")
        raise ValueError(msg)
    if "sigma_Pa" in out and (out["sigma_Pa"] <= 0).any():
        row = int(np.flatnonzero(out["sigma_Pa"].to_numpy() <= 0)[0])
        msg = (f"trace {path.name}: sigma = {out['sigma_Pa'].iloc[row]:g} Pa in row {row + 1} is "
               "out of range; valid range is (0, inf) Pa.")
        raise ValueError(msg)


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
    from scipy import ndimage, signal  # imported here: both are slow to import

    med = ndimage.median_filter(pu, size=5, mode="nearest")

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
