"""Why the plane model's fronts stay compact: the water-volume budget of a run and the oil's
poroelastic diffusion length (the `mechanism` section of examples/plane_model.py).

``measure(ds)`` reads a plane-run Dataset (the C = 4.4 % experiment of the section
`experiments`, damage 0) and returns, at each output time, where the water in the pack sits:
in pore volume opened by the dilation of the invaded cells (S_w > S_wc), or in pore volume
the oil left; the oil still in the invaded cells against what they held at rest; how uniform
the pore pressure of the oil region is; and the fluid-content change zeta = b eps_kk + p / M
there (zero in an undrained response). ``diffusion(params)`` is the oil region's consolidation
coefficient c = k0 k_ro(S_wi) / (eta_o S), S = 1/M + b^2 / K_oed, and the distance
sqrt(c t) the oil's pressure diffuses in a time t.

Run through ``python examples/plane_model.py mechanism write`` (needs the `experiments`
section's C044.nc in the work directory).
"""

from __future__ import annotations

import json
import math

import numpy as np

from photoporo import Parameters
from photoporo.model.transport import relperm_oil
from photoporo.plane.statistics import grid_of


def diffusion(prm: Parameters, t: float = 1.0) -> dict:
    """The oil region's consolidation coefficient c [m^2/s] and sqrt(c t) [m] at t [s]."""
    k_ro = float(relperm_oil(np.array([prm.S_wi]), prm.S_ro, prm.a_o)[0])
    storage = 1.0 / prm.M + prm.b**2 / prm.oedometric_modulus  # [1/Pa]
    c = prm.k0 * k_ro / (prm.eta_o * storage)
    return {"c_m2_s": c, "storage_1_Pa": storage, "t_s": t, "length_m": math.sqrt(c * t),
            "R_minus_r0_m": prm.R - prm.r0}


#: the contrast run: the same cell and injection with an oil region that drains (no Biot
#: coupling b = 0, incompressible fluids M -> oo, a 100-times-more-mobile oil eta_o = 0.1 Pa s
#: and a 100-times-stiffer skeleton K = 20 MPa, so that the displaced oil's Darcy pressure
#: stays within the linear model's strains); its heterogeneity, dispersion and grid are the
#: experiments'
DRAINED = {"b": 0.0, "M": 1e12, "eta_o": 0.1, "K": 2e7}


def drained_params(prm: Parameters) -> Parameters:
    """The experiment's parameters with :data:`DRAINED` (fracture off)."""
    return prm.replace(fracture="off", **DRAINED)


def roughness(ds) -> list[dict]:
    """At each output time after 0: the largest standard deviation of S_w along a ring [-],
    the invaded area [m^2] and the finger count (:mod:`photoporo.plane.metrics`)."""
    from photoporo.plane.statistics import statistics_at

    out = []
    for t in ds.t.values[1:]:
        st = statistics_at(ds, float(t))
        out.append({"t_s": float(t), "ring_std": float(ds.S_w.sel(t=t).values.std(axis=1).max()),
                    "invaded_area_m2": st["invaded_area_m2"], "fingers": st["finger_count"]})
    return out


def _oil_region(p, zeta, b_eps) -> dict:
    """Quartiles of the oil region's pressure [Pa] and median |zeta| / median |b eps_kk| [-]
    (nan when no cell is left)."""
    if p.size == 0:
        return {"oil_region_p_quartiles_Pa": [math.nan] * 3, "oil_region_zeta_ratio": math.nan}
    return {"oil_region_p_quartiles_Pa": [float(x) for x in np.percentile(p, [25, 50, 75])],
            "oil_region_zeta_ratio": float(np.median(np.abs(zeta))
                                           / max(float(np.median(np.abs(b_eps))), 1e-300))}


def measure(ds) -> dict:
    """The water-volume budget and the oil region's state at every output time after 0."""
    prm = Parameters(**json.loads(ds.attrs["parameters"]))
    g = grid_of(ds)
    V = g.area * prm.h  # cell volumes [m^3]
    rows = []
    for k in range(1, ds.sizes["t"]):
        S = ds.S_w.isel(t=k).values
        eps = ds.eps_kk.isel(t=k).values
        p = ds.p.isel(t=k).values
        pore = prm.phi + prm.b * eps + p / prm.M  # pore volume fraction [-]
        inv = S > prm.S_wc
        oil = ~inv
        oil[-1] = False  # the ring at the drained wall: its boundary layer
        zeta = prm.b * eps + p / prm.M
        water = float(np.sum(V * pore * S))
        rows.append({
            "t_s": float(ds.t[k]),
            "water_in_pack_m3": water,
            "dilation_of_invaded_m3": float(np.sum((V * (pore - prm.phi))[inv])),
            "oil_in_invaded_m3": float(np.sum((V * pore * (1.0 - S))[inv])),
            "oil_at_rest_in_invaded_m3": float(np.sum((V * prm.phi)[inv])),
            **_oil_region(p[oil], zeta[oil], prm.b * eps[oil]),
            "oil_produced_m3": float(ds.V_o_produced.isel(t=k)),
        })
    return {"rows": rows, "diffusion": diffusion(prm), "roughness": roughness(ds)}


