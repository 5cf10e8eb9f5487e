"""The time loop: steps of the coupled model, adaptive step control, events, outputs.

Each step solves the paper's equations by backward Euler, either all together by Newton's
method (``coupling="implicit"``, :mod:`.coupled`) or split as in the paper
(``coupling="sequential"``): (1) with S_w frozen, pressure, displacement and injection pressure
together (:mod:`.flow_mechanics`); (2) the water transport with p and u fixed
(:mod:`.transport`). The split's error is measured at every step by re-solving (1) with the new
saturation, and controlled (``coupling_tol``), so large steps cannot drift or oscillate
unnoticed; ``max_coupling_iterations > 1`` repeats the pair until it is below tolerance.

The step size is chosen so that the saturation changes by at most ``dS_max`` and the injection
pressure by at most ``dP_rel_max`` (relative) per step; steps that exceed twice that, or fail to
converge, are rejected and retried smaller. Steps land exactly on the output times; the
breakthrough (water mobile in the last cell, S_w > S_wc) is located as an event to within
``EVENT_TIME_TOL``.
"""

from __future__ import annotations

import math
import time as _time
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..constitutive import hoop_stress_at_port
from ..grid import RadialGrid
from ..parameters import Numerics, Parameters
from .anderson import Anderson
from .coupled import CoupledNewton
from .errors import ModelValidityError, ModelValidityWarning
from .flow_mechanics import FlowMechanics
from .guards import CRAWL_WINDOW, gave_up, out_of_range, validity_messages
from .transport import RelativePermeability, Transport
from .validity import record_node_validity_outputs

EVENT_TIME_TOL = 1.0e-4  # [s] breakthrough located to within this


@dataclass
class State:
    t: float
    P: float
    p: np.ndarray
    u: np.ndarray
    S: np.ndarray
    eps: np.ndarray
    V_w_produced: float = 0.0  # [m^3]
    V_o_produced: float = 0.0  # [m^3]
    V_w_stored: float = 0.0  # water gained by the pack, as its water equation counts it [m^3]
    V_o_system: float = 0.0  # oil that flowed back into the injection system and stays there [m^3]


@dataclass
class RunRecord:
    """Everything the time loop records; turned into a Dataset by :mod:`photoporo.results`."""

    params: Parameters
    numerics: Numerics
    grid: RadialGrid
    out_t: list = field(default_factory=list)
    out_P: list = field(default_factory=list)
    out_p: list = field(default_factory=list)
    out_u: list = field(default_factory=list)
    out_S: list = field(default_factory=list)
    out_Vwp: list = field(default_factory=list)
    out_Vop: list = field(default_factory=list)
    out_Vst: list = field(default_factory=list)
    out_Vos: list = field(default_factory=list)
    series_t: list = field(default_factory=list)
    series_P: list = field(default_factory=list)
    series_hoop: list = field(default_factory=list)
    series_dt: list = field(default_factory=list)
    breakthrough_time: float = math.nan
    steps: int = 0
    rejected_steps: int = 0
    coupling_iterations: int = 0
    newton_iterations: int = 0
    min_phi_eff: float = math.inf
    min_phi_eff_where: tuple = (math.nan, math.nan)  # (t [s], r [m])
    max_abs_strain: float = 0.0
    max_abs_strain_where: tuple = (math.nan, math.nan)
    wall_time: float = 0.0


class _Rejected(Exception):
    def __init__(self, reason: str, residual: float, factor: float = 0.5) -> None:
        super().__init__(reason)
        self.reason = reason
        self.residual = residual
        self.factor = factor


