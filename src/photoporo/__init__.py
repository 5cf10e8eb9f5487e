"""photoporo: photoporomechanics of fluid injection into cohesive granular packs.

The public API: :class:`Parameters`, :class:`Numerics`, :func:`simulate`, the results helpers,
the closed-form solutions used for verification, parameter sweeps (:func:`sweep`) and the phase
diagram (fits, crossover, classification). The analysis of experiments (particle tracking,
strain, photoelasticity; needs the ``images`` extra) is the subpackage
:mod:`photoporo.experiment`.
"""

__version__ = "0.1.0"

from .constitutive import delta_sigma_eff, effective_stresses, relperm_oil, relperm_water
from .exact import pressurised_cylinder, steady_radial_displacement, steady_radial_pressure
from .grid import RadialGrid
from .model import ConvergenceError, ModelValidityError, ModelValidityWarning, simulate
from .parameters import ML_PER_MIN, Numerics, Parameters, load_toml, toml_template
from .phase import (
    capillary_number,
    classify,
    collapse_test,
    crossover,
    detect_fracture_onset,
    fit_linear,
    fit_power_law,
    q_tilde,
    read_pressure_trace,
)
from .results import read_run, summary, write_run
from .sweeps import sweep

__all__ = [
    "ML_PER_MIN",
    "ConvergenceError",
    "ModelValidityError",
    "ModelValidityWarning",
    "Numerics",
    "Parameters",
    "RadialGrid",
    "capillary_number",
    "classify",
    "collapse_test",
    "crossover",
    "detect_fracture_onset",
    "fit_linear",
    "fit_power_law",
    "q_tilde",
    "read_pressure_trace",
    "sweep",
    "delta_sigma_eff",
    "effective_stresses",
    "load_toml",
    "pressurised_cylinder",
    "read_run",
    "relperm_oil",
    "relperm_water",
    "simulate",
    "steady_radial_displacement",
    "steady_radial_pressure",
    "summary",
    "toml_template",
    "write_run",
]
