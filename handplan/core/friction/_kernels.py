"""Compiled kernels of handplan.core.friction: the dual Newton method on plain float64 arrays.

Imported lazily (:mod:`handplan.core.friction._compiled`) on the first solve (importing numba costs ~0.25 s).
The kernels are ``numba.njit(cache=True)``: the first call in a fresh environment compiles them (a few
seconds) and writes the machine code to ``__pycache__`` next to this file; later processes load it. Without
numba the same functions run as plain (slow) Python, so the package still works.

They stay in this one file on purpose: numba invalidates a cached function when *its own* file changes, not
when a jitted function it calls in another file does, so kernels spread over files could keep running
stale code after an edit.

Conventions (see handplan.core.friction.cones): contact coordinates x_i = R_iᵀ f_i / (m g) with R_i's columns
the push direction −n_i and the tangents; the scaled equilibrium A x = b with A's blocks A3[i] (m, d), m = 3
(2D) or 6 (3D); the cone {(s, t): ‖t‖ ≤ μ s}, optionally shifted by a least normal force lo_i
({(s, t): ‖t‖ ≤ μ (s − lo_i)}) and capped at s ≤ cap_i. All tolerances arrive in ``prm``
(indices P_*, filled by handplan.core.friction.solve.newton_params) so that changing a constant in Python
never leaves a stale compiled kernel.

Status codes: OPTIMAL, INFEASIBLE (λ holds the unit Farkas direction), FAILED (``code`` says why),
UNBALANCED (two contacts in 3D: gravity has a moment about the contact line; ``moment`` is returned).
"""

from __future__ import annotations

import math

import numpy as np

from handplan.core._jit import jit as _jit

OPTIMAL, INFEASIBLE, FAILED, UNBALANCED = 0, 1, 2, 3
FAIL_NONE, FAIL_SINGULAR, FAIL_LINESEARCH, FAIL_MAXITER = 0, 1, 2, 3

# indices into the parameter vector prm (filled by handplan.core.friction.solve.newton_params)
(
    P_TOL,
    P_MAX_ITER,
    P_REG,
    P_REG_MIN,
    P_ARMIJO_C,
    P_ARMIJO_MAX,
    P_BT_MIN,
    P_BT_MAX,
    P_RES_DEC,
    P_CERT_TOL,
    P_UNCAPPED,
    P_LINEAR,
    P_EXPAND_MAX,
    P_EQ_TOL,
    P_STALL_TOL,
) = range(15)
N_PARAMS = 15
LM_SHORT_STEP = 0.1  # an accepted step shorter than this fraction of Newton's raises the damping [-]
LM_BOOST = 10.0  # ... by this factor (and a full step lowers it by the same) [-]
LM_BOOST_MAX = 1e12  # ... up to this multiple of the base regularization [-]


# ------------------------------------------------------------------------------------------ the problem


