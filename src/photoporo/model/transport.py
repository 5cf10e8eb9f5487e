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

from ..constitutive import relperm_oil, relperm_water
from ..parameters import Parameters


class RelativePermeability:
    """Phase mobilities and the fractional flow of water for a parameter set."""

    def __init__(self, params: Parameters) -> None:
        self.p = params
        S = np.linspace(0.0, 1.0, 200_001)
        df = self.dfractional_flow(S)
        # inflection point of f_w: where f_w' is largest
        self.S_inflection = float(S[np.argmax(df)])

    def mobility_water(self, S):
        """k0 k_rw / eta_w [m^2/(Pa s)]."""
        p = self.p
        return p.k0 * relperm_water(S, p.S_wc, p.a_w) / p.eta_w

    def mobility_oil(self, S):
        """k0 k_ro / eta_o [m^2/(Pa s)]."""
        p = self.p
        return p.k0 * relperm_oil(S, p.S_ro, p.a_o) / p.eta_o

    def mobility_total(self, S):
        return self.mobility_water(S) + self.mobility_oil(S)

    def fractional_flow(self, S):
        lw = self.mobility_water(S)
        return lw / (lw + self.mobility_oil(S))

    def dfractional_flow(self, S):
        return self.fractional_flow_and_derivative(S)[1]

    def mobilities_and_derivatives(self, S):
        """lambda_w, lambda_o [m^2/(Pa s)] and their derivatives with respect to S_w."""
        p = self.p
        sw = np.clip((S - p.S_wc) / (1.0 - p.S_wc), 0.0, 1.0)
        so = np.clip(1.0 - S / (1.0 - p.S_ro), 0.0, 1.0)
        cw = p.k0 / p.eta_w
        co = p.k0 / p.eta_o
        lw = cw * sw**p.a_w
        lo = co * so**p.a_o
        inw = (sw > 0.0) & (sw < 1.0)
        ino = (so > 0.0) & (so < 1.0)
        dlw = np.where(inw, cw * p.a_w * sw ** (p.a_w - 1.0) / (1.0 - p.S_wc), 0.0)
        dlo = np.where(ino, -co * p.a_o * so ** (p.a_o - 1.0) / (1.0 - p.S_ro), 0.0)
        return lw, lo, dlw, dlo

    def fractional_flow_and_derivative(self, S):
        """f_w and df_w/dS_w [-] in one pass (the hot loop of the transport solver)."""
        p = self.p
        sw = np.clip((S - p.S_wc) / (1.0 - p.S_wc), 0.0, 1.0)
        so = np.clip(1.0 - S / (1.0 - p.S_ro), 0.0, 1.0)
        # mobilities relative to the water end point, k_rw / eta_w and k_ro / eta_o * eta_w
        r = p.eta_w / p.eta_o
        lw = sw**p.a_w
        lo = r * so**p.a_o
        inw = (sw > 0.0) & (sw < 1.0)
        ino = (so > 0.0) & (so < 1.0)
        dlw = np.where(inw, p.a_w * sw ** (p.a_w - 1.0) / (1.0 - p.S_wc), 0.0)
        dlo = np.where(ino, -r * p.a_o * so ** (p.a_o - 1.0) / (1.0 - p.S_ro), 0.0)
        lt = lw + lo
        return lw / lt, (dlw * lo - lw * dlo) / (lt * lt)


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

