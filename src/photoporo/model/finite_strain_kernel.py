"""Compiled kernels of the finite-strain step: residual, analytic Jacobian, Newton.

The equations, unknowns x = [P, y_0, p_0, S_0, ...] (y = u / s_u) and scaled rows of
:class:`.finite_strain.FiniteStrainNewton` (the numpy reference, whose docstring states them);
only the Jacobian differs: analytic here (cell kinematics, skeleton, porosity, permeability,
face geometry, upwind mobilities), coloured forward differences there. Upwind directions and
the injection and outlet inflow flags are frozen during a Newton iteration in both.

An iteration is three passes over one work array ``wk`` (rows ``W_*``, allocated once a run
by the caller): :func:`cells`, :func:`residual`, and :func:`jacobian` unless the iterate has
converged; divisions by the geometry are products with its reciprocals (``geo``, rows ``G_*``).
The band (5 sub-, 5 super-diagonals: a fluid row reaches u_{i-1..i+2} through the face
distances and the harmonic permeability, so the linear kernel's 3 x 3 block ``btsolve`` does
not apply) is solved by :func:`.band_numba.band_solve_work`.

numba's cache tracks only this file: after a change to :func:`.kernel_numba.mobilities` (the
one compiled Corey law) or to band_numba.py, clear ``__pycache__/*.nbi`` or touch this file.
Skeleton laws: 0 = neo-Hookean, 1 = Ehlers-Eipper; permeability: 0 = constant, 1 = KC.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import kernel_numba as _kn
from .band_numba import KL, KU, WIDTH, band_solve, band_solve_work
from .kernel_numba import mobilities

__all__ = ["KL", "KU", "WIDTH", "band_solve", "newton", "solve_step", "port_hoop"]

# indices into the constants array ``c`` (the Corey entries share kernel_numba's layout)
(F_B, F_M, F_PHI, F_G, F_LAM, F_H, F_SU, F_CHAT, F_QHAT, F_LAMINJ, F_LAMOUT, F_CAV, F_SINFL,
 F_TOL, F_MAXIT, F_PERM, F_KC, F_SKEL, F_JC, N_FCONST) = range(_kn.N_CONST, _kn.N_CONST + 20)
EPS = float(np.finfo(np.float64).eps)
# rows of the geometry array geo (N + 1 columns): X [m], dX, sX = X_i + X_i+1, V0 [m^2],
# ln(X_j / X_c,j-1), ln(X_c,i / X_i), 1/dX, 1/sX [1/m]
G_X, G_DX, G_SX, G_V0, G_LL, G_LR, G_IDX, G_ISX, N_GEO = range(9)
# rows of the work array wk (N + 1 columns): current radii, phi_L, k/k0, A, N; 5 cell
# derivatives (dJ/du_a, dJ/du_b, dk/du_a, dk/du_b, dk/dp), dA and dN (d/du_a, d/du_b, d/dp);
# face conductance and its 5 derivatives (d/du_k-1, d/du_k, d/du_k+1, d/dp_k-1, d/dp_k),
# total and water mobility and their derivatives, pressure drop; the old phi_L, the
# reciprocal row scales, a face's round-off flux scale
(W_R, W_PHIL, W_KF, W_A, W_NN, W_CD, W_DA, W_DN, W_G, W_DG, W_LM, W_LWM, W_DLM, W_DLWM, W_DPF,
 W_PHIO, W_IWS, W_FF, N_WORK) = (0, 1, 2, 3, 4, 5, 10, 13, 16, 17, 22, 23, 24, 25, 26, 27, 28,
                                 29, 30)


@njit(cache=True, error_model="numpy")
def kirchhoff(J, iJ, c):
    """tau(J) and dtau/dJ [Pa] (as hyperelastic.kirchhoff_volumetric); iJ = 1/J."""
    lam = c[F_LAM]
    if c[F_SKEL] == 0.0:  # neo-Hookean: tau = Lambda ln J
        return lam * math.log(J), lam * iJ
    Jc = c[F_JC]  # Ehlers-Eipper: tau = Lambda (1 - J_c) J (J - 1) / (J - J_c)
    a, idd = lam * (1.0 - Jc), 1.0 / (J - Jc)
    return a * J * (J - 1.0) * idd, a * (J * J - 2.0 * J * Jc + Jc) * (idd * idd)


@njit(cache=True, error_model="numpy")
def skeleton(lr, lt, p, c):
    """P_rR, P_tT [Pa] and their partial derivatives (as hyperelastic.piola_total*)."""
    G, b = c[F_G], c[F_B]
    J = lr * lt
    ilr, ilt = 1.0 / lr, 1.0 / lt
    tau, dtau = kirchhoff(J, ilr * ilt, c)
    bp = b * p
    PrR = G * (lr - ilr) + tau * ilr - bp * lt
    PtT = G * (lt - ilt) + tau * ilt - bp * lr
    m = J * dtau - tau
    ilr2, ilt2 = ilr * ilr, ilt * ilt
    return (PrR, PtT, G * (1.0 + ilr2) + m * ilr2, dtau - bp, -b * lt,
            dtau - bp, G * (1.0 + ilt2) + m * ilt2, -b * lr)


@njit(cache=True, error_model="numpy")
def cells(x, c, geo, wk, J):
    """Per cell: current radii, stretches, J, phi_L, k/k0, A, N and their derivatives."""
    N = J.size
    b, M, G, s_u, phi0, kc = c[F_B], c[F_M], c[F_G], c[F_SU], c[F_PHI], c[F_KC]
    iM = 1.0 / M
    X, idX, isX = geo[G_X], geo[G_IDX], geo[G_ISX]
    r, phiL, kf = wk[W_R], wk[W_PHIL], wk[W_KF]
    A, Nn, cd, dA, dN = wk[W_A], wk[W_NN], wk[W_CD:], wk[W_DA:], wk[W_DN:]
    r[N] = X[N]
    for i in range(N):
        r[i] = X[i] + x[1 + 3 * i] * s_u
    for i in range(N):
        li, ti = (r[i + 1] - r[i]) * idX[i], (r[i + 1] + r[i]) * isX[i]
        Ji = li * ti
        J[i] = Ji
        iJ = 1.0 / Ji
        pi = x[2 + 3 * i]
        phiL[i] = phi0 + b * (Ji - 1.0) + pi * iM
        nn = phiL[i] * iJ
        dJa = -ti * idX[i] + li * isX[i]
        dJb = ti * idX[i] + li * isX[i]
        if c[F_PERM] == 0.0:
            kf[i], dk = 1.0, 0.0
        else:  # Kozeny-Carman k = kc n^3 / (1 - n)^2, dk/dn = k (3/n + 2/(1 - n))
            iom = 1.0 / (1.0 - nn)
            q = kc * nn * nn * (iom * iom)
            kf[i] = q * nn
            dk = q * (3.0 + 2.0 * nn * iom)
        dkJ = dk * (b - nn) * iJ  # dk/dJ
        cd[0, i], cd[1, i] = dJa, dJb
        cd[2, i], cd[3, i] = dkJ * dJa, dkJ * dJb
        cd[4, i] = dk * iJ * iM
        PrR, PtT, a11, a12, a13, a21, a22, a23 = skeleton(li, ti, pi, c)
        A[i] = PrR + 2.0 * G * (ti - 1.0)
        Nn[i] = PrR - PtT - 2.0 * G * (li - ti)
        Alr, Alt = a11, a12 + 2.0 * G
        Nlr, Nlt = a11 - a21 - 2.0 * G, a12 - a22 + 2.0 * G
        dA[0, i] = -Alr * idX[i] + Alt * isX[i]
        dA[1, i] = Alr * idX[i] + Alt * isX[i]
        dA[2, i] = a13
        dN[0, i] = -Nlr * idX[i] + Nlt * isX[i]
        dN[1, i] = Nlr * idX[i] + Nlt * isX[i]
        dN[2, i] = a13 - a23


@njit(cache=True, error_model="numpy")
def residual(x, P_old, r0_old, S_old, up, inj_in, out_in, dt, store, inj_scale, c, geo, wk,
             R, F, Fw):
    """Faces (conductance g = r k_face / dist and its derivatives, upwind mobilities, fluxes
    F, Fw and their round-off scale) and the scaled residual R, after :func:`cells`.

    Returns the injection face's conductance g_0 lambda_0 [m^2/(Pa s)] and the injection
    row's scale (``inj_scale`` <= 0: computed here).
    """
    N = S_old.size
    G, H = c[F_G], c[F_H]
    X, V0, log_left, log_right = geo[G_X], geo[G_V0], geo[G_LL], geo[G_LR]
    r, kf, phiL, A, Nn, cd = wk[W_R], wk[W_KF], wk[W_PHIL], wk[W_A], wk[W_NN], wk[W_CD:]
    g, dg, lm, lwm, dlm, dlwm = wk[W_G], wk[W_DG:], wk[W_LM], wk[W_LWM], wk[W_DLM], wk[W_DLWM]
    dpf, phiL_old, iws, ff = wk[W_DPF], wk[W_PHIO], wk[W_IWS], wk[W_FF]
    g0l = 0.0
    for k in range(N + 1):
        if k == 0:
            dist = 0.5 * (r[1] - r[0])
            dd0, dd1, dd2 = 0.0, -0.5, 0.5
            kface, wL, wR = kf[0], 0.0, 1.0
        elif k == N:
            dist = 0.5 * (r[N] - r[N - 1])
            dd0, dd1, dd2 = -0.5, 0.5, 0.0
            kface, wL, wR = kf[N - 1], 1.0, 0.0
        else:
            dist = 0.5 * (r[k + 1] - r[k - 1])
            dd0, dd1, dd2 = -0.5, 0.0, 0.5
            i2 = 1.0 / (kf[k - 1] + kf[k])
            kface = 2.0 * kf[k - 1] * kf[k] * i2
            i2 *= i2
            wL, wR = 2.0 * kf[k] * kf[k] * i2, 2.0 * kf[k - 1] * kf[k - 1] * i2
        idist = 1.0 / dist
        a_k = r[k] * idist
        g[k] = a_k * kface
        a_d = -g[k] * idist
        dk0 = wL * cd[2, k - 1] if k >= 1 else 0.0
        dk1 = (wL * cd[3, k - 1] if k >= 1 else 0.0) + (wR * cd[2, k] if k < N else 0.0)
        dk2 = wR * cd[3, k] if k < N else 0.0
        dg[0, k] = a_k * dk0 + a_d * dd0
        dg[1, k] = a_k * dk1 + a_d * dd1 + kface * idist
        dg[2, k] = a_k * dk2 + a_d * dd2
        dg[3, k] = a_k * wL * cd[4, k - 1] if k >= 1 else 0.0
        dg[4, k] = a_k * wR * cd[4, k] if k < N else 0.0
        pl, pr = (x[0] if k == 0 else x[2 + 3 * (k - 1)]), (x[2 + 3 * k] if k < N else 0.0)
        dpf[k] = pl - pr
        lw_, lo_, dlw_, dlo_ = mobilities(x[3 + 3 * up[k]], c)
        lm[k], lwm[k], dlm[k], dlwm[k] = lw_ + lo_, lw_, dlw_ + dlo_, dlw_
        if k == 0:
            lam_inj = c[F_LAMINJ]
            if lam_inj >= 0.0:
                lm[0], dlm[0] = lam_inj, 0.0
                if inj_in:
                    lwm[0], dlwm[0] = lam_inj, 0.0
                else:
                    tot = lw_ + lo_
                    lwm[0] = lam_inj * lw_ / tot
                    dlwm[0] = lam_inj * (dlw_ * lo_ - lw_ * dlo_) / (tot * tot)
            elif inj_in:
                lwm[0], dlwm[0] = lm[0], dlm[0]
            g0l = g[0] * lm[0]
        if k == N and not out_in:
            lm[N], lwm[N], dlm[N], dlwm[N] = c[F_LAMOUT], 0.0, 0.0, 0.0
        F[k] = g[k] * lm[k] * dpf[k]
        Fw[k] = g[k] * lwm[k] * dpf[k]
        # round-off scale of the flux, |F_k / dp_k| (|p_left| + |p_right|), F_k / dp_k = g lm
        ff[k] = abs(g[k] * lm[k]) * (abs(pl) + abs(pr)) if dpf[k] != 0.0 else 0.0
    if inj_scale <= 0.0:
        inj_scale = dt * g0l + store * c[F_CHAT]
    P = x[0]
    R[0] = (dt * F[0] - dt * c[F_QHAT] + store * (c[F_CHAT] * (P - P_old) + c[F_CAV] * 0.5 * (
        r[0] * r[0] - r0_old * r0_old))) / inj_scale
    iH = 1.0 / H
    for i in range(N):
        w = iws[i]
        R[2 + 3 * i] = (store * V0[i] * (phiL[i] - phiL_old[i]) + dt * (F[i + 1] - F[i])) * w
        R[3 + 3 * i] = (store * V0[i] * (phiL[i] * x[3 + 3 * i] - phiL_old[i] * S_old[i])
                        + dt * (Fw[i + 1] - Fw[i])) * w
        if i == 0:
            Rm = A[0] - 2.0 * G * (r[0] - X[0]) / X[0] + Nn[0] * log_right[0] + r[0] / X[0] * P
        else:
            Rm = A[i] - A[i - 1] + Nn[i - 1] * log_left[i - 1] + Nn[i] * log_right[i]
        R[1 + 3 * i] = Rm * iH
    return g0l, inj_scale


@njit(cache=True, error_model="numpy")
def _add(ab, i, j, v):
    ab[i, j - i + KL] += v


@njit(cache=True, error_model="numpy")
def jacobian(x, up, dt, store, inj_scale, c, geo, wk, ab):
    """The Jacobian of the scaled residual into the row-wise band ab, after :func:`residual`."""
    N = up.size - 1
    b, M, G, H, s_u, cav = c[F_B], c[F_M], c[F_G], c[F_H], c[F_SU], c[F_CAV]
    X, V0, log_left, log_right = geo[G_X], geo[G_V0], geo[G_LL], geo[G_LR]
    r, phiL, cd, dA, dN, g = wk[W_R], wk[W_PHIL], wk[W_CD:], wk[W_DA:], wk[W_DN:], wk[W_G]
    dg, lm, lwm, dlm, dlwm, dpf, iws = (wk[W_DG:], wk[W_LM], wk[W_LWM], wk[W_DLM], wk[W_DLWM],
                                        wk[W_DPF], wk[W_IWS])
    ab[:, :] = 0.0
    iH = 1.0 / H
    suH = s_u * iH
    # mechanics rows: cell cc = i - 1, i enters row iu(i) with weights (on A, on N)
    for i in range(N):
        row = 1 + 3 * i
        for cc in range(max(i - 1, 0), i + 1):
            wa, wn = (1.0, log_right[i]) if cc == i else (-1.0, log_left[i - 1])
            _add(ab, row, 1 + 3 * cc, (wa * dA[0, cc] + wn * dN[0, cc]) * suH)
            if cc + 1 < N:
                _add(ab, row, 4 + 3 * cc, (wa * dA[1, cc] + wn * dN[1, cc]) * suH)
            _add(ab, row, 2 + 3 * cc, (wa * dA[2, cc] + wn * dN[2, cc]) * iH)
    _add(ab, 1, 1, (-2.0 * G + x[0]) / X[0] * suH)
    _add(ab, 1, 0, r[0] / X[0] * iH)
    # storage
    iinj = 1.0 / inj_scale
    _add(ab, 0, 0, store * c[F_CHAT] * iinj)
    _add(ab, 0, 1, store * cav * r[0] * s_u * iinj)
    iM = 1.0 / M
    for i in range(N):
        w = store * V0[i] * iws[i]
        ip, iS, iu = 2 + 3 * i, 3 + 3 * i, 1 + 3 * i
        Si = x[iS]
        _add(ab, ip, iu, w * b * cd[0, i] * s_u)
        _add(ab, ip, ip, w * iM)
        _add(ab, iS, iu, w * Si * b * cd[0, i] * s_u)
        _add(ab, iS, ip, w * Si * iM)
        _add(ab, iS, iS, w * phiL[i])
        if i + 1 < N:
            _add(ab, ip, iu + 3, w * b * cd[1, i] * s_u)
            _add(ab, iS, iu + 3, w * Si * b * cd[1, i] * s_u)
    # fluxes: dF_k = lm dp dg + g lm d(dp) + g dlm dp dS_up, into the rows of cells k-1, k
    for k in range(N + 1):
        for phase in range(2):
            lam = lm[k] if phase == 0 else lwm[k]
            dlam = dlm[k] if phase == 0 else dlwm[k]
            for side in range(2):
                if side == 0:  # the left cell k - 1 gains + dt F_k (face 0: the port row)
                    if k == 0:
                        if phase == 1:
                            continue
                        row, wgt = 0, dt * iinj
                    else:
                        row, wgt = 1 + phase + 3 * (k - 1) + 1, dt * iws[k - 1]
                else:  # the right cell k loses dt F_k
                    if k == N:
                        continue
                    row, wgt = 1 + phase + 3 * k + 1, -dt * iws[k]
                cu = lam * dpf[k] * wgt
                cus = cu * s_u
                for m in range(3):
                    j = k - 1 + m
                    if 0 <= j < N:
                        _add(ab, row, 1 + 3 * j, cus * dg[m, k])
                glw = g[k] * lam * wgt
                if k >= 1:
                    _add(ab, row, 2 + 3 * (k - 1), cu * dg[3, k] + glw)
                else:
                    _add(ab, row, 0, glw)
                if k < N:
                    _add(ab, row, 2 + 3 * k, cu * dg[4, k] - glw)
                if dlam != 0.0:
                    _add(ab, row, 3 + 3 * up[k], g[k] * dlam * dpf[k] * wgt)


@njit(cache=True, error_model="numpy")
def admissible(x, c, geo):
    """lambda_r, lambda_t > 0, J > J_c and 0 < phi_L < J in every cell (as the reference;
    c[F_JC] is 0 for the neo-Hookean law)."""
    N = (x.size - 1) // 3
    s_u, b, phi0, iM, Jc = c[F_SU], c[F_B], c[F_PHI], 1.0 / c[F_M], c[F_JC]
    X, idX, isX = geo[G_X], geo[G_IDX], geo[G_ISX]
    for i in range(N):
        ra = X[i] + x[1 + 3 * i] * s_u
        rb = X[i + 1] + (x[4 + 3 * i] * s_u if i + 1 < N else 0.0)
        lr, lt = (rb - ra) * idX[i], (rb + ra) * isX[i]
        if not (lr > 0.0 and lt > 0.0):
            return False
        J = lr * lt
        phiL = phi0 + b * (J - 1.0) + x[2 + 3 * i] * iM
        if not (phiL > 0.0 and phiL < J and J > Jc):
            return False
    return True


@njit(cache=True, error_model="numpy")
def newton(x, P_old, r0_old, S_old, dt, steady, fixed_S, c, geo, wk, ab, R, xn, up, ext, F, Fw,
           J):
    """Newton's method on one step from the iterate x (in place; ``wk[W_PHIO]``: the old phi_L;
    R, xn, up, ext: work vectors), with the convergence test, safeguards and backtracking of
    FiniteStrainNewton.solve. Returns (iterations, residual, converged).
    """
    N = S_old.size
    n = 3 * N + 1
    store = 0.0 if steady else 1.0
    V0, phiL_old, iws, ff = geo[G_V0], wk[W_PHIO], wk[W_IWS], wk[W_FF]
    for i in range(N):
        iws[i] = 1.0 / (V0[i] * max(phiL_old[i], 1e-3))  # 1 / the reference's wscale
    S_infl, tol, maxit = c[F_SINFL], c[F_TOL], int(c[F_MAXIT])
    res, res_prev, it = np.inf, np.inf, 0
    while True:
        up[0], up[N] = 0, N - 1
        for k in range(1, N):
            up[k] = k - 1 if x[2 + 3 * (k - 1)] - x[2 + 3 * k] >= 0.0 else k
        inj_in, out_in = x[0] - x[2] >= 0.0, x[2 + 3 * (N - 1)] >= 0.0
        cells(x, c, geo, wk, J)
        _, inj_scale = residual(x, P_old, r0_old, S_old, up, inj_in, out_in, dt, store, -1.0,
                                c, geo, wk, R, F, Fw)
        # the unscaled residual norm of the reference, and the round-off floor of the fluxes
        res = abs(R[0]) * inj_scale * iws[0]
        floor = 0.0
        for i in range(N):
            res = max(res, abs(R[2 + 3 * i]), abs(R[1 + 3 * i]))
            if not fixed_S:
                res = max(res, abs(R[3 + 3 * i]))
            floor = max(floor, dt * (ff[i] + ff[i + 1]) * iws[i])
        floor *= 16.0 * EPS
        if it > 0 and (res <= max(tol, floor) or (res <= max(100.0 * tol, 10.0 * floor)
                                                  and res > 0.5 * res_prev)):
            return it, res, True
        res_prev = res
        if it == maxit or not np.isfinite(res):
            return it, res, False
        jacobian(x, up, dt, store, inj_scale, c, geo, wk, ab)
        for i in range(n):
            R[i] = -R[i]
        if fixed_S:  # S rows become S = S_old and no other row depends on S
            for i in range(N):
                iS = 3 + 3 * i
                for j in range(max(0, iS - KL), min(n, iS + KU + 1)):
                    ab[iS, j - iS + KL] = 0.0
                    ab[j, iS - j + KL] = 0.0
                ab[iS, KL] = 1.0
                R[iS] = 0.0
        if band_solve_work(ab, R, ext) != 0:
            return it, res, False
        for i in range(N):
            iS = 3 + 3 * i
            S = x[iS]
            S_new = S + min(max(R[iS], -0.2), 0.2)
            if (S - S_infl) * (S_new - S_infl) < 0.0:
                S_new = S_infl
            R[iS] = min(max(S_new, 0.0), 1.0) - S
        ok = False
        for _ in range(30):  # backtrack into the admissible set
            for i in range(n):
                xn[i] = x[i] + R[i]
            if admissible(xn, c, geo):
                ok = True
                break
            for i in range(n):
                R[i] *= 0.5
        if not ok:
            return it, res, False
        for i in range(n):
            x[i] = xn[i]
        it += 1


@njit(cache=True, error_model="numpy")
def port_hoop(lt, P_inj, guess, c):
    """Cauchy hoop effective stress [Pa] at the deformed port, as FiniteStrainStepper.hoop_at_port.

    lambda_r from the traction condition P_rR(lambda_r, lambda_t, P_inj) = -lambda_t P_inj
    (Newton on the monotone scalar equation, kept above J_c / lambda_t); NaN if it fails.
    """
    lo = c[F_JC] / lt
    lr = guess if guess > lo else max(1.0, 2.0 * lo)
    for _ in range(60):
        PrR, _, d, _, _, _, _, _ = skeleton(lr, lt, P_inj, c)
        step = -(PrR + lt * P_inj) / d
        while lr + step <= lo:
            step *= 0.5
        lr += step
        if abs(step) <= 1e-14 * lr:
            break
    if not np.isfinite(lr):
        return np.nan
    J = lr * lt
    return (c[F_G] * (lt * lt - 1.0) + kirchhoff(J, 1.0 / J, c)[0]) / J


@njit(cache=True, error_model="numpy")
def solve_step(P_old, u_old, p_old, S_old, gP, gu, gp, gS, has_guess, dt, steady, fixed_S,
               c, geo, wk, ab, vec, iw, u, p, S, F, Fw, J):
    """One step from the old state and a guess, in one call (CompiledFiniteStrainNewton.solve):
    packing, the old fluid content, :func:`newton`, unpacking into u, p, S. ``wk``, ``ab``,
    ``vec`` (3, 3N + 1) and ``iw`` (4N + 2, int64) are work arrays. Returns (P_inj,
    iterations, residual, converged, the port's hoop effective stress [Pa] (:func:`port_hoop`),
    min_i min(n_i, 1 - n_i) of the current porosity n = phi_L/J).
    """
    N = S_old.size
    s_u, b, phi0, iM = c[F_SU], c[F_B], c[F_PHI], 1.0 / c[F_M]
    X, dX, sX, idX, isX = geo[G_X], geo[G_DX], geo[G_SX], geo[G_IDX], geo[G_ISX]
    phiL_old = wk[W_PHIO]
    for i in range(N):
        lr = (dX[i] + u_old[i + 1] - u_old[i]) * idX[i]
        lt = (sX[i] + u_old[i + 1] + u_old[i]) * isX[i]
        phiL_old[i] = phi0 + b * (lr * lt - 1.0) + p_old[i] * iM
    x, R, xn = vec[0], vec[1], vec[2]
    for attempt in range(2):
        use_guess = has_guess and attempt == 0
        x[0] = gP if use_guess else P_old
        for i in range(N):
            x[1 + 3 * i] = (gu[i] if use_guess else u_old[i]) / s_u
            x[2 + 3 * i] = gp[i] if use_guess else p_old[i]
            x[3 + 3 * i] = gS[i] if use_guess else S_old[i]
        if not use_guess or admissible(x, c, geo):
            break
    it, res, ok = newton(x, P_old, X[0] + u_old[0], S_old, dt, steady, fixed_S, c, geo, wk, ab,
                         R, xn, iw[:N + 1], iw[N + 1:], F, Fw, J)
    for i in range(N):
        u[i] = x[1 + 3 * i] * s_u
        p[i] = x[2 + 3 * i]
        S[i] = x[3 + 3 * i]
    u[N] = 0.0
    hoop, margin = np.nan, np.nan
    if ok:
        hoop = port_hoop(1.0 + u[0] / X[0], x[0], 1.0 + (u[1] - u[0]) / dX[0], c)
        phiL, margin = wk[W_PHIL], np.inf
        for i in range(N):
            nn = phiL[i] / J[i]
            margin = min(margin, nn, 1.0 - nn)
    else:
        F[:] = 0.0
        Fw[:] = 0.0
    return x[0], it, res, ok, hoop, margin
