"""The skeleton's hyperelastic laws: compressible neo-Hookean and Ehlers-Eipper, plane strain.

Stretches lambda_r = 1 + du/dR0 and lambda_t = 1 + u/R0 (lambda_z = 1), J = lambda_r lambda_t.
The stored energy per reference volume is an isochoric-shear part and a volumetric part U(J),

.. math::
    W = \\frac{G}{2}(\\lambda_r^2 + \\lambda_\\theta^2 - 2 - 2\\ln J) + U(J),\\qquad
    \\sigma'_{ii} = \\frac{G}{J}(\\lambda_i^2 - 1) + \\frac{\\tau(J)}{J},\\quad \\tau = J U'(J),

with (tension positive)

- ``neo-Hookean``: U = (Lambda/2) (ln J)^2, tau = Lambda ln J, finite at every J > 0: nothing
  resists squeezing the pack to its solid volume;
- ``Ehlers-Eipper`` (Ehlers & Eipper 1999, Transp. Porous Media 34, eq. 32), compaction point
  J_c: U = Lambda (1 - J_c)^2 [(J - 1)/(1 - J_c) - ln((J - J_c)/(1 - J_c))],
  tau = Lambda (1 - J_c) J (J - 1)/(J - J_c): U and the pressure diverge as J -> J_c+.
  J_c = 1 - phi0/b is where the porosity law phi_L = phi0 + b (J - 1) + p/M
  (:func:`.porosity.compaction_point`) reaches 0 at p = 0 (J_c = 1 - phi0 for b = 1).

Both reduce to the paper's linear law sigma'_ii = Lambda eps_kk + 2 G eps_ii (eq. 12) at small
strain (tau = Lambda (J - 1) + O((J - 1)^2), tau'(1) = Lambda). The first Piola-Kirchhoff
stresses of the total stress sigma' - b p I are P_rR = lambda_t sigma_rr and
P_tT = lambda_r sigma_tt:

.. math::
    P_{rR} = G(\\lambda_r - \\lambda_r^{-1}) + \\frac{\\tau(J)}{\\lambda_r}
             - b\\,p\\,\\lambda_\\theta,\\qquad
    P_{\\theta\\Theta} = G(\\lambda_\\theta - \\lambda_\\theta^{-1})
             + \\frac{\\tau(J)}{\\lambda_\\theta} - b\\,p\\,\\lambda_r .

``Lambda`` and ``G`` are the drained Lame constants [Pa] (``Parameters.lam``, ``.G``);
``J_c`` = None selects the neo-Hookean law, a number in [0, 1) the Ehlers-Eipper law.
"""

from __future__ import annotations

import numpy as np


def volumetric_energy(J, lam: float, J_c: float | None = None):
    """U(J) [Pa] (energy per reference volume) of the volumetric part of the law."""
    J = np.asarray(J, dtype=float)
    if J_c is None:
        return 0.5 * lam * np.log(J) ** 2
    a = 1.0 - J_c
    return lam * a * a * ((J - 1.0) / a - np.log((J - J_c) / a))


def kirchhoff_volumetric(J, lam: float, J_c: float | None = None):
    """tau(J) = J U'(J) [Pa] and its derivative dtau/dJ [Pa]."""
    J = np.asarray(J, dtype=float)
    if J_c is None:
        return lam * np.log(J), lam / J
    a = lam * (1.0 - J_c)
    d = J - J_c
    return a * J * (J - 1.0) / d, a * (J * J - 2.0 * J * J_c + J_c) / (d * d)


def cauchy_effective(lr, lt, lam: float, G: float, J_c: float | None = None):
    """Cauchy effective stresses (sigma'_rr, sigma'_tt) [Pa] of the skeleton.

    Args:
        lr, lt: radial and hoop stretches [-] (> 0). lam, G: Lame constants [Pa].
        J_c: compaction point [-] of the Ehlers-Eipper law, None for neo-Hookean.
    """
    J = lr * lt
    tau, _ = kirchhoff_volumetric(J, lam, J_c)
    return (G * (lr * lr - 1.0) + tau) / J, (G * (lt * lt - 1.0) + tau) / J


def piola_total(lr, lt, p, lam: float, G: float, b: float, J_c: float | None = None):
    """First Piola-Kirchhoff total stresses (P_rR, P_tT) [Pa] for pore pressure p [Pa]."""
    tau, _ = kirchhoff_volumetric(lr * lt, lam, J_c)
    return (G * (lr - 1.0 / lr) + tau / lr - b * p * lt,
            G * (lt - 1.0 / lt) + tau / lt - b * p * lr)


def piola_total_derivatives(lr, lt, p, lam: float, G: float, b: float,
                            J_c: float | None = None):
    """Partial derivatives of :func:`piola_total`.

    Returns:
        (dPrR/dlr, dPrR/dlt, dPrR/dp, dPtT/dlr, dPtT/dlt, dPtT/dp) [Pa, Pa, 1, Pa, Pa, 1].
    """
    J = lr * lt
    tau, dtau = kirchhoff_volumetric(J, lam, J_c)
    m = J * dtau - tau
    return (G * (1.0 + 1.0 / (lr * lr)) + m / (lr * lr), dtau - b * p, -b * lt,
            dtau - b * p, G * (1.0 + 1.0 / (lt * lt)) + m / (lt * lt), -b * lr)
