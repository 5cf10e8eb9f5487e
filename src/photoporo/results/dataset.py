"""The xarray Dataset of a run: fields, derived quantities, CF attributes, checks, summary.

Built from the time loop's record by :func:`to_dataset`; written and read as netCDF by
:mod:`photoporo.io.run_file`. Nothing here touches a file.
"""

from __future__ import annotations

import json
import math
from datetime import UTC, datetime
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from photoporo import __version__
from photoporo.constitutive import delta_sigma_eff, effective_stresses, hoop_stress_at_port
from photoporo.dataclass_fields import from_mapping
from photoporo.model.controller import RunRecord
from photoporo.model.guards import validity_messages
from photoporo.parameters import Numerics, Parameters

SUMMARY_KEYS = (
    "breakthrough_time_s",
    "peak_P_inj_Pa",
    "peak_P_inj_time_s",
    "max_hoop_effective_stress_Pa",
    "water_balance_relative_error",
    "cells",
    "steps",
    "wall_time_s",
)


def _var(dims, data, units: str, long_name: str) -> xr.Variable:
    return xr.Variable(dims, np.asarray(data, dtype=float),
                       attrs={"units": units, "long_name": long_name})


def to_dataset(rec: RunRecord) -> xr.Dataset:
    """Turn the time loop's record into a self-describing Dataset."""
    prm, grid = rec.params, rec.grid
    lam, G, b, M = prm.lam, prm.G, prm.b, prm.M
    rn, rc, V = grid.r_node, grid.r, grid.volume
    t = np.array(rec.out_t)
    u = np.array(rec.out_u)
    p = np.array(rec.out_p)
    S = np.array(rec.out_S)
    P = np.array(rec.out_P)
    eps_kk, eps_rr, eps_tt = grid.strains(u)
    s_rr, s_tt = effective_stresses(eps_kk, eps_rr, eps_tt, lam, G)
    phi_eff = prm.phi + b * eps_kk + p / M
    two_pi_h = 2.0 * math.pi * prm.h
    V_w_pack0 = two_pi_h * prm.phi * prm.S_wi * V.sum()
    V_w_pore = two_pi_h * (V * phi_eff * S).sum(axis=1)
    V_w_pack = V_w_pack0 + np.array(rec.out_Vst)
    V_inj = prm.Q * t
    # the injection system holds c_sys V_sys P_inj of extra fluid; the oil that flowed back
    # into it through the port (backflow, upwind: the first cell's oil) stays there
    V_os = np.array(rec.out_Vos) if len(rec.out_Vos) == len(t) else np.zeros_like(t)
    V_sys = prm.c_sys * prm.V_sys * P - V_os
    V_wp = np.array(rec.out_Vwp)
    V_op = np.array(rec.out_Vop)
    with np.errstate(invalid="ignore", divide="ignore"):
        balance = np.where(V_inj > 0,
                           (V_inj - V_sys - (V_w_pack - V_w_pack0) - V_wp) / np.where(
                               V_inj > 0, V_inj, 1.0), 0.0)
    hoop_port = hoop_stress_at_port(eps_kk[:, 0], p[:, 0], P, lam, G, b)
    ts = np.array(rec.series_t)

    data_vars = {
        "p": _var(("t", "r"), p, "Pa", "pore pressure"),
        "S_w": _var(("t", "r"), S, "1", "water saturation"),
        "u_r": _var(("t", "r_node"), u, "m", "radial displacement"),
        "eps_kk": _var(("t", "r"), eps_kk, "1", "volumetric strain (cell average)"),
        "eps_rr": _var(("t", "r"), eps_rr, "1", "radial strain"),
        "eps_tt": _var(("t", "r"), eps_tt, "1", "hoop strain"),
        "sigma_rr_eff": _var(("t", "r"), s_rr, "Pa", "radial effective stress (tension +)"),
        "sigma_tt_eff": _var(("t", "r"), s_tt, "Pa", "hoop effective stress (tension +)"),
        "delta_sigma_eff": _var(("t", "r"), delta_sigma_eff(s_rr, s_tt), "Pa",
                                "signed principal effective stress difference (paper eq. 17)"),
        "phi_eff": _var(("t", "r"), phi_eff, "1", "Biot pore volume phi + b eps_kk + p/M"),
        "P_inj": _var(("t",), P, "Pa", "injection pressure"),
        "sigma_tt_eff_port": _var(("t",), hoop_port, "Pa",
                                  "hoop effective stress at the injection port r0"),
        "V_w_injected": _var(("t",), V_inj, "m3", "cumulative water volume pumped (Q t)"),
        "V_w_system": _var(("t",), V_sys, "m3",
                           "water volume stored by the injection system, c_sys V_sys P_inj "
                           "less the oil that flowed back into it (V_o_system)"),
        "V_o_system": _var(("t",), V_os, "m3",
                           "oil volume that flowed back into the injection system through r0"),
        "V_w_pack": _var(("t",), V_w_pack, "m3",
                         "water volume in the pack, as the model's water equation counts it"),
        "V_w_pore": _var(("t",), V_w_pore, "m3",
                         "Biot pore water: sum of (phi + b eps_kk + p/M) S_w dV (equals "
                         "V_w_pack for water_storage='conservative')"),
        "V_w_produced": _var(("t",), V_wp, "m3", "cumulative water volume produced at R"),
        "V_o_produced": _var(("t",), V_op, "m3", "cumulative oil volume produced at R"),
        "water_balance_error": _var(("t",), balance, "1",
                                    "relative water volume balance error"),
        "P_inj_series": _var(("t_series",), rec.series_P, "Pa",
                             "injection pressure at every accepted step"),
        "sigma_tt_eff_port_series": _var(("t_series",), rec.series_hoop, "Pa",
                                         "hoop effective stress at r0 at every accepted step"),
        "dt_series": _var(("t_series",), rec.series_dt, "s", "accepted time step"),
    }
    # pandas indexes, not arrays: xarray then has nothing to convert, and does not import pint
    # (~0.2 s, to look for pint arrays) when the Dataset is built
    coords = {
        # t is the time since the start of injection, a duration: CF's standard_name "time"
        # (and axis T) would need units "s since <a calendar date>", which an experiment's
        # clock does not have, so neither is given (a CF checker accepts a plain "s")
        "t": ("t", pd.Index(t), {"units": "s", "long_name": "time since the start of injection"}),
        "r": ("r", pd.Index(rc), {"units": "m", "long_name": "radius of cell centres"}),
        "r_node": ("r_node", pd.Index(rn), {"units": "m", "long_name": "radius of nodes"}),
        "t_series": ("t_series", pd.Index(ts), {
            "units": "s", "long_name": "time of accepted steps since the start of injection"}),
    }
    ds = xr.Dataset(data_vars, coords=coords)
    i_peak = int(np.argmax(rec.series_P))
    i_hoop = int(np.argmax(rec.series_hoop))
    attrs: dict[str, Any] = {
        **_cf_global_attrs(),
        "title": "photoporo radial two-phase poroelastic injection run",
        "photoporo_version": __version__,
        "parameters": json.dumps(prm.to_dict()),
        "numerics": json.dumps(rec.numerics.to_dict()),
        "parameter_units": json.dumps({n: udunits(_field_unit(Parameters, n))
                                       for n in prm.to_dict()}),
        "numerics_units": json.dumps({n: udunits(_field_unit(Numerics, n))
                                      for n in rec.numerics.to_dict()}),
        "breakthrough_time_s": rec.breakthrough_time,
        "peak_P_inj_Pa": float(rec.series_P[i_peak]),
        "peak_P_inj_time_s": float(ts[i_peak]),
        "max_hoop_effective_stress_Pa": float(rec.series_hoop[i_hoop]),
        "max_hoop_effective_stress_time_s": float(ts[i_hoop]),
        "water_balance_relative_error": float(np.max(np.abs(balance))),
        "cells": grid.cells,
        "steps": rec.steps,
        "rejected_steps": rec.rejected_steps,
        "coupling_iterations": rec.coupling_iterations,
        "newton_iterations": rec.newton_iterations,
        "wall_time_s": rec.wall_time,
        "kernel_load_s": rec.kernel_load_s,
        "min_phi_eff": rec.min_phi_eff,
        "min_phi_eff_time_s": rec.min_phi_eff_where[0],
        "min_phi_eff_r_m": rec.min_phi_eff_where[1],
        "max_abs_strain": rec.max_abs_strain,
        "max_abs_strain_time_s": rec.max_abs_strain_where[0],
        "max_abs_strain_r_m": rec.max_abs_strain_where[1],
        "q_tilde": prm.q_tilde,
        "T_pe_s": prm.T_pe,
    }
    for name, value in prm.to_dict().items():
        if value is None:  # a default derived per case (null in the "parameters" JSON):
            value = getattr(prm, f"{name}_value", "")  # the value the run used, if defined
        attrs[name] = value
        attrs[f"{name}_units"] = udunits(_field_unit(Parameters, name))
    ds.attrs.update(attrs)
    if rec.numerics.mechanics == "finite-strain":
        from photoporo.results.finite_strain_fields import add_finite_strain_fields
        ds = add_finite_strain_fields(ds, rec)
    warn = validity_warnings(ds)
    ds.attrs["validity_warnings"] = "\n".join(warn)  # one message a line; "" if none
    ds.attrs["validity_warning_count"] = len(warn)
    return ds


