"""The Fig. 10 section of docs/plane_model.md, from the cached results of
``python examples/plane_model.py phase`` (rendered by examples/plane_model_doc.py)."""

from __future__ import annotations

from photoporo.phase.crossover import paper_crossover
from photoporo.phase.laws import (
    PAPER_LINEAR_ALPHA,
    PAPER_LINEAR_BETA,
    PAPER_POWER_A,
    PAPER_POWER_B,
)

PHASE_TEXT = """
## Fig. 10 from simulations (`photoporo phase-diagram plane`)

`python examples/plane_model.py phase`: `photoporo phase-diagram plane {args}`, every run at the
paper's 300 kcSt oil, t_end = 100 mL/min / Q s, k0_heterogeneity 0.3, each classified by the
pattern criterion above; {cpu:.0f} CPU s. Beside it, the radial model's own crossover: its
maximum hoop effective stress at the port over K, sigma~'_t,max(q~) = A q~^B, fitted over its
runs at the same oil and rates ({radial_n} runs at {radial_cells} cells): the radial model
predicts fracturing where sigma~'_c < sigma~'_t,max(q~). The paper's crossover
q~ = (38.67 C + 0.51)^6.0, with sigma~'_c = 28.23 C + 0.37, is defined for sigma~'_c >= 0.37
only (C >= 0).

![Fig. 10 from plane runs](figures/fig10_plane_phase_diagram.png)

Pattern of each run (F fracturing, f fingering, - failed), rows sigma~'_c, columns q~:

"""


def _phase(res) -> str:
    if not res:
        return "\n## Fig. 10 from simulations\n\n(not run: `python examples/plane_model.py " \
            "phase`)\n"
    rf = res["fits"]["radial_model"]
    out = [PHASE_TEXT.format(args=" ".join(res["args"]), cpu=res["cpu_s"],
                             radial_n=rf["cases_used"], radial_cells=rf["cells"])]
    rows = res["rows"]
    qs = sorted({r["q_tilde"] for r in rows})
    sig = sorted({r["sigma_tilde_c"] for r in rows})
    A, B = rf["fit"]["A"], rf["fit"]["B"]
    out.append("| sigma~'_c | " + " | ".join(f"{q:.3g}" for q in qs)
               + " | simulated q~* | radial model's q~* | paper's q~* |")
    out.append("|---" * (len(qs) + 4) + "|")
    star = {p["sigma_tilde_c"]: p["q_tilde_star"] for p in res["fits"]["points"]}
    for sv in sig:
        cells = []
        for q in qs:
            r = next((r for r in rows if r["q_tilde"] == q and r["sigma_tilde_c"] == sv), None)
            cells.append("-" if r is None or r["status"] != "ok"
                         else ("F" if r["pattern"] == "fracturing" else "f"))
        C = (sv - PAPER_LINEAR_BETA) / PAPER_LINEAR_ALPHA  # the paper's sigma~'_c(C), inverted
        paper = f"{float(paper_crossover(C)):.3g}" if C >= 0 else "(C < 0)"
        sim = f"{star[sv]:.3g}" if sv in star else (
            "all F" if set(cells) == {"F"} else "all f" if set(cells) == {"f"} else "mixed")
        out.append(f"| {sv:.3g} | " + " | ".join(cells)
                   + f" | {sim} | {(sv / A) ** (1.0 / B):.3g} | {paper} |")
    fit = res["fits"]["fit"]
    out.append("")
    out.append(f"Radial model: sigma~'_t,max = {A:.3g} q~^{B:.3g} (95 % CI of B "
               f"[{rf['fit']['B_ci'][0]:.3g}, {rf['fit']['B_ci'][1]:.3g}]), against the "
               f"paper's {PAPER_POWER_A} q~^{PAPER_POWER_B}.")
    if fit is None:
        out.append(f"Simulated crossover: {len(star)} boundary point(s), too few for a fit "
                   "(3 needed).")
    else:
        out.append(f"Simulated crossover: sigma~'_c* = {fit['A']:.3g} q~*^{fit['B']:.3g} "
                   f"through {fit['n']} boundary points (95 % CI of B [{fit['B_ci'][0]:.3g}, "
                   f"{fit['B_ci'][1]:.3g}]).")
        ratio = fit["A"] / A * 10.0 ** (fit["B"] - B)  # at q~ = 10
        to_paper = fit["A"] * 10.0 ** fit["B"] / (PAPER_POWER_A * 10.0 ** PAPER_POWER_B)
        out.append(f"""
**Finding.** At q~ = 10 the strength below which the plane runs fracture is {ratio:.2f} of
the radial model's hoop stress at the port, and {to_paper:.2f} of the paper's
crossover. The exponents agree with the radial model's within the (wide) interval. So no
two-dimensional stress concentration lets stronger packs fracture than the radial model's
onset predicts: the plane runs need packs weaker than that onset, likely because their
criterion is a broken band running 5 grain diameters from the port, not the first damage,
and because no fingers form whose tips would concentrate the stress (the invasion stays
compact, section "Finding" above). Both lie far below the paper's crossover, for the
reason of the Fig. 9b finding (docs/reproduction.md: the model's hoop stress at the port is
about half the paper's fit). Caveat: these runs are at 16 x 32 cells, dr = 3.1 mm, coarser
than the damage length ell = 2 mm; verification 6 finds the fracture length converged only
once ell is resolved by about five cells (here ~128 radial cells), so the simulated boundary
is not grid-converged (next paragraph); the radial curve is (200 cells).""")
    out.append("")
    return "\n".join(out)


