"""All the compiled (numba) code of ``engine="numba"``: banded LU, Newton step, step loop.

The Newton iteration of the fully implicit step (residual, Jacobian, banded LU) solves the same
discrete equations, with the same unknown ordering, scaling, safeguards and convergence test,
as :mod:`.coupled` (the numpy reference, ``engine="numpy"``), written as loops so that numba
compiles them (``@njit(cache=True)``: compiled once per machine, then loaded from the cache).
:func:`advance` is a line-by-line transcription of :meth:`.time_loop.Simulator.run` for
``coupling="implicit"``. The Python side (constants, records, errors) is :mod:`.engine_numba`.

Everything compiled lives in this one module on purpose: numba's cache is invalidated by a
change of the file that holds the cached function only, so a caller cached in another module
would keep running the old code of an edited callee.

The Jacobian is assembled into the transposed ("Fortran-ordered") band of the numpy engine's
layout, ``abT[j, KL + KU + i - j]`` = a[i, j], and solved as what it is, a block-tridiagonal
matrix of 3 x 3 blocks (u_i, p_i, S_i) bordered by P_inj (:func:`btsolve`, block Thomas with
partial pivoting inside the blocks): O(N) and a third of the work of a banded LU. The numpy
engine solves the same matrix with LAPACK's banded LU (partial pivoting across the band);
the two agree to round-off (tests/model/test_engines.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

PAUSE_STEPS = 2000  # attempts between returns to Python (progress, wall-time budget)
KL = KU = 4
KV = KL + KU  # a[i, j] -> abT[j, KV + i - j]
NB = 2 * KL + KU + 1

# indices into the constants array ``c``
(C_B, C_M, C_G, C_H, C_SU, C_CHAT, C_QHAT, C_LAMINJ, C_LAMOUT, C_SINFL, C_TOL, C_MAXIT,
 C_CW, C_CO, C_SWC, C_SRO, C_AW, C_AO, C_PHI, C_LAM, C_CONS, N_CONST) = range(22)

EPS = float(np.finfo(np.float64).eps)


@njit(cache=True, error_model="numpy")
def _pow(x, a):
    """x**a, by multiplication for the small whole exponents of the usual Corey laws."""
    if a == 0.0:
        return 1.0
    if a == 1.0:
        return x
    if a == 2.0:
        return x * x
    if a == 3.0:
        return x * x * x
    if a == 4.0:
        x2 = x * x
        return x2 * x2
    return x**a


@njit(cache=True, error_model="numpy")
def mobilities(S, c):
    """lambda_w, lambda_o and their derivatives at one saturation (Corey, as constitutive.py)."""
    S_wc, S_ro, a_w, a_o = c[C_SWC], c[C_SRO], c[C_AW], c[C_AO]
    s = (S - S_wc) / (1.0 - S_wc)
    if s >= 1.0:
        krw, dkrw = 1.0, 0.0
    elif s > 0.0:
        t = _pow(s, a_w - 1.0)
        krw, dkrw = t * s, a_w * t / (1.0 - S_wc)
    else:
        krw, dkrw = 0.0, 0.0
    s = 1.0 - S / (1.0 - S_ro)
    if s >= 1.0:
        kro, dkro = 1.0, 0.0
    elif s > 0.0:
        t = _pow(s, a_o - 1.0)
        kro, dkro = t * s, -a_o * t / (1.0 - S_ro)
    else:
        kro, dkro = 0.0, 0.0
    cw, co = c[C_CW], c[C_CO]
    return cw * krw, co * kro, cw * dkrw, co * dkro


@njit(cache=True, error_model="numpy")
def faces(P, p, S, c, Gf, dp, up, lt, dlt, lw, dlw, F, Fw, p_abs):
    """Face pressure drops, upwind cells, mobilities, fluxes (as CoupledNewton._faces)."""
    N = p.size
    dp[0] = P - p[0]
    for k in range(1, N):
        dp[k] = p[k - 1] - p[k]
    dp[N] = p[N - 1]
    up[0] = 0
    for k in range(1, N):
        up[k] = k - 1 if dp[k] >= 0.0 else k
    up[N] = N - 1
    for k in range(N + 1):
        a, b_, da, db = mobilities(S[up[k]], c)
        lw[k], dlw[k] = a, da
        lt[k], dlt[k] = a + b_, da + db
    lam_inj = c[C_LAMINJ]
    if lam_inj >= 0.0:  # injection face carries the injected water's mobility
        if dp[0] < 0.0:  # backflow into the port carries the first cell's water fraction
            a, b_, da, db = mobilities(S[0], c)
            t0 = a + b_
            f = a / t0
            df = (da * b_ - a * db) / (t0 * t0)
            lw[0], dlw[0] = lam_inj * f, lam_inj * df
        else:
            lw[0], dlw[0] = lam_inj, 0.0
        lt[0], dlt[0] = lam_inj, 0.0
    elif dp[0] >= 0.0:
        lw[0], dlw[0] = lt[0], dlt[0]
    if dp[N] < 0.0:  # backflow at R brings oil from outside
        lt[N], dlt[N], lw[N], dlw[N], up[N] = c[C_LAMOUT], 0.0, 0.0, 0.0, -1
    for k in range(N + 1):
        F[k] = Gf[k] * lt[k] * dp[k]
        Fw[k] = Gf[k] * lw[k] * dp[k]
    p_abs[0] = abs(P) + abs(p[0])
    for k in range(1, N):
        p_abs[k] = abs(p[k - 1]) + abs(p[k])
    p_abs[N] = abs(p[N - 1])


@njit(cache=True, error_model="numpy")
def _add(abT, i, j, v):
    abT[j, KV + i - j] += v


@njit(cache=True, error_model="numpy")
def newton(dt, P_old, u_old, p_old, S_old, eps_old, phi_star, P, u, p, S, c, V, rn, Gf,
           ab_static, mech_scale, F, Fw):
    """One backward-Euler step by Newton's method, from the iterate (P, u, p, S), in place.

    Returns (P, iterations, residual, converged); u, p, S, F, Fw hold the result.
    """
    N = p.size
    n = 3 * N + 1
    b, M, G, H, s_u = c[C_B], c[C_M], c[C_G], c[C_H], c[C_SU]
    c_hat, Q_hat, S_infl, tol = c[C_CHAT], c[C_QHAT], c[C_SINFL], c[C_TOL]
    max_it = int(c[C_MAXIT])
    cell_option = c[C_LAMINJ] < 0.0
    eps = np.empty(N)
    dz = np.empty(N)
    Rp = np.empty(N)
    Rw = np.empty(N)
    wscale = np.empty(N)
    dp = np.empty(N + 1)
    up = np.empty(N + 1, dtype=np.int64)
    lt = np.empty(N + 1)
    dlt = np.empty(N + 1)
    lw = np.empty(N + 1)
    dlw = np.empty(N + 1)
    p_abs = np.empty(N + 1)
    rhs = np.empty(n)
    abT = np.empty((n, NB))
    Xw = np.empty((N, 3, 3))
    yw = np.empty((N, 3))
    for i in range(N):
        wscale[i] = V[i] * max(phi_star[i], 1e-3)
    res = math.inf
    res_prev = math.inf
    it = 0
    for it in range(max_it + 1):
        for i in range(N):
            eps[i] = (rn[i + 1] * u[i + 1] - rn[i] * u[i]) / V[i]
            dz[i] = b * (eps[i] - eps_old[i]) + (p[i] - p_old[i]) / M
        faces(P, p, S, c, Gf, dp, up, lt, dlt, lw, dlw, F, Fw, p_abs)
        R_inj = dt * F[0] + c_hat * (P - P_old) - dt * Q_hat
        res = 0.0
        floor = 0.0
        bad = False
        for i in range(N):
            Rp[i] = V[i] * dz[i] + dt * (F[i + 1] - F[i])
            Rw[i] = V[i] * (phi_star[i] * (S[i] - S_old[i]) + S[i] * dz[i]) + dt * (
                Fw[i + 1] - Fw[i])
            a = max(abs(Rp[i]) / wscale[i], abs(Rw[i]) / wscale[i])
            if not a <= math.inf:  # NaN
                bad = True
            res = max(res, a)
            fl = dt * (Gf[i + 1] * lt[i + 1] * p_abs[i + 1] + Gf[i] * lt[i] * p_abs[i])
            floor = max(floor, fl / wscale[i])
        if bad:
            res = math.nan
        floor *= 16 * EPS
        inj_scale = dt * Gf[0] * lt[0] + c_hat
        if it > 0 and (res <= max(tol, floor) or (
                res <= max(100.0 * tol, 10 * floor) and res > 0.5 * res_prev)):
            return P, it, res, True
        res_prev = res
        if it == max_it or not math.isfinite(res):
            break
        # right-hand side, interleaved [P, u_0, p_0, S_0, u_1, ...]
        rhs[0] = -(R_inj / inj_scale)
        for i in range(N):
            if i == 0:
                Rm = H * eps[0] - b * p[0] - 2.0 * G * u[0] / rn[0] + P
            else:
                Rm = H * (eps[i] - eps[i - 1]) - b * (p[i] - p[i - 1])
            rhs[1 + 3 * i] = -(Rm / mech_scale[i])
            rhs[2 + 3 * i] = -(Rp[i] / wscale[i])
            rhs[3 + 3 * i] = -(Rw[i] / wscale[i])
        _jacobian(abT, ab_static, dt, S, dz, phi_star, c, V, rn, Gf, dp, up, lt, dlt, lw, dlw,
                  inj_scale, wscale, cell_option)
        if btsolve(abT, rhs, N, Xw, yw) != 0:
            break
        P = P + rhs[0]
        for i in range(N):
            u[i] += rhs[1 + 3 * i] * s_u
            p[i] = p[i] + rhs[2 + 3 * i]
            dS = min(max(rhs[3 + 3 * i], -0.2), 0.2)
            S_new = S[i] + dS
            if (S[i] - S_infl) * (S_new - S_infl) < 0.0:
                S_new = S_infl
            S[i] = min(max(S_new, 0.0), 1.0)
    faces(P, p, S, c, Gf, dp, up, lt, dlt, lw, dlw, F, Fw, p_abs)
    return P, it, res, False


@njit(cache=True, error_model="numpy")
def _jacobian(abT, ab_static, dt, S, dz, phi_star, c, V, rn, Gf, dp, up, lt, dlt, lw, dlw,
              inj_scale, wscale, cell_option):
    """The Jacobian of the scaled residual, as CoupledNewton._jacobian, into the band abT."""
    N = S.size
    b, M, s_u = c[C_B], c[C_M], c[C_SU]
    abT[:, :] = ab_static
    g0 = dt * Gf[0]
    _add(abT, 0, 0, (g0 * lt[0] + c[C_CHAT]) / inj_scale)
    _add(abT, 0, 2, -g0 * lt[0] / inj_scale)
    if cell_option:
        _add(abT, 0, 3, g0 * dlt[0] * dp[0] / inj_scale)
    for i in range(N):
        w = 1.0 / wscale[i]
        ip, iS, iu = 2 + 3 * i, 3 + 3 * i, 1 + 3 * i
        _add(abT, ip, ip, V[i] / M * w)
        _add(abT, ip, iu, -b * rn[i] * s_u * w)
        _add(abT, iS, iS, V[i] * (phi_star[i] + dz[i]) * w)
        _add(abT, iS, ip, V[i] * S[i] / M * w)
        _add(abT, iS, iu, -S[i] * b * rn[i] * s_u * w)
        if i + 1 < N:
            _add(abT, ip, iu + 3, b * rn[i + 1] * s_u * w)
            _add(abT, iS, iu + 3, S[i] * b * rn[i + 1] * s_u * w)
    for k in range(N + 1):
        g = dt * Gf[k]
        for phase in range(2):
            lam = lt[k] if phase == 0 else lw[k]
            dlam = dlt[k] if phase == 0 else dlw[k]
            coef = g * lam
            der = g * dlam * dp[k]
            if k >= 1:  # left cell L = k - 1 gains + dt F_k
                L = k - 1
                r = (2 if phase == 0 else 3) + 3 * L
                w = 1.0 / wscale[L]
                _add(abT, r, 2 + 3 * L, coef * w)
                if k < N:
                    _add(abT, r, 2 + 3 * k, -coef * w)
                if up[k] == L:
                    _add(abT, r, 3 + 3 * L, der * w)
                elif up[k] == k and k < N:
                    _add(abT, r, 3 + 3 * k, der * w)
            if k < N:  # right cell k loses dt F_k
                r = (2 if phase == 0 else 3) + 3 * k
                w = 1.0 / wscale[k]
                _add(abT, r, 0 if k == 0 else 2 + 3 * (k - 1), -coef * w)
                _add(abT, r, 2 + 3 * k, coef * w)
                if up[k] == k:
                    _add(abT, r, 3 + 3 * k, -der * w)
                elif k >= 1 and up[k] == k - 1:
                    _add(abT, r, 3 + 3 * (k - 1), -der * w)


# ---- the step loop ----------------------------------------------------------------------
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


@njit(cache=True, error_model="numpy")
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


# ---- block-tridiagonal LU (3 x 3 blocks of one cell's u, p, S) -------------------------------
@njit(cache=True, error_model="numpy")
def _band(abT, i, j):
    d = KV + i - j
    if d < KL or d >= NB:  # outside the band (rows 0..KL-1 hold the LU's fill-in)
        return 0.0
    return abT[j, d]


@njit(cache=True, error_model="numpy")
def btsolve(abT, b, N, X, y):
    """Solve the Newton system (band abT, right-hand side b, overwritten by the solution).

    The unknowns are P_inj and one block (u_i, p_i, S_i) per cell; the Jacobian is block
    tridiagonal with 3 x 3 blocks once P_inj, which couples only to the first cell, is
    eliminated (its row is scaled to a unit diagonal). Block Thomas algorithm with partial
    pivoting inside each diagonal block: ~100 flops per cell, a third of the band LU's.
    ``X`` (N, 3, 3) and ``y`` (N, 3) are work arrays. Returns 0, or k + 1 if the diagonal block
    of cell k is singular.
    """
    a00 = abT[0, KV]
    if a00 == 0.0:
        return -1
    b0 = b[0]
    aug = np.empty((3, 7))
    for k in range(N):
        c0 = 1 + 3 * k
        for i in range(3):  # diagonal block | upper block | rhs
            for j in range(3):
                aug[i, j] = _band(abT, c0 + i, c0 + j)
                aug[i, 3 + j] = _band(abT, c0 + i, c0 + 3 + j) if k + 1 < N else 0.0
            aug[i, 6] = b[c0 + i]
        if k == 0:  # eliminate P_inj (column 0) with its own row
            for i in range(3):
                ci = _band(abT, 1 + i, 0) / a00
                if ci != 0.0:
                    for j in range(3):
                        aug[i, j] -= ci * _band(abT, 0, 1 + j)
                    aug[i, 6] -= ci * b0
        else:  # subtract L_k [X_{k-1} | y_{k-1}]
            for i in range(3):
                for m in range(3):
                    lm = _band(abT, c0 + i, c0 - 3 + m)
                    if lm != 0.0:
                        for j in range(3):
                            aug[i, j] -= lm * X[k - 1, m, j]
                        aug[i, 6] -= lm * y[k - 1, m]
        # Gaussian elimination with partial pivoting on the 3 x 3 block, all columns along
        for col in range(3):
            piv = col
            amax = abs(aug[col, col])
            for i in range(col + 1, 3):
                if abs(aug[i, col]) > amax:
                    amax, piv = abs(aug[i, col]), i
            if amax == 0.0:
                return k + 1
            if piv != col:
                for j in range(7):
                    t = aug[col, j]
                    aug[col, j] = aug[piv, j]
                    aug[piv, j] = t
            for i in range(col + 1, 3):
                f = aug[i, col] / aug[col, col]
                if f != 0.0:
                    for j in range(col + 1, 7):
                        aug[i, j] -= f * aug[col, j]
        for j in range(3, 7):  # back substitution: X_k = D^-1 U_k, y_k = D^-1 (...)
            x2 = aug[2, j] / aug[2, 2]
            x1 = (aug[1, j] - aug[1, 2] * x2) / aug[1, 1]
            x0 = (aug[0, j] - aug[0, 1] * x1 - aug[0, 2] * x2) / aug[0, 0]
            if j < 6:
                X[k, 0, j - 3], X[k, 1, j - 3], X[k, 2, j - 3] = x0, x1, x2
            else:
                y[k, 0], y[k, 1], y[k, 2] = x0, x1, x2
    for k in range(N - 1, -1, -1):
        for i in range(3):
            v = y[k, i]
            if k + 1 < N:
                for j in range(3):
                    v -= X[k, i, j] * b[1 + 3 * (k + 1) + j]
            b[1 + 3 * k + i] = v
    s = b0
    for j in range(3):
        s -= _band(abT, 0, 1 + j) * b[1 + j]
    b[0] = s / a00
    return 0
