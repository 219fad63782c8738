"""Compiled inertia of the reduced unrestrained body (optional: numba, `jit`): the terms of
`flexbody.body.FlexibleBody` for ONE state, as loops over its small arrays.

`body_inertia_terms` fills 𝕄(q) and subtracts the quadratic-velocity terms Q(ω, q, q̇) and the
elastic forces K q + D q̇ from the generalized loads — the same equations as
`FlexibleBody.generalized_mass`, `quadratic_velocity` and `elastic_force` (DESIGN §5); the
flight's kernel (`dynamics.kernel`) calls it inside its right-hand side, and `free_rhs` is the
whole right-hand side of a free-flying body under given loads (`flexbody.motion.make_rhs`).
The body's arrays are packed once by `pack_body`. The state is `flexbody.motion`'s: R (3),
Q (4, scalar first), v_B (3), ω_B (3), q (n), q̇ (n), with any further entries (the flight's
air path) after them.
"""

from __future__ import annotations

import numpy as np

from ..jit import njit

# The state's offsets (`flexbody.motion.state_slices`; the flight's layout begins the same).
R0, Q0, V0, W0, E0 = 0, 3, 7, 10, 13
# a body's inertia arrays (`pack_body`)
B_MASS, B_C, B_J0, B_P, B_H0, B_MQ, B_J1, B_J2, B_H1, B_G = range(10)


def pack_body(body) -> tuple:
    """Inertia arrays of a `FlexibleBody` (or the propellant's `InertiaTerms`) in the kernel's
    layout: (m, c, J0 (9,), P, H0, Mq, J1 (n, 9), J2 as (n·9, n), H1 (n, 3n), G (3, n·n)).

    Parameters
    ----------
    body : flexbody.body.FlexibleBody or flexbody.inertia.InertiaTerms
        The reduced inertia terms (B axes, about the B origin), n elastic coordinates.

    Returns
    -------
    tuple of ndarray
        Ten contiguous float64 arrays, indexed by ``B_MASS`` … ``B_G``: mass (1,) [kg],
        c (3,) [kg·m], J0 (9,) [kg·m²] (row-major 3×3), P (3, n), H0 (3, n), Mq (n, n),
        J1 (n, 9), J2 (9n, n) (row 9k + 3a + b, column l: J2[k, l, a, b]), H1 (n, 3n) and
        the gyroscopic G (3, n²), G[a, k·n + l] = H1[l, a, k] − H1[k, a, l].
    """
    n = body.P.shape[1]
    J1 = np.asarray(body.J1, dtype=float)
    J2 = np.asarray(body.J2, dtype=float)
    H1 = np.asarray(body.H1, dtype=float)
    g = H1.transpose(2, 0, 1) - H1.transpose(0, 2, 1)  # G[k, l, a] = H1[l, a, k] − H1[k, a, l]
    c = np.ascontiguousarray
    return (np.array([float(body.mass)]), c(body.c, dtype=float),
            c(body.J0, dtype=float).reshape(9), c(body.P, dtype=float),
            c(body.H0, dtype=float), c(body.Mq, dtype=float),
            c(J1.reshape(n, 9)), c(J2.transpose(0, 2, 3, 1).reshape(n * 9, n)),
            c(H1.reshape(n, 3 * n)), c(g.transpose(2, 0, 1).reshape(3, n * n)))


@njit
def quat_matrix_into(qt, C):
    """The rotation matrix of a unit quaternion into ``C``.

    Parameters
    ----------
    qt : ndarray
        (4,) unit quaternion, scalar first, B → I.
    C : ndarray
        (3, 3) output: C(Q), B components to I.
    """
    w, x, y, z = qt[0], qt[1], qt[2], qt[3]
    C[0, 0] = 1 - 2 * (y * y + z * z)
    C[0, 1] = 2 * (x * y - w * z)
    C[0, 2] = 2 * (x * z + w * y)
    C[1, 0] = 2 * (x * y + w * z)
    C[1, 1] = 1 - 2 * (x * x + z * z)
    C[1, 2] = 2 * (y * z - w * x)
    C[2, 0] = 2 * (x * z - w * y)
    C[2, 1] = 2 * (y * z + w * x)
    C[2, 2] = 1 - 2 * (x * x + y * y)

@njit
def cross_into(a, b, out):
    """a × b into ``out``.

    Parameters
    ----------
    a, b : ndarray
        (3,) vectors.
    out : ndarray
        (3,) output (not aliasing ``a`` or ``b``).
    """
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]

