"""The exponential integrator's step, dense output and linearization, compiled with the flight
kernel (optional: numba).

Step for step the arithmetic of `dynamics.etd` (the numpy reference, which the tests compare
this with) around the compiled right-hand side of `dynamics.kernel`, so that one step is one
call: four right-hand sides, the φ-functions and the modal sums in loops. The linearization
(`linearize`) differences the loads, maps them through the phase's mass matrix
(`dynamics.jacobian`), and diagonalizes A; with an ill-conditioned eigenvector matrix it falls
back to the structure's own A, as `integrate.linear_part` does.
"""

from __future__ import annotations

import numpy as np

from ..flexbody.compiled import spd_solve
from ..jit import njit, njit_inlined
from .equations import ELASTIC_START, FREE, OMEGA_START, QUATERNION_START, RAIL, VELOCITY_START
from .etd import INV_FACT, MAX_COND, TAYLOR_TERMS
from .kernel import (
    P_ELASTIC,
    cg_state,
    conditions,
    environment_state,
    external_loads,
    inertia_terms,
    load_jacobian,
    mass_matrix_term,
    rail_block,
    rhs,
)

_TERMS = TAYLOR_TERMS


@njit
def phi5(lam, tau):
    """φ₀ … φ₄ (5, m) of τλ (complex), Taylor series where |τλ| < 1.

    Parameters
    ----------
    lam : ndarray
        Eigenvalues λ [1/s], complex, ``(m,)``.
    tau : float
        Time span τ [s].

    Returns
    -------
    ndarray
        Complex ``(5, m)``: ``out[k, i]`` = φ_k(τλ_i) (`etd.phi_functions`).
    """
    m = lam.size
    out = np.empty((5, m), dtype=np.complex128)
    for i in range(m):
        z = tau * lam[i]
        if abs(z) < 1.0:
            for k in range(5):
                acc = INV_FACT[_TERMS + k] + 0j
                for j in range(_TERMS - 1, -1, -1):
                    acc = acc * z + INV_FACT[j + k]
                out[k, i] = acc
        else:
            out[0, i] = np.exp(z)
            for k in range(1, 5):
                out[k, i] = (out[k - 1, i] - INV_FACT[k - 1]) / z
    return out


@njit
def _split(x, Vi, e0, m):
    """(z = V⁻¹ x_e, r) of a state vector."""
    size = x.size
    z = np.zeros(m, dtype=np.complex128)
    for i in range(m):
        s = 0j
        for j in range(m):
            s += Vi[i, j] * x[e0 + j]
        z[i] = s
    r = np.empty(size - m)
    for i in range(e0):
        r[i] = x[i]
    for i in range(e0 + m, size):
        r[i - m] = x[i]
    return z, r


@njit
def _comb(ph, tau, cs, ks, zs, rs, V, CV, e0, m, size):
    """Σ_j c_j φ_{k_j}(τL) x_j (`etd.LinearPart.combine` with one τ): (x, ez)."""
    nt = cs.size
    ez = np.zeros(m, dtype=np.complex128)
    rz = np.zeros(m, dtype=np.complex128)
    nr = size - m
    r = np.zeros(nr)
    for j in range(nt):
        c = cs[j]
        k = ks[j]
        for i in range(m):
            ez[i] += c * ph[k, i] * zs[j, i]
            rz[i] += (c * tau) * ph[k + 1, i] * zs[j, i]
        ck = c * INV_FACT[k]
        for i in range(nr):
            r[i] += ck * rs[j, i]
    x = np.empty(size)
    for i in range(m):
        s = 0.0
        for j in range(m):
            s += (V[i, j] * ez[j]).real
        x[e0 + i] = s
    for i in range(nr):
        s = r[i]
        for j in range(m):
            s += (CV[i, j] * rz[j]).real
        if i < e0:
            x[i] = s
        else:
            x[i + m] = s
    return x, ez


