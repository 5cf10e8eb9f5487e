"""The compiled (numba) Newton solve of the implicit step: residual, Jacobian, block solve.

The Newton iteration of the fully implicit step (residual, Jacobian, linear solve) solves the
same discrete equations, with the same unknown ordering, scaling, safeguards and convergence
test, as :mod:`.coupled` (the numpy reference, ``engine="numpy"``), written as loops so that
numba compiles them (``@njit(cache=True)``: compiled once per machine, then loaded from the
cache). The step loop is not here: it is the one controller's (:mod:`.controller`), which calls
:func:`newton` once per step attempt through :class:`.engine_numba.NumbaNewton`. The Corey laws
are :func:`photoporo.constitutive.corey` itself, compiled.

numba's cache is invalidated by a change of the file that holds the cached function only, so
the compiled code of the callees here (and of ``constitutive.corey``, which :func:`newton`
inlines) is refreshed when this file changes; after editing ``corey`` alone, touch this file
(tests/model/test_engines.py would show the stale kernel as a disagreement of the engines).

The Jacobian is assembled into the transposed ("Fortran-ordered") band of the numpy engine's
layout, ``abT[j, KL + KU + i - j]`` = a[i, j], and solved as what it is, a block-tridiagonal
matrix of 3 x 3 blocks (u_i, p_i, S_i) bordered by P_inj (:func:`btsolve`, block Thomas with
partial pivoting inside the blocks): O(N) and a third of the work of a banded LU. The numpy
engine solves the same matrix with LAPACK's banded LU (partial pivoting across the band);
the two agree to within the conditioning of the matrix (tests/model/test_engines.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..constitutive import corey

KL = KU = 4
KV = KL + KU  # a[i, j] -> abT[j, KV + i - j]
NB = 2 * KL + KU + 1

# indices into the constants array ``c``
(C_B, C_M, C_G, C_H, C_SU, C_CHAT, C_QHAT, C_LAMINJ, C_LAMOUT, C_SINFL, C_TOL, C_MAXIT,
 C_CW, C_CO, C_SWC, C_SRO, C_AW, C_AO, N_CONST) = range(19)

EPS = float(np.finfo(np.float64).eps)


_corey = njit(cache=True, error_model="numpy")(corey)  # the one Corey law, compiled


def workspace(N: int) -> tuple:
    """The work arrays of :func:`newton` for N cells: (work (9, N + 1), up (N + 1,) int64,
    rhs (3N + 1,), abT (3N + 1, NB), Xw (N, 3, 3), yw (N, 3), aug (3, 7))."""
    n = 3 * N + 1
    return (np.empty((9, N + 1)), np.empty(N + 1, dtype=np.int64), np.empty(n),
            np.empty((n, NB)), np.empty((N, 3, 3)), np.empty((N, 3)), np.empty((3, 7)))


@njit(cache=True, error_model="numpy")
def mobilities(S, c):
    """lambda_w, lambda_o and their derivatives at one saturation (constitutive.corey)."""
    S_wc, S_ro = c[C_SWC], c[C_SRO]
    krw, dkrw = _corey((S - S_wc) / (1.0 - S_wc), c[C_AW])
    kro, dkro = _corey(1.0 - S / (1.0 - S_ro), c[C_AO])
    cw, co = c[C_CW], c[C_CO]
    return cw * krw, co * kro, cw * dkrw / (1.0 - S_wc), -co * dkro / (1.0 - S_ro)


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
def newton(dt, P_old, u_old, p_old, S_old, eps_old, phi_star, P, u, p, S, c, V, rn, Gf,
           ab_static, mech_scale, F, Fw, eps, dz, work, up, rhs, abT, Xw, yw, aug):
    """One backward-Euler step by Newton's method, from the iterate (P, u, p, S), in place.

    Returns (P, iterations, residual, converged); u, p, S, the face fluxes F, Fw, the
    volumetric strain eps and the change of fluid content dz = b d eps + dp/M hold the result.
    The work arrays come from :func:`workspace`: allocated once per run, not per step, and no
    ``np.empty`` inside the kernel (each of its shapes is another function for numba to compile
    on the first run).
    """
    N = p.size
    b, M, G, H, s_u = c[C_B], c[C_M], c[C_G], c[C_H], c[C_SU]
    c_hat, Q_hat, S_infl, tol = c[C_CHAT], c[C_QHAT], c[C_SINFL], c[C_TOL]
    max_it = int(c[C_MAXIT])
    cell_option = c[C_LAMINJ] < 0.0
    Rp, Rw, wscale, dp, lt = work[0], work[1], work[2], work[3], work[4]
    dlt, lw, dlw, p_abs = work[5], work[6], work[7], work[8]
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
        if btsolve(abT, rhs, N, Xw, yw, aug) != 0:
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
    # a[i, j] is abT[j, KV + i - j]; loops, not a slice copy (whose shape check alone costs
    # numba seconds of compilation)
    for j in range(abT.shape[0]):
        for d in range(NB):
            abT[j, d] = ab_static[j, d]
    g0 = dt * Gf[0]
    abT[0, KV] += (g0 * lt[0] + c[C_CHAT]) / inj_scale
    abT[2, KV - 2] -= g0 * lt[0] / inj_scale
    if cell_option:
        abT[3, KV - 3] += g0 * dlt[0] * dp[0] / inj_scale
    for i in range(N):
        w = 1.0 / wscale[i]
        ip, iS, iu = 2 + 3 * i, 3 + 3 * i, 1 + 3 * i
        abT[ip, KV] += V[i] / M * w  # (ip, ip)
        abT[iu, KV + 1] -= b * rn[i] * s_u * w  # (ip, iu)
        abT[iS, KV] += V[i] * (phi_star[i] + dz[i]) * w  # (iS, iS)
        abT[ip, KV + 1] += V[i] * S[i] / M * w  # (iS, ip)
        abT[iu, KV + 2] -= S[i] * b * rn[i] * s_u * w  # (iS, iu)
        if i + 1 < N:
            abT[iu + 3, KV - 2] += b * rn[i + 1] * s_u * w  # (ip, iu + 3)
            abT[iu + 3, KV - 1] += S[i] * b * rn[i + 1] * s_u * w  # (iS, iu + 3)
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
                j = 2 + 3 * L
                abT[j, KV + r - j] += coef * w
                if k < N:
                    j = 2 + 3 * k
                    abT[j, KV + r - j] -= coef * w
                j = 3 + 3 * L if up[k] == L else (3 + 3 * k if up[k] == k and k < N else -1)
                if j >= 0:
                    abT[j, KV + r - j] += der * w
            if k < N:  # right cell k loses dt F_k
                r = (2 if phase == 0 else 3) + 3 * k
                w = 1.0 / wscale[k]
                j = 0 if k == 0 else 2 + 3 * (k - 1)
                abT[j, KV + r - j] -= coef * w
                j = 2 + 3 * k
                abT[j, KV + r - j] += coef * w
                j = 3 + 3 * k if up[k] == k else (3 + 3 * (k - 1) if k >= 1 and up[k] == k - 1
                                                  else -1)
                if j >= 0:
                    abT[j, KV + r - j] -= der * w


@njit("float64(float64[:, ::1], int64, int64)", cache=True, error_model="numpy")
def _band(abT, i, j):  # the signature: one compilation, none per literal index
    d = KV + i - j
    if d < KL or d >= NB:  # outside the band (rows 0..KL-1 hold the LU's fill-in)
        return 0.0
    return abT[j, d]


@njit(cache=True, error_model="numpy")
def btsolve(abT, b, N, X, y, aug):
    """Solve the Newton system (band abT, right-hand side b, overwritten by the solution).

    The unknowns are P_inj and one block (u_i, p_i, S_i) per cell; the Jacobian is block
    tridiagonal with 3 x 3 blocks once P_inj, which couples only to the first cell, is
    eliminated (its row is scaled to a unit diagonal). Block Thomas algorithm with partial
    pivoting inside each diagonal block: ~100 flops per cell, a third of the band LU's.
    ``X`` (N, 3, 3), ``y`` (N, 3) and ``aug`` (3, 7) are work arrays. Returns 0, or k + 1 if
    the diagonal block of cell k is singular.
    """
    a00 = abT[0, KV]
    if a00 == 0.0:
        return -1
    b0 = b[0]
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
