"""The compiled step loop of ``engine="numba"`` (fully implicit coupling).

:func:`advance` is a line-by-line transcription of :meth:`.time_loop.Simulator.run` for
``coupling="implicit"`` (the same step control, landing on output times, breakthrough event,
validity tracking and run guards), with the Newton step of :mod:`.kernel_numba`. It runs
until the next output time, or a pause (every ``PAUSE_STEPS`` attempts, or when the step
series buffers are full) so that Python can record outputs, report progress and check the
wall-time budget; errors come back as status codes and are raised in Python with the same
messages as the numpy engine. ``tests/model/test_engines.py`` checks that both engines take
the same steps and give the same fields.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from numba import njit

from .kernel_numba import C_B, C_LAM, C_M, C_PHI, newton

PAUSE_STEPS = 2000  # attempts between returns to Python (progress, wall-time budget)

# status codes of advance()
LANDED, PAUSED, BELOW_DT_MIN, STEP_BUDGET, CRAWLING, OUT_OF_RANGE, STORAGE = range(7)
# float state slots
(T, P, VWP, VOP, VST, VOS, PREV_T, PREV_P, DT_PROP, P_MAX, LAST_RES, T_BT, MIN_PHI,
 MIN_PHI_T, MIN_PHI_R, MAX_STRAIN, MAX_STRAIN_T, MAX_STRAIN_R, T_WINDOW, ERR_A, ERR_B, ERR_C,
 ERR_D, N_SC) = range(24)
# integer state slots
STEPS, REJECTED, NEWTON_ITS, BROKE, HAS_PREV, N_SERIES, N_IC = range(7)
# loop constants
(L_DT_MIN, L_DT_MAX, L_GROWTH, L_DS_MAX, L_DP_MAX, L_P_FLOOR, L_S_WC, L_EVENT, L_MAX_STEPS,
 L_STRAIN_LIM, L_PV_LIM, L_T_END, L_CONSERVATIVE, L_G, L_TWO_PI_H, L_WINDOW, N_L) = range(17)


@njit(cache=True)
def advance(t_target, sc, ic, p, u, S, eps, pu, pp, pS, c, lc, V, rn, r, dr, Gf, ab_static,
            mech_scale, ser_t, ser_P, ser_hoop, ser_dt):
    """Step towards ``t_target``; returns a status code (module constants)."""
    N = p.size
    b, M, phi, lam = c[C_B], c[C_M], c[C_PHI], c[C_LAM]
    G = lc[L_G]
    two_pi_h = lc[L_TWO_PI_H]
    window = int(lc[L_WINDOW])
    nu = np.empty(N + 1)
    npr = np.empty(N)
    nS = np.empty(N)
    neps = np.empty(N)
    phi_star = np.empty(N)
    F = np.empty(N + 1)
    Fw = np.empty(N + 1)
    attempts = 0
    while True:
        if attempts >= PAUSE_STEPS or ic[N_SERIES] >= ser_t.size:
            return PAUSED
        attempts += 1
        t = sc[T]
        dt_prop = min(sc[DT_PROP], lc[L_DT_MAX])
        sc[DT_PROP] = dt_prop
        remaining = t_target - t
        landing = dt_prop >= remaining or remaining - dt_prop < 1e-3 * dt_prop
        dt = remaining if landing else dt_prop
        if dt < lc[L_DT_MIN]:
            sc[ERR_A] = dt
            return BELOW_DT_MIN
        if ic[STEPS] + ic[REJECTED] >= lc[L_MAX_STEPS]:
            return STEP_BUDGET
        # ---- one implicit step (Simulator.step_implicit) ----
        for i in range(N):
            phi_star[i] = phi + b * eps[i] + p[i] / M if lc[L_CONSERVATIVE] > 0 else phi
        Pg = sc[P]
        if ic[HAS_PREV] == 1 and sc[PREV_T] < t:
            w = dt / (t - sc[PREV_T])
            Pg = sc[P] + w * (sc[P] - sc[PREV_P])
            for i in range(N + 1):
                nu[i] = u[i] + w * (u[i] - pu[i])
            for i in range(N):
                npr[i] = p[i] + w * (p[i] - pp[i])
                nS[i] = min(max(S[i] + w * (S[i] - pS[i]), 0.0), 1.0)
        else:
            nu[:] = u
            npr[:] = p
            nS[:] = S
        Pn, its, res, ok = newton(dt, sc[P], u, p, S, eps, phi_star, Pg, nu, npr, nS, c, V, rn,
                                  Gf, ab_static, mech_scale, F, Fw)
        reject_res = 0.0
        factor = 0.0
        ratio = 0.0
        if not ok:
            reject_res, factor = res, 0.25
        else:
            cmin = math.inf
            imin = 0
            for i in range(N):
                neps[i] = (rn[i + 1] * nu[i + 1] - rn[i] * nu[i]) / V[i]
                dzeta = b * (neps[i] - eps[i]) + (npr[i] - p[i]) / M
                cc = phi_star[i] + dzeta
                if cc < cmin:
                    cmin, imin = cc, i
            if not cmin > 0.0:
                if lc[L_CONSERVATIVE] > 0:
                    sc[ERR_A], sc[ERR_B], sc[ERR_C] = cmin, r[imin], t + dt
                    return STORAGE
                reject_res, factor = cmin, 0.5
            else:
                dS = 0.0
                for i in range(N):
                    dS = max(dS, abs(nS[i] - S[i]))
                P_floor = max(1e-3 * sc[P_MAX], lc[L_P_FLOOR])
                dP = 0.0
                if ic[STEPS] > 0:
                    dP = abs(Pn - sc[P]) / max(abs(Pn), abs(sc[P]), P_floor)
                ratio = max(dS / lc[L_DS_MAX], dP / lc[L_DP_MAX], 0.0)
                if ratio > 2.0:
                    reject_res, factor = ratio, max(0.1, 0.8 / ratio)
                elif ic[BROKE] == 0 and nS[N - 1] > lc[L_S_WC]:
                    if dt > lc[L_EVENT]:
                        reject_res, factor = ratio, 0.5
                    else:
                        s0, s1 = S[N - 1], nS[N - 1]
                        frac = (lc[L_S_WC] - s0) / (s1 - s0) if s1 > s0 else 1.0
                        sc[T_BT] = t + frac * dt
                        ic[BROKE] = 1
        if factor > 0.0:
            ic[REJECTED] += 1
            sc[LAST_RES] = reject_res
            sc[DT_PROP] = dt * factor
            continue
        # ---- accept ----
        stored = 0.0
        for i in range(N):
            dzeta = b * (neps[i] - eps[i]) + (npr[i] - p[i]) / M
            stored += V[i] * (phi_star[i] * (nS[i] - S[i]) + nS[i] * dzeta)
        ic[STEPS] += 1
        ic[NEWTON_ITS] += its
        sc[VST] += two_pi_h * stored
        sc[VWP] += dt * two_pi_h * Fw[N]
        sc[VOP] += dt * two_pi_h * (F[N] - Fw[N])
        sc[VOS] += dt * two_pi_h * (Fw[0] - F[0])
        sc[PREV_T], sc[PREV_P] = t, sc[P]
        ic[HAS_PREV] = 1
        pu[:] = u
        pp[:] = p
        pS[:] = S
        u[:] = nu
        p[:] = npr
        S[:] = nS
        eps[:] = neps
        sc[P] = Pn
        sc[T] = t_target if landing else t + dt
        t = sc[T]
        sc[P_MAX] = max(sc[P_MAX], abs(Pn))
        # validity (Simulator._check_validity)
        phi_min = math.inf
        i_phi = 0
        a_max = -1.0
        j_a = 0
        for i in range(N):
            pe = phi + b * eps[i] + p[i] / M
            if pe < phi_min:
                phi_min, i_phi = pe, i
            err = (u[i + 1] - u[i]) / dr[i]
            ett = 0.5 * (u[i + 1] + u[i]) / r[i]
            a = max(max(abs(err), abs(ett)), abs(eps[i]))
            if a > a_max:
                a_max, j_a = a, i
        if phi_min < sc[MIN_PHI]:
            sc[MIN_PHI], sc[MIN_PHI_T], sc[MIN_PHI_R] = phi_min, t, r[i_phi]
        if a_max > sc[MAX_STRAIN]:
            sc[MAX_STRAIN], sc[MAX_STRAIN_T], sc[MAX_STRAIN_R] = a_max, t, r[j_a]
        if a_max > lc[L_STRAIN_LIM] or phi_min < lc[L_PV_LIM]:
            sc[ERR_A], sc[ERR_B], sc[ERR_C], sc[ERR_D] = a_max, r[j_a], phi_min, r[i_phi]
            return OUT_OF_RANGE
        if ic[STEPS] % window == 0:
            floor = (lc[L_T_END] - t) / lc[L_MAX_STEPS]
            if t - sc[T_WINDOW] < window * floor:
                sc[ERR_A], sc[ERR_B] = (t - sc[T_WINDOW]) / window, floor
                return CRAWLING
            sc[T_WINDOW] = t
        k = ic[N_SERIES]
        eps0 = eps[0] + b * (Pn - p[0]) / (lam + 2.0 * G)
        ser_t[k], ser_P[k], ser_dt[k] = t, Pn, dt
        ser_hoop[k] = 2.0 * (lam + G) * eps0 + (1.0 - b) * Pn
        ic[N_SERIES] = k + 1
        growth = lc[L_GROWTH] if ratio <= 0 else min(lc[L_GROWTH], 0.9 / ratio)
        next_dt = dt * growth
        if landing and ratio <= 1.0:
            next_dt = max(next_dt, dt_prop)
        sc[DT_PROP] = next_dt
        if landing:
            return LANDED


_NOTE_DONE = False


def warm_up_note() -> None:
    """Before the first compilation on this machine: one line on stderr (terminals only)."""
    global _NOTE_DONE
    if _NOTE_DONE:
        return
    _NOTE_DONE = True
    try:
        warm = all(Path(f._cache._cache_file._index_path).is_file()
                   for f in (advance, newton))
    except AttributeError:  # numba internals moved: say nothing
        return
    if not warm and sys.stderr.isatty():
        print("photoporo: compiling the numba kernel (first run only, about 10 s; cached)",
              file=sys.stderr)


def constants(sim) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's and the loop's constant arrays for a Simulator (see kernel_numba)."""
    from . import kernel_numba as kn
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
    lc = np.zeros(N_L)
    lc[L_DT_MIN], lc[L_DT_MAX], lc[L_GROWTH] = num.dt_min, num.dt_max, num.dt_growth
    lc[L_DS_MAX], lc[L_DP_MAX], lc[L_P_FLOOR] = num.dS_max, num.dP_rel_max, sim.P_floor
    lc[L_S_WC], lc[L_EVENT], lc[L_MAX_STEPS] = prm.S_wc, EVENT_TIME_TOL, num.max_steps
    lc[L_STRAIN_LIM], lc[L_PV_LIM] = num.strain_limit, num.pore_volume_limit
    lc[L_CONSERVATIVE] = c[kn.C_CONS]
    lc[L_G], lc[L_TWO_PI_H], lc[L_WINDOW] = prm.G, 2 * math.pi * prm.h, CRAWL_WINDOW
    return c, lc