@_jit
def build(p, nrm, rank_deficient):  # noqa: ANN001, ANN201
    """Contact frames R (n, d, d), blocks A3 (n, m, d), (A Aᵀ)⁺ (m, m), null vector y (m,), length L [m].

    For two contacts in 3D, y spans the null space of Aᵀ (wrenches no contact force can produce) and
    (A Aᵀ)⁺ = (A Aᵀ + y yᵀ)⁻¹ − y yᵀ; otherwise y = 0.
    """
    n, d = p.shape
    m = 3 if d == 2 else 6
    R = np.zeros((n, d, d))
    length = 0.0
    for i in range(n):
        r2 = 0.0
        for k in range(d):
            r2 += p[i, k] * p[i, k]
        length = max(length, math.sqrt(r2))
    for i in range(n):
        for k in range(d):
            R[i, k, 0] = -nrm[i, k]
        if d == 2:
            R[i, 0, 1] = -nrm[i, 1]
            R[i, 1, 1] = nrm[i, 0]
        else:
            ax, ay = (1.0, 0.0) if abs(nrm[i, 0]) < 0.9 else (0.0, 1.0)
            dot = ax * nrm[i, 0] + ay * nrm[i, 1]
            t0 = ax - dot * nrm[i, 0]
            t1 = ay - dot * nrm[i, 1]
            t2 = -dot * nrm[i, 2]
            tn = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
            t0, t1, t2 = t0 / tn, t1 / tn, t2 / tn
            R[i, 0, 1], R[i, 1, 1], R[i, 2, 1] = t0, t1, t2
            R[i, 0, 2] = nrm[i, 1] * t2 - nrm[i, 2] * t1
            R[i, 1, 2] = nrm[i, 2] * t0 - nrm[i, 0] * t2
            R[i, 2, 2] = nrm[i, 0] * t1 - nrm[i, 1] * t0
    A3 = np.zeros((n, m, d))
    for i in range(n):
        for j in range(d):
            for k in range(d):
                A3[i, k, j] = R[i, k, j]
            if d == 2:
                A3[i, 2, j] = (p[i, 0] * R[i, 1, j] - p[i, 1] * R[i, 0, j]) / length
            else:
                A3[i, 3, j] = (p[i, 1] * R[i, 2, j] - p[i, 2] * R[i, 1, j]) / length
                A3[i, 4, j] = (p[i, 2] * R[i, 0, j] - p[i, 0] * R[i, 2, j]) / length
                A3[i, 5, j] = (p[i, 0] * R[i, 1, j] - p[i, 1] * R[i, 0, j]) / length
    M = np.zeros((m, m))
    _gram(A3, M)
    y = np.zeros(m)
    if rank_deficient:
        # Aᵀy = 0 ⇔ y_f + (y_τ × p_i)/L = 0 at both contacts: y_τ ∥ u = p_1 − p_0, y_f = −(u × p_0)/L.
        u0, u1, u2 = p[1, 0] - p[0, 0], p[1, 1] - p[0, 1], p[1, 2] - p[0, 2]
        y[0] = -(u1 * p[0, 2] - u2 * p[0, 1]) / length
        y[1] = -(u2 * p[0, 0] - u0 * p[0, 2]) / length
        y[2] = -(u0 * p[0, 1] - u1 * p[0, 0]) / length
        y[3], y[4], y[5] = u0, u1, u2
        yn = math.sqrt((y * y).sum())
        y /= yn
        for a in range(m):
            for c in range(m):
                M[a, c] += y[a] * y[c]
    Minv = np.zeros((m, m))
    L = np.zeros((m, m))
    if not _cholesky(M, L, m, 0.0):
        Minv[:, :] = np.nan
        return R, A3, Minv, y, length
    _chol_inverse(L, Minv, m)
    if rank_deficient:
        for a in range(m):
            for c in range(m):
                Minv[a, c] -= y[a] * y[c]
    return R, A3, Minv, y, length


