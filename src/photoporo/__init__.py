"""photoporo: photoporomechanics of fluid injection into cohesive granular packs.

The public API: :class:`Parameters`, :class:`Numerics`, :func:`simulate`, the results helpers,
the closed-form solutions used for verification, parameter sweeps (:func:`sweep`) and the phase
diagram (fits, crossover, classification). The analysis of experiments (particle tracking,
strain, photoelasticity; needs the ``images`` extra) is the subpackage
:mod:`photoporo.experiment`.

The names are imported on first use (PEP 562), so that ``import photoporo.cli`` (and
``photoporo --help``) does not pay for xarray, scipy or pandas; ``from photoporo import X`` and
``photoporo.X`` work as usual.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

#: public name -> the module that defines it
_EXPORTS: dict[str, str] = {
    **dict.fromkeys(("delta_sigma_eff", "effective_stresses", "relperm_oil", "relperm_water"),
                    ".constitutive"),
    **dict.fromkeys(("pressurised_cylinder", "steady_radial_displacement",
                     "steady_radial_pressure"), ".exact"),
    "RadialGrid": ".grid",
    **dict.fromkeys(("ConvergenceError", "ModelValidityError", "ModelValidityWarning",
                     "simulate"), ".model"),
    **dict.fromkeys(("ML_PER_MIN", "Numerics", "Parameters"), ".parameters"),
    **dict.fromkeys(("load_toml", "toml_template"), ".io.casefile"),
    **dict.fromkeys(("PlausibilityWarning", "plausibility"), ".checks.plausibility"),
    **dict.fromkeys(("capillary_number", "classify", "collapse_test", "crossover",
                     "detect_fracture_onset", "fit_linear", "fit_power_law", "q_tilde",
                     "read_pressure_trace"), ".phase"),
    **dict.fromkeys(("read_run", "write_run"), ".io.run_file"),
    "summary": ".results.dataset",
    "sweep": ".sweeps",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        msg = f"module 'photoporo' has no attribute {name!r}"
        raise AttributeError(msg)
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))