def _field_unit(cls: type, name: str) -> str:
    from photoporo.units import field_unit

    return field_unit(cls, name)


_UDUNITS = {"m^3/s": "m3 s-1", "m^2": "m2", "m^3": "m3", "1/Pa": "Pa-1", "Pa s": "Pa s",
}


def udunits(unit: str) -> str:
    """A field's unit as a CF (UDUNITS) string: ``"m^3/s"`` -> ``"m3 s-1"``."""
    return _UDUNITS.get(unit, unit)


def _cf_global_attrs() -> dict[str, str]:
    """The CF-1.10 global attributes: Conventions, history, source, references."""
    now = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    return {
        "Conventions": "CF-1.10",
        "history": f"{now} created by photoporo {__version__} (photoporo.simulate)",
        "source": f"photoporo {__version__}: radial two-phase poroelastic continuum model "
                  "(finite volumes, backward Euler)",
        "references": "Meng, Li & Juanes, Crossover from viscous fingering to fracturing in "
                      "cohesive wet granular media: a photoporomechanics study, Soft Matter",
    }


def parameters_of(ds: xr.Dataset) -> Parameters:
    """The Parameters a run was made with."""
    return from_mapping(Parameters, json.loads(ds.attrs["parameters"]))


def numerics_of(ds: xr.Dataset) -> Numerics:
    """The Numerics a run was made with."""
    d = json.loads(ds.attrs["numerics"])
    if d.get("output_times") is not None:
        d["output_times"] = tuple(d["output_times"])
    return from_mapping(Numerics, d)


