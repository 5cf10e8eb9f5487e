"""The pre-run plausibility check: a case far outside the granular-pack experiments, and why.

:func:`plausibility` compares a :class:`~photoporo.parameters.Parameters` with the envelope of
the paper's experiments (Meng, Li & Juanes: Q = 5 to 220 mL/min, eta_o = 30, 100, 300 kcSt, the
pack and cell of Table 1), widened by generous margins, and returns one line per problem. A
dimensional parameter outside its range gets the unit the user most likely meant ("K = 200 Pa
...; did you mean 200 kPa?"); the dimensionless groups (q~, the poroelastic time against the
time to fill the pore volume, the drained injection pressure against K, the expected strain at
the port) get one line together. Nothing here stops a run: the CLI prints the lines before it
starts and :func:`photoporo.simulate` issues them as :class:`PlausibilityWarning`.

The ranges and why (docs/reproduction.md, "Plausibility check", repeats them):

- Each dimensional parameter: the experiments' value(s) widened by a factor of 100 each way
  (the calibration experiment's 2 mL/min and 5 cSt oil are inside), except where the physics
  of granular packs gives a wider natural range: moduli up to 100 GPa (dense glass-bead or sand
  packs), permeability 1e-14 to 1e-6 m^2 (silt to gravel), system compressibility up to 1e-5 1/Pa
  (a system full of air at 1 atm).
- The groups: the envelope over the experiments' grid of Q and eta_o (Table 1 otherwise),
  widened by a factor of 100 each way; the expected strain at the port is flagged above 1,
  since it is a lower bound (below).
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

from .parameters import ML_PER_MIN, USUAL_UNITS, Parameters
from .units import registry

MARGIN = 100.0
"""Factor by which every range of the paper's experiments is widened each way."""


class PlausibilityWarning(UserWarning):
    """A case far outside any granular-pack experiment (most likely a unit mistake)."""


@dataclass(frozen=True)
class Range:
    """The plausible range of one parameter, with the units a mistake most likely came from."""

    lo: float  # [SI]
    hi: float  # [SI]
    si: str  # the field's SI unit
    show: str  # the unit the experiments are usually quoted in
    meant: tuple[str, ...]  # units a bare number was likely meant in
    paper: float  # Table 1's value [SI]


_PA = ("kPa", "MPa", "GPa")
RANGES: dict[str, Range] = {
    # Q: experiments 5-220 mL/min (calibration 2 mL/min)
    "Q": Range(5 * ML_PER_MIN / MARGIN, 220 * ML_PER_MIN * MARGIN, "m^3/s", USUAL_UNITS["Q"],
               ("mL/min", "mL/s", "uL/min", "mL/h", "L/min"), 100 * ML_PER_MIN),
    # viscosities: water 1 mPa s to the 300 kcSt oil (291.3 Pa s); calibration oil 5 cSt
    "eta_o": Range(1e-3 / MARGIN, 291.3 * MARGIN, "Pa s", "Pa s", ("mPa s",), 291.3),
    "eta_w": Range(1e-3 / MARGIN, 291.3 * MARGIN, "Pa s", "Pa s", ("mPa s",), 1e-3),
    # k0: 1e-10 m^2 in the paper; granular packs from silt to gravel
    "k0": Range(1e-14, 1e-6, "m^2", "m^2", ("darcy", "um^2", "mm^2", "cm^2"), 1e-10),
    # moduli: the paper's soft pack (K = 200 kPa, M = 1.49 MPa) to dense glass or sand packs
    "K": Range(200e3 / MARGIN, 100e9, "Pa", USUAL_UNITS["K"], _PA, 200e3),
    "M": Range(1.49e6 / MARGIN, 100e9, "Pa", USUAL_UNITS["M"], _PA, 1.49e6),
    # the cell: port 4 mm, radius 53 mm, gap 1.92 mm
    "r0": Range(4e-3 / MARGIN, 4e-3 * MARGIN, "m", USUAL_UNITS["r0"], ("mm", "cm"), 4e-3),
    "R": Range(5.3e-2 / MARGIN, 5.3e-2 * MARGIN, "m", USUAL_UNITS["R"], ("mm", "cm"), 5.3e-2),
    "h": Range(1.92e-3 / MARGIN, 1.92e-3 * MARGIN, "m", USUAL_UNITS["h"], ("mm", "um", "cm"),
               1.92e-3),
    # the injection system: 30 mL, 6e-8 1/Pa (up to a system full of air at 1 atm)
    "V_sys": Range(30e-6 / MARGIN, 30e-6 * MARGIN, "m^3", USUAL_UNITS["V_sys"],
                   ("mL", "uL", "L", "cm^3"), 30e-6),
    "c_sys": Range(0.0, 1e-5, "1/Pa", "1/Pa", ("1/kPa", "1/MPa", "1/GPa"), 6e-8),
}


def _convert(value: float, unit: str, to: str) -> float:
    return float(registry().Quantity(value, unit).to(to).magnitude)


def _fmt(x: float) -> str:
    return f"{x:.4g}"


