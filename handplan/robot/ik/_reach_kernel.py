"""The compiled Levenberg–Marquardt kernel of the Jacobian stage (:mod:`handplan.robot.ik._jacobian`).

One ``numba.njit(cache=True)`` function over plain arrays: forward kinematics of a tree of revolute and
prismatic joints (Pinocchio's joint placements, axes and topological order, extracted once per hand), the
point Jacobians, and the damped Gauss–Newton iteration with its projection on the joint box. The first
call in a fresh environment compiles it (a few seconds) into ``__pycache__`` next to this file; later
processes load the machine code. Kept in one file: numba's cache is invalidated per file.

:func:`reach_q` wraps it for a full position vector (the quaternions of the palm and the object in and
out); :func:`place_palm`, which places a floating palm for a start by the Kabsch fit :func:`kabsch`, and
the same tree's kinematics of the collision geometries' boxes with their pairs' gaps (:func:`box_frames`,
:func:`box_gaps`, for :mod:`~handplan.robot.ik._pair_bounds`) are compiled here too.

The products and the step's linear solve are written out as loops into buffers made once per call: at
these sizes (a dozen residuals, two dozen variables) a BLAS or LAPACK call and the arrays it allocates cost
more than the arithmetic. The step solves (J Jᵀ + λI) y = r by Cholesky (the matrix is symmetric positive
definite for λ > 0).

Variables: z (k,) the independent joints (joint values jv = C z + c0: mimic joints follow their parents),
then a floating palm's world-frame increment (δp, δω) (p_B += δp, R_WB ← exp([δω]×) R_WB), then the
object's yaw ψ (R_WO = R_z(ψ) R0), then its position p_WO. Residual: r_i = p_W,i − (R_WO t_O,i + p_WO).
"""

from __future__ import annotations

import math

import numpy as np

from handplan.core._jit import jit as _jit

REVOLUTE, PRISMATIC = 0, 1  # joint kinds

# indices into prm (tolerances come from Python so that a changed constant never leaves a stale kernel)
P_TOL2, P_MAX_IT, P_BIAS, P_NU0, P_SHRINK, P_GROW, P_NU_MIN, P_NU_MAX, P_MAX_REJECT, P_STALL, P_BOUND = range(
    11
)


@_jit
def _rotation(axis, angle):  # noqa: ANN001, ANN202
    """(3, 3) rotation by ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    R = np.empty((3, 3))
    _rotation_into(R, axis, angle)
    return R


@_jit
def _rotation_into(R, axis, angle):  # noqa: ANN001, ANN202
    """Fill R (3, 3) with the rotation by ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    x, y, z = axis[0], axis[1], axis[2]
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    R[0, 0], R[0, 1], R[0, 2] = c + x * x * t, x * y * t - z * s, x * z * t + y * s
    R[1, 0], R[1, 1], R[1, 2] = y * x * t + z * s, c + y * y * t, y * z * t - x * s
    R[2, 0], R[2, 1], R[2, 2] = z * x * t - y * s, z * y * t + x * s, c + z * z * t


@_jit
def _joint_frames(pl_R, pl_p, parents, kinds, axes, jv, R_WB, p_WB, oR, op):  # noqa: ANN001, ANN202, PLR0913
    """Fill oR (nj, 3, 3), op (nj, 3) with the joint frames in W at the joint values jv (nj,) and the palm pose.

    Joint j's frame is its parent's (the palm's for parent −1) times its placement (pl_R[j], pl_p[j]),
    then its motion: a rotation by jv[j] about axes[j], or a translation jv[j]·axes[j].
    """
    nj = parents.shape[0]
    Rm = np.empty((3, 3))
    Rq = np.empty((3, 3))
    for j in range(nj):
        a = parents[j]
        Rp = R_WB if a < 0 else oR[a]
        pp = p_WB if a < 0 else op[a]
        # oR[j] = Rp pl_R[j] (motion), op[j] = pp + Rp pl_p[j] (+ motion); 3×3 products written out
        for u in range(3):
            op[j, u] = pp[u] + Rp[u, 0] * pl_p[j, 0] + Rp[u, 1] * pl_p[j, 1] + Rp[u, 2] * pl_p[j, 2]
            for v in range(3):
                Rm[u, v] = Rp[u, 0] * pl_R[j, 0, v] + Rp[u, 1] * pl_R[j, 1, v] + Rp[u, 2] * pl_R[j, 2, v]
        if kinds[j] == REVOLUTE:
            _rotation_into(Rq, axes[j], jv[j])
            for u in range(3):
                for v in range(3):
                    oR[j, u, v] = Rm[u, 0] * Rq[0, v] + Rm[u, 1] * Rq[1, v] + Rm[u, 2] * Rq[2, v]
        else:
            for u in range(3):
                op[j, u] += jv[j] * (Rm[u, 0] * axes[j, 0] + Rm[u, 1] * axes[j, 1] + Rm[u, 2] * axes[j, 2])
                for v in range(3):
                    oR[j, u, v] = Rm[u, v]