def summary(ds: xr.Dataset) -> dict[str, Any]:
    """Scalar results of a run (SI units; keys carry the unit)."""
    out = {k: ds.attrs[k] for k in SUMMARY_KEYS}
    for k in ("max_hoop_effective_stress_time_s", "rejected_steps", "min_phi_eff",
              "min_phi_eff_time_s", "min_phi_eff_r_m", "max_abs_strain", "max_abs_strain_time_s",
              "max_abs_strain_r_m", "q_tilde", "T_pe_s", "photoporo_version"):
        out[k] = ds.attrs[k]
    out["kernel_load_s"] = ds.attrs.get("kernel_load_s", 0.0)  # not in runs before 2026-12
    K = parameters_of(ds).K
    out["max_hoop_effective_stress_over_K"] = out["max_hoop_effective_stress_Pa"] / K
    out["validity_warnings"] = validity_warnings(ds)
    if ds.attrs.get("geometry") == "plane":  # the two-dimensional model's pattern and metrics
        from ..plane.dataset import PLANE_SUMMARY_KEYS

        out.update({k: ds.attrs[k] for k in PLANE_SUMMARY_KEYS})
    return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in out.items()}


BALANCE_WARNING = 1e-8  # relative water-balance error above which the summary warns


def validity_warnings(ds: xr.Dataset) -> list[str]:
    """One-line warnings of a run: outside the model's range, or a water balance that fails."""
    num = numerics_of(ds)
    err = ds.attrs["water_balance_relative_error"]
    balance = [] if not err > BALANCE_WARNING else [
        f"WATER BALANCE FAILS: relative error {err:.3g} > {BALANCE_WARNING:g}; the water "
        "volumes of this run are not to be trusted (please report it)"]
    return balance + validity_messages(
        ds.attrs["min_phi_eff"], (ds.attrs["min_phi_eff_time_s"], ds.attrs["min_phi_eff_r_m"]),
        ds.attrs["max_abs_strain"],
        (ds.attrs["max_abs_strain_time_s"], ds.attrs["max_abs_strain_r_m"]),
        num.strain_warning)


