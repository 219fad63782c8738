"""Compiled right-hand side of the flight (optional: numba, the ``fast`` extra).

The same equations as `dynamics.equations` (the numpy reference, which the tests compare this
with to round-off), for ONE state, as compiled loops over the reduced body's small arrays — the
pattern of `aero.kernels`, whose component loop this calls. The static data of a run are packed
once by `pack` into a tuple of contiguous float64 arrays; the mutable ``gusts`` array in it
takes each gust's start (its air path) when the flight meets it.

Entry points (all ``njit``; plain Python functions without numba, never dispatched to then):
``rhs(t, y, phase, P, out) -> (flag, value)`` — ẏ into ``out``, with the aerodynamic kernel's
status; ``loads(t, y, P, b, Mm)`` — the right-hand side b = [F; G; f] − Q − [0; 0; K q + D q̇]
and the mass matrix 𝕄; ``load_jacobian(t, y, P, scale, out)`` — ∂b/∂(q, q̇) by forward
differences (the structured Jacobian of `dynamics.jacobian`).
"""

from __future__ import annotations

import numpy as np

from ..aero import kernels as _ak
from ..flexbody.compiled import (
    B_C,
    B_H1,
    B_MASS,
    B_P,
    body_inertia_terms,
    cross_into,
    mat_vec,
    mat_vec2,
    pack_body,
    quat_matrix_into,
    quat_rate_into,
    spd_solve,
    vec_mat,
)
from ..jit import njit, njit_inlined
from .equations import ELASTIC_START as E0
from .equations import FREE, RAIL, FlightSystem
from .equations import OMEGA_START as W0
from .equations import POSITION_START as R0
from .equations import QUATERNION_START as Q0
from .equations import VELOCITY_START as V0
from .wind import from_direction

ENABLED = _ak.ENABLED

# The static data's layout (`pack`): groups read by name, not by position.
P_BODY, P_PROPELLANT, P_ELASTIC, P_AERO, P_THRUST, P_ATMOSPHERE, P_WIND, P_MISC, P_LOADS = range(9)
# the thrust group: times, thrust, cumulative impulse, parameters, nozzle position, its shape
# rows, thrust line, its offset; the parameters: total impulse, propellant mass, a motor (1/0),
# jet damping (1/0), burn time, a propellant mass model (1/0)
T_TIME, T_THRUST, T_IMPULSE, T_PAR, T_POSITION, T_SHAPES, T_LINE, T_OFFSET = range(8)
TP_IMPULSE, TP_PROPELLANT, TP_MOTOR, TP_JET_DAMPING, TP_BURN_TIME, TP_HAS_PROPELLANT = range(6)
# misc: site altitude, the wind profile's kind (0 none, 1 table, 2 power law), the power law's
# wind at the reference height (3), the reference height, the exponent
MISC_SITE, MISC_PROFILE, MISC_V_REF, MISC_H_REF, MISC_EXPONENT = 0, 1, 2, 5, 6


