"""A run of the radial model: the case's grid and laws, its stepper, the one step controller.

:class:`Simulator` builds, for one parameter set, what every model shares (the grid, the
relative permeabilities, the water accounting of a step, Newton's first iterate) and the stepper
of the chosen model:

- ``mechanics="linear"``, ``coupling="implicit"`` (default): :class:`.linear_steps.ImplicitStep`
  with the compiled Newton solve (``engine="numba"``, :mod:`.engine_numba`) or the numpy
  reference (``engine="numpy"``, :mod:`.coupled`);
- ``coupling="sequential"``: the paper's split, :class:`.linear_steps.SplitStep`;
- ``mechanics="finite-strain"``: :class:`.finite_strain_step.FiniteStrainStepper`.

:func:`.controller.run` drives any of them: step control, events, guards and records are
written once there.
"""

from __future__ import annotations

import math
import warnings

from ..grid import RadialGrid
from ..parameters import Numerics, Parameters
from . import controller
from .controller import RunRecord, State, StepRejected
from .coupled import CoupledNewton
from .errors import ModelValidityWarning
from .flow_mechanics import FlowMechanics
from .guards import validity_messages
from .linear_steps import ImplicitStep, SplitStep
from .transport import RelativePermeability, Transport

__all__ = ["Simulator", "RunRecord", "State", "StepRejected", "newton_backend"]


class Simulator:
    """One case of the radial model (parameters and numerical settings in SI units)."""

    def __init__(self, params: Parameters, numerics: Numerics) -> None:
        self.params = params
        self.num = numerics = numerics.resolved(params)  # case-dependent defaults (dt_max)
        self.grid = RadialGrid(params.r0, params.R, numerics.cells)
        self.kr = RelativePermeability(params)
        self.lam_inj_water = float(self.kr.mobility_total(1.0))
        self.prev: State | None = None  # the state before the current one (set by the loop)
        # smallest pressure the relative P_inj control resolves: a tenth of the steady
        # injection pressure of pure water flow (the least resistive state of the pack)
        self.P_floor = 0.1 * params.Q * math.log(params.R / params.r0) / (
            2.0 * math.pi * params.h * self.lam_inj_water)
        if numerics.mechanics == "finite-strain":  # docs/finite_strain.md
            from .finite_strain_step import FiniteStrainStepper
            self.stepper = FiniteStrainStepper(self)
        elif numerics.coupling == "sequential":
            self.fm = FlowMechanics(self.grid, params)
            self.tr = Transport(self.grid.volume, self.kr, tol=numerics.newton_tol,
                                max_iterations=numerics.max_newton_iterations)
            self.stepper = SplitStep(self)
        else:
            lam_inj = self.lam_inj_water if numerics.injection_mobility == "water" else None
            ref = CoupledNewton(self.grid, params, numerics, self.kr, lam_inj)
            self.stepper = ImplicitStep(self, newton_backend(ref, numerics))

    def new_state(self, st, dt, phi_star, P, u, p, S, eps, F, Fw, dzeta=None) -> State:
        """The state after a step, with the water and oil volumes that crossed the boundaries.

        ``F``, ``Fw``: the total and water fluxes / (2 pi h) through the faces 0..N [m^2/s];
        the pack's water gain is counted as its water equation accumulates it,
        V [phi* (S - S^n) + S d zeta] (``dzeta``, if given, is b d eps + dp/M).
        """
        prm = self.params
        if dzeta is None:
            dzeta = prm.b * (eps - st.eps) + (p - st.p) / prm.M
        two_pi_h = 2 * math.pi * prm.h
        stored = two_pi_h * float(self.grid.volume @ (phi_star * (S - st.S) + S * dzeta))
        return State(t=st.t + dt, P=P, p=p, u=u, S=S, eps=eps,
                     V_w_stored=st.V_w_stored + stored,
                     V_o_system=st.V_o_system + dt * two_pi_h * (Fw[0] - F[0]),
                     V_w_produced=st.V_w_produced + dt * two_pi_h * Fw[-1],
                     V_o_produced=st.V_o_produced + dt * two_pi_h * (F[-1] - Fw[-1]))

    def extrapolated_guess(self, st, dt: float):
        """Newton's first iterate: the linear extrapolation of the last two states to t + dt
        (None on the first step), S kept in [0, 1]."""
        prev = self.prev
        if prev is None or not prev.t < st.t:
            return None
        w = dt / (st.t - prev.t)
        return (st.P + w * (st.P - prev.P), st.u + w * (st.u - prev.u),
                st.p + w * (st.p - prev.p), (st.S + w * (st.S - prev.S)).clip(0.0, 1.0))

    def run(self, progress=None) -> RunRecord:
        """Run the case to t_end; ``progress(t)`` is called as the run advances."""
        rec = controller.run(self, self.stepper, progress)
        for msg in validity_messages(rec.min_phi_eff, rec.min_phi_eff_where, rec.max_abs_strain,
                                     rec.max_abs_strain_where, self.num.strain_warning):
            warnings.warn(msg, ModelValidityWarning, stacklevel=2)
        return rec


_NUMBA_MISSING_WARNED = False


def newton_backend(ref: CoupledNewton, numerics: Numerics):
    """The Newton solve of the implicit step for ``numerics.engine``: ``ref`` itself (numpy) or
    the compiled :class:`.engine_numba.NumbaNewton` on ``ref``'s equations; numpy, with one
    warning per process, if numba cannot be imported."""
    global _NUMBA_MISSING_WARNED
    if numerics.engine != "numba":
        return ref
    try:
        from .engine_numba import NumbaNewton
    except ImportError as exc:
        if not _NUMBA_MISSING_WARNED:
            warnings.warn(f"numba is unavailable ({exc}); engine='numba' runs as engine='numpy'",
                          RuntimeWarning, stacklevel=3)
            _NUMBA_MISSING_WARNED = True
        return ref
    return NumbaNewton(ref)
