"""The paper's linear small-strain model as steppers of the one step controller.

:class:`ImplicitStep` solves each backward-Euler step's equations together by Newton's method;
its Newton solve is a backend, the vectorised numpy reference (:class:`.coupled.CoupledNewton`,
``engine="numpy"``) or the compiled one (:class:`.engine_numba.NumbaNewton`, ``engine="numba"``),
both solving the same discrete equations with the same interface. :class:`SplitStep` is the
paper's own split (``coupling="sequential"``): (1) pressure, displacement and injection pressure
with S_w frozen (:mod:`.flow_mechanics`), (2) the water transport with p and u fixed
(:mod:`.transport`); its splitting error is measured at every step by re-solving (1) with the
new saturation and controlled (``coupling_tol``); ``max_coupling_iterations > 1`` repeats the pair
until it is below tolerance.
"""

from __future__ import annotations

import numpy as np

from ..constitutive import hoop_stress_at_port
from .anderson import Anderson
from .controller import RunRecord, State, Stepper, StepRejected
from .errors import ModelValidityError
from .guards import out_of_range
from .validity import record_node_validity_outputs


class LinearStep(Stepper):
    """What the linear model's two steppers share: storage, validity, the port's hoop stress."""

    def __init__(self, sim) -> None:
        self.sim = sim
        self.params, self.num, self.grid = sim.params, sim.num, sim.grid
        prm = self.params
        self._phi = np.full(self.grid.cells, prm.phi)  # writable: one kernel signature
        self._b, self._inv_M, self._lam, self._G = prm.b, 1.0 / prm.M, prm.lam, prm.G
        self._inv_dr, self._half_inv_r = 1.0 / self.grid.dr, 0.5 / self.grid.r

    def phi_star(self, st: State) -> np.ndarray:
        """The coefficient of dS in the water storage: phi (the paper's form) or phi + zeta^n."""
        if self.num.water_storage == "conservative":
            return self.params.phi + self._b * st.eps + st.p * self._inv_M
        return self._phi

    def check_storage(self, phi_star: np.ndarray, dzeta: np.ndarray, t: float) -> None:
        """The coefficient of S in the water storage, phi* + d zeta, must stay positive.

        In the conservative form it is the Biot pore volume phi + b eps_kk + p/M, and the model
        cannot continue once it vanishes; in the paper's form it only limits the step.
        """
        c = phi_star + dzeta
        if c.min() > 0.0:
            return
        i = int(np.argmin(c))
        if self.num.water_storage == "conservative":
            msg = (f"the Biot pore volume phi + b eps_kk + p/M = {c[i]:.3g} <= 0 at "
                   f"r = {self.grid.r[i]:.4g} m, t = {t:.4g} s: the linear small-strain model "
                   "is invalid here (water_storage='paper' keeps integrating it)")
            raise ModelValidityError(msg)
        raise StepRejected("storage coefficient phi + d zeta <= 0", float(c[i]), 0.5)

    def hoop_at_port(self, st: State) -> float:
        """sigma'_thetatheta at r = r0 [Pa] (:func:`photoporo.constitutive.hoop_stress_at_port`)."""
        return float(hoop_stress_at_port(st.eps[0], st.p[0], st.P, self._lam, self._G, self._b))

    def check_validity(self, rec: RunRecord, st: State) -> None:
        """Track the smallest Biot pore volume and the largest strain; stop far outside."""
        grid = self.grid
        phi_eff = self.params.phi + self._b * st.eps + st.p * self._inv_M
        i = int(phi_eff.argmin())
        if phi_eff[i] < rec.min_phi_eff:
            rec.min_phi_eff = float(phi_eff[i])
            rec.min_phi_eff_where = (st.t, float(grid.r[i]))
        u = st.u  # the strains of grid.strains, without its volumetric part (st.eps)
        a = np.maximum(np.maximum(np.abs((u[1:] - u[:-1]) * self._inv_dr),
                                  np.abs((u[1:] + u[:-1]) * self._half_inv_r)), np.abs(st.eps))
        j = int(a.argmax())
        if a[j] > rec.max_abs_strain:
            rec.max_abs_strain = float(a[j])
            rec.max_abs_strain_where = (st.t, float(grid.r[j]))
        if a[j] > self.num.strain_limit or phi_eff[i] < self.num.pore_volume_limit:
            raise out_of_range(self.num, st.t, rec.steps, float(a[j]), float(grid.r[j]),
                               float(phi_eff[i]), float(grid.r[i]))

    def finish(self, rec: RunRecord) -> None:
        record_node_validity_outputs(rec, self.grid, self.params)  # the port and wall nodes