def pack(sys: FlightSystem, gusts: np.ndarray) -> tuple:
    """The kernel's static arguments for ``sys``; ``gusts`` (k, 7): amplitude, length, start
    path (NaN until met), direction (3), unused — mutable, shared with the caller.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The flight: body and propellant, vehicle aerodynamics, thrust, atmosphere, wind,
        applied load schedules.
    gusts : ndarray
        ``(k, 7)`` per gust of ``sys.wind``: amplitude [m/s], length [m], the air path s [m]
        at which it was met (NaN until then), unit direction (3, I), unused. Kept by
        reference: the caller writes the start paths into it during the flight.

    Returns
    -------
    tuple
        Nine groups, indexed by ``P_BODY`` … ``P_LOADS``: the loaded body's and the
        propellant's `pack_body` arrays (zeros without a propellant), (K_q, D_q), the
        aerodynamic kernel arrays (power-off and power-on tables), the thrust group
        (``T_*``; zeros without a motor), the atmosphere table (its par extended with g0
        [m/s²] and r0 [m]), the wind tables and ``gusts``, the ``MISC_*`` array and the
        applied load schedules.
    """
    full = sys.mass.full
    n = full.n_q
    body_full = pack_body(full)
    if sys.mass.propellant is not None:
        body_prop = pack_body(sys.mass.propellant)
    else:
        body_prop = tuple(np.zeros_like(a) for a in body_full)
    elastic = (np.ascontiguousarray(full.Kq), np.ascontiguousarray(full.Dq))
    fv = sys.vehicle
    shapes, geom, table, par, nl_table, nl_par = fv.kernel_args
    table_on = sys.vehicle_on.kernel_args[2] if sys.vehicle_on is not None else table
    aero = (shapes, geom, table, table_on, par, nl_table, nl_par)
    th = sys.thrust
    if th is not None:
        curve = th.motor.curve
        tpar = np.array([curve.total_impulse, th.motor.propellant_mass, 1.0,
                         float(th.motor.jet_damping), curve.burn_time,
                         float(sys.mass.propellant is not None)])
        thrust = (curve.time.copy(), curve.thrust.copy(), curve.cumulative_impulse.copy(), tpar,
                  np.ascontiguousarray(th.position, dtype=float),
                  np.ascontiguousarray(th.shapes, dtype=float),
                  np.ascontiguousarray(th.line, dtype=float),
                  np.ascontiguousarray(th.offset, dtype=float))
    else:
        thrust = (np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(6), np.zeros(3),
                  np.zeros((6, n)), np.array([1.0, 0.0, 0.0]), np.zeros(3))
    atm_par, atm_v, atm_d = sys.atmosphere.table.pack()
    atm = (np.concatenate([atm_par, [sys.atmosphere.g0, sys.atmosphere.r0]]), atm_v, atm_d)
    wind = sys.wind
    z_top = sys.atmosphere.range[1] - sys.site_altitude
    prof = wind.profile.table(min(z_top, 100_000.0)).pack() if wind.profile.kind in (
        "constant", "table") else (np.array([0.0, 1.0, 2.0]), np.zeros((2, 3)),
                                   np.zeros((2, 3)))
    turb = wind.turbulence.table().pack() if wind.turbulence is not None \
        else (np.array([0.0, 1.0, 0.0]), np.zeros((2, 3)), np.zeros((2, 3)))
    winds = (prof[0], prof[1], prof[2], turb[0], turb[1], turb[2], gusts)
    # misc: site altitude, profile kind (0 none, 1 table, 2 power law), the power law's wind
    # at the reference height (3), reference height, exponent.
    p = wind.profile
    kind = {"none": 0.0, "constant": 1.0, "table": 1.0, "power-law": 2.0}[p.kind]
    v_ref = from_direction(p.speed, p.direction) if p.kind == "power-law" else np.zeros(3)
    misc = np.array([sys.site_altitude, kind, *v_ref, p.reference_height, p.exponent])
    # Applied load schedules: offsets into the concatenated rows of (t, F (3), M (3)).
    rows = [np.column_stack([s.times, s.force, s.moment]) for s in sys.loads]
    offs = np.concatenate([[0], np.cumsum([r.shape[0] for r in rows])]).astype(float)
    sched = (np.concatenate(rows) if rows else np.zeros((0, 7)), offs,
             np.array([s.position for s in sys.loads]).reshape(-1, 3),
             np.array([s.shapes for s in sys.loads]).reshape(len(sys.loads), 6, n))
    return (body_full, body_prop, elastic, aero, thrust, atm, winds, misc, sched)


# ------------------------------------------------------------------------------------------
# Small helpers.


@njit
def _hermite(x, par, values, slopes, out):
    """Cubic Hermite on a uniform table (`dynamics.tables`) into ``out`` (m,)."""
    n = int(par[2])
    if n < 2:
        for j in range(out.size):
            out[j] = 0.0
        return
    u = (x - par[0]) / par[1]
    if u < 0.0:
        u = 0.0
    elif u > n - 1.0:
        u = n - 1.0
    if u != u:
        u = 0.0
    k = int(np.floor(u))
    if k > n - 2:
        k = n - 2
    s = u - k
    s2 = s * s
    s3 = s2 * s
    h00 = 2 * s3 - 3 * s2 + 1
    h10 = s3 - 2 * s2 + s
    h01 = -2 * s3 + 3 * s2
    h11 = s3 - s2
    dx = par[1]
    for j in range(out.size):
        out[j] = (h00 * values[k, j] + h10 * dx * slopes[k, j] + h01 * values[k + 1, j]
                  + h11 * dx * slopes[k + 1, j])


@njit
def rail_block(Mm, n):
    """The (n + 1)² block of the mass matrix 𝕄 that the rail leaves free: the axial
    translation (row and column 0) and the n elastic coordinates (6 …).

    Parameters
    ----------
    Mm : ndarray
        The mass matrix 𝕄, ``(6 + n, 6 + n)``.
    n : int
        Number of elastic coordinates.

    Returns
    -------
    ndarray
        ``(n + 1, n + 1)``: rows and columns 0, 6, …, 5 + n of 𝕄 (a new array).
    """
    sub = np.empty((n + 1, n + 1))
    sub[0, 0] = Mm[0, 0]
    for k in range(n):
        sub[0, 1 + k] = Mm[0, 6 + k]
        sub[1 + k, 0] = Mm[6 + k, 0]
        for kk in range(n):
            sub[1 + k, 1 + kk] = Mm[6 + k, 6 + kk]
    return sub