@njit
def _lin_apply(x, A, C, e0, m):
    """L x."""
    size = x.size
    out = np.zeros(size)
    for i in range(m):
        s = 0.0
        for j in range(m):
            s += A[i, j] * x[e0 + j]
        out[e0 + i] = s
    for i in range(size - m):
        s = 0.0
        for j in range(m):
            s += C[i, j] * x[e0 + j]
        if i < e0:
            out[i] = s
        else:
            out[i + m] = s
    return out


@njit_inlined
def _f(t, y, phase, P, flags):
    out = np.empty(y.size)
    fl, bad = rhs(t, y, phase, P, out)
    if fl != 0.0 and flags[0] == 0.0:
        flags[0], flags[1] = fl, bad
    return out


@njit
def step(t, y, h, f0, lam, V, Vi, CV, A, C, phase, P):
    """One ETDRK4 step with the elastic corrector (`etd.etd4_step`). Returns (y1, err,
    dense_z (4, m), dense_r (4, r), flags (2,), after (10,)): the dense data are the (z, r)
    of y, N0, b1, b2; flags the first non-zero aerodynamic status of the stages; after the
    CG state (`kernel.cg_state`) and the conditions (`kernel.conditions`) at (t + h, y1),
    which the events, the guard and the next linearization read (one call instead of
    three).

    Parameters
    ----------
    t : float
        Time at the step's start [s].
    y : ndarray
        State there, ``(size,)``.
    h : float
        Step size [s].
    f0 : ndarray
        ẏ at (t, y), ``(size,)``.
    lam : ndarray
        Eigenvalues of A [1/s], complex, ``(2n,)``.
    V, Vi : ndarray
        Eigenvectors of A and their inverse, complex, ``(2n, 2n)``.
    CV : ndarray
        C V, complex, ``(size − 2n, 2n)``.
    A, C : ndarray
        The linear part's blocks ∂ė/∂e ``(2n, 2n)`` and ∂ṙ/∂e ``(size − 2n, 2n)``, real
        (`etd.LinearPart`).
    phase : int
        ``RAIL``, ``FREE`` or ``HOLD`` (`dynamics.equations`).
    P : tuple
        the packed flight data (`kernel.pack`).

    Returns
    -------
    y1 : ndarray
        The state at t + h, ``(size,)``.
    err : ndarray
        The error estimate, ``(size,)``, zero in the elastic rows.
    dense_z : ndarray
        Complex ``(4, 2n)``: the modal parts of the dense data (y, N0, b1, b2).
    dense_r : ndarray
        ``(4, size − 2n)``: their non-elastic rows.
    flags : ndarray
        ``(2,)``: the first non-zero aerodynamic status (flag, value) of the stages.
    after : ndarray
        ``(10,)``: CG position [m] and velocity [m/s] in I, then dynamic pressure [Pa],
        Mach, burnt share and |ω| [rad/s], at (t + h, y1).
    """
    e0 = ELASTIC_START
    m = lam.size
    size = y.size
    flags = np.zeros(2)
    N0 = f0 - _lin_apply(y, A, C, e0, m)
    zy, ry = _split(y, Vi, e0, m)
    zN0, rN0 = _split(N0, Vi, e0, m)
    hh = 0.5 * h
    ph2 = phi5(lam, hh)
    ph1 = phi5(lam, h)
    nr = size - m
    zs = np.empty((4, m), dtype=np.complex128)
    rs = np.empty((4, nr))
    cs2 = np.array([1.0, hh])
    ks01 = np.array([0, 1])
    # Stage a.
    zs[0], rs[0], zs[1], rs[1] = zy, ry, zN0, rN0
    a, eza = _comb(ph2, hh, cs2, ks01, zs[:2], rs[:2], V, CV, e0, m, size)
    fa = _f(t + hh, a, phase, P, flags)
    zNa, rNa = _split(fa - _lin_apply(a, A, C, e0, m), Vi, e0, m)
    # Stage b.
    zs[1], rs[1] = zNa, rNa
    b, _ = _comb(ph2, hh, cs2, ks01, zs[:2], rs[:2], V, CV, e0, m, size)
    fb = _f(t + hh, b, phase, P, flags)
    zNb, rNb = _split(fb - _lin_apply(b, A, C, e0, m), Vi, e0, m)
    # Stage c = φ0 a + hh φ1 (2 Nb − N0).
    za, ra = _split(a, Vi, e0, m)
    zs[0], rs[0] = za, ra
    zs[1], rs[1] = 2.0 * zNb - zN0, 2.0 * rNb - rN0
    cc, _ = _comb(ph2, hh, cs2, ks01, zs[:2], rs[:2], V, CV, e0, m, size)
    fc = _f(t + h, cc, phase, P, flags)
    Nc = fc - _lin_apply(cc, A, C, e0, m)
    zNc, rNc = _split(Nc, Vi, e0, m)
    zb1 = -3.0 * zN0 + 2.0 * zNa + 2.0 * zNb - zNc
    rb1 = -3.0 * rN0 + 2.0 * rNa + 2.0 * rNb - rNc
    zb2 = 2.0 * zN0 - 2.0 * zNa - 2.0 * zNb + 2.0 * zNc
    rb2 = 2.0 * rN0 - 2.0 * rNa - 2.0 * rNb + 2.0 * rNc
    zs[0], rs[0], zs[1], rs[1] = zy, ry, zN0, rN0
    zs[2], rs[2], zs[3], rs[3] = zb1, rb1, zb2, rb2
    y1, _ = _comb(ph1, h, np.array([1.0, h, h, 2 * h]), np.array([0, 1, 2, 3]), zs, rs, V, CV,
                  e0, m, size)
    f1 = _f(t + h, y1, phase, P, flags)
    zdN, rdN = _split(f1 - _lin_apply(y1, A, C, e0, m) - Nc, Vi, e0, m)
    zs[0], rs[0], zs[1], rs[1] = zdN, rdN, zdN, rdN
    corr, _ = _comb(ph1, h, np.array([4.0 * h, -h]), np.array([3, 2]), zs[:2], rs[:2], V, CV,
                    e0, m, size)
    err = corr.copy()
    for i in range(m):
        err[e0 + i] = 0.0
        y1[e0 + i] += corr[e0 + i]
    dz = np.empty((4, m), dtype=np.complex128)
    dr = np.empty((4, nr))
    dz[0], dr[0], dz[1], dr[1] = zy, ry, zN0, rN0
    dz[2], dr[2] = zb1 - zdN, rb1 - rdN
    dz[3], dr[3] = zb2 + 2.0 * zdN, rb2 + 2.0 * rdN
    # N at the dense output's mid-step state: the quadratic's middle for the elastic rows of
    # y1 and for the dense output (`etd.etd4_step`).
    ym = dense(t, h, dz, dr, np.array([t + hh]), lam, V, CV, size)[0]
    fm = _f(t + hh, ym, phase, P, flags)
    zNm, rNm = _split(fm - _lin_apply(ym, A, C, e0, m), Vi, e0, m)
    zN1 = zNc + zdN
    rN1 = rNc + rdN
    dz[2], dr[2] = -3.0 * zN0 + 4.0 * zNm - zN1, -3.0 * rN0 + 4.0 * rNm - rN1
    dz[3], dr[3] = 2.0 * zN0 - 4.0 * zNm + 2.0 * zN1, 2.0 * rN0 - 4.0 * rNm + 2.0 * rN1
    y_el, _ = _comb(ph1, h, np.array([1.0, h, h, 2 * h]), np.array([0, 1, 2, 3]), dz, dr, V, CV,
                    e0, m, size)
    for i in range(m):
        y1[e0 + i] = y_el[e0 + i]
    after = np.empty(10)
    after[:6] = cg_state(t + h, y1, P)
    qbar, mach, burnt, w = conditions(t + h, y1, P)
    after[6], after[7], after[8], after[9] = qbar, mach, burnt, w
    return y1, err, dz, dr, flags, after


