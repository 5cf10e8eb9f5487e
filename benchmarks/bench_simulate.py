"""Benchmark of `photoporo simulate`: each part of the command, the solve, its scaling and accuracy.

Prints four tables (CPU seconds, ``time.process_time`` / ``getrusage``, median of ``--repeat``;
CPU time rather than wall time because the machine is shared):

1. the parts of ``photoporo simulate --out DIR`` on the paper case at 200 cells, each in a fresh
   interpreter: ``import photoporo.cli`` + ``build_parser``, the matplotlib import, the solve
   (``Simulator.run``), Dataset + netCDF, the 4 figures, the whole process, ``photoporo --help``;
   with the targets of issue 9 (solve <= 0.15 s, whole process <= 1.5 s, --help <= 0.3 s);
2. the cost of one Newton iteration against the number of cells (100 ... 10^4), per engine,
   from a short run (the paper case to ``--scaling-t-end``);
3. accuracy per cost: breakthrough time and peak P_inj against a converged reference for the
   defaults and dS_max = 0.1, 0.05, 0.025 (same grid: the error is the time discretisation's).
   The reference is the first-order Richardson extrapolation of dS_max = 0.0125 and 0.00625
   (backward Euler: error proportional to dS_max); its own uncertainty is printed, as the
   difference between the extrapolation and the finest run;
4. (with ``--error-control TOL ...``) an error-controlled step side by side with dS_max.

Run:  python benchmarks/bench_simulate.py [--engine numba] [--skip parts,scaling,accuracy]
(with ``PYTHONPATH=src`` from a checkout). Works on older versions of the package too
(without ``Numerics.engine`` it runs the one engine there is), so the same script gives the
before and after tables.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import warnings

# the `photoporo` console script, as a module call (older versions have no __main__)
CLI = [sys.executable, "-c", "import sys; from photoporo.cli import main; sys.exit(main())"]

PART_SCRIPTS = {
    "import photoporo.cli + build_parser": (
        "import time; t0 = time.process_time()\n"
        "from photoporo.cli import build_parser; build_parser()\n"
        "print(time.process_time() - t0)\n"),
    "matplotlib import": (
        "import time; t0 = time.process_time()\n"
        "import matplotlib; matplotlib.use('Agg'); import matplotlib.pyplot\n"
        "print(time.process_time() - t0)\n"),
    "Dataset + netCDF (first use)": (
        "import time, warnings, tempfile, os; warnings.simplefilter('ignore')\n"
        "from photoporo import Parameters, Numerics\n"
        "from photoporo.model.time_loop import Simulator\n"
        "rec = Simulator(Parameters.paper(), Numerics({ENGINE})).run()\n"
        "t0 = time.process_time()\n"
        "try:\n"
        "    from photoporo.io.run_file import write_run, write_summary\n"
        "    from photoporo.results.dataset import to_dataset\n"
        "except ImportError:  # the layout before issue 20\n"
        "    from photoporo.results import to_dataset, write_run, write_summary\n"
        "ds = to_dataset(rec); d = tempfile.mkdtemp()\n"
        "write_run(ds, os.path.join(d, 'run.nc')); write_summary(ds, os.path.join(d, 's.json'))\n"
        "print(time.process_time() - t0)\n"),
    "4 PNG figures": (
        "import time, warnings, tempfile; warnings.simplefilter('ignore')\n"
        "from photoporo import Parameters, Numerics, simulate\n"
        "ds = simulate(Parameters.paper(), Numerics({ENGINE}))\n"
        "import matplotlib; matplotlib.use('Agg')\n"
        "try:\n"
        "    from photoporo.plotting.run_figures import write_run_figures\n"
        "except ImportError:  # the layout before issue 20\n"
        "    from photoporo.figures import write_run_figures\n"
        "t0 = time.process_time(); write_run_figures(ds, tempfile.mkdtemp())\n"
        "print(time.process_time() - t0)\n"),
}


def has_engine() -> bool:
    from photoporo import Numerics

    return "engine" in {f.name for f in dataclasses.fields(Numerics)}


def engine_kw(engine: str | None) -> dict:
    return {"engine": engine} if engine and has_engine() else {}


def engine_src(engine: str | None) -> str:
    return f"engine={engine!r}" if engine and has_engine() else ""


def child_cpu(argv: list[str]) -> float:
    """CPU seconds (user + system) of a child process run to completion."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env=os.environ)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