@njit
def _interp_time(t, tk, vk):
    """Piecewise-linear value of (tk, vk) at t, zero outside [tk[0], tk[-1]]."""
    n = tk.size
    if t < tk[0] or t > tk[n - 1] or n < 2:
        return 0.0
    k = np.searchsorted(tk, t, side="right") - 1
    if k > n - 2:
        k = n - 2
    if k < 0:
        k = 0
    w = (t - tk[k]) / (tk[k + 1] - tk[k])
    return vk[k] + (vk[k + 1] - vk[k]) * w


@njit
def _impulse(t, tk, fk, ik):
    """Burned impulse at t (exact on the piecewise-linear curve)."""
    n = tk.size
    if t <= tk[0]:
        return 0.0
    if t >= tk[n - 1]:
        return ik[n - 1]
    k = np.searchsorted(tk, t, side="right") - 1
    dt = t - tk[k]
    slope = (fk[k + 1] - fk[k]) / (tk[k + 1] - tk[k])
    return ik[k] + fk[k] * dt + 0.5 * slope * dt * dt


# ------------------------------------------------------------------------------------------
# The right-hand side, in three parts: the environment (mass fraction, attitude, air, wind),
# the external loads (aerodynamics, gravity, thrust, jet damping) and the inertia terms.


@njit
def environment_state(t, y, P):
    """(burnt fraction, C (3, 3), ρ, a, g, wind in B (3,)) at (t, y).

    Parameters
    ----------
    t : float
        Time [s] (the burnt propellant follows the motor's impulse).
    y : ndarray
        Flight state (`dynamics.equations.StateLayout`), ``(13 + 2n + 1,)``.
    P : tuple
        the packed flight data (`kernel.pack`).

    Returns
    -------
    burnt : float
        Share of the propellant burnt (burnt impulse over the total; 0 without a motor or
        propellant model).
    C : ndarray
        ``(3, 3)``: the attitude matrix B → I.
    rho : float
        Air density [kg/m³] at the deformed CG's altitude.
    a_snd : float
        Speed of sound [m/s] there.
    g : float
        Gravity [m/s²] there (inverse square of the distance from the Earth's centre).
    wind_b : ndarray
        ``(3,)``: wind velocity [m/s] in B — the profile at the CG's height above the site,
        the gusts met and the turbulence along the air path.
    """
    body_f, body_p, elastic, thrust = P[P_BODY], P[P_PROPELLANT], P[P_ELASTIC], P[P_THRUST]
    atm, winds, misc = P[P_ATMOSPHERE], P[P_WIND], P[P_MISC]
    mf, cf, Pf = body_f[B_MASS], body_f[B_C], body_f[B_P]
    mp, cp, Pp = body_p[B_MASS], body_p[B_C], body_p[B_P]
    tk, fk, ik, tpar = thrust[T_TIME], thrust[T_THRUST], thrust[T_IMPULSE], thrust[T_PAR]
    atm_par, atm_v, atm_d = atm
    prof_par, prof_v, prof_d, turb_par, turb_v, turb_d, gusts = winds
    n = elastic[0].shape[0]
    q = y[E0:E0 + n]
    s_path = y[E0 + 2 * n]
    burnt = 0.0
    # propellant left: body = full − burnt·propellant
    if tpar[TP_MOTOR] != 0.0 and tpar[TP_HAS_PROPELLANT] != 0.0:
        burnt = _impulse(t, tk, fk, ik) / tpar[TP_IMPULSE]
    m = mf[0] - burnt * mp[0]
    ct = cf - burnt * cp + mat_vec2(Pf, Pp, q, burnt)
    C = np.empty((3, 3))
    quat_matrix_into(y[Q0:Q0 + 4], C)
    # Atmosphere and gravity at the CG's altitude.
    r_cg = y[R0:R0 + 3] + mat_vec(C, ct / m)
    z = r_cg[2] + misc[MISC_SITE]
    av = np.empty(2)
    _hermite(z, atm_par, atm_v, atm_d, av)
    rho = np.exp(av[0])
    a_snd = av[1]
    g = atm_par[3] * (atm_par[4] / (atm_par[4] + z)) ** 2
    # Wind in I: profile at the height above the site, gusts and turbulence along the path.
    wind_i = np.zeros(3)
    tmp3 = np.empty(3)
    if misc[MISC_PROFILE] == 1.0:
        _hermite(r_cg[2], prof_par, prof_v, prof_d, tmp3)
        wind_i += tmp3
    elif misc[MISC_PROFILE] == 2.0:  # power law, analytically (its slope is infinite at the ground)
        zz = r_cg[2] if r_cg[2] > 0.0 else 0.0
        fac = (zz / misc[MISC_H_REF]) ** misc[MISC_EXPONENT]
        wind_i[0] += fac * misc[MISC_V_REF]
        wind_i[1] += fac * misc[MISC_V_REF + 1]
        wind_i[2] += fac * misc[MISC_V_REF + 2]
    for i in range(gusts.shape[0]):
        s0 = gusts[i, 2]
        if s0 == s0:
            xg = s_path - s0
            if 0.0 <= xg <= gusts[i, 1]:
                mag = 0.5 * gusts[i, 0] * (1.0 - np.cos(2.0 * np.pi * xg / gusts[i, 1]))
                wind_i[0] += mag * gusts[i, 3]
                wind_i[1] += mag * gusts[i, 4]
                wind_i[2] += mag * gusts[i, 5]
    if turb_par[2] >= 2:
        _hermite(s_path, turb_par, turb_v, turb_d, tmp3)
        wind_i += tmp3
    return burnt, C, rho, a_snd, g, vec_mat(wind_i, C)