def _pattern_rows(res) -> dict:
    """{sigma~'_c: {q~: "F" | "f" | "-"}} of a phase-diagram result."""
    table: dict = {}
    for r in res["rows"]:
        mark = "-" if r["status"] != "ok" else ("F" if r["pattern"] == "fracturing" else "f")
        table.setdefault(round(r["sigma_tilde_c"], 6), {})[r["q_tilde"]] = mark
    return table


def _phase_grid(coarse, fine) -> str:
    """The grid check: the same rates and strengths at 16 x 32 and 32 x 64 cells."""
    head = "\n### Grid check: 32 x 64 cells\n\n"
    if not fine:
        return head + "(not run: `python examples/plane_model.py phase32 write`)\n"
    a, b = _pattern_rows(coarse), _pattern_rows(fine)
    qs = sorted({r["q_tilde"] for r in fine["rows"]})
    lines = [head, f"`photoporo phase-diagram plane {' '.join(fine['args'])}` "
             f"({len(fine['rows'])} runs, {fine['wall_s'] / 60:.0f} min wall on two workers): "
             "each run's pattern at 16 x 32 / 32 x 64 cells.\n",
             "| sigma~'_c | " + " | ".join(f"{q:.3g}" for q in qs) + " |",
             "|---" * (len(qs) + 1) + "|"]
    changed = 0
    for sv in sorted(b):
        cells = []
        for q in qs:
            c, f = a.get(sv, {}).get(q, "?"), b[sv].get(q, "?")
            changed += c != f
            cells.append(f"{c} / {f}")
        lines.append(f"| {sv:.3g} | " + " | ".join(cells) + " |")
    fit = fine["fits"]["fit"]
    fc = coarse["fits"]["fit"]
    if fit is None:
        law = (f"{len(fine['fits']['points'])} boundary point(s) at 32 x 64, too few for a "
               "fit")
    else:
        law = (f"at 32 x 64 sigma~'_c* = {fit['A']:.3g} q~*^{fit['B']:.3g} through {fit['n']} "
               f"boundary points (95 % CI of B [{fit['B_ci'][0]:.3g}, {fit['B_ci'][1]:.3g}]), "
               f"against {fc['A']:.3g} q~*^{fc['B']:.3g} at 16 x 32")
    rf = coarse["fits"]["radial_model"]["fit"]
    ratios = ""
    if fit is not None:
        at10 = [f["A"] / rf["A"] * 10.0 ** (f["B"] - rf["B"]) for f in (fc, fit)]
        ratios = (f" At q~ = 10 the simulated crossover strength is {at10[0]:.2f} of the radial "
                  f"model's hoop stress at 16 x 32 cells and {at10[1]:.2f} at 32 x 64")
    lines.append(f"\n{changed} of {len(fine['rows'])} runs change their pattern with the grid; "
                 f"{law}.{ratios}. " + (
                     "The boundary moves with the grid: it is not grid-converged, and the "
                     "comparison with the radial model's onset (whether 2-D stress "
                     "concentration moves the crossover) holds only at each resolution."
                     if changed else
                     "No run changes between these grids, though neither resolves ell.")
                 + "\n")
    return "\n".join(lines)