@_jit
def _evaluate(  # noqa: ANN202, PLR0913
    pl_R,
    pl_p,
    parents,
    kinds,
    axes,
    pt_parent,
    pt_local,
    support,
    C,
    c0,
    z,
    R_WB,
    p_WB,
    floating,
    yaw_free,
    pos_free,
    R0,
    psi,
    p_WO,
    t_O,
    R_fixed,
    n_vars,
    oR,
    op,
    r,
    J,
    jcol,
):
    """Fill r (3m,) and J (3m, n_vars) at the state; oR (nj, 3, 3), op (nj, 3): joint frames in W.

    The joint frames as :func:`_joint_frames` makes them. ``jcol`` (nj,): the one column of C's row j that
    is not zero (−1: none), from :func:`_coupling_columns`.
    """
    nj = parents.shape[0]
    k = z.shape[0]
    jv = np.empty(nj)  # jv = C z + c0, one term a row
    for j in range(nj):
        c = jcol[j]
        jv[j] = (C[j, c] * z[c] if c >= 0 else 0.0) + c0[j]
    _joint_frames(pl_R, pl_p, parents, kinds, axes, jv, R_WB, p_WB, oR, op)
    if yaw_free:
        c, s = math.cos(psi), math.sin(psi)
        R_WO = np.empty((3, 3))
        for v in range(3):  # R_z(ψ) R0
            R_WO[0, v] = c * R0[0, v] - s * R0[1, v]
            R_WO[1, v] = s * R0[0, v] + c * R0[1, v]
            R_WO[2, v] = R0[2, v]
    else:
        R_WO = R_fixed
    m = pt_parent.shape[0]
    J[:, :] = 0.0
    Jj = np.zeros((3, nj))
    p = np.empty(3)
    t_W = np.empty(3)
    for i in range(m):
        a = pt_parent[i]
        Rp = R_WB if a < 0 else oR[a]
        pp = p_WB if a < 0 else op[a]
        for u in range(3):
            p[u] = pp[u] + Rp[u, 0] * pt_local[i, 0] + Rp[u, 1] * pt_local[i, 1] + Rp[u, 2] * pt_local[i, 2]
            t_W[u] = R_WO[u, 0] * t_O[i, 0] + R_WO[u, 1] * t_O[i, 1] + R_WO[u, 2] * t_O[i, 2]
            r[3 * i + u] = p[u] - t_W[u] - p_WO[u]
        Jj[:, :] = 0.0
        for j in range(nj):
            if support[i, j]:
                w0 = oR[j, 0, 0] * axes[j, 0] + oR[j, 0, 1] * axes[j, 1] + oR[j, 0, 2] * axes[j, 2]
                w1 = oR[j, 1, 0] * axes[j, 0] + oR[j, 1, 1] * axes[j, 1] + oR[j, 1, 2] * axes[j, 2]
                w2 = oR[j, 2, 0] * axes[j, 0] + oR[j, 2, 1] * axes[j, 1] + oR[j, 2, 2] * axes[j, 2]
                if kinds[j] == REVOLUTE:
                    v0, v1, v2 = p[0] - op[j, 0], p[1] - op[j, 1], p[2] - op[j, 2]
                    Jj[0, j] = w1 * v2 - w2 * v1
                    Jj[1, j] = w2 * v0 - w0 * v2
                    Jj[2, j] = w0 * v1 - w1 * v0
                else:
                    Jj[0, j], Jj[1, j], Jj[2, j] = w0, w1, w2
        for j in range(nj):  # J[3i:3i+3, :k] = Jj C (J zeroed above), one term a joint that moves the point
            c = jcol[j]
            if support[i, j] and c >= 0:
                for u in range(3):
                    J[3 * i + u, c] += Jj[u, j] * C[j, c]
        col = k
        if floating:
            v = p - p_WB
            for d in range(3):
                J[3 * i + d, col + d] = 1.0
            # ω × v = −[v]× ω
            J[3 * i + 0, col + 4], J[3 * i + 0, col + 5] = v[2], -v[1]
            J[3 * i + 1, col + 3], J[3 * i + 1, col + 5] = -v[2], v[0]
            J[3 * i + 2, col + 3], J[3 * i + 2, col + 4] = v[1], -v[0]
            col += 6
        if yaw_free:  # −(ẑ × R_WO t_O)
            J[3 * i + 0, col] = t_W[1]
            J[3 * i + 1, col] = -t_W[0]
            col += 1
        if pos_free:
            for d in range(3):
                J[3 * i + d, col + d] = -1.0