@njit
def external_loads(t, y, P, burnt, C, rho, a_snd, g, wind_b, F, G, f):
    """Generalized external loads (F, G about the B origin, f) into F, G, f: aerodynamics,
    gravity, thrust, jet damping, applied load schedules. Returns the aerodynamic status
    (flag, value).

    Parameters
    ----------
    t : float
        Time [s]: thrust, power-on tables while burning, load schedules.
    y : ndarray
        Flight state, ``(13 + 2n + 1,)``.
    P : tuple
        the packed flight data (`kernel.pack`).
    burnt, C, rho, a_snd, g, wind_b
        The environment at (t, y), as `environment_state` returns it.
    F, G : ndarray
        ``(3,)`` outputs, overwritten: force [N] and moment about the B origin [N·m], B axes.
    f : ndarray
        ``(n,)`` output, overwritten: the generalized elastic forces Φᵀ·loads.

    Returns
    -------
    flag : float
        The aerodynamic kernel's status (`aero.kernels`: OK 0, BAD_MACH, BAD_SHAPE,
        BAD_ALPHA).
    value : float
        The first out-of-range Mach or α [rad] (0 when OK).
    """
    body_f, body_p, elastic = P[P_BODY], P[P_PROPELLANT], P[P_ELASTIC]
    aero, thrust = P[P_AERO], P[P_THRUST]
    sched_rows, sched_off, sched_pos, sched_shapes = P[P_LOADS]
    mf, cf, Pf = body_f[B_MASS], body_f[B_C], body_f[B_P]
    mp, cp, Pp = body_p[B_MASS], body_p[B_C], body_p[B_P]
    shapes, geom, table_off, table_on, apar, nl_table, nl_par = aero
    tk, fk, ik, tpar, noz_pos, noz_shapes, line, offset = thrust
    n = elastic[0].shape[0]
    q = y[E0:E0 + n]
    qd = y[E0 + n:E0 + 2 * n]
    w = y[W0:W0 + 3]
    v = y[V0:V0 + 3]
    m = mf[0] - burnt * mp[0]
    ct = cf - burnt * cp + mat_vec2(Pf, Pp, q, burnt)
    has_motor = tpar[TP_MOTOR] != 0.0
    burning = has_motor and 0.0 <= t < tpar[TP_BURN_TIME]
    table = table_on if burning else table_off
    k_comp = shapes.shape[0]
    comp = np.empty((3, k_comp, 3))
    flag, bad = _ak.fill_loads(v, w, q, qd, wind_b, rho, a_snd, shapes, geom, table, apar,
                                nl_table, nl_par, comp)
    _ak.resultants(comp, shapes, F, G, f)
    # Gravity: m g, c_total × g, Pᵀ g.
    gb = np.empty(3)
    for i in range(3):
        gb[i] = -g * C[2, i]
    tmp3 = np.empty(3)
    F += m * gb
    cross_into(ct, gb, tmp3)
    G += tmp3
    for i in range(n):
        f[i] += (gb[0] * (Pf[0, i] - burnt * Pp[0, i]) + gb[1] * (Pf[1, i] - burnt * Pp[1, i])
                 + gb[2] * (Pf[2, i] - burnt * Pp[2, i]))
    # Thrust along the nozzle node's deformed axis, and jet damping.
    if has_motor:
        thr = _interp_time(t, tk, fk)
        if thr != 0.0:
            u = mat_vec(noz_shapes, q)
            e = np.empty(3)
            cross_into(u[3:6], line, e)
            e += line
            p = noz_pos + u[0:3] + offset
            Ft = thr * e
            F += Ft
            cross_into(p, Ft, tmp3)
            G += tmp3
            for i in range(n):
                f[i] += (Ft[0] * noz_shapes[0, i] + Ft[1] * noz_shapes[1, i]
                         + Ft[2] * noz_shapes[2, i])
            if tpar[TP_JET_DAMPING] != 0.0:
                mdot = tpar[TP_PROPELLANT] * thr / tpar[TP_IMPULSE]
                d = noz_pos + u[0:3] - ct / m
                wd = np.empty(3)
                cross_into(w, d, wd)
                Gj = np.empty(3)
                cross_into(d, wd, Gj)
                Gj *= -mdot
                G += Gj
                for i in range(n):
                    f[i] += (Gj[0] * noz_shapes[3, i] + Gj[1] * noz_shapes[4, i]
                             + Gj[2] * noz_shapes[5, i])
    # Applied load schedules, linear in time within their rows, at the deformed node.
    for j in range(sched_pos.shape[0]):
        r0, r1 = int(sched_off[j]), int(sched_off[j + 1])
        if t < sched_rows[r0, 0] or t > sched_rows[r1 - 1, 0]:
            continue
        kk = r0
        while kk < r1 - 2 and sched_rows[kk + 1, 0] < t:
            kk += 1
        wgt = (t - sched_rows[kk, 0]) / (sched_rows[kk + 1, 0] - sched_rows[kk, 0])
        Fs = sched_rows[kk, 1:4] + wgt * (sched_rows[kk + 1, 1:4] - sched_rows[kk, 1:4])
        Ms = sched_rows[kk, 4:7] + wgt * (sched_rows[kk + 1, 4:7] - sched_rows[kk, 4:7])
        sh = sched_shapes[j]
        u = mat_vec(sh, q)
        p = sched_pos[j] + u[0:3]
        F += Fs
        cross_into(p, Fs, tmp3)
        G += tmp3 + Ms
        for i in range(n):
            f[i] += (Fs[0] * sh[0, i] + Fs[1] * sh[1, i] + Fs[2] * sh[2, i]
                     + Ms[0] * sh[3, i] + Ms[1] * sh[4, i] + Ms[2] * sh[5, i])
    return flag, bad