@njit_inlined
def _dense_point(t0, h, dz, dr, t, lam, V, CV, size):
    """(x, z, θ) at time ``t`` inside a step: the state, its elastic rows' modal coordinates
    and the step fraction (`etd.dense_output`)."""
    tau = t - t0
    th = tau / h
    ph = phi5(lam, tau)
    x, ez = _comb(ph, tau, np.array([1.0, tau, tau * th, 2.0 * tau * th * th]),
                  np.array([0, 1, 2, 3]), dz, dr, V, CV, ELASTIC_START, lam.size, size)
    return x, ez, th


@njit
def dense(t0, h, dz, dr, times, lam, V, CV, size):
    """States (len(times), size) inside a step (`etd.dense_output`).

    Parameters
    ----------
    t0 : float
        Time at the step's start [s].
    h : float
        Step size [s].
    dz, dr : ndarray
        The step's dense data (`step`): complex ``(4, 2n)`` and real ``(4, size − 2n)``.
    times : ndarray
        Times [s] in [t0, t0 + h], ``(k,)``.
    lam : ndarray
        Eigenvalues of the step's A [1/s], complex, ``(2n,)``.
    V : ndarray
        Their eigenvectors, complex, ``(2n, 2n)``.
    CV : ndarray
        C V, complex, ``(size − 2n, 2n)``.
    size : int
        Size of the state.

    Returns
    -------
    ndarray
        The states, ``(k, size)``.
    """
    out = np.empty((times.size, size))
    for i in range(times.size):
        out[i] = _dense_point(t0, h, dz, dr, times[i], lam, V, CV, size)[0]
    return out


