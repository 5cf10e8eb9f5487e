"""docs/plane_model.md, section "The couplings": the README case by the split, by the
implicit coupling and by the hybrid (the split until breakthrough, the implicit after), at
the default step control, at a quarter of its targets and, for the implicit, at 2 and 4 times
them.

The runs are ``benchmarks/plane_coupling.py``'s :func:`run` (one core, CPU time), cached one
JSON line each in ``coupling_runs.jsonl`` of the work directory (a run already there is not
redone), and the implicit and hybrid runs to 6 s. ~80 CPU min.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: (coupling, factor of the step control's targets, damage iterations (None: the model's),
#: fracture)
RUNS = [("sequential", 1.0, None, "phase-field"), ("sequential", 0.25, None, "phase-field"),
        ("implicit", 1.0, None, "phase-field"), ("implicit", 0.25, None, "phase-field"),
        ("implicit", 1.0, 1, "phase-field"), ("implicit", 0.25, 1, "phase-field"),
        ("sequential", 1.0, None, "off"), ("sequential", 0.25, None, "off"),
        ("implicit", 1.0, None, "off"), ("implicit", 0.25, None, "off"),
        ("implicit", 2.0, None, "phase-field"), ("implicit", 4.0, None, "phase-field"),
        ("hybrid", 1.0, None, "phase-field")]
GRID, T_END = (32, 64), 1.5  # the README case's grid; past breakthrough


def _key(row) -> tuple:
    its = row.get("damage_iterations") if row["coupling"] != "sequential" else None
    if row.get("fracture", "phase-field") == "off":
        its = None  # no damage: the iterations do not apply
    return (row["coupling"], row["factor"], its, row.get("fracture", "phase-field"))


def section_coupling(work: Path) -> dict:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import plane_coupling

    from photoporo.plane.stepper import DAMAGE_ITERATIONS

    cache = work / "coupling_runs.jsonl"
    rows = [json.loads(x) for x in cache.read_text().splitlines()] if cache.exists() else []
    grid = f"{GRID[0]}x{GRID[1]}"
    out = []
    for coupling, factor, its, fracture in RUNS:
        want = (coupling, factor, None if coupling == "sequential" or fracture == "off"
                else (its or DAMAGE_ITERATIONS), fracture)
        row = next((r for r in rows if _key(r) == want and r["grid"] == grid
                    and r["t_end"] == T_END), None)
        if row is None:
            row = plane_coupling.run(coupling, factor, GRID[0], GRID[1], T_END, fracture, its)
            with open(cache, "a", encoding="utf-8") as f:
                f.write(json.dumps(row) + "\n")
        out.append(row)
    six = {}
    for coupling in ("implicit", "hybrid"):
        six[coupling] = next((r for r in rows if r["coupling"] == coupling and r["t_end"] == 6.0
                              and r["grid"] == grid and r["factor"] == 1.0), None)
        if six[coupling] is None:
            six[coupling] = plane_coupling.run(coupling, 1.0, GRID[0], GRID[1], 6.0)
            with open(cache, "a", encoding="utf-8") as f:
                f.write(json.dumps(six[coupling]) + "\n")
    return {"grid": grid, "t_end": T_END, "runs": out, "six_seconds": six}


def _bt(x) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.4f}"


INTRO = """
## The couplings (`plane_coupling`)