@njit
def inertia_terms(y, P, burnt, b, Mm, dQ):
    """`flexbody.compiled.body_inertia_terms` of the flight's body and propellant (``P``: the
    packed flight data, `pack`): b −= Q + [0; 0; K q + D q̇], 𝕄(q) into Mm, and ∂Q/∂(q, q̇)
    into dQ when it has 2n columns; returns ∂J/∂q (n, 9).

    Parameters
    ----------
    y : ndarray
        Flight state, ``(13 + 2n + 1,)``.
    P : tuple
        The packed flight data (`pack`).
    burnt : float
        Share of the propellant burnt (`environment_state`).
    b : ndarray
        ``(6 + n,)``, in place: the external loads on entry, less the inertia and elastic
        terms on return.
    Mm : ndarray
        ``(6 + n, 6 + n)`` output: 𝕄(q).
    dQ : ndarray
        ``(6 + n, 2n)`` output, or any other shape to skip the derivative.

    Returns
    -------
    ndarray
        ``(n, 9)``: ∂J/∂q_k at q (for `mass_matrix_term`).
    """
    return body_inertia_terms(y, P[P_BODY], P[P_PROPELLANT], P[P_ELASTIC], burnt, b, Mm, dQ)


@njit_inlined
def loads(t, y, P, b, Mm):
    """b = [F; G; f] − Q − [0; 0; K q + D q̇] and 𝕄 at (t, y) (module docstring).

    Returns (flag, value, wind_b x, y, z): the aerodynamic kernel's status and the wind in B.

    Parameters
    ----------
    t : float
        Time [s].
    y : ndarray
        Flight state, ``(13 + 2n + 1,)``.
    P : tuple
        the packed flight data (`kernel.pack`).
    b : ndarray
        ``(6 + n,)`` output, overwritten: b [N, N·m, generalized forces].
    Mm : ndarray
        ``(6 + n, 6 + n)`` output, overwritten: 𝕄(q).

    Returns
    -------
    flag, value : float
        The aerodynamic kernel's status (`external_loads`).
    wind_x, wind_y, wind_z : float
        The wind velocity [m/s] in B.
    """
    n = P[P_ELASTIC][0].shape[0]
    burnt, C, rho, a_snd, g, wind_b = environment_state(t, y, P)
    F = np.empty(3)
    G = np.empty(3)
    f = np.empty(n)
    flag, bad = external_loads(t, y, P, burnt, C, rho, a_snd, g, wind_b, F, G, f)
    b[0:3] = F
    b[3:6] = G
    b[6:] = f
    inertia_terms(y, P, burnt, b, Mm, np.empty((0, 0)))
    return flag, bad, wind_b[0], wind_b[1], wind_b[2]


