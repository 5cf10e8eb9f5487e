"""Benchmark: the finite-strain model against the linear model, CPU time.

Table 1, the paper case to t = 6 s (and, with ``--cases slow``, the low-viscosity case,
eta_o = 29.13 Pa s, Q = 20 mL/min, to 20 s), at each grid, for:

- the linear model's compiled engine (the reference time of the targets);
- finite strain with the numpy reference step (coloured finite-difference Jacobian, LAPACK
  banded LU: what main ran before the compiled kernels), neo-Hookean skeleton, Kozeny-Carman;
- finite strain compiled (``model/finite_strain_kernel.py``), both skeletons, Kozeny-Carman
  and constant permeability.

Table 2 (``--sweep``): the Fig. 9b model sweep (``photoporo.phase.model_sweep.model_cases``:
3 oils x 8 rates, ``--sweep-cells`` cells), run serially, linear against finite strain.

CPU time (time.process_time), so the numbers mean something on a loaded machine; each model
is warmed up first (compilation and cache loading excluded). Targets (issue 17, section 4):
paper case at 200 cells, finite strain + Kozeny-Carman, at most 2x the linear compiled solve;
the sweep under finite strain at most 2x the linear sweep. Run:

    python benchmarks/bench_finite_strain.py [--cells 100 200 400] [--dS-max 0.03] [--sweep]
"""

from __future__ import annotations

import argparse
import time
import warnings

from photoporo import ModelValidityWarning, Numerics, Parameters, simulate
from photoporo.parameters import ML_PER_MIN

CASES = {
    "paper": (Parameters.paper(), 6.0),
    "slow": (Parameters.paper(Q=20.0 * ML_PER_MIN, eta_o=29.13), 20.0),
}
FS = dict(mechanics="finite-strain")
MODELS = {
    "linear, numba": dict(mechanics="linear", engine="numba"),
    "FS numpy ref., NH, KC": dict(FS, engine="numpy", skeleton="neo-hookean",
                                  permeability="kozeny-carman"),
    "FS compiled, NH, KC": dict(FS, skeleton="neo-hookean", permeability="kozeny-carman"),
    "FS compiled, EE, KC": dict(FS, skeleton="ehlers-eipper", permeability="kozeny-carman"),
    "FS compiled, EE, k0": dict(FS, skeleton="ehlers-eipper", permeability="constant"),
    "FS compiled, NH, k0": dict(FS, skeleton="neo-hookean", permeability="constant"),
}


def _cpu(fn):
    t0 = time.process_time()
    try:
        out = fn()
    except Exception as exc:  # a run that stops: report where
        return time.process_time() - t0, exc
    return time.process_time() - t0, out


def table_cases(cells, cases, models, dS_max) -> None:
    print("| case | model | cells | CPU [s] | steps | Newton it. | us/step/cell | t_bt [s] |"
          " CPU / linear |")
    print("|---|---|---|---|---|---|---|---|---|")
    for kw in MODELS.values():  # warm-up: compile or load every kernel once
        simulate(Parameters.paper(), Numerics(cells=20, t_end=0.1, **kw))
    for case in cases:
        prm, t_end = CASES[case]
        for N in cells:
            base = None
            for name in models:
                num = Numerics(cells=N, t_end=t_end, dS_max=dS_max, **MODELS[name])
                cpu, ds = _cpu(lambda prm=prm, num=num: simulate(prm, num))
                if isinstance(ds, Exception):
                    print(f"| {case} | {name} | {N} | {cpu:.2f} | stopped: {str(ds)[:70]} |"
                          " | | | |", flush=True)
                    continue
                base = cpu if base is None else base
                steps = ds.attrs["steps"]
                print(f"| {case} | {name} | {N} | {cpu:.3f} | {steps} | "
                      f"{ds.attrs['newton_iterations']} | {1e6 * cpu / steps / N:.2f} | "
                      f"{ds.attrs['breakthrough_time_s']:.4f} | {cpu / base:.2f} |", flush=True)


def table_sweep(cells: int) -> None:
    from photoporo.phase.model_sweep import model_cases

    cases = model_cases()
    print(f"\n| Fig. 9b sweep ({len(cases)} cases, {cells} cells, serial) | CPU [s] | ok |"
          " steps | CPU / linear |")
    print("|---|---|---|---|---|")
    base = None
    for name in ("linear, numba", "FS compiled, EE, KC", "FS compiled, EE, k0"):
        kw = MODELS[name]
        t0, ok, steps = time.process_time(), 0, 0
        for ch in cases:
            prm = Parameters.paper(eta_o=ch["eta_o"], Q=ch["Q"])
            num = Numerics(cells=cells, t_end=ch["t_end"], output_interval=ch["output_interval"],
                           **kw)
            try:
                ds = simulate(prm, num)
            except Exception:  # counted as not ok
                continue
            ok += 1
            steps += ds.attrs["steps"]
        cpu = time.process_time() - t0
        base = cpu if base is None else base
        print(f"| {name} | {cpu:.2f} | {ok} | {steps} | {cpu / base:.2f} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, nargs="+", default=[100, 200, 400])
    ap.add_argument("--cases", nargs="+", default=["paper"], choices=list(CASES))
    ap.add_argument("--models", nargs="+", default=list(MODELS), choices=list(MODELS))
    ap.add_argument("--dS-max", type=float, default=Numerics().dS_max,
                    help="step control (0.05 to compare with the tables before issue 17)")
    ap.add_argument("--sweep", action="store_true", help="also time the Fig. 9b sweep")
    ap.add_argument("--sweep-cells", type=int, default=60)
    args = ap.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelValidityWarning)
        table_cases(args.cells, args.cases, args.models, args.dS_max)
        if args.sweep:
            table_sweep(args.sweep_cells)


if __name__ == "__main__":
    main()