class ImplicitStep(LinearStep):
    """One fully implicit step (:mod:`.coupled`), by the Newton backend ``newton``."""

    def __init__(self, sim, newton) -> None:
        super().__init__(sim)
        self.newton = newton
        self.kernel_load_s = getattr(newton, "load_time", 0.0)

    def step(self, st: State, dt: float, sign: np.ndarray):
        sim = self.sim
        phi_star = self.phi_star(st)
        res = self.newton.solve(dt=dt, P_old=st.P, u_old=st.u, p_old=st.p, S_old=st.S,
                                eps_old=st.eps, phi_star=phi_star,
                                guess=sim.extrapolated_guess(st, dt))
        if not res.converged:
            raise StepRejected("coupled Newton did not converge", res.residual, 0.25)
        self.check_storage(phi_star, res.dzeta, st.t + dt)
        new = sim.new_state(st, dt, phi_star, res.P_inj, res.u, res.p, res.S, res.eps,
                            res.face_flux, res.water_flux, dzeta=res.dzeta)
        return new, None, 1, res.iterations, 0.0  # no upwind guess: Newton finds it


class SplitStep(LinearStep):
    """One step of the paper's split, with its splitting error measured and controlled."""

    def __init__(self, sim) -> None:
        super().__init__(sim)
        self.fm, self.tr = sim.fm, sim.tr

    def initial_sign(self, sim) -> np.ndarray:
        return np.ones(self.grid.cells + 1)  # outward flow everywhere

    def face_mobility(self, S: np.ndarray, sign: np.ndarray) -> np.ndarray:
        """Upwind total mobility at faces 0..N; ``sign`` >= 0 means outward flow."""
        lam = self.sim.kr.mobility_total(S)
        N = S.size
        mob = np.empty(N + 1)
        mob[1:N] = np.where(sign[1:N] >= 0.0, lam[:-1], lam[1:])
        mob[0] = self.sim.lam_inj_water if self.num.injection_mobility == "water" else lam[0]
        mob[N] = lam[-1]
        return mob

    def _pressure(self, st: State, dt: float, S: np.ndarray, sign: np.ndarray):
        """Sub-problem 1 with mobilities of ``S``; upwind directions made consistent."""
        for _ in range(4):
            sol = self.fm.solve(dt=dt, mobility_faces=self.face_mobility(S, sign),
                                p_old=st.p, eps_old=st.eps, P_old=st.P)
            new_sign = np.sign(sol.face_flux)
            flip = (new_sign * np.sign(sign) < 0) & (np.abs(sol.face_flux) > 0)
            if not flip[1:-1].any():
                break
            sign = np.where(new_sign == 0, sign, new_sign)
        return sol, sign

    def step(self, st: State, dt: float, sign: np.ndarray):
        """One split step; returns the new state and the splitting-error measure.

        The splitting error is measured by solving sub-problem 1 again with the mobilities of
        the new saturation: the change of the face fluxes, expressed as the saturation change
        it would cause in a cell over the step, max_i dt (|dF_{i-1/2}| + |dF_{i+1/2}|) /
        (V_i phi), and the relative change of P_inj.
        """
        num, prm = self.num, self.params
        phi_star = self.phi_star(st)
        V = self.grid.volume
        S_it = st.S
        n_newton = 0
        sol, sign = self._pressure(st, dt, S_it, sign)
        accel = Anderson(depth=2)
        for k in range(1, num.max_coupling_iterations + 1):
            eps = self.fm.volumetric_strain(sol.u)
            dzeta = prm.b * (eps - st.eps) + (sol.p - st.p) / prm.M
            self.check_storage(phi_star, dzeta, st.t + dt)
            tr = self.tr.solve(S_old=st.S, F=sol.face_flux, dt=dt, phi_star=phi_star,
                               dzeta=dzeta, S_guess=S_it)
            n_newton += tr.iterations
            if not tr.converged:
                raise StepRejected("transport Newton did not converge", tr.residual, 0.25)
            # splitting error: sub-problem 1 again with the new mobilities
            sol2, sign2 = self._pressure(st, dt, tr.S, sign)
            dF = np.abs(sol2.face_flux - sol.face_flux)
            split_S = float(np.max(dt * (dF[:-1] + dF[1:]) / (V * phi_star)))
            P_scale = max(abs(sol.P_inj), self.sim.P_floor)
            split_P = abs(sol2.P_inj - sol.P_inj) / P_scale
            split = max(split_S, split_P)
            if split <= num.coupling_tol or k == num.max_coupling_iterations:
                break
            S_it = accel.update(S_it, tr.S)
            sol, sign = (sol2, sign2) if S_it is tr.S else self._pressure(st, dt, S_it, sign2)
        new = self.sim.new_state(st, dt, phi_star, sol.P_inj, sol.u, sol.p, tr.S, eps,
                                 sol.face_flux, tr.water_flux)
        return new, np.sign(sol.face_flux), k, n_newton, split