def _range_text(r: Range) -> str:
    return f"{_fmt(_convert(r.lo, r.si, r.show))} to {_fmt(_convert(r.hi, r.si, r.show))} {r.show}"


def _parameter_message(name: str, value: float) -> str | None:
    r = RANGES[name]
    if r.lo <= value <= r.hi:
        return None
    where = "above" if value > r.hi else "below"
    shown = _convert(value, r.si, r.show)
    head = f"{name} = {_fmt(value)} {r.si} is"
    if r.show != r.si:
        head += f" {_fmt(shown)} {r.show},"
    msg = (f"{head} far {where} any granular-pack experiment ({_range_text(r)}; the paper: "
           f"{_fmt(_convert(r.paper, r.si, r.show))} {r.show})")
    # the unit the bare number was most likely meant in: inside the range, closest to the paper
    best = None
    for unit in r.meant:
        si = _convert(value, unit, r.si)
        if r.lo <= si <= r.hi and si > 0:
            dist = abs(math.log(si / r.paper))
            if best is None or dist < best[0]:
                best = (dist, unit, si)
    if best is not None:
        _, unit, si = best
        return msg + f"; did you mean {_fmt(value)} {unit} = {_fmt(si)} {r.si}?"
    return msg + "."


# ---- dimensionless groups ----------------------------------------------------------------
def drained_injection_pressure(params) -> float:
    """Steady injection pressure of water through a water-filled pack [Pa].

    .. math:: P_d = \\frac{\\eta_w Q}{2 \\pi k_0 h} \\ln\\frac{R}{r_0}

    A lower bound of the injection pressure: the paper case holds P_inj near 300 kPa, not
    P_d = 3.6 kPa, because the oil-filled pack responds undrained.
    """
    p = params
    return p.eta_w * p.Q / (2.0 * math.pi * p.k0 * p.h) * math.log(p.R / p.r0)


def expected_port_strain(params) -> float:
    """Hoop strain at the port for the drained pressure on a cavity, P_d / (2 G) [-].

    The Lame solution of a pressurised cavity (u = P r0 / (2 G)); a lower bound, like
    :func:`drained_injection_pressure` (the paper case reaches strains of 0.7-0.8).
    """
    return drained_injection_pressure(params) / (2.0 * params.G)


def fill_time(params) -> float:
    """Time to pump one initial pore volume, pi (R^2 - r0^2) h phi / Q [s]."""
    return params.pore_volume / params.Q


def groups(params) -> dict[str, float]:
    """The dimensionless groups the check uses, by name."""
    return {
        "q~": params.q_tilde,
        "T_pe / t_fill": params.T_pe / fill_time(params),
        "P_d / K": drained_injection_pressure(params) / params.K,
        "expected strain at the port": expected_port_strain(params),
    }


def experiment_envelope() -> dict[str, tuple[float, float]]:
    """(min, max) of each group over the paper's experiments: Q 5-220 mL/min x three oils."""
    return dict(_experiment_envelope())


@functools.cache
def _experiment_envelope() -> tuple[tuple[str, tuple[float, float]], ...]:
    """The envelope, computed once a process (it builds six Parameters: 3 ms a sweep case)."""
    values: dict[str, list[float]] = {}
    for eta_o in (29.13, 97.1, 291.3):
        for q_ml in (5.0, 220.0):
            for k, v in groups(Parameters.paper(Q=q_ml * ML_PER_MIN, eta_o=eta_o)).items():
                values.setdefault(k, []).append(v)
    return tuple((k, (min(v), max(v))) for k, v in values.items())


def _group_message(params) -> str | None:
    env = experiment_envelope()
    bad = []
    for name, value in groups(params).items():
        lo, hi = env[name]
        if name == "expected strain at the port":
            if value > 1.0:
                bad.append(f"{name} >= {_fmt(value)} (a lower bound; the linear model needs "
                           "strains well below 1)")
        elif not lo / MARGIN <= value <= hi * MARGIN:
            bad.append(f"{name} = {_fmt(value)} (experiments {_fmt(lo)} to {_fmt(hi)})")
    if not bad:
        return None
    return ("the case is far outside the paper's experiments in its dimensionless groups: "
            + "; ".join(bad) + ". Check the units of the parameters.")


def plausibility(params) -> list[str]:
    """One line per implausible parameter or group of ``params`` (empty: plausible).

    Args:
        params: a :class:`~photoporo.parameters.Parameters`.

    Returns:
        Messages such as ``"K = 200 Pa is 0.2 kPa, far below any granular-pack experiment
        (2 to 1e+08 kPa; the paper: 200 kPa); did you mean 200 kPa = 2e+05 Pa?"``.
    """
    out = [m for m in (_parameter_message(n, getattr(params, n)) for n in RANGES) if m]
    g = _group_message(params)
    if g:
        out.append(g)
    return out


def warn_if_implausible(params, *, stacklevel: int = 3) -> list[str]:
    """Issue each :func:`plausibility` message as a :class:`PlausibilityWarning`."""
    messages = plausibility(params)
    for m in messages:
        warnings.warn(m, PlausibilityWarning, stacklevel=stacklevel)
    return messages