@njit
def dense_rates(t0, h, dz, dr, times, lam, V, CV, size):
    """(states, rates) (len(times), size) inside a step (`etd.dense_rates`): ẏ = L y + N(θ)
    of the step's quadratic N."""
    e0 = ELASTIC_START
    m = lam.size
    nr = size - m
    out = np.empty((times.size, size))
    rates = np.empty((times.size, size))
    for i in range(times.size):
        x, ez, th = _dense_point(t0, h, dz, dr, times[i], lam, V, CV, size)
        out[i] = x
        th2 = th * th
        for j in range(m):
            s = 0.0
            for k in range(m):
                s += (V[j, k] * (lam[k] * ez[k] + dz[1, k] + th * dz[2, k]
                                 + th2 * dz[3, k])).real
            rates[i, e0 + j] = s
        for j in range(nr):
            s = dr[1, j] + th * dr[2, j] + th2 * dr[3, j]
            for k in range(m):
                s += (CV[j, k] * ez[k]).real
            if j < e0:
                rates[i, j] = s
            else:
                rates[i, j + m] = s
    return out, rates


@njit
def _rows(phase, Mm, jb, n, size):
    m = 2 * n
    A = np.zeros((m, m))
    for i in range(n):
        A[i, n + i] = 1.0
    C = np.zeros((size - m, m))
    if phase == FREE:
        dacc = np.linalg.solve(Mm, jb)
        for i in range(n):
            A[n + i] = dacc[6 + i]
        for i in range(3):
            C[7 + i] = dacc[i]
            C[10 + i] = dacc[3 + i]
    elif phase == RAIL:
        rhs_ = np.empty((n + 1, m))
        rhs_[0] = jb[0]
        for k in range(n):
            rhs_[1 + k] = jb[6 + k]
        dacc = np.linalg.solve(rail_block(Mm, n), rhs_)
        for i in range(n):
            A[n + i] = dacc[1 + i]
        C[7] = dacc[0]
    else:  # HOLD
        dq = np.linalg.solve(np.ascontiguousarray(Mm[6:, 6:]), np.ascontiguousarray(jb[6:]))
        for i in range(n):
            A[n + i] = dq[i]
    return A, C


