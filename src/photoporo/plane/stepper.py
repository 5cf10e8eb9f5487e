"""One split step of the plane model, kept apart from the time loop (a *stepper*).

``initial_state()``, ``step(state, dt) -> state`` (raises the controller's
:class:`~photoporo.model.controller.StepRejected` with a reason, a residual and a step factor
when the step fails, so it retries smaller) and the queries a controller needs:
:meth:`outlet_saturation` (breakthrough), :meth:`hoop_at_port`, :meth:`injection_pressure`.
A step is the paper's split, as the radial model's
``coupling="sequential"``: (1) p, u, P_inj with S_w and damage frozen (:mod:`.flow`),
(2) water transport with p, u fixed (:mod:`.transport`), the splitting error measured by
solving (1) again with the new saturation (:meth:`PlaneStepper.split_error`), (3) with
``fracture="phase-field"`` the damage (:mod:`.damage`) from the new strains, which degrades
the stiffness and raises the permeability of the next step (staggered).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..model.anderson import Anderson
from ..model.controller import StepRejected  # the controller's: it retries these smaller
from ..model.transport import RelativePermeability
from ..parameters import PLANE_COUPLINGS, Numerics, Parameters
from . import damage as dmg
from . import split
from .flow import FlowMechanics, Transmissibility
from .grid import PolarGrid
from .heterogeneity import permeability_multiplier
from .implicit import ImplicitCoupling
from .mechanics import MechanicsOperators
from .transport import PlaneTransport

RESIDUAL_STIFFNESS = 1e-3  # k_res: a broken cell keeps this fraction of its tensile stiffness
MAX_DAMAGE_CHANGE = 0.5  # largest damage change of a cell in one accepted step [-]
DAMAGE_ITERATIONS = 10  # staggered damage-flow-mechanics iterations of an implicit step
FLIP_FLOOR = 1e-9  # relative size below which a flux's direction is not re-iterated
SPLIT_ESTIMATES = ("flux", "water-residual")  # measures of the split's saturation error


@dataclass
class PlaneState:
    """The state of the plane model (cell fields (N, M), u flat (2 N M,)) in SI units."""

    t: float
    P: float
    p: np.ndarray
    u: np.ndarray
    S: np.ndarray
    eps: np.ndarray
    d: np.ndarray
    H: np.ndarray  # damage history [J/m^3]
    sign_r: np.ndarray  # flow directions of the last step (radial, angular faces)
    sign_t: np.ndarray
    V_w_produced: float = 0.0  # [m^3]
    V_o_produced: float = 0.0
    V_w_stored: float = 0.0
    V_o_system: float = 0.0
    split: float = 0.0  # splitting error of the step that made this state [-]
    newton_iterations: int = 0
    coupling_iterations: int = 1  # flow-transport passes of the step that made this state
    info: dict = field(default_factory=dict)
    prev: tuple | None = None  # (t, P, u, p, S) of the state before: the implicit's predictor


class PlaneStepper:
    """The plane model's step for a parameter set and numerical settings.

    ``coupling`` (default ``numerics.plane_coupling``): ``"sequential"``, the paper's split,
    ``"implicit"``, one Newton solve of P_inj, u, p and S_w a step (:mod:`.implicit`)
    with the damage iterated to a fixed point (:meth:`_implicit_step`), or ``"hybrid"``: the
    split's steps until the breakthrough (S_w of a wall cell above S_wc), the implicit's
    after it (:meth:`uses_implicit`). After the breakthrough the split's error at the drained
    wall holds its steps at ~2 ms while the implicit's are bounded only by dS_max; before it,
    the split's steps are the cheaper (docs/plane_model.md, "The couplings").

    ``split_estimate`` is the measure of the split's saturation error (:meth:`split_error`):
    ``"flux"`` (the default, the radial model's) or ``"water-residual"`` (fewer steps after
    fracturing: 418 against 634 on the README case at 64 x 128 to 0.3 s). Not the default yet:
    with it the coarsest grid of the fracturing convergence test (8 x 16) gives its
    time-converged fracture length at 0.3 s, 4.5 mm (also "flux"'s with coupling_tol <= 0.005),
    where "flux" at coupling_tol = 0.01 gives 2.25 mm, and the test's 2.25, 4.5, 5.6 mm on
    8 x 16, 16 x 32, 32 x 64 cells become 4.5, 4.5, 5.6 mm: not converging on these grids.
    """

    def __init__(self, params: Parameters, numerics: Numerics, *,
                 split_estimate: str = "flux", coupling: str | None = None) -> None:
        coupling = numerics.plane_coupling if coupling is None else coupling
        if split_estimate not in SPLIT_ESTIMATES:
            msg = f"split_estimate = {split_estimate!r}; valid: {', '.join(SPLIT_ESTIMATES)}"
            raise ValueError(msg)
        if coupling not in PLANE_COUPLINGS:
            msg = f"coupling = {coupling!r}; valid: {', '.join(PLANE_COUPLINGS)}"
            raise ValueError(msg)
        self.split_estimate, self.coupling = split_estimate, coupling
        self.params, self.num = params, numerics
        self.grid = g = PolarGrid(params.r0, params.R, numerics.cells, numerics.cells_theta)
        self.ops = MechanicsOperators(g)
        self.fm = FlowMechanics(g, params, self.ops)
        self.trans = Transmissibility(g)
        self.kr = RelativePermeability(params)
        self.transport = PlaneTransport(g.area, self.kr, tol=numerics.newton_tol,
                                        max_iterations=numerics.max_newton_iterations)
        self.lam_inj = float(self.kr.mobility_total(1.0))
        self.k_het = permeability_multiplier(g, cv=params.k0_heterogeneity,
                                             length=params.heterogeneity_length,
                                             seed=params.heterogeneity_seed)
        self.fracture = params.fracture == "phase-field"
        self.E0 = params.young_modulus
        self.damage = dmg.CohesiveDamage(E0=self.E0, sigma_c=params.sigma_c,
                                         G_f=params.fracture_energy_value, ell=params.damage_length)
        self.laplacian = dmg.laplacian_matrix(self.trans.radial, self.trans.angular)
        self.P_floor = 0.1 * params.Q * math.log(params.R / params.r0) / (
            2.0 * math.pi * params.h * self.lam_inj)
        self._moduli_key = None
        self._moduli = None  # the cell moduli of the assembled elastic block
        self.damage_iterations = DAMAGE_ITERATIONS  # of an implicit step (_implicit_step)
        self.implicit = None if coupling == "sequential" else ImplicitCoupling(
            self, tol=numerics.newton_tol, max_iterations=numerics.max_newton_iterations)

    # ---- state --------------------------------------------------------------------------
    def initial_state(self) -> PlaneState:
        g, prm = self.grid, self.params
        z = np.zeros((g.N, g.M))
        return PlaneState(t=0.0, P=0.0, p=z.copy(), u=np.zeros(self.ops.nu),
                          S=np.full((g.N, g.M), prm.S_wi), eps=z.copy(), d=z.copy(),
                          H=np.full((g.N, g.M), self.damage.H0), sign_r=np.ones((g.N + 1, g.M)),
                          sign_t=np.ones((g.N, g.M)))

    def outlet_saturation(self, st: PlaneState) -> float:
        """Largest S_w in the ring of cells at the wall [-] (breakthrough when > S_wc)."""
        return float(np.max(st.S[-1]))

    def injection_pressure(self, st: PlaneState) -> float:
        """P_inj [Pa]."""
        return st.P

    def hoop_at_port(self, st: PlaneState) -> float:
        """Largest hoop effective stress at r = r0 over theta [Pa].

        sigma'_rr(r0) = -(1 - b) P_inj (the traction with p(r0) = P_inj, as the radial model),
        eps_tt(r0) = (u_r(r0) + d u_theta / d theta)/r0 with u_theta of the first ring, and
        plane strain: sigma'_tt = lambda/(lambda+2G) sigma'_rr + 4G(lambda+G)/(lambda+2G) eps_tt.
        With damage, only the port cells outside the crack band (g(d) >= 0.5, as the strain
        guard of :mod:`.run`) count: a broken cell's eps_tt is a crack's smeared opening, and
        the intact skeleton's stress computed from it would be meaningless (52 K in the
        paper's calibrated fracturing case). With every port cell broken the result is 0.
        """
        prm, g = self.params, self.grid
        M = g.M
        n = g.size
        ur0 = st.u[:M]
        ut0 = st.u[n:n + M]
        eps_tt = (ur0 + (ut0 - np.roll(ut0, 1)) / g.dtheta) / g.r0
        lam, G = prm.lam, prm.G
        H = lam + 2.0 * G
        s_rr = -(1.0 - prm.b) * st.P
        hoop = lam / H * s_rr + 4.0 * G * (lam + G) / H * eps_tt
        if self.fracture:
            intact = self.damage.g(st.d[0]) >= 0.5
            if not intact.any():
                return 0.0
            hoop = hoop[intact]
        return float(np.max(hoop))

    # ---- fields of a state -------------------------------------------------------------
    def k_cell(self, d: np.ndarray) -> np.ndarray:
        """k / k0 of each cell (heterogeneity, damage) [-]."""
        if not self.fracture:
            return self.k_het
        return dmg.damaged_permeability(self.k_het, d, self.params.damaged_permeability_ratio)

    def _spectral(self, st: PlaneState) -> bool:
        return self.fracture and self.params.damage_split == "spectral" and np.any(st.d > 0.0)

    def moduli(self, st: PlaneState) -> tuple[np.ndarray, ...]:
        """The cell stiffnesses [Pa], flat, degraded by damage in tension: Lame constants
        (lambda, G), or with ``damage_split = "spectral"`` and damage the 1-tuple of the
        lagged Voigt coefficients C (6, N M) at the last accepted strain (:mod:`.split`)."""
        prm = self.params
        n = self.grid.size
        if not self.fracture or not np.any(st.d > 0.0):
            return np.full(n, prm.lam), np.full(n, prm.G)
        gd = self.damage.g(st.d.ravel()) + RESIDUAL_STIFFNESS
        if self._spectral(st):
            return (split.spectral_moduli(prm.lam, prm.G, gd, *self.ops.strains(st.u)),)
        return dmg.degraded_moduli(prm.K, prm.G, gd, st.eps.ravel() > 0.0)

    def effective_stresses(self, st: PlaneState):
        """(sigma'_rr, sigma'_tt, sigma'_rt) at the cells [Pa], flat, with the degraded moduli
        (the spectral split's exact stress at the state's strain)."""
        err, ett, gam = self.ops.strains(st.u)
        if self._spectral(st):
            prm = self.params
            gd = self.damage.g(st.d.ravel()) + RESIDUAL_STIFFNESS
            return split.spectral_stress(prm.lam, prm.G, gd, err, ett, gam)
        lam, G = self.moduli(st)
        ekk = err + ett
        return lam * ekk + 2.0 * G * err, lam * ekk + 2.0 * G * ett, G * gam

    def _undamaged_sigma1(self, u: np.ndarray) -> np.ndarray:
        prm = self.params
        err, ett, gam = self.ops.strains(u)
        ekk = err + ett
        return dmg.principal_max(prm.lam * ekk + 2 * prm.G * err,
                                 prm.lam * ekk + 2 * prm.G * ett, prm.G * gam)

    # ---- the step ------------------------------------------------------------------------
    def _pressure(self, st: PlaneState, dt: float, S: np.ndarray, sign_r, sign_t):
        lam_cell = self.kr.mobility_total(S)
        kc = self.k_cell(st.d)
        for _ in range(4):
            mr, mt = self.fm.face_mobilities(lam_cell, kc, self.lam_inj, sign_r, sign_t)
            sol = self.fm.solve(dt=dt, mob_r=mr, mob_t=mt, p_old=st.p.ravel(),
                                eps_old=st.eps.ravel(), P_old=st.P)
            nr, nt = np.sign(sol.F_r), np.sign(sol.F_t)
            # a flip counts where the flux is above the round-off of the largest one: angular
            # fluxes of a nearly axisymmetric state are noise whose sign changes every solve
            floor = FLIP_FLOOR * float(np.max(np.abs(sol.F_r)))
            flip_r = (nr * np.sign(sign_r) < 0) & (np.abs(sol.F_r) > floor)
            flip_t = (nt * np.sign(sign_t) < 0) & (np.abs(sol.F_t) > floor)
            if not flip_r[1:-1].any() and not flip_t.any():
                break
            sign_r = np.where(nr == 0, sign_r, nr)
            sign_t = np.where(nt == 0, sign_t, nt)
        return sol, sign_r, sign_t

    def _phi_star(self, st: PlaneState) -> np.ndarray:
        prm = self.params
        if self.num.water_storage == "conservative":
            return prm.phi + prm.b * st.eps + st.p / prm.M
        return np.full_like(st.S, prm.phi)

    def _check_storage(self, c: np.ndarray, t: float) -> None:
        """The coefficient of S in the water storage, phi* + d zeta, must stay positive."""
        if np.all(c > 0.0):
            return
        if self.num.water_storage == "conservative":
            from ..model.errors import ModelValidityError
            msg = (f"the Biot pore volume phi + b eps_kk + p/M = {float(c.min()):.3g} <= 0 at "
                   f"t = {t:.4g} s: the linear small-strain model is invalid here")
            raise ModelValidityError(msg)
        raise StepRejected("storage coefficient phi + d zeta <= 0", float(c.min()), 0.5)

    def _storage_change(self, st: PlaneState, sol):
        """(eps_kk, p, d zeta = b d eps_kk + d p / M) of the cells after ``sol`` (N, M)."""
        g, prm = self.grid, self.params
        eps = self.ops.volumetric_strain(sol.u).reshape(g.N, g.M)
        p = sol.p.reshape(g.N, g.M)
        return eps, p, prm.b * (eps - st.eps) + (p - st.p) / prm.M

    def split_error(self, st: PlaneState, dt: float, sol, sol2, S: np.ndarray,
                    phi_star: np.ndarray) -> float:
        """The split's saturation error of a step [-]: sub-problem 1 solved with the mobilities
        of S^n (``sol``) and again with those of the transported S (``sol2``).

        ``"water-residual"``: the largest |R_c| / (A_c phi*_c) of the water balance at S with
        ``sol2``'s fluxes, dispersion and storage change (``sol``'s make it zero), the explicit
        estimate of the change of S_c that re-solving the transport with them would make. On the
        README's fracturing case (32 x 64 to 1.2 s, 753 steps with an error above 1e-4) that
        change, computed by re-solving, was 0.39-0.99 (median 0.97) times this estimate: never
        above it. ``"flux"``, the radial model's, dt sum_faces |dF| / (A_c phi*_c), bounds it by
        counting every face's change of the *total* flux: in the crack band, water-filled
        (f_w ~ 1) and carrying most of the flow, the changes in and out cancel and leave S
        unchanged, but it counts them; it was a median 3.6 times the change (95th percentile
        16, largest 29), and bounded the steps after fracturing.
        """
        g = self.grid
        if self.split_estimate == "flux":
            dFr, dFt = np.abs(sol2.F_r - sol.F_r), np.abs(sol2.F_t - sol.F_t)
            around = dFr[:-1] + dFr[1:] + dFt + np.roll(dFt, 1, axis=1)
            return float(np.max(dt * around / (g.area * phi_star)))
        _, _, dzeta2 = self._storage_change(st, sol2)
        Dr, Dt = self.transport.dispersion(sol2.F_r, sol2.F_t, self.trans,
                                           self.params.dispersion_length)
        err = self.transport.saturation_error(S=S, S_old=st.S, F_r=sol2.F_r, F_t=sol2.F_t,
                                              Dr=Dr, Dt=Dt, dt=dt, phi_star=phi_star,
                                              dzeta=dzeta2)
        return float(np.max(err))

    def _use_moduli(self, st: PlaneState) -> None:
        """Assemble the elastic block for the state's damage (kept while it is unchanged)."""
        key = self._moduli_key
        fresh = key is not None and key[0] is st.d and key[1] is st.eps
        if self.fm._K is None or (self.fracture and not fresh):
            mod = self.moduli(st)
            old = self._moduli
            if old is None or len(old) != len(mod) or \
                    not all(np.array_equal(a, b) for a, b in zip(mod, old, strict=True)):
                self.fm.set_moduli(*mod)  # rebuilt only when a modulus changed
                self._moduli = mod
            self._moduli_key = (st.d, st.eps)  # held, so identity is a valid cache key

    def uses_implicit(self, st: PlaneState) -> bool:
        """Whether the step from ``st`` is the implicit coupling's: always with ``"implicit"``,
        never with ``"sequential"``, and with ``"hybrid"`` once a wall cell's S_w is above
        S_wc (the breakthrough criterion of the time loop, :meth:`outlet_saturation`)."""
        if self.coupling == "hybrid":
            return self.outlet_saturation(st) > self.params.S_wc
        return self.coupling == "implicit"

    def step(self, st: PlaneState, dt: float) -> PlaneState:
        """One step from ``st`` over ``dt`` [s] (the split, or with the implicit coupling
        one Newton solve of p, u, P_inj and S_w: :meth:`uses_implicit`); raises
        :class:`StepRejected`."""
        self._use_moduli(st)
        phi_star = self._phi_star(st)
        if self.uses_implicit(st):
            return self._implicit_step(st, dt, phi_star)
        return self._split_step(st, dt, phi_star)

    def _implicit_step(self, st: PlaneState, dt: float, phi_star: np.ndarray) -> PlaneState:
        """The coupled Newton solve, and with damage the staggered iterations: the damage of
        the solution, the coupled solve again with it, until the damage changes by at most
        ``coupling_tol`` between iterations (at most ``DAMAGE_ITERATIONS``; the last change is
        the step's splitting error, so the step control shortens steps that need more).

        Without them (one damage update a step, as the split) the crack's growth lags by a
        step, and the implicit coupling's longer steps made it grow too slowly: on the README
        case at 32 x 64 the breakthrough came at 1.007 s against 0.814-0.818 s time-converged
        (docs/plane_model.md, "The couplings")."""
        d_it, newton, change, k = st.d, 0, 0.0, 0
        dH = res = None
        for k in range(1, self.damage_iterations + 1):
            res = self.implicit.solve(st, dt, phi_star, self.k_cell(d_it), start=res)
            if not res.converged:
                raise StepRejected("coupled Newton did not converge", res.residual, 0.5)
            newton += res.iterations
            if not self.fracture:
                break
            dH = self._damage(st, res.sol)
            change = float(np.max(np.abs(dH[0] - d_it)))
            if change <= self.num.coupling_tol or k == self.damage_iterations:
                break
            d_it = dH[0]
            self._use_moduli(replace(st, d=d_it))
        eps, p, dzeta = self._storage_change(st, res.sol)
        self._check_storage(phi_star + dzeta, st.t + dt)
        return self._finish(st, dt, res.sol, res.S, res.Fw_in, res.Fw_out, phi_star,
                            (eps, p, dzeta), (res.sign_r, res.sign_t),
                            change if k > 1 else 0.0, newton, k, dH)

    def transport_pass(self, st: PlaneState, dt: float, sol, phi_star: np.ndarray,
                       S_guess: np.ndarray | None = None):
        """((eps_kk, p, d zeta), transport result): sub-problem 2 with sub-problem 1's solution
        ``sol`` (its storage change checked, its fluxes' dispersion)."""
        eps, p, dzeta = self._storage_change(st, sol)
        self._check_storage(phi_star + dzeta, st.t + dt)
        Dr, Dt = self.transport.dispersion(sol.F_r, sol.F_t, self.trans,
                                           self.params.dispersion_length)
        tr = self.transport.solve(S_old=st.S, F_r=sol.F_r, F_t=sol.F_t, Dr=Dr, Dt=Dt, dt=dt,
                                  phi_star=phi_star, dzeta=dzeta, S_guess=S_guess)
        return (eps, p, dzeta), tr

    def _split_step(self, st: PlaneState, dt: float, phi_star: np.ndarray) -> PlaneState:
        """The split's flow-transport passes of a step (``coupling = "sequential"``)."""
        sol, sign_r, sign_t = self._pressure(st, dt, st.S, st.sign_r, st.sign_t)
        S_it, newton = st.S, 0
        accel = Anderson(depth=2)
        for k in range(1, self.num.max_coupling_iterations + 1):
            (eps, p, dzeta), tr = self.transport_pass(st, dt, sol, phi_star,
                                                      None if k == 1 else S_it)
            newton += tr.iterations
            if not tr.converged:
                raise StepRejected("transport Newton did not converge", tr.residual, 0.25)
            # splitting error: sub-problem 1 again with the new mobilities (as the radial split)
            sol2, sign2_r, sign2_t = self._pressure(st, dt, tr.S, sign_r, sign_t)
            split_S = self.split_error(st, dt, sol, sol2, tr.S, phi_star)
            split_P = abs(sol2.P_inj - sol.P_inj) / max(abs(sol.P_inj), self.P_floor)
            if max(split_S, split_P) <= self.num.coupling_tol or \
                    k == self.num.max_coupling_iterations:
                break
            # another pass (max_coupling_iterations > 1), Anderson-mixed as the radial split
            S_new = accel.update(S_it.ravel(), tr.S.ravel()).reshape(tr.S.shape)
            if S_new is tr.S or np.array_equal(S_new, tr.S):
                sol, sign_r, sign_t = sol2, sign2_r, sign2_t
            else:
                sol, sign_r, sign_t = self._pressure(st, dt, S_new, sign2_r, sign2_t)
            S_it = S_new
        return self._finish(st, dt, sol, tr.S, tr.Fw_in, tr.Fw_out, phi_star, (eps, p, dzeta),
                            (sign_r, sign_t), max(split_S, split_P), newton, k)

    def _damage(self, st: PlaneState, sol) -> tuple[np.ndarray, np.ndarray]:
        """(d, H) (N, M) of the step's displacements from the state's history (staggered)."""
        g = self.grid
        H = self.damage.history(st.H.ravel(), self._undamaged_sigma1(sol.u))
        d_new, _, res, ok = self.damage.solve(H, st.d.ravel(), g.area.ravel(), self.laplacian)
        if not ok:
            raise StepRejected("damage Newton did not converge", res, 0.5)
        dd = float(np.max(d_new - st.d.ravel()))
        if dd > MAX_DAMAGE_CHANGE:
            raise StepRejected("damage change per step", dd, 0.5)
        return d_new.reshape(g.N, g.M), H.reshape(g.N, g.M)

    def _finish(self, st: PlaneState, dt: float, sol, S, Fw_in, Fw_out, phi_star, fields,
                signs, split_err: float, newton: int, k: int, dH=None) -> PlaneState:
        """The damage (staggered; ``dH`` if computed) and the new state with its balances."""
        prm, g = self.params, self.grid
        eps, p, dzeta = fields
        sign_r, sign_t = signs
        d, H = st.d, st.H
        if self.fracture:
            d, H = self._damage(st, sol) if dH is None else dH
        h = prm.h
        stored = h * float(np.sum(g.area * (phi_star * (S - st.S) + S * dzeta)))
        F0, FN = sol.F_r[0], sol.F_r[-1]
        return PlaneState(
            t=st.t + dt, P=sol.P_inj, p=p, u=sol.u, S=S, eps=eps, d=d, H=H,
            sign_r=np.where(np.sign(sol.F_r) == 0, sign_r, np.sign(sol.F_r)),
            sign_t=np.where(np.sign(sol.F_t) == 0, sign_t, np.sign(sol.F_t)),
            V_w_stored=st.V_w_stored + stored,
            V_o_system=st.V_o_system + dt * h * float(np.sum(Fw_in - F0)),
            V_w_produced=st.V_w_produced + dt * h * float(np.sum(Fw_out)),
            V_o_produced=st.V_o_produced + dt * h * float(np.sum(FN - Fw_out)),
            split=split_err, newton_iterations=newton,
            coupling_iterations=k, prev=(st.t, st.P, st.u, st.p, st.S))
