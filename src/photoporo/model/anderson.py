"""Anderson acceleration of the split flow-transport fixed point (coupling="sequential")."""

from __future__ import annotations

import numpy as np


class Anderson:
    """Anderson acceleration of the fixed-point iteration S -> transport(pressure(S)).

    The split flow-transport iteration converges linearly, slower for larger steps; mixing the
    last ``depth`` iterates (Walker & Ni 2011) makes it converge in a few iterations. Iterates
    are clipped to [0, 1].
    """

    def __init__(self, depth: int = 2) -> None:
        self.depth = depth
        self.xs: list[np.ndarray] = []
        self.gs: list[np.ndarray] = []

    def update(self, x: np.ndarray, gx: np.ndarray) -> np.ndarray:
        self.xs.append(x)
        self.gs.append(gx)
        if len(self.xs) > self.depth + 1:
            self.xs.pop(0)
            self.gs.pop(0)
        m = len(self.xs) - 1
        if m == 0:
            return gx
        f = [g - x for g, x in zip(self.gs, self.xs, strict=True)]
        dF = np.stack([f[i + 1] - f[i] for i in range(m)], axis=1)
        dG = np.stack([self.gs[i + 1] - self.gs[i] for i in range(m)], axis=1)
        gamma, *_ = np.linalg.lstsq(dF, f[-1], rcond=None)
        return np.clip(gx - dG @ gamma, 0.0, 1.0)