@njit
def mat_vec2(Af, Ap, x, wp):
    """(Af − wp·Ap) @ x by loops (BLAS calls cost more than these small products).

    Parameters
    ----------
    Af, Ap : ndarray
        (m, n) the loaded body's and the propellant's arrays.
    x : ndarray
        (n,) vector.
    wp : float
        The propellant's weight (its burnt share).

    Returns
    -------
    ndarray
        (m,) the product (a new array).
    """
    m, n = Af.shape
    out = np.empty(m)
    for i in range(m):
        s = 0.0
        sp = 0.0
        for j in range(n):
            s += Af[i, j] * x[j]
            sp += Ap[i, j] * x[j]
        out[i] = s - wp * sp
    return out

@njit
def vec_mat2(x, Af, Ap, wp):
    """x @ (Af − wp·Ap) by loops.

    Parameters
    ----------
    x : ndarray
        (m,) vector.
    Af, Ap : ndarray
        (m, n) the loaded body's and the propellant's arrays.
    wp : float
        The propellant's weight (its burnt share).

    Returns
    -------
    ndarray
        (n,) the product (a new array).
    """
    m, n = Af.shape
    out = np.zeros(n)
    for i in range(m):
        xi = x[i]
        if xi != 0.0:
            for j in range(n):
                out[j] += xi * (Af[i, j] - wp * Ap[i, j])
    return out

@njit
def mat_vec(A, x):
    """A @ x by loops.

    Parameters
    ----------
    A : ndarray
        (m, n) matrix.
    x : ndarray
        (n,) vector.

    Returns
    -------
    ndarray
        (m,) the product (a new array).
    """
    m, n = A.shape
    out = np.empty(m)
    for i in range(m):
        s = 0.0
        for j in range(n):
            s += A[i, j] * x[j]
        out[i] = s
    return out

@njit
def vec_mat(x, A):
    """x @ A by loops.

    Parameters
    ----------
    x : ndarray
        (m,) vector.
    A : ndarray
        (m, n) matrix.

    Returns
    -------
    ndarray
        (n,) the product (a new array).
    """
    m, n = A.shape
    out = np.zeros(n)
    for i in range(m):
        xi = x[i]
        if xi != 0.0:
            for j in range(n):
                out[j] += xi * A[i, j]
    return out


@njit
def spd_solve(A, b):
    """x = A⁻¹ b for a symmetric positive definite A (the mass matrix 𝕄 and its blocks) by
    Cholesky, A = L Lᵀ, in plain loops: 3× faster than the LAPACK call for the (6 + n)²
    systems here. A pivot that is not positive (A not numerically SPD) falls back to the
    general solve.

    Parameters
    ----------
    A : ndarray
        ``(m, m)``, symmetric (only its lower triangle is read by the Cholesky path).
    b : ndarray
        Right-hand side, ``(m,)``.

    Returns
    -------
    ndarray
        The solution x, ``(m,)`` (a new array).
    """
    n = A.shape[0]
    L = np.empty((n, n))
    x = np.empty(n)
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return np.linalg.solve(np.ascontiguousarray(A), np.ascontiguousarray(b))
        d = np.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            t = A[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
    for i in range(n):  # L z = b
        t = b[i]
        for k in range(i):
            t -= L[i, k] * x[k]
        x[i] = t / L[i, i]
    for i in range(n - 1, -1, -1):  # Lᵀ x = z
        t = x[i]
        for k in range(i + 1, n):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]
    return x