# the CLI blocks dask in its own process (cli._hide_dask: xarray would import dask.array,
# ~1 s, to look for dask arrays); the part scripts do the same so that they add up to the CLI
HIDE_DASK = "import sys; sys.modules['dask'] = sys.modules['distributed'] = None\n"

_FLOOR_IMPORTS = ("import time; t0 = time.process_time()\n"
                  "import numpy, numba, xarray, netCDF4, matplotlib.figure, PIL.Image\n")
_PRINT_CPU = "print(time.process_time() - t0)\n"
FLOOR = _FLOOR_IMPORTS + _PRINT_CPU
"""The third-party imports that `photoporo simulate --out DIR` cannot do without (numba for
the kernel, xarray + netCDF4 for run.nc, matplotlib + Pillow for the figures)."""

FLOOR_JIT = _FLOOR_IMPORTS + "numba.njit(lambda x: x + 1.0)(1.0)\n" + _PRINT_CPU
"""The same, and numba's code generator initialised, as before any compiled call: a trivial
function compiled and called (numba's CPU target loads its numpy and linalg implementations,
which import scipy.linalg); a warm run's kernel load cannot cost less than this."""


def run_script(src: str) -> float:
    src = HIDE_DASK + src
    out = subprocess.run([sys.executable, "-c", src], check=True, capture_output=True,
                         text=True, env=os.environ)
    return float(out.stdout.strip().splitlines()[-1])


def solve_stats(engine: str | None, repeat: int, cells: int = 200) -> dict:
    from photoporo import ModelValidityWarning, Numerics, Parameters
    from photoporo.model.time_loop import Simulator

    num = Numerics(cells=cells, **engine_kw(engine))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelValidityWarning)
        t0 = time.process_time()
        Simulator(Parameters.paper(), Numerics(cells=cells, t_end=0.1,
                                                **engine_kw(engine))).run()
        first = time.process_time() - t0  # includes compilation or loading the cache
        cpu = []
        for _ in range(repeat):
            t0 = time.process_time()
            rec = Simulator(Parameters.paper(), num).run()
            cpu.append(time.process_time() - t0)
    return {"cpu": statistics.median(cpu), "steps": rec.steps, "newton": rec.newton_iterations,
            "first": first, "bt": rec.breakthrough_time}


def table_parts(engine: str | None, repeat: int) -> None:
    print(f"\n## 1. Parts of `photoporo simulate --out DIR` (paper case, 200 cells, "
          f"engine {engine or 'default'}; CPU s, median of {repeat})\n")
    rows = []
    for name, src in PART_SCRIPTS.items():
        src = src.replace("{ENGINE}", engine_src(engine))
        rows.append((name, statistics.median(run_script(src) for _ in range(repeat))))
    s = solve_stats(engine, repeat)
    rows.insert(2, (f"the solve (Simulator.run: {s['steps']} steps, "
                    f"{s['newton'] / s['steps']:.2f} Newton it./step)", s["cpu"]))
    extra = []
    if has_engine() and engine:
        extra = ["--set", f"engine={engine}"]
    with tempfile.TemporaryDirectory() as d:
        whole = statistics.median(
            child_cpu([*CLI, "simulate", "--quiet", "--out",
                       os.path.join(d, f"run{k}"), *extra]) for k in range(repeat))
        nofig = statistics.median(
            child_cpu([*CLI, "simulate", "--quiet", "--no-figures", "--out",
                       os.path.join(d, f"nofig{k}"), *extra]) for k in range(repeat))
        helpt = statistics.median(
            child_cpu([*CLI, "--help"]) for _ in range(repeat))
    floor = statistics.median(
        child_cpu([sys.executable, "-c", HIDE_DASK + FLOOR]) for _ in range(repeat))
    rows.append(("whole process `photoporo simulate --out DIR`", whole))
    rows.append(("whole process `photoporo simulate --no-figures --out DIR`", nofig))
    rows.append(("floor: interpreter + numpy, numba, xarray, netCDF4, matplotlib, Pillow "
                 "imports alone", floor))
    floor_jit = statistics.median(
        child_cpu([sys.executable, "-c", HIDE_DASK + FLOOR_JIT]) for _ in range(repeat))
    rows.append(("floor + numba's code generator initialised (a trivial function compiled)",
                 floor_jit))
    if has_engine() and (engine or "numba") == "numba":
        with tempfile.TemporaryDirectory() as cache:  # an empty numba cache: a cold compile
            src = ("import time, warnings; warnings.simplefilter('ignore'); "
                   "t0 = time.process_time()\n"
                   "from photoporo import Parameters, Numerics\n"
                   "from photoporo.model.time_loop import Simulator\n"
                   "Simulator(Parameters.paper(), Numerics(t_end=0.01)).run()\n"
                   "print(time.process_time() - t0)\n")
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            out = subprocess.run([sys.executable, "-c", src], check=True, capture_output=True,
                                 text=True, env=env)
            rows.append(("first run on a machine: numba compiles (empty cache, once)",
                         float(out.stdout.split()[-1])))
    rows.append(("`photoporo --help`", helpt))
    print("| part | CPU [s] |\n|---|---|")
    for name, v in rows:
        print(f"| {name} | {v:.3f} |")
    us_it = 1e6 * s["cpu"] / s["newton"]
    print(f"\nsolve: {us_it:.0f} us per Newton iteration, {1e6 * s['cpu'] / s['steps']:.0f} us "
          f"per step; first run (t_end 0.1 s, with compilation or cache load) {s['first']:.2f} s")
    print(f"targets: solve <= 0.15 s: {'met' if s['cpu'] <= 0.15 else 'NOT met'} "
          f"({s['cpu']:.3f} s); whole process <= 2.5 s (issue 17): "
          f"{'met' if whole <= 2.5 else 'not met'} ({whole:.2f} s; {nofig:.2f} s without "
          f"figures, of which {floor_jit:.2f} s third-party imports and numba's start); "
          f"--help <= 0.3 s: "
          f"{'met' if helpt <= 0.3 else 'not met'} ({helpt:.2f} s)")