`plane_coupling = "sequential"` (the default) is the paper's split of the section "The model".
`"implicit"` solves P_inj, u, p and S_w of a step together by Newton
(`photoporo.plane.implicit`): the same discrete equations without the split's error. In the
axisymmetric limit they are the radial model's `coupling = "implicit"` on every ray, to
round-off (267 steps each, P_inj to 4e-14, S_w to 5e-13); off symmetry its time error is
first order with the split's Richardson limit, 5-7 times smaller than the split's at the same
step (tests/verification/test_plane_implicit.py). Its Jacobian is exact but for the dispersion
coefficients, taken at the start of the step; its first iterate is the state extrapolated
from the step before; its linear solves are inexact (to the Newton residual) with a reused
LU. With damage, each step iterates the staggered damage to a fixed point: the coupled solve,
the damage of its solution, the coupled solve again with that damage's stiffness and
permeability, until the damage changes by at most `coupling_tol` (at most 10 iterations; the
last change is the step's splitting error for the step control). `"hybrid"` takes the
split's steps until the breakthrough and the implicit's after it (`PlaneStepper.uses_implicit`):
the split is the cheaper while the crack grows, the implicit once the water reaches the
drained wall, where the split's error holds its steps at ~2 ms. Until the breakthrough it is
the split bit for bit; against the radial model's implicit solution its time error is first
order through the switch, as large as the split's at the same targets
(tests/verification/test_plane_hybrid.py).

Each run below is `python benchmarks/plane_coupling.py` (the README case, %s cells, to
%g s, one core, CPU time, two runs at a time on the machine's two cores; "step targets"
scales dS_max, dP_rel_max and coupling_tol together, x0.25 being the time-converged
reference). CPU times vary by 10-15 %% with what shares the machine: the split's x1 run took
170 and 192 s in two runs; the x1 runs of both couplings were made together, and the x0.25
implicit run before Newton was warm-started between damage iterations (same results).

"""


def _finding(res) -> str:
    runs = {_key(r): r for r in res["runs"]}
    g = lambda c, f, its, fr="phase-field": runs.get((c, f, its, fr))  # noqa: E731
    s1, s4 = g("sequential", 1.0, None), g("sequential", 0.25, None)
    i1, i4 = g("implicit", 1.0, 10), g("implicit", 0.25, 10)
    j1 = g("implicit", 1.0, 1)
    h1 = g("hybrid", 1.0, 10)
    o = {c: (g(c, 1.0, None, "off"), g(c, 0.25, None, "off")) for c in ("sequential", "implicit")}
    if None in (s1, s4, i1, j1, h1) or None in o["sequential"] + o["implicit"]:
        return ""
    I6, H6 = res["six_seconds"]["implicit"], res["six_seconds"]["hybrid"]
    ref = i4 or s4
    bt = ref["breakthrough_s"]
    rel = lambda r: 100.0 * (r["breakthrough_s"] / bt - 1.0)  # noqa: E731
    dP = {c: abs(a["P_inj_Pa"] - b["P_inj_Pa"]) / 1e3 for c, (a, b) in o.items()}
    return f"""
- **Without fracture** the implicit coupling takes {o['implicit'][0]['steps']} steps where the
  split takes {o['sequential'][0]['steps']}, at about the same cost ({o['implicit'][0]['cpu_s']:.0f}
  against {o['sequential'][0]['cpu_s']:.0f} CPU s), and its P_inj({res['t_end']:g} s) is
  {dP['implicit']:.2f} kPa from its x0.25 run where the split's is {dP['sequential']:.2f} kPa
  from its own: the same accuracy would cost the split about its x0.25 run
  ({o['sequential'][1]['cpu_s']:.0f} CPU s).
- **With fracture**, taking {"the implicit" if i4 else "the split"}'s x0.25 run (breakthrough
  {bt:.4f} s) as the reference: the split at its default targets breaks through
  {rel(s1):+.1f} % from it in {s1['cpu_s']:.0f} CPU s; the implicit coupling with its damage
  iterations {rel(i1):+.1f} % in {i1['cpu_s']:.0f} CPU s. With a single damage update a step
  (as the split does) the implicit's longer steps let the crack's growth lag: breakthrough
  {rel(j1):+.1f} % late, a fracture length of {j1['fracture_length_mm']:.2f} mm against
  {ref['fracture_length_mm']:.2f} mm. The staggered damage's time error, not the split of flow
  and transport, is what bounds an accurate fracturing run's steps: on the small fracturing
  case of the tests (12 x 16 cells, 0.15 s) the total damage at step targets x1, x1/4, x1/16
  is 11.07, 9.26, 7.15 with one update a step and 7.72, 6.84, 6.76 with the iterations
  (`test_staggered_iterations_make_the_damage_converge_in_time`, slow).