@njit
def body_inertia_terms(y, body_f, body_p, elastic, burnt, b, Mm, dQ):
    """Subtract Q(ω, q, q̇) and the elastic forces from b (which holds the external loads),
    fill 𝕄(q) into Mm, and — when dQ has 2n columns — the main part of ∂(Q + [0; 0; Kq +
    Dq̇])/∂(q, q̇) into dQ (the gyroscopic and centrifugal terms linear in ω; those that are
    small with q̇ are left out: this is only for the linear part L).

    Parameters
    ----------
    y : ndarray
        State ``(13 + 2n,)`` or longer (a flight's adds its air path): R, Q, v_B, ω_B, q, q̇
        (`flexbody.motion.state_slices`).
    body_f, body_p : tuple
        `pack_body` of the loaded body and of the propellant (zeros without one).
    elastic : tuple
        (K_q, D_q), each ``(n, n)``.
    burnt : float
        Share of the propellant burnt (0: the loaded body).
    b : ndarray
        ``(6 + n,)``, in place: the external loads [F; G; f] on entry, b = [F; G; f] − Q −
        [0; 0; K q + D q̇] on return.
    Mm : ndarray
        ``(6 + n, 6 + n)`` output, overwritten: 𝕄(q) for the accelerations (a, ω̇, q̈).
    dQ : ndarray
        ``(6 + n, 2n)`` output, overwritten, columns (q, q̇); any other shape (e.g.
        ``(0, 0)``) skips the derivative.

    Returns
    -------
    ndarray
        ``(n, 9)``: ∂J/∂q_k at q (row k a row-major 3×3), for `mass_matrix_term`.
    """
    mf, cf, J0f, Pf, H0f, Mqf, J1f, J2f, H1f, Gf = body_f
    mp, cp, J0p, Pp, H0p, Mqp, J1p, J2p, H1p, Gp = body_p
    Kq, Dq = elastic
    n = Kq.shape[0]
    q = y[E0:E0 + n]
    qd = y[E0 + n:E0 + 2 * n]
    w = y[W0:W0 + 3]
    m = mf[0] - burnt * mp[0]
    c = cf - burnt * cp
    # Inertia terms at q (as FlexibleBody.quadratic_velocity and generalized_mass), each
    # tensor as loaded − burnt·propellant.
    x = mat_vec2(J2f, J2p, q, burnt).reshape(n, 9)
    j1x = np.empty((n, 9))
    dJ = np.empty((n, 9))
    for k in range(n):
        for ab in range(9):
            j1x[k, ab] = J1f[k, ab] - burnt * J1p[k, ab] + x[k, ab]
    for k in range(n):
        for a in range(3):
            for bb in range(3):
                dJ[k, 3 * a + bb] = j1x[k, 3 * a + bb] + x[k, 3 * bb + a]
    Jf = vec_mat(q, j1x)
    for ab in range(9):
        Jf[ab] += J0f[ab] - burnt * J0p[ab]
    Hq = vec_mat2(q, H1f, H1p, burnt).reshape(3, n)
    Hdot = vec_mat2(qd, H1f, H1p, burnt).reshape(3, n)
    Pm = np.empty((3, n))
    for i in range(3):
        for k in range(n):
            Pm[i, k] = Pf[i, k] - burnt * Pp[i, k]
            Hq[i, k] += H0f[i, k] - burnt * H0p[i, k]
    Jdot = vec_mat(qd, dJ)
    ct = c + mat_vec(Pm, q)
    Pqd = mat_vec(Pm, qd)
    tmp3 = np.empty(3)
    J33 = Jf.reshape(3, 3)
    Jw = mat_vec(J33, w)
    cw = np.empty(3)
    cross_into(w, ct, cw)
    cw += 2.0 * Pqd
    cross_into(w, cw, tmp3)
    b[0:3] -= tmp3
    hv = Jw + mat_vec(Hq, qd)
    cross_into(w, hv, tmp3)
    b[3:6] -= mat_vec(Jdot.reshape(3, 3), w) + mat_vec(Hdot, qd) + tmp3
    gw = vec_mat2(w, Gf, Gp, burnt).reshape(n, n)
    ww = np.empty(9)
    for a in range(3):
        for bb in range(3):
            ww[3 * a + bb] = w[a] * w[bb]
    b[6:] -= (mat_vec(gw, qd) - 0.5 * mat_vec(dJ, ww)) + mat_vec(Kq, q) + mat_vec(Dq, qd)
    # 𝕄(q).
    for i in range(6 + n):
        for j in range(6 + n):
            Mm[i, j] = 0.0
    for i in range(3):
        Mm[i, i] = m
    Mm[0, 4], Mm[0, 5] = ct[2], -ct[1]
    Mm[1, 3], Mm[1, 5] = -ct[2], ct[0]
    Mm[2, 3], Mm[2, 4] = ct[1], -ct[0]
    Mm[4, 0], Mm[5, 0] = ct[2], -ct[1]
    Mm[3, 1], Mm[5, 1] = -ct[2], ct[0]
    Mm[3, 2], Mm[4, 2] = ct[1], -ct[0]
    for i in range(3):
        for j in range(3):
            Mm[3 + i, 3 + j] = J33[i, j]
    for i in range(3):
        for k in range(n):
            Mm[i, 6 + k] = Pm[i, k]
            Mm[6 + k, i] = Pm[i, k]
            Mm[3 + i, 6 + k] = Hq[i, k]
            Mm[6 + k, 3 + i] = Hq[i, k]
    for k in range(n):
        for kk in range(n):
            Mm[6 + k, 6 + kk] = Mqf[k, kk] - burnt * Mqp[k, kk]
    if dQ.shape[1] == 2 * n and n > 0:
        for i in range(6 + n):
            for j in range(2 * n):
                dQ[i, j] = 0.0
        wx = np.zeros((3, 3))
        wx[0, 1], wx[0, 2], wx[1, 0] = -w[2], w[1], w[2]
        wx[1, 2], wx[2, 0], wx[2, 1] = -w[0], -w[1], w[0]
        wwx = wx @ wx
        for k in range(n):
            # Q_t = ω×(ω×c_total) + 2ω×Pq̇: ∂/∂q_k = [ω×]²P_k, ∂/∂q̇_k = 2[ω×]P_k.
            for i in range(3):
                s1 = 0.0
                s2 = 0.0
                for j in range(3):
                    s1 += wwx[i, j] * Pm[j, k]
                    s2 += wx[i, j] * Pm[j, k]
                dQ[i, k] = s1
                dQ[i, n + k] = 2.0 * s2
            # Q_r ∋ J̇ω + ω×(Jω + Hq̇): ∂/∂q̇_k = (∂J/∂q_k)ω + [ω×]H_k, ∂/∂q_k = [ω×](∂J/∂q_k)ω.
            dJw = np.empty(3)
            for i in range(3):
                dJw[i] = dJ[k, 3 * i] * w[0] + dJ[k, 3 * i + 1] * w[1] + dJ[k, 3 * i + 2] * w[2]
            for i in range(3):
                s1 = 0.0
                s2 = 0.0
                for j in range(3):
                    s1 += wx[i, j] * dJw[j]
                    s2 += wx[i, j] * Hq[j, k]
                dQ[3 + i, k] = s1
                dQ[3 + i, n + k] = dJw[i] + s2
        # Q_k ∋ G(ω)q̇ − ½ ωᵀ(∂J/∂q_k)ω: ∂/∂q̇ = G(ω), ∂/∂q_l = −Σ ωωᵀ : J2_kl (symmetric).
        for k in range(n):
            for ll in range(n):
                s = 0.0
                for ab in range(9):
                    s += (J2f[9 * k + ab, ll] - burnt * J2p[9 * k + ab, ll]) * ww[ab]
                dQ[6 + k, ll] = -s + Kq[k, ll]
                dQ[6 + k, n + ll] = gw[k, ll] + Dq[k, ll]
    return dJ


