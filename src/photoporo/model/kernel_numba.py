"""Compiled (numba) Newton iteration of the fully implicit step: residual, Jacobian, banded LU.

The same discrete equations, unknown ordering, scaling, safeguards and convergence test as
:mod:`.coupled` (the numpy reference, ``engine="numpy"``), written as loops so that numba
compiles them (``@njit(cache=True)``: compiled once per machine, then loaded from the cache).
The Jacobian is assembled straight into the transposed (Fortran-ordered) band of
:mod:`.banded`. Constants are passed in one float array, indexed by the names below.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .banded import gbsv

KL = KU = 4
KV = KL + KU  # a[i, j] -> abT[j, KV + i - j]
NB = 2 * KL + KU + 1

# indices into the constants array ``c``
(C_B, C_M, C_G, C_H, C_SU, C_CHAT, C_QHAT, C_LAMINJ, C_LAMOUT, C_SINFL, C_TOL, C_MAXIT,
 C_CW, C_CO, C_SWC, C_SRO, C_AW, C_AO, C_PHI, C_LAM, C_CONS, N_CONST) = range(22)

EPS = float(np.finfo(np.float64).eps)


@njit(cache=True)
def mobilities(S, c):
    """lambda_w, lambda_o and their derivatives at one saturation (Corey, as constitutive.py)."""
    S_wc, S_ro, a_w, a_o = c[C_SWC], c[C_SRO], c[C_AW], c[C_AO]
    s = (S - S_wc) / (1.0 - S_wc)
    sc = min(max(s, 0.0), 1.0)
    krw = sc**a_w
    dkrw = a_w * sc ** (a_w - 1.0) / (1.0 - S_wc) if 0.0 < s < 1.0 else 0.0
    s = 1.0 - S / (1.0 - S_ro)
    sc = min(max(s, 0.0), 1.0)
    kro = sc**a_o
    dkro = -a_o * sc ** (a_o - 1.0) / (1.0 - S_ro) if 0.0 < s < 1.0 else 0.0
    cw, co = c[C_CW], c[C_CO]
    return cw * krw, co * kro, cw * dkrw, co * dkro


@njit(cache=True)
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


@njit(cache=True)
def _add(abT, i, j, v):
    abT[j, KV + i - j] += v


@njit(cache=True)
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
        if gbsv(abT, KL, KU, rhs) != 0:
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


@njit(cache=True)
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
