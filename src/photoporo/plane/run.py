"""A run of the plane model: its case, its stepper adapter, and the one step controller.

The time loop is the package's one, :func:`photoporo.model.controller.run` (step control on
dS_max, dP_rel_max and the splitting error, steps landing on the output times, the
breakthrough event, the dt_min / max_steps / max_wall_s / crawl guards and their one-line
messages). :class:`PlaneControl` is the plane model's :class:`~photoporo.model.controller.Stepper`:

- the breakthrough is the largest S_w of the ring of cells at the wall passing S_wc;
- a record (:class:`PlaneRecord`) holds whole plane states at the output times, and the scalar
  series (P_inj, the largest port hoop stress, dt, the wall ring's largest S_w) at every step;
- after every accepted step it notes whether the damage decreased anywhere (it must not) and
  tracks the smallest Biot pore volume and the largest strain of the cells outside the crack
  band (those that kept at least half their stiffness, g(d) >= 0.5: in the band the strain
  is a crack's smeared opening, not the skeleton's, and reaches 5 at d ~ 0.8), stopping
  with the radial model's one-line error far outside the linear model's range;
- ``P_floor``, the smallest injection pressure the relative P_inj control resolves, is the
  radial model's (a tenth of the steady water-flow injection pressure).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..model.controller import LoopRecord, Stepper
from ..model.controller import run as controller_run
from ..model.guards import out_of_range
from ..parameters import Numerics, Parameters
from .stepper import PlaneState, PlaneStepper


@dataclass(kw_only=True)
class PlaneRecord(LoopRecord):
    """What the loop records of a plane run: the controller's series and counters
    (:class:`~photoporo.model.controller.LoopRecord`), whole states at the output times."""

    params: Parameters
    numerics: Numerics
    stepper: PlaneStepper
    outputs: list[PlaneState] = field(default_factory=list)
    series_S_out: list = field(default_factory=list)
    d_decreased: bool = False  # set if the damage ever decreased in a cell (it must not)


@dataclass
class PlaneCase:
    """What the controller reads of a case: ``params``, resolved ``num``, ``grid``, ``P_floor``
    [Pa]; ``prev`` is set by the controller (the state before the current one)."""

    params: Parameters
    num: Numerics
    grid: object
    P_floor: float
    prev: PlaneState | None = None


class PlaneControl(Stepper):
    """The plane model's stepper for :func:`photoporo.model.controller.run`."""

    def __init__(self, stepper: PlaneStepper) -> None:
        self.plane = stepper
        self._d_last: np.ndarray | None = None  # damage of the last accepted state

    def initial_state(self, sim) -> PlaneState:
        st = self.plane.initial_state()
        self._d_last = st.d
        return st

    def new_record(self, sim) -> PlaneRecord:
        return PlaneRecord(params=sim.params, numerics=sim.num, stepper=self.plane)

    def step(self, st: PlaneState, dt: float, sign):
        new = self.plane.step(st, dt)  # upwind directions live in the state: no sign here
        return new, None, new.coupling_iterations, new.newton_iterations, new.split

    def hoop_at_port(self, st: PlaneState) -> float:
        return self.plane.hoop_at_port(st)

    def outlet_saturation(self, st: PlaneState) -> float:
        return self.plane.outlet_saturation(st)

    def record_output(self, rec: PlaneRecord, st: PlaneState) -> None:
        rec.outputs.append(st)  # states are never modified after a step: no copy

    def record_series(self, rec: PlaneRecord, st: PlaneState, dt: float) -> None:
        rec.record_series(st, self.plane.hoop_at_port(st), dt)
        rec.series_S_out.append(self.plane.outlet_saturation(st))

    def check_validity(self, rec: PlaneRecord, st: PlaneState) -> None:
        """Damage irreversibility, smallest Biot pore volume, largest strain; stop far out."""
        if self._d_last is not None and np.any(st.d < self._d_last):
            rec.d_decreased = True
        self._d_last = st.d
        prm, stp, num = self.plane.params, self.plane, self.plane.num
        r = stp.grid.radial.r
        phi_eff = prm.phi + prm.b * st.eps + st.p / prm.M
        i = int(phi_eff.argmin())
        if phi_eff.flat[i] < rec.min_phi_eff:
            rec.min_phi_eff = float(phi_eff.flat[i])
            rec.min_phi_eff_where = (st.t, float(r[i // stp.grid.M]))
        a = np.maximum(np.abs(stp.ops.Err @ st.u), np.abs(stp.ops.Ett @ st.u))
        a = np.maximum(a, np.abs(st.eps.ravel()))
        # in the crack band (half the stiffness lost) the strain is the smeared opening of a
        # crack, not the skeleton's (the paper's fracturing case at 32 x 64: 5.05 at d = 0.80)
        if stp.fracture:
            a[stp.damage.g(st.d.ravel()) < 0.5] = 0.0
        j = int(a.argmax())
        if a[j] > rec.max_abs_strain:
            rec.max_abs_strain = float(a[j])
            rec.max_abs_strain_where = (st.t, float(r[j // stp.grid.M]))
        if a[j] > num.strain_limit or phi_eff.flat[i] < num.pore_volume_limit:
            raise out_of_range(num, st.t, rec.steps, float(a[j]), float(r[j // stp.grid.M]),
                               float(phi_eff.flat[i]), float(r[i // stp.grid.M]))


def run_plane(params: Parameters, numerics: Numerics,
              progress: Callable[[float], None] | None = None,
              stepper: PlaneStepper | None = None) -> PlaneRecord:
    """Run the plane model to t_end with the package's step controller; ``progress(t)`` [s]
    after every accepted step."""
    num = numerics.resolved(params)
    stp = stepper or PlaneStepper(params, num)
    sim = PlaneCase(params=params, num=num, grid=stp.grid, P_floor=stp.P_floor)
    return controller_run(sim, PlaneControl(stp), progress)
