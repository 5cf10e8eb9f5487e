"""The settings of an experiment's analysis: one frozen, validated dataclass.

:class:`AnalysisSettings` holds every choice :func:`~photoporo.experiment.analyze_experiment`
makes (units in the names); a bad value is a one-line :class:`ValueError` naming the field, its
value and the valid range, raised when the settings are built (before any frame is read).
``photoporo analyze`` builds one from its options; ``dataclasses.replace(s, memory=2)`` makes a
variant. The data themselves (frames, positions, darkfield frames) are not settings.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from ..checks.validation import check_positive
from .detection.locate import DETECTORS, parse_diameters
from .detection.rim import RimSettings
from .frames import CHANNELS
from .photoelastic.pegs import IMAGING_MODES, PegsSettings
from .plausibility import PAPER_PACKING_FRACTION

CENTRE_METHODS = ("pack", "displacement")
#: default largest step of a particle between consecutive frames, / d [-]
MAX_STEP_D = 0.5


def _choice(name, value, valid):
    if value not in valid:
        msg = f"{name} = {value!r} is not valid; valid are {', '.join(map(str, valid))}."
        raise ValueError(msg)


def _optional_positive(name, value, unit):
    return None if value is None else check_positive(name, value, unit)


def _int_at_least(name, value, low):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value) \
            or int(value) < low:
        msg = f"{name} = {value!r} is out of range; valid range is integers >= {low}."
        raise ValueError(msg)
    return int(value)


def _fraction(name, value, *, closed_low=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    ok = (0.0 <= v <= 1.0) if closed_low else (0.0 < v <= 1.0)
    if not ok:
        msg = (f"{name} = {value!r} is out of range; valid range is "
               f"{'[0, 1]' if closed_low else '(0, 1]'}.")
        raise ValueError(msg)
    return v


@dataclass(frozen=True)
class AnalysisSettings:
    """Every setting of an experiment's analysis.

    Attributes:
        pixel_size_m: [m/px], > 0. frame_rate_hz: [1/s], > 0.
        particle_diameter_m: d [m], or the size classes of a polydisperse pack (sequence or
            "d1,d2"); stored as a sorted tuple. r_s = 3 d and the bin width 2 d use their mean.
        centre_px: injection centre (x_px, y_px) [px]; None finds it (``centre_method``).
        centre_method: "pack" or "displacement" (:func:`~.kinematics.find_centre`).
        sampling_radius_m: r_s of the best-fit strain [m] (None: 3 d).
        search_range_m: largest residual motion between frames after the prediction [m]
            (None: estimated from the data, :func:`~.linking.estimate_search_range`).
        memory: frames a particle may be missed for and keep its identity (>= 0).
        max_step_d: a step between consecutive frames longer than this x d is flagged (the
            packing does not allow it) and that particle's displacements from then on are left
            out of the strain fits [-], > 0 (default 0.5).
        channel, invert, minmass: brightfield settings (:func:`~.locate.locate_particles`).
        detector: "auto", "template", "trackpy" or "rim".
        rim: the detection's keep/reject thresholds (:class:`~.detection.rim.RimSettings`).
        darkfield_channel: "red", "green", "blue" (the paper's) or "gray".
        intensity_radius_fraction: averaging disk radius / (d/2), (0, 1].
        imaging: "auto", "lightfield" or "darkfield" (:mod:`.photoelastic.pegs`).
        pegs: the processing of PeGS's G2 (:class:`~.photoelastic.pegs.PegsSettings`).
        F_per_pa: stress-optic coefficient [counts/Pa], > 0; None: intensities only.
        sign: "auto" (force-chain direction), +1 or -1: the sign of delta sigma'.
        darkfield_background_frame: index of an unloaded darkfield frame subtracted (>= 0).
        bin_width_m: radial bin width [m] (None: 2 d).
        cell_radius_m: cell radius R [m] (None: the farthest particle).
        packing_fraction: expected 2-D packing fraction for the count check, (0, 1].
        invasion: also measure the invasion front (RGB brightfield frames).
        snapshot_frames: frames whose per-pixel delta sigma' field is kept (tuple or None).
        workers: frames processed in parallel (threads), >= 1.
        quiet: no progress bars.
    """

    pixel_size_m: float
    frame_rate_hz: float
    particle_diameter_m: tuple[float, ...]
    centre_px: tuple[float, float] | None = None
    centre_method: str = "pack"
    sampling_radius_m: float | None = None
    search_range_m: float | None = None
    memory: int = 1
    max_step_d: float = MAX_STEP_D
    channel: str = "auto"
    invert: bool = False
    minmass: float | None = None
    detector: str = "auto"
    rim: RimSettings = field(default_factory=RimSettings)
    darkfield_channel: str = "blue"
    intensity_radius_fraction: float = 0.7
    imaging: str = "auto"
    pegs: PegsSettings = field(default_factory=PegsSettings)
    F_per_pa: float | None = None
    sign: str | float = "auto"
    darkfield_background_frame: int | None = None
    bin_width_m: float | None = None
    cell_radius_m: float | None = None
    packing_fraction: float = PAPER_PACKING_FRACTION
    invasion: bool = False
    snapshot_frames: tuple[int, ...] | None = None
    workers: int = 1
    quiet: bool = True

    def __post_init__(self):
        def put(name, value):
            object.__setattr__(self, name, value)

        put("pixel_size_m", check_positive("pixel_size_m", self.pixel_size_m, "m"))
        put("frame_rate_hz", check_positive("frame_rate_hz", self.frame_rate_hz, "Hz"))
        put("particle_diameter_m", tuple(parse_diameters(self.particle_diameter_m)))
        if self.centre_px is not None:
            try:
                cx, cy = (float(v) for v in self.centre_px)
            except (TypeError, ValueError):
                cx = cy = math.nan
            if not (math.isfinite(cx) and math.isfinite(cy)):
                msg = (f"centre_px = {self.centre_px!r} is not valid; give two finite numbers "
                       "(x_px, y_px) [px].")
                raise ValueError(msg)
            put("centre_px", (cx, cy))
        _choice("centre_method", self.centre_method, CENTRE_METHODS)
        for name in ("sampling_radius_m", "search_range_m", "bin_width_m", "cell_radius_m"):
            put(name, _optional_positive(name, getattr(self, name), "m"))
        put("memory", _int_at_least("memory", self.memory, 0))
        put("max_step_d", check_positive("max_step_d", self.max_step_d))
        if self.minmass is not None:
            try:
                mm = float(self.minmass)
            except (TypeError, ValueError):
                mm = math.nan
            if not (math.isfinite(mm) and mm >= 0):
                msg = (f"minmass = {self.minmass!r} is out of range; valid range is [0, inf) "
                       "(trackpy's integrated brightness).")
                raise ValueError(msg)
            put("minmass", mm)
        _choice("channel", self.channel, ("auto", *CHANNELS))
        _choice("detector", self.detector, DETECTORS)
        if not isinstance(self.rim, RimSettings):
            msg = f"rim = {self.rim!r} is not valid; give a RimSettings."
            raise ValueError(msg)
        _choice("darkfield_channel", self.darkfield_channel, CHANNELS)
        put("intensity_radius_fraction",
            _fraction("intensity_radius_fraction", self.intensity_radius_fraction))
        _choice("imaging", self.imaging, IMAGING_MODES)
        if not isinstance(self.pegs, PegsSettings):
            msg = f"pegs = {self.pegs!r} is not valid; give a PegsSettings."
            raise ValueError(msg)
        put("F_per_pa", _optional_positive("F_per_pa", self.F_per_pa, "counts/Pa"))
        s = self.sign
        if not (s == "auto" if isinstance(s, str) else s in (1, -1)):
            msg = f"sign = {s!r} is not valid; valid are 'auto', +1 or -1."
            raise ValueError(msg)
        put("sign", s if isinstance(s, str) else float(s))
        if self.darkfield_background_frame is not None:
            put("darkfield_background_frame", _int_at_least(
                "darkfield_background_frame", self.darkfield_background_frame, 0))
        put("packing_fraction", _fraction("packing_fraction", self.packing_fraction))
        if self.snapshot_frames is not None:
            put("snapshot_frames", tuple(_int_at_least("snapshot_frames", f, 0)
                                         for f in self.snapshot_frames))
        put("workers", _int_at_least("workers", self.workers, 1))
        put("invert", bool(self.invert))
        put("invasion", bool(self.invasion))
        put("quiet", bool(self.quiet))

    @property
    def mean_diameter_m(self) -> float:
        """The number-mean of the size classes [m] (before the particles are classed)."""
        return sum(self.particle_diameter_m) / len(self.particle_diameter_m)

    def to_dict(self) -> dict:
        """JSON-ready: the nested settings as dicts, tuples as lists."""
        return json_ready(dataclasses.asdict(self))


def json_ready(value):
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    return value