def table_scaling(engines: list[str | None], cells: list[int], t_end: float) -> None:
    from photoporo import ModelValidityWarning, Numerics, Parameters
    from photoporo.model.time_loop import Simulator

    print(f"\n## 2. Cost per Newton iteration against N (paper case to t = {t_end} s; CPU)\n")
    print("| engine | N | steps | Newton it. | CPU [s] | us / iteration | "
          "ns / iteration / cell |\n|---|---|---|---|---|---|---|")
    for engine in engines:
        for N in cells:
            num = Numerics(cells=N, t_end=t_end, output_interval=t_end, **engine_kw(engine))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ModelValidityWarning)
                Simulator(Parameters.paper(), Numerics(cells=N, t_end=1e-3,
                                                        **engine_kw(engine))).run()
                t0 = time.process_time()
                rec = Simulator(Parameters.paper(), num).run()
                cpu = time.process_time() - t0
            it = rec.newton_iterations
            print(f"| {engine or 'default'} | {N} | {rec.steps} | {it} | {cpu:.3f} | "
                  f"{1e6 * cpu / it:.1f} | {1e9 * cpu / it / N:.0f} |", flush=True)


def table_accuracy(engine: str | None, cells: int) -> None:
    from photoporo import ModelValidityWarning, Numerics, Parameters
    from photoporo.model.time_loop import Simulator

    default = Numerics().dS_max
    print(f"\n## 3. Accuracy per cost (paper case, {cells} cells, engine {engine or 'default'})\n")
    with warnings.catch_warnings():  # warm-up: imports, the numba cache
        warnings.simplefilter("ignore", ModelValidityWarning)
        Simulator(Parameters.paper(), Numerics(cells=cells, t_end=0.01, **engine_kw(engine))).run()
    runs = {}
    levels = sorted({0.1, 0.05, 0.025, 0.0125, 0.00625, default}, reverse=True)
    for dS in levels:
        num = Numerics(cells=cells, dS_max=dS, **engine_kw(engine))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ModelValidityWarning)
            t0, w0 = time.process_time(), time.perf_counter()
            rec = Simulator(Parameters.paper(), num).run()
            cpu, wall = time.process_time() - t0, time.perf_counter() - w0
        runs[dS] = (rec.breakthrough_time, max(rec.series_P), rec.steps, cpu, wall)
    ref_bt = 2 * runs[0.00625][0] - runs[0.0125][0]
    ref_P = 2 * runs[0.00625][1] - runs[0.0125][1]
    print(f"reference (Richardson, dS_max 0.0125 & 0.00625): t_bt = {ref_bt:.5f} s, peak P_inj "
          f"= {ref_P / 1e3:.4f} kPa; finest run differs from it by "
          f"{100 * abs(runs[0.00625][0] / ref_bt - 1):.3f} % (t_bt), "
          f"{100 * abs(runs[0.00625][1] / ref_P - 1):.3f} % (peak P)\n")
    print("| dS_max | steps | t_bt [s] | t_bt error | peak P_inj [kPa] | peak error | CPU [s] "
          "| wall [s] |\n|---|---|---|---|---|---|---|---|")
    for dS in levels:
        bt, P, steps, cpu, wall = runs[dS]
        name = f"{dS:g}" + (" (default)" if dS == default else "")
        print(f"| {name} | {steps} | {bt:.4f} | {100 * (bt / ref_bt - 1):+.2f} % | "
              f"{P / 1e3:.3f} | {100 * (P / ref_P - 1):+.2f} % | {cpu:.2f} | {wall:.2f} |")
    print(json.dumps({"reference_breakthrough_s": ref_bt, "reference_peak_P_inj_Pa": ref_P}))
    global REFERENCE
    REFERENCE = (ref_bt, ref_P)


