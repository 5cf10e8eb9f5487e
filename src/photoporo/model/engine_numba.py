"""``engine="numba"``: the compiled Newton solve of the implicit step, a backend of
:class:`.linear_steps.ImplicitStep` with the interface of :meth:`.coupled.CoupledNewton.solve`.

:class:`NumbaNewton` takes its equations from a :class:`.coupled.CoupledNewton` (the numpy
reference: the static mechanics rows, scalings and constants, read through its public
attributes) and solves them with :func:`.kernel_numba.newton`. Everything else of a run (step
control, events, guards, records, messages) is the one controller's (:mod:`.controller`).
``tests/model/test_engines.py`` checks that both backends take the same steps and give the same
fields to a tolerance derived from the conditioning of the systems.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

from . import kernel_numba as kn
from .coupled import CoupledNewton, CoupledResult

_NOTE_DONE = False
_LOADED: set = set()  # (cells,) of the kernels loaded in this process


def compile_note() -> None:
    """Before the first compilation on this machine: one line on stderr, terminal or not
    (not with the command line's ``--quiet``, which sets ``PHOTOPORO_QUIET=1``)."""
    global _NOTE_DONE
    if _NOTE_DONE or os.environ.get("PHOTOPORO_QUIET") == "1":
        return
    _NOTE_DONE = True
    try:
        warm = all(Path(f._cache._cache_file._index_path).is_file() for f in (kn.newton,))
    except AttributeError:  # numba internals moved: say nothing
        return
    if not warm:
        print("photoporo: compiling the numba kernel (first run on this machine only, ~5 s; "
              "cached afterwards)", file=sys.stderr, flush=True)


def constants(ref: CoupledNewton) -> np.ndarray:
    """The kernel's constant array (indices ``kernel_numba.C_*``) for the equations of ``ref``."""
    prm, num, kr = ref.prm, ref.num, ref.kr
    c = np.zeros(kn.N_CONST)
    c[kn.C_B], c[kn.C_M], c[kn.C_G], c[kn.C_H], c[kn.C_SU] = prm.b, prm.M, prm.G, ref.H, ref.s_u
    c[kn.C_CHAT], c[kn.C_QHAT] = ref.c_hat, ref.Q_hat
    c[kn.C_LAMINJ] = -1.0 if ref.lam_inj is None else ref.lam_inj
    c[kn.C_LAMOUT], c[kn.C_SINFL] = ref.lam_t_outside, kr.S_inflection
    c[kn.C_TOL], c[kn.C_MAXIT] = num.newton_tol, num.max_newton_iterations
    c[kn.C_CW], c[kn.C_CO] = prm.k0 / prm.eta_w, prm.k0 / prm.eta_o
    c[kn.C_SWC], c[kn.C_SRO], c[kn.C_AW], c[kn.C_AO] = prm.S_wc, prm.S_ro, prm.a_w, prm.a_o
    return c


class NumbaNewton:
    """The compiled Newton solve of the implicit step on the equations of ``ref``."""

    def __init__(self, ref: CoupledNewton) -> None:
        compile_note()
        self.N = ref.N
        self.c = constants(ref)
        self.V = np.ascontiguousarray(ref.V)
        self.rn = np.ascontiguousarray(ref.rn)
        self.Gf = np.ascontiguousarray(ref.Gf)
        self.ab_static = np.ascontiguousarray(ref.ab_static.T)  # rows: columns of the matrix
        self.mech_scale = np.ascontiguousarray(ref.mech_scale[ref.iu])
        self.work = kn.workspace(self.N)
        self.load_time = self._load(ref.prm)

    def _load(self, prm) -> float:
        """Compile the kernel, or load it from numba's cache, before the run [s of wall time].

        numba compiles or loads a cached function at its first call in a process; the first
        call also initialises numba's code generator (~0.3-0.5 s, whatever the kernel). Doing it
        here, with one step from rest on this grid (the argument types of the run), keeps that
        one-off cost out of the run's wall time; it is reported apart (``kernel_load_s``).
        """
        if "newton" in _LOADED:
            return 0.0
        t0 = time.perf_counter()
        N = self.N
        z = np.zeros(N)
        self.solve(dt=1e-6, P_old=0.0, u_old=np.zeros(N + 1), p_old=z, S_old=np.full(N, prm.S_wi),
                   eps_old=z, phi_star=np.full(N, prm.phi))
        _LOADED.add("newton")
        return time.perf_counter() - t0

    def solve(self, *, dt: float, P_old: float, u_old: np.ndarray, p_old: np.ndarray,
              S_old: np.ndarray, eps_old: np.ndarray, phi_star: np.ndarray,
              guess=None) -> CoupledResult:
        """One backward-Euler step (as :meth:`.coupled.CoupledNewton.solve`)."""
        P, u, p, S = (P_old, u_old, p_old, S_old) if guess is None else guess
        u, p, S = u.copy(), p.copy(), S.copy()
        N = self.N
        F, Fw, eps, dzeta = np.empty(N + 1), np.empty(N + 1), np.empty(N), np.empty(N)
        P, it, res, ok = kn.newton(dt, P_old, u_old, p_old, S_old, eps_old, phi_star, P, u, p, S,
                                   self.c, self.V, self.rn, self.Gf, self.ab_static,
                                   self.mech_scale, F, Fw, eps, dzeta, *self.work)
        return CoupledResult(P, u, p, S, F, Fw, it, res, ok, eps, dzeta)
