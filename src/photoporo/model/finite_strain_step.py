"""The finite-strain option inside the time loop: one step, its guards, the port's hoop stress.

:class:`FiniteStrainStepper` is the stepper the one step controller (:mod:`.controller`) drives
when ``Numerics.mechanics == "finite-strain"``. The state keeps the same fields as the
linear model's, with ``eps`` = J - 1 (the cell's exact relative volume change), so the water
accounting of the time loop (phi_L^n (S - S^n) + S (phi_L - phi_L^n) = phi_L S - phi_L^n S^n)
is the conservative finite-strain balance.

A converged step is refused (and retried smaller) if any cell reaches a current porosity
outside (0, 1): n = 0 at J = 1 - (phi0 + p/M)/b, the same porosity law whose drained value
J_c = 1 - phi0/b is the compaction point of the Ehlers-Eipper skeleton (which therefore never
reaches it at p >= 0; the neo-Hookean skeleton can).
"""

from __future__ import annotations

import math

import numpy as np

from ..grid import RadialGrid
from .controller import Stepper, StepRejected
from .errors import ModelValidityError
from .finite_strain import FiniteStrainNewton
from .hyperelastic import cauchy_effective, piola_total, piola_total_derivatives
from .porosity import compaction_point, lagrangian_porosity


def newton_class(engine: str):
    """The Newton solver of ``engine``: the compiled one for "numba" (numpy if numba is
    missing), the numpy reference otherwise."""
    if engine == "numba":
        try:
            from .finite_strain_compiled import CompiledFiniteStrainNewton
        except ImportError:  # pragma: no cover - numba is a dependency
            return FiniteStrainNewton
        return CompiledFiniteStrainNewton
    return FiniteStrainNewton


FS_GRID_GRADING = 1.0  # the finite-strain default: uniform (docs/finite_strain.md)


def default_grading(numerics) -> float:
    """The finite-strain model's grid grading when ``grid_grading`` is None [-]: uniform.

    Measured (docs/finite_strain.md, "Grid convergence"): grading 30 halves the grid error of
    the paper case's wall state and peak P_inj with Kozeny-Carman, but not its breakthrough
    (1.3x), does not pay with constant k, and in the slow low-viscosity case makes the
    breakthrough converge non-monotonically to within 0.2 % of the uniform grids' limit at
    800 cells (the front crosses wider middle cells). It pays for some answers of some cases,
    so it is an option, not the default.
    """
    return FS_GRID_GRADING

VALIDITY_DT_FACTOR = 1.0e4  # a step this many dt_min long still reaching the limit is physics


