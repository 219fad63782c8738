"""The exponential integrator's segment loop, compiled (optional: numba): the steps, their
error control, the events and their root location, the output samples, the guard and the
linear part's reuse, in one call around `etd_kernel` — `integrate.integrate_segment`'s
arithmetic with `simulator.KernelStepper`, step for step, without Python between the steps.

Python sets up (`simulator.Simulator._compiled_segment`) and collects: it hands over the
segment's breakpoints, sample times and event codes, and calls `run` again from the returned
carry when a chunk of steps ends (its progress bar), when an aerodynamic status needs the
vehicle to raise or warn, or never, when the segment ends.

**Events** are coded (``EV_*``): the CG's vertical velocity (apogee) and height (ground), the
travel along the rail (rail exit) and the rail acceleration (lift-off), each located on the
step's dense output by Brent's method — `brent` repeats SciPy's ``brentq`` (Brent 1973, the
C version of scipy.optimize) so that the event times are the Python loop's.
**Carry** (``W``, float64): the scalars the loop keeps between steps, indexed by ``W_*``.
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit
from .equations import ELASTIC_START, POSITION_START, RAIL, VELOCITY_START
from .etd_kernel import dense, dense_rates, linearize, step
from .kernel import P_ELASTIC, cg_state, conditions, rhs

EV_APOGEE, EV_GROUND, EV_RAIL_EXIT, EV_LIFTOFF = 0, 1, 2, 3
# How a call ended: the segment's end, a terminal event, the guard, a chunk of steps done,
# an aerodynamic status to report, the step size below the minimum, the start linearized
# (its first step to be guessed).
END, EVENT, GUARD, CHUNK, AERO, MIN_STEP, START = 0, 1, 2, 3, 4, 5, 6
# Guard codes (`Simulator.guard`): the state not finite, |ω|, an elastic displacement, α.
G_NOT_FINITE, G_OMEGA, G_DISPLACEMENT, G_ALPHA = 1, 2, 3, 4
# The carry: time, next step size, the last step's size, whether a last L is kept, the
# conditions it was built at (q̄, Mach, burnt, |ω|, its time, its aerodynamic stiffness ratio),
# rejections in a row, samples and step times written, the first call, the first sample's
# flag, the event hit (index, −1 none), the guard (code, value), the aerodynamic status
# (flag, value), the min-step failure's h.
(W_T, W_H, W_H_PREV, W_HAS_PREV, W_Q0, W_M0, W_B0, W_W0, W_T_COND, W_RATIO, W_REJECTED,
 W_OUT_K, W_N_SAMPLES, W_N_STEPS, W_FIRST, W_SAMPLE_T0, W_HIT, W_GUARD, W_GUARD_VALUE,
 W_AERO, W_AERO_VALUE, W_BAD_H) = range(22)
N_CARRY = 22
# Work counters (`integrate.Stats`): rhs, loads, steps, rejected, jacobians, eigen, fallbacks.
S_RHS, S_LOADS, S_STEPS, S_REJECTED, S_JACOBIAN, S_EIG, S_FALLBACK = range(7)


@njit
def event_value(code, t, y, P, rail):
    """g(t, y) of event ``code`` (``EV_*``; `Simulator.events`).

    Parameters
    ----------
    code : int
        The event.
    t : float
        Time [s].
    y : ndarray
        Flight state, ``(size,)``.
    P : tuple
        The packed flight data (`kernel.pack`).
    rail : ndarray
        ``(7,)``: the rail's start (3, I) [m], direction (3) and travel [m] (zeros without
        a rail).

    Returns
    -------
    float
        The CG's vertical velocity [m/s] or height [m], the travel along the rail beyond
        its length [m], or the rail acceleration [m/s²].
    """
    if code == EV_APOGEE:
        return cg_state(t, y, P)[5]
    if code == EV_GROUND:
        return cg_state(t, y, P)[2]
    if code == EV_RAIL_EXIT:
        s = 0.0
        for i in range(3):
            s += (y[POSITION_START + i] - rail[i]) * rail[3 + i]
        return s - rail[6]
    out = np.empty(y.size)
    rhs(t, y, RAIL, P, out)
    return out[VELOCITY_START]


@njit
def _g_dense(code, tt, t0, h, dz, dr, lam, V, CV, P, rail):
    """g of event ``code`` on the step's dense output at ``tt``."""
    x = dense(t0, h, dz, dr, np.array([tt]), lam, V, CV, dz.shape[1] + dr.shape[1])[0]
    return event_value(code, tt, x, P, rail)


