"""Physical parameters and numerical settings of a simulation, in SI units.

Symbols follow the paper (Meng, Li & Juanes, "Crossover from viscous fingering to fracturing in
cohesive wet granular media: a photoporomechanics study", Table 1):

``Q``      water injection flow rate [m^3/s]
``eta_w``  injected water viscosity [Pa s]
``eta_o``  defending (silicone) oil viscosity [Pa s]
``k0``     intrinsic permeability of the pack [m^2]
``K``      drained bulk modulus of the pack [Pa]
``M``      Biot modulus of the pack [Pa]
``nu``     drained Poisson ratio of the pack [-]
``b``      Biot coefficient of the pack [-]
``phi``    porosity of the pack [-]
``r0``     injection port radius [m]
``R``      Hele-Shaw cell radius [m]
``h``      Hele-Shaw cell gap (height) [m]
``c_sys``  injection-system compressibility [1/Pa]
``V_sys``  injection-system volume [m^3]
``S_wc``   critical water saturation (water immobile below it) [-]
``S_ro``   residual oil saturation [-]
``a_w``    Corey exponent of water [-]
``a_o``    Corey exponent of oil [-]

Every field takes a bare number in its SI unit, or a quantity with a unit (a string such as
``"100 mL/min"`` or a pint Quantity), converted once to SI on construction
(:mod:`photoporo.units`; the unit in each field's metadata declares its dimension). Both
dataclasses then validate every field and raise :class:`ValueError` with one sentence naming
the field, its value and the valid range. Reading and writing case files is
:mod:`photoporo.io.casefile`; the pre-run plausibility check is
:mod:`photoporo.checks.plausibility`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from photoporo.checks.validation import check_choice as _check_choice
from photoporo.checks.validation import check_mechanics as _check_mechanics
from photoporo.checks.validation import (
    check_positive as check_positive,  # experiment/ imports it from here
)
from photoporo.checks.validation import check_range as _check_range
from photoporo.checks.validation import check_run_size as _check_run_size
from photoporo.checks.validation import output_times as _output_times

from .dataclass_fields import _document_fields, _unit, from_mapping
from .units import (
    convert_fields,
)

ML_PER_MIN = 1e-6 / 60.0  # [m^3/s] in one mL/min

#: the unit each dimensional parameter is usually quoted in, where it is not its SI unit
#: (case-file templates show it beside the SI value; the plausibility check names it)
USUAL_UNITS: dict[str, str] = {"Q": "mL/min", "K": "kPa", "M": "kPa", "r0": "mm", "R": "mm",
                               "h": "mm", "V_sys": "mL"}

# Choices where the paper is ambiguous (see docs/reproduction.md).
INJECTION_MOBILITIES = ("water", "cell")
COUPLINGS = ("implicit", "sequential")
PLANE_COUPLINGS = ("sequential", "implicit", "hybrid")  # the plane model's (docs/plane_model.md)
WATER_STORAGE_FORMS = ("conservative", "paper")
ENGINES = ("numba", "numpy")
GEOMETRIES = ("radial", "plane")  # plane: the two-dimensional model (docs/plane_model.md)
FRACTURE_MODELS = ("off", "phase-field")
DAMAGE_SPLITS = ("spectral", "volumetric-deviatoric")  # photoporo.plane.split


def _field_doc(default: Any, unit: str, doc: str) -> Any:
    return field(default=default, metadata={"unit": unit, "doc": doc})


@dataclass(frozen=True, kw_only=True)
class Parameters:
    """Physical parameters of the radial two-phase poroelastic injection model, SI units.

    Defaults are the paper's Table 1 (the fracturing case, Q = 100 mL/min, 300 kcSt oil).
    Each field takes a bare number in its SI unit (listed below) or a quantity with a unit,
    ``Parameters.paper(Q="50 mL/min", K="200 kPa")``, stored as an SI float.
    ``S_wi`` (initial water saturation) is not in the paper, which starts from S_w = 0; setting
    it to 1 gives single-phase water flow, used by the verification tests.
    """

    Q: float = _field_doc(100.0 * ML_PER_MIN, "m^3/s", "water injection flow rate")
    eta_w: float = _field_doc(1.0e-3, "Pa s", "injected water viscosity")
    eta_o: float = _field_doc(291.3, "Pa s", "defending oil viscosity")
    k0: float = _field_doc(1.0e-10, "m^2", "intrinsic permeability of the pack")
    K: float = _field_doc(200.0e3, "Pa", "drained bulk modulus of the pack")
    M: float = _field_doc(1.49e6, "Pa", "Biot modulus of the pack")
    nu: float = _field_doc(0.4, "1", "drained Poisson ratio of the pack")
    b: float = _field_doc(0.88, "1", "Biot coefficient of the pack")
    phi: float = _field_doc(0.4, "1", "porosity of the pack")
    r0: float = _field_doc(4.0e-3, "m", "injection port radius")
    R: float = _field_doc(5.3e-2, "m", "Hele-Shaw cell radius")
    h: float = _field_doc(1.92e-3, "m", "Hele-Shaw cell gap")
    c_sys: float = _field_doc(6.0e-8, "1/Pa", "injection-system compressibility")
    V_sys: float = _field_doc(30.0e-6, "m^3", "injection-system volume")
    S_wc: float = _field_doc(0.2, "1", "critical water saturation")
    S_ro: float = _field_doc(0.2, "1", "residual oil saturation")
    a_w: float = _field_doc(2.0, "1", "Corey exponent of water")
    a_o: float = _field_doc(5.0, "1", "Corey exponent of oil")
    S_wi: float = _field_doc(0.0, "1", "initial water saturation of the pack")
    # the two-dimensional model only (geometry = "plane"; docs/plane_model.md)
    k0_heterogeneity: float = _field_doc(
        0.0, "1", "relative standard deviation of the random k0 field (plane model; 0: uniform)")
    heterogeneity_seed: int = _field_doc(0, "1", "seed of the random k0 field (plane model)")
    heterogeneity_length: float = _field_doc(
        2.0e-3, "m", "correlation length of the random k0 field (plane model; grain size d)")
    dispersion_length: float = _field_doc(
        2.0e-3, "m", "dispersivity regularising the fingers (plane model; grain size d)")
    fracture: str = _field_doc("off", "", "'off' or 'phase-field' (plane model)")
    damage_split: str = _field_doc(
        "spectral", "", "split of the damaged stiffness, degraded in tension only: 'spectral' "
        "(Miehe 2010, principal strains) or 'volumetric-deviatoric' (Amor 2009; plane model)")
    sigma_c: float = _field_doc(
        300.0e3, "Pa", "tensile strength of the pack (plane model; sigma_c_from_polymer)")
    fracture_energy: float | None = _field_doc(
        None, "J/m^2", "fracture energy G_f of the cohesive law (plane model; None: "
        "pi damage_length sigma_c^2 / E, the ductile end of the valid range)")
    damage_length: float = _field_doc(
        2.0e-3, "m", "phase-field regularisation length ell (plane model)")
    damaged_permeability_ratio: float = _field_doc(
        100.0, "1", "k / k0 of fully damaged pack (plane model)")

    def __post_init__(self) -> None:
        convert_fields(self)
        self._check_plane()
        for name in ("Q", "eta_w", "eta_o", "k0", "K", "M", "r0", "R", "h"):
            _check_range(name, getattr(self, name), 0.0, None, unit=_unit(type(self), name))
        for name in ("a_w", "a_o"):  # below 1, dk_r/dS is infinite at the residual saturation
            _check_range(name, getattr(self, name), 1.0, None, lo_open=False)
        for name in ("c_sys", "V_sys"):
            _check_range(name, getattr(self, name), 0.0, None, lo_open=False,
                         unit=_unit(type(self), name))
        _check_range("nu", self.nu, -1.0, 0.5)
        _check_range("phi", self.phi, 0.0, 1.0)
        _check_range("b", self.b, 0.0, 1.0, lo_open=False, hi_open=False)
        _check_range("S_wc", self.S_wc, 0.0, 1.0, lo_open=False)
        _check_range("S_ro", self.S_ro, 0.0, 1.0, lo_open=False)
        _check_range("S_wi", self.S_wi, 0.0, 1.0, lo_open=False, hi_open=False)
        if self.S_wc + self.S_ro >= 1.0:
            msg = (f"S_wc + S_ro = {self.S_wc + self.S_ro:g} is out of range; "
                   "valid range is [0, 1) (S_wc + S_ro < 1).")
            raise ValueError(msg)
        if self.r0 >= self.R:
            msg = (f"r0 = {self.r0:g} m is out of range; valid range is (0, R) = (0, {self.R:g}) m "
                   "(the port must be inside the cell).")
            raise ValueError(msg)

    def _check_plane(self) -> None:
        _check_range("k0_heterogeneity", self.k0_heterogeneity, 0.0, 2.0, lo_open=False)
        v = self.heterogeneity_seed
        if isinstance(v, bool) or not isinstance(v, int | np.integer) or not 0 <= v < 2**32:
            msg = (f"heterogeneity_seed = {v!r} is out of range; "
                   "valid range is integers in [0, 2^32).")
            raise ValueError(msg)
        for name in ("heterogeneity_length", "sigma_c", "damage_length"):
            _check_range(name, getattr(self, name), 0.0, None, unit=_unit(type(self), name))
        if self.fracture_energy is not None:
            _check_range("fracture_energy", self.fracture_energy, 0.0, None, unit="J/m^2")
            G_min = 0.5 * math.pi * self.damage_length * self.sigma_c**2 / self.young_modulus
            if self.fracture == "phase-field" and self.fracture_energy < G_min:
                msg = (f"fracture_energy = {self.fracture_energy:g} J/m^2 is out of range; valid "
                       f"range is >= pi damage_length sigma_c^2 / (2 E) = {G_min:.4g} J/m^2 "
                       "(below it the cohesive law snaps back at this damage_length).")
                raise ValueError(msg)
        _check_range("dispersion_length", self.dispersion_length, 0.0, None, lo_open=False,
                     unit="m")
        _check_range("damaged_permeability_ratio", self.damaged_permeability_ratio, 1.0, 1e12,
                     lo_open=False)
        _check_choice("fracture", self.fracture, FRACTURE_MODELS)
        _check_choice("damage_split", self.damage_split, DAMAGE_SPLITS)

    # ---- presets -------------------------------------------------------------------------
    @classmethod
    def paper(cls, **changes: Any) -> Parameters:
        """The paper's Table 1: Q = 100 mL/min, eta_o = 291.3 Pa s (300 kcSt), C = 1.2 %.

        ``changes`` are bare SI numbers or quantities with units, e.g.
        ``Parameters.paper(Q="50 mL/min")``; misspelt names get a did-you-mean.
        """
        return from_mapping(cls, changes)

    # ---- derived quantities --------------------------------------------------------------
    @property
    def lam(self) -> float:
        """Drained Lame constant lambda = 3 K nu / (1 + nu) [Pa]."""
        return 3.0 * self.K * self.nu / (1.0 + self.nu)

    @property
    def G(self) -> float:
        """Drained shear modulus G = 3 K (1 - 2 nu) / (2 (1 + nu)) [Pa]."""
        return 1.5 * self.K * (1.0 - 2.0 * self.nu) / (1.0 + self.nu)

    @property
    def young_modulus(self) -> float:
        """Drained Young modulus E = 9 K G / (3 K + G) [Pa]."""
        return 9.0 * self.K * self.G / (3.0 * self.K + self.G)

    @property
    def fracture_energy_value(self) -> float:
        """G_f [J/m^2]: ``fracture_energy``, or pi damage_length sigma_c^2 / E if None."""
        if self.fracture_energy is not None:
            return self.fracture_energy
        return math.pi * self.damage_length * self.sigma_c**2 / self.young_modulus

    @property
    def oedometric_modulus(self) -> float:
        """Plane-strain P-wave (oedometric) modulus lambda + 2 G [Pa]."""
        return self.lam + 2.0 * self.G

    @property
    def K_u(self) -> float:
        """Undrained bulk modulus K + b^2 M [Pa] (Table 1 gives 1.35 MPa)."""
        return self.K + self.b**2 * self.M

    @property
    def T_pe(self) -> float:
        """Poroelastic time scale eta_o R^2 / (k0 M) [s]."""
        return self.eta_o * self.R**2 / (self.k0 * self.M)

    @property
    def q_tilde(self) -> float:
        """Dimensionless flow rate eta_o Q / (2 pi k0 M R) [-] (the paper's q~ and Q~)."""
        return self.eta_o * self.Q / (2.0 * math.pi * self.k0 * self.M * self.R)

    @property
    def pore_volume(self) -> float:
        """Initial pore volume of the pack pi (R^2 - r0^2) h phi [m^3]."""
        return math.pi * (self.R**2 - self.r0**2) * self.h * self.phi

    @property
    def mobility_ratio(self) -> float:
        """End-point viscosity ratio eta_o / eta_w [-]."""
        return self.eta_o / self.eta_w

    # ---- I/O -----------------------------------------------------------------------------
    def to_dict(self) -> dict[str, float]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def replace(self, **changes: Any) -> Parameters:
        return from_mapping(type(self), {**self.to_dict(), **changes})


DT_MAX_FRACTION = 1.0 / 80.0
"""Default largest time step as a fraction of the injection time V_pore / Q [-]
(:meth:`Numerics.resolved`). Checked in tests/sweeps/test_sweep_dt_max.py: the Fig. 9b hoop
stress, its fit and the breakthrough time move by less than 0.2 % against a small fixed
step limit."""


@dataclass(frozen=True, kw_only=True)
class Numerics:
    """Numerical settings of :func:`photoporo.simulate`.

    Times are in seconds (or quantities with a unit: ``t_end="2 min"``). ``output_times``
    defaults to every ``output_interval`` from 0 to ``t_end``; the time loop lands exactly on
    each of them.
    """

    cells: int = _field_doc(200, "1", "number of finite-volume cells on [r0, R]")
    t_end: float = _field_doc(6.0, "s", "end time of the run")
    output_interval: float = _field_doc(0.05, "s", "spacing of the default output times")
    output_times: tuple[float, ...] | None = _field_doc(None, "s", "explicit output times")
    dt_initial: float = _field_doc(1.0e-4, "s", "first time step")
    dt_min: float = _field_doc(1.0e-10, "s", "smallest time step before giving up")
    dt_max: float | None = _field_doc(
        None, "s", "largest time step (None: DT_MAX_FRACTION of the injection time V_pore / Q)")
    dt_growth: float = _field_doc(1.5, "1", "largest growth factor of the step between steps")
    dS_max: float = _field_doc(
        0.03, "1", "target largest saturation change per step (0.03: breakthrough and peak "
        "P_inj within 1 % of the time-converged answer on the paper case)")
    dP_rel_max: float = _field_doc(0.05, "1", "target largest relative change of P_inj per step")
    coupling: str = _field_doc(
        "implicit", "", "'implicit' (one Newton solve of all unknowns per step) or "
        "'sequential' (the paper's split: flow-mechanics, then transport)")
    coupling_tol: float = _field_doc(
        0.01, "1", "target splitting error per step (saturation-equivalent, and relative P_inj)")
    max_coupling_iterations: int = _field_doc(
        1, "1", "flow-transport passes per step (1 = a single split pass, as in the paper)")
    newton_tol: float = _field_doc(1.0e-12, "1", "Newton tolerance (saturation-scaled residual)")
    max_newton_iterations: int = _field_doc(
        40, "1", "Newton iterations per step (coupled or transport solve)")
    injection_mobility: str = _field_doc(
        "water", "", "mobility across the injection face: 'water' (injected fluid) or 'cell'")
    mechanics: str = _field_doc(
        "linear", "", "'linear' (the paper's small-strain model) or 'finite-strain' "
        "(neo-Hookean skeleton, conservative transport; docs/finite_strain.md)")
    permeability: str = _field_doc(
        "constant", "", "'constant' (k0) or 'kozeny-carman' k(n) (finite-strain only)")
    grid_grading: float | None = _field_doc(
        None, "1", "middle over end cell width of the radial grid, graded toward the port and "
        "the wall (finite strain only; None or 1: uniform; docs/finite_strain.md)")
    skeleton: str = _field_doc(
        "ehlers-eipper", "", "skeleton law of the finite-strain model: 'ehlers-eipper' "
        "(neo-Hookean with a compaction point) or 'neo-hookean' (docs/finite_strain.md)")
    water_storage: str = _field_doc(
        "paper", "", "water storage term: 'paper' (eq. 19 as printed) or 'conservative'")
    strain_warning: float = _field_doc(0.1, "1", "strain magnitude above which to warn")
    # time loop engine and run guards (photoporo.model.time_loop)
    engine: str = _field_doc(
        "numba", "", "'numba' (compiled implicit step loop) or 'numpy' (the reference)")
    max_steps: int = _field_doc(
        1_000_000, "1", "step budget (accepted + rejected); also sets the crawl floor "
        "(t_end - t) / max_steps for the mean step")
    max_wall_s: float | None = _field_doc(None, "s", "give up after this wall time")
    strain_limit: float = _field_doc(
        5.0, "1", "stop when a strain magnitude exceeds this (the model left its range)")
    pore_volume_limit: float = _field_doc(
        -2.0, "1", "stop when the Biot pore volume phi + b eps_kk + p/M falls below this")
    geometry: str = _field_doc(
        "radial", "", "'radial' (the paper's axisymmetric model) or 'plane' (two-dimensional, "
        "docs/plane_model.md)")
    cells_theta: int = _field_doc(128, "1", "angular cells of the plane model (geometry='plane')")
    plane_coupling: str = _field_doc(
        "sequential", "", "coupling of the plane model: 'sequential' (the paper's split, as the "
        "radial 'sequential'), 'implicit' (one Newton solve of p, u, P_inj, S_w per step) or "
        "'hybrid' (the split until breakthrough, the implicit after it)")

    def __post_init__(self) -> None:
        convert_fields(self)
        _check_choice("geometry", self.geometry, GEOMETRIES)
        _check_choice("plane_coupling", self.plane_coupling, PLANE_COUPLINGS)
        v = self.cells_theta
        if isinstance(v, bool) or not isinstance(v, int | np.integer) or not 4 <= v <= 100_000:
            msg = f"cells_theta = {v!r} is out of range; valid range is integers in [4, 10^5]."
            raise ValueError(msg)
        if isinstance(self.cells, bool) or not isinstance(self.cells, int | np.integer):
            msg = f"cells = {self.cells!r} is not an integer; valid range is [4, 10^6]."
            raise ValueError(msg)
        if not 4 <= self.cells <= 1_000_000:
            msg = f"cells = {self.cells} is out of range; valid range is [4, 10^6]."
            raise ValueError(msg)
        for name in ("t_end", "output_interval", "dt_initial", "dt_min", "dt_max", "coupling_tol",
                     "newton_tol", "strain_warning"):
            if name == "dt_max" and self.dt_max is None:
                continue
            _check_range(name, getattr(self, name), 0.0, None, unit=_unit(type(self), name))
        _check_range("dt_growth", self.dt_growth, 1.0, 10.0, hi_open=False)
        _check_range("dS_max", self.dS_max, 0.0, 1.0, hi_open=False)
        _check_range("dP_rel_max", self.dP_rel_max, 0.0, None)
        dt_hi = math.inf if self.dt_max is None else self.dt_max
        if self.dt_min > self.dt_initial or self.dt_initial > dt_hi:
            msg = (f"dt_initial = {self.dt_initial:g} s is out of range; valid range is "
                   f"[dt_min, dt_max] = [{self.dt_min:g}, {dt_hi:g}] s.")
            raise ValueError(msg)
        for name in ("max_coupling_iterations", "max_newton_iterations"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or not 1 <= v <= 1000:
                msg = f"{name} = {v!r} is out of range; valid range is integers in [1, 1000]."
                raise ValueError(msg)
        _check_choice("injection_mobility", self.injection_mobility, INJECTION_MOBILITIES)
        _check_choice("coupling", self.coupling, COUPLINGS)
        _check_choice("water_storage", self.water_storage, WATER_STORAGE_FORMS)
        _check_mechanics(self)
        self._check_guards()
        if self.output_times is not None:
            times = _output_times(self.output_times)
            for t in times:
                _check_range("output_times", t, 0.0, self.t_end, lo_open=False, hi_open=False,
                             unit="s")
            object.__setattr__(self, "output_times", tuple(sorted(set(times))))
        _check_run_size(self)

    def resolved(self, params: Parameters) -> Numerics:
        """These settings with the defaults that depend on the case filled in.

        ``dt_max = None`` becomes :data:`DT_MAX_FRACTION` x V_pore / Q, the time to inject that
        fraction of the pack's pore volume (0.0505 s on Table 1, 1.0 s at 5 mL/min; never less
        than ``dt_min``): the step limit scales with the case's own injection time rather than
        being a fixed time. ``dt_initial`` is then lowered to it if it is larger.
        """
        if self.dt_max is not None:
            return self
        dt_max = max(DT_MAX_FRACTION * params.pore_volume / params.Q, self.dt_min)
        return dataclasses.replace(self, dt_max=dt_max, dt_initial=min(self.dt_initial, dt_max))

    def _check_guards(self) -> None:
        if self.t_end < self.dt_min:  # a run that could not take a single step
            msg = (f"t_end = {self.t_end:g} s is out of range; valid range is [dt_min, inf) = "
                   f"[{self.dt_min:g}, inf) s.")
            raise ValueError(msg)
        _check_choice("engine", self.engine, ENGINES)
        v = self.max_steps
        if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 1:
            msg = f"max_steps = {v!r} is out of range; valid range is integers >= 1."
            raise ValueError(msg)
        if self.max_wall_s is not None:
            _check_range("max_wall_s", self.max_wall_s, 0.0, None, unit="s")
        _check_range("strain_limit", self.strain_limit, 0.0, None)
        _check_range("pore_volume_limit", self.pore_volume_limit, None, 0.0)

    def times(self) -> np.ndarray:
        """The output times [s], sorted, always including 0 and t_end."""
        if self.output_times is not None:
            t = np.array(self.output_times, dtype=float)
        else:
            n = max(1, int(round(self.t_end / self.output_interval)))
            t = np.arange(n + 1) * self.output_interval
            t = t[t < self.t_end * (1 - 1e-12)]
        t = np.union1d(np.union1d(t, [0.0]), [self.t_end])
        # merge times closer than a femtosecond-relative tolerance
        keep = np.concatenate([[True], np.diff(t) > 1e-12 * max(1.0, self.t_end)])
        return t[keep]

    def to_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def replace(self, **changes: Any) -> Numerics:
        return from_mapping(type(self), {**self.to_dict(), **changes})


_document_fields(Parameters)
_document_fields(Numerics)
