"""The skeleton's hyperelastic law: compressible neo-Hookean, plane strain, radial symmetry.

Stretches lambda_r = 1 + du/dR0 and lambda_t = 1 + u/R0 (lambda_z = 1), J = lambda_r lambda_t.
The stored energy per reference volume and its Cauchy effective stresses are

.. math::
    W = \\frac{G}{2}(\\lambda_r^2 + \\lambda_\\theta^2 - 2 - 2\\ln J)
        + \\frac{\\Lambda}{2}(\\ln J)^2,\\qquad
    \\sigma'_{ii} = \\frac{G}{J}(\\lambda_i^2 - 1) + \\frac{\\Lambda \\ln J}{J},

which reduce to the paper's linear law sigma'_ii = Lambda eps_kk + 2 G eps_ii (eq. 12) at
small strain (tension positive). The first Piola-Kirchhoff stresses of the total stress
sigma' - b p I are P_rR = lambda_t sigma_rr and P_tT = lambda_r sigma_tt:

.. math::
    P_{rR} = G(\\lambda_r - \\lambda_r^{-1}) + \\frac{\\Lambda \\ln J}{\\lambda_r}
             - b\\,p\\,\\lambda_\\theta,\\qquad
    P_{\\theta\\Theta} = G(\\lambda_\\theta - \\lambda_\\theta^{-1})
             + \\frac{\\Lambda \\ln J}{\\lambda_\\theta} - b\\,p\\,\\lambda_r .

``Lambda`` and ``G`` are the drained Lame constants [Pa] (``Parameters.lam``, ``.G``).
"""

from __future__ import annotations

import numpy as np


def cauchy_effective(lr, lt, lam: float, G: float):
    """Cauchy effective stresses (sigma'_rr, sigma'_tt) [Pa] of the neo-Hookean skeleton.

    Args:
        lr, lt: radial and hoop stretches [-] (> 0). lam, G: Lame constants [Pa].
    """
    J = lr * lt
    lnJ = np.log(J)
    return (G * (lr * lr - 1.0) + lam * lnJ) / J, (G * (lt * lt - 1.0) + lam * lnJ) / J


def piola_total(lr, lt, p, lam: float, G: float, b: float):
    """First Piola-Kirchhoff total stresses (P_rR, P_tT) [Pa] for pore pressure p [Pa]."""
    lnJ = np.log(lr * lt)
    return (G * (lr - 1.0 / lr) + lam * lnJ / lr - b * p * lt,
            G * (lt - 1.0 / lt) + lam * lnJ / lt - b * p * lr)


def piola_total_derivatives(lr, lt, p, lam: float, G: float, b: float):
    """Partial derivatives of :func:`piola_total`.

    Returns:
        (dPrR/dlr, dPrR/dlt, dPrR/dp, dPtT/dlr, dPtT/dlt, dPtT/dp) [Pa, Pa, 1, Pa, Pa, 1].
    """
    lnJ = np.log(lr * lt)
    return (G * (1.0 + 1.0 / (lr * lr)) + lam * (1.0 - lnJ) / (lr * lr),
            lam / (lr * lt) - b * p, -b * lt,
            lam / (lr * lt) - b * p,
            G * (1.0 + 1.0 / (lt * lt)) + lam * (1.0 - lnJ) / (lt * lt), -b * lr)
