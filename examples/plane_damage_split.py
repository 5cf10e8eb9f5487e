"""The damage split on a small fracturing case (issue 18; docs/plane_model.md, "The damage split").

Case: examples/plane_model.py's fracturing case of verification 6 (r0 = 2 mm, R = 20 mm,
Table 1 otherwise, k0_heterogeneity = 0.5, seed 0, lengths 3 mm, phase-field,
sigma_c = 20 kPa) on 12 x 24 cells to t = 0.4 s, once per ``damage_split``. Reported at each
output time: P_inj, the water that entered the pack (Q t less the system's storage), the
broken cells (d >= 0.95), their smallest / mean volumetric strain, and the water volume
stored in the pack. Usage: ``python examples/plane_damage_split.py [split ...] [--json F]``.
"""

from __future__ import annotations

import importlib.util
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from photoporo.parameters import Numerics
from photoporo.plane.run import run_plane

HERE = Path(__file__).resolve().parent
GRID = (12, 24)
T_END = 0.4  # [s]
SPLITS = ("volumetric-deviatoric", "spectral")


def case_params(split: str):
    spec = importlib.util.spec_from_file_location("plane_model_example", HERE / "plane_model.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    prm = mod.convergence_params("fracturing")
    return replace(prm, damage_split=split) if hasattr(prm, "damage_split") else prm


def measure(split: str) -> dict:
    prm = case_params(split)
    num = Numerics(cells=GRID[0], cells_theta=GRID[1], geometry="plane", coupling="sequential",
                   t_end=T_END, output_interval=0.05)
    t0 = time.process_time()
    rec = run_plane(prm, num)
    cpu = time.process_time() - t0
    g = rec.stepper.grid
    rows = []
    for st in rec.outputs:
        broken = st.d >= 0.95
        eb = st.eps[broken]
        V_in = prm.Q * st.t - prm.c_sys * prm.V_sys * st.P  # water entered the pack [m^3]
        V_w_pack = prm.h * prm.phi * float(np.sum(g.area * (st.S - prm.S_wi)))
        rows.append(dict(t=st.t, P_inj_kPa=st.P / 1e3, V_in_uL=V_in * 1e9,
                         V_w_pack_uL=V_w_pack * 1e9, V_w_stored_uL=st.V_w_stored * 1e9,
                         broken_cells=int(broken.sum()),
                         broken_opening=int((eb > 0.0).sum()),
                         V_w_produced_uL=st.V_w_produced * 1e9,
                         eps_kk_broken_min=float(eb.min()) if eb.size else float("nan"),
                         eps_kk_broken_mean=float(eb.mean()) if eb.size else float("nan"),
                         eps_kk_ring0_min=float(st.eps[0].min()),
                         eps_kk_ring0_max=float(st.eps[0].max())))
    return dict(split=split, grid=GRID, lag=lag_error(rec), steps=rec.steps,
                rejected=rec.rejected_steps,
                cpu_s=cpu, rows=rows, closed_rate_kPa_s=prm.Q / (prm.c_sys * prm.V_sys) / 1e3)


def lag_error(rec) -> float:
    """The staggering error of the spectral split at the last step: the largest
    |C eps - sigma'(eps)| over the cells, C the lagged stiffness the step was solved with
    (at the strain before it), sigma' the split's exact stress at the step's strain, over the
    largest |sigma'| [-]."""
    stp, st = rec.stepper, rec.outputs[-1]
    mod = stp._moduli
    if mod is None or len(mod) != 1:
        return float("nan")
    err, ett, gam = stp.ops.strains(st.u)
    C11, C12, C13, C22, C23, C33 = mod[0]
    lagged = np.array([C11 * err + C12 * ett + C13 * gam, C12 * err + C22 * ett + C23 * gam,
                       C13 * err + C23 * ett + C33 * gam])
    exact = np.array(stp.effective_stresses(st))
    return float(np.max(np.abs(lagged - exact)) / np.max(np.abs(exact)))


def main(argv: list[str]) -> None:
    out = None
    if "--json" in argv:
        k = argv.index("--json")
        out, argv = argv[k + 1], argv[:k] + argv[k + 2:]
    res = [measure(s) for s in (argv or SPLITS)]
    for r in res:
        print(f"# {r['split']}: {r['grid']}, steps {r['steps']} (+{r['rejected']} rejected), "
              f"cpu {r['cpu_s']:.1f} s, lag error at the end {r['lag']:.3g}")
        print(f"  closed-port rate Q/(c_sys V_sys) = {r['closed_rate_kPa_s']:.4g} kPa/s")
        print("t[s] P_inj[kPa] V_in[uL] phi_dS[uL] V_w_stored[uL] broken broken_eps>0 V_w_out[uL] "
              "eps_broken_min eps_broken_mean eps_ring0_min eps_ring0_max")
        for w in r["rows"]:
            print(" ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in w.values()))
    if out:
        Path(out).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main(sys.argv[1:])