@njit
def brent(code, xa, xb, xtol, rtol, t0, h, dz, dr, lam, V, CV, P, rail):
    """The root of an event's g on the dense output in [xa, xb]: SciPy's ``brentq`` (its C
    implementation, step for step; 100 iterations).

    Parameters
    ----------
    code : int
        The event.
    xa, xb : float
        The bracket [s], g changing sign in it.
    xtol, rtol : float
        The tolerances of ``brentq``.
    t0, h : float
        The step's start [s] and size [s].
    dz, dr, lam, V, CV : ndarray
        The step's dense data and its linear part's modal data (`etd_kernel.dense`).
    P : tuple
        The packed flight data.
    rail : ndarray
        The rail (`event_value`).

    Returns
    -------
    float
        The event's time [s].
    """
    xpre, xcur = xa, xb
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    fpre = _g_dense(code, xpre, t0, h, dz, dr, lam, V, CV, P, rail)
    fcur = _g_dense(code, xcur, t0, h, dz, dr, lam, V, CV, P, rail)
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    for _ in range(100):
        if fpre != 0.0 and fcur != 0.0 and (fpre < 0.0) != (fcur < 0.0):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:
                stry = -fcur * (xcur - xpre) / (fcur - fpre)  # interpolate
            else:
                dpre = (fpre - fcur) / (xpre - xcur)  # extrapolate
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
                spre, scur = scur, stry  # a good short step
            else:
                spre, scur = sbis, sbis
        else:
            spre, scur = sbis, sbis
        xpre, fpre = xcur, fcur
        if abs(scur) > delta:
            xcur += scur
        else:
            xcur += delta if sbis > 0 else -delta
        fcur = _g_dense(code, xcur, t0, h, dz, dr, lam, V, CV, P, rail)
    return xcur


@njit
def guard(t, y, P, par, peaks, translations):
    """`Simulator.guard` compiled: (code, value), code 0 to go on.

    Parameters
    ----------
    t : float
        Time [s].
    y : ndarray
        Flight state.
    P : tuple
        The packed flight data.
    par : ndarray
        ``(3,)``: the limits of α [rad], |ω| [rad/s] and an elastic displacement [m].
    peaks : ndarray
        ``(n,)``: each shape's largest nodal translation (the cheap bound).
    translations : ndarray
        ``(3 n_nodes, n)``: the nodal translations per unit q.

    Returns
    -------
    code : int
        ``G_*``, or 0.
    value : float
        The offending |ω| [rad/s], displacement [m] or α [rad].
    """
    a_max, w_max, u_max = par[0], par[1], par[2]
    s = 0.0
    for i in range(y.size):
        s += y[i]
    if not math.isfinite(s):
        return G_NOT_FINITE, 0.0
    o = VELOCITY_START + 3
    w_norm = math.sqrt(y[o] * y[o] + y[o + 1] * y[o + 1] + y[o + 2] * y[o + 2])
    if w_norm > w_max:
        return G_OMEGA, w_norm
    n = peaks.size
    if n:
        e0 = ELASTIC_START
        bound = 0.0
        for k in range(n):
            bound += peaks[k] * abs(y[e0 + k])
        if bound > u_max:
            u = 0.0
            for i in range(translations.shape[0]):
                d = 0.0
                for k in range(n):
                    d += translations[i, k] * y[e0 + k]
                u = max(u, abs(d))
            if u > u_max:
                return G_DISPLACEMENT, u
    k = VELOCITY_START
    u0, u1, u2 = y[k], y[k + 1], y[k + 2]
    speed = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    if speed > 5.0:
        alpha = math.acos(max(-1.0, min(1.0, u0 / speed)))
        if alpha > a_max and conditions(t, y, P)[0] > 100.0:
            return G_ALPHA, alpha
    return 0, 0.0


@njit
def _note_aero(W, flags, t):
    if flags[0] != 0.0 and W[W_AERO] == 0.0:
        W[W_AERO], W[W_AERO_VALUE] = flags[0], flags[1]