@_jit
def evaluate_points(  # noqa: ANN202, PLR0913
    pl_R,
    pl_p,
    parents,
    kinds,
    axes,
    pt_parent,
    pt_local,
    support,
    C,
    c0,
    z,
    R_WB,
    p_WB,
    floating,
):
    """The points in W (3m,) and their Jacobian (3m, k [+ 6]) at z and the palm pose (object at the origin)."""
    nj, m, k = parents.shape[0], pt_parent.shape[0], z.shape[0]
    n_vars = k + (6 if floating else 0)
    r = np.empty(3 * m)
    J = np.empty((3 * m, n_vars))
    oR, op = np.empty((nj, 3, 3)), np.empty((nj, 3))
    zero = np.zeros(3)
    _evaluate(
        pl_R,
        pl_p,
        parents,
        kinds,
        axes,
        pt_parent,
        pt_local,
        support,
        C,
        c0,
        z,
        R_WB,
        p_WB,
        floating,
        False,
        False,
        np.eye(3),
        0.0,
        zero,
        np.zeros((m, 3)),
        np.eye(3),
        n_vars,
        oR,
        op,
        r,
        J,
        _coupling_columns(C),
    )
    return r, J


@_jit
def _coupling_columns(C):  # noqa: ANN001, ANN202
    """(nj,) the column of each row of C that is not zero, −1 for none (a row has at most one)."""
    nj, k = C.shape
    jcol = np.full(nj, -1, dtype=np.int64)
    for j in range(nj):
        for c in range(k):
            if C[j, c] != 0.0:
                jcol[j] = c
                break
    return jcol


@_jit
def _so3_exp(w):  # noqa: ANN001, ANN202
    th = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    if th < 1e-12:
        R = np.eye(3)
        R[0, 1], R[0, 2], R[1, 2] = -w[2], w[1], -w[0]
        R[1, 0], R[2, 0], R[2, 1] = w[2], -w[1], w[0]
        return R
    return _rotation(w / th, th)


@_jit
def _half_square(r):  # noqa: ANN001, ANN202
    """½|r|²."""
    acc = 0.0
    for d in range(r.shape[0]):
        acc += r[d] * r[d]
    return 0.5 * acc


@_jit
def _damped_step(Jf, r, lam, L, y, dz):  # noqa: ANN001, ANN202
    """Fill dz (n_vars,) with −Jfᵀ (Jf Jfᵀ + λI)⁻¹ r; L (n, n) and y (n,) are scratch.

    Cholesky of the symmetric positive definite Jf Jfᵀ + λI (λ > 0) in L's lower triangle, then the two
    triangular solves. A pivot that rounding leaves non-positive gives dz = 0 (a step that is rejected,
    after which λ grows).
    """
    n, n_vars = Jf.shape
    for a in range(n):  # L = Jf Jfᵀ + λI, lower triangle
        for b in range(a + 1):
            acc = 0.0
            for c in range(n_vars):
                acc += Jf[a, c] * Jf[b, c]
            L[a, b] = acc
        L[a, a] += lam
    for j in range(n):
        acc = L[j, j]
        for c in range(j):
            acc -= L[j, c] * L[j, c]
        if not acc > 0.0:
            dz[:] = 0.0
            return
        d = math.sqrt(acc)
        L[j, j] = d
        for i in range(j + 1, n):
            acc = L[i, j]
            for c in range(j):
                acc -= L[i, c] * L[j, c]
            L[i, j] = acc / d
    for i in range(n):  # L w = r
        acc = r[i]
        for c in range(i):
            acc -= L[i, c] * y[c]
        y[i] = acc / L[i, i]
    for i in range(n - 1, -1, -1):  # Lᵀ y = w
        acc = y[i]
        for c in range(i + 1, n):
            acc -= L[c, i] * y[c]
        y[i] = acc / L[i, i]
    for c in range(n_vars):  # dz = −Jfᵀ y
        acc = 0.0
        for d in range(n):
            acc += Jf[d, c] * y[d]
        dz[c] = -acc


