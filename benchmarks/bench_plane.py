"""Benchmark of the plane model: cost per step and per cell, and how it grows with the grid.

The case is the paper's fracturing experiment (Table 1, Q = 100 mL/min, 300 kcSt, C = 1.2 %:
sigma_c from the paper's fit, :func:`photoporo.plane.damage.sigma_c_from_polymer`), with
k0_heterogeneity = 0.3 and fracture = "phase-field"; ``--sigma-c 70e3 --heterogeneity 0.1`` is
the README's plane case (which fractures from ~0.2 s).

Part 1, for each grid of ``--grids`` (cells x cells_theta): ``--steps`` steps from t = 0 with
dt = 1e-3 s (with ``--damage F`` the history field of a band, rings < N/2 of the first M/32
sectors, is multiplied by F after the first step and the damage solved from it; dt is then
halved until the next step is accepted); CPU seconds (``time.process_time``: the machine is
shared) per step, per step and
cell, and the parts of a step: sub-problem 1 (:mod:`photoporo.plane.flow`, solved by
:mod:`photoporo.plane.linear_solver`), the transport Newton, the damage solve, the sub-problem
1 solves per step, and the fitted growth of the step cost with the cell count. Then
``--memory-grid`` (default: the default grid, 200 x 128) builds its stepper and takes two steps:
the peak resident memory of the process (``ru_maxrss``: the LU factors are not Python objects, so
tracemalloc would not see them) is then that grid's, the largest.

Part 2, for each grid of ``--run-grids``: the real loop (:func:`photoporo.plane.run.run_plane`,
the package's step controller) to ``--run-t-end`` seconds, with the linear solver's counters
(factorisations, GMRES iterations per solve), CPU time per step and per cell-step, and with two
or more grids the growth of the run's cost and step count with the cell count; ``--direct``
factorises at every solve instead (the reference, for the comparison). The default (part 1 and
the memory grid, no runs) takes about a minute of CPU; runs to 6 s take many minutes.

Run:  PYTHONPATH=src python benchmarks/bench_plane.py [--grids 16x32,32x64,64x128] [--steps 5]
          [--memory-grid 200x128] [--run-grids 16x32,32x64 --run-t-end 0.5] [--direct]
          [--passes 3] [--split spectral|volumetric-deviatoric] [--sigma-c PA]
          [--heterogeneity CV] [--split-estimate flux|water-residual] [--solver lu|fixed-stress]
          [--flow-reuse] [--damage F]
"""

from __future__ import annotations

import os

# one core, as the targets: set before numpy loads OpenBLAS. Its threads only spin in
# GMRES's small dense operations (on the shared 2-core machine, 64 x 128 to 0.05 s took 160 CPU s
# with the default threads against 35 s with one)
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import resource  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import photoporo.plane.damage as dmg  # noqa: E402
import photoporo.plane.flow as flow  # noqa: E402
import photoporo.plane.transport as transport  # noqa: E402
from photoporo.model.controller import StepRejected  # noqa: E402
from photoporo.parameters import Numerics, Parameters  # noqa: E402
from photoporo.plane.damage import sigma_c_from_polymer  # noqa: E402
from photoporo.plane.run import run_plane  # noqa: E402
from photoporo.plane.stepper import PlaneStepper  # noqa: E402

TIMERS: dict[str, float] = {}
LAST: dict[str, int] = {}


def _rss_mb() -> float:
    """Peak resident memory of this process [MB] (Linux: ru_maxrss in kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
COUNTS: dict[str, int] = {}


def _wrap(cls, name, key):
    orig = getattr(cls, name)

    def timed(self, *a, **k):
        t = time.process_time()
        try:
            return orig(self, *a, **k)
        finally:
            TIMERS[key] = TIMERS.get(key, 0.0) + time.process_time() - t
            COUNTS[key] = COUNTS.get(key, 0) + 1

    setattr(cls, name, timed)


_wrap(flow.FlowMechanics, "solve", "flow")
_wrap(transport.PlaneTransport, "solve", "transport")
_wrap(dmg.CohesiveDamage, "solve", "damage")


SPLIT = {"damage_split": "spectral"}  # set by --split
SIGMA_C: list = []  # set by --sigma-c
HETEROGENEITY = {"k0_heterogeneity": 0.3}  # set by --heterogeneity
ESTIMATE = {"split_estimate": "flux"}  # set by --split-estimate
SOLVER = {"solver": "lu"}  # set by --solver


def case(N: int, M: int, **num) -> tuple[Parameters, Numerics]:
    """The paper's fracturing case (C = 1.2 %) on an N x M grid."""
    prm = Parameters.paper(fracture="phase-field", **HETEROGENEITY, **SPLIT)
    prm = prm.replace(sigma_c=SIGMA_C[0] if SIGMA_C else sigma_c_from_polymer(0.012, prm.K))
    return prm, Numerics(cells=N, cells_theta=M, geometry="plane", **num).resolved(prm)


