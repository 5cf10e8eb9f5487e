"""Porosity and permeability of the deforming pack: Lagrangian and current porosity, Kozeny-Carman.

The fluid volume per reference volume (the Lagrangian porosity, Coussy 2004) is

.. math:: \\phi_L = \\phi_0 + b (J - 1) + p / M,

the finite-strain form of the paper's phi + zeta with eps_kk -> J - 1 (all of the storage
1/M is taken as pore compliance, fluids incompressible: with Table 1, phi0/K_water is 3e-7 of
1/M). The current porosity is n = phi_L / J; with incompressible grains (b = 1, 1/M -> 0)
n = 1 - (1 - phi0)/J, in (0, 1) for every J > 1 - phi0. The permeability is constant (k0) or
the normalised Kozeny-Carman law

.. math:: k(n) = k_0 \\frac{(1 - \\phi_0)^2}{\\phi_0^3}\\,\\frac{n^3}{(1 - n)^2}.
"""

from __future__ import annotations

import numpy as np

from ..validation import PERMEABILITY_LAWS


def lagrangian_porosity(J, p, phi0: float, b: float, M: float):
    """phi_L = phi0 + b (J - 1) + p/M [-] (fluid volume per reference volume)."""
    return phi0 + b * (J - 1.0) + p / M


def compaction_point(phi0: float, b: float, p=0.0, M: float = np.inf):
    """J [-] at which phi_L = phi0 + b (J - 1) + p/M reaches 0: 1 - (phi0 + p/M)/b, at least 0.

    With b = 1 and 1/M = 0 it is the solid-volume limit 1 - phi0; with Table 1's b = 0.88 and
    p = 0 it is 0.545. A pore pressure p > 0 moves it down (the fluid holds the pores open).
    For b <= phi0 + p/M the porosity never vanishes at J > 0, and this returns 0.

    Args:
        phi0: reference porosity [-]. b: Biot coefficient [-]. p: pore pressure [Pa].
        M: Biot modulus [Pa].
    """
    phi = phi0 + np.asarray(p, dtype=float) / M
    with np.errstate(divide="ignore"):
        return np.maximum(1.0 - phi / b, 0.0) if b > 0.0 else np.zeros_like(phi)


def current_porosity(J, p, phi0: float, b: float, M: float):
    """n = phi_L / J [-] (fluid volume per current volume)."""
    return lagrangian_porosity(J, p, phi0, b, M) / J


def permeability_factor(n, phi0: float, law: str):
    """k(n)/k0 [-] and its derivative d(k/k0)/dn for the permeability ``law``.

    Args:
        n: current porosity [-], in (0, 1). phi0: reference porosity [-].
        law: ``"constant"`` or ``"kozeny-carman"``.
    """
    n = np.asarray(n, dtype=float)
    if law == "constant":
        return np.ones_like(n), np.zeros_like(n)
    if law == "kozeny-carman":
        c = (1.0 - phi0) ** 2 / phi0**3
        f = c * n**3 / (1.0 - n) ** 2
        return f, f * (3.0 / n + 2.0 / (1.0 - n))
    msg = f"permeability = {law!r} is not valid; choose one of {', '.join(PERMEABILITY_LAWS)}."
    raise ValueError(msg)