@njit
def _modal(A, C):
    lam, V = np.linalg.eig(A.astype(np.complex128))
    Vi = np.linalg.inv(V)
    CV = C.astype(np.complex128) @ V
    n1 = 0.0
    n2 = 0.0
    m = A.shape[0]
    for j in range(m):  # cond₁(V) = ‖V‖₁‖V⁻¹‖₁
        s1 = 0.0
        s2 = 0.0
        for i in range(m):
            s1 += abs(V[i, j])
            s2 += abs(Vi[i, j])
        n1 = max(n1, s1)
        n2 = max(n2, s2)
    return lam, V, Vi, CV, n1 * n2


@njit_inlined
def _reuse(A, V, Vi, h, limit):
    """Diagonal of V⁻¹AV when the last step's eigenvectors still nearly diagonalize A — the
    off-diagonal rate times the step ``h`` below ``limit`` in every row — else an empty
    array. The rest of V⁻¹AV goes to N (any L is exact; this one only must keep N slow)."""
    m = A.shape[0]
    AV = A.astype(np.complex128) @ V
    T = Vi @ AV
    lam = np.empty(m, dtype=np.complex128)
    for i in range(m):
        off = 0.0
        for j in range(m):
            if j != i:
                off += abs(T[i, j])
        if off * h > limit:
            return np.empty(0, dtype=np.complex128)
        lam[i] = T[i, i]
    return lam


@njit_inlined
def _diag_real(V, lam, Vi):
    """Re(V diag(λ) V⁻¹): the A that the exponential with these (λ, V) represents."""
    m = lam.size
    out = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            s = 0.0
            for k in range(m):
                s += (V[i, k] * lam[k] * Vi[k, j]).real
            out[i, j] = s
    return out


@njit
def linearize(t, y, phase, P, scale, jb_struct, V_prev, Vi_prev, h_prev, reuse_limit):
    """(lam, V, Vi, CV, A_L, C, f0, kind, flags, ratio) at (t, y) (module docstring); ``kind``
    0: a fresh eigen-decomposition, 1: the last eigenvectors reused (`_reuse`), 2: the
    structural fallback; ``ratio`` the largest entry of the non-structural part of ∂f_q/∂q
    (aerodynamic and thrust stiffness) over the largest of K_q.

    Parameters
    ----------
    t : float
        Time [s].
    y : ndarray
        State, ``(size,)``.
    phase : int
        ``RAIL``, ``FREE`` or ``HOLD`` (`dynamics.equations`).
    P : tuple
        the packed flight data (`kernel.pack`).
    scale : ndarray
        ``(2n,)``: typical magnitudes of (q, q̇), the floor of the difference steps
        (`kernel.load_jacobian`).
    jb_struct : ndarray
        ``(6 + n, 2n)``: ∂b/∂(q, q̇) of the structure alone
        (`jacobian.structural_loads_jacobian`), for ``ratio`` and the fallback.
    V_prev, Vi_prev : ndarray
        The last linearization's eigenvectors and their inverse, complex ``(2n, 2n)``; any
        other shape (e.g. ``(0, 0)``) for none.
    h_prev : float
        The last step's size [s]; ≤ 0: no reuse.
    reuse_limit : float
        Reuse ``V_prev`` while the off-diagonal rate of V⁻¹AV times ``h_prev`` stays below this.

    Returns
    -------
    lam : ndarray
        Eigenvalues of A [1/s], complex, ``(2n,)``.
    V, Vi : ndarray
        Eigenvectors and their inverse, complex, ``(2n, 2n)``.
    CV : ndarray
        C V, complex, ``(size − 2n, 2n)``.
    A_L : ndarray
        ``(2n, 2n)``: the A the exponential represents: ∂ė/∂e (kind 0), Re V diag(λ) V⁻¹
        (kind 1), the structure's alone (kind 2).
    C : ndarray
        ∂ṙ/∂e, ``(size − 2n, 2n)`` (the structure's alone for kind 2).
    f0 : ndarray
        ẏ at (t, y), ``(size,)``.
    kind : int
        0 fresh, 1 reused, 2 structural fallback.
    flags : ndarray
        ``(2,)``: the aerodynamic status (flag, value) of the right-hand side at (t, y).
    ratio : float
        Aerodynamic and thrust stiffness over the structural (largest entries).
    """
    n = P[P_ELASTIC][0].shape[0]
    nw = 6 + n
    size = y.size
    jb = np.empty((nw, 2 * n))
    Mm = np.empty((nw, nw))
    b0 = np.empty(nw)
    flags = np.zeros(2)
    load_jacobian(t, y, P, scale, jb, Mm, b0, phase)
    f0 = _f(t, y, phase, P, flags)
    num = 0.0
    den = 0.0
    for i in range(n):
        for j in range(n):
            num = max(num, abs(jb[6 + i, j] - jb_struct[6 + i, j]))
            den = max(den, abs(jb_struct[6 + i, j]))
    ratio = num / den if den > 0 else 0.0
    A, C = _rows(phase, Mm, jb, n, size)
    if V_prev.shape[0] == 2 * n and h_prev > 0:
        lam = _reuse(A, V_prev, Vi_prev, h_prev, reuse_limit)
        if lam.size == 2 * n:
            CV = C.astype(np.complex128) @ V_prev
            return (lam, V_prev, Vi_prev, CV, _diag_real(V_prev, lam, Vi_prev), C, f0, 1, flags,
                    ratio)
    lam, V, Vi, CV, cond = _modal(A, C)
    ok = cond <= MAX_COND
    for i in range(lam.size):
        if not (np.isfinite(lam[i].real) and np.isfinite(lam[i].imag)):
            ok = False
    if not ok:
        A, C = _rows(phase, Mm, jb_struct, n, size)
        lam, V, Vi, CV, cond = _modal(A, C)
        return lam, V, Vi, CV, A, C, f0, 2, flags, ratio
    return lam, V, Vi, CV, A, C, f0, 0, flags, ratio




