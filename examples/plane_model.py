"""Regenerate docs/plane_model.md: the plane model, its verification 3 and 6, the two experiments.

Run:  python examples/plane_model.py [stability] [convergence] [resolved] [experiments]
      [mechanism] [split] [coupling] [phase] [phase32] [write] (default: all ten;
      "convergence:fingering" runs one case; --work DIR keeps the runs, default
      build/plane_model)

- stability: verification 3, the seeded mode n = 3 of the front on three grids against the
  linear stability of a sharp radial front (tests/verification/test_plane_front_stability.py);
  ~4 min of CPU.
- convergence: verification 6, pattern statistics on three grids at fixed physical lengths
  (a fingering case at breakthrough, a fracturing case at a fixed time); ~15 min of CPU.
- resolved: verification 6's fracturing case on 16 x 32, 32 x 64 and 64 x 128 cells (the damage
  length resolved by 2.7-10.7 cells) with a time-converged split; ~50 min of CPU.
- experiments: the paper's two representative experiments (Q = 100 mL/min, 300 kcSt;
  C = 4.4 % and 1.2 %) at the preview grid, to t = 2.4 s; snapshots under docs/figures/;
  ~30 min of CPU.
- mechanism: why the fronts stay compact (examples/plane_mechanism.py): the water budget of
  the C = 4.4 % run and a contrast run whose oil region drains; ~2 min of CPU.
- split: the damage split on a small fracturing case, once per ``damage_split``
  (examples/plane_damage_split.py); ~15 s of CPU.
- coupling: the README case by the split and by the implicit coupling, at the default step
  control and at a quarter of its targets (examples/plane_coupling_section.py); ~40 min of CPU.
- phase: Fig. 10 from simulations, `photoporo phase-diagram plane` with :data:`PHASE_ARGS`
  (105 runs at 16 x 32 cells, resumable), beside the radial model's own crossover.
- phase32: the phase diagram's grid check, 5 rates x 5 strengths at 32 x 64 cells (2 workers).
- write: docs/plane_model.md from the cached results (each section caches its numbers as JSON
  in the work directory; a section not run reuses its cache).

Nothing is tuned: the parameters are Table 1's, the paper's sigma~'_c(C) fit, and the plane
model's documented defaults, or the stated verification regimes.
"""

from __future__ import annotations

import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from photoporo import ModelValidityWarning, Numerics, Parameters, simulate
from photoporo.io.files import write_text_atomic
from photoporo.plane.damage import sigma_c_from_polymer
from photoporo.plane.seeded_mode import growth_ratio, run_seeded_mode
from photoporo.plane.statistics import statistics_at, statistics_at_breakthrough

warnings.simplefilter("ignore", ModelValidityWarning)

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "plane_model.md"
FIGS = ROOT / "docs" / "figures"

# ---- verification 3 ------------------------------------------------------------------------
STAB_GRIDS = [(32, 16), (64, 32), (128, 64)]
STAB = dict(n=3, r_seed=0.010, r_a=0.014, r_b=0.030, eps=1e-9)


def stability_params() -> Parameters:
    return Parameters.paper(a_w=1.5, a_o=1.0, b=0.0, M=1e12, c_sys=0.0, dispersion_length=0.0)


def section_stability(work: Path) -> dict:
    prm = stability_params()
    rows = []
    for N, M in STAB_GRIDS:
        t0 = time.process_time()
        run = run_seeded_mode(prm, cells=N, cells_theta=M, n=STAB["n"], r_seed=STAB["r_seed"],
                              r_end=STAB["r_b"] + 0.001, eps=STAB["eps"], courant=1.0)
        ratio = growth_ratio(run, prm, r_a=STAB["r_a"], r_b=STAB["r_b"])
        rows.append({"cells": N, "cells_theta": M, "steps": run.steps, "ratio": ratio,
                     "cpu_s": time.process_time() - t0})
        print(rows[-1], flush=True)
    return {"rows": rows}


# ---- verification 6 ------------------------------------------------------------------------
CONV_GRIDS = [(8, 16), (16, 32), (32, 64)]
LENGTH = 3.0e-3  # the fixed physical lengths (heterogeneity, dispersion, damage) [m]
T_FRACTURE = 0.3  # time of the fracturing case's statistics [s]


