"""Synthetic ground truth: disk packings, known displacement fields, brightfield/darkfield frames.

Use it to test an analysis set-up before trusting it on real frames: draw a packing like the
paper's (about 2,300 disks of d = 2 mm in a cell of 10.6 cm diameter, 2-D packing fraction 0.83),
move it with a field whose displacement and strain are known exactly, render the frames at your
pixel size with your blur and noise, run the analysis and compare with the truth.

Coordinates: metric positions (``X_m``, ``Y_m``, ``x_m``, ``y_m``) are relative to the injection
centre with y pointing *up*; pixel positions (``x_px`` = column, ``y_px`` = row) have y pointing
down, as in the image. :func:`metres_to_pixels` and :func:`pixels_to_metres` convert.

Example::

    from photoporo.experiment import synthetic as syn
    field = syn.CylinderField(P_pa=2e3, r0_m=4e-3, R_m=53e-3, K_pa=200e3, nu=0.4)
    exp = syn.synthetic_experiment(field, amplitudes=[0, 0.5, 1.0], pixel_size_m=1e-4)
    exp.brightfield   # (3, rows, cols, 3) uint8 frames
    exp.truth         # the exact positions, displacements and strains of every particle

Modules: :mod:`.packing` (geometry, packings), :mod:`.fields` (known displacement fields),
:mod:`.render` (frames), :mod:`.photos` (colour photographs with fringes, scratches, JPEG,
dark interiors), :mod:`.textures` (force-chain patterns), :mod:`.experiments` (whole sequences
and calibrations with their truth).
"""

from .experiments import (
    SyntheticCalibration,
    SyntheticExperiment,
    synthetic_calibration,
    synthetic_experiment,
)
from .fields import AffineField, CylinderField, uniform_dilation
from .packing import disk_packing, image_geometry, metres_to_pixels, pixels_to_metres
from .photos import PHOTO_LOOKS, render_photo
from .render import (
    AMBER,
    APPEARANCES,
    DISK_BASE,
    LENS_SPOT_SIGMA,
    OIL,
    WATER,
    intensity_field,
    particle_mask,
    render_appearance,
    render_brightfield,
    render_darkfield,
)
from .textures import chain_texture, stripe_texture

__all__ = [
    "AMBER", "APPEARANCES", "DISK_BASE", "LENS_SPOT_SIGMA", "OIL", "PHOTO_LOOKS", "WATER",
    "AffineField", "render_photo",
    "CylinderField", "SyntheticCalibration", "SyntheticExperiment", "chain_texture",
    "disk_packing", "image_geometry", "intensity_field", "metres_to_pixels", "particle_mask",
    "pixels_to_metres", "render_appearance", "render_brightfield", "render_darkfield",
    "stripe_texture", "synthetic_calibration", "synthetic_experiment", "uniform_dilation",
]