def run_compiled(sim, rec, progress=None, wall0: float = 0.0):
    """Run the Simulator's case with the compiled loop, filling ``rec`` like Simulator.run."""
    import time as _time

    from .errors import ModelValidityError
    from .time_loop import State, gave_up, out_of_range

    num, prm, grid = sim.num, sim.params, sim.grid
    N = grid.cells
    out_times = num.times()
    c, lc = constants(sim)
    lc[L_T_END] = float(out_times[-1])
    st = State(t=0.0, P=0.0, p=np.zeros(N), u=np.zeros(N + 1), S=np.full(N, prm.S_wi),
               eps=np.zeros(N))
    sim._record_output(rec, st)
    sim._record_series(rec, st, 0.0)
    sc = np.zeros(N_SC)
    ic = np.zeros(N_IC, dtype=np.int64)
    sc[DT_PROP], sc[LAST_RES], sc[T_BT] = num.dt_initial, math.nan, math.nan
    sc[MIN_PHI], sc[MAX_STRAIN] = math.inf, 0.0
    ic[BROKE] = 1 if prm.S_wi > prm.S_wc else 0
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
        n = int(ic[N_SERIES])
        rec.series_t.extend(ser[0][:n].tolist())
        rec.series_P.extend(ser[1][:n].tolist())
        rec.series_hoop.extend(ser[2][:n].tolist())
        rec.series_dt.extend(ser[3][:n].tolist())
        ic[N_SERIES] = 0

    def sync():
        rec.steps, rec.rejected_steps = int(ic[STEPS]), int(ic[REJECTED])
        rec.coupling_iterations, rec.newton_iterations = int(ic[STEPS]), int(ic[NEWTON_ITS])
        rec.breakthrough_time = float(sc[T_BT])
        rec.min_phi_eff, rec.min_phi_eff_where = float(sc[MIN_PHI]), (
            float(sc[MIN_PHI_T]), float(sc[MIN_PHI_R]))
        rec.max_abs_strain, rec.max_abs_strain_where = float(sc[MAX_STRAIN]), (
            float(sc[MAX_STRAIN_T]), float(sc[MAX_STRAIN_R]))

    while k_out < len(out_times):
        status = advance(float(out_times[k_out]), sc, ic, p, u, S, eps, pu, pp, pS, c, lc,
                         *geo, ab_static, mech_scale, *ser)
        flush()
        sync()
        t, res = float(sc[T]), float(sc[LAST_RES])
        if status == LANDED:
            sim._record_output(rec, State(t=t, P=float(sc[P]), p=p, u=u, S=S, eps=eps,
                                          V_w_produced=float(sc[VWP]),
                                          V_o_produced=float(sc[VOP]),
                                          V_w_stored=float(sc[VST]),
                                          V_o_system=float(sc[VOS])))
            k_out += 1
        elif status == BELOW_DT_MIN:
            msg = (f"time step {sc[ERR_A]:.3g} s fell below dt_min = {num.dt_min:.3g} s at "
                   f"t = {t:.6g} s; last residual {res:.3g}")
            raise sim.gave_up(msg, rec, t, res)
        elif status == STEP_BUDGET:
            raise sim.gave_up(f"passed the step budget max_steps = {num.max_steps}", rec, t, res)
        elif status == CRAWLING:
            msg = (f"crawling: the mean step of the last {int(lc[L_WINDOW])} steps, "
                   f"{sc[ERR_A]:.3g} s, is below the floor (t_end - t)/max_steps = "
                   f"{sc[ERR_B]:.3g} s")
            raise gave_up(msg, num, t, rec.steps, res, rec.max_abs_strain, rec.min_phi_eff)
        elif status == OUT_OF_RANGE:
            raise out_of_range(num, t, rec.steps, float(sc[ERR_A]), float(sc[ERR_B]),
                               float(sc[ERR_C]), float(sc[ERR_D]))
        elif status == STORAGE:
            msg = (f"the Biot pore volume phi + b eps_kk + p/M = {sc[ERR_A]:.3g} <= 0 at "
                   f"r = {sc[ERR_B]:.4g} m, t = {sc[ERR_C]:.4g} s: the linear small-strain model "
                   "is invalid here (water_storage='paper' keeps integrating it)")
            raise ModelValidityError(msg)
        if num.max_wall_s is not None and _time.perf_counter() - wall0 > num.max_wall_s:
            msg = f"passed the wall-time budget max_wall_s = {num.max_wall_s:g} s"
            raise sim.gave_up(msg, rec, t, res)
        if progress is not None:
            progress(t)
    return rec