@njit_inlined
def _perturbed(y0, j, d, yp):
    """``y0`` with minimal-state coordinate j moved by d into ``yp``: the attitude (j < 3) as
    Q₀ ⊗ (cos(d/2), sin(d/2) e_j), the rest (v, ω, q, q̇, contiguous from v) additively."""
    yp[:] = y0
    if j < 3:
        q0 = y0[QUATERNION_START:QUATERNION_START + 4]
        c, s = np.cos(0.5 * d), np.sin(0.5 * d)
        e = np.zeros(3)
        e[j] = s
        yp[QUATERNION_START] = q0[0] * c - q0[1] * e[0] - q0[2] * e[1] - q0[3] * e[2]
        yp[QUATERNION_START + 1] = q0[0] * e[0] + q0[1] * c + q0[2] * e[2] - q0[3] * e[1]
        yp[QUATERNION_START + 2] = q0[0] * e[1] - q0[1] * e[2] + q0[2] * c + q0[3] * e[0]
        yp[QUATERNION_START + 3] = q0[0] * e[2] + q0[1] * e[1] - q0[2] * e[0] + q0[3] * c
    else:
        yp[VELOCITY_START + (j - 3)] += d


@njit
def _external(y, P, e):
    """The generalized external loads [F; G; f] at (0, y) into ``e`` (the environment at y);
    returns the aerodynamic status."""
    n = P[P_ELASTIC][0].shape[0]
    burnt, C, rho, a_snd, g, wind_b = environment_state(0.0, y, P)
    F = np.empty(3)
    G = np.empty(3)
    f = np.empty(n)
    fl, bad = external_loads(0.0, y, P, burnt, C, rho, a_snd, g, wind_b, F, G, f)
    e[0:3] = F
    e[3:6] = G
    e[6:] = f
    return fl, bad


