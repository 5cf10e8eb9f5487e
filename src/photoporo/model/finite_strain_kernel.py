"""Compiled kernels of the finite-strain step: residual, analytic Jacobian, banded LU, Newton.

The same discrete equations as :class:`.finite_strain.FiniteStrainNewton` (the numpy
reference, whose docstring states them), the same unknowns x = [P, y_0, p_0, S_0, ...] with
y = u / s_u, and the same scaled rows; only the Jacobian differs: here it is assembled from
the analytic derivatives of every term (cell kinematics, skeleton law, porosity and
permeability, face geometry, upwind mobilities), where the reference takes coloured forward
differences. The upwind directions, the injection and outlet inflow flags are frozen during
one Newton iteration in both (as the reference's ``kw``).

The Jacobian has 5 sub- and 5 super-diagonals (a mechanics row couples u_{i-1..i+1} and
p_{i-1..i}; a fluid row, through the current face distances and the harmonic permeability,
u_{i-1..i+2}): it is solved by a banded LU with threshold partial pivoting
(:func:`band_solve`, O(n kl ku) without interchanges). The linear kernel's
block-tridiagonal ``btsolve`` cannot be reused: it takes 3 x 3 blocks of one cell, and the
finite-strain fluid rows reach two cells ahead.

The Corey mobilities are :func:`.kernel_numba.mobilities` (one compiled copy of the law).
numba's cache tracks only this file: after a change to that function, clear the cache
(``__pycache__/*.nbi``) or touch this file.

Skeleton laws (:mod:`.hyperelastic`): 0 = neo-Hookean, 1 = Ehlers-Eipper; permeability
laws: 0 = constant, 1 = Kozeny-Carman.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import kernel_numba as _kn
from .band_numba import KL, KU, WIDTH, band_solve
from .kernel_numba import mobilities

# indices into the constants array ``c`` (the Corey entries share kernel_numba's layout)
(F_B, F_M, F_PHI, F_G, F_LAM, F_H, F_SU, F_CHAT, F_QHAT, F_LAMINJ, F_LAMOUT, F_CAV, F_SINFL,
 F_TOL, F_MAXIT, F_PERM, F_KC, F_SKEL, F_JC, N_FCONST) = range(_kn.N_CONST, _kn.N_CONST + 20)
EPS = float(np.finfo(np.float64).eps)


@njit(cache=True, error_model="numpy")
def skeleton(lr, lt, p, c):
    """P_rR, P_tT [Pa] and their partial derivatives (as hyperelastic.piola_total*)."""
    G, lam, b = c[F_G], c[F_LAM], c[F_B]
    J = lr * lt
    if c[F_SKEL] == 0.0:  # neo-Hookean: tau = Lambda ln J
        tau, dtau = lam * math.log(J), lam / J
    else:  # Ehlers-Eipper: tau = Lambda (1 - J_c) J (J - 1) / (J - J_c)
        Jc = c[F_JC]
        a = lam * (1.0 - Jc)
        d = J - Jc
        tau = a * J * (J - 1.0) / d
        dtau = a * (J * J - 2.0 * J * Jc + Jc) / (d * d)
    PrR = G * (lr - 1.0 / lr) + tau / lr - b * p * lt
    PtT = G * (lt - 1.0 / lt) + tau / lt - b * p * lr
    m = J * dtau - tau
    return (PrR, PtT, G * (1.0 + 1.0 / (lr * lr)) + m / (lr * lr), dtau - b * p, -b * lt,
            dtau - b * p, G * (1.0 + 1.0 / (lt * lt)) + m / (lt * lt), -b * lr)


@njit(cache=True, error_model="numpy")
def _add(ab, i, j, v):
    ab[i, j - i + KL] += v


@njit(cache=True, error_model="numpy")
def assemble(x, P_old, r0_old, phiL_old, S_old, up, inj_in, out_in, dt, store, inj_scale,
             wscale, c, X, dX, sX, V0, log_left, log_right, R, ab, F, Fw, J):
    """Scaled residual R, its Jacobian ab (row-wise band), face fluxes F, Fw, J per cell.

    Returns the injection face's conductance g_0 lambda_0 [m^2/(Pa s)] (the row scale).
    ``inj_scale`` <= 0: the residual only (the row scale is then computed and used).
    """
    N = S_old.size
    b, M, G, H, s_u = c[F_B], c[F_M], c[F_G], c[F_H], c[F_SU]
    phi0 = c[F_PHI]
    r = np.empty(N + 1)
    r[N] = X[N]
    for i in range(N):
        r[i] = X[i] + x[1 + 3 * i] * s_u
    # ---- cells: kinematics, porosity, permeability, skeleton and their derivatives
    lr = np.empty(N)
    lt = np.empty(N)
    phiL = np.empty(N)
    kf = np.empty(N)
    cd = np.empty((N, 9))  # dJ/du_a, dJ/du_b, dkf/du_a, dkf/du_b, dkf/dp, then mech derivs
    A = np.empty(N)
    Nn = np.empty(N)
    dA = np.empty((N, 3))  # d/du_a, d/du_b, d/dp
    dN = np.empty((N, 3))
    for i in range(N):
        lr[i] = (r[i + 1] - r[i]) / dX[i]
        lt[i] = (r[i + 1] + r[i]) / sX[i]
        Ji = lr[i] * lt[i]
        J[i] = Ji
        pi = x[2 + 3 * i]
        phiL[i] = phi0 + b * (Ji - 1.0) + pi / M
        nn = phiL[i] / Ji
        dJa = -lt[i] / dX[i] + lr[i] / sX[i]
        dJb = lt[i] / dX[i] + lr[i] / sX[i]
        if c[F_PERM] == 0.0:
            kf[i], dk = 1.0, 0.0
        else:
            kf[i] = c[F_KC] * nn * nn * nn / ((1.0 - nn) * (1.0 - nn))
            dk = kf[i] * (3.0 / nn + 2.0 / (1.0 - nn))
        dndJ = (b - nn) / Ji
        cd[i, 0], cd[i, 1] = dJa, dJb
        cd[i, 2], cd[i, 3] = dk * dndJ * dJa, dk * dndJ * dJb
        cd[i, 4] = dk / (M * Ji)
        PrR, PtT, a11, a12, a13, a21, a22, a23 = skeleton(lr[i], lt[i], pi, c)
        A[i] = PrR + 2.0 * G * (lt[i] - 1.0)
        Nn[i] = PrR - PtT - 2.0 * G * (lr[i] - lt[i])
        Alr, Alt = a11, a12 + 2.0 * G
        Nlr, Nlt = a11 - a21 - 2.0 * G, a12 - a22 + 2.0 * G
        dA[i, 0] = -Alr / dX[i] + Alt / sX[i]
        dA[i, 1] = Alr / dX[i] + Alt / sX[i]
        dA[i, 2] = a13
        dN[i, 0] = -Nlr / dX[i] + Nlt / sX[i]
        dN[i, 1] = Nlr / dX[i] + Nlt / sX[i]
        dN[i, 2] = a13 - a23
    # ---- faces: conductance g = r k_face / dist and its derivatives
    g = np.empty(N + 1)
    dg = np.zeros((N + 1, 5))  # d/du_{k-1}, d/du_k, d/du_{k+1}, d/dp_{k-1}, d/dp_k
    for k in range(N + 1):
        if k == 0:
            dist = 0.5 * (r[1] - r[0])
            dd0, dd1, dd2 = 0.0, -0.5, 0.5
        elif k == N:
            dist = 0.5 * (r[N] - r[N - 1])
            dd0, dd1, dd2 = -0.5, 0.5, 0.0
        else:
            dist = 0.5 * (r[k + 1] - r[k - 1])
            dd0, dd1, dd2 = -0.5, 0.0, 0.5
        if k == 0:
            kface, wL, wR = kf[0], 0.0, 1.0
        elif k == N:
            kface, wL, wR = kf[N - 1], 1.0, 0.0
        else:
            s = kf[k - 1] + kf[k]
            kface = 2.0 * kf[k - 1] * kf[k] / s
            wL, wR = 2.0 * kf[k] * kf[k] / (s * s), 2.0 * kf[k - 1] * kf[k - 1] / (s * s)
        g[k] = r[k] * kface / dist
        a_k, a_d = r[k] / dist, -g[k] / dist
        dk0 = wL * cd[k - 1, 2] if k >= 1 else 0.0
        dk1 = (wL * cd[k - 1, 3] if k >= 1 else 0.0) + (wR * cd[k, 2] if k < N else 0.0)
        dk2 = wR * cd[k, 3] if k < N else 0.0
        dg[k, 0] = a_k * dk0 + a_d * dd0
        dg[k, 1] = a_k * dk1 + a_d * dd1 + kface / dist
        dg[k, 2] = a_k * dk2 + a_d * dd2
        dg[k, 3] = a_k * wL * cd[k - 1, 4] if k >= 1 else 0.0
        dg[k, 4] = a_k * wR * cd[k, 4] if k < N else 0.0
    # ---- residual
    cav = c[F_CAV]
    g0l = 0.0
    lm = np.empty(N + 1)
    lwm = np.empty(N + 1)
    dlm = np.empty(N + 1)
    dlwm = np.empty(N + 1)
    dpf = np.empty(N + 1)
    for k in range(N + 1):
        dpf[k] = (x[0] if k == 0 else x[2 + 3 * (k - 1)]) - (x[2 + 3 * k] if k < N else 0.0)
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
    if inj_scale <= 0.0:
        inj_scale = dt * g0l + store * c[F_CHAT]
    P = x[0]
    R[0] = (dt * F[0] - dt * c[F_QHAT] + store * (c[F_CHAT] * (P - P_old) + cav * 0.5 * (
        r[0] * r[0] - r0_old * r0_old))) / inj_scale
    for i in range(N):
        w = 1.0 / wscale[i]
        R[2 + 3 * i] = (store * V0[i] * (phiL[i] - phiL_old[i]) + dt * (F[i + 1] - F[i])) * w
        R[3 + 3 * i] = (store * V0[i] * (phiL[i] * x[3 + 3 * i] - phiL_old[i] * S_old[i])
                        + dt * (Fw[i + 1] - Fw[i])) * w
        if i == 0:
            Rm = A[0] - 2.0 * G * (r[0] - X[0]) / X[0] + Nn[0] * log_right[0] + r[0] / X[0] * P
        else:
            Rm = A[i] - A[i - 1] + Nn[i - 1] * log_left[i - 1] + Nn[i] * log_right[i]
        R[1 + 3 * i] = Rm / H
    # ---- Jacobian
    ab[:, :] = 0.0
    # mechanics rows: cell c enters row iu(i) with weights (on A, on N)
    for i in range(N):
        row = 1 + 3 * i
        for side in range(2):
            if side == 0:
                cc, wa, wn = i, 1.0, log_right[i]
            else:
                if i == 0:
                    continue
                cc, wa, wn = i - 1, -1.0, log_left[i - 1]
            _add(ab, row, 1 + 3 * cc, (wa * dA[cc, 0] + wn * dN[cc, 0]) * s_u / H)
            if cc + 1 < N:
                _add(ab, row, 4 + 3 * cc, (wa * dA[cc, 1] + wn * dN[cc, 1]) * s_u / H)
            _add(ab, row, 2 + 3 * cc, (wa * dA[cc, 2] + wn * dN[cc, 2]) / H)
    _add(ab, 1, 1, (-2.0 * G + P) / X[0] * s_u / H)
    _add(ab, 1, 0, r[0] / X[0] / H)
    # storage
    _add(ab, 0, 0, store * c[F_CHAT] / inj_scale)
    _add(ab, 0, 1, store * cav * r[0] * s_u / inj_scale)
    for i in range(N):
        w = store * V0[i] / wscale[i]
        ip, iS, iu = 2 + 3 * i, 3 + 3 * i, 1 + 3 * i
        Si = x[iS]
        _add(ab, ip, iu, w * b * cd[i, 0] * s_u)
        _add(ab, ip, ip, w / M)
        _add(ab, iS, iu, w * Si * b * cd[i, 0] * s_u)
        _add(ab, iS, ip, w * Si / M)
        _add(ab, iS, iS, w * phiL[i])
        if i + 1 < N:
            _add(ab, ip, iu + 3, w * b * cd[i, 1] * s_u)
            _add(ab, iS, iu + 3, w * Si * b * cd[i, 1] * s_u)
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
                        row, wgt = 0, dt / inj_scale
                    else:
                        row, wgt = 1 + phase + 3 * (k - 1) + 1, dt / wscale[k - 1]
                else:  # the right cell k loses dt F_k
                    if k == N:
                        continue
                    row, wgt = 1 + phase + 3 * k + 1, -dt / wscale[k]
                cu = lam * dpf[k] * wgt
                for m in range(3):
                    j = k - 1 + m
                    if 0 <= j < N:
                        _add(ab, row, 1 + 3 * j, cu * dg[k, m] * s_u)
                if k >= 1:
                    _add(ab, row, 2 + 3 * (k - 1), cu * dg[k, 3] + g[k] * lam * wgt)
                else:
                    _add(ab, row, 0, g[k] * lam * wgt)
                if k < N:
                    _add(ab, row, 2 + 3 * k, cu * dg[k, 4] - g[k] * lam * wgt)
                if dlam != 0.0:
                    _add(ab, row, 3 + 3 * up[k], g[k] * dlam * dpf[k] * wgt)
    return g0l, inj_scale


@njit(cache=True, error_model="numpy")
def admissible(x, c, X, dX, sX):
    """lambda_r, lambda_t > 0, J > J_c and 0 < phi_L < J in every cell (as the reference;
    c[F_JC] is 0 for the neo-Hookean law)."""
    N = (x.size - 1) // 3
    s_u, b, M, phi0 = c[F_SU], c[F_B], c[F_M], c[F_PHI]
    for i in range(N):
        ra = X[i] + x[1 + 3 * i] * s_u
        rb = X[i + 1] + (x[4 + 3 * i] * s_u if i + 1 < N else 0.0)
        lr, lt = (rb - ra) / dX[i], (rb + ra) / sX[i]
        if not (lr > 0.0 and lt > 0.0):
            return False
        J = lr * lt
        phiL = phi0 + b * (J - 1.0) + x[2 + 3 * i] / M
        if not (phiL > 0.0 and phiL < J and J > c[F_JC]):
            return False
    return True


@njit(cache=True, error_model="numpy")
def newton(x, P_old, r0_old, phiL_old, S_old, dt, steady, fixed_S, c, X, dX, sX, V0,
           log_left, log_right, F, Fw, J):
    """Newton's method on one step from the iterate x (updated in place).

    Convergence, safeguards and backtracking as FiniteStrainNewton.solve. Returns
    (iterations, residual, converged).
    """
    N = S_old.size
    n = 3 * N + 1
    store = 0.0 if steady else 1.0
    wscale = np.empty(N)
    for i in range(N):
        wscale[i] = V0[i] * max(phiL_old[i], 1e-3)
    R = np.empty(n)
    ab = np.empty((n, WIDTH))
    up = np.empty(N + 1, np.int64)
    x_new = np.empty(n)
    S_infl = c[F_SINFL]
    tol = c[F_TOL]
    maxit = int(c[F_MAXIT])
    res, res_prev = np.inf, np.inf
    it = 0
    while True:
        dp0 = x[0] - x[2]
        up[0], up[N] = 0, N - 1
        for k in range(1, N):
            up[k] = k - 1 if x[2 + 3 * (k - 1)] - x[2 + 3 * k] >= 0.0 else k
        inj_in, out_in = dp0 >= 0.0, x[2 + 3 * (N - 1)] >= 0.0
        g0l, inj_scale = assemble(x, P_old, r0_old, phiL_old, S_old, up, inj_in, out_in, dt,
                                  store, -1.0, wscale, c, X, dX, sX, V0, log_left, log_right,
                                  R, ab, F, Fw, J)
        # the unscaled residual norm of the reference, and the round-off floor of the fluxes
        res = abs(R[0]) * inj_scale / wscale[0]
        floor = 0.0
        for i in range(N):
            res = max(res, abs(R[2 + 3 * i]), abs(R[1 + 3 * i]))
            if not fixed_S:
                res = max(res, abs(R[3 + 3 * i]))
        for k in range(N):  # faces k and k + 1 around cell k
            fl = 0.0
            for kk in range(k, k + 2):
                pl = x[0] if kk == 0 else x[2 + 3 * (kk - 1)]
                pr = x[2 + 3 * kk] if kk < N else 0.0
                d = pl - pr
                if d != 0.0:
                    fl += abs(F[kk] / d) * (abs(pl) + abs(pr))
            floor = max(floor, dt * fl / wscale[k])
        floor *= 16.0 * EPS
        if it > 0 and (res <= max(tol, floor) or (res <= max(100.0 * tol, 10.0 * floor)
                                                  and res > 0.5 * res_prev)):
            return it, res, True
        res_prev = res
        if it == maxit or not np.isfinite(res):
            return it, res, False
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
        if band_solve(ab, R) != 0:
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
                x_new[i] = x[i] + R[i]
            if admissible(x_new, c, X, dX, sX):
                ok = True
                break
            for i in range(n):
                R[i] *= 0.5
        if not ok:
            return it, res, False
        x[:] = x_new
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
    G, lam = c[F_G], c[F_LAM]
    J = lr * lt
    if c[F_SKEL] == 0.0:
        tau = lam * math.log(J)
    else:
        tau = lam * (1.0 - c[F_JC]) * J * (J - 1.0) / (J - c[F_JC])
    return (G * (lt * lt - 1.0) + tau) / J


@njit(cache=True, error_model="numpy")
def solve_step(P_old, u_old, p_old, S_old, gP, gu, gp, gS, has_guess, dt, steady, fixed_S,
               c, X, dX, sX, V0, log_left, log_right, u, p, S, F, Fw, J):
    """One step from the old state and a guess: packing, the old fluid content, :func:`newton`,
    unpacking into u, p, S (as CompiledFiniteStrainNewton.solve, in one call).

    Returns (P_inj, iterations, residual, converged).
    """
    N = S_old.size
    s_u, b, M, phi0 = c[F_SU], c[F_B], c[F_M], c[F_PHI]
    phiL_old = np.empty(N)
    for i in range(N):
        lr = (dX[i] + u_old[i + 1] - u_old[i]) / dX[i]
        lt = (sX[i] + u_old[i + 1] + u_old[i]) / sX[i]
        phiL_old[i] = phi0 + b * (lr * lt - 1.0) + p_old[i] / M
    x = np.empty(3 * N + 1)
    for attempt in range(2):
        use_guess = has_guess and attempt == 0
        x[0] = gP if use_guess else P_old
        for i in range(N):
            x[1 + 3 * i] = (gu[i] if use_guess else u_old[i]) / s_u
            x[2 + 3 * i] = gp[i] if use_guess else p_old[i]
            x[3 + 3 * i] = gS[i] if use_guess else S_old[i]
        if not use_guess or admissible(x, c, X, dX, sX):
            break
    it, res, ok = newton(x, P_old, X[0] + u_old[0], phiL_old, S_old, dt, steady, fixed_S, c,
                         X, dX, sX, V0, log_left, log_right, F, Fw, J)
    for i in range(N):
        u[i] = x[1 + 3 * i] * s_u
        p[i] = x[2 + 3 * i]
        S[i] = x[3 + 3 * i]
    u[N] = 0.0
    if not ok:
        F[:] = 0.0
        Fw[:] = 0.0
    return x[0], it, res, ok
