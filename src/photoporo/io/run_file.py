"""A run's files: run.nc (netCDF, CF-1.10, zlib) and summary.json, written atomically.

:func:`read_run` checks the file against its folder's manifest
(:mod:`photoporo.io.results_folder`) and the Dataset with
:func:`photoporo.results.dataset.check_run`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from photoporo.checks.validation import check_input_file
from photoporo.io.files import write_atomic, write_json_atomic
from photoporo.io.results_folder import prepare_to_read, verify
from photoporo.results.dataset import check_run, summary

NETCDF_COMPRESSION = {"zlib": True, "complevel": 4}
"""The compression of every data variable in run files (lossless zlib, level 4)."""


def netcdf_encoding(ds: xr.Dataset) -> dict[str, dict[str, Any]]:
    """The netCDF encoding of :func:`write_run`: zlib on every data variable, and no
    ``_FillValue`` on the coordinates (CF 2.5.1: a coordinate has no missing values; xarray
    would otherwise give every float one of NaN)."""
    enc: dict[str, dict[str, Any]] = {name: dict(NETCDF_COMPRESSION) for name in ds.data_vars}
    enc.update({name: {"_FillValue": None} for name in ds.coords})
    return enc


_NON_FINITE_ATTRS = "non_finite_attributes"


def _encode_attrs(ds: xr.Dataset) -> xr.Dataset:
    """A shallow copy whose non-finite float attributes are listed in one JSON attribute.

    netCDF attributes hold no NaN or infinity (other readers choke on them); :func:`read_run`
    restores them.
    """
    bad = {k: ("NaN" if math.isnan(v) else ("Infinity" if v > 0 else "-Infinity"))
           for k, v in ds.attrs.items()
           if isinstance(v, float | np.floating) and not math.isfinite(v)}
    if not bad:
        return ds
    out = ds.copy(deep=False)
    out.attrs = {k: v for k, v in ds.attrs.items() if k not in bad}
    out.attrs[_NON_FINITE_ATTRS] = json.dumps(bad, sort_keys=True)
    return out


def write_run(ds: xr.Dataset, path: str | Path) -> Path:
    """Write a run to netCDF atomically (zlib-compressed), refusing NaN in any field."""
    for name, var in ds.data_vars.items():
        if not np.all(np.isfinite(var.values)):
            msg = f"refusing to write {path}: variable {name} holds NaN or infinity"
            raise ValueError(msg)
    ds = _encode_attrs(ds)
    encoding = netcdf_encoding(ds)
    return write_atomic(path, lambda p: ds.to_netcdf(p, engine="netcdf4", encoding=encoding))


def _open(path: Path) -> xr.Dataset:
    what = f"run = {str(path)!r}"
    check_input_file(path, what, f"a run.nc file (e.g. {path / 'run.nc'})"
                     if path.is_dir() else "a run.nc file")
    try:
        with xr.open_dataset(path) as ds:
            return ds.load()
    except PermissionError:
        raise
    except Exception as exc:  # netCDF4/HDF5/xarray errors: the file is not a run
        msg = (f"{what} is not a readable netCDF file ({type(exc).__name__}); give a run.nc "
               "written by photoporo simulate.")
        raise ValueError(msg) from None


def read_run(path: str | Path) -> xr.Dataset:
    """Read and check a run written by :func:`write_run`.

    Raises ValueError (one line) for a file that is missing, not netCDF, not a whole run, or
    that differs from the run its folder's manifest names (see :mod:`photoporo.io.results_folder`).
    """
    return check_run(open_run_file(path), f"run = {str(path)!r}")


def open_run_file(path: str | Path) -> xr.Dataset:
    """Load a netCDF file, checked against its folder's manifest, without
    :func:`~photoporo.results.dataset.check_run`.

    For readers that need only some of a run's variables.
    """
    path = Path(path)
    prepare_to_read(path.parent)
    ds = _open(path)
    if path.parent.joinpath("manifest.json").is_file():
        verify(path.parent, (path.name,))
    encoded = ds.attrs.pop(_NON_FINITE_ATTRS, None)
    if encoded is not None:
        try:
            ds.attrs.update({k: float(v) for k, v in json.loads(encoded).items()})
        except (ValueError, TypeError, AttributeError):
            msg = f"run = {str(path)!r}: attribute {_NON_FINITE_ATTRS} is not valid."
            raise ValueError(msg) from None
    return ds


#: what a null in summary.json means, by key
SUMMARY_NULL_MEANS = {
    "breakthrough_time_s": "no water reached R before t_end",
}


def write_summary(ds: xr.Dataset, path: str | Path, s: dict[str, Any] | None = None) -> Path:
    """Write :func:`~photoporo.results.dataset.summary` as strict JSON (a null says what it
    means under null_means).

    ``s``: the summary of ``ds`` if the caller has it already (it is then not computed again).
    """
    generic = "not a finite number"
    s = summary(ds) if s is None else s
    notes = {k: SUMMARY_NULL_MEANS.get(k, generic) for k in s}
    return write_json_atomic(path, s, null_means=notes)