@njit
def minimal_jacobian_at_rest(y0, P, scales, h_rel, out):
    """`minimal_jacobian` at a state with ω₀ = 0 and q̇₀ = 0 (every trim of
    `stability.trim`), from the structure of the equations instead of whole right-hand sides.

    With acc = (a, ω̇, q̈) = 𝕄(q)⁻¹ b and b = e − Q(ω, q, q̇) − [0; 0; K q + D q̇]:

        ∂acc/∂x_j = 𝕄⁻¹ (∂e/∂x_j − ∂Q/∂x_j − ∂[0; 0; Kq + Dq̇]/∂x_j − (∂𝕄/∂x_j) acc₀).

    Q is quadratic in (ω, q̇) (`kernel.inertia_terms`: centrifugal, Coriolis, gyroscopic), so
    ∂Q/∂x = 0 at ω₀ = q̇₀ = 0; the structure's terms are −K, −D; 𝕄 depends on q alone, and
    (∂𝕄/∂q_k)·acc₀ is exact (`kernel.mass_matrix_term`). Only the external loads e (the
    aerodynamics, gravity and any thrust, with the air and the wind at each perturbed state) are
    differenced, centrally with the same steps as `minimal_jacobian`; one 𝕄 at the trim
    serves every column. v̇ = a − ω × v adds ∂/∂ω_j = v₀ × e_j. Returns the aerodynamic
    status flags.

    Parameters
    ----------
    y0 : ndarray
        The trim's flight state, ``(13 + 2n + 1,)``, with ω = 0 and q̇ = 0.
    P : tuple
        the packed flight data (`kernel.pack`).
    scales : ndarray
        ``(9 + 2n,)``: the scale of each minimal-state coordinate (`stability.linear.state_map`).
    h_rel : float
        Relative step: column j is differenced with h_rel·scales[j].
    out : ndarray
        ``(9 + 2n, 9 + 2n)`` output, overwritten: A = ∂ẋ/∂x.

    Returns
    -------
    ndarray
        ``(2,)``: the first non-zero aerodynamic status (flag, value), zeros if none.
    """
    Kq, Dq = P[P_ELASTIC]
    n = Kq.shape[0]
    m = 9 + 2 * n
    nw = 6 + n
    flags = np.zeros(2)
    for i in range(m):
        for j in range(m):
            out[i, j] = 0.0
    for i in range(3):
        out[i, 6 + i] = 1.0  # θ̇ = ω (+ ½θ × ω, which vanishes with ω₀)
    for i in range(n):
        out[9 + i, 9 + n + i] = 1.0  # d(q)/dt = q̇
    # The trim: b₀ = e₀ − Q − Kq − Dq̇ and 𝕄(q₀).
    b0 = np.empty(nw)
    fl, bad = _external(y0, P, b0)
    if fl != 0.0:
        flags[0], flags[1] = fl, bad
    burnt = environment_state(0.0, y0, P)[0]
    Mm = np.empty((nw, nw))
    dJ = inertia_terms(y0, P, burnt, b0, Mm, np.empty((nw, 0)))
    # ∂b/∂x: the external loads differenced, the structure's part exactly.
    db = np.empty((nw, m))
    yp = y0.copy()
    ep = np.empty(nw)
    em = np.empty(nw)
    for j in range(m):
        h = h_rel * scales[j]
        _perturbed(y0, j, h, yp)
        fl, bad = _external(yp, P, ep)
        if fl != 0.0 and flags[0] == 0.0:
            flags[0], flags[1] = fl, bad
        _perturbed(y0, j, -h, yp)
        fl, bad = _external(yp, P, em)
        if fl != 0.0 and flags[0] == 0.0:
            flags[0], flags[1] = fl, bad
        for i in range(nw):
            db[i, j] = (ep[i] - em[i]) / (2.0 * h)
    for i in range(n):
        for k in range(n):
            db[6 + i, 9 + k] -= Kq[i, k]
            db[6 + i, 9 + n + k] -= Dq[i, k]
    # −(∂𝕄/∂q_k)·acc₀ on the q columns.
    dq = np.empty((nw, n))
    for i in range(nw):
        for k in range(n):
            dq[i, k] = db[i, 9 + k]
    mass_matrix_term(y0, P, burnt, Mm, b0, dJ, FREE, dq)
    for i in range(nw):
        for k in range(n):
            db[i, 9 + k] = dq[i, k]
    # 𝕄⁻¹ per column into the rows of v̇, ω̇ and q̈.
    col = np.empty(nw)
    for j in range(m):
        for i in range(nw):
            col[i] = db[i, j]
        dacc = spd_solve(Mm, col)
        for i in range(6):
            out[3 + i, j] = dacc[i]
        for i in range(n):
            out[9 + n + i, j] = dacc[6 + i]
    # v̇ = a − ω × v: −(e_j × v₀) in the ω columns.
    v0 = y0[VELOCITY_START:VELOCITY_START + 3]
    out[3, 7] -= v0[2]
    out[3, 8] += v0[1]
    out[4, 6] += v0[2]
    out[4, 8] -= v0[0]
    out[5, 6] -= v0[1]
    out[5, 7] += v0[0]
    return flags