@_jit
def reach_kernel(  # noqa: ANN202, PLR0913, PLR0915
    pl_R,
    pl_p,
    parents,
    kinds,
    axes,
    pt_parent,
    pt_local,
    support,
    C,
    c0,
    lower,
    upper,
    z0,
    R_WB0,
    p_WB0,
    floating,
    yaw_free,
    pos_free,
    R0,
    psi0,
    p_WO0,
    t_O,
    R_fixed,
    prm,
):
    """Levenberg–Marquardt from the start; (converged, z, R_WB, p_WB, psi, p_WO, iterations)."""
    nj = parents.shape[0]
    m = pt_parent.shape[0]
    k = z0.shape[0]
    n_vars = k + (6 if floating else 0) + (1 if yaw_free else 0) + (3 if pos_free else 0)
    n = 3 * m
    oR = np.empty((nj, 3, 3))
    op = np.empty((nj, 3))
    r = np.empty(n)
    J = np.empty((n, n_vars))
    r_t = np.empty(n)
    J_t = np.empty((n, n_vars))
    Jf = np.empty((n, n_vars))
    L = np.empty((n, n))
    y = np.empty(n)
    dz = np.empty(n_vars)
    held = np.zeros(k, dtype=np.bool_)
    jcol = _coupling_columns(C)
    z = np.minimum(np.maximum(z0.copy(), lower), upper)
    R_WB, p_WB, psi, p_WO = R_WB0.copy(), p_WB0.copy(), psi0, p_WO0.copy()
    z_t, R_t, p_t, pO_t = np.empty(k), R_WB0.copy(), p_WB0.copy(), p_WO0.copy()
    _evaluate(
        pl_R,
        pl_p,
        parents,
        kinds,
        axes,
        pt_parent,
        pt_local,
        support,
        C,
        c0,
        z,
        R_WB,
        p_WB,
        floating,
        yaw_free,
        pos_free,
        R0,
        psi,
        p_WO,
        t_O,
        R_fixed,
        n_vars,
        oR,
        op,
        r,
        J,
        jcol,
    )
    E = _half_square(r)
    nu = prm[P_NU0]
    rejected = 0
    max_it = int(prm[P_MAX_IT])
    stall = int(prm[P_STALL])
    history = np.empty(max_it + 1)
    history[0] = E
    accepted = 0
    it = 0
    while it < max_it and 2.0 * E > prm[P_TOL2]:
        it += 1
        lam = nu * (E + prm[P_BIAS])
        Jf[:, :] = J
        held[:] = False
        for rep in range(2):  # the second pass freezes the joints the first step pushes past a bound
            _damped_step(Jf, r, lam, L, y, dz)
            if rep == 1:
                break
            any_held = False
            for j in range(k):
                if (z[j] <= lower[j] + prm[P_BOUND] and dz[j] < 0.0) or (
                    z[j] >= upper[j] - prm[P_BOUND] and dz[j] > 0.0
                ):
                    held[j] = True
                    any_held = True
                    Jf[:, j] = 0.0
            if not any_held:
                break
        for j in range(k):  # the step, projected on the box (NaN passes, as np.minimum/np.maximum)
            zj = z[j] if held[j] else z[j] + dz[j]
            if zj < lower[j]:
                zj = lower[j]
            if zj > upper[j]:
                zj = upper[j]
            z_t[j] = zj
        col = k
        if floating:
            for d in range(3):
                p_t[d] = p_WB[d] + dz[col + d]
            E_R = _so3_exp(dz[col + 3 : col + 6])
            for u in range(3):  # R_t = exp([δω]×) R_WB
                for v in range(3):
                    R_t[u, v] = E_R[u, 0] * R_WB[0, v] + E_R[u, 1] * R_WB[1, v] + E_R[u, 2] * R_WB[2, v]
            col += 6
        psi_t = psi
        if yaw_free:
            psi_t = psi + dz[col]
            col += 1
        if pos_free:
            for d in range(3):
                pO_t[d] = p_WO[d] + dz[col + d]
        _evaluate(
            pl_R,
            pl_p,
            parents,
            kinds,
            axes,
            pt_parent,
            pt_local,
            support,
            C,
            c0,
            z_t,
            R_t,
            p_t,
            floating,
            yaw_free,
            pos_free,
            R0,
            psi_t,
            pO_t,
            t_O,
            R_fixed,
            n_vars,
            oR,
            op,
            r_t,
            J_t,
            jcol,
        )
        E_t = _half_square(r_t)
        if E_t < E:
            z[:] = z_t
            R_WB[:, :] = R_t
            p_WB[:] = p_t
            psi = psi_t
            p_WO[:] = pO_t
            E = E_t
            r, r_t = r_t, r
            J, J_t = J_t, J
            nu = max(nu * prm[P_SHRINK], prm[P_NU_MIN])
            rejected = 0
            accepted += 1
            history[accepted] = E
            if accepted > stall and E > 0.25 * history[accepted - stall]:
                break
        else:
            nu = min(nu * prm[P_GROW], prm[P_NU_MAX])
            rejected += 1
            if rejected >= prm[P_MAX_REJECT]:
                break
    # re-orthonormalize the palm rotation (products of exponentials drift by rounding)
    U, _, Vt = np.linalg.svd(R_WB)
    R_WB = U @ Vt
    return 2.0 * E <= prm[P_TOL2], z, R_WB, p_WB, psi, p_WO, it