def convergence_params(case: str) -> Parameters:
    common = dict(r0=2e-3, R=20e-3, k0_heterogeneity=0.5, heterogeneity_length=LENGTH,
                  dispersion_length=LENGTH, damage_length=LENGTH)
    if case == "fingering":
        return Parameters.paper(**common, fracture="off")
    return Parameters.paper(**common, fracture="phase-field", sigma_c=20e3)


CONV_CASES = {"fingering": 0.6, "fracturing": T_FRACTURE}  # case: t_end [s]


def convergence_numerics(N: int, M: int, t_end: float, **changes) -> Numerics:
    """Verification 6's numerics on N x M cells to t_end [s] (outputs every 10 ms)."""
    return Numerics(cells=N, cells_theta=M, geometry="plane", coupling="sequential",
                    t_end=t_end, output_interval=0.01, **changes)


def _row(st: dict, ds, N: int, M: int, t0: float) -> dict:
    """A statistics row with its grid, steps and CPU seconds since t0."""
    st.update(cells=N, cells_theta=M, steps=int(ds.attrs["steps"]),
              cpu_s=time.process_time() - t0)
    return st


def section_convergence(work: Path, cases=tuple(CONV_CASES)) -> dict:
    """Each case's three grids; a case is cached in convergence_<case>.json."""
    out = {}
    for case in cases:
        prm = convergence_params(case)
        rows = []
        for N, M in CONV_GRIDS:
            t0 = time.process_time()
            ds = simulate(prm, convergence_numerics(N, M, CONV_CASES[case]))
            st = (statistics_at_breakthrough(ds) if case == "fingering"
                  else statistics_at(ds, T_FRACTURE))
            rows.append(_row(st, ds, N, M, t0))
            print(case, st, flush=True)
        out[case] = rows
        write_text_atomic(work / f"convergence_{case}.json",
                          json.dumps(rows, indent=1, default=float))
    return out


#: verification 6's fracturing case on grids that resolve the damage length (ell / dr = 2.7,
#: 5.3, 10.7), with the split's error time-converged (the slow test's coupling_tol)
RESOLVED_GRIDS = [(16, 32), (32, 64), (64, 128)]
RESOLVED_COUPLING_TOL = 0.0025


def section_resolved(work: Path) -> dict:
    """The fracturing case on :data:`RESOLVED_GRIDS` (each run cached as resolved_NxM.nc;
    ~45 CPU min for the finest)."""
    import xarray as xr

    from photoporo.io.files import write_atomic

    prm = convergence_params("fracturing")
    rows = []
    for N, M in RESOLVED_GRIDS:
        path = work / f"resolved_{N}x{M}.nc"
        t0 = time.process_time()
        if path.exists():
            ds = xr.load_dataset(path)
        else:
            ds = simulate(prm, convergence_numerics(N, M, T_FRACTURE,
                                                    coupling_tol=RESOLVED_COUPLING_TOL))
            write_atomic(path, ds.to_netcdf)
        rows.append(_row(statistics_at(ds, T_FRACTURE), ds, N, M, t0))
        print("resolved", rows[-1], flush=True)
    return {"coupling_tol": RESOLVED_COUPLING_TOL, "rows": rows}


# ---- the two experiments -------------------------------------------------------------------
EXPERIMENTS = {"C044": (0.044, "viscous fingering"), "C012": (0.012, "fracturing with leak-off")}
EXP_GRID = (32, 64)
EXP_T_END = 2.4
EXP_HETEROGENEITY = 0.1


def experiment_params(C: float, beta: float = 1.0) -> Parameters:
    """Table 1 with the phase-field damage, sigma_c = beta K (28.23 C + 0.37)."""
    base = Parameters.paper()
    return Parameters.paper(fracture="phase-field",
                            sigma_c=beta * sigma_c_from_polymer(C, base.K),
                            k0_heterogeneity=EXP_HETEROGENEITY)


def experiment_numerics() -> Numerics:
    return Numerics(cells=EXP_GRID[0], cells_theta=EXP_GRID[1], geometry="plane",
                    coupling="sequential", t_end=EXP_T_END, output_interval=0.4)