@njit
def rhs(t, y, phase, P, out):
    """ẏ at (t, y) in ``phase`` (RAIL, FREE or HOLD of `dynamics.equations`) into ``out``;
    returns the aerodynamic kernel's status (flag, value).

    Parameters
    ----------
    t : float
        Time [s].
    y : ndarray
        Flight state, ``(size,)`` = ``(13 + 2n + 1,)``.
    phase : int
        ``RAIL`` (axial and elastic motion only), ``FREE`` or ``HOLD`` (elastic only).
    P : tuple
        the packed flight data (`kernel.pack`).
    out : ndarray
        ``(size,)`` output, overwritten: ẏ.

    Returns
    -------
    flag, value : float
        The aerodynamic kernel's status (`external_loads`).
    """
    n = P[P_ELASTIC][0].shape[0]
    nw = 6 + n
    b = np.empty(nw)
    Mm = np.empty((nw, nw))
    flag, bad, wbx, wby, wbz = loads(t, y, P, b, Mm)
    C = np.empty((3, 3))
    quat_matrix_into(y[Q0:Q0 + 4], C)
    v = y[V0:V0 + 3]
    w = y[W0:W0 + 3]
    out[R0:R0 + 3] = mat_vec(C, v)
    if phase == FREE:
        acc = spd_solve(Mm, b)
        quat_rate_into(y, out)
        wv = np.empty(3)
        cross_into(w, v, wv)
        out[V0:V0 + 3] = acc[0:3] - wv
        out[W0:W0 + 3] = acc[3:6]
        out[E0 + n:E0 + 2 * n] = acc[6:]
    else:
        if phase == RAIL:
            rb = np.empty(n + 1)
            rb[0] = b[0]
            rb[1:] = b[6:]
            ax = spd_solve(rail_block(Mm, n), rb)
        else:  # HOLD: only the elastic coordinates move
            ax = np.zeros(n + 1)
            if n > 0:
                ax[1:] = spd_solve(Mm[6:, 6:], b[6:])
        out[Q0:Q0 + 4] = 0.0
        out[V0] = ax[0]
        out[V0 + 1] = 0.0
        out[V0 + 2] = 0.0
        out[W0:W0 + 3] = 0.0
        out[E0 + n:E0 + 2 * n] = ax[1:]
    out[E0:E0 + n] = y[E0 + n:E0 + 2 * n]
    dx, dy, dz = v[0] - wbx, v[1] - wby, v[2] - wbz
    out[E0 + 2 * n] = np.sqrt(dx * dx + dy * dy + dz * dz)
    return flag, bad


@njit
def rhs_many(times, states, phases, P, out):
    """ẏ (k, size) at each sample (times (k,), states (k, size), phases (k,)) into ``out``
    (`rhs` in one call: the loads' accelerations); returns the first non-zero aerodynamic
    status (flag, value).

    Parameters
    ----------
    times : ndarray
        Sample times [s], ``(k,)``.
    states : ndarray
        Flight states, ``(k, size)``.
    phases : ndarray
        Phase of each sample (``RAIL``, ``FREE`` or ``HOLD``), ``(k,)``.
    P : tuple
        the packed flight data (`kernel.pack`).
    out : ndarray
        ``(k, size)`` output, overwritten: ẏ of each sample.

    Returns
    -------
    flag, value : float
        The first non-zero aerodynamic status among the samples (0, 0 if none).
    """
    flag, bad = 0.0, 0.0
    for k in range(times.size):
        f, b = rhs(times[k], states[k], phases[k], P, out[k])
        if f != 0.0 and flag == 0.0:
            flag, bad = f, b
    return flag, bad


