"""The Python side of ``engine="numba"``: constants, the run record, errors and progress.

:func:`run_compiled` fills a :class:`.time_loop.RunRecord` like :meth:`.time_loop.Simulator.run`,
calling the compiled step loop (:func:`.kernel_numba.advance`) once per output time (or pause,
every PAUSE_STEPS attempts or when the step-series buffers fill), so that Python records outputs,
reports progress and checks the wall-time budget; errors come back as status codes and are
raised here with the same messages as the numpy engine. ``tests/model/test_engines.py`` checks
that both engines take the same steps and give the same fields.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from . import kernel_numba as kn

_NOTE_DONE = False


def warm_up_note() -> None:
    """Before the first compilation on this machine: one line on stderr (terminals only)."""
    global _NOTE_DONE
    if _NOTE_DONE:
        return
    _NOTE_DONE = True
    try:
        warm = all(Path(f._cache._cache_file._index_path).is_file()
                   for f in (kn.advance, kn.newton))
    except AttributeError:  # numba internals moved: say nothing
        return
    if not warm and sys.stderr.isatty():
        print("photoporo: compiling the numba kernel (first run only, about 10 s; cached)",
              file=sys.stderr)


def constants(sim) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's and the loop's constant arrays for a Simulator (see kernel_numba)."""
    from .time_loop import CRAWL_WINDOW, EVENT_TIME_TOL

    prm, num, nw = sim.params, sim.num, sim.newton
    c = np.zeros(kn.N_CONST)
    c[kn.C_B], c[kn.C_M], c[kn.C_G], c[kn.C_H], c[kn.C_SU] = prm.b, prm.M, prm.G, nw.H, nw.s_u
    c[kn.C_CHAT], c[kn.C_QHAT] = nw.c_hat, nw.Q_hat
    c[kn.C_LAMINJ] = -1.0 if nw.lam_inj is None else nw.lam_inj
    c[kn.C_LAMOUT], c[kn.C_SINFL] = nw.lam_t_outside, sim.kr.S_inflection
    c[kn.C_TOL], c[kn.C_MAXIT] = num.newton_tol, num.max_newton_iterations
    c[kn.C_CW], c[kn.C_CO] = prm.k0 / prm.eta_w, prm.k0 / prm.eta_o
    c[kn.C_SWC], c[kn.C_SRO], c[kn.C_AW], c[kn.C_AO] = prm.S_wc, prm.S_ro, prm.a_w, prm.a_o
    c[kn.C_PHI], c[kn.C_LAM] = prm.phi, prm.lam
    c[kn.C_CONS] = 1.0 if num.water_storage == "conservative" else 0.0
    lc = np.zeros(kn.N_L)
    lc[kn.L_DT_MIN], lc[kn.L_DT_MAX], lc[kn.L_GROWTH] = num.dt_min, num.dt_max, num.dt_growth
    lc[kn.L_DS_MAX], lc[kn.L_DP_MAX], lc[kn.L_P_FLOOR] = num.dS_max, num.dP_rel_max, sim.P_floor
    lc[kn.L_S_WC], lc[kn.L_EVENT], lc[kn.L_MAX_STEPS] = prm.S_wc, EVENT_TIME_TOL, num.max_steps
    lc[kn.L_STRAIN_LIM], lc[kn.L_PV_LIM] = num.strain_limit, num.pore_volume_limit
    lc[kn.L_CONSERVATIVE] = c[kn.C_CONS]
    lc[kn.L_G], lc[kn.L_TWO_PI_H], lc[kn.L_WINDOW] = prm.G, 2 * math.pi * prm.h, CRAWL_WINDOW
    return c, lc