def run_experiment(work: Path, tag: str, C: float, beta: float = 1.0, cached_only=False):
    """simulate() one experiment, or load its run.nc from the work directory if there
    (None if it is not there and ``cached_only``)."""
    import xarray as xr

    path = work / f"{tag}.nc"
    if path.exists():
        return xr.load_dataset(path)
    if cached_only:
        return None
    ds = simulate(experiment_params(C, beta), experiment_numerics())
    from photoporo.io.files import write_atomic

    write_atomic(path, ds.to_netcdf)
    return ds


def calibrated_beta(hoop_max: float) -> tuple[float, float, float]:
    """The calibration: the interval of beta that makes C = 1.2 % fracture and C = 4.4 % not,
    beta in (hoop / sigma_c(4.4 %), hoop / sigma_c(1.2 %)), and its geometric midpoint."""
    K = Parameters.paper().K
    lo = hoop_max / sigma_c_from_polymer(0.044, K)
    hi = hoop_max / sigma_c_from_polymer(0.012, K)
    return lo, hi, float(np.sqrt(lo * hi))


def _summary(ds, figs_tag: str, work: Path) -> dict:
    from photoporo.plotting.plane_figures import write_plane_figures

    paths = write_plane_figures(ds, work / figs_tag, fmt="png", dpi=60)
    FIGS.mkdir(parents=True, exist_ok=True)
    figs = []
    for p in paths:
        dest = FIGS / f"{p.stem}_{figs_tag}.png"
        dest.write_bytes(p.read_bytes())
        figs.append(dest.name)
    keys = ("pattern", "pattern_fracture_length_m", "pattern_finger_count",
            "pattern_invaded_fraction", "max_hoop_effective_stress_Pa",
            "max_hoop_effective_stress_time_s", "peak_P_inj_Pa", "peak_P_inj_time_s",
            "breakthrough_time_s",
            "sigma_c", "steps")
    out = {k: (ds.attrs[k].item() if hasattr(ds.attrs[k], "item") else ds.attrs[k])
           for k in keys}
    out.update(figures=figs, damage_max=float(ds.damage.isel(t=-1).max()),
               ring_std_S=float(ds.S_w.isel(t=-1).std(dim="theta").max()))
    return out


def section_experiments(work: Path, cached_only: bool = False) -> dict:
    out = {"uncalibrated": {}, "calibrated": {}}
    for tag, (C, paper) in EXPERIMENTS.items():
        ds = run_experiment(work, tag, C)
        out["uncalibrated"][tag] = {"C": C, "paper": paper, **_summary(ds, tag, work)}
    hoop = max(v["max_hoop_effective_stress_Pa"] for v in out["uncalibrated"].values())
    lo, hi, beta = calibrated_beta(hoop)
    out["calibration"] = {"hoop_max_Pa": hoop, "beta_lo": lo, "beta_hi": hi, "beta": beta}
    for tag, (C, paper) in EXPERIMENTS.items():
        ds = run_experiment(work, f"{tag}_cal", C, beta, cached_only)
        out["calibrated"][tag] = ({"C": C, "paper": paper, **_summary(ds, f"{tag}_cal", work)}
                                  if ds is not None else {"C": C, "paper": paper})
    print(json.dumps(out, indent=1, default=float), flush=True)
    return out


# ---- why the fronts stay compact ----------------------------------------------------------
def section_mechanism(work: Path) -> dict:
    """The water budget of the C = 4.4 % run (from `experiments`) and its drained contrast."""
    import xarray as xr

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import plane_mechanism

    ds = run_experiment(work, "C044", EXPERIMENTS["C044"][0], cached_only=True)
    if ds is None:
        raise SystemExit("section mechanism needs the experiments' C044.nc: run `experiments`")
    res = plane_mechanism.measure(ds)
    path = work / "C044_drained.nc"
    if path.exists():
        dd = xr.load_dataset(path)
    else:
        prm = plane_mechanism.drained_params(experiment_params(EXPERIMENTS["C044"][0]))
        dd = simulate(prm, experiment_numerics())
        from photoporo.io.files import write_atomic

        write_atomic(path, dd.to_netcdf)
    res["drained"] = {"k0_heterogeneity": EXP_HETEROGENEITY,
                      "breakthrough_time_s": float(dd.attrs["breakthrough_time_s"]),
                      "roughness": plane_mechanism.roughness(dd)}
    return res


