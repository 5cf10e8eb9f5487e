"""The finite-strain option inside the time loop: one step, its guards, the port's hoop stress.

:class:`FiniteStrainStepper` is the stepper the one step controller (:mod:`.controller`) drives
when ``Numerics.mechanics == "finite-strain"``. The state keeps the same fields as the
linear model's, with ``eps`` = J - 1 (the cell's exact relative volume change), so the water
accounting of the time loop (phi_L^n (S - S^n) + S (phi_L - phi_L^n) = phi_L S - phi_L^n S^n)
is the conservative finite-strain balance.

A converged step is refused (and retried smaller) if any cell reaches J <= 1 - phi0 or a
current porosity outside (0, 1).
"""

from __future__ import annotations

import math

import numpy as np

from .controller import Stepper, StepRejected
from .errors import ModelValidityError
from .finite_strain import FiniteStrainNewton
from .hyperelastic import cauchy_effective, piola_total, piola_total_derivatives
from .porosity import lagrangian_porosity


def numpy_engine(numerics):
    """The settings with the Python time loop (the finite-strain step is not compiled).

    A compiled engine of the linear model, where the settings have one (``engine``), must not
    run a finite-strain case; this returns the settings unchanged otherwise.
    """
    if getattr(numerics, "engine", "numpy") != "numpy":
        return numerics.replace(engine="numpy")
    return numerics


VALIDITY_DT_FACTOR = 1.0e4  # a step this many dt_min long still reaching the limit is physics


class FiniteStrainStepper(Stepper):
    """Finite-strain steps for a :class:`.time_loop.Simulator` (``sim``)."""

    def __init__(self, sim) -> None:
        self.sim = sim
        num = sim.num
        lam_inj = sim.lam_inj_water if num.injection_mobility == "water" else None
        self.newton = FiniteStrainNewton(sim.grid, sim.params, num, sim.kr, lam_inj,
                                         permeability=num.permeability)

    def step(self, st, dt: float, sign):
        sim, prm = self.sim, self.sim.params
        guess = sim.extrapolated_guess(st, dt)
        res = self.newton.solve(dt=dt, P_old=st.P, u_old=st.u, p_old=st.p, S_old=st.S,
                                guess=guess)
        if not res.converged:
            raise StepRejected("finite-strain Newton did not converge", res.residual, 0.25)
        J = res.J
        phiL = lagrangian_porosity(J, res.p, prm.phi, prm.b, prm.M)
        n = phiL / J
        if np.any(J <= 1.0 - prm.phi) or np.any(n <= 0.0) or np.any(n >= 1.0):
            i = int(np.argmin(np.minimum(J - (1.0 - prm.phi), np.minimum(n, 1.0 - n))))
            if dt <= VALIDITY_DT_FACTOR * sim.num.dt_min:
                what = (f"J = {J[i]:.6g} <= 1 - phi0 = {1.0 - prm.phi:g} (the solid volume limit)"
                        if J[i] <= 1.0 - prm.phi else f"porosity n = {n[i]:.4g} outside (0, 1)")
                msg = (f"the skeleton reached {what} at R0 = {sim.grid.r[i]:.4g} m, "
                       f"t = {st.t:.4g} s even with a step of {dt:.3g} s: the neo-Hookean "
                       "skeleton is compacted to its grains")
                raise ModelValidityError(msg)
            raise StepRejected("J <= 1 - phi0 or porosity outside (0, 1)", float(J[i]), 0.5)
        phi_star = prm.phi + prm.b * st.eps + st.p / prm.M  # phi_L at the start of the step
        new = sim.new_state(st, dt, phi_star, res.P_inj, res.u, res.p, res.S, J - 1.0,
                             res.face_flux, res.water_flux)
        return new, np.sign(res.face_flux), 1, res.iterations, 0.0

    def hoop_at_port(self, st) -> float:
        """Cauchy hoop effective stress at the deformed port [Pa] (node value)."""
        prm = self.sim.params
        r0 = prm.r0
        lt = 1.0 + st.u[0] / r0
        lr = port_radial_stretch(lt, st.P, prm.lam, prm.G, prm.b,
                                 guess=1.0 + (st.u[1] - st.u[0]) / (self.newton.dX[0]))
        return float(cauchy_effective(lr, lt, prm.lam, prm.G)[1])


def port_radial_stretch(lt: float, P_inj: float, lam: float, G: float, b: float,
                        guess: float = 1.0) -> float:
    """lambda_r at the port from the traction condition P_rR = -lambda_t P_inj [-].

    Newton's method on the scalar, monotone equation (dP_rR/dlambda_r > 0).
    """
    lr = guess if guess > 0.0 else 1.0
    for _ in range(60):
        PrR, _ = piola_total(lr, lt, P_inj, lam, G, b)
        f = PrR + lt * P_inj
        d = piola_total_derivatives(lr, lt, P_inj, lam, G, b)[0]
        step = -f / d
        while lr + step <= 0.0:
            step *= 0.5
        lr += step
        if abs(step) <= 1e-14 * lr:
            break
    if not math.isfinite(lr):
        msg = "the port's radial stretch did not converge"
        raise ArithmeticError(msg)
    return lr