@_jit
def kabsch(a, b):  # noqa: ANN001, ANN202
    """R (3, 3), p (3,) minimizing Σ |R a_i + p − b_i|² for (n, 3) point sets [m] (Kabsch).

    The SVD H = U S Vᵀ of the centred sets' covariance gives R = U Vᵀ, with U's last column flipped when
    that is a reflection (det −1).
    """
    n = a.shape[0]
    a_bar, b_bar = np.zeros(3), np.zeros(3)
    for i in range(n):
        for u in range(3):
            a_bar[u] += a[i, u]
            b_bar[u] += b[i, u]
    for u in range(3):
        a_bar[u] /= n
        b_bar[u] /= n
    H = np.zeros((3, 3))  # Σ (b_i − b̄)(a_i − ā)ᵀ
    for i in range(n):
        for u in range(3):
            for v in range(3):
                H[u, v] += (b[i, u] - b_bar[u]) * (a[i, v] - a_bar[v])
    U, _, Vt = np.linalg.svd(H)
    R = np.empty((3, 3))
    for flip in range(2):
        for u in range(3):
            for v in range(3):
                R[u, v] = U[u, 0] * Vt[0, v] + U[u, 1] * Vt[1, v] + U[u, 2] * Vt[2, v]
        det = (
            R[0, 0] * (R[1, 1] * R[2, 2] - R[1, 2] * R[2, 1])
            - R[0, 1] * (R[1, 0] * R[2, 2] - R[1, 2] * R[2, 0])
            + R[0, 2] * (R[1, 0] * R[2, 1] - R[1, 1] * R[2, 0])
        )
        if flip == 1 or det >= 0.0:
            break
        for u in range(3):  # the nearest rotation, not a reflection
            U[u, 2] = -U[u, 2]
    p = np.empty(3)
    for u in range(3):
        p[u] = b_bar[u] - (R[u, 0] * a_bar[0] + R[u, 1] * a_bar[1] + R[u, 2] * a_bar[2])
    return R, p


@_jit
def _rotation_of_quaternion(q, i):  # noqa: ANN001, ANN202
    """(3, 3) rotation of the unit quaternion (w, x, y, z) at q[i[0]], …, q[i[3]] (normalized here)."""
    w, x, y, z = q[i[0]], q[i[1]], q[i[2]], q[i[3]]
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)
    R[1, 0], R[1, 1], R[1, 2] = 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)
    R[2, 0], R[2, 1], R[2, 2] = 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)
    return R


