"""Experiment tables: SI columns, classification by the crossover, tensile strengths."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from photoporo.parameters import ML_PER_MIN, Parameters
from photoporo.phase.crossover import crossover, paper_crossover
from photoporo.phase.groups import capillary_number, q_tilde
from photoporo.phase.laws import (
    PAPER_LINEAR_ALPHA,
    PAPER_LINEAR_BETA,
    PAPER_POWER_A,
    PAPER_POWER_B,
    PARTICLE_DIAMETER,
    REGIMES,
    SILICONE_OIL_DENSITY,
    TYPICAL_INTERFACIAL_TENSION,
)
from photoporo.phase.traces import detect_fracture_onset, read_pressure_trace

_ETA_COLUMNS = {"eta_o_Pa_s": 1.0, "eta_o_kcSt": None}
_Q_COLUMNS = {"Q_m3_s": 1.0, "Q_mL_min": ML_PER_MIN}
_C_COLUMNS = {"C": 1.0, "C_fraction": 1.0, "C_percent": 0.01}


def _pick(df: pd.DataFrame, options: dict[str, float | None], what: str, source: str) -> str:
    found = [c for c in options if c in df.columns]
    if len(found) != 1:
        problem = "has none" if not found else f"has several ({', '.join(found)})"
        msg = (f"{source} {problem} of the {what} columns; give exactly one of "
               f"{', '.join(options)} (columns present: {', '.join(map(str, df.columns))}).")
        raise ValueError(msg)
    return found[0]


def _numeric_column(df: pd.DataFrame, col: str, source: str, *, positive: bool) -> np.ndarray:
    rng = "(0, inf)" if positive else "[0, inf)"
    # a column of true/false reads as booleans, which to_numeric would take as 1.0 and 0.0
    is_bool = df[col].map(lambda x: isinstance(x, bool | np.bool_)).to_numpy(dtype=bool)
    if is_bool.any():
        row = int(np.flatnonzero(is_bool)[0])
        msg = (f"{col} = {bool(df[col].iloc[row])!r} in row {row + 1} of {source} is not a "
               f"number; valid range is {rng}.")
        raise ValueError(msg)
    v = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=float)
    bad = ~np.isfinite(v) | ((v <= 0) if positive else (v < 0))
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        value = df[col].iloc[row]
        value = value.item() if isinstance(value, np.generic) else value
        msg = (f"{col} = {value!r} in row {row + 1} of {source} is out of range; "
               f"valid range is {rng}.")
        raise ValueError(msg)
    return v


def normalise_regime(value: Any) -> str:
    """Map an observed-regime label to ``fingering`` or ``fracturing``."""
    s = str(value).strip().lower().replace("_", " ").replace("-", " ")
    if s in ("fingering", "viscous fingering", "finger", "vf", "0", "no", "false"):
        return "fingering"
    if s in ("fracturing", "fracture", "fractures", "fracturing with leak off", "f", "1", "yes",
             "true"):
        return "fracturing"
    msg = (f"regime = {value!r} is not valid; choose one of fingering, fracturing "
           "(also: viscous fingering, fracture).")
    raise ValueError(msg)


def standardise_experiments(table: pd.DataFrame, *, source: str = "the experiments table",
                            oil_density_kg_m3: float = SILICONE_OIL_DENSITY,
                            require_regime: bool = True) -> pd.DataFrame:
    """Convert a table of experiments to SI columns.

    Accepted input columns (units in the header; exactly one of each group):

    - oil viscosity: ``eta_o_Pa_s`` [Pa s] or ``eta_o_kcSt`` [kcSt, converted with
      ``oil_density_kg_m3``];
    - injection rate: ``Q_m3_s`` [m^3/s] or ``Q_mL_min`` [mL/min];
    - polymer content: ``C`` or ``C_fraction`` [-] (0.012 for 1.2 %) or ``C_percent`` [%];
    - observed regime: ``regime`` (``fingering`` or ``fracturing``), when required.

    Other columns (e.g. ``name``) are kept.

    Returns:
        The table with columns ``eta_o_Pa_s``, ``Q_m3_s``, ``C`` [-] (and ``regime``) added
        or overwritten, marked in ``attrs`` so that standardising it again returns it as is.
    """
    df = table.copy()
    if table.attrs.get("photoporo_standardised"):
        return df
    ce = _pick(df, _ETA_COLUMNS, "oil-viscosity", source)
    cq = _pick(df, _Q_COLUMNS, "flow-rate", source)
    cc = _pick(df, _C_COLUMNS, "polymer-content", source)
    eta = _numeric_column(df, ce, source, positive=True)
    if ce == "eta_o_kcSt":
        eta = eta * 1.0e-3 * oil_density_kg_m3
    Q = _numeric_column(df, cq, source, positive=True) * _Q_COLUMNS[cq]
    C = _numeric_column(df, cc, source, positive=False) * _C_COLUMNS[cc]
    if np.any(C >= 1):
        msg = (f"{cc} = {C.max() / _C_COLUMNS[cc]:g} in {source} is out of range; valid range is "
               f"[0, 1) as a fraction (use the column C_percent for percentages).")
        raise ValueError(msg)
    df["eta_o_Pa_s"], df["Q_m3_s"], df["C"] = eta, Q, C
    if require_regime:
        if "regime" not in df.columns:
            msg = (f"{source} has no regime column; add a column regime with values fingering "
                   f"or fracturing (columns present: {', '.join(map(str, table.columns))}).")
            raise ValueError(msg)
        df["regime"] = [normalise_regime(v) for v in df["regime"]]
    df.attrs["photoporo_standardised"] = True
    return df


def read_experiments(path: str | Path, **kwargs: Any) -> pd.DataFrame:
    """Read a CSV table of experiments and convert it with :func:`standardise_experiments`."""
    path = Path(path)
    try:
        table = pd.read_csv(path)
    except FileNotFoundError:
        msg = f"experiments = {str(path)!r} does not exist; give the path of a CSV table."
        raise ValueError(msg) from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        msg = f"experiments = {str(path)!r} is not a readable CSV file: {exc}."
        raise ValueError(msg) from None
    return standardise_experiments(table, source=path.name, **kwargs)


def classify(table: pd.DataFrame, *, fit_lin=(PAPER_LINEAR_ALPHA, PAPER_LINEAR_BETA),
             fit_pow=(PAPER_POWER_A, PAPER_POWER_B), law: str = "fits",
             params: Parameters | None = None,
             gamma_N_m: float = TYPICAL_INTERFACIAL_TENSION,
             d_m: float = PARTICLE_DIAMETER) -> pd.DataFrame:
    """Predict fingering or fracturing for each experiment (Fig. 10).

    Fracturing is predicted when q~ >= q~*(C), with q~* from ``crossover(C, fit_lin,
    fit_pow)`` (``law="fits"``) or the paper's printed (38.67 C + 0.51)^6.0
    (``law="paper"``).

    Args:
        table: experiments in any form :func:`standardise_experiments` accepts.
        fit_lin, fit_pow: the two laws (fits or coefficient tuples); default the paper's.
        law: "fits" or "paper".
        params: supplies k0, M, R for q~ and h, R for Ca* (default the paper's Table 1).
        gamma_N_m: interfacial tension for Ca* [N/m].
        d_m: particle diameter for Ca* [m].

    Returns:
        The standardised table with added columns ``q_tilde`` [-], ``q_tilde_crossover`` [-],
        ``predicted`` (fingering/fracturing), ``correct`` (bool, when ``regime`` is present)
        and ``Ca_star`` [-].
    """
    if law not in ("fits", "paper"):
        msg = f"law = {law!r} is not valid; choose one of fits, paper."
        raise ValueError(msg)
    params = params or Parameters.paper()
    df = standardise_experiments(table, require_regime="regime" in table.columns)
    df["q_tilde"] = q_tilde(df["eta_o_Pa_s"], df["Q_m3_s"], params.k0, params.M, params.R)
    if law == "paper":
        df["q_tilde_crossover"] = paper_crossover(df["C"].to_numpy())
    else:
        df["q_tilde_crossover"] = crossover(df["C"].to_numpy(), fit_lin, fit_pow)
    df["predicted"] = np.where(df["q_tilde"] >= df["q_tilde_crossover"], "fracturing",
                               "fingering")
    if "regime" in df.columns:
        df["correct"] = df["predicted"] == df["regime"]
    df["Ca_star"] = [capillary_number(e, q, 2 * params.R, gamma_N_m, params.h, d_m)
                     for e, q in zip(df["eta_o_Pa_s"], df["Q_m3_s"], strict=True)]
    return df


def confusion_table(classified: pd.DataFrame) -> pd.DataFrame:
    """Counts of observed (rows) against predicted (columns) regimes, with totals.

    Rows and columns are always ``fingering`` and ``fracturing`` (then ``total``).
    """
    obs = pd.Categorical(classified["regime"], categories=REGIMES)
    pred = pd.Categorical(classified["predicted"], categories=REGIMES)
    table = pd.crosstab(obs, pred, rownames=["observed"], colnames=["predicted"], dropna=False,
                        margins=True, margins_name="total")
    return table.reindex(index=[*REGIMES, "total"], columns=[*REGIMES, "total"], fill_value=0)


def accuracy(classified: pd.DataFrame) -> float:
    """Fraction of experiments whose predicted regime is the observed one [-]."""
    return float((classified["predicted"] == classified["regime"]).mean())


# ---- tensile strength from experiments ---------------------------------------------------
def tensile_strengths(table: pd.DataFrame, *, K_Pa: float, base_dir: str | Path = ".",
                      trace_column: str = "trace", time_column: str = "time_s",
                      pressure_column: str = "pressure_Pa", **onset_options: Any,
                      ) -> pd.DataFrame:
    """Fracture-onset pressure and sigma~'_c = P_inj^frac / K for each experiment (Fig. 9c).

    Args:
        table: one row per experiment, with a column ``trace_column`` (path of its pressure
            trace CSV, relative to ``base_dir``) and a polymer-content column (``C``,
            ``C_fraction`` or ``C_percent``).
        K_Pa: drained bulk modulus K [Pa].
        base_dir: folder the trace paths are relative to.
        trace_column, time_column, pressure_column: column names.
        **onset_options: passed to :func:`detect_fracture_onset`.

    Returns:
        The table with ``C`` [-], ``onset_found``, ``onset_time_s`` [s], ``P_inj_frac_Pa`` [Pa],
        ``prominence_Pa`` [Pa], ``noise_Pa`` [Pa] and ``sigma_tilde_c`` [-].
    """
    if not (math.isfinite(K_Pa) and K_Pa > 0):
        msg = f"K = {K_Pa!r} Pa is out of range; valid range is (0, inf) Pa."
        raise ValueError(msg)
    if trace_column not in table.columns:
        msg = (f"trace_column = {trace_column!r} is not a column of the tensile table; valid "
               f"columns are {', '.join(map(str, table.columns))}.")
        raise ValueError(msg)
    df = table.copy()
    cc = _pick(df, _C_COLUMNS, "polymer-content", "the tensile table")
    df["C"] = _numeric_column(df, cc, "the tensile table", positive=False) * _C_COLUMNS[cc]
    rows = []
    for trace in df[trace_column]:
        tr = read_pressure_trace(Path(base_dir) / str(trace), time_column=time_column,
                                 pressure_column=pressure_column, strict=False)
        on = detect_fracture_onset(tr["time_s"], tr["pressure_Pa"], **onset_options)
        rows.append({"onset_found": on.found, "onset_time_s": on.time_s,
                     "P_inj_frac_Pa": on.pressure_Pa, "prominence_Pa": on.prominence_Pa,
                     "noise_Pa": on.noise_Pa})
    extra = pd.DataFrame(rows, index=df.index)
    df = pd.concat([df, extra], axis=1)
    df["sigma_tilde_c"] = df["P_inj_frac_Pa"] / K_Pa
    return df
