"""Experiment analysis: particle tracking, best-fit strain, photoelastic stress, radial averages.

The experimental half of the paper (Meng, Li & Juanes): displacements from particle tracking
(Fig. 5a), the Falk-Langer best-fit local strain with r_s = 3 d (Fig. 6a), delta sigma' from the
photoelastic response I = F delta sigma' (Fig. 8a) with F calibrated as in the appendix (Fig. 7),
the radial averages that put experiment and model on one plot (Figs. 5b, 6b, 8b), the invasion
front, and a synthetic ground-truth generator (:mod:`photoporo.experiment.synthetic`).
See docs/experiment.md.

Needs the ``images`` extra (trackpy, scikit-image, imageio).
"""

from . import synthetic
from .analysis import ExperimentAnalysis, analyze_experiment, read_analysis, write_analysis
from .compare import model_profiles, run_radius
from .detection.locate import locate_particles
from .frames import FrameSequence, blue_channel, list_frames, read_frames, select_channel
from .invasion import front_metrics, invaded_region, invasion_front, water_pixels
from .kinematics import displacements, find_centre, fit_circle
from .linking import link_particles, read_positions
from .pattern import image_pattern_metrics
from .photoelastic import (
    Calibration,
    calibrate_F,
    calibrate_from_frames,
    chain_anisotropy,
    chain_sign,
    delta_sigma_field,
    delta_sigma_from_intensity,
    fit_F,
    particle_chain_anisotropy,
    particle_intensity,
    polar_structure_tensor,
    sample_disks,
    theoretical_delta_sigma,
)
from .radial import (
    annulus_mean,
    pixel_radii_m,
    radial_average,
    radial_average_image,
    radial_bin_edges,
)
from .settings import AnalysisSettings
from .strain import best_fit_strain, fit_affine

__all__ = [
    "AnalysisSettings", "Calibration", "ExperimentAnalysis", "FrameSequence",
    "analyze_experiment", "annulus_mean",
    "best_fit_strain", "blue_channel", "calibrate_F", "calibrate_from_frames",
    "chain_anisotropy", "chain_sign", "delta_sigma_field", "delta_sigma_from_intensity",
    "displacements", "find_centre", "fit_F", "fit_affine", "fit_circle", "front_metrics",
    "image_pattern_metrics", "invaded_region", "invasion_front", "link_particles",
    "list_frames", "locate_particles",
    "model_profiles", "particle_chain_anisotropy", "particle_intensity", "pixel_radii_m",
    "polar_structure_tensor", "radial_average", "radial_average_image", "radial_bin_edges",
    "read_analysis", "read_frames", "read_positions", "run_radius", "sample_disks",
    "select_channel", "synthetic", "theoretical_delta_sigma", "water_pixels", "write_analysis",
]