@_jit
def _quaternion_into(q, i, R):  # noqa: ANN001, ANN202
    """Write the unit quaternion (w, x, y, z), w ≥ 0, of the rotation R into q[i[0]], …, q[i[3]] (Shepperd)."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    v = np.empty(4)
    if tr >= R[0, 0] and tr >= R[1, 1] and tr >= R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + tr)
        v[0], v[1], v[2], v[3] = (
            0.25 * s,
            (R[2, 1] - R[1, 2]) / s,
            (R[0, 2] - R[2, 0]) / s,
            (R[1, 0] - R[0, 1]) / s,
        )
    elif R[0, 0] >= R[1, 1] and R[0, 0] >= R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        v[0], v[1], v[2], v[3] = (
            (R[2, 1] - R[1, 2]) / s,
            0.25 * s,
            (R[0, 1] + R[1, 0]) / s,
            (R[0, 2] + R[2, 0]) / s,
        )
    elif R[1, 1] >= R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        v[0], v[1], v[2], v[3] = (
            (R[0, 2] - R[2, 0]) / s,
            (R[0, 1] + R[1, 0]) / s,
            0.25 * s,
            (R[1, 2] + R[2, 1]) / s,
        )
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        v[0], v[1], v[2], v[3] = (
            (R[1, 0] - R[0, 1]) / s,
            (R[0, 2] + R[2, 0]) / s,
            (R[1, 2] + R[2, 1]) / s,
            0.25 * s,
        )
    norm = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3])
    sign = -1.0 if v[0] < 0.0 else 1.0
    for d in range(4):
        q[i[d]] = sign * v[d] / norm


@_jit
def reach_q(  # noqa: ANN202, PLR0913
    pl_R,
    pl_p,
    parents,
    kinds,
    axes,
    pt_parent,
    pt_local,
    support,
    C,
    c0,
    lower,
    upper,
    drake_q,
    free,
    base_q,
    object_q,
    x,
    X_WB,
    floating,
    yaw_free,
    pos_free,
    R0,
    t_O,
    prm,
):
    """:func:`reach_kernel` from the full position vector x; (converged, q).

    The start: the free joints x[free], a floating palm's quaternion and position x[base_q] (else the
    mount X_WB (4, 4)), the object's x[object_q] (its yaw ψ read from R_WO R0ᵀ = R_z(ψ)). q is x with every
    hand joint x[drake_q[j]] = (C z + c0)[j] (mimic joints follow), the palm and a free object moved.
    """
    R_WO = _rotation_of_quaternion(x, object_q)
    if floating:
        R_WB = _rotation_of_quaternion(x, base_q)
        p_WB = np.empty(3)
        for d in range(3):
            p_WB[d] = x[base_q[4 + d]]
    else:
        R_WB = X_WB[:3, :3].copy()
        p_WB = X_WB[:3, 3].copy()
    psi0 = 0.0
    if yaw_free:  # R_z(ψ) = R_WO R0ᵀ
        m00 = R_WO[0, 0] * R0[0, 0] + R_WO[0, 1] * R0[0, 1] + R_WO[0, 2] * R0[0, 2]
        m10 = R_WO[1, 0] * R0[0, 0] + R_WO[1, 1] * R0[0, 1] + R_WO[1, 2] * R0[0, 2]
        psi0 = math.atan2(m10, m00)
    p_WO0 = np.empty(3)
    for d in range(3):
        p_WO0[d] = x[object_q[4 + d]]
    z0 = np.empty(free.shape[0])
    for c in range(free.shape[0]):
        z0[c] = x[free[c]]
    converged, z, R_WB, p_WB, psi, p_WO, _ = reach_kernel(
        pl_R,
        pl_p,
        parents,
        kinds,
        axes,
        pt_parent,
        pt_local,
        support,
        C,
        c0,
        lower,
        upper,
        z0,
        R_WB,
        p_WB,
        floating,
        yaw_free,
        pos_free,
        R0,
        psi0,
        p_WO0,
        t_O,
        R_WO,
        prm,
    )
    q = x.copy()
    jcol = _coupling_columns(C)
    for j in range(drake_q.shape[0]):
        c = jcol[j]
        q[drake_q[j]] = (C[j, c] * z[c] if c >= 0 else 0.0) + c0[j]
    if floating:
        _quaternion_into(q, base_q, R_WB)
        for d in range(3):
            q[base_q[4 + d]] = p_WB[d]
    if yaw_free:
        c, s = math.cos(psi), math.sin(psi)
        R = np.empty((3, 3))
        for v in range(3):  # R_z(ψ) R0
            R[0, v] = c * R0[0, v] - s * R0[1, v]
            R[1, v] = s * R0[0, v] + c * R0[1, v]
            R[2, v] = R0[2, v]
        _quaternion_into(q, object_q, R)
        for d in range(3):
            q[object_q[4 + d]] = p_WO[d]
    return converged, q


@_jit
def place_palm(x0, object_q, base_q, X_WO, tB, tips_O, X_WB0):  # noqa: ANN001, ANN202
    """x0 with the object at X_WO (4, 4) and the palm placed so that its tips tB (n, 3) [m] meet tips_O (n, 3).

    The palm pose is the Kabsch fit of tB (in the palm frame B) to the targets in W, R_WO tips_O + p_WO;
    one finger keeps the mount's rotation X_WB0 (4, 4) and only translates.
    """
    x = x0.copy()
    _quaternion_into(x, object_q, X_WO)
    for d in range(3):
        x[object_q[4 + d]] = X_WO[d, 3]
    n = tips_O.shape[0]
    tW = np.empty((n, 3))
    for i in range(n):
        for u in range(3):
            tW[i, u] = (
                X_WO[u, 0] * tips_O[i, 0] + X_WO[u, 1] * tips_O[i, 1] + X_WO[u, 2] * tips_O[i, 2] + X_WO[u, 3]
            )
    if n == 1:
        R = X_WB0[:3, :3].copy()
        pos = np.empty(3)
        for u in range(3):
            pos[u] = tW[0, u] - (R[u, 0] * tB[0, 0] + R[u, 1] * tB[0, 1] + R[u, 2] * tB[0, 2])
    else:
        R, pos = kabsch(tB, tW)
    _quaternion_into(x, base_q, R)
    for d in range(3):
        x[base_q[4 + d]] = pos[d]
    return x


WORLD, PALM, OBJECT = -2, -1, -3  # what a box is fixed to when not a joint (box_frames' ``attached``)


@_jit
def box_frames(  # noqa: ANN202, PLR0913
    pl_R,
    pl_p,
    parents,
    kinds,
    axes,
    drake_q,
    q,
    floating,
    base_q,
    X_WB,
    object_q,
    attached,
    R_AG,
    p_AG,
):
    """The oriented boxes in W at the full position vector q: (ng, 3, 3) their axes, (ng, 3) their centres.

    Box g is fixed in the frame ``attached[g]`` (a joint of the tree, :data:`PALM`, :data:`WORLD` or
    :data:`OBJECT`) with axes R_AG[g] and centre p_AG[g] there. Every joint value is read from q
    (x[drake_q[j]]), the palm from q[base_q] (else the mount X_WB), the object from q[object_q].
    """
    nj = parents.shape[0]
    jv = np.empty(nj)
    for j in range(nj):
        jv[j] = q[drake_q[j]]
    if floating:
        R_WB = _rotation_of_quaternion(q, base_q)
        p_WB = np.empty(3)
        for d in range(3):
            p_WB[d] = q[base_q[4 + d]]
    else:
        R_WB = X_WB[:3, :3].copy()
        p_WB = X_WB[:3, 3].copy()
    oR, op = np.empty((nj, 3, 3)), np.empty((nj, 3))
    _joint_frames(pl_R, pl_p, parents, kinds, axes, jv, R_WB, p_WB, oR, op)
    R_WO = _rotation_of_quaternion(q, object_q)
    p_WO = np.empty(3)
    for d in range(3):
        p_WO[d] = q[object_q[4 + d]]
    eye, zero = np.eye(3), np.zeros(3)
    ng = attached.shape[0]
    R_WG, p_WG = np.empty((ng, 3, 3)), np.empty((ng, 3))
    for g in range(ng):
        a = attached[g]
        if a >= 0:
            R_WA, p_WA = oR[a], op[a]
        elif a == PALM:
            R_WA, p_WA = R_WB, p_WB
        elif a == OBJECT:
            R_WA, p_WA = R_WO, p_WO
        else:
            R_WA, p_WA = eye, zero
        for u in range(3):
            p_WG[g, u] = p_WA[u] + R_WA[u, 0] * p_AG[g, 0] + R_WA[u, 1] * p_AG[g, 1] + R_WA[u, 2] * p_AG[g, 2]
            for v in range(3):
                R_WG[g, u, v] = (
                    R_WA[u, 0] * R_AG[g, 0, v] + R_WA[u, 1] * R_AG[g, 1, v] + R_WA[u, 2] * R_AG[g, 2, v]
                )
    return R_WG, p_WG


@_jit
def box_gaps(R_WG, p_WG, half, ia, ib, cutoff):  # noqa: ANN001, ANN202, PLR0915
    """(npairs,) lower bounds [m] on the signed distances of the pairs of boxes ia[k], ib[k].

    The largest gap between the boxes' projections on the 15 separating axes (the faces' normals and
    their cross products; the projection of a box on a unit axis is its centre's ± Σ half_d |axis · box
    axis_d|): nothing inside the one box is nearer the other than a gap, and when negative no
    penetration is deeper, so each bounds Drake's signed distance of the shapes inside from below. A
    pair whose enclosing spheres are already farther apart than ``cutoff`` [m] gets that looser bound
    (it is beyond any distance asked for).
    """
    n = ia.shape[0]
    gaps = np.empty(n)
    C = np.empty((3, 3))  # box b's axes in box a's frame
    A = np.empty((3, 3))  # |C|
    t = np.empty(3)  # b's centre in a's frame
    for k in range(n):
        a, b = ia[k], ib[k]
        d0, d1, d2 = p_WG[b, 0] - p_WG[a, 0], p_WG[b, 1] - p_WG[a, 1], p_WG[b, 2] - p_WG[a, 2]
        ha0, ha1, ha2 = half[a, 0], half[a, 1], half[a, 2]
        hb0, hb1, hb2 = half[b, 0], half[b, 1], half[b, 2]
        sphere = (
            math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            - math.sqrt(ha0 * ha0 + ha1 * ha1 + ha2 * ha2)
            - math.sqrt(hb0 * hb0 + hb1 * hb1 + hb2 * hb2)
        )
        if sphere > cutoff:
            gaps[k] = sphere
            continue
        for i in range(3):
            t[i] = R_WG[a, 0, i] * d0 + R_WG[a, 1, i] * d1 + R_WG[a, 2, i] * d2
            for j in range(3):
                C[i, j] = (
                    R_WG[a, 0, i] * R_WG[b, 0, j]
                    + R_WG[a, 1, i] * R_WG[b, 1, j]
                    + R_WG[a, 2, i] * R_WG[b, 2, j]
                )
                A[i, j] = abs(C[i, j])
        best = sphere
        for i in range(3):  # a's faces
            gap = abs(t[i]) - half[a, i] - (hb0 * A[i, 0] + hb1 * A[i, 1] + hb2 * A[i, 2])
            if gap > best:
                best = gap
        for j in range(3):  # b's faces
            gap = abs(t[0] * C[0, j] + t[1] * C[1, j] + t[2] * C[2, j]) - half[b, j]
            gap -= ha0 * A[0, j] + ha1 * A[1, j] + ha2 * A[2, j]
            if gap > best:
                best = gap
        for i in range(3):  # the edges' cross products a_i × b_j, of length √(1 − C_ij²)
            i1, i2 = (i + 1) % 3, (i + 2) % 3
            for j in range(3):
                s2 = 1.0 - C[i, j] * C[i, j]
                if s2 < 1e-12:  # parallel edges: the faces' axes cover them
                    continue
                j1, j2 = (j + 1) % 3, (j + 2) % 3
                proj = abs(t[i2] * C[i1, j] - t[i1] * C[i2, j])
                ra = half[a, i1] * A[i2, j] + half[a, i2] * A[i1, j]
                rb = half[b, j1] * A[i, j2] + half[b, j2] * A[i, j1]
                gap = (proj - ra - rb) / math.sqrt(s2)
                if gap > best:
                    best = gap
        gaps[k] = best
    return gaps