@njit_inlined
def mass_matrix_term(y, P, burnt, Mm, b0, dJ, phase, out):
    """Subtract (∂𝕄/∂q_k)·acc from column k of ``out``: with it, 𝕄⁻¹·out is ∂acc/∂q.
    ∂𝕄/∂q_k = [[0, −[P_k]ˣ, 0], [[P_k]ˣ, ∂J/∂q_k, H1_k], [0, H1_kᵀ, 0]]; acc is the phase's
    acceleration (a, ω̇, q̈) at the base point.

    Parameters
    ----------
    y : ndarray
        Flight state at the base point (not read: ``Mm``, ``b0`` and ``dJ`` carry it).
    P : tuple
        the packed flight data (`kernel.pack`).
    burnt : float
        Share of the propellant burnt (`environment_state`).
    Mm : ndarray
        𝕄 at the base point, ``(6 + n, 6 + n)``.
    b0 : ndarray
        b at the base point, ``(6 + n,)``: with 𝕄 it gives acc in ``phase``.
    dJ : ndarray
        ∂J/∂q_k, ``(n, 9)``, as `inertia_terms` returns it.
    phase : int
        ``FREE``, ``RAIL`` or ``HOLD``: which rows of 𝕄 acc = 𝕄⁻¹b solves.
    out : ndarray
        ``(6 + n, ≥ n)``, in place: its first n columns (the q columns) less (∂𝕄/∂q_k)·acc.
    """
    body_f, body_p = P[P_BODY], P[P_PROPELLANT]
    Pf, H1f = body_f[B_P], body_f[B_H1]
    Pp, H1p = body_p[B_P], body_p[B_H1]
    n = Pf.shape[1]
    nw = 6 + n
    acc = np.zeros(nw)
    if phase == FREE:
        acc = spd_solve(Mm, b0)
    elif phase == RAIL:
        idx = np.empty(n + 1, dtype=np.int64)
        idx[0] = 0
        for k in range(n):
            idx[1 + k] = 6 + k
        sub = np.empty((n + 1, n + 1))
        rb = np.empty(n + 1)
        for i in range(n + 1):
            rb[i] = b0[idx[i]]
            for j in range(n + 1):
                sub[i, j] = Mm[idx[i], idx[j]]
        ax = spd_solve(sub, rb)
        for i in range(n + 1):
            acc[idx[i]] = ax[i]
    else:
        if n > 0:
            acc[6:] = spd_solve(Mm[6:, 6:], b0[6:])
    a = acc[0:3]
    al = acc[3:6]
    qdd = acc[6:]
    pk = np.empty(3)
    tmp = np.empty(3)
    for k in range(n):
        for i in range(3):
            pk[i] = Pf[i, k] - burnt * Pp[i, k]
        cross_into(pk, al, tmp)
        for i in range(3):
            out[i, k] += tmp[i]  # −(−P_k × α)
        cross_into(pk, a, tmp)
        for i in range(3):
            s = tmp[i]
            for j in range(3):
                s += dJ[k, 3 * i + j] * al[j]
            for ll in range(n):
                s += (H1f[k, i * n + ll] - burnt * H1p[k, i * n + ll]) * qdd[ll]
            out[3 + i, k] -= s
        for ll in range(n):
            s = 0.0
            for i in range(3):
                s += (H1f[k, i * n + ll] - burnt * H1p[k, i * n + ll]) * al[i]
            out[6 + ll, k] -= s


@njit_inlined
def load_jacobian(t, y, P, scale, out, Mm, b0, phase):
    """∂b/∂(q, q̇) (6+n × 2n) into ``out``, less (∂𝕄/∂q)·acc (`mass_matrix_term`), with 𝕄
    and b at the base point into ``Mm`` and ``b0``: the external loads by forward differences
    (the step of column j is √ε·max(|y_j|, scale_j)), the structure and the main inertia terms
    analytically (`inertia_terms`). The environment (air, wind, gravity) is held at the base point.
    Returns the aerodynamic status of the base point.

    Parameters
    ----------
    t : float
        Time [s].
    y : ndarray
        Flight state at the base point, ``(13 + 2n + 1,)``.
    P : tuple
        the packed flight data (`kernel.pack`).
    scale : ndarray
        ``(2n,)``: typical magnitudes of (q, q̇), the floor of each column's step.
    out : ndarray
        ``(6 + n, 2n)`` output, overwritten: ∂b/∂(q, q̇) less (∂𝕄/∂q)·acc.
    Mm : ndarray
        ``(6 + n, 6 + n)`` output, overwritten: 𝕄 at the base point.
    b0 : ndarray
        ``(6 + n,)`` output, overwritten: b at the base point.
    phase : int
        ``FREE``, ``RAIL`` or ``HOLD``: the acceleration of `mass_matrix_term`.

    Returns
    -------
    flag, value : float
        The aerodynamic kernel's status at the base point (`external_loads`).
    """
    n = P[P_ELASTIC][0].shape[0]
    nw = 6 + n
    burnt, C, rho, a_snd, g, wind_b = environment_state(t, y, P)
    F = np.empty(3)
    G = np.empty(3)
    f = np.empty(n)
    flag, bad = external_loads(t, y, P, burnt, C, rho, a_snd, g, wind_b, F, G, f)
    e0 = np.empty(nw)
    e0[0:3], e0[3:6], e0[6:] = F, G, f
    b0[:] = e0
    dQ = np.empty((nw, 2 * n))
    dJ = inertia_terms(y, P, burnt, b0, Mm, dQ)
    yy = y.copy()
    sq = np.sqrt(2.220446049250313e-16)
    for j in range(2 * n):
        k = E0 + j
        d = sq * max(abs(y[k]), scale[j])
        yy[k] = y[k] + d
        external_loads(t, yy, P, burnt, C, rho, a_snd, g, wind_b, F, G, f)
        for i in range(3):
            out[i, j] = (F[i] - e0[i]) / d - dQ[i, j]
            out[3 + i, j] = (G[i] - e0[3 + i]) / d - dQ[3 + i, j]
        for i in range(n):
            out[6 + i, j] = (f[i] - e0[6 + i]) / d - dQ[6 + i, j]
        yy[k] = y[k]
    mass_matrix_term(y, P, burnt, Mm, b0, dJ, phase, out)
    return flag, bad


