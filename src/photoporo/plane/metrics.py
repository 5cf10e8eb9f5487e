"""Pattern metrics of a plane-model state and the fingering / fracturing classification.

Definitions (the same for the model and, where it applies, a binarised brightfield frame:
:func:`photoporo.experiment.pattern.image_pattern_metrics`):

- **invaded**: cells whose water is mobile, S_w > S_wc (for a frame: pixels classified water);
- **invaded area** [m^2]: the area of the invaded cells (per unit height, i.e. in the plane);
- **finger count**: the number of separate invaded arcs (periodic in theta) on the circle at
  two thirds of the way from r0 to the farthest invaded radius; 0 when that circle is wholly
  invaded (a compact, axisymmetric front);
- **fractal dimension**: box counting of the invaded set drawn on a square raster of
  ``RASTER`` pixels over [-R, R]^2, the slope of log N(s) against log(1/s) over box sides
  s = 2, 4, ..., RASTER/8 pixels (about 1.0 to 2.0; 2 for a compact disk);
- **fracture length** [m]: the largest radial extent r_max - r0 of a connected band of
  broken cells (damage >= D_BROKEN) that starts at the port ring;
- **pattern**: "fracturing" if the fracture length exceeds FRACTURE_GRAINS grain diameters
  (d = GRAIN_DIAMETER, the paper's 2 mm), else "fingering".
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from .grid import PolarGrid

D_BROKEN = 0.95  # damage above which a cell counts as broken [-]
FRACTURE_GRAINS = 5.0  # a band longer than this many grain diameters is a fracture [-]
GRAIN_DIAMETER = 2.0e-3  # the paper's particle diameter d [m] (Table 1)
RASTER = 256  # pixels of the box-counting raster along one side


def label_periodic(mask: np.ndarray) -> tuple[np.ndarray, int]:
    """Connected components (4-neighbours) of a (N, M) mask, periodic along axis 1."""
    lab, n = ndimage.label(mask)
    if n == 0:
        return lab, 0
    parent = np.arange(n + 1)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for a, b in zip(lab[:, 0], lab[:, -1], strict=True):
        if a and b:
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    roots = np.array([find(a) for a in range(n + 1)])
    uniq, new = np.unique(roots, return_inverse=True)
    out = new[lab]
    return out, int(uniq.size - 1)


PROBE_FRACTION = 2.0 / 3.0  # the finger-count circle: this fraction of the invasion depth


def probe_radius(r0: float, r_far: float) -> float:
    """The finger-count circle's radius [m, or px]: r0 + 2/3 (r_far - r0)."""
    return r0 + PROBE_FRACTION * (r_far - r0)


def arc_count(ring: np.ndarray) -> int:
    """Separate invaded arcs of a periodic boolean sample of a circle (0 if all or none)."""
    ring = np.asarray(ring, dtype=bool)
    if ring.all() or not ring.any():
        return 0
    starts = ring & ~np.roll(ring, 1)  # an arc starts where the previous sample is dry
    return int(starts.sum())


def finger_count(grid: PolarGrid, invaded: np.ndarray) -> int:
    """Separate invaded arcs on the circle at 2/3 of the invasion depth (0 if all invaded)."""
    rows = np.nonzero(invaded.any(axis=1))[0]
    if rows.size == 0:
        return 0
    r = grid.radial.r
    r_probe = probe_radius(grid.r0, r[rows.max()])
    return arc_count(invaded[int(np.argmin(np.abs(r - r_probe)))])


def raster(grid: PolarGrid, field: np.ndarray, n: int = RASTER) -> np.ndarray:
    """A cell field sampled on an n x n Cartesian raster over [-R, R]^2 (NaN outside)."""
    x = (np.arange(n) + 0.5) / n * 2.0 * grid.R - grid.R
    X, Y = np.meshgrid(x, x, indexing="xy")
    rr = np.hypot(X, Y)
    th = np.mod(np.arctan2(Y, X), 2.0 * math.pi)
    i = np.clip(np.searchsorted(grid.radial.r_node, rr) - 1, 0, grid.N - 1)
    j = np.clip((th / grid.dtheta).astype(int), 0, grid.M - 1)
    out = np.asarray(field, dtype=float)[i, j]
    out[(rr < grid.r0) | (rr > grid.R)] = np.nan
    return out


def box_counting_dimension(mask: np.ndarray) -> float:
    """Box-counting dimension of a square boolean image (NaN if empty)."""
    n = mask.shape[0]
    if not mask.any():
        return math.nan
    sizes = [s for s in (2, 4, 8, 16, 32, 64, 128) if s <= n // 8]
    counts = []
    for s in sizes:
        m = n // s
        blocks = mask[: m * s, : m * s].reshape(m, s, m, s).any(axis=(1, 3))
        counts.append(blocks.sum())
    slope = np.polyfit(np.log(1.0 / np.array(sizes, float)), np.log(np.array(counts, float)), 1)
    return float(slope[0])


def fracture_length(grid: PolarGrid, damage: np.ndarray) -> float:
    """Largest radial extent [m] of a broken band (damage >= D_BROKEN) touching the port ring."""
    lab, n = label_periodic(damage >= D_BROKEN)
    if n == 0:
        return 0.0
    at_port = np.unique(lab[0][lab[0] > 0])
    best = 0.0
    rn = grid.radial.r_node
    for k in at_port:
        rows = np.nonzero((lab == k).any(axis=1))[0]
        best = max(best, float(rn[rows.max() + 1] - grid.r0))
    return best


def pattern_metrics(grid: PolarGrid, S: np.ndarray, damage: np.ndarray, *, S_wc: float,
                    grain_diameter: float = GRAIN_DIAMETER) -> dict:
    """The metrics and the classification of one state (keys carry their unit)."""
    invaded = S > S_wc
    frac = fracture_length(grid, damage)
    return {
        "invaded_area_m2": float(np.sum(grid.area[invaded])),
        "invaded_fraction": float(np.sum(grid.area[invaded]) / grid.total_area),
        "finger_count": finger_count(grid, invaded),
        "fractal_dimension": box_counting_dimension(raster(grid, invaded) > 0.5),
        "fracture_length_m": frac,
        "pattern": "fracturing" if frac > FRACTURE_GRAINS * grain_diameter else "fingering",
    }
