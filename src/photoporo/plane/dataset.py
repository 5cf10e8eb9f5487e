"""The plane model's run as a self-describing xarray Dataset (run.nc on (t, r, theta)).

Fields at the output times: S_w, p, damage, the strains and effective stresses at the cell
centres (tension positive), delta sigma' (paper eq. 17, from the principal values), u_r on
(t, r_node, theta) (zero at the wall) and u_theta on (t, r, theta_face); the radial model's
scalar series (P_inj, the port hoop stress, dt) at every accepted step; the water and total
volume balances; the pattern metrics of the last output (:mod:`.metrics`) in the attributes.
The attributes also carry every key of the radial summary, so
:func:`photoporo.results.summary` reads a plane run too.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from .. import __version__
from ..model.guards import validity_messages
from ..parameters import Numerics, Parameters
from .damage import principal_max
from .metrics import pattern_metrics
from .run import PlaneRecord


def _var(dims, data, units: str, long_name: str) -> xr.Variable:
    return xr.Variable(dims, np.asarray(data, dtype=float), {"units": units,
                                                             "long_name": long_name})


def _unit(cls: type, name: str) -> str:
    return cls.__dataclass_fields__[name].metadata.get("unit", "")


def balances(rec: PlaneRecord):
    """Relative water and total-volume balance errors at the output times [-]."""
    prm, stp = rec.params, rec.stepper
    area, h = stp.grid.area, prm.h
    water, total = [], []
    for st in rec.outputs:
        V_inj = prm.Q * st.t
        if V_inj <= 0.0:
            water.append(0.0)
            total.append(0.0)
            continue
        V_sys = prm.c_sys * prm.V_sys * st.P
        zeta = prm.b * st.eps + st.p / prm.M
        water.append((V_inj - (V_sys - st.V_o_system) - st.V_w_stored - st.V_w_produced)
                     / V_inj)
        total.append((V_inj - V_sys - h * float(np.sum(area * zeta)) - st.V_w_produced
                      - st.V_o_produced) / V_inj)
    return np.array(water), np.array(total)


def to_plane_dataset(rec: PlaneRecord) -> xr.Dataset:
    """The Dataset of a plane run (see the module docstring)."""
    prm, stp = rec.params, rec.stepper
    g = stp.grid
    N, M, n = g.N, g.M, g.size
    outs = rec.outputs
    t = np.array([st.t for st in outs])
    S = np.array([st.S for st in outs])
    p = np.array([st.p for st in outs])
    d = np.array([st.d for st in outs])
    ur = np.zeros((len(outs), N + 1, M))
    ur[:, :N] = np.array([st.u[:n].reshape(N, M) for st in outs])
    ut = np.array([st.u[n:].reshape(N, M) for st in outs])
    strains = [stp.ops.strains(st.u) for st in outs]
    err = np.array([s[0].reshape(N, M) for s in strains])
    ett = np.array([s[1].reshape(N, M) for s in strains])
    gam = np.array([s[2].reshape(N, M) for s in strains])
    sig = [stp.effective_stresses(st) for st in outs]
    srr = np.array([s[0].reshape(N, M) for s in sig])
    stt = np.array([s[1].reshape(N, M) for s in sig])
    srt = np.array([s[2].reshape(N, M) for s in sig])
    s1 = principal_max(srr, stt, srt)
    s2 = srr + stt - s1
    # delta sigma' from the principal values, with the paper's sign rule on (hoop, radial)
    dsig = np.where(np.abs(stt) > np.abs(srr), 1.0, -1.0) * (s1 - s2)
    water, total = balances(rec)
    ts = np.array(rec.series_t)
    cell = ("t", "r", "theta")
    data = {
        "S_w": _var(cell, S, "1", "water saturation"),
        "p": _var(cell, p, "Pa", "pore pressure"),
        "damage": _var(cell, d, "1", "phase-field damage"),
        "u_r": _var(("t", "r_node", "theta"), ur, "m", "radial displacement (radial faces)"),
        "u_theta": _var(("t", "r", "theta_face"), ut, "m",
                        "angular displacement (angular faces)"),
        "eps_kk": _var(cell, err + ett, "1", "volumetric strain (cell)"),
        "eps_rr": _var(cell, err, "1", "radial strain"),
        "eps_tt": _var(cell, ett, "1", "hoop strain"),
        "gamma_rt": _var(cell, gam, "1", "engineering shear strain (mean of the corners)"),
        "sigma_rr_eff": _var(cell, srr, "Pa", "radial effective stress (tension +)"),
        "sigma_tt_eff": _var(cell, stt, "Pa", "hoop effective stress (tension +)"),
        "sigma_rt_eff": _var(cell, srt, "Pa", "shear effective stress"),
        "delta_sigma_eff": _var(cell, dsig, "Pa",
                                "principal effective stress difference, signed + where the "
                                "hoop component dominates (paper eq. 17)"),
        "P_inj": _var(("t",), [st.P for st in outs], "Pa", "injection pressure"),
        "water_balance_error": _var(("t",), water, "1", "relative water volume balance error"),
        "volume_balance_error": _var(("t",), total, "1",
                                     "relative total (water + oil) volume balance error"),
        "V_w_produced": _var(("t",), [st.V_w_produced for st in outs], "m3",
                             "cumulative water volume produced at R"),
        "V_o_produced": _var(("t",), [st.V_o_produced for st in outs], "m3",
                             "cumulative oil volume produced at R"),
        "P_inj_series": _var(("t_series",), rec.series_P, "Pa",
                             "injection pressure at every accepted step"),
        "sigma_tt_eff_port_series": _var(("t_series",), rec.series_hoop, "Pa",
                                         "largest hoop effective stress at r0 over theta"),
        "dt_series": _var(("t_series",), rec.series_dt, "s", "accepted time step"),
        "S_w_outlet_series": _var(("t_series",), rec.series_S_out, "1",
                                  "largest S_w of the wall ring"),
    }
    coords = {
        "t": ("t", pd.Index(t), {"units": "s", "long_name": "time", "axis": "T"}),
        "r": ("r", pd.Index(g.radial.r), {"units": "m", "long_name": "radius of cell centres"}),
        "r_node": ("r_node", pd.Index(g.radial.r_node), {"units": "m",
                                                         "long_name": "radius of nodes"}),
        "theta": ("theta", pd.Index(g.theta), {"units": "rad",
                                               "long_name": "angle of cell centres"}),
        "theta_face": ("theta_face", pd.Index(g.theta_face),
                       {"units": "rad", "long_name": "angle of angular faces"}),
        "t_series": ("t_series", pd.Index(ts), {"units": "s",
                                                "long_name": "time of accepted steps"}),
    }
    ds = xr.Dataset(data, coords=coords)
    i_peak = int(np.argmax(rec.series_P))
    i_hoop = int(np.argmax(rec.series_hoop))
    last = outs[-1]
    metrics = pattern_metrics(g, last.S, last.d, S_wc=prm.S_wc)
    attrs: dict[str, Any] = {
        "Conventions": "CF-1.10",
        "title": "photoporo plane (r, theta) two-phase poroelastic injection run",
        "geometry": "plane",
        "photoporo_version": __version__,
        "parameters": json.dumps(prm.to_dict()),
        "numerics": json.dumps(rec.numerics.to_dict()),
        "parameter_units": json.dumps({k: _unit(Parameters, k) for k in prm.to_dict()}),
        "numerics_units": json.dumps({k: _unit(Numerics, k) for k in rec.numerics.to_dict()}),
        "breakthrough_time_s": rec.breakthrough_time,
        "peak_P_inj_Pa": float(rec.series_P[i_peak]),
        "peak_P_inj_time_s": float(ts[i_peak]),
        "max_hoop_effective_stress_Pa": float(rec.series_hoop[i_hoop]),
        "max_hoop_effective_stress_time_s": float(ts[i_hoop]),
        "water_balance_relative_error": float(np.max(np.abs(water))),
        "volume_balance_relative_error": float(np.max(np.abs(total))),
        "cells": N, "cells_theta": M, "steps": rec.steps,
        "rejected_steps": rec.rejected_steps, "coupling_iterations": rec.coupling_iterations,
        "newton_iterations": rec.newton_iterations, "wall_time_s": rec.wall_time,
        # tracked after every accepted step by the loop (:class:`.run.PlaneControl`)
        "min_phi_eff": rec.min_phi_eff, "min_phi_eff_time_s": rec.min_phi_eff_where[0],
        "min_phi_eff_r_m": rec.min_phi_eff_where[1],
        "max_abs_strain": rec.max_abs_strain,
        "max_abs_strain_time_s": rec.max_abs_strain_where[0],
        "max_abs_strain_r_m": rec.max_abs_strain_where[1],
        "q_tilde": prm.q_tilde, "T_pe_s": prm.T_pe,
        "damage_decreased": int(rec.d_decreased),
        "pattern_fracturing": int(metrics["pattern"] == "fracturing"),
        **{f"pattern_{k}" if k != "pattern" else "pattern": v for k, v in metrics.items()},
    }
    for name, value in prm.to_dict().items():
        attrs[name] = value if not isinstance(value, type(None)) else math.nan
    ds.attrs.update(attrs)
    warn = validity_messages(rec.min_phi_eff, rec.min_phi_eff_where, rec.max_abs_strain,
                             rec.max_abs_strain_where, rec.numerics.strain_warning)
    ds.attrs["validity_warnings"] = "\n".join(warn)  # one message a line; "" if none
    ds.attrs["validity_warning_count"] = len(warn)
    return ds


#: the plane keys :func:`photoporo.results.summary` adds for a plane run
PLANE_SUMMARY_KEYS = ("geometry", "pattern", "pattern_invaded_area_m2",
                      "pattern_invaded_fraction", "pattern_finger_count",
                      "pattern_fractal_dimension", "pattern_fracture_length_m",
                      "pattern_fracturing", "volume_balance_relative_error", "cells_theta")
