"""Which control limits the plane model's steps, and whether more split passes would lift it.

The case is the README's plane case (Table 1, sigma_c = 70 kPa, k0_heterogeneity = 0.1,
fracture = "phase-field"). Part 1 runs the real loop (:func:`photoporo.plane.run.run_plane`) to
``--t-end`` and logs every step: its dt, the three ratios of the step control (dS / dS_max,
dP_rel / dP_rel_max, split / coupling_tol: the largest one limits the next step), its CPU time
and the largest damage; it prints them by time window. Part 2 (``--passes-at T``) takes the
run's state at T and tries one step of several dt with 1, 2 and 3 split passes (the split
iterated, Anderson-mixed: :class:`photoporo.plane.stepper.PlaneStepper`), printing the split's
error after the last pass, and where a 4 ms step's one-pass error is largest (ring, sector,
S_w).

Run:  PYTHONPATH=src python benchmarks/plane_step_limits.py [--cells 32] [--cells-theta 64]
          [--t-end 6] [--split-estimate flux|water-residual] [--passes-at 1.5]
          [--coupling sequential|implicit]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core, as the targets (bench_plane.py)

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from photoporo.parameters import Numerics, Parameters  # noqa: E402
from photoporo.plane.run import run_plane  # noqa: E402
from photoporo.plane.stepper import PlaneStepper  # noqa: E402

WINDOWS = (0.0, 0.2, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0)  # [s]
RATIOS = ("dS", "dP", "split")


def case() -> Parameters:
    return Parameters.paper(fracture="phase-field", sigma_c=70e3, k0_heterogeneity=0.1)


def logged_run(prm, num, estimate, coupling="sequential"):
    """The run, and one row per tried step (t, dt, three ratios, CPU s, max d; -1 if failed)."""
    nr = num.resolved(prm)
    stp = PlaneStepper(prm, nr, split_estimate=estimate, coupling=coupling)
    log = []
    step = stp.step

    def logged(st, dt):
        c0 = time.process_time()
        try:
            new = step(st, dt)
        except Exception:
            log.append((st.t, dt, -1.0, -1.0, -1.0, time.process_time() - c0, -1.0))
            raise
        dS = float(np.abs(new.S - st.S).max())
        dP = abs(new.P - st.P) / max(abs(new.P), abs(st.P), stp.P_floor)
        log.append((st.t, dt, dS / nr.dS_max, dP / nr.dP_rel_max, new.split / nr.coupling_tol,
                    time.process_time() - c0, float(new.d.max())))
        return new

    stp.step = logged
    c0 = time.process_time()
    rec = run_plane(prm, num, stepper=stp)
    return rec, stp, np.array(log), time.process_time() - c0


def report(rec, stp, log, cpu) -> None:
    s = stp.fm.solver if stp.implicit is None else stp.implicit.solver
    print(f"coupling {stp.coupling}: steps {rec.steps}, rejected {rec.rejected_steps}, "
          f"{cpu:.1f} CPU s, breakthrough {rec.breakthrough_time:.4f} s; solves {s.solves}, "
          f"factorisations {s.factorisations}, GMRES iterations {s.iterations}")
    ok = log[log[:, 2] >= 0]
    t, dt, cpu_step, dmax = ok[:, 0], ok[:, 1], ok[:, 5], ok[:, 6]
    limit = np.argmax(ok[:, 2:5], axis=1)
    print("window [s] | steps | median dt [ms] | CPU s/step | steps limited by dS / dP / "
          "split | median ratios dS, dP, split | max d")
    for a, b in zip(WINDOWS[:-1], WINDOWS[1:], strict=True):
        m = (t >= a) & (t < b)
        if not m.any():
            continue
        counts = " / ".join(str(int((limit[m] == k).sum())) for k in range(3))
        med = ", ".join(f"{np.median(ok[m, 2 + k]):.2f}" for k in range(3))
        print(f"{a:g}-{b:g} | {int(m.sum())} | {1e3 * np.median(dt[m]):.3f} | "
              f"{cpu_step[m].mean():.3f} | {counts} | {med} | {dmax[m].max():.2f}")


def largest_error_cell(stp, st, dt):
    """(ring, sector, S_w before) of the cell with the largest one-pass split error of a step
    of dt from st, by the water-residual measure (the re-solved fluxes' water balance)."""
    seen = {}
    split_error = stp.split_error

    def capture(st_, dt_, sol, sol2, S, phi_star):
        _, _, dzeta = stp._storage_change(st_, sol2)
        Dr, Dt = stp.transport.dispersion(sol2.F_r, sol2.F_t, stp.trans,
                                          stp.params.dispersion_length)
        seen["err"] = stp.transport.saturation_error(
            S=S, S_old=st_.S, F_r=sol2.F_r, F_t=sol2.F_t, Dr=Dr, Dt=Dt, dt=dt_,
            phi_star=phi_star, dzeta=dzeta).reshape(S.shape)
        return split_error(st_, dt_, sol, sol2, S, phi_star)

    stp.split_error = capture
    try:
        stp.step(st, dt)
    finally:
        stp.split_error = split_error
    i, j = np.unravel_index(np.argmax(seen["err"]), seen["err"].shape)
    return int(i), int(j), float(st.S[i, j])


def passes_at(prm, args) -> None:
    num = Numerics(cells=args.cells, cells_theta=args.cells_theta, geometry="plane",
                   coupling="sequential", t_end=args.passes_at, output_interval=args.passes_at)
    rec, stp, _, _ = logged_run(prm, num, args.split_estimate)
    st = rec.outputs[-1]
    print(f"state at t = {st.t:g} s after {rec.steps} steps")
    i, j, S = largest_error_cell(stp, st, 4e-3)
    print(f"largest one-pass split error of a 4 ms step: ring {i} of {args.cells} (0 = port), "
          f"sector {j}, S_w = {S:.3f} (S_wc = {prm.S_wc:g})")
    for passes in (1, 2, 3):
        nr = num.replace(max_coupling_iterations=passes,
                         coupling_tol=0.01 if passes == 1 else 1e-12).resolved(prm)
        s = PlaneStepper(prm, nr, split_estimate=args.split_estimate)
        for dt in (2e-3, 4e-3, 8e-3, 16e-3):
            n0, c0 = s.fm.solver.solves, time.process_time()
            new = s.step(st, dt)
            print(f"passes {passes}, dt {1e3 * dt:g} ms: split error {new.split:.5f}, dS "
                  f"{float(np.abs(new.S - st.S).max()):.4f}, solves {s.fm.solver.solves - n0}, "
                  f"{time.process_time() - c0:.2f} CPU s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=32)
    ap.add_argument("--cells-theta", type=int, default=64)
    ap.add_argument("--t-end", type=float, default=6.0)
    ap.add_argument("--split-estimate", default="flux", choices=("flux", "water-residual"))
    ap.add_argument("--coupling", default="sequential", choices=("sequential", "implicit"),
                    help="the split, or one Newton solve of all unknowns (part 1 only)")
    ap.add_argument("--passes-at", type=float, default=None,
                    help="run to this time [s] and try 1-3 split passes there (part 2 only)")
    args = ap.parse_args()
    prm = case()
    if args.passes_at is not None:
        passes_at(prm, args)
        return
    num = Numerics(cells=args.cells, cells_theta=args.cells_theta, geometry="plane",
                   coupling="sequential", t_end=args.t_end, output_interval=args.t_end)
    report(*logged_run(prm, num, args.split_estimate, args.coupling))


if __name__ == "__main__":
    main()