@njit
def _linearize(t, y, phase, P, W, stats, lin, scale, jb_struct, reuse_limit, stale, force):
    """`KernelStepper.linearize`: the last L while it still serves (`KernelStepper._fresh`),
    else a new one (reusing the last eigenvectors where they fit); returns (lin, f0).
    ``force`` (a new L after two rejections) is passed as a computed bool: a literal one would
    make numba compile this twice."""
    n = P[P_ELASTIC][0].shape[0]
    stats[S_RHS] += 1
    fresh = False
    if not force and W[W_HAS_PREV] != 0.0:
        qbar, mach, burnt, w = conditions(t, y, P)
        d = (W[W_RATIO] * (abs(qbar - W[W_Q0]) / max(W[W_Q0], 1.0) + 2.0 * abs(mach - W[W_M0]))
             + abs(burnt - W[W_B0]) * stale[2])
        fresh = d < stale[0] and abs(w - W[W_W0]) < 0.1 and t - W[W_T_COND] < stale[1]
    if fresh or n == 0:
        f0 = np.empty(y.size)
        fl, bad = rhs(t, y, phase, P, f0)
        flags = np.array([fl, bad])
        _note_aero(W, flags, t)
        return lin, f0
    lam0, V0, Vi0, CV0, A0, C0 = lin
    if W[W_HAS_PREV] != 0.0:
        V_prev, Vi_prev = V0, Vi0
    else:
        V_prev = np.zeros((0, 0), dtype=np.complex128)
        Vi_prev = V_prev
    lam, V, Vi, CV, A, C, f0, kind, flags, ratio = linearize(
        t, y, phase, P, scale, jb_struct, V_prev, Vi_prev, W[W_H_PREV], reuse_limit)
    _note_aero(W, flags, t)
    stats[S_JACOBIAN] += 1
    stats[S_LOADS] += 1 + 2 * n
    stats[S_FALLBACK] += int(kind == 2)
    stats[S_EIG] += int(kind != 1)
    W[W_HAS_PREV] = 0.0 if kind == 2 else 1.0
    qbar, mach, burnt, w = conditions(t, y, P)
    W[W_Q0], W[W_M0], W[W_B0], W[W_W0], W[W_T_COND], W[W_RATIO] = qbar, mach, burnt, w, t, ratio
    return (np.ascontiguousarray(lam), np.ascontiguousarray(V), np.ascontiguousarray(Vi),
            np.ascontiguousarray(CV), np.ascontiguousarray(A), np.ascontiguousarray(C)), f0


