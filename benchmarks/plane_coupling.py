"""The plane model's two couplings on the README case: cost, and time error at a given cost.

The case is the README's plane case (Table 1, sigma_c = 70 kPa, k0_heterogeneity = 0.1,
fracture = "phase-field"; :func:`plane_step_limits.case`). Each run goes to ``--t-end`` with
``plane_coupling`` = ``--coupling`` and the step control's targets (dS_max, dP_rel_max,
coupling_tol) times ``--factor`` (1 = the defaults; 0.25 takes about four times the steps and
is the time-converged reference). It prints one JSON line: CPU s, steps, rejected steps,
Newton iterations, factorisations, the breakthrough time, and at t_end P_inj, the fracture
length (:func:`photoporo.plane.metrics.fracture_length`) and the largest damage.

Run:  PYTHONPATH=src python benchmarks/plane_coupling.py --coupling implicit|sequential|hybrid
          [--factor 1] [--cells 32] [--cells-theta 64] [--t-end 1.5] [--fracture off]
          [--damage-iterations N] [--out FILE.jsonl]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core, as the targets (bench_plane.py)

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

from plane_step_limits import case  # noqa: E402

from photoporo.parameters import Numerics  # noqa: E402
from photoporo.plane.metrics import fracture_length  # noqa: E402
from photoporo.plane.run import run_plane  # noqa: E402
from photoporo.plane.stepper import PlaneStepper  # noqa: E402


def run(coupling: str, factor: float, cells: int, cells_theta: int, t_end: float,
        fracture: str = "phase-field", damage_iterations: int | None = None) -> dict:
    prm = case().replace(fracture=fracture)
    base = Numerics()
    num = Numerics(cells=cells, cells_theta=cells_theta, geometry="plane", t_end=t_end,
                   output_interval=t_end, plane_coupling=coupling,
                   dS_max=base.dS_max * factor, dP_rel_max=base.dP_rel_max * factor,
                   coupling_tol=base.coupling_tol * factor).resolved(prm)
    stp = PlaneStepper(prm, num)
    if damage_iterations is not None:
        stp.damage_iterations = damage_iterations
    c0 = time.process_time()
    rec = run_plane(prm, num, stepper=stp)
    cpu = time.process_time() - c0
    st = rec.outputs[-1]
    solver = stp.fm.solver if stp.implicit is None else stp.implicit.solver
    return {"coupling": coupling, "factor": factor, "grid": f"{cells}x{cells_theta}",
            "fracture": fracture, "damage_iterations": stp.damage_iterations,
            "t_end": t_end, "cpu_s": round(cpu, 1), "steps": rec.steps,
            "rejected": rec.rejected_steps, "newton": rec.newton_iterations,
            "factorisations": solver.factorisations + (
                stp.fm.solver.factorisations if stp.implicit is not None else 0),
            "breakthrough_s": rec.breakthrough_time, "P_inj_Pa": st.P,
            "fracture_length_mm": 1e3 * fracture_length(stp.grid, st.d),
            "max_damage": float(st.d.max())}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--coupling", default="implicit", choices=("implicit", "sequential", "hybrid"))
    ap.add_argument("--factor", type=float, default=1.0,
                    help="times the step control's targets dS_max, dP_rel_max, coupling_tol")
    ap.add_argument("--cells", type=int, default=32)
    ap.add_argument("--cells-theta", type=int, default=64)
    ap.add_argument("--t-end", type=float, default=1.5)
    ap.add_argument("--fracture", default="phase-field", choices=("phase-field", "off"))
    ap.add_argument("--damage-iterations", type=int, default=None,
                    help="staggered damage iterations of an implicit step (default: the model's)")
    ap.add_argument("--out", default=None, help="append the JSON line to this file")
    args = ap.parse_args()
    row = run(args.coupling, args.factor, args.cells, args.cells_theta, args.t_end,
              args.fracture, args.damage_iterations)
    line = json.dumps(row)
    print(line)
    if args.out:
        with open(args.out, "a", encoding="utf-8") as f:
            f.write(line + "\n")


if __name__ == "__main__":
    main()