def pack_flat(body) -> np.ndarray:
    """`pack_body` and (K_q, D_q) of ``body`` in one contiguous buffer (`unpack_flat`): a
    call from Python then hands the compiled code one array instead of twelve, whose
    checking costs more than the body's whole right-hand side.

    Parameters
    ----------
    body : flexbody.body.FlexibleBody
        The reduced body, n elastic coordinates.

    Returns
    -------
    ndarray
        ``(13 + 15 n + 16 n²,)`` float64: the `pack_body` arrays flattened in order, then K_q
        and D_q.
    """
    parts = (*pack_body(body), np.asarray(body.Kq, dtype=float), np.asarray(body.Dq,
                                                                          dtype=float))
    return np.ascontiguousarray(np.concatenate([np.ravel(a) for a in parts]))


@njit
def unpack_flat(buf, n):
    """The (`pack_body` tuple, (K_q, D_q)) views of a `pack_flat` buffer.

    Parameters
    ----------
    buf : ndarray
        The buffer of a body with ``n`` elastic coordinates.
    n : int
        Number of elastic coordinates.

    Returns
    -------
    body : tuple
        The ten `pack_body` arrays (views).
    elastic : tuple
        (K_q, D_q), each ``(n, n)`` (views).
    """
    o = 13
    m, c, J0 = buf[0:1], buf[1:4], buf[4:13]
    P = buf[o:o + 3 * n].reshape((3, n))
    o += 3 * n
    H0 = buf[o:o + 3 * n].reshape((3, n))
    o += 3 * n
    Mq = buf[o:o + n * n].reshape((n, n))
    o += n * n
    J1 = buf[o:o + 9 * n].reshape((n, 9))
    o += 9 * n
    J2 = buf[o:o + 9 * n * n].reshape((9 * n, n))
    o += 9 * n * n
    H1 = buf[o:o + 3 * n * n].reshape((n, 3 * n))
    o += 3 * n * n
    G = buf[o:o + 3 * n * n].reshape((3, n * n))
    o += 3 * n * n
    Kq = buf[o:o + n * n].reshape((n, n))
    o += n * n
    Dq = buf[o:o + n * n].reshape((n, n))
    return (m, c, J0, P, H0, Mq, J1, J2, H1, G), (Kq, Dq)