@njit
def run(W, y, f0, lin, t_end, phase, P, rtol, atol, min_step, max_step, h0, bps, out_t,
        ev_codes, ev_dirs, rail, g_prev, scale, jb_struct, reuse_limit, stale, guard_par,
        peaks, translations, max_steps, stats, samples_t, samples_y, samples_r, step_times):
    """Steps of one segment from the carry ``W`` (module docstring) until it ends or
    ``max_steps`` steps are taken.

    Parameters
    ----------
    W : ndarray
        ``(N_CARRY,)`` the carry, in place (``W_FIRST`` = 1 on the first call, ``W_T`` the
        start time, ``W_SAMPLE_T0`` = 1 to sample the start).
    y : ndarray
        The state at ``W[W_T]``, ``(size,)``.
    f0 : ndarray
        ẏ there (any on the first call).
    lin : tuple
        The linear part's (λ, V, V⁻¹, CV, A, C) (any of the right types on the first call).
    t_end : float
        The segment's end [s] (inf: an event ends it).
    phase : int
        ``RAIL``, ``FREE`` or ``HOLD``.
    P : tuple
        The packed flight data.
    rtol : float
        Relative tolerance.
    atol : ndarray
        ``(size,)`` absolute tolerances.
    min_step, max_step : float
        Step limits [s].
    h0 : float
        First step [s]; ≤ 0 on the first call: return ``START`` after the first
        linearization (the caller guesses it from f0, `integrate.integrate_segment`'s
        formula, and calls again with it).
    bps : ndarray
        Sorted breakpoints [s] inside the segment, then ``t_end``.
    out_t : ndarray
        Sample times [s] in (t0, t_end].
    ev_codes, ev_dirs : ndarray
        The events (``EV_*``) and their directions (+1, −1, 0); all terminal.
    rail : ndarray
        ``(7,)`` the rail (`event_value`).
    g_prev : ndarray
        The events' g at the carry's point, in place.
    scale, jb_struct, reuse_limit : ndarray, ndarray, float
        The linearization's (`etd_kernel.linearize`).
    stale : ndarray
        ``(3,)``: STALE_LIMIT, STALE_AGE [s], the propellant's share of the mass.
    guard_par, peaks, translations : ndarray
        The guard's (`guard`).
    max_steps : int
        Steps to take in this call at most.
    stats : ndarray
        ``(7,)`` int64 work counters (``S_*``), in place.
    samples_t, samples_y, samples_r : ndarray
        The samples' times, states and rates, written from ``W[W_N_SAMPLES]`` on.
    step_times : ndarray
        The accepted steps' end times, written from ``W[W_N_STEPS]`` on.

    Returns
    -------
    status : int
        ``END``, ``EVENT``, ``GUARD``, ``CHUNK``, ``AERO``, ``MIN_STEP`` or ``START``.
    y : ndarray
        The state at ``W[W_T]``.
    f0 : ndarray
        Its ẏ.
    lin : tuple
        The linear part there.
    """
    # Read whole (over 120 lines): the integrator's step loop, as `integrate_segment`'s.
    size = y.size
    n_ev = ev_codes.size
    t = W[W_T]
    if W[W_FIRST] != 0.0:
        W[W_FIRST] = 0.0
        lin, f0 = _linearize(t, y, phase, P, W, stats, lin, scale, jb_struct, reuse_limit,
                             stale, W[W_REJECTED] >= 2.0)
        if W[W_SAMPLE_T0] != 0.0:
            k = int(W[W_N_SAMPLES])
            samples_t[k] = t
            samples_y[k] = y
            samples_r[k] = f0
            W[W_N_SAMPLES] = k + 1
        for i in range(n_ev):
            g_prev[i] = event_value(ev_codes[i], t, y, P, rail)
        if h0 <= 0:  # Hairer's guess: numpy's sums, in Python (`Simulator._compiled_segment`)
            return START, y, f0, lin
        W[W_H] = min(h0, max_step, bps[0] - t)
        if W[W_AERO] != 0.0:
            return AERO, y, f0, lin
    lam, V, Vi, CV, A, C = lin
    h = W[W_H]
    taken = 0
    while True:
        lam, V, Vi, CV, A, C = lin
        tb = t + 1e-12 * max(1.0, abs(t))
        next_bp = bps[np.searchsorted(bps, tb)]
        h = min(h, max_step, next_bp - t)
        if h < min_step:
            W[W_T], W[W_H], W[W_BAD_H] = t, h, h
            return MIN_STEP, y, f0, lin
        W[W_H_PREV] = h
        y1, err, dz, dr, flags, _ = step(t, y, h, f0, lam, V, Vi, CV, A, C, phase, P)
        stats[S_RHS] += 5
        _note_aero(W, flags, t)
        r = np.empty(size)
        for i in range(size):
            r[i] = err[i] / (atol[i] + rtol * max(abs(y[i]), abs(y1[i])))
        en = math.sqrt(np.dot(r, r) / size)  # the RMS norm of the scaled error (BLAS, as numpy)
        s1 = 0.0
        for i in range(size):
            s1 += y1[i]
        if not math.isfinite(en) or not math.isfinite(s1):
            en = math.inf
        if en > 1.0:
            stats[S_REJECTED] += 1
            W[W_REJECTED] += 1
            h *= max(0.2, 0.9 * en ** -0.25) if math.isfinite(en) else 0.25
            if W[W_REJECTED] == 2:  # perhaps L no longer fits: a fresh one
                lin, f0 = _linearize(t, y, phase, P, W, stats, lin, scale, jb_struct,
                                     reuse_limit, stale, W[W_REJECTED] >= 2.0)
            continue
        W[W_REJECTED] = 0
        t1 = t + h
        # Events: sign changes over the step, the earliest located on the dense output.
        hit = -1
        te_hit = 0.0
        g_new = np.empty(n_ev)
        for i in range(n_ev):
            g_new[i] = event_value(ev_codes[i], t1, y1, P, rail)
        for i in range(n_ev):
            ga, gb = g_prev[i], g_new[i]
            crossed = (ga < 0 <= gb and ev_dirs[i] >= 0) or (ga > 0 >= gb and ev_dirs[i] <= 0)
            if not crossed:
                continue
            if gb == 0.0:
                te = t1
            else:
                te = brent(ev_codes[i], t, t1, 1e-12 * max(1.0, abs(t1)), 1e-15, t, h, dz, dr,
                           lam, V, CV, P, rail)
            if hit < 0 or te < te_hit:
                hit, te_hit = i, te
        if hit >= 0 and te_hit < t1 - 1e-12 * max(1.0, abs(t1)):
            he = te_hit - t  # land on the event with a step of exactly that size
            if he > 0:
                W[W_H_PREV] = he
                y1, err, dz, dr, flags, _ = step(t, y, he, f0, lam, V, Vi, CV, A, C, phase, P)
                stats[S_RHS] += 5
                _note_aero(W, flags, t)
                h_step = he
            else:
                y1 = y.copy()
                h_step = h
            t1, h_taken = te_hit, he
            for i in range(n_ev):
                g_new[i] = event_value(ev_codes[i], t1, y1, P, rail)
        else:
            h_taken = h
            h_step = h
        # Output samples inside (t, t1].
        k_end = np.searchsorted(out_t, t1 + 1e-12 * max(1.0, abs(t1)), side="right")
        k0 = int(W[W_OUT_K])
        if k_end > k0:
            ys, rs = dense_rates(t, h_step, dz, dr, out_t[k0:k_end], lam, V, CV, size)
            ns = int(W[W_N_SAMPLES])
            for j in range(k_end - k0):
                samples_t[ns + j] = out_t[k0 + j]
                samples_y[ns + j] = ys[j]
                samples_r[ns + j] = rs[j]
            W[W_N_SAMPLES] = ns + k_end - k0
            W[W_OUT_K] = k_end
        stats[S_STEPS] += 1
        t, y = t1, y1
        W[W_T] = t
        ks = int(W[W_N_STEPS])
        step_times[ks] = t
        W[W_N_STEPS] = ks + 1
        taken += 1
        code, value = guard(t, y, P, guard_par, peaks, translations)
        if code != 0:
            W[W_GUARD], W[W_GUARD_VALUE] = code, value
            return GUARD, y, f0, lin
        if hit >= 0:
            W[W_HIT] = hit
            ns = int(W[W_N_SAMPLES])
            if ns == 0 or samples_t[ns - 1] < t:
                samples_t[ns] = t
                samples_y[ns] = y
                samples_r[ns] = np.nan
                W[W_N_SAMPLES] = ns + 1
            return EVENT, y, f0, lin
        for i in range(n_ev):
            g_prev[i] = g_new[i]
        if t >= t_end - 1e-12 * max(1.0, abs(t_end)):
            return END, y, f0, lin
        lin, f0 = _linearize(t, y, phase, P, W, stats, lin, scale, jb_struct, reuse_limit,
                             stale, W[W_REJECTED] >= 2.0)
        en = max(en, 1e-8)
        h = h_taken * min(5.0, max(0.2, 0.9 * en ** -0.25))
        W[W_H] = h
        if W[W_AERO] != 0.0:
            return AERO, y, f0, lin
        if taken >= max_steps:
            return CHUNK, y, f0, lin


__all__ = ["AERO", "CHUNK", "END", "EVENT", "EV_APOGEE", "EV_GROUND", "EV_LIFTOFF", "EV_RAIL_EXIT",
           "GUARD", "G_ALPHA", "G_DISPLACEMENT", "G_NOT_FINITE", "G_OMEGA", "MIN_STEP", "N_CARRY",
           "START", "S_EIG", "S_FALLBACK", "S_JACOBIAN", "S_LOADS", "S_REJECTED", "S_RHS",
           "S_STEPS", "W_AERO", "W_AERO_VALUE", "W_B0", "W_BAD_H", "W_FIRST", "W_GUARD",
           "W_GUARD_VALUE", "W_H", "W_HAS_PREV", "W_HIT", "W_H_PREV", "W_M0", "W_N_SAMPLES",
           "W_N_STEPS", "W_OUT_K", "W_Q0", "W_RATIO", "W_REJECTED", "W_SAMPLE_T0", "W_T",
           "W_T_COND", "W_W0", "brent", "event_value", "guard", "run"]
