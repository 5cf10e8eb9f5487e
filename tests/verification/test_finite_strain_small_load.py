"""Small-load limit: the finite-strain model tends to the linear one as Q -> 0 (both skeletons).

Both models on the same grid and the same fixed time steps, two-phase injection with the
paper's parameters and Q scaled down. The finite-strain model's linearisation is the linear
model's discrete system (docs/finite_strain.md) except for one first-order term the linear
model omits, the water filling the enlarged port; with it switched off (``cavity=False``) the
relative difference in P_inj(t) and u_r(t) must scale like the load: slope 1 +- 0.1 over two
decades of Q. With it on, the difference tends to a constant: the cavity's share of the
injected water (here, an undrained oil-filled pack at early times, a large share).
"""

import numpy as np
import pytest

from photoporo import Numerics, Parameters
from photoporo.model.time_loop import Simulator
from photoporo.parameters import ML_PER_MIN
from photoporo.results import to_dataset

NUM = dict(cells=40, t_end=1.0, output_interval=0.1, dt_initial=0.02, dt_max=0.02,
           dS_max=1.0, dP_rel_max=1e9, water_storage="conservative")


def _run(Q, mechanics, cavity=True, skeleton="ehlers-eipper"):
    sim = Simulator(Parameters.paper(Q=Q), Numerics(**NUM, mechanics=mechanics,
                                                    skeleton=skeleton))
    if mechanics == "finite-strain":
        sim.stepper.newton.cavity = 1.0 if cavity else 0.0
    return to_dataset(sim.run())


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("skeleton", ["ehlers-eipper", "neo-hookean"])
def test_difference_scales_like_the_load(skeleton):
    loads = np.array([1.0, 0.1, 0.01]) * ML_PER_MIN
    d = []
    for Q in loads:
        lin = _run(Q, "linear")
        fs = _run(Q, "finite-strain", cavity=False, skeleton=skeleton)
        assert fs.attrs["steps"] == lin.attrs["steps"] == 50
        d.append(max(_rel(fs.P_inj.values, lin.P_inj.values),
                     _rel(fs.u_r.values, lin.u_r.values)))
    slopes = np.diff(np.log(d)) / np.diff(np.log(loads))
    assert np.all(np.abs(slopes - 1.0) < 0.1), (d, slopes)
    assert d[-1] < 1e-3


def test_the_cavity_term_is_a_first_order_difference():
    d = []
    for Q in np.array([0.1, 0.01]) * ML_PER_MIN:
        lin, fs = _run(Q, "linear"), _run(Q, "finite-strain")
        assert float(fs.V_w_cavity[-1] / fs.V_w_injected[-1]) > 1e-3
        d.append(_rel(fs.P_inj.values, lin.P_inj.values))
    assert d[1] > 1e-2
    assert 0.8 < d[1] / d[0] < 1.25  # does not vanish with the load