@_jit
def _cholesky(H, L, m, shift):  # noqa: ANN001, ANN202
    """L Lᵀ = H + shift·I (lower L, in place); False when a pivot is not positive."""
    for j in range(m):
        s = H[j, j] + shift
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return False
        ljj = math.sqrt(s)
        L[j, j] = ljj
        for i in range(j + 1, m):
            t = H[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / ljj
    return True


@_jit
def _chol_solve(L, rhs, out, m):  # noqa: ANN001, ANN202
    for i in range(m):
        t = rhs[i]
        for k in range(i):
            t -= L[i, k] * out[k]
        out[i] = t / L[i, i]
    for i in range(m - 1, -1, -1):
        t = out[i]
        for k in range(i + 1, m):
            t -= L[k, i] * out[k]
        out[i] = t / L[i, i]


@_jit
def _gram(A3, M):  # noqa: ANN001, ANN202
    """M = Σ_i A_i A_iᵀ = A Aᵀ (m, m), in place, from the blocks A3 (n, m, d)."""
    n, m, d = A3.shape
    M[:, :] = 0.0
    for i in range(n):
        for a in range(m):
            for c in range(m):
                s = 0.0
                for j in range(d):
                    s += A3[i, a, j] * A3[i, c, j]
                M[a, c] += s


@_jit
def _chol_inverse(L, out, m):  # noqa: ANN001, ANN202
    """Write (L Lᵀ)⁻¹ into out, column by column."""
    e = np.zeros(m)
    col = np.zeros(m)
    for c in range(m):
        e[:] = 0.0
        e[c] = 1.0
        _chol_solve(L, e, col, m)
        out[:, c] = col


# ------------------------------------------------------------------------------------------ projection


@_jit
def _project(A3, lam, mu, caps, has_caps, lo, uncapped_bound, x, J):  # noqa: ANN001, ANN202
    """X = Π_C(Aᵀλ) (n, d) and its Jacobian blocks J (n, d, d); returns (⟨v, x⟩, ‖x‖², σ bound).

    C_i is cone i shifted by the least normal force: {(s, t): ‖t‖ ≤ μ (s − lo_i)} (lo a (0,) array: no
    shift), then capped at s ≤ cap_i when exceeded; see cones.py. The projection onto a + K is
    a + Π_K(v − a) with a = (lo_i, 0): the shifted problem projects v − a and adds a back (same Jacobian).
    The bound is C's support function σ_C(v) = ⟨v, a⟩ + σ_K'(v), K' the cone capped at cap_i − lo_i.
    """
    n, m, d = A3.shape
    has_lo = lo.shape[0] > 0
    vp = 0.0
    pp = 0.0
    bound = 0.0
    for i in range(n):
        s = 0.0
        a = 0.0
        c = 0.0
        for k in range(m):
            s += A3[i, k, 0] * lam[k]
            a += A3[i, k, 1] * lam[k]
            if d == 3:
                c += A3[i, k, 2] * lam[k]
        a0 = lo[i] if has_lo else 0.0
        sv = s  # the unshifted normal part, for ⟨v, x⟩ and the bound
        s = s - a0  # v − a: project onto the unshifted cone
        for r_ in range(d):
            for c_ in range(d):
                J[i, r_, c_] = 0.0
        r = math.sqrt(a * a + c * c)
        p0 = 0.0
        p1 = 0.0
        p2 = 0.0
        if r <= mu * s and s >= 0.0:  # inside (s ≥ 0 matters for μ = 0: the cone is the ray t = 0, s ≥ 0)
            p0, p1, p2 = s, a, c
            for k in range(d):
                J[i, k, k] = 1.0
        elif mu * r <= -s:
            pass
        else:  # r > 0 here
            k_ = 1.0 / (1.0 + mu * mu)
            al = (s + mu * r) * k_
            ua = a / r
            uc = c / r
            p0, p1, p2 = al, al * mu * ua, al * mu * uc
            cc = al * mu / r
            J[i, 0, 0] = k_
            J[i, 0, 1] = k_ * mu * ua
            J[i, 1, 0] = k_ * mu * ua
            if d == 3:
                J[i, 1, 1] = k_ * mu * mu * ua * ua + cc * (1.0 - ua * ua)
                J[i, 0, 2] = k_ * mu * uc
                J[i, 2, 0] = k_ * mu * uc
                off = (k_ * mu * mu - cc) * ua * uc
                J[i, 1, 2] = off
                J[i, 2, 1] = off
                J[i, 2, 2] = k_ * mu * mu * uc * uc + cc * (1.0 - uc * uc)
            else:
                J[i, 1, 1] = k_ * mu * mu
        if has_caps and p0 > caps[i] - a0:
            cap = caps[i] - a0
            lim = mu * cap
            for r_ in range(d):
                for c_ in range(d):
                    J[i, r_, c_] = 0.0
            if r <= lim:
                p0, p1, p2 = cap, a, c
                for k in range(1, d):
                    J[i, k, k] = 1.0
            elif d == 3:
                ua = a / r
                uc = c / r
                cc = lim / r
                p0, p1, p2 = cap, lim * ua, lim * uc
                J[i, 1, 1] = cc * (1.0 - ua * ua)
                J[i, 1, 2] = -cc * ua * uc
                J[i, 2, 1] = -cc * ua * uc
                J[i, 2, 2] = cc * (1.0 - uc * uc)
            else:
                p0, p1 = cap, (lim if a > 0.0 else -lim)
        p0 += a0  # back to the shifted cone: x = a + Π(v − a)
        x[i, 0] = p0
        x[i, 1] = p1
        if d == 3:
            x[i, 2] = p2
        vp += sv * p0 + a * p1 + c * p2
        pp += p0 * p0 + p1 * p1 + p2 * p2
        if has_caps:
            bound += a0 * sv + (caps[i] - a0) * max(0.0, sv + mu * r)
        else:
            # ‖Π_K(v)‖ of the unshifted cone (Moreau: ⟨v, y⟩ ≤ ‖Π_K(v)‖ ‖y‖ for y in K)
            if r <= mu * sv and sv >= 0.0:
                pk = math.sqrt(sv * sv + r * r)
            elif mu * r <= -sv:
                pk = 0.0
            else:
                pk = (sv + mu * r) / math.sqrt(1.0 + mu * mu)
            bound += a0 * sv + uncapped_bound * pk
    return vp, pp, bound


@_jit
def _residual(A3, x, b, grad):  # noqa: ANN001, ANN202
    """Grad = b − A x; returns ‖grad‖∞."""
    n, m, d = A3.shape
    for k in range(m):
        grad[k] = b[k]
    for i in range(n):
        for k in range(m):
            s = 0.0
            for j in range(d):
                s += A3[i, k, j] * x[i, j]
            grad[k] -= s
    g = 0.0
    for k in range(m):
        g = max(g, abs(grad[k]))
    return g


@_jit
def _dot(a, b):  # noqa: ANN001, ANN202
    s = 0.0
    for k in range(a.shape[0]):
        s += a[k] * b[k]
    return s


# ------------------------------------------------------------------------------------------ Newton


@_jit
def newton(A3, Minv, b, mu, caps, has_caps, lo, lam0, warm, prm, x_out, lam_out):  # noqa: ANN001, ANN201
    """Semismooth Newton on the dual; writes x (n, d) and λ (m,) and returns (status, fail code, iterations).

    On INFEASIBLE, lam_out is the unit certificate direction and x_out is untouched garbage.
    """
    n, m, d = A3.shape
    tol = prm[P_TOL]
    max_iter = int(prm[P_MAX_ITER])
    reg_rel = prm[P_REG]
    reg_min = prm[P_REG_MIN]
    armijo_c = prm[P_ARMIJO_C]
    armijo_max = int(prm[P_ARMIJO_MAX])
    bt_min = prm[P_BT_MIN]
    bt_max = prm[P_BT_MAX]
    res_dec = prm[P_RES_DEC]
    cert_tol = prm[P_CERT_TOL]
    ubound = prm[P_UNCAPPED]
    linear = prm[P_LINEAR]
    expand_max = int(prm[P_EXPAND_MAX])
    stall_tol = prm[P_STALL_TOL]

    lam = np.empty(m)
    if warm:
        lam[:] = lam0
    else:
        for a in range(m):
            s = 0.0
            for c in range(m):
                s += Minv[a, c] * b[c]
            lam[a] = s
    x = np.empty((n, d))
    J = np.empty((n, d, d))
    grad = np.empty(m)
    lam_t = np.empty(m)
    x_t = np.empty((n, d))
    J_t = np.empty((n, d, d))
    grad_t = np.empty(m)
    lam_e = np.empty(m)
    x_e = np.empty((n, d))
    J_e = np.empty((n, d, d))
    H = np.empty((m, m))
    Lc = np.zeros((m, m))
    step = np.empty(m)
    AJ = np.empty((m, d))

    boost = 1.0  # Levenberg–Marquardt factor on reg, raised while steps need heavy backtracking
    vp, pp, bound = _project(A3, lam, mu, caps, has_caps, lo, ubound, x, J)
    lb = _dot(lam, b)
    q = lb - vp + 0.5 * pp
    gnorm = _residual(A3, x, b, grad)
    for it in range(max_iter + 1):
        if gnorm <= tol:
            x_out[:, :] = x
            lam_out[:] = lam
            return OPTIMAL, FAIL_NONE, it
        sep = lb - bound
        lnorm = math.sqrt(_dot(lam, lam))
        if sep > 0.0 and sep > cert_tol * lnorm:
            for a in range(m):
                lam_out[a] = lam[a] / lnorm
            return INFEASIBLE, FAIL_NONE, it
        if it == max_iter:
            break
        # generalized Hessian H = Σ A_i J_i A_iᵀ + reg·I
        H[:, :] = 0.0
        for i in range(n):
            for a in range(m):
                for j in range(d):
                    s = 0.0
                    for k in range(d):
                        s += A3[i, a, k] * J[i, k, j]
                    AJ[a, j] = s
            for a in range(m):
                for c in range(a + 1):
                    s = 0.0
                    for j in range(d):
                        s += AJ[a, j] * A3[i, c, j]
                    H[a, c] += s
        for a in range(m):
            for c in range(a):
                H[c, a] = H[a, c]
        reg = max(reg_min, reg_rel * gnorm) * boost
        ok = _cholesky(H, Lc, m, reg)
        shift = reg
        tries = 0
        while not ok and tries < 8:  # rounding made a pivot non-positive: regularize more
            shift *= 100.0
            tries += 1
            ok = _cholesky(H, Lc, m, shift)
        if not ok:
            return FAILED, FAIL_SINGULAR, it
        _chol_solve(Lc, grad, step, m)
        if not math.isfinite(_dot(step, step)):
            return FAILED, FAIL_SINGULAR, it
        slope = _dot(grad, step)
        tau = 1.0
        accepted = False
        q_t = 0.0
        lb_t = 0.0
        bound_t = 0.0
        gnorm_t = 0.0
        for _ in range(armijo_max):
            for a in range(m):
                lam_t[a] = lam[a] + tau * step[a]
            vp_t, pp_t, bound_t = _project(A3, lam_t, mu, caps, has_caps, lo, ubound, x_t, J_t)
            lb_t = _dot(lam_t, b)
            q_t = lb_t - vp_t + 0.5 * pp_t
            gnorm_t = _residual(A3, x_t, b, grad_t)
            if q_t >= q + armijo_c * tau * slope:
                accepted = True
                break
            # Near the optimum q is flat to rounding; accept a step that shrinks the residual instead.
            if gnorm_t <= res_dec * gnorm:
                accepted = True
                break
            # Backtrack to the maximizer of the parabola through q(0), q'(0) = slope and q(tau), safeguarded.
            drop = slope * tau - (q_t - q)
            t_fit = 0.5 * slope * tau * tau / drop if drop > 0.0 else 0.5 * tau
            tau = min(max(t_fit, bt_min * tau), bt_max * tau)
        if accepted and tau < LM_SHORT_STEP:
            # a near-singular generalized Hessian (a contact on a kink of its cone) made the Newton step far
            # too long: damp the next ones (Levenberg–Marquardt), and relax again after full steps
            boost = min(boost * LM_BOOST, LM_BOOST_MAX)
        elif accepted and tau == 1.0:
            boost = max(1.0, boost / LM_BOOST)
        if gnorm <= stall_tol and (not accepted or gnorm_t > res_dec * gnorm):
            # Stalled within the stall tolerance: at a degenerate optimum (a contact at the apex of its
            # shifted cone, a dual that is not unique) λ runs off along a ray where q is flat and the
            # residual shrinks by ~1 % a step. x = Π(Aᵀλ) is in the cones and balances b to stall_tol:
            # the optimum of a problem whose rhs differs by that much. Keep the smaller-norm dual.
            x_out[:, :] = x
            lam_out[:] = lam
            return OPTIMAL, FAIL_NONE, it
        if not accepted:
            return FAILED, FAIL_LINESEARCH, it
        if tau == 1.0 and q_t - q >= linear * slope:
            # q grows as fast as its slope predicts: a flat (recession) direction, as in an infeasible
            # problem. Expand the step while the increase stays linear, to reach a certificate quickly.
            for _ in range(expand_max):
                for a in range(m):
                    lam_e[a] = lam[a] + 2.0 * tau * step[a]
                vp_e, pp_e, bound_e = _project(A3, lam_e, mu, caps, has_caps, lo, ubound, x_e, J_e)
                lb_e = _dot(lam_e, b)
                q_e = lb_e - vp_e + 0.5 * pp_e
                if q_e - q < linear * 2.0 * tau * slope:
                    break
                tau *= 2.0
                lam_t[:] = lam_e
                x_t[:, :] = x_e
                J_t[:, :, :] = J_e
                lb_t, q_t, bound_t = lb_e, q_e, bound_e
                gnorm_t = _residual(A3, x_t, b, grad_t)
        lam[:] = lam_t
        x[:, :] = x_t
        J[:, :, :] = J_t
        grad[:] = grad_t
        lb, q, bound, gnorm = lb_t, q_t, bound_t, gnorm_t
    return FAILED, FAIL_MAXITER, max_iter


@_jit
def rhs(g, y, rank_deficient, m, b):  # noqa: ANN001, ANN201
    """B = [−ĝ; 0] (projected off the null vector y for two contacts); returns gravity's moment b·y."""
    d = g.shape[0]
    b[:] = 0.0
    for k in range(d):
        b[k] = -g[k]
    if not rank_deficient:
        return 0.0
    mom = _dot(b, y)
    for k in range(m):
        b[k] -= mom * y[k]
    return mom


# ------------------------------------------------------------------------------------------ entry points


@_jit
def solve_one(p, nrm, g, weight, mu, caps, has_caps, lo, rank_deficient, lam0, warm, prm):  # noqa: ANN001, ANN201
    """One full solve from the grasp's raw arrays: build, rhs, Newton and the physical quantities.

    Returns (status, fail code, iterations, f_O (n, d) [N], f_n (n,) [N], f_t (n, d) [N], friction use (n,),
    cost [N²], residual [N; N·m], λ (m,), moment about the contact line (UNBALANCED only)).
    """
    n, d = p.shape
    R, A3, Minv, y, length = build(p, nrm, rank_deficient)
    m = A3.shape[1]
    b = np.empty(m)
    x = np.zeros((n, d))
    lam = np.zeros(m)
    f = np.full((n, d), np.nan)
    fn = np.full(n, np.nan)
    ft = np.full((n, d), np.nan)
    use = np.full(n, np.nan)
    mom = rhs(g, y, rank_deficient, m, b)
    if abs(mom) > prm[P_EQ_TOL]:
        return UNBALANCED, FAIL_NONE, 0, f, fn, ft, use, math.inf, math.nan, lam, mom
    status, code, it = newton(A3, Minv, b, mu, caps, has_caps, lo, lam0, warm, prm, x, lam)
    if status != OPTIMAL:
        return status, code, it, f, fn, ft, use, math.inf, math.nan, lam, mom
    cost, res = physical(R, A3, nrm, x, g, weight, mu, length, f, fn, ft, use)
    return status, code, it, f, fn, ft, use, cost, res, lam, mom


@_jit
def physical(R, A3, nrm, x, g, weight, mu, length, f, fn, ft, use):  # noqa: ANN001, ANN201
    """Fill f_O, f_n, f_t, friction use from contact-frame x (units of m g); return (cost [N²], residual)."""
    n, m, d = A3.shape
    cost = 0.0
    for i in range(n):
        xt2 = 0.0
        for k in range(d):
            s = 0.0
            for j in range(d):
                s += R[i, k, j] * x[i, j]
            f[i, k] = s * weight
            cost += x[i, k] * x[i, k]
            if k > 0:
                xt2 += x[i, k] * x[i, k]
        fn[i] = x[i, 0] * weight
        for k in range(d):
            ft[i, k] = f[i, k] + fn[i] * nrm[i, k]
        den = mu * x[i, 0]
        use[i] = math.sqrt(xt2) / den if den > 0.0 else 0.0
    w = np.zeros(m)
    for i in range(n):
        for k in range(m):
            for j in range(d):
                w[k] += A3[i, k, j] * x[i, j]
    for k in range(d):
        w[k] += g[k]
    r2 = 0.0
    for k in range(m):
        v = w[k] * weight * (length if k >= d else 1.0)
        r2 += v * v
    return cost * weight * weight, math.sqrt(r2)


@_jit
def solve_batch(
    A3, Minv, y, rank_deficient, G, mu, caps, has_caps, lo, parent, prm, cost, lam, status, iters
):  # noqa: ANN001, ANN201
    """Solve B problems of one grasp at gravity directions G (B, d), warm-starting from earlier solutions.

    parent[k] < k is the index of a direction near G[k] solved before it (−1: cold start); its dual λ is
    the starting point when it was optimal. Writes cost (B,) [units of (m g)², inf when infeasible or
    unbalanced], λ (B, m), status (B,) and iterations (B,).
    """
    B = G.shape[0]
    n, m, d = A3.shape
    b = np.empty(m)
    x = np.empty((n, d))
    lam_k = np.empty(m)
    for k in range(B):
        mom = rhs(G[k], y, rank_deficient, m, b)
        if abs(mom) > prm[P_EQ_TOL]:
            status[k] = UNBALANCED
            cost[k] = math.inf
            iters[k] = 0
            continue
        pk = parent[k]
        warm = pk >= 0 and status[pk] == OPTIMAL
        if warm:
            lam_k[:] = lam[pk]
        st, code, it = newton(A3, Minv, b, mu, caps, has_caps, lo, lam_k, warm, prm, x, lam_k)
        if st == FAILED and warm:  # a poor warm start: retry cold
            st, code, it2 = newton(A3, Minv, b, mu, caps, has_caps, lo, lam_k, False, prm, x, lam_k)
            it += it2
        status[k] = st
        iters[k] = it
        lam[k] = lam_k
        if st == OPTIMAL:
            c = 0.0
            for i in range(n):
                for j in range(d):
                    c += x[i, j] * x[i, j]
            cost[k] = c
        else:
            cost[k] = math.inf


@_jit
def solve_many(
    R, A3, Minv, y, rank_deficient, nrm, G, weight, mu, caps, has_caps, lo, length, prm, f, fn, ft, use, out
):  # noqa: ANN001, ANN201
    """Solve K right-hand sides of one grasp, each cold: the loads G (K, d) in units of m g, not unit.

    For each optimal one fills f (K, n, d), fn (K, n), ft (K, n, d), use (K, n) as :func:`physical` does, and
    out[k] = (status, iterations, cost [N²], residual, λ (m,)); a load gravity's moment about a pinch line
    cannot balance is UNBALANCED, solved by no Newton step. The caller re-solves the others one by one.
    """
    K = G.shape[0]
    n, m, d = A3.shape
    b = np.empty(m)
    x = np.empty((n, d))
    lam = np.empty(m)
    for k in range(K):
        mom = rhs(G[k], y, rank_deficient, m, b)
        if abs(mom) > prm[P_EQ_TOL]:
            out[k, 0] = UNBALANCED
            continue
        st, code, it = newton(A3, Minv, b, mu, caps, has_caps, lo, lam, False, prm, x, lam)
        out[k, 0] = st
        out[k, 1] = it
        if st == OPTIMAL:
            cost, res = physical(R, A3, nrm, x, G[k], weight, mu, length, f[k], fn[k], ft[k], use[k])
            out[k, 2] = cost
            out[k, 3] = res
            for j in range(m):
                out[k, 4 + j] = lam[j]


@_jit
def solve_at(A3, Minv, y, rank_deficient, g, mu, caps, has_caps, lo, lam0, warm, prm, lam_out):  # noqa: ANN001, ANN201
    """One solve of a prepared grasp at gravity direction g (d,); returns (status, cost [(m g)²], iterations).

    lam_out receives λ (the unit certificate when INFEASIBLE). A FAILED warm start is retried cold.
    """
    n, m, d = A3.shape
    b = np.empty(m)
    x = np.empty((n, d))
    mom = rhs(g, y, rank_deficient, m, b)
    if abs(mom) > prm[P_EQ_TOL]:
        return UNBALANCED, math.inf, 0
    st, code, it = newton(A3, Minv, b, mu, caps, has_caps, lo, lam0, warm, prm, x, lam_out)
    if st == FAILED and warm:
        st, code, it2 = newton(A3, Minv, b, mu, caps, has_caps, lo, lam0, False, prm, x, lam_out)
        it += it2
    if st != OPTIMAL:
        return st, math.inf, it
    c = 0.0
    for i in range(n):
        for j in range(d):
            c += x[i, j] * x[i, j]
    return st, c, it


@_jit
def _tangent_rows(A3, c, A3p, M, L, mp):  # noqa: ANN001, ANN202
    """The tangent problem at direction c: its force row c·A_f into A3p[:, 0], Gram M and M's Cholesky L.

    False when M is not positive definite. (The farthest-point and the tangent-plane ascents both solve it.)
    """
    n, _, d = A3.shape
    for i in range(n):
        for j in range(d):
            s = 0.0
            for k in range(d):
                s += c[k] * A3[i, k, j]
            A3p[i, 0, j] = s
    _gram(A3p, M)
    return _cholesky(M, L, mp, 0.0)


@_jit
def tangent(
    A3, Minv, y, rank_deficient, mu, caps, has_caps, lo, g0, cost0, W2, tprm, prm, g_out, lam_last, info
):  # noqa: ANN001, ANN201
    """The tangent-plane ascent of handplan.core.friction._tangent from g0 (cost0 [N²]), compiled.

    tprm = (max iterations, step tolerance [rad], cost tolerance [-], least step fraction [-]); W2 = (m g)².
    Writes the last accepted direction to g_out, the λ of the last trial solve to lam_last, and info = (cost
    [N²], converged, iterations, trial evaluations, the last trial: −1 none, 0 not optimal, 1 optimal,
    stopped); ``stopped`` is 1 when a trial solve FAILED (the Python ascent, which asks Clarabel there, is
    then run instead).
    """
    n, m, d = A3.shape
    mp = 1 + m - d  # one force row (along c) and the moment rows
    A3p = np.empty((n, mp, d))
    A3p[:, 1:, :] = A3[:, d:, :]
    b = np.zeros(mp)
    b[0] = -1.0
    lam = np.zeros(mp)
    lam_out = np.empty(mp)
    x = np.empty((n, d))
    M = np.empty((mp, mp))
    L = np.zeros((mp, mp))
    Mp = np.empty((mp, mp))
    lam_t = np.empty(m)
    u = np.empty(d)
    step = np.empty(d)
    g_t = np.empty(d)
    g = g0.copy()
    cost = cost0
    warm = False
    converged = 0.0
    iterations = 0
    evaluations = 0
    have_lam = -1.0  # the last trial solve: −1 none, 0 not optimal, 1 optimal (its λ in lam_last)
    max_iter = int(tprm[0])
    for it in range(1, max_iter + 1):
        iterations = it
        if not _tangent_rows(A3, g, A3p, M, L, mp):
            break
        _chol_inverse(L, Mp, mp)
        st, code, nit = newton(A3p, Mp, b, mu, caps, has_caps, lo, lam, warm, prm, x, lam_out)
        if st == FAILED and warm:
            st, code, nit = newton(A3p, Mp, b, mu, caps, has_caps, lo, lam, False, prm, x, lam_out)
        if st != OPTIMAL:
            break
        lam[:] = lam_out
        warm = True
        uu = 0.0
        for k in range(d):
            s = 0.0
            for i in range(n):
                for j in range(d):
                    s += A3[i, k, j] * x[i, j]
            u[k] = -s
            uu += s * s
        nu = math.sqrt(uu)
        for k in range(d):
            step[k] = u[k] / nu - g[k]
        t = 1.0
        moved = False
        cost_t = math.inf
        while t >= tprm[3]:
            gg = 0.0
            for k in range(d):
                g_t[k] = g[k] + t * step[k]
                gg += g_t[k] * g_t[k]
            r = math.sqrt(gg)
            for k in range(d):
                g_t[k] /= r
            evaluations += 1
            st2, c, nit2 = solve_at(
                A3, Minv, y, rank_deficient, g_t, mu, caps, has_caps, lo, lam_t, False, prm, lam_t
            )
            if st2 == FAILED:
                info[5] = 1.0
                return
            if st2 == OPTIMAL:
                lam_last[:] = lam_t
                have_lam = 1.0
                cost_t = c * W2
            else:
                have_lam = 0.0
                cost_t = math.inf
            if cost_t < cost:
                moved = True
                break
            t *= 0.5
        if not moved:
            converged = 1.0
            break
        dot = 0.0
        for k in range(d):
            dot += g_t[k] * g[k]
        turned = math.acos(min(1.0, dot))
        gain = cost - cost_t
        g[:] = g_t
        cost = cost_t
        if turned < tprm[1] or gain <= tprm[2] * cost:
            converged = 1.0
            break
    g_out[:] = g
    info[0] = cost
    info[1] = converged
    info[2] = iterations
    info[3] = evaluations
    info[4] = have_lam
    info[5] = 0.0


@_jit
def farthest(A3, mu, c0, max_iter, tol, prm, g_out, lam, x_out):  # noqa: ANN001, ANN201
    """Maximize the radius r(ĝ) of the set K of totals −Σ f_i the cones can supply with ‖x‖ ≤ 1 and no moment.

    The cost at a direction is V(ĝ) = (m g)²/r(ĝ)² (homogeneity; no caps), so the attitude of least cost is
    the farthest point of the convex set K. Each step maximizes the linear function c·u over K: the least
    ‖x‖ with c·u = 1 and no moment, u = −A_f x (one semismooth Newton solve, warm-started), then c ← u/‖u‖.
    r grows monotonically: r(c_new) ≥ ‖u‖/‖x‖ ≥ c·u/‖x‖ ≥ r(c). A fixed point is a KKT point of max ‖u‖ on K.

    Returns (status, v, iterations, converged): v = ‖x‖²/‖u‖² bounds V(g_out)/(m g)² from above (equal at a
    fixed point). status is OPTIMAL after at least one solved step, else the first solve's status. x_out
    (n, d) receives x/‖u‖: contact-frame forces (units of m g) that hold the object at g_out, with cost v.
    """
    n, m, d = A3.shape
    mp = 1 + (m - d)  # one force row (along c) and the moment rows
    A3p = np.empty((n, mp, d))
    for i in range(n):
        for t in range(mp - 1):
            for j in range(d):
                A3p[i, 1 + t, j] = A3[i, d + t, j]
    M = np.empty((mp, mp))
    L = np.zeros((mp, mp))
    Minv = np.empty((mp, mp))
    b = np.zeros(mp)
    b[0] = -1.0
    x = np.empty((n, d))
    lam_t = np.empty(mp)
    c = np.empty(d)
    u = np.empty(d)
    for k in range(d):
        c[k] = c0[k]
        g_out[k] = c0[k]
    best_v = math.inf
    status = FAILED
    converged = False
    stalled = 0
    it = 0
    for it in range(1, max_iter + 1):
        if not _tangent_rows(A3, c, A3p, M, L, mp):
            break
        dmax = 0.0
        pmin = math.inf
        for a in range(mp):
            dmax = max(dmax, M[a, a])
            pmin = min(pmin, L[a, a] * L[a, a])
        if pmin <= 1e-12 * dmax:  # no moment-free total force along c (e.g. a contact line through the COM)
            break
        _chol_inverse(L, Minv, mp)
        warm = it > 1
        st, code, nit = newton(A3p, Minv, b, mu, np.empty(0), False, np.empty(0), lam, warm, prm, x, lam_t)
        if st == FAILED and warm:
            st, code, nit = newton(
                A3p, Minv, b, mu, np.empty(0), False, np.empty(0), lam, False, prm, x, lam_t
            )
        if st != OPTIMAL:
            if it == 1:
                status = st
            break
        status = OPTIMAL
        lam[:] = lam_t
        x2 = 0.0
        for i in range(n):
            for j in range(d):
                x2 += x[i, j] * x[i, j]
        u2 = 0.0
        for k in range(d):
            s = 0.0
            for i in range(n):
                for j in range(d):
                    s += A3[i, k, j] * x[i, j]
            u[k] = -s
            u2 += s * s
        v = x2 / u2
        un = math.sqrt(u2)
        step2 = 0.0
        for k in range(d):
            dk = u[k] / un - c[k]
            step2 += dk * dk
            c[k] = u[k] / un
        if v < best_v * (1.0 - 1e-15):
            stalled = 0
        else:
            stalled += 1
        if v <= best_v:
            best_v = v
            for k in range(d):
                g_out[k] = c[k]
            for i in range(n):
                for j in range(d):
                    x_out[i, j] = x[i, j] / un
        if math.sqrt(step2) <= tol or stalled >= 3:  # a fixed point, or V no longer falls (rounding)
            converged = True
            break
    return status, best_v, it, converged