def stepper(prm: Parameters, num: Numerics, direct: bool) -> PlaneStepper:
    stp = PlaneStepper(prm, num, **ESTIMATE)
    stp.fm.use_solver(SOLVER["solver"])
    if SOLVER.get("flow_reuse"):
        stp.fm.solver.flow_reuse = True
    stp.fm.solver.reuse = not direct
    return stp


def _counters(s) -> str:
    """The linear solver's counters, as printed."""
    out = (f"{s.solves} solves, {s.factorisations} factorisations, "
           f"{s.iterations / max(s.solves, 1):.1f} GMRES iterations/solve")
    if hasattr(s, "elastic_factorisations"):
        out += (f" ({s.elastic_factorisations} elastic, {s.flow_factorisations} flow-block "
                "factorisations)")
    return out


def bench_grid(N: int, M: int, steps: int, direct: bool, damage: float = 0.0) -> dict:
    prm, num = case(N, M)
    t0 = time.process_time()
    stp = stepper(prm, num, direct)
    st = stp.initial_state()
    st = stp.step(st, 1e-3)  # builds the matrix pattern and the first factorisation
    if damage > 0.0:  # a band of damage: the elastic block anisotropic, changed every step
        H = st.H.copy()
        H[: N // 2, : max(M // 32, 1)] *= damage
        d, _, _, _ = stp.damage.solve(H.ravel(), st.d.ravel(), stp.grid.area.ravel(),
                                      stp.laplacian)
        st = dataclasses.replace(st, d=d.reshape(N, M), H=H)
    dt = 1e-3
    while True:  # the damage step needs a smaller dt (damage change per step <= 0.5)
        try:
            st = stp.step(st, dt)
            break
        except StepRejected:
            dt *= 0.5
    setup = time.process_time() - t0
    TIMERS.clear()
    COUNTS.clear()
    t0 = time.process_time()
    for _ in range(steps):
        st = stp.step(st, dt)
    per_step = (time.process_time() - t0) / steps
    LAST["counters"] = _counters(stp.fm.solver) + f"; max d {st.d.max():.3f}, dt {dt:g} s"
    return {"grid": f"{N}x{M}", "cells": N * M, "setup_s": setup, "step_s": per_step,
            "us_per_cell_step": 1e6 * per_step / (N * M),
            "flow_s": TIMERS.get("flow", 0.0) / steps,
            "transport_s": TIMERS.get("transport", 0.0) / steps,
            "damage_s": TIMERS.get("damage", 0.0) / steps,
            "solves_per_step": COUNTS.get("flow", 0) / steps}


def bench_memory(N: int, M: int) -> None:
    """Builds the N x M stepper, takes two steps; prints the process's peak resident memory."""
    prm, num = case(N, M)
    t0 = time.process_time()
    stp = stepper(prm, num, False)
    st = stp.step(stp.initial_state(), 1e-3)
    stp.step(st, 1e-3)
    print(f"memory grid {N}x{M} ({3 * N * M + 1} unknowns): two steps "
          f"{time.process_time() - t0:.1f} CPU s, peak RSS of the process {_rss_mb():.0f} MB")


def bench_run(N: int, M: int, t_end: float, direct: bool, passes: int = 1) -> dict:
    prm, num = case(N, M, t_end=t_end, output_interval=t_end, max_coupling_iterations=passes)
    stp = stepper(prm, num, direct)
    TIMERS.clear()
    t0 = time.process_time()
    rec = run_plane(prm, num, stepper=stp)
    cpu = time.process_time() - t0
    s = stp.fm.solver
    rss = _rss_mb()
    print(f"run {N}x{M} to {t_end:g} s, {prm.damage_split} split, sigma_c {prm.sigma_c:g} Pa, "
          f"max d {rec.outputs[-1].d.max():.3f} "
          f"P_inj {rec.outputs[-1].P:.9g} Pa ({'direct' if direct else SOLVER['solver']}, "
          f"max_coupling_iterations {passes}): {rec.steps} "
          f"steps, {rec.rejected_steps} rejected, {cpu:.1f} CPU s ({cpu / max(rec.steps, 1):.3f}"
          f" s/step; sub-problem 1 {TIMERS.get('flow', 0.0):.1f} s), {_counters(s)}; "
          f"{1e6 * cpu / max(rec.steps, 1) / (N * M):.1f} us/cell/step; peak RSS {rss:.0f} MB")
    return {"cells": N * M, "cpu": cpu, "steps": rec.steps}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", default="16x32,32x64,64x128")
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--memory-grid", default="200x128",
                    help="grid whose peak memory is measured ('' for none)")
    ap.add_argument("--run-grids", default="", help="grids run by the real loop, e.g. 32x64")
    ap.add_argument("--run-t-end", type=float, default=0.5, help="end time of those runs [s]")
    ap.add_argument("--direct", action="store_true", help="factorise at every solve")
    ap.add_argument("--solver", default="lu", choices=("lu", "fixed-stress"),
                    help="sub-problem 1's linear solver (photoporo.plane.flow.use_solver)")
    ap.add_argument("--flow-reuse", action="store_true",
                    help="fixed-stress: keep the flow block's factorisation over solves")
    ap.add_argument("--damage", type=float, default=0.0,
                    help="part 1: factor on the history field of a band (rings < N/2 of the "
                         "first M/32 sectors) after the first step [-] (0: none)")
    ap.add_argument("--passes", type=int, default=1, help="max_coupling_iterations of the runs")
    ap.add_argument("--split", default="spectral", help="damage_split of the case")
    ap.add_argument("--sigma-c", type=float, default=None,
                    help="sigma_c [Pa] instead of the paper's fit at C = 1.2 %%")
    ap.add_argument("--heterogeneity", type=float, default=0.3, help="k0_heterogeneity [-]")
    ap.add_argument("--split-estimate", default="flux",
                    help="PlaneStepper's measure of the split error: flux or water-residual")
    args = ap.parse_args()
    SPLIT["damage_split"] = args.split
    HETEROGENEITY["k0_heterogeneity"] = args.heterogeneity
    ESTIMATE["split_estimate"] = args.split_estimate
    SOLVER["solver"] = args.solver
    SOLVER["flow_reuse"] = args.flow_reuse
    if args.sigma_c is not None:
        SIGMA_C.append(args.sigma_c)
    rows = [bench_grid(*map(int, g.split("x")), args.steps, args.direct, args.damage)
            for g in args.grids.split(",") if g]
    if rows:
        print(f"{'grid':>8} {'cells':>6} {'setup s':>8} {'step s':>8} {'us/cell/step':>13} "
              f"{'flow s':>8} {'transp s':>9} {'damage s':>9} {'solves':>7}")
    for r in rows:
        print(f"{r['grid']:>8} {r['cells']:>6} {r['setup_s']:8.3f} {r['step_s']:8.3f} "
              f"{r['us_per_cell_step']:13.1f} {r['flow_s']:8.3f} {r['transport_s']:9.3f} "
              f"{r['damage_s']:9.3f} {r['solves_per_step']:7.2f}")
    if rows:
        print(f"last grid: {LAST['counters']}; peak RSS of the process {_rss_mb():.0f} MB")
    if len(rows) >= 2:
        c = np.log([r["cells"] for r in rows])
        s = np.log([r["step_s"] for r in rows])
        print(f"cost per step grows as cells^{np.polyfit(c, s, 1)[0]:.2f}")
    if args.memory_grid:
        bench_memory(*map(int, args.memory_grid.split("x")))
    runs = [bench_run(*map(int, g.split("x")), args.run_t_end, args.direct, args.passes)
            for g in args.run_grids.split(",") if g]
    if len(runs) >= 2:
        c = np.log([r["cells"] for r in runs])
        grow = [np.polyfit(c, np.log([r[k] for r in runs]), 1)[0] for k in ("cpu", "steps")]
        print(f"runs to {args.run_t_end:g} s: CPU grows as cells^{grow[0]:.2f}, "
              f"steps as cells^{grow[1]:.2f}")


if __name__ == "__main__":
    main()
