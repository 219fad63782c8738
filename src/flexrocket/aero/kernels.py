"""Compiled single-state component aerodynamics (optional: needs numba, ``pip install .[fast]``).

One evaluation of the component loads of `vehicle.FlightVehicle` for ONE state — key-node motion
from the modal coordinates, the local flow in each key node's deformed frame, the loads of
`ComponentSet.loads` and their generalized forces — as one compiled loop, step for step the same
arithmetic as the vectorized numpy path (which stays the reference and the fallback). The numpy
path spends ~100 µs in ~60 small array calls on one state; this kernel takes a few µs, most of
it numba's argument dispatch.

Static data are packed once per vehicle by `pack` into four contiguous float64 arrays. The
kernels never raise: a Mach outside the grid is clamped and reported in the status slots, and
arguments of the wrong length are reported too, so the caller raises, warns or falls back
exactly as the numpy path does.

``FLEXROCKET_NO_JIT=1`` in the environment (read at import) or ``ENABLED = False`` at run time
turns the kernels off; ``HAVE_NUMBA`` says whether numba could be imported (`jit`).
"""

from __future__ import annotations

import os

import numpy as np

from ..jit import HAVE_NUMBA, jit_disabled, njit, prepare_kernel_cache

ENABLED = HAVE_NUMBA and not jit_disabled(os.environ)

# Status slots at the end of every kernel output: [flag, first out-of-range Mach or α [rad]].
OK, BAD_MACH, BAD_SHAPE, BAD_ALPHA = 0.0, 1.0, 2.0, 3.0
N_STATUS = 2
# Columns of the per-component geometry rows packed by `pack` (G_NL: index of the component's
# nonlinear body table, −1 for none).
G_AXIS, G_NORMAL, G_KEY, G_KEY_X, G_CP_OFF, G_IS_BODY, G_NL, G_ROOT = 0, 3, 6, 9, 10, 13, 14, 15
GEOM_WIDTH = 16
# The packed coefficients per grid point: cna, ca, cp, cmq_rest, deflection ratio, then their
# forward differences.
N_COEF = 5
# Columns of a nonlinear body's parameter row: first Mach, Mach step, n_mach, α step, n_α,
# last α [rad].
NL_WIDTH = 6