@njit
def free_rhs_flat(y, buf, n, ext, out):
    """`free_rhs` of the body packed by `pack_flat` (no propellant share).

    Parameters
    ----------
    y : ndarray
        State ``(13 + 2n,)``.
    buf : ndarray
        `pack_flat` of the body.
    n : int
        Number of elastic coordinates.
    ext : ndarray
        ``(6 + n,)`` external loads [F; G; f] (B axes, G about the B origin).
    out : ndarray
        ``(13 + 2n,)`` output: ẏ.
    """
    body, elastic = unpack_flat(buf, n)
    free_rhs(y, body, body, elastic, ext, out)  # the body again as a propellant of share 0


@njit
def quat_rate_into(y, out):
    """Q̇ = ½ Q ⊗ (0, ω_B) + (1 − |Q|²) Q (the second term pulls |Q| back to 1) into
    ``out[Q0:Q0 + 4]``.

    Parameters
    ----------
    y : ndarray
        State (the offsets: Q at Q0, ω_B [rad/s] at W0).
    out : ndarray
        The state's rate; its quaternion entries are written.
    """
    qt = y[Q0:Q0 + 4]
    p_, q_, r_ = y[W0], y[W0 + 1], y[W0 + 2]
    drift = 1.0 - (qt[0] * qt[0] + qt[1] * qt[1] + qt[2] * qt[2] + qt[3] * qt[3])
    out[Q0] = 0.5 * (-qt[1] * p_ - qt[2] * q_ - qt[3] * r_) + drift * qt[0]
    out[Q0 + 1] = 0.5 * (qt[0] * p_ + qt[2] * r_ - qt[3] * q_) + drift * qt[1]
    out[Q0 + 2] = 0.5 * (qt[0] * q_ + qt[3] * p_ - qt[1] * r_) + drift * qt[2]
    out[Q0 + 3] = 0.5 * (qt[0] * r_ + qt[1] * q_ - qt[2] * p_) + drift * qt[3]


@njit
def free_rhs(y, body_f, body_p, elastic, ext, out):
    """ẏ of the free-flying body under the generalized external loads ``ext`` into ``out``.

    Parameters
    ----------
    y : ndarray
        State ``(13 + 2n,)``: R [m, I], Q (B → I), v_B [m/s], ω_B [rad/s], q, q̇.
    body_f, body_p : tuple
        `pack_body` of the body, and of a propellant whose share is 0 here (``body_f`` again
        serves: it is multiplied by 0).
    elastic : tuple
        (K_q, D_q), each ``(n, n)``.
    ext : ndarray
        ``(6 + n,)`` external loads [F (N, B axes); G (N·m about the B origin, B axes); f].
    out : ndarray
        ``(13 + 2n,)`` output: Ṙ = C v, the quaternion rate (with the term pulling |Q| back to
        1), v̇ = a − ω × v, ω̇, q̇, q̈ from 𝕄 acc = ext − Q − [0; 0; K q + D q̇].
    """
    n = elastic[0].shape[0]
    nw = 6 + n
    b = ext.copy()
    Mm = np.empty((nw, nw))
    body_inertia_terms(y, body_f, body_p, elastic, 0.0, b, Mm, np.empty((0, 0)))
    acc = spd_solve(Mm, b)
    C = np.empty((3, 3))
    quat_matrix_into(y[Q0:Q0 + 4], C)
    v = y[V0:V0 + 3]
    w = y[W0:W0 + 3]
    out[R0:R0 + 3] = mat_vec(C, v)
    quat_rate_into(y, out)
    wv = np.empty(3)
    cross_into(w, v, wv)
    out[V0:V0 + 3] = acc[0:3] - wv
    out[W0:W0 + 3] = acc[3:6]
    out[E0:E0 + n] = y[E0 + n:E0 + 2 * n]
    out[E0 + n:E0 + 2 * n] = acc[6:]


__all__ = ["B_C", "B_G", "B_H0", "B_H1", "B_J0", "B_J1", "B_J2", "B_MASS", "B_MQ", "B_P",
           "body_inertia_terms", "cross_into", "free_rhs", "free_rhs_flat", "mat_vec", "mat_vec2",
           "pack_body", "pack_flat", "quat_matrix_into", "quat_rate_into", "spd_solve",
           "unpack_flat", "vec_mat", "vec_mat2"]
