"""Sub-problem 2: implicit, conservative, upwind transport of water saturation.

With the pressure and displacement of the step fixed, backward Euler of the water equation
(paper eq. 19) in each cell i:

.. math::
    V_i\\left[\\phi^{*}_i (S_i - S_i^n) + S_i\\,\\Delta\\zeta_i\\right]
    + \\Delta t\\,(F_{w,i+1/2} - F_{w,i-1/2}) = 0,
    \\qquad F_w = F_t\\, f_w(S_{\\mathrm{upwind}}),

where zeta = b eps_kk + p/M is Biot's increment of fluid content, Delta zeta its change over
the step, F_t the total face fluxes of sub-problem 1 and f_w the fractional flow of water.
``phi*`` is ``phi + zeta^n`` in the ``"conservative"`` form (then the water volume
sum V (phi + zeta) S changes exactly by the net inflow: a discrete conservation law) or ``phi``
in the ``"paper"`` form (eq. 19 as printed, whose water storage phi dS + S d zeta is not the
change of any state variable).

The residual is monotone in each S_i (dR_i/dS_i = V (phi* + Delta zeta) + dt F_out f' > 0
while the pore volume is positive), so the exact solution stays in [0, 1] for any step.
It is found by Newton's method on the tridiagonal Jacobian with a trust region that never lets
one iteration cross the inflection point of f_w (Wang & Tchelepi 2013), which makes Newton
converge on the extremely steep f_w of the paper's viscosity ratio.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import get_lapack_funcs

from ..constitutive import drelperm_oil, drelperm_water, relperm_oil, relperm_water
from ..parameters import Parameters

INFLECTION_LATTICE = 200_000  # S_inflection is k / INFLECTION_LATTICE for an integer k
INFLECTION_COARSE = 100  # lattice points between the samples of the first pass


class RelativePermeability:
    """Phase mobilities and the fractional flow of water for a parameter set."""

    def __init__(self, params: Parameters) -> None:
        self.p = params
        self.S_inflection = self._inflection()

    def _inflection(self) -> float:
        """The inflection point of f_w, where f_w' is largest, on the lattice S = k / 200,000.

        The lattice's argmax, found in two passes (every 100th point, then the points within
        two coarse spacings of the best): 2,400 evaluations instead of 200,001 (12 ms a run,
        a third of a 60-cell sweep case). f_w' is unimodal for Corey laws, so this is the
        full lattice's argmax (tests/model/test_transport_inflection.py checks it by brute
        force over exponents from 1 to 6 and asymmetric residual saturations).
        """
        S = np.linspace(0.0, 1.0, INFLECTION_LATTICE + 1)
        coarse = np.arange(0, S.size, INFLECTION_COARSE)
        _, df = self.fractional_flow_and_derivative(S[coarse])
        k = int(coarse[np.argmax(df)])
        fine = np.arange(max(k - 2 * INFLECTION_COARSE, 0),
                         min(k + 2 * INFLECTION_COARSE, INFLECTION_LATTICE) + 1)
        _, df = self.fractional_flow_and_derivative(S[fine])
        return float(S[fine[np.argmax(df)]])

    def mobilities_and_derivatives(self, S):
        """lambda_w = k0 k_rw/eta_w, lambda_o = k0 k_ro/eta_o [m^2/(Pa s)] and d/dS_w."""
        p = self.p
        cw, co = p.k0 / p.eta_w, p.k0 / p.eta_o
        return (cw * relperm_water(S, p.S_wc, p.a_w), co * relperm_oil(S, p.S_ro, p.a_o),
                cw * drelperm_water(S, p.S_wc, p.a_w), co * drelperm_oil(S, p.S_ro, p.a_o))

    def mobility_total(self, S):
        """lambda_w + lambda_o [m^2/(Pa s)]."""
        lw, lo, _, _ = self.mobilities_and_derivatives(S)
        return lw + lo

    def fractional_flow_and_derivative(self, S):
        """f_w = lambda_w / (lambda_w + lambda_o) and df_w/dS_w [-]."""
        lw, lo, dlw, dlo = self.mobilities_and_derivatives(S)
        lt = lw + lo
        return lw / lt, (dlw * lo - lw * dlo) / (lt * lt)

    def fractional_flow(self, S):
        """f_w [-]."""
        return self.fractional_flow_and_derivative(S)[0]


@dataclass
class TransportResult:
    S: np.ndarray
    water_flux: np.ndarray  # water flux / (2 pi h) through faces 0..N [m^2/s]
    iterations: int
    residual: float
    converged: bool


class Transport:
    """Implicit upwind transport on a grid with cell volumes ``V`` (per 2 pi h)."""

    def __init__(self, V: np.ndarray, relperm: RelativePermeability, *, tol: float,
                 max_iterations: int, max_change: float = 0.2) -> None:
        self.V = V
        self.kr = relperm
        self.tol = tol
        self.max_iterations = max_iterations
        self.max_change = max_change
        self._gtsv = get_lapack_funcs("gtsv", (V,))

    def water_fluxes(self, S: np.ndarray, F: np.ndarray):
        """Upwind water fluxes at faces 0..N and d(flux)/dS of the upwind cell."""
        N = S.size
        f, df = self.kr.fractional_flow_and_derivative(S)
        Fw = np.empty(N + 1)
        dFw = np.zeros(N + 1)  # derivative w.r.t. the upwind cell's S
        up = np.empty(N + 1, dtype=np.int64)  # upwind cell index (-1: outside)
        # interior faces k = 1..N-1 between cells k-1 and k
        Fi = F[1:N]
        pos = Fi >= 0.0
        up[1:N] = np.where(pos, np.arange(N - 1), np.arange(1, N))
        Fw[1:N] = Fi * f[up[1:N]]
        dFw[1:N] = Fi * df[up[1:N]]
        # injection face: injected water flows in; backflow carries the first cell's fluid
        if F[0] >= 0.0:
            Fw[0], up[0] = F[0], -1
        else:
            Fw[0], dFw[0], up[0] = F[0] * f[0], F[0] * df[0], 0
        # outer face: outflow carries the last cell's fluid; backflow brings oil
        if F[N] >= 0.0:
            Fw[N], dFw[N], up[N] = F[N] * f[-1], F[N] * df[-1], N - 1
        else:
            Fw[N], up[N] = 0.0, -1
        return Fw, dFw, up

    def solve(self, *, S_old: np.ndarray, F: np.ndarray, dt: float, phi_star: np.ndarray,
              dzeta: np.ndarray, S_guess: np.ndarray | None = None) -> TransportResult:
        """Solve one implicit step for the saturation.

        Args:
            S_old: saturation at the start of the step [-].
            F: total fluxes / (2 pi h) through faces 0..N from sub-problem 1 [m^2/s].
            dt: time step [s].
            phi_star: pore-volume coefficient of dS (phi or phi + zeta^n) [-].
            dzeta: change of b eps_kk + p/M over the step [-].
            S_guess: starting iterate (defaults to S_old).
        """
        V, N = self.V, S_old.size
        S = (S_old if S_guess is None else S_guess).copy()
        scale = V * np.maximum(phi_star, 1e-300)
        diag_store = V * (phi_star + dzeta)
        S_infl = self.kr.S_inflection
        res_norm = np.inf
        for it in range(1, self.max_iterations + 1):
            Fw, dFw, up = self.water_fluxes(S, F)
            R = V * (phi_star * (S - S_old) + S * dzeta) + dt * (Fw[1:] - Fw[:-1])
            res_norm = float(np.max(np.abs(R) / scale))
            if res_norm <= self.tol:
                return TransportResult(S, Fw, it - 1, res_norm, True)
            # Jacobian: tridiagonal. Face k adds +dt Fw_k to cell k-1 and -dt Fw_k to cell k,
            # differentiated with respect to the upwind cell's saturation.
            diag = diag_store.copy()
            d = dt * dFw
            pos = F[1:N] >= 0.0
            dk = d[1:N]
            diag[:-1] += np.where(pos, dk, 0.0)
            diag[1:] -= np.where(pos, 0.0, dk)
            dl = np.where(pos, -dk, 0.0)
            du = np.where(pos, 0.0, dk)
            if up[0] == 0:
                diag[0] -= d[0]
            if up[N] == N - 1:
                diag[-1] += d[N]
            _, _, _, x, info = self._gtsv(dl, diag, du, -R[:, None], overwrite_dl=1,
                                          overwrite_d=1, overwrite_du=1, overwrite_b=1)
            if info != 0:
                break
            dS = x[:, 0]
            # trust region: cap the change and stop at the inflection point of f_w
            dS = np.clip(dS, -self.max_change, self.max_change)
            S_new = S + dS
            cross = (S - S_infl) * (S_new - S_infl) < 0.0
            S_new[cross] = S_infl
            S = np.clip(S_new, 0.0, 1.0)
        Fw, _, _ = self.water_fluxes(S, F)
        R = V * (phi_star * (S - S_old) + S * dzeta) + dt * (Fw[1:] - Fw[:-1])
        res_norm = float(np.max(np.abs(R) / scale))
        return TransportResult(S, Fw, self.max_iterations, res_norm, res_norm <= self.tol)