def run_compiled(sim, rec, progress=None, wall0: float = 0.0):
    """Run the Simulator's case with the compiled loop, filling ``rec`` like Simulator.run."""
    import time as _time

    from .errors import ModelValidityError
    from .guards import gave_up, out_of_range
    from .time_loop import State

    num, prm, grid = sim.num, sim.params, sim.grid
    N = grid.cells
    out_times = num.times()
    c, lc = constants(sim)
    lc[kn.L_T_END] = float(out_times[-1])
    st = State(t=0.0, P=0.0, p=np.zeros(N), u=np.zeros(N + 1), S=np.full(N, prm.S_wi),
               eps=np.zeros(N))
    sim._record_output(rec, st)
    sim._record_series(rec, st, 0.0)
    sc = np.zeros(kn.N_SC)
    ic = np.zeros(kn.N_IC, dtype=np.int64)
    sc[kn.DT_PROP], sc[kn.LAST_RES], sc[kn.T_BT] = num.dt_initial, math.nan, math.nan
    sc[kn.MIN_PHI], sc[kn.MAX_STRAIN] = math.inf, 0.0
    ic[kn.BROKE] = 1 if prm.S_wi > prm.S_wc else 0
    p, u, S, eps = st.p.copy(), st.u.copy(), st.S.copy(), st.eps.copy()
    pu, pp, pS = u.copy(), p.copy(), S.copy()
    nw = sim.newton
    ab_static = np.ascontiguousarray(nw._ab_static.T)
    mech_scale = np.ascontiguousarray(nw.mech_scale[nw.iu])
    geo = (np.ascontiguousarray(grid.volume), np.ascontiguousarray(grid.r_node),
           np.ascontiguousarray(grid.r), np.ascontiguousarray(grid.dr), nw.Gf)
    cap = 4096
    ser = [np.empty(cap) for _ in range(4)]
    k_out = 1

    def flush():
        n = int(ic[kn.N_SERIES])
        rec.series_t.extend(ser[0][:n].tolist())
        rec.series_P.extend(ser[1][:n].tolist())
        rec.series_hoop.extend(ser[2][:n].tolist())
        rec.series_dt.extend(ser[3][:n].tolist())
        ic[kn.N_SERIES] = 0

    def sync():
        rec.steps, rec.rejected_steps = int(ic[kn.STEPS]), int(ic[kn.REJECTED])
        rec.coupling_iterations, rec.newton_iterations = int(ic[kn.STEPS]), int(ic[kn.NEWTON_ITS])
        rec.breakthrough_time = float(sc[kn.T_BT])
        rec.min_phi_eff, rec.min_phi_eff_where = float(sc[kn.MIN_PHI]), (
            float(sc[kn.MIN_PHI_T]), float(sc[kn.MIN_PHI_R]))
        rec.max_abs_strain, rec.max_abs_strain_where = float(sc[kn.MAX_STRAIN]), (
            float(sc[kn.MAX_STRAIN_T]), float(sc[kn.MAX_STRAIN_R]))

    while k_out < len(out_times):
        status = kn.advance(float(out_times[k_out]), sc, ic, p, u, S, eps, pu, pp, pS, c, lc,
                         *geo, ab_static, mech_scale, *ser)
        flush()
        sync()
        t, res = float(sc[kn.T]), float(sc[kn.LAST_RES])
        if status == kn.LANDED:
            sim._record_output(rec, State(t=t, P=float(sc[kn.P]), p=p, u=u, S=S, eps=eps,
                                          V_w_produced=float(sc[kn.VWP]),
                                          V_o_produced=float(sc[kn.VOP]),
                                          V_w_stored=float(sc[kn.VST]),
                                          V_o_system=float(sc[kn.VOS])))
            k_out += 1
        elif status == kn.BELOW_DT_MIN:
            msg = (f"time step {sc[kn.ERR_A]:.3g} s fell below dt_min = {num.dt_min:.3g} s")
            raise sim.gave_up(msg, rec, t, res)
        elif status == kn.STEP_BUDGET:
            raise sim.gave_up(f"passed the step budget max_steps = {num.max_steps}", rec, t, res)
        elif status == kn.CRAWLING:
            msg = (f"crawling: the mean step of the last {int(lc[kn.L_WINDOW])} steps, "
                   f"{sc[kn.ERR_A]:.3g} s, is below the floor (t_end - t)/max_steps = "
                   f"{sc[kn.ERR_B]:.3g} s")
            raise gave_up(msg, num, t, rec.steps, res, rec.max_abs_strain, rec.min_phi_eff)
        elif status == kn.OUT_OF_RANGE:
            raise out_of_range(num, t, rec.steps, float(sc[kn.ERR_A]), float(sc[kn.ERR_B]),
                               float(sc[kn.ERR_C]), float(sc[kn.ERR_D]))
        elif status == kn.STORAGE:
            msg = (f"the Biot pore volume phi + b eps_kk + p/M = {sc[kn.ERR_A]:.3g} <= 0 at "
                   f"r = {sc[kn.ERR_B]:.4g} m, t = {sc[kn.ERR_C]:.4g} s: the linear small-strain "
                   "model is invalid here (water_storage='paper' keeps integrating it)")
            raise ModelValidityError(msg)
        if num.max_wall_s is not None and _time.perf_counter() - wall0 > num.max_wall_s:
            msg = f"passed the wall-time budget max_wall_s = {num.max_wall_s:g} s"
            raise sim.gave_up(msg, rec, t, res)
        if progress is not None:
            progress(t)
    return rec