- So the implicit coupling is not the speed-up issue 18 §4 needs: it is a more accurate
  option (no split error, a converged damage staggering), at about the split's cost without
  fracture and {i1['cpu_s'] / s1['cpu_s']:.1f} times it to {res['t_end']:g} s with fracture on
  this case, where the split's short steps (held by its own error) also keep its damage lag
  small enough for the breakthrough. After breakthrough it is the cheaper one: to 6 s the
  implicit run took {I6['steps']} steps and {I6['cpu_s']:.0f} CPU s (breakthrough
  {I6['breakthrough_s']:.4f} s), the split 3351 steps and 552 CPU s (measured at the previous
  stop, `benchmarks/plane_step_limits.py`). docs/performance.md ("Fourth pass") has the
  costs.
- **The hybrid** pays only long after the breakthrough, where the implicit's steps are more
  than ~4 times the split's (an implicit step costs ~3 split steps):
  to {res['t_end']:g} s it took {h1['steps']} steps and {h1['cpu_s']:.0f} CPU s against the
  split's {s1['steps']} and {s1['cpu_s']:.0f}; to 6 s {H6['steps']} steps and
  {H6['cpu_s']:.0f} CPU s, {552 / H6['cpu_s']:.1f} times faster than the split, with the
  split's breakthrough ({H6['breakthrough_s']:.4f} s) and a P_inj(6 s) of
  {H6['P_inj_Pa'] / 1e3:.2f} kPa against the implicit's {I6['P_inj_Pa'] / 1e3:.2f} kPa.
""" + _looser(g, ref)


def _looser(g, ref) -> str:
    """The implicit coupling at looser step targets: not a cheap preview."""
    rows = [g("implicit", f, 10) for f in (1.0, 2.0, 4.0)]
    if None in rows:
        return ""
    bt = ref["breakthrough_s"]
    txt = []
    for f, r in zip((1, 2, 4), rows, strict=True):
        b = r["breakthrough_s"]
        when = (f"breakthrough {100.0 * (b / bt - 1.0):+.1f} %" if math.isfinite(b)
                else f"no breakthrough by {r['t_end']:g} s")
        txt.append(f"x{f}: {r['steps']} steps, {r['cpu_s']:.0f} CPU s, {when}, a "
                   f"{r['fracture_length_mm']:.1f} mm band")
    return f"""- **Looser targets are not a cheap preview.** The implicit coupling with the step
  targets times 1, 2 and 4 ({'; '.join(txt)}; the reference's band is
  {ref['fracture_length_mm']:.1f} mm).
  Longer steps cost more each (more Newton and damage iterations, more factorisations) and
  delay the crack's growth, which delays the breakthrough far more than the steps' first-order
  error of the flow would: the growing crack amplifies the time error.
"""


def render(res) -> str:
    if not res:
        return "\n## The couplings (`plane_coupling`)\n\n*(section `coupling` not run)*\n"
    return (INTRO % (res["grid"].replace("x", " x "), res["t_end"]) + _table(res)
            + _finding(res))


def _table(res) -> str:
    head = ("| coupling | damage iterations | step targets | steps (rejected) | CPU s | "
            f"breakthrough [s] | P_inj({res['t_end']:g} s) [kPa] | fracture length [mm] |")
    lines = ["**Fracturing** (the README case, sigma_c = 70 kPa):", "", head,
             "|---|---|---|---|---|---|---|---|"]
    off = ["**Without fracture** (the same case, `fracture = \"off\"`):", "", head,
           "|---|---|---|---|---|---|---|---|"]
    for r in res["runs"]:
        _, f, its, fracture = _key(r)
        row = (f"| {r['coupling']} | {its if its is not None else '-'} | x{f:g} | "
               f"{r['steps']} ({r['rejected']}) | {r['cpu_s']:.0f} | "
               f"{_bt(r['breakthrough_s'])} | {r['P_inj_Pa'] / 1e3:.2f} | "
               f"{r['fracture_length_mm']:.2f} |")
        (off if fracture == "off" else lines).append(row)
    return "\n".join(lines) + "\n\n" + "\n".join(off) + "\n"
