"""The phase diagram of fluid invasion patterns: groups, fitted laws, crossover, classification.

Implements the paper's section "Phase Diagram of Fluid Invasion Patterns in Cohesive Granular
Media" (Figs. 9 and 10). Symbols:

``q~``         dimensionless flow rate eta_o Q / (2 pi k0 M R) [-]
``sigma~'_t``  dimensionless maximum hoop effective stress at the port sigma'_t,max / K [-]
``sigma~'_c``  dimensionless tensile strength P_inj^frac / K [-]
``C``          polymer content, mass of added polyurethane over mass of particles, as a
               *fraction* (0.012 for 1.2 %) -- the paper's laws use the fraction: with C in
               percent, 28.23 C + 0.37 would exceed the hoop stress of every experiment.

Modules (numerical only; the figures are in :mod:`photoporo.phase.plots`, not imported here):

- :mod:`~photoporo.phase.laws`: the paper's coefficients, constants and unit conversions;
- :mod:`~photoporo.phase.groups`: q~, sigma~, Ca*;
- :mod:`~photoporo.phase.fits`: power-law and linear fits with intervals, the collapse test;
- :mod:`~photoporo.phase.crossover`: q~*(C) and its band;
- :mod:`~photoporo.phase.traces`: pressure traces and the fracture onset;
- :mod:`~photoporo.phase.experiments`: experiment tables, classification, tensile strength;
- :mod:`~photoporo.phase.model_sweep`: the Fig. 9b sweep and its hoop-stress analysis.
"""

from photoporo.parameters import ML_PER_MIN
from photoporo.phase.crossover import (
    crossover,
    crossover_coefficients,
    crossover_interval,
    paper_crossover,
)
from photoporo.phase.experiments import (
    accuracy,
    classify,
    confusion_table,
    normalise_regime,
    read_experiments,
    standardise_experiments,
    tensile_strengths,
)
from photoporo.phase.fits import (
    CollapseTest,
    LinearFit,
    PowerLawFit,
    collapse_test,
    fit_linear,
    fit_power_law,
)
from photoporo.phase.groups import (
    capillary_number,
    capillary_number_of,
    q_tilde,
    sigma_tilde,
)
from photoporo.phase.laws import (
    EXPERIMENT_ETA_O,
    EXPERIMENT_OIL_KCST,
    EXPERIMENT_Q_RANGE_ML_MIN,
    PAPER_CROSSOVER_A,
    PAPER_CROSSOVER_B,
    PAPER_CROSSOVER_N,
    PAPER_LINEAR_ALPHA,
    PAPER_LINEAR_BETA,
    PAPER_POWER_A,
    PAPER_POWER_B,
    PARTICLE_DIAMETER,
    REGIMES,
    SILICONE_OIL_DENSITY,
    TYPICAL_INTERFACIAL_TENSION,
    kcst_to_pa_s,
)
from photoporo.phase.model_sweep import (
    HoopStressAnalysis,
    analyse_hoop_stress,
    model_cases,
)
from photoporo.phase.traces import (
    FractureOnset,
    detect_fracture_onset,
    read_pressure_trace,
    smooth_trace,
)

__all__ = [
    "CollapseTest",
    "EXPERIMENT_ETA_O",
    "EXPERIMENT_OIL_KCST",
    "EXPERIMENT_Q_RANGE_ML_MIN",
    "FractureOnset",
    "HoopStressAnalysis",
    "LinearFit",
    "ML_PER_MIN",
    "PAPER_CROSSOVER_A",
    "PAPER_CROSSOVER_B",
    "PAPER_CROSSOVER_N",
    "PAPER_LINEAR_ALPHA",
    "PAPER_LINEAR_BETA",
    "PAPER_POWER_A",
    "PAPER_POWER_B",
    "PARTICLE_DIAMETER",
    "PowerLawFit",
    "REGIMES",
    "SILICONE_OIL_DENSITY",
    "TYPICAL_INTERFACIAL_TENSION",
    "accuracy",
    "analyse_hoop_stress",
    "capillary_number",
    "capillary_number_of",
    "classify",
    "collapse_test",
    "confusion_table",
    "crossover",
    "crossover_coefficients",
    "crossover_interval",
    "detect_fracture_onset",
    "fit_linear",
    "fit_power_law",
    "kcst_to_pa_s",
    "model_cases",
    "normalise_regime",
    "paper_crossover",
    "q_tilde",
    "read_experiments",
    "read_pressure_trace",
    "sigma_tilde",
    "smooth_trace",
    "standardise_experiments",
    "tensile_strengths",
]
