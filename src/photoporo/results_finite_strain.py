"""The finite-strain fields of a run's Dataset: current radius, J, porosity n, permeability k.

Called by :func:`photoporo.results.to_dataset` for ``mechanics = "finite-strain"`` runs. It
replaces the small-strain measures by their finite-strain counterparts (stretches minus one,
Cauchy effective stresses of the skeleton law, the Lagrangian fluid content phi_L) and
adds the current radius ``r_current`` of every node and the cell variables ``J``, ``n``, ``k``.
The water balance gains the water that fills the enlarged injection cavity,
pi h (r_port^2 - r0^2).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from .constitutive import delta_sigma_eff
from .model.finite_strain import skeleton_compaction
from .model.finite_strain_step import port_radial_stretch
from .model.hyperelastic import cauchy_effective
from .model.porosity import permeability_factor


def _var(dims, data, units: str, long_name: str) -> xr.Variable:
    return xr.Variable(dims, np.asarray(data, dtype=float),
                       attrs={"units": units, "long_name": long_name})


def add_finite_strain_fields(ds: xr.Dataset, rec) -> xr.Dataset:
    """Finite-strain variables of a run (see the module docstring); returns ``ds`` updated."""
    prm, grid, num = rec.params, rec.grid, rec.numerics
    X = np.asarray(grid.r_node)
    u = ds["u_r"].values
    p = ds["p"].values
    S = ds["S_w"].values
    P = ds["P_inj"].values
    r = X + u
    lr = (r[:, 1:] - r[:, :-1]) / np.asarray(grid.dr)
    lt = (r[:, 1:] + r[:, :-1]) / (X[1:] + X[:-1])
    J = lr * lt
    phiL = prm.phi + prm.b * (J - 1.0) + p / prm.M
    n = phiL / J
    kf, _ = permeability_factor(n, prm.phi, num.permeability)
    J_c = skeleton_compaction(getattr(num, "skeleton", "neo-hookean"), prm)
    s_rr, s_tt = cauchy_effective(lr, lt, prm.lam, prm.G, J_c)
    lt0 = r[:, 0] / X[0]
    port = np.array([cauchy_effective(port_radial_stretch(a, Pi, prm.lam, prm.G, prm.b,
                                                          guess=g, J_c=J_c), a, prm.lam,
                                      prm.G, J_c)[1]
                     for a, Pi, g in zip(lt0, P, lr[:, 0], strict=True)])
    two_pi_h = 2.0 * math.pi * prm.h
    V0 = np.asarray(grid.volume)
    V_cav = math.pi * prm.h * (r[:, 0] ** 2 - X[0] ** 2)
    upd = {
        "r_current": _var(("t", "r_node"), r, "m", "current radius of the node (R0 + u_r)"),
        "J": _var(("t", "r"), J, "1", "volume ratio J = current / reference cell volume"),
        "n": _var(("t", "r"), n, "1", "current porosity phi_L / J"),
        "k": _var(("t", "r"), prm.k0 * kf, "m2", f"permeability ({num.permeability})"),
        "eps_kk": _var(("t", "r"), J - 1.0, "1", "volume change J - 1"),
        "eps_rr": _var(("t", "r"), lr - 1.0, "1", "radial stretch minus one"),
        "eps_tt": _var(("t", "r"), lt - 1.0, "1", "hoop stretch minus one"),
        "sigma_rr_eff": _var(("t", "r"), s_rr, "Pa",
                             "radial Cauchy effective stress (neo-Hookean, tension +)"),
        "sigma_tt_eff": _var(("t", "r"), s_tt, "Pa",
                             "hoop Cauchy effective stress (neo-Hookean, tension +)"),
        "delta_sigma_eff": _var(("t", "r"), delta_sigma_eff(s_rr, s_tt), "Pa",
                                "signed principal effective stress difference (paper eq. 17)"),
        "phi_eff": _var(("t", "r"), phiL, "1",
                        "Lagrangian fluid content phi0 + b (J - 1) + p/M"),
        "sigma_tt_eff_port": _var(("t",), port, "Pa",
                                  "hoop Cauchy effective stress at the deformed port"),
        "V_w_pore": _var(("t",), two_pi_h * (V0 * phiL * S).sum(axis=1), "m3",
                         "pore water: sum of phi_L S_w dV0"),
        "V_w_cavity": _var(("t",), V_cav, "m3",
                           "water filling the enlarged port, pi h (r_port^2 - r0^2)"),
    }
    ds = ds.assign(upd)
    V_inj = ds["V_w_injected"].values
    err = V_inj - ds["V_w_system"].values - V_cav - (
        ds["V_w_pack"].values - ds["V_w_pack"].values[0]) - ds["V_w_produced"].values
    with np.errstate(invalid="ignore", divide="ignore"):
        balance = np.where(V_inj > 0, err / np.where(V_inj > 0, V_inj, 1.0), 0.0)
    ds["water_balance_error"] = _var(("t",), balance, "1", "relative water volume balance error")
    ds.attrs["water_balance_relative_error"] = float(np.max(np.abs(balance)))
    ds.attrs["mechanics"] = "finite-strain"
    ds.attrs["min_phi_L"] = float(phiL.min())
    ds.attrs["min_J"] = float(J.min())
    ds.attrs["min_n"] = float(n.min())
    ds.attrs["max_n"] = float(n.max())
    return ds
