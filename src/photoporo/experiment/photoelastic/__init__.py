"""Photoelastic stress: intensity, the stress-optic law I = F delta sigma', its calibration
(the paper's appendix, Fig. 7) and the sign of delta sigma' from the force-chain direction.

Intensity is the blue channel of darkfield frames, in the frames' own units (counts). F is in
counts per pascal (``F_per_pa``); the paper's "F = 0.29" gives no units (it is most likely per
kPa, i.e. 2.9e-4 counts/Pa for 8-bit frames) - always calibrate your own.

The photoelastic response measures the magnitude of the principal stress difference only; the
paper's sign convention (positive for circumferential/hoop force chains, negative for radial
ones) has to come from elsewhere: a sign given by the user, or :func:`chain_anisotropy`.

Modules: :mod:`.intensity` (disk means, I -> delta sigma'), :mod:`.calibration` (F),
:mod:`.chains` (sign from the force-chain orientation).
"""

from .calibration import (
    Calibration,
    calibrate_F,
    calibrate_from_frames,
    fit_F,
    theoretical_delta_sigma,
)
from .chains import (
    chain_anisotropy,
    chain_sign,
    delta_sigma_field,
    normalised_texture,
    pack_mask,
    particle_chain_anisotropy,
    polar_structure_tensor,
)
from .intensity import delta_sigma_from_intensity, disk_stencil, particle_intensity, sample_disks

__all__ = [
    "Calibration", "calibrate_F", "calibrate_from_frames", "chain_anisotropy", "chain_sign",
    "normalised_texture", "pack_mask",
    "delta_sigma_field", "delta_sigma_from_intensity", "disk_stencil", "fit_F",
    "particle_chain_anisotropy", "particle_intensity", "polar_structure_tensor",
    "sample_disks", "theoretical_delta_sigma",
]