class FiniteStrainStepper(Stepper):
    """Finite-strain steps for a :class:`.time_loop.Simulator` (``sim``)."""

    def __init__(self, sim) -> None:
        self.sim = sim
        num = sim.num
        grading = default_grading(num) if num.grid_grading is None else num.grid_grading
        if grading != sim.grid.grading:  # the loop's grid: graded toward the port and wall
            sim.grid = RadialGrid(sim.grid.r0, sim.grid.R, sim.grid.cells, grading=grading)
        lam_inj = sim.lam_inj_water if num.injection_mobility == "water" else None
        self.newton = newton_class(num.engine)(sim.grid, sim.params, num, sim.kr, lam_inj,
                                           permeability=num.permeability)
        self._hoop = None  # (u of the last step's state, its port hoop stress from the solver)

    def step(self, st, dt: float, sign):
        sim, prm = self.sim, self.sim.params
        guess = sim.extrapolated_guess(st, dt)
        res = self.newton.solve(dt=dt, P_old=st.P, u_old=st.u, p_old=st.p, S_old=st.S,
                                guess=guess)
        if not res.converged:
            raise StepRejected("finite-strain Newton did not converge", res.residual, 0.25)
        if res.porosity_margin is None or not res.porosity_margin > 0.0:
            self.check_porosity(st, dt, res)
        phi_star = prm.phi + prm.b * st.eps + st.p / prm.M  # phi_L at the start of the step
        new = sim.new_state(st, dt, phi_star, res.P_inj, res.u, res.p, res.S, res.J - 1.0,
                             res.face_flux, res.water_flux)
        self._hoop = (new.u, res.hoop) if res.hoop is not None and math.isfinite(
            res.hoop) else None
        return new, None, 1, res.iterations, 0.0

    def check_porosity(self, st, dt: float, res) -> None:
        """Refuse a step (or stop the run) whose current porosity leaves (0, 1) in a cell."""
        sim, prm = self.sim, self.sim.params
        J = res.J
        n = lagrangian_porosity(J, res.p, prm.phi, prm.b, prm.M) / J
        if np.any(n <= 0.0) or np.any(n >= 1.0):
            i = int(np.argmin(np.minimum(n, 1.0 - n)))
            if dt <= VALIDITY_DT_FACTOR * sim.num.dt_min:
                J_n0 = float(compaction_point(prm.phi, prm.b, res.p[i], prm.M))
                what = (f"porosity n = {n[i]:.4g} <= 0 at J = {J[i]:.6g} (the pores close at "
                        f"J = 1 - (phi0 + p/M)/b = {J_n0:.4g})" if n[i] <= 0.0
                        else f"porosity n = {n[i]:.4g} >= 1")
                msg = (f"the skeleton reached {what} at R0 = {sim.grid.r[i]:.4g} m, "
                       f"t = {st.t:.4g} s even with a step of {dt:.3g} s: the "
                       f"{sim.num.skeleton} skeleton is compacted to its grains")
                raise ModelValidityError(msg)
            raise StepRejected("porosity outside (0, 1)", float(n[i]), 0.5)

    def hoop_at_port(self, st) -> float:
        """Cauchy hoop effective stress at the deformed port [Pa] (node value)."""
        if self._hoop is not None and self._hoop[0] is st.u:  # the compiled step's own
            return self._hoop[1]
        prm = self.sim.params
        if hasattr(self.newton, "hoop_at_port"):  # the compiled solver's scalar Newton
            return self.newton.hoop_at_port(st.u[0], st.u[1], st.P)
        r0 = prm.r0
        lt = 1.0 + st.u[0] / r0
        J_c = self.newton.J_c
        lr = port_radial_stretch(lt, st.P, prm.lam, prm.G, prm.b,
                                 guess=1.0 + (st.u[1] - st.u[0]) / (self.newton.dX[0]), J_c=J_c)
        return float(cauchy_effective(lr, lt, prm.lam, prm.G, J_c)[1])


def port_radial_stretch(lt, P_inj, lam: float, G: float, b: float, guess=1.0,
                        J_c: float | None = None):
    """lambda_r at the port from the traction condition P_rR = -lambda_t P_inj [-].

    Newton's method on the scalar, monotone equation (dP_rR/dlambda_r > 0), elementwise for
    arrays (``lt`` [-], ``P_inj`` [Pa], ``guess`` [-]; each element iterates as a scalar
    would and stops on its own); ``J_c``: the Ehlers-Eipper skeleton's compaction point (None:
    neo-Hookean). Returns a float for scalar arguments.
    """
    lt, P_inj, guess = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (
        lt, P_inj, guess)))
    lo = np.zeros_like(lt) if J_c is None else J_c / lt  # lambda_r above this: J > J_c
    lr = np.where(guess > lo, guess, np.maximum(1.0, 2.0 * lo))
    active = np.ones(lr.shape, dtype=bool)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for _ in range(60):
            PrR, _ = piola_total(lr, lt, P_inj, lam, G, b, J_c)
            d = piola_total_derivatives(lr, lt, P_inj, lam, G, b, J_c)[0]
            step = np.where(active, -(PrR + lt * P_inj) / d, 0.0)
            while np.any(lr + step <= lo):
                step = np.where(lr + step <= lo, 0.5 * step, step)
            lr = lr + step
            active &= ~(np.abs(step) <= 1e-14 * lr)
            if not active.any():
                break
    if not np.all(np.isfinite(lr)):
        msg = "the port's radial stretch did not converge"
        raise ArithmeticError(msg)
    return float(lr) if lr.ndim == 0 else lr