@njit
def conditions(t, y, P):
    """(dynamic pressure [Pa], Mach, burnt fraction, |ω| [rad/s]) at (t, y), from the B
    origin's air-relative speed: what the linear part of the integrator depends on.

    Parameters
    ----------
    t : float
        Time [s].
    y : ndarray
        Flight state, ``(13 + 2n + 1,)``.
    P : tuple
        the packed flight data (`kernel.pack`).

    Returns
    -------
    qbar : float
        Dynamic pressure ½ρ|v_B − w_B|² [Pa].
    mach : float
        Mach number of the B origin's air-relative speed.
    burnt : float
        Share of the propellant burnt.
    omega : float
        |ω| [rad/s].
    """
    burnt, C, rho, a_snd, g, wind_b = environment_state(t, y, P)
    dx, dy, dz = y[V0] - wind_b[0], y[V0 + 1] - wind_b[1], y[V0 + 2] - wind_b[2]
    v2 = dx * dx + dy * dy + dz * dz
    w = np.sqrt(y[W0] * y[W0] + y[W0 + 1] * y[W0 + 1] + y[W0 + 2] * y[W0 + 2])
    return 0.5 * rho * v2, np.sqrt(v2) / a_snd, burnt, w


@njit
def cg_state(t, y, P):
    """CG position and velocity in I [m, m/s] (6,) of the deformed body at (t, y).

    Parameters
    ----------
    t : float
        Time [s] (the propellant burnt).
    y : ndarray
        Flight state, ``(13 + 2n + 1,)``.
    P : tuple
        the packed flight data (`kernel.pack`).

    Returns
    -------
    ndarray
        ``(6,)``: the CG's position [m] and velocity [m/s] in I (the elastic rate's share
        included).
    """
    body_f, body_p, elastic, thrust = P[P_BODY], P[P_PROPELLANT], P[P_ELASTIC], P[P_THRUST]
    mf, cf, Pf = body_f[B_MASS], body_f[B_C], body_f[B_P]
    mp, cp, Pp = body_p[B_MASS], body_p[B_C], body_p[B_P]
    tk, fk, ik, tpar = thrust[T_TIME], thrust[T_THRUST], thrust[T_IMPULSE], thrust[T_PAR]
    n = elastic[0].shape[0]
    q = y[E0:E0 + n]
    qd = y[E0 + n:E0 + 2 * n]
    burnt = 0.0
    if tpar[TP_MOTOR] != 0.0 and tpar[TP_HAS_PROPELLANT] != 0.0:
        burnt = _impulse(t, tk, fk, ik) / tpar[TP_IMPULSE]
    m = mf[0] - burnt * mp[0]
    r = (cf - burnt * cp + mat_vec2(Pf, Pp, q, burnt)) / m
    rd = mat_vec2(Pf, Pp, qd, burnt) / m
    C = np.empty((3, 3))
    quat_matrix_into(y[Q0:Q0 + 4], C)
    wr = np.empty(3)
    cross_into(y[W0:W0 + 3], r, wr)
    out = np.empty(6)
    out[0:3] = y[R0:R0 + 3] + mat_vec(C, r)  # the CG position and velocity in I
    out[3:6] = mat_vec(C, y[V0:V0 + 3] + wr + rd)
    return out


__all__ = ["ENABLED", "MISC_EXPONENT", "MISC_H_REF", "MISC_PROFILE", "MISC_SITE", "MISC_V_REF",
           "P_AERO", "P_ATMOSPHERE", "P_BODY", "P_ELASTIC", "P_LOADS", "P_MISC", "P_PROPELLANT",
           "P_THRUST", "P_WIND", "TP_BURN_TIME", "TP_HAS_PROPELLANT", "TP_IMPULSE",
           "TP_JET_DAMPING", "TP_MOTOR", "TP_PROPELLANT", "T_IMPULSE", "T_LINE", "T_OFFSET",
           "T_PAR", "T_POSITION", "T_SHAPES", "T_THRUST", "T_TIME", "cg_state", "conditions",
           "environment_state", "external_loads", "inertia_terms", "load_jacobian", "loads",
           "mass_matrix_term", "pack", "rail_block", "rhs", "rhs_many"]