@njit
def minimal_jacobian(y0, P, scales, h_rel, out):
    """A = ∂ẋ/∂x of the minimal state x = [θ, v, ω, q, q̇] at the trim state ``y0`` (FREE
    phase; `stability.linear`): central differences of the compiled right-hand side, column j
    with the step h_rel·scales[j]; the attitude perturbed as Q₀ ⊗ exp(θ/2). The θ rows are
    analytic: θ̇ = ω + ½θ × ω, so ∂θ̇/∂ω = I and ∂θ̇/∂θ = −½[ω₀×]. Returns the aerodynamic
    status flags.

    Parameters
    ----------
    y0 : ndarray
        The trim's flight state, ``(13 + 2n + 1,)``.
    P : tuple
        the packed flight data (`kernel.pack`).
    scales : ndarray
        ``(9 + 2n,)``: the scale of each minimal-state coordinate (`stability.linear.state_map`).
    h_rel : float
        Relative step: column j is differenced with h_rel·scales[j].
    out : ndarray
        ``(9 + 2n, 9 + 2n)`` output, overwritten: A = ∂ẋ/∂x.

    Returns
    -------
    ndarray
        ``(2,)``: the first non-zero aerodynamic status (flag, value), zeros if none.
    """
    n = P[P_ELASTIC][0].shape[0]
    m = 9 + 2 * n
    size = y0.size
    flags = np.zeros(2)
    for i in range(m):
        for j in range(m):
            out[i, j] = 0.0
    w0 = y0[OMEGA_START:OMEGA_START + 3]
    for i in range(3):
        out[i, 6 + i] = 1.0
    out[0, 1], out[0, 2] = 0.5 * w0[2], -0.5 * w0[1]
    out[1, 0], out[1, 2] = -0.5 * w0[2], 0.5 * w0[0]
    out[2, 0], out[2, 1] = 0.5 * w0[1], -0.5 * w0[0]
    yp = y0.copy()
    fp = np.empty(size)
    fm = np.empty(size)
    for j in range(m):
        h = h_rel * scales[j]
        for sgn in (1.0, -1.0):
            _perturbed(y0, j, sgn * h, yp)
            f = fp if sgn > 0 else fm
            fl, bad = rhs(0.0, yp, FREE, P, f)
            if fl != 0.0 and flags[0] == 0.0:
                flags[0], flags[1] = fl, bad
        for i in range(m - 3):
            out[3 + i, j] = (fp[7 + i] - fm[7 + i]) / (2.0 * h)
    return flags


__all__ = ["dense", "linearize", "minimal_jacobian", "minimal_jacobian_at_rest", "phi5", "step"]