def table_error_control(cells: int, tols: list[float]) -> None:
    """An error-controlled step, side by side with the dS_max rule (numpy engine).

    The classical predictor-corrector estimate of backward Euler's local error,
    |S - S_pred| dt / (dt + dt_prev) with S_pred the linear extrapolation of the last two
    states (Newton's first iterate), is fed to the step controller through the splitting-error
    slot (``coupling_tol`` as its tolerance) with dS_max = 1 (no saturation rule). Not part of
    the package: it did not pay (more steps for the same error than the dS_max rule).
    """
    import numpy as np

    from photoporo import ModelValidityWarning, Numerics, Parameters
    from photoporo.model.time_loop import Simulator

    class ErrorControlled(Simulator):
        def step_implicit(self, st, dt, sign):
            new, sg, k, its, _ = super().step_implicit(st, dt, sign)
            prev = self._prev
            if prev is None or prev.t >= st.t:
                return new, sg, k, its, 0.0
            w = dt / (st.t - prev.t)
            S_pred = np.clip(st.S + w * (st.S - prev.S), 0.0, 1.0)
            est = float(np.max(np.abs(new.S - S_pred))) * dt / (dt + st.t - prev.t)
            return new, sg, k, its, est

    print(f"\n## 4. Error-controlled step against the dS_max rule (paper case, {cells} cells, "
          "numpy engine; errors against table 3's reference)\n")
    print("| control | steps | Newton it. | t_bt error | peak error |\n|---|---|---|---|---|")
    ref_bt, ref_P = REFERENCE
    runs = [(f"dS_max = {d:g}", Simulator, dict(dS_max=d)) for d in (0.05, 0.03)]
    runs += [(f"local error <= {t:g}", ErrorControlled, dict(dS_max=1.0, coupling_tol=t))
             for t in tols]
    for name, cls, kw in runs:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ModelValidityWarning)
            rec = cls(Parameters.paper(), Numerics(cells=cells, engine="numpy", **kw)).run()
        print(f"| {name} | {rec.steps} | {rec.newton_iterations} | "
              f"{100 * (rec.breakthrough_time / ref_bt - 1):+.2f} % | "
              f"{100 * (max(rec.series_P) / ref_P - 1):+.2f} % |", flush=True)


REFERENCE = (float("nan"), float("nan"))  # set by table 3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--engine", default=None, help="engine of tables 1 and 3 (default: the "
                    "package default)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scaling-cells", type=int, nargs="+",
                    default=[100, 300, 1000, 3000, 10000])
    ap.add_argument("--scaling-t-end", type=float, default=0.05)
    ap.add_argument("--accuracy-cells", type=int, default=200)
    ap.add_argument("--skip", default="", help="comma-separated: parts,scaling,accuracy")
    ap.add_argument("--error-control", type=float, nargs="*", default=None, metavar="TOL",
                    help="also table 4, an error-controlled step at these local-error "
                    "tolerances (e.g. 0.01 0.005 0.0025); needs table 3")
    args = ap.parse_args()
    skip = set(filter(None, args.skip.split(",")))
    import photoporo

    print(f"photoporo {photoporo.__version__} from {os.path.dirname(photoporo.__file__)}; "
          f"engines: {'numpy, numba' if has_engine() else 'numpy only (before the kernel)'}")
    if "parts" not in skip:
        table_parts(args.engine, args.repeat)
    if "scaling" not in skip:
        engines = ["numpy", "numba"] if has_engine() else [None]
        table_scaling(engines, args.scaling_cells, args.scaling_t_end)
    if "accuracy" not in skip:
        table_accuracy(args.engine, args.accuracy_cells)
        if args.error_control:
            table_error_control(args.accuracy_cells, args.error_control)


if __name__ == "__main__":
    main()
