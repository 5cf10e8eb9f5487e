"""Running one sweep case (in whichever process runs it): results or the recorded error."""

from __future__ import annotations

import platform
import time
import traceback
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from photoporo.parameters import Numerics, Parameters

from .runners import Runner


def _scalar(value: Any) -> Any:
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    if isinstance(value, np.ndarray) and value.ndim == 0:
        return _scalar(value.item())
    if isinstance(value, str):
        return value
    if isinstance(value, list | tuple) and all(isinstance(v, str) for v in value):
        return "; ".join(value)
    return None


def run_case(params: Parameters, numerics: Numerics, runner: Runner, keep_dataset: bool):
    """Run one case; never raises for an error of the runner.

    Warnings the runner emits are recorded (``warnings``: a list of "Category: message"),
    not printed, so a sweep on many processes does not flood the terminal.

    Returns:
        (record dict, Dataset or None). The record has ``status`` "ok" with ``results`` (the
        scalar entries of the runner's summary), or ``status`` "error" with ``error_type``,
        ``error_message`` and ``traceback``.
    """
    t0 = time.perf_counter()
    ds = None
    caught: list[warnings.WarningMessage] = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            out = runner(params, numerics)
        if isinstance(out, tuple):
            summary, ds = out
        else:
            summary = out
        if not isinstance(summary, Mapping):
            msg = f"runner returned {type(summary).__name__}, not a dict of results"
            raise TypeError(msg)
        res = {}
        for k, v in summary.items():
            sv = _scalar(v)
            if sv is not None:
                res[str(k)] = sv
        record = {"status": "ok", "results": res}
    except Exception as exc:  # noqa: BLE001 -- recorded, not swallowed
        record = {"status": "error", "error_type": type(exc).__name__,
                  "error_message": str(exc), "traceback": traceback.format_exc(limit=20)}
        ds = None
    record["warnings"] = list(dict.fromkeys(f"{w.category.__name__}: {w.message}"
                                            for w in caught))
    record["elapsed_s"] = time.perf_counter() - t0
    record["host"] = platform.node()
    return record, (ds if keep_dataset else None)