class Simulator:
    """Drives the split steps of the model for one parameter set."""

    def __init__(self, params: Parameters, numerics: Numerics) -> None:
        self.params = params
        self.num = numerics = numerics.resolved(params)  # case-dependent defaults (dt_max)
        self.grid = RadialGrid(params.r0, params.R, numerics.cells)
        self.fm = FlowMechanics(self.grid, params)
        self.kr = RelativePermeability(params)
        self.tr = Transport(self.grid.volume, self.kr, tol=numerics.newton_tol,
                            max_iterations=numerics.max_newton_iterations)
        self.lam_inj_water = float(self.kr.mobility_total(1.0))
        self.newton = CoupledNewton(
            self.grid, params, numerics, self.kr,
            self.lam_inj_water if numerics.injection_mobility == "water" else None)
        self.fs = None  # the finite-strain option (docs/finite_strain.md)
        if numerics.mechanics == "finite-strain":
            from .finite_strain_step import FiniteStrainStepper, numpy_engine
            self.num = numerics = numpy_engine(numerics)
            self.fs = FiniteStrainStepper(self)
        # smallest pressure the relative P_inj control resolves: a tenth of the steady
        # injection pressure of pure water flow (the least resistive state of the pack)
        self.P_floor = 0.1 * params.Q * math.log(params.R / params.r0) / (
            2.0 * math.pi * params.h * self.lam_inj_water)

    # ---- one step -------------------------------------------------------------------------
    def face_mobility(self, S: np.ndarray, sign: np.ndarray) -> np.ndarray:
        """Upwind total mobility at faces 0..N; ``sign`` >= 0 means outward flow."""
        lam = self.kr.mobility_total(S)
        N = S.size
        mob = np.empty(N + 1)
        mob[1:N] = np.where(sign[1:N] >= 0.0, lam[:-1], lam[1:])
        mob[0] = self.lam_inj_water if self.num.injection_mobility == "water" else lam[0]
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
        if self.fs is not None:
            return self.fs.step(st, dt, sign)
        if self.num.coupling == "implicit":
            return self.step_implicit(st, dt, sign)
        return self.step_sequential(st, dt, sign)

    def _phi_star(self, st: State) -> np.ndarray:
        prm = self.params
        if self.num.water_storage == "conservative":
            return prm.phi + prm.b * st.eps + st.p / prm.M
        return np.full_like(st.S, prm.phi)

    def _check_storage(self, phi_star: np.ndarray, dzeta: np.ndarray, t: float) -> None:
        """The coefficient of S in the water storage, phi* + d zeta, must stay positive.

        In the conservative form it is the Biot pore volume phi + b eps_kk + p/M, and the model
        cannot continue once it vanishes; in the paper's form it only limits the step.
        """
        c = phi_star + dzeta
        if np.all(c > 0.0):
            return
        i = int(np.argmin(c))
        if self.num.water_storage == "conservative":
            msg = (f"the Biot pore volume phi + b eps_kk + p/M = {c[i]:.3g} <= 0 at "
                   f"r = {self.grid.r[i]:.4g} m, t = {t:.4g} s: the linear small-strain model "
                   "is invalid here (water_storage='paper' keeps integrating it)")
            raise ModelValidityError(msg)
        raise _Rejected("storage coefficient phi + d zeta <= 0", float(c[i]), 0.5)

    def _new_state(self, st, dt, phi_star, P, u, p, S, eps, F, Fw) -> State:
        prm = self.params
        dzeta = prm.b * (eps - st.eps) + (p - st.p) / prm.M
        two_pi_h = 2 * math.pi * prm.h
        stored = two_pi_h * float(np.sum(self.grid.volume * (phi_star * (S - st.S) + S * dzeta)))
        return State(t=st.t + dt, P=P, p=p, u=u, S=S, eps=eps,
                     V_w_stored=st.V_w_stored + stored,
                     V_o_system=st.V_o_system + dt * two_pi_h * (Fw[0] - F[0]),
                     V_w_produced=st.V_w_produced + dt * two_pi_h * Fw[-1],
                     V_o_produced=st.V_o_produced + dt * two_pi_h * (F[-1] - Fw[-1]))

    def extrapolated_guess(self, st, dt: float):
        """Newton's first iterate: the linear extrapolation of the last two states to t + dt
        (None on the first step), S kept in [0, 1]."""
        prev = self._prev
        if prev is None or not prev.t < st.t:
            return None
        w = dt / (st.t - prev.t)
        return (st.P + w * (st.P - prev.P), st.u + w * (st.u - prev.u),
                st.p + w * (st.p - prev.p), np.clip(st.S + w * (st.S - prev.S), 0.0, 1.0))

    def step_implicit(self, st: State, dt: float, sign: np.ndarray):
        """One fully implicit step (:mod:`.coupled`)."""
        prm = self.params
        phi_star = self._phi_star(st)
        guess = self.extrapolated_guess(st, dt)
        res = self.newton.solve(dt=dt, P_old=st.P, u_old=st.u, p_old=st.p, S_old=st.S,
                                eps_old=st.eps, phi_star=phi_star, guess=guess)
        if not res.converged:
            raise _Rejected("coupled Newton did not converge", res.residual, 0.25)
        eps = self.fm.volumetric_strain(res.u)
        dzeta = prm.b * (eps - st.eps) + (res.p - st.p) / prm.M
        self._check_storage(phi_star, dzeta, st.t + dt)
        new = self._new_state(st, dt, phi_star, res.P_inj, res.u, res.p, res.S, eps,
                              res.face_flux, res.water_flux)
        return new, np.sign(res.face_flux), 1, res.iterations, 0.0

    def step_sequential(self, st: State, dt: float, sign: np.ndarray):
        """One split step; returns the new state and the splitting-error measure.

        The splitting error is measured by solving sub-problem 1 again with the mobilities of
        the new saturation: the change of the face fluxes, expressed as the saturation change
        it would cause in a cell over the step, max_i dt (|dF_{i-1/2}| + |dF_{i+1/2}|) /
        (V_i phi), and the relative change of P_inj. With ``max_coupling_iterations > 1``
        the pair of sub-problems is repeated until that measure is below ``coupling_tol``.
        """
        num, prm = self.num, self.params
        phi_star = self._phi_star(st)
        V = self.grid.volume
        S_it = st.S
        n_newton = 0
        sol, sign = self._pressure(st, dt, S_it, sign)
        accel = Anderson(depth=2)
        for k in range(1, num.max_coupling_iterations + 1):
            eps = self.fm.volumetric_strain(sol.u)
            dzeta = prm.b * (eps - st.eps) + (sol.p - st.p) / prm.M
            self._check_storage(phi_star, dzeta, st.t + dt)
            tr = self.tr.solve(S_old=st.S, F=sol.face_flux, dt=dt, phi_star=phi_star,
                               dzeta=dzeta, S_guess=S_it)
            n_newton += tr.iterations
            if not tr.converged:
                raise _Rejected("transport Newton did not converge", tr.residual, 0.25)
            # splitting error: sub-problem 1 again with the new mobilities
            sol2, sign2 = self._pressure(st, dt, tr.S, sign)
            dF = np.abs(sol2.face_flux - sol.face_flux)
            split_S = float(np.max(dt * (dF[:-1] + dF[1:]) / (V * phi_star)))
            P_scale = max(abs(sol.P_inj), self.P_floor)
            split_P = abs(sol2.P_inj - sol.P_inj) / P_scale
            split = max(split_S, split_P)
            if split <= num.coupling_tol or k == num.max_coupling_iterations:
                break
            S_it = accel.update(S_it, tr.S)
            sol, sign = (sol2, sign2) if S_it is tr.S else self._pressure(st, dt, S_it, sign2)
        new = self._new_state(st, dt, phi_star, sol.P_inj, sol.u, sol.p, tr.S, eps,
                              sol.face_flux, tr.water_flux)
        return new, np.sign(sol.face_flux), k, n_newton, split

    # ---- the loop -------------------------------------------------------------------------
    def hoop_at_port(self, st: State) -> float:
        """sigma'_thetatheta at r = r0 [Pa] (:func:`photoporo.constitutive.hoop_stress_at_port`)."""
        prm = self.params
        if self.fs is not None:
            return self.fs.hoop_at_port(st)
        return float(hoop_stress_at_port(st.eps[0], st.p[0], st.P, prm.lam, prm.G, prm.b))

    def run(self, progress=None) -> RunRecord:
        """Run the case to t_end; ``progress(t)`` is called as the run advances.

        ``Numerics.engine = "numba"`` with the implicit coupling runs the compiled copy of this
        loop (:mod:`.engine_numba`); everything else runs the loop below (the reference), which
        is also the generic driver: a subclass that overrides a step method (another model)
        always runs here, whatever the engine.
        """
        num, prm, grid = self.num, self.params, self.grid
        N = grid.cells
        wall0 = _time.perf_counter()
        rec = RunRecord(params=prm, numerics=num, grid=grid)
        self._prev = None
        compiled = compiled_loop() if (num.engine == "numba" and num.coupling == "implicit"
                                       and self._is_the_linear_model()) else None
        if compiled is not None:
            compiled(self, rec, progress, wall0)
            record_node_validity_outputs(rec, grid, prm)  # the port and wall nodes
            rec.wall_time = _time.perf_counter() - wall0
            self._warn_validity(rec)
            return rec
        S0 = np.full(N, prm.S_wi)
        st = State(t=0.0, P=0.0, p=np.zeros(N), u=np.zeros(N + 1), S=S0, eps=np.zeros(N))
        out_times = num.times()
        self._record_output(rec, st)
        self._record_series(rec, st, 0.0)
        sign = np.ones(N + 1)
        dt_prop = num.dt_initial  # proposed step [s]
        P_max_seen = 0.0
        k_out = 1
        broke = prm.S_wi > prm.S_wc  # water mobile from the start: no breakthrough event
        last_residual = math.nan
        t_end = float(out_times[-1])
        t_window = 0.0  # time at the start of the current crawl window
        while k_out < len(out_times):
            t_target = out_times[k_out]
            dt_prop = min(dt_prop, num.dt_max)
            remaining = t_target - st.t
            landing = dt_prop >= remaining or remaining - dt_prop < 1e-3 * dt_prop
            dt = remaining if landing else dt_prop
            try:
                if dt < num.dt_min:
                    msg = (f"time step {dt:.3g} s fell below dt_min = {num.dt_min:.3g} s")
                    raise self.gave_up(msg, rec, st.t, last_residual)
                if rec.steps + rec.rejected_steps >= num.max_steps:
                    msg = f"passed the step budget max_steps = {num.max_steps}"
                    raise self.gave_up(msg, rec, st.t, last_residual)
                if num.max_wall_s is not None and _time.perf_counter() - wall0 > num.max_wall_s:
                    msg = f"passed the wall-time budget max_wall_s = {num.max_wall_s:g} s"
                    raise self.gave_up(msg, rec, st.t, last_residual)
                new, new_sign, k_it, n_newton, split = self.step(st, dt, sign)
                # step-size control
                dS = float(np.max(np.abs(new.S - st.S)))
                P_floor = max(1e-3 * P_max_seen, self.P_floor)
                # the first step may jump from rest (with c_sys = 0 the port pressure jumps
                # at t = 0+ whatever the step): only later steps control P_inj's change
                dP = 0.0 if rec.steps == 0 else abs(new.P - st.P) / max(
                    abs(new.P), abs(st.P), P_floor)
                ratio = max(dS / num.dS_max, dP / num.dP_rel_max, split / num.coupling_tol)
                if ratio > 2.0:
                    raise _Rejected("step-size control", ratio, max(0.1, 0.8 / ratio))
                if not broke and new.S[-1] > prm.S_wc:
                    if dt > EVENT_TIME_TOL:
                        raise _Rejected("locating breakthrough", ratio, 0.5)
                    s0, s1 = st.S[-1], new.S[-1]
                    frac = (prm.S_wc - s0) / (s1 - s0) if s1 > s0 else 1.0
                    rec.breakthrough_time = st.t + frac * dt
                    broke = True
            except _Rejected as rej:
                rec.rejected_steps += 1
                last_residual = rej.residual
                dt_prop = dt * rej.factor
                continue
            # accept
            rec.steps += 1
            rec.coupling_iterations += k_it
            rec.newton_iterations += n_newton
            sign = np.where(new_sign == 0, sign, new_sign)
            self._prev = st
            st = new
            if landing:
                st.t = float(t_target)
            P_max_seen = max(P_max_seen, abs(st.P))
            self._check_validity(rec, st)
            if rec.steps % CRAWL_WINDOW == 0:
                floor = (t_end - st.t) / num.max_steps
                if st.t - t_window < CRAWL_WINDOW * floor:
                    mean = (st.t - t_window) / CRAWL_WINDOW
                    msg = (f"crawling: the mean step of the last {CRAWL_WINDOW} steps, "
                           f"{mean:.3g} s, is below the floor (t_end - t)/max_steps = "
                           f"{floor:.3g} s")
                    raise self.gave_up(msg, rec, st.t, last_residual)
                t_window = st.t
            self._record_series(rec, st, dt)
            if progress is not None:
                progress(st.t)
            if landing:
                self._record_output(rec, st)
                k_out += 1
            growth = num.dt_growth if ratio <= 0 else min(num.dt_growth, 0.9 / ratio)
            next_dt = dt * growth
            if landing and ratio <= 1.0:
                next_dt = max(next_dt, dt_prop)  # a short landing step does not reset dt
            dt_prop = next_dt
        rec.wall_time = _time.perf_counter() - wall0
        if self.fs is None:
            record_node_validity_outputs(rec, grid, prm)  # the port and wall nodes
        self._warn_validity(rec)
        return rec

    _COMPILED_METHODS = ("step", "step_implicit", "_phi_star", "_check_storage", "_new_state",
                         "hoop_at_port", "_check_validity", "_record_series")

    def _is_the_linear_model(self) -> bool:
        """True unless a subclass changed what the compiled loop transcribes."""
        return all(getattr(type(self), m) is getattr(Simulator, m) for m in self._COMPILED_METHODS)

    def _record_output(self, rec: RunRecord, st: State) -> None:
        rec.out_t.append(st.t)
        rec.out_P.append(st.P)
        rec.out_p.append(st.p.copy())
        rec.out_u.append(st.u.copy())
        rec.out_S.append(st.S.copy())
        rec.out_Vwp.append(st.V_w_produced)
        rec.out_Vop.append(st.V_o_produced)
        rec.out_Vst.append(st.V_w_stored)
        rec.out_Vos.append(st.V_o_system)

    def _record_series(self, rec: RunRecord, st: State, dt: float) -> None:
        rec.series_t.append(st.t)
        rec.series_P.append(st.P)
        rec.series_hoop.append(self.hoop_at_port(st))
        rec.series_dt.append(dt)

    def _check_validity(self, rec: RunRecord, st: State) -> None:
        if self.fs is not None:  # the finite-strain model guards its own range
            return
        prm = self.params
        phi_eff = prm.phi + prm.b * st.eps + st.p / prm.M
        i = int(np.argmin(phi_eff))
        if phi_eff[i] < rec.min_phi_eff:
            rec.min_phi_eff = float(phi_eff[i])
            rec.min_phi_eff_where = (st.t, float(self.grid.r[i]))
        _, eps_rr, eps_tt = self.grid.strains(st.u)
        a = np.maximum(np.maximum(np.abs(eps_rr), np.abs(eps_tt)), np.abs(st.eps))
        j = int(np.argmax(a))
        if a[j] > rec.max_abs_strain:
            rec.max_abs_strain = float(a[j])
            rec.max_abs_strain_where = (st.t, float(self.grid.r[j]))
        if a[j] > self.num.strain_limit or phi_eff[i] < self.num.pore_volume_limit:
            raise out_of_range(self.num, st.t, rec.steps, float(a[j]), float(self.grid.r[j]),
                               float(phi_eff[i]), float(self.grid.r[i]))

    def gave_up(self, reason: str, rec: RunRecord, t: float, residual: float):
        """The ConvergenceError of a run that cannot finish, with its likely cause."""
        return gave_up(reason, self.num, t, rec.steps, residual, rec.max_abs_strain,
                       rec.min_phi_eff)

    def _warn_validity(self, rec: RunRecord) -> None:
        for msg in validity_messages(rec.min_phi_eff, rec.min_phi_eff_where, rec.max_abs_strain,
                                     rec.max_abs_strain_where, self.num.strain_warning):
            warnings.warn(msg, ModelValidityWarning, stacklevel=3)


_NUMBA_MISSING_WARNED = False


def compiled_loop():
    """:func:`.loop_numba.run_compiled`, or None (one warning) if numba cannot be imported."""
    global _NUMBA_MISSING_WARNED
    try:
        from .engine_numba import run_compiled, warm_up_note
    except ImportError as exc:
        if not _NUMBA_MISSING_WARNED:
            warnings.warn(f"numba is unavailable ({exc}); engine='numba' runs as engine='numpy'",
                          RuntimeWarning, stacklevel=3)
            _NUMBA_MISSING_WARNED = True
        return None
    warm_up_note()
    return run_compiled