def pack(grid: dict, key_position: np.ndarray, key_shapes: np.ndarray, reference_area: float,
         reference_length: float, has_root: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
    """The static kernel arguments ``(shapes, geom, table, par, nl_table, nl_par)`` of a
    vehicle.

    Parameters
    ----------
    grid : dict
        `ComponentSet.resampled` of the vehicle's components.
    key_position : ndarray
        Undeformed key-node positions in B [m], shape ``(k, 3)``.
    key_shapes : ndarray
        The key nodes' shape rows, shape ``(k, 12, n)``: translations [m] and rotations [rad] per
        unit q, then those of the root sections' motion carried rigidly to them (`vehicle`).
    reference_area : float
        Reference area [m²].
    reference_length : float
        Reference length [m].
    has_root : ndarray, optional
        Shape ``(k,)``: 1 where a component's flow splits at its root; None: nowhere.

    Returns
    -------
    shapes : ndarray
        ``key_shapes`` as contiguous float64, ``(k, 12, n)``.
    geom : ndarray
        ``(k, GEOM_WIDTH)``: axis, normal, key position, the table key x [m], cp offset [m],
        is-body, nonlinear index, has-root.
    table : ndarray
        ``(k, n_grid, 2 N_COEF)``: the packed coefficients and their forward differences.
    par : ndarray
        ``(8,)``: first grid Mach, Mach step, grid size, Mach range lo, hi, reference area [m²]
        and length [m], has-residual-damping.
    nl_table : ndarray
        ``(n_nl, n_mach, n_α, 2)``: the nonlinear bodies' secant-slope and secant × cp grids
        (`ComponentSet`'s `NonlinearBody`, zero-padded; one zero placeholder when there is none).
    nl_par : ndarray
        ``(n_nl, NL_WIDTH)``: their grid parameters.
    """
    prepare_kernel_cache()  # before the first kernel is dispatched (`jit`)
    k = key_shapes.shape[0]
    geom = np.zeros((k, GEOM_WIDTH))
    geom[:, G_AXIS:G_AXIS + 3] = grid["axis"]
    geom[:, G_NORMAL:G_NORMAL + 3] = grid["normal"]
    geom[:, G_KEY:G_KEY + 3] = key_position
    geom[:, G_KEY_X] = grid["key"][:, 0]
    geom[:, G_CP_OFF:G_CP_OFF + 3] = grid["cp_off"]
    geom[:, G_IS_BODY] = grid["is_body"]
    geom[:, G_NL] = -1.0
    geom[:, G_ROOT] = 0.0 if has_root is None else has_root
    nls = grid["nl"]
    n_m = max([nl.grid.shape[0] for nl in nls], default=2)
    n_a = max([nl.grid.shape[1] for nl in nls], default=2)
    nl_table = np.zeros((max(len(nls), 1), n_m, n_a, 2))
    nl_par = np.zeros((max(len(nls), 1), NL_WIDTH))
    for i, nl in enumerate(nls):
        geom[nl.component, G_NL] = i
        nl_table[i, :nl.grid.shape[0], :nl.grid.shape[1]] = nl.grid
        nl_par[i] = (nl.mach0, nl.mach_step, nl.grid.shape[0], nl.alpha_step, nl.grid.shape[1],
                     nl.alpha_max)
    table = np.ascontiguousarray(np.concatenate([grid["packed"], grid["dpacked"]], axis=-1),
                                 dtype=float)
    lo, hi = grid["range"]
    par = np.array([grid["mach0"], grid["step"], grid["n"], lo, hi, reference_area,
                    reference_length, float(grid["has_rest"])])
    return np.ascontiguousarray(key_shapes, dtype=float), geom, table, par, nl_table, nl_par


@njit
def _node_motion(q, qdot, shapes, c, r0, geom, v, omega, u, ud, vel):
    """Into u, ud (6,): the motion S6ᵀq, S6ᵀq̇ of shape rows r0 … r0 + 5 of component c
    (translations, rotations); into vel (3,): v + ω × (x_key + u) + u̇ [m/s]."""
    n = q.size
    for j in range(6):
        s = 0.0
        sd = 0.0
        for i in range(n):
            s += q[i] * shapes[c, r0 + j, i]
            sd += qdot[i] * shapes[c, r0 + j, i]
        u[j] = s
        ud[j] = sd
    px = geom[c, G_KEY] + u[0]
    py = geom[c, G_KEY + 1] + u[1]
    pz = geom[c, G_KEY + 2] + u[2]
    vel[0] = v[0] + (omega[1] * pz - omega[2] * py) + ud[0]
    vel[1] = v[1] + (omega[2] * px - omega[0] * pz) + ud[1]
    vel[2] = v[2] + (omega[0] * py - omega[1] * px) + ud[2]


@njit
def fill_loads(v, omega, q, qdot, wind, rho, a, shapes, geom, table, par, nl_table, nl_par,
                out):
    """Per-component loads of one state into ``out`` (3, k, 3): F [N], M [N·m] at the key
    nodes and the deformed key-node positions [m], B axes. Returns (flag, first bad Mach)."""
    # Read whole (over 120 lines): a compiled kernel's one loop over the components.
    k, _, n = shapes.shape
    if v.size != 3 or omega.size != 3 or wind.size != 3 or q.size != n or qdot.size != n:
        return BAD_SHAPE, 0.0
    mach0, step, n_grid, lo, hi = par[0], par[1], int(par[2]), par[3], par[4]
    qs_ref, l_ref, has_rest = 0.5 * par[5], par[6], par[7] != 0.0
    flag, bad = OK, 0.0
    u = np.empty(6)
    ud = np.empty(6)
    vel = np.empty(3)
    for c in range(k):
        # Key-node motion u = S6ᵀq, u̇ = S6ᵀq̇ (translations 0-2, rotations 3-5), its velocity.
        _node_motion(q, qdot, shapes, c, 0, geom, v, omega, u, ud, vel)
        px = geom[c, G_KEY] + u[0]
        py = geom[c, G_KEY + 1] + u[1]
        pz = geom[c, G_KEY + 2] + u[2]
        # Air relative to the node: wind − velocity [m/s].
        ex, ey, ez = vel[0], vel[1], vel[2]
        vx = wind[0] - ex
        vy = wind[1] - ey
        vz = wind[2] - ez
        t0, t1, t2 = u[3], u[4], u[5]
        o0, o1, o2 = omega[0] + ud[3], omega[1] + ud[4], omega[2] + ud[5]
        # Mach, clamped to the grid (first out-of-range Mach reported), linear blend.
        speed2 = vx * vx + vy * vy + vz * vz
        speed = np.sqrt(speed2)
        mach = speed / a
        if flag == OK and (mach < lo - 1e-12 or mach > hi + 1e-12):
            flag, bad = BAD_MACH, mach
        mc = mach
        if mc < lo:
            mc = lo
        elif mc > hi:
            mc = hi
        x = (mc - mach0) / step
        fx = np.floor(x)
        i0 = 0 if fx != fx else int(fx)  # NaN Mach: index 0, the result stays NaN
        if i0 > n_grid - 2:
            i0 = n_grid - 2
        if i0 < 0:
            i0 = 0
        w = x - i0
        cna = table[c, i0, 0] + table[c, i0, N_COEF] * w
        ca = table[c, i0, 1] + table[c, i0, N_COEF + 1] * w
        cp = table[c, i0, 2] + table[c, i0, N_COEF + 2] * w
        qs = qs_ref * rho * speed2
        safe = speed if not speed < 1e-12 else 1e-12
        if geom[c, G_ROOT] != 0.0:
            # The flow kinematics split at the root (`vehicle`): the root section's motion
            # carried rigidly here (rows 6-11) plus r × the fin's own, r at this Mach.
            rr = table[c, i0, 4] + table[c, i0, N_COEF + 4] * w
            _node_motion(q, qdot, shapes, c, 6, geom, v, omega, u, ud, vel)
            fx, fy, fz = vel[0], vel[1], vel[2]
            vx = wind[0] - (fx + rr * (ex - fx))
            vy = wind[1] - (fy + rr * (ey - fy))
            vz = wind[2] - (fz + rr * (ez - fz))
            t0 = u[3] + rr * (t0 - u[3])
            t1 = u[4] + rr * (t1 - u[4])
            t2 = u[5] + rr * (t2 - u[5])
            r0, r1, r2 = omega[0] + ud[3], omega[1] + ud[4], omega[2] + ud[5]
            o0 = r0 + rr * (o0 - r0)
            o1 = r1 + rr * (o1 - r1)
            o2 = r2 + rr * (o2 - r2)
        # Deformed axes: axis + θ × axis, normal + θ × normal (first-order rotation θ).
        b0, b1, b2 = geom[c, G_AXIS], geom[c, G_AXIS + 1], geom[c, G_AXIS + 2]
        ax0 = b0 + (t1 * b2 - t2 * b1)
        ax1 = b1 + (t2 * b0 - t0 * b2)
        ax2 = b2 + (t0 * b1 - t1 * b0)
        b0, b1, b2 = geom[c, G_NORMAL], geom[c, G_NORMAL + 1], geom[c, G_NORMAL + 2]
        n0 = b0 + (t1 * b2 - t2 * b1)
        n1 = b1 + (t2 * b0 - t0 * b2)
        n2 = b2 + (t0 * b1 - t1 * b0)
        # The flow at the cp: less ω_node × arm (the numpy path's arm_lin).
        hl = -cp - geom[c, G_KEY_X]
        a0 = hl * ax0 + geom[c, G_CP_OFF]
        a1 = hl * ax1 + geom[c, G_CP_OFF + 1]
        a2 = hl * ax2 + geom[c, G_CP_OFF + 2]
        vx -= o1 * a2 - o2 * a1
        vy -= o2 * a0 - o0 * a2
        vz -= o0 * a1 - o1 * a0
        u_ax = vx * ax0 + vy * ax1 + vz * ax2  # < 0 in forward flight
        if geom[c, G_IS_BODY] != 0.0:
            # Body: total α from the cross-flow, force along the cross-flow.
            cfx = vx - u_ax * ax0
            cfy = vy - u_ax * ax1
            cfz = vz - u_ax * ax2
            cross_n = np.sqrt(cfx * cfx + cfy * cfy + cfz * cfz)
            alpha = np.arctan2(cross_n, -u_ax)
            j = int(geom[c, G_NL])
            if j >= 0:
                # Nonlinear body: bilinear secant slope C_N/α and secant × cp at (Mach, α).
                p = nl_par[j]
                a_max = p[5]
                if flag == OK and alpha > a_max + 1e-12:
                    flag, bad = BAD_ALPHA, alpha
                xm = (mc - p[0]) / p[1]
                xa = (alpha if alpha < a_max else a_max) / p[3]
                im = int(np.floor(xm)) if xm == xm else 0
                ia = int(np.floor(xa)) if xa == xa else 0
                im = min(max(im, 0), int(p[2]) - 2)
                ia = min(max(ia, 0), int(p[4]) - 2)
                wm, wa = xm - im, xa - ia
                for col in range(2):
                    lo_ = nl_table[j, im, ia, col] * (1 - wa) + nl_table[j, im, ia + 1, col] * wa
                    hi_ = (nl_table[j, im + 1, ia, col] * (1 - wa)
                           + nl_table[j, im + 1, ia + 1, col] * wa)
                    if col == 0:
                        cna = lo_ * (1 - wm) + hi_ * wm
                    else:  # secant × cp
                        cp = (lo_ * (1 - wm) + hi_ * wm) / (cna if cna != 0.0 else 1.0)
            fn = qs * cna * alpha
            d = cross_n if not cross_n < 1e-300 else 1e-300
            fx_, fy_, fz_ = cfx / d * fn, cfy / d * fn, cfz / d * fn
        else:
            # Fin: local angle to the panel plane, force along the normal; the angle as
            # arctan2(u_n, |v − u_n n|) (the numpy path's reason)
            un = vx * n0 + vy * n1 + vz * n2
            p0, p1, p2 = vx - un * n0, vy - un * n1, vz - un * n2
            fn = qs * cna * np.arctan2(un, np.sqrt(p0 * p0 + p1 * p1 + p2 * p2))
            fx_, fy_, fz_ = n0 * fn, n1 * fn, n2 * fn
        # Axial force with the flow, q S C_A sign(u_ax) along the axis (sign(0) = 0).
        sgn = 1.0 if u_ax > 0.0 else (-1.0 if u_ax < 0.0 else 0.0 * u_ax)
        s = qs * ca * sgn
        fx_ += s * ax0
        fy_ += s * ax1
        fz_ += s * ax2
        # Transfer moment arm × F to the cp: chordwise at x = −cp, spanwise by the cp offset.
        h = -cp - geom[c, G_KEY_X]
        r0 = h * ax0 + geom[c, G_CP_OFF]
        r1 = h * ax1 + geom[c, G_CP_OFF + 1]
        r2 = h * ax2 + geom[c, G_CP_OFF + 2]
        mx = r1 * fz_ - r2 * fy_
        my = r2 * fx_ - r0 * fz_
        mz = r0 * fy_ - r1 * fx_
        if has_rest:
            # Residual body pitch damping q S l² C_mq,rest/(2V) ω⊥ (key-node ω = ω + u̇[3:]).
            om_ax = o0 * ax0 + o1 * ax1 + o2 * ax2
            cmq = table[c, i0, 3] + table[c, i0, N_COEF + 3] * w
            t = qs * (l_ref * l_ref) * cmq / (2 * safe)
            mx += t * (o0 - om_ax * ax0)
            my += t * (o1 - om_ax * ax1)
            mz += t * (o2 - om_ax * ax2)
        out[0, c, 0], out[0, c, 1], out[0, c, 2] = fx_, fy_, fz_
        out[1, c, 0], out[1, c, 1], out[1, c, 2] = mx, my, mz
        out[2, c, 0], out[2, c, 1], out[2, c, 2] = px, py, pz
    return flag, bad


@njit
def component_loads(v, omega, q, qdot, wind, rho, a, shapes, geom, table, par, nl_table,
                    nl_par):
    """Loads of one state, B axes.

    Parameters
    ----------
    v : ndarray
        Velocity of the B origin [m/s], in B, shape ``(3,)``.
    omega : ndarray
        Angular velocity ω of B [rad/s], in B, shape ``(3,)``.
    q, qdot : ndarray
        Modal coordinates and their rates, shape ``(n,)``.
    wind : ndarray
        Wind velocity [m/s], in B, shape ``(3,)``.
    rho : float
        Air density ρ [kg/m³].
    a : float
        Speed of sound [m/s].
    shapes, geom, table, par, nl_table, nl_par : ndarray
        The static arrays from `pack`.

    Returns
    -------
    out : ndarray
        ``(3, k, 3)``: F [N], M [N·m] at the key nodes and the deformed key-node positions [m],
        all B axes (not filled when the status is BAD_SHAPE).
    status : ndarray
        ``(2,)``: flag (OK, BAD_MACH, BAD_SHAPE or BAD_ALPHA), then the first out-of-range Mach
        or α [rad].
    """
    out = np.empty((3, shapes.shape[0], 3))
    flag, bad = fill_loads(v, omega, q, qdot, wind, rho, a, shapes, geom, table, par,
                            nl_table, nl_par, out)
    status = np.empty(N_STATUS)
    status[0], status[1] = flag, bad
    return out, status


@njit
def resultants(loads, shapes, F, G, f):
    """The generalized forces of per-component ``loads`` (3, k, 3: F_k, M_k, pos_k) into
    F (3,) = Σ F_k, G (3,) = Σ pos_k × F_k + M_k (about the B origin) and f (n,) =
    Σ Φ_kᵀ [F_k; M_k] (shape rows 0-5 of ``shapes``), all overwritten; f sums F·St + M·Sr as
    the numpy path does."""
    k = loads.shape[1]
    for j in range(3):
        F[j] = 0.0
        G[j] = 0.0
    for c in range(k):
        fx, fy, fz = loads[0, c, 0], loads[0, c, 1], loads[0, c, 2]
        px, py, pz = loads[2, c, 0], loads[2, c, 1], loads[2, c, 2]
        F[0] += fx
        F[1] += fy
        F[2] += fz
        G[0] += (py * fz - pz * fy) + loads[1, c, 0]
        G[1] += (pz * fx - px * fz) + loads[1, c, 1]
        G[2] += (px * fy - py * fx) + loads[1, c, 2]
    for i in range(f.size):
        sf = 0.0
        sm = 0.0
        for c in range(k):
            for j in range(3):
                sf += loads[0, c, j] * shapes[c, j, i]
                sm += loads[1, c, j] * shapes[c, 3 + j, i]
        f[i] = sf + sm


@njit
def generalized_forces(v, omega, q, qdot, wind, rho, a, shapes, geom, table, par, nl_table,
                       nl_par):
    """Generalized aerodynamic forces of one state.

    F = Σ F_k, G = Σ pos_k × F_k + M_k, f = Σ Φ_kᵀ [F_k; M_k].

    Parameters
    ----------
    v, omega, q, qdot, wind, rho, a, shapes, geom, table, par, nl_table, nl_par
        As for `component_loads`.

    Returns
    -------
    ndarray
        One fresh array ``(6 + n + 2,)``: F [N] (3), G [N·m] about the B origin (3), f (n),
        then the status (flag, first out-of-range Mach or α [rad]); zeros but the status when
        the flag is BAD_SHAPE.
    """
    k, _, n = shapes.shape
    loads = np.empty((3, k, 3))
    out = np.zeros(6 + n + N_STATUS)
    flag, bad = fill_loads(v, omega, q, qdot, wind, rho, a, shapes, geom, table, par,
                            nl_table, nl_par, loads)
    out[6 + n], out[7 + n] = flag, bad
    if flag == BAD_SHAPE:
        return out
    resultants(loads, shapes, out[0:3], out[3:6], out[6:6 + n])
    return out


__all__ = ["ENABLED", "component_loads", "generalized_forces", "pack"]
