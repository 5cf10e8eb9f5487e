"""The finite-strain fields of a run's Dataset: current radius, J, porosity n, permeability k.

Called by :func:`photoporo.results.dataset.to_dataset` for ``mechanics = "finite-strain"`` runs. It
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

from photoporo.constitutive import delta_sigma_eff
from photoporo.model.finite_strain import skeleton_compaction
from photoporo.model.finite_strain_step import port_radial_stretch
from photoporo.model.hyperelastic import cauchy_effective, piola_total, piola_total_derivatives
from photoporo.model.porosity import permeability_factor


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
    lr0 = port_radial_stretch(lt0, P, prm.lam, prm.G, prm.b, guess=lr[:, 0], J_c=J_c)
    port = cauchy_effective(lr0, lt0, prm.lam, prm.G, J_c)[1]
    J_w = wall_volume_ratio(grid, prm, J_c, lr[:, -1], lt[:, -1], p[:, -1])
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
                             "radial Cauchy effective stress (skeleton law, tension +)"),
        "sigma_tt_eff": _var(("t", "r"), s_tt, "Pa",
                             "hoop Cauchy effective stress (skeleton law, tension +)"),
        "delta_sigma_eff": _var(("t", "r"), delta_sigma_eff(s_rr, s_tt), "Pa",
                                "signed principal effective stress difference (paper eq. 17)"),
        "phi_eff": _var(("t", "r"), phiL, "1",
                        "Lagrangian fluid content phi0 + b (J - 1) + p/M"),
        "sigma_tt_eff_port": _var(("t",), port, "Pa",
                                  "hoop Cauchy effective stress at the deformed port"),
        "J_wall": _var(("t",), J_w, "1", "volume ratio at the wall node, from the total stress"),
        "n_wall": _var(("t",), (prm.phi + prm.b * (J_w - 1.0)) / J_w, "1",
                       "current porosity at the wall node (p = 0), from the total stress"),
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
    ds.attrs["grid_grading"] = float(getattr(grid, "grading", 1.0))
    ds.attrs["skeleton"] = getattr(num, "skeleton", "neo-hookean")
    ds.attrs["min_phi_L"] = float(phiL.min())
    ds.attrs["min_J"] = float(J.min())
    ds.attrs["min_n"] = float(n.min())
    ds.attrs["max_n"] = float(n.max())
    return ds


def wall_volume_ratio(grid, prm, J_c, lr, lt, p) -> np.ndarray:
    """J [-] at the wall node from the total stress of the last cell (one value per time).

    The discrete force balance integrates dB/dX = -N/X with B = P_rR + 2G u/X over the half
    cells (:mod:`photoporo.model.finite_strain`), so the wall's total radial stress is
    B_N = A_{N-1} - N_{N-1} ln(R/X_c,N-1), and there u = 0, lambda_t = 1 and p = 0:
    P_rR(lambda_r, 1, 0) = B_N fixes lambda_r = J. This is the continuum state at the drained
    wall, which the last cell's own J (a mean over its width) approaches only as the cell
    shrinks.

    Args:
        grid: the run's RadialGrid. prm: Parameters. J_c: the skeleton's compaction point or
        None. lr, lt, p: the last cell's stretches [-] and pressure [Pa], one per time.
    """
    X = np.asarray(grid.r_node)
    G = prm.G
    PrR, PtT = piola_total(lr, lt, p, prm.lam, G, prm.b, J_c)
    A = PrR + 2.0 * G * (lt - 1.0)
    Nn = PrR - PtT - 2.0 * G * (lr - lt)
    B = A - Nn * math.log(X[-1] / float(grid.r[-1]))
    lo = 0.0 if J_c is None else J_c
    x = np.maximum(np.asarray(lr, dtype=float).copy(), 0.5 * (1.0 + lo))
    for _ in range(100):  # Newton on the monotone P_rR(x, 1, 0) = B, kept above J_c
        f = piola_total(x, 1.0, 0.0, prm.lam, G, prm.b, J_c)[0] - B
        d = piola_total_derivatives(x, 1.0, 0.0, prm.lam, G, prm.b, J_c)[0]
        step = -f / d
        while np.any(x + step <= lo):
            step = np.where(x + step <= lo, 0.5 * step, step)
        x = x + step
        if np.all(np.abs(step) <= 1e-14 * x):
            break
    return x