# ---- the damage split ----------------------------------------------------------------------
def section_split(work: Path) -> list:
    """The small fracturing case once per damage_split (examples/plane_damage_split.py)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import plane_damage_split

    return [plane_damage_split.measure(s) for s in plane_damage_split.SPLITS]


# ---- Fig. 10 from simulations ----------------------------------------------------------------
#: `photoporo phase-diagram plane` options of the section: 5 rates x 21 strengths (steps of
#: 0.075); the strength range goes below the experiments' 0.37 to reach the radial model's
#: crossover (0.25-0.7)
PHASE_ARGS = ["--q-points", "5", "--sigma-points", "21", "--sigma-range", "0.15", "1.65",
              "--cells", "16", "--cells-theta", "32", "--workers", "1", "--quiet"]


#: the grid check of the phase diagram: 32 x 64 cells over the strengths that hold the 16 x 32
#: boundary (the same lattice of sigma~'_c, steps of 0.075)
PHASE32_ARGS = ["--q-points", "5", "--sigma-points", "5", "--sigma-range", "0.225", "0.525",
                "--cells", "32", "--cells-theta", "64", "--workers", "2", "--quiet"]


def section_phase(work: Path, args=None, name: str = "phase") -> dict:
    """The simulated phase diagram (resumable: the sweep keeps its finished cases)."""
    import pandas as pd

    from photoporo.cli import main as cli

    args = PHASE_ARGS if args is None else args
    out = work / name
    t0 = time.process_time()
    t_wall = time.perf_counter()
    code = cli(["phase-diagram", "plane", *args, "--out", str(out)])
    if code != 0:
        raise SystemExit(f"phase-diagram plane failed with exit code {code}")
    if name == "phase":
        FIGS.mkdir(parents=True, exist_ok=True)
        (FIGS / "fig10_plane_phase_diagram.png").write_bytes(
            (out / "fig10_plane_phase_diagram.png").read_bytes())
    table = pd.read_csv(out / "plane_phase_diagram.csv")
    return {"args": args, "cpu_s": time.process_time() - t0,
            "wall_s": time.perf_counter() - t_wall,
            "rows": table.to_dict(orient="records"),
            "fits": json.loads((out / "plane_crossover_fit.json").read_text())}


def section_phase32(work: Path) -> dict:
    """The phase diagram's grid check at 32 x 64 cells (:data:`PHASE32_ARGS`)."""
    return section_phase(work, PHASE32_ARGS, "phase32")


# ---- the document --------------------------------------------------------------------------
def main(argv: list[str]) -> None:
    work = ROOT / "build" / "plane_model"
    if "--work" in argv:
        work = Path(argv[argv.index("--work") + 1])
        argv = [a for a in argv if a not in ("--work", str(work))]
    work.mkdir(parents=True, exist_ok=True)
    sections = argv or ["stability", "convergence", "resolved", "experiments", "mechanism",
                        "split", "coupling", "phase", "phase32", "write"]
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from plane_coupling_section import section_coupling  # examples/plane_coupling_section.py

    runners = {"stability": section_stability, "experiments": section_experiments,
               "resolved": section_resolved, "mechanism": section_mechanism,
               "split": section_split, "coupling": section_coupling, "phase": section_phase,
               "phase32": section_phase32}
    for name in sections:
        if name in runners:
            res = runners[name](work)
            write_text_atomic(work / f"{name}.json", json.dumps(res, indent=1, default=float))
        elif name == "experiments:cached":  # only the runs already in the work directory
            res = section_experiments(work, cached_only=True)
            write_text_atomic(work / "experiments.json", json.dumps(res, indent=1, default=float))
        elif name.startswith("convergence"):  # "convergence" or "convergence:<case>"
            section_convergence(work, name.split(":")[1:] or tuple(CONV_CASES))
    if "write" in sections:
        from plane_model_doc import render  # examples/plane_model_doc.py

        cache = {n: json.loads((work / f"{n}.json").read_text())
                 for n in runners if (work / f"{n}.json").exists()}
        conv = {c: json.loads((work / f"convergence_{c}.json").read_text())
                for c in CONV_CASES if (work / f"convergence_{c}.json").exists()}
        cache["convergence"] = conv or None
        write_text_atomic(DOC, render(cache))
        print(f"wrote {DOC}")


if __name__ == "__main__":
    main(sys.argv[1:])
