"""Particle detection: rim (Hough) and template detectors, refinement, size classes."""