#: what :func:`check_run` (and so :func:`photoporo.io.run_file.read_run`) needs of a file
#: (variables, coordinates and attributes)
REQUIRED_VARIABLES = ("p", "S_w", "u_r", "eps_kk", "delta_sigma_eff", "P_inj", "P_inj_series",
                      "sigma_tt_eff_port_series")
REQUIRED_COORDS = ("t", "r", "r_node", "t_series")
REQUIRED_ATTRS = ("parameters", "numerics", "R", "K", *SUMMARY_KEYS,
                  "max_hoop_effective_stress_time_s", "rejected_steps", "min_phi_eff",
                  "min_phi_eff_time_s", "min_phi_eff_r_m", "max_abs_strain",
                  "max_abs_strain_time_s", "max_abs_strain_r_m", "q_tilde", "T_pe_s",
                  "photoporo_version")
def check_run(ds: xr.Dataset, what: str = "run") -> xr.Dataset:
    """Refuse a Dataset that is not a whole photoporo run (ValueError naming what is wrong)."""
    missing = [n for n in REQUIRED_COORDS if n not in ds.coords]
    missing += [n for n in REQUIRED_VARIABLES if n not in ds.data_vars]
    if missing:
        msg = (f"{what} lacks the variables {', '.join(missing)}; give a run.nc written by "
               "photoporo simulate.")
        raise ValueError(msg)
    missing = [n for n in REQUIRED_ATTRS if n not in ds.attrs]
    if missing:
        msg = (f"{what} lacks the attributes {', '.join(missing)}; give a run.nc written by "
               "photoporo simulate.")
        raise ValueError(msg)
    if ds.sizes["t"] == 0 or ds.sizes["t_series"] == 0 or ds.sizes["r"] < 2:
        msg = (f"{what} holds {ds.sizes['t']} output times, {ds.sizes['t_series']} steps and "
               f"{ds.sizes['r']} cells; valid is at least one of each and 2 cells.")
        raise ValueError(msg)
    for name in (*REQUIRED_COORDS, *REQUIRED_VARIABLES):
        values = np.asarray(ds[name].values)
        if values.dtype.kind not in "fiu" or not np.all(np.isfinite(values)):
            msg = (f"{what}: {name} holds values that are not finite numbers (NaN or "
                   "infinity); photoporo never writes those, give a run.nc it wrote.")
            raise ValueError(msg)
    try:
        parameters_of(ds)
        numerics_of(ds)
    except (ValueError, TypeError, KeyError, AttributeError) as exc:
        msg = f"{what}: its parameters or numerics attribute is not valid ({exc})"
        raise ValueError(msg.rstrip(".") + ".") from None
    return ds
