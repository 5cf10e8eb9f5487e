"""docs/plane_model.md, section "The two couplings": the README case by the split and by the
implicit coupling, at the default step control and at a quarter of its targets.

The runs are :func:`benchmarks/plane_coupling.run` (one core, CPU time), cached one JSON line
each in ``coupling_runs.jsonl`` of the work directory (a run already there is not redone).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUNS = [("sequential", 1.0), ("implicit", 1.0), ("sequential", 0.25), ("implicit", 0.25)]
GRID, T_END = (32, 64), 1.5  # the README case's grid; past breakthrough and into the plateau


def section_coupling(work: Path) -> dict:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import plane_coupling

    cache = work / "coupling_runs.jsonl"
    rows = [json.loads(x) for x in cache.read_text().splitlines()] if cache.exists() else []
    grid = f"{GRID[0]}x{GRID[1]}"
    out = []
    for coupling, factor in RUNS:
        row = next((r for r in rows if r["coupling"] == coupling and r["factor"] == factor
                    and r["grid"] == grid and r["t_end"] == T_END), None)
        if row is None:
            row = plane_coupling.run(coupling, factor, GRID[0], GRID[1], T_END)
            with open(cache, "a", encoding="utf-8") as f:
                f.write(json.dumps(row) + "\n")
        out.append(row)
    return {"grid": grid, "t_end": T_END, "runs": out}


def render(res) -> str:
    if not res:
        return "*(section `coupling` not run)*\n"
    runs = {(r["coupling"], r["factor"]): r for r in res["runs"]}
    lines = ["| coupling | step targets | steps (rejected) | CPU s | breakthrough [s] | "
             f"P_inj({res['t_end']:g} s) [kPa] | fracture length [mm] |",
             "|---|---|---|---|---|---|---|"]
    for (c, f), r in runs.items():
        lines.append(f"| {c} | x{f:g} | {r['steps']} ({r['rejected']}) | {r['cpu_s']:.0f} | "
                     f"{r['breakthrough_s']:.4f} | {r['P_inj_Pa'] / 1e3:.2f} | "
                     f"{r['fracture_length_mm']:.2f} |")
    return "\n".join(lines) + "\n"