def render(res) -> str:
    """The section's markdown (or how to produce it)."""
    head = "\n## Why the fronts stay compact: the oil region responds undrained\n\n"
    if not res:
        return head + "*Not run: `python examples/plane_model.py mechanism write`.*\n"
    d = res["diffusion"]
    lines = [head,
             "The water that enters the pack does not push the oil ahead of it. The oil's "
             "pore pressure diffuses with the consolidation coefficient c = k0 k_ro(S_wi) / "
             "(eta_o (1/M + b^2/K_oed)) = "
             f"{d['c_m2_s']:.3g} m^2/s, a distance sqrt(c t) = {d['length_m'] * 1e3:.2f} mm "
             f"in t = {d['t_s']:g} s against the {d['R_minus_r0_m'] * 1e3:.0f} mm of the cell: "
             "on the time of an injection the oil-saturated pack is undrained (its fluid "
             "content zeta = b eps_kk + p/M stays 0). The water is taken in by the pack's "
             "deformation instead: the invaded cells dilate and the oil region is compacted "
             "at uniform pressure. So there is no pressure gradient in the displaced fluid, "
             "the mechanism of Saffman-Taylor fingering (and of the Paterson growth that "
             "verification 3 checks in a drained, rigid pack) is absent: the front's "
             "irregularities are only the imprint of the permeability map. The C = 4.4 % "
             "experiment's run (32 x 64 cells, damage 0):\n",
             "| t [s] | water in the pack [mL] | of it in dilation of invaded cells | oil in "
             "invaded cells / at rest | oil-region p, quartiles [kPa] | oil-region median "
             "abs(zeta) / median abs(b eps_kk) | oil produced [mL] |",
             "|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        frac = r["dilation_of_invaded_m3"] / r["water_in_pack_m3"]
        oil = r["oil_in_invaded_m3"] / r["oil_at_rest_in_invaded_m3"]
        q = [x / 1e3 for x in r["oil_region_p_quartiles_Pa"]]
        lines.append(
            f"| {r['t_s']:.1f} | {r['water_in_pack_m3'] * 1e6:.3f} | {100 * frac:.0f} % | "
            f"{oil:.3f} | {q[0]:.2f} / {q[1]:.2f} / {q[2]:.2f} | "
            f"{r['oil_region_zeta_ratio']:.1e} | "
            f"{r['oil_produced_m3'] * 1e6:.3f} |")
    lines.append(
        "\n(The oil region: the cells with S_w <= S_wc, without the ring at the drained wall, "
        "whose half-cell boundary layer carries the drop to p = 0; empty once the water "
        "has reached every sector of the wall.) This is the same undrained response "
        "that sets the radial model's hoop stress at the port (docs/reproduction.md, "
        "Fig. 9b). The experiments' fingers therefore need a mechanism this continuum model "
        "of the paper does not have (grain-scale rearrangement, or an oil region that "
        "drains); with the paper's Table 1 the model predicts compact invasion and, where the "
        "hoop stress exceeds sigma_c, fractures.\n")
    lines.append(_contrast(res))
    return "\n".join(lines) + "\n"


def _contrast(res) -> str:
    dr = res.get("drained")
    if not dr:
        return ""
    rows = ["**The contrast: an oil region that drains.** The same run with "
            + ", ".join(f"{k} = {v:g}" for k, v in DRAINED.items())
            + " [SI] (the displaced oil obeys Darcy's law with a Laplace pressure, the regime "
            "of verification 3), the same heterogeneity (CV "
            f"{dr['k0_heterogeneity']:g}), dispersion and grid "
            f"(breakthrough {dr['breakthrough_time_s']:.2f} s):\n",
            "| t [s] | largest std of S_w on a ring, undrained (Table 1) | drained | "
            "fingers, undrained / drained |", "|---|---|---|---|"]
    for a, b in zip(res["roughness"], dr["roughness"], strict=False):
        rows.append(f"| {a['t_s']:.1f} | {a['ring_std']:.4f} | {b['ring_std']:.4f} | "
                    f"{a['fingers']} / {b['fingers']} |")
    rows.append("\nDraining the oil roughens the front before breakthrough (about three times "
                "the ring's standard deviation of S_w) but forms no separate fingers (the "
                "finger count is the number of separate invaded arcs at 2/3 of the invasion "
                "depth): at 32 x 64 cells, with the 2 mm dispersivity damping the short modes "
                "and a 10 % permeability contrast as the only seed, the growth before the "
                "front reaches the wall is too weak. So two things keep the model's fronts "
                "compact with Table 1: the undrained oil region (no Saffman-Taylor pressure "
                "field at all), and, were the oil drained, growth too slow at this "
                "regularisation to separate fingers in the cell.\n")
    return "\n".join(rows)
