"""Equations of motion of the flexible rocket in flight (DESIGN §8) — the numpy reference.

State (`StateLayout`): y = [R (3), Q (4), v_B (3), ω_B (3), q (n), q̇ (n), s (1)] — the B
origin (nose tip) in the inertial frame I [m] (x east, y north, z up, origin at the launch
site), the attitude quaternion (scalar first, B → I), velocity and angular velocity in B, the
elastic coordinates, and the air path s [m] flown (ṡ = |v_air|, for frozen gusts and
turbulence). With f(t) the propellant fraction left (`massmodel`),

    𝕄(q, f) [a_B; ω̇; q̈] = [F; G; f_q] − Q(ω, q, q̇; f) − [0; 0; K_q q + D_q q̇],
    v̇_B = a_B − ω × v_B,  Ṙ = C(Q) v_B,  Q̇ = ½ Q ⊗ (0, ω),  ṡ = |v_B − w_B|,

(`flexbody.body`), with the generalized forces F, G (about the B origin) and f_q = Σ Φᵀ·loads of

* aerodynamics — every component on its key node (`vehicle.FlightVehicle`), the wind w_B in
  the key nodes' air-relative velocity, ρ and a at the CG's altitude; the power-on axial
  coefficients while the motor burns when the case gives them;
* gravity g(z) (−z in I): m g_B, c_total × g_B, Pᵀ g_B (exact for the consistent mass);
* thrust T(t) at the nozzle key node along its deformed axis (it follows the aft body's elastic
  rotation θ_n: e = e₀ + θ_n × e₀, e₀ the thrust line with its misalignment), at the node's
  deformed position plus the line's lateral offset;
* jet damping: the exhaust leaves at the nozzle with the rotational velocity ω × d (d from the
  CG to the nozzle exit), a moment −ṁ d × (ω × d) about the CG, applied at the nozzle node.

Rail phase: the vehicle slides along the rail without rotating — v_B = (u, 0, 0), ω = 0 — and
the rows of 𝕄 for the axial translation and the elastic coordinates give a_x and q̈ (the rail
carries the rest). Before lift-off (phase HOLD) a vehicle whose thrust does not yet exceed its
weight rests on the launcher: no rigid motion, only q̈; lift-off is the event a_x = 0 rising
(`rail_acceleration`), so no phase switches inside a right-hand side. The structure is free to
vibrate on the rail (the guides hold the rigid motion, not the elastic; said in the docs).

The compiled kernel (`dynamics.kernel`) computes the same right-hand side; this module is the
reference it is tested against, and the path taken without numba.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..flexbody.body import FlexibleBody
from ..propulsion import Motor
from ..vecmath import quat_rate, quat_to_matrix
from ..vehicle import FlightVehicle
from .environment import AtmosphereTable
from .massmodel import VariableMassBody
from .wind import WindModel

HOLD, RAIL, FREE = 2, 0, 1
PHASES = {HOLD: "on the launcher", RAIL: "rail", FREE: "free flight"}


#: where each part of the state starts (`StateLayout`; the compiled kernels index with them):
#: the position R (3), the attitude quaternion Q (4), v (3), ω (3), then q and q̇ (n each) and
#: the air path s
POSITION_START, QUATERNION_START, VELOCITY_START, OMEGA_START, ELASTIC_START = 0, 3, 7, 10, 13


@dataclass(frozen=True)
class StateLayout:
    """Where each part of the flight state sits, for ``n`` elastic coordinates."""

    n: int

    @property
    def size(self) -> int:
        return ELASTIC_START + 2 * self.n + 1

    @property
    def R(self) -> slice:
        return slice(POSITION_START, POSITION_START + 3)

    @property
    def Q(self) -> slice:
        return slice(QUATERNION_START, QUATERNION_START + 4)

    @property
    def v(self) -> slice:
        return slice(VELOCITY_START, VELOCITY_START + 3)

    @property
    def omega(self) -> slice:
        return slice(OMEGA_START, OMEGA_START + 3)

    @property
    def q(self) -> slice:
        return slice(ELASTIC_START, ELASTIC_START + self.n)

    @property
    def qdot(self) -> slice:
        return slice(ELASTIC_START + self.n, ELASTIC_START + 2 * self.n)

    @property
    def s(self) -> int:
        return ELASTIC_START + 2 * self.n

    @property
    def elastic(self) -> slice:
        """q and q̇ together (contiguous)."""
        return slice(ELASTIC_START, ELASTIC_START + 2 * self.n)

    def split(self, y: np.ndarray):
        """(R, Q, v, ω, q, q̇, s) views of ``y`` (…, size).

        Parameters
        ----------
        y : ndarray
            Flight state(s), shape (…, size).

        Returns
        -------
        R : ndarray
            B origin (nose tip) in I [m], (…, 3).
        Q : ndarray
            Attitude quaternion, scalar first, B → I, (…, 4).
        v : ndarray
            Velocity of the B origin in B [m/s], (…, 3).
        omega : ndarray
            Angular velocity ω in B [rad/s], (…, 3).
        q, qdot : ndarray
            Elastic coordinates and their rates, (…, n) each.
        s : ndarray
            Air path flown [m], shape (…) (a scalar for a single state).
        """
        return (y[..., self.R], y[..., self.Q], y[..., self.v], y[..., self.omega],
                y[..., self.q], y[..., self.qdot], y[..., self.s])

    def assemble(self, R=(0, 0, 0), Q=(1, 0, 0, 0), v=(0, 0, 0), omega=(0, 0, 0), q=None,
                 qdot=None, s=0.0) -> np.ndarray:
        """One flight state from its parts.

        Parameters
        ----------
        R : array_like
            B origin (nose tip) in I [m], (3,).
        Q : array_like
            Attitude quaternion, scalar first, B → I, (4,); normalized here.
        v : array_like
            Velocity of the B origin in B [m/s], (3,).
        omega : array_like
            Angular velocity ω in B [rad/s], (3,).
        q, qdot : array_like, optional
            Elastic coordinates and their rates, (n,) each; None: zero.
        s : float
            Air path flown [m].

        Returns
        -------
        ndarray
            The state y, (size,).
        """
        qt = np.asarray(Q, dtype=float)
        y = np.zeros(self.size)
        y[self.R] = R
        y[self.Q] = qt / np.linalg.norm(qt)
        y[self.v] = v
        y[self.omega] = omega
        if q is not None:
            y[self.q] = q
        if qdot is not None:
            y[self.qdot] = qdot
        y[self.s] = s
        return y


@dataclass(frozen=True)
class Rail:
    """A launch rail: unit ``direction`` in I (pointing up the rail), the attitude ``Q0`` the
    vehicle keeps on it, and the distance ``travel`` [m] the vehicle slides until its forward
    guide passes the rail's end (rail length − (nozzle station − forward guide station))."""

    direction: np.ndarray
    Q0: np.ndarray
    travel: float
    start: np.ndarray


@dataclass(frozen=True)
class Thrust:
    """The motor as the equations see it: the `Motor`, its nozzle key node's undeformed
    position [m, B] and its 6 × n shape rows, and the thrust line e₀ (unit, B) through the
    nozzle node plus the lateral ``offset`` (3,) [m, B]."""

    motor: Motor
    node: int
    position: np.ndarray
    shapes: np.ndarray
    line: np.ndarray
    offset: np.ndarray


def thrust_line(misalignment: tuple[float, float]) -> np.ndarray:
    """Unit thrust direction in B for (pitch, yaw) misalignment [rad]: the body axis +x turned
    by ``pitch`` about y and ``yaw`` about z.

    Parameters
    ----------
    misalignment : tuple of float
        (pitch, yaw) [rad]; (0, 0) gives +x.

    Returns
    -------
    ndarray
        (cos p cos y, cos p sin y, −sin p), unit, (3,) in B.
    """
    p, y = misalignment
    return np.array([np.cos(p) * np.cos(y), np.cos(p) * np.sin(y), -np.sin(p)])


@dataclass(frozen=True)
class LoadSchedule:
    """An applied load over time at a node of the structure (a custom scenario's "force
    schedule": a canard, a reaction-control thruster, a test load): ``force`` and ``moment``
    (k, 3) [N, N·m, B axes] at ``times`` (k,) [s], linear between them, zero outside; at the
    node's deformed position, entering F, G and f like any other load. ``position`` (3,) and
    ``shapes`` (6, n) are the node's undeformed position and shape rows."""

    node: int
    times: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    position: np.ndarray
    shapes: np.ndarray

    def __post_init__(self) -> None:
        from ..errors import ConfigError

        t = np.asarray(self.times, dtype=float).ravel()
        F = np.asarray(self.force, dtype=float).reshape(-1, 3)
        M = np.asarray(self.moment, dtype=float).reshape(-1, 3)
        if t.size < 2 or np.any(np.diff(t) <= 0) or F.shape[0] != t.size or \
                M.shape[0] != t.size:
            raise ConfigError(f"load schedule at node {self.node}: times must increase "
                              "strictly, with one force and one moment (3 each) per time")
        for name, v in (("times", t), ("force", F), ("moment", M)):
            object.__setattr__(self, name, v)

    @classmethod
    def at_node(cls, body: FlexibleBody, node: int, times, force, moment=None) -> LoadSchedule:
        """The schedule at FE node ``node`` of ``body``, its position and shape rows taken
        from the body.

        Parameters
        ----------
        body : flexbody.body.FlexibleBody
            The reduced body the node belongs to.
        node : int
            FE node id (not a row index).
        times : array_like
            (k,) [s], strictly increasing, k ≥ 2.
        force : array_like
            (k, 3) [N], B axes.
        moment : array_like, optional
            (k, 3) [N·m], B axes; None: zero.

        Returns
        -------
        LoadSchedule
            Linear between the times, zero outside them.
        """
        r = body.node_index([node])[0]
        force = np.asarray(force, dtype=float)
        moment = np.zeros_like(force) if moment is None else moment
        return cls(node=int(node), times=times, force=force, moment=moment,
                   position=body.coords[r].copy(), shapes=body.node_shapes[r].copy())

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        if t < self.times[0] or t > self.times[-1]:
            return np.zeros(3), np.zeros(3)
        F = np.array([np.interp(t, self.times, self.force[:, i]) for i in range(3)])
        M = np.array([np.interp(t, self.times, self.moment[:, i]) for i in range(3)])
        return F, M


@dataclass(frozen=True)
class FlightSystem:
    """Everything the equations of motion need for one run (fixed during it).

    vehicle / vehicle_on
        `FlightVehicle` with the power-off axial coefficients, and with the power-on ones
        used while the motor burns (None: the same).
    mass
        `VariableMassBody`; ``vehicle.body`` is its loaded body.
    thrust
        `Thrust`, or None for an unpowered vehicle.
    atmosphere, wind, site_altitude [m above sea level]
    rail
        `Rail` for an ascent from a rail, or None.
    loads
        applied `LoadSchedule`s (a custom scenario's force schedule).
    """

    vehicle: FlightVehicle
    mass: VariableMassBody
    atmosphere: AtmosphereTable
    wind: WindModel = field(default_factory=WindModel)
    site_altitude: float = 0.0
    thrust: Thrust | None = None
    rail: Rail | None = None
    vehicle_on: FlightVehicle | None = None
    loads: tuple[LoadSchedule, ...] = ()

    @property
    def layout(self) -> StateLayout:
        return StateLayout(self.mass.full.n_q)

    @property
    def motor(self) -> Motor | None:
        return None if self.thrust is None else self.thrust.motor

    def propellant_fraction(self, t: float) -> float:
        """Share f of the propellant left at ``t`` (`massmodel`).

        Parameters
        ----------
        t : float
            Flight time [s] (0 at ignition).

        Returns
        -------
        float
            m_p(t)/m_p0 ∈ [0, 1]; 1.0 without a motor or without a propellant mass model.
        """
        m = self.motor
        if m is None or self.mass.propellant is None:
            return 1.0
        return float(m.propellant_fraction(t))

    def burning(self, t: float) -> bool:
        """Whether the motor burns at ``t``.

        Parameters
        ----------
        t : float
            Flight time [s].

        Returns
        -------
        bool
            True for 0 ≤ t < burn time; False without a motor.
        """
        m = self.motor
        return m is not None and 0.0 <= t < m.burn_time

    def aero_vehicle(self, t: float) -> FlightVehicle:
        """The vehicle whose aerodynamics apply at ``t``.

        Parameters
        ----------
        t : float
            Flight time [s].

        Returns
        -------
        vehicle.FlightVehicle
            ``vehicle_on`` (power-on axial coefficients) while the motor burns and it is
            given, else ``vehicle``.
        """
        if self.vehicle_on is not None and self.burning(t):
            return self.vehicle_on
        return self.vehicle


# ------------------------------------------------------------------------------------------
# The reference right-hand side.


def cg_position(body: FlexibleBody, R: np.ndarray, C: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Inertial position of the deformed body's CG [m].

    Parameters
    ----------
    body : flexbody.body.FlexibleBody
        The body at the current propellant fraction.
    R : ndarray
        B origin in I [m], (3,).
    C : ndarray
        Rotation matrix B → I, (3, 3).
    q : ndarray
        Elastic coordinates, (n,).

    Returns
    -------
    ndarray
        R + C (c + P q)/m [m] in I, (3,).
    """
    return R + C @ ((body.c + body.P @ q) / body.mass)


def generalized_loads(sys: FlightSystem, t: float, y: np.ndarray, gust_starts=()):
    """The generalized forces (F, G, f_q) of aerodynamics, gravity, thrust and jet damping at
    (t, y), their sum, and the quantities on the way (a dict), by the library objects.

    The applied load schedules (``sys.loads``) are included too.

    Parameters
    ----------
    sys : FlightSystem
        The run's system.
    t : float
        Flight time [s].
    y : ndarray
        Flight state (`StateLayout`), (size,).
    gust_starts : sequence of float
        Air path [m] at which each of ``sys.wind.gusts`` began (NaN: not met yet).

    Returns
    -------
    F : ndarray
        Total force [N], B axes, (3,).
    G : ndarray
        Total moment about the B origin (nose tip) [N·m], B axes, (3,).
    f : ndarray
        Generalized elastic forces Φᵀ·loads, (n,).
    info : dict
        ``body`` (the `FlexibleBody` at the propellant fraction), ``C`` (B → I, (3, 3)),
        ``rho`` [kg/m³], ``a`` [m/s], ``g`` [m/s²] at the CG's altitude, ``wind_b`` [m/s]
        in B, ``thrust`` [N], ``altitude`` of the CG [m above sea level], ``fraction``
        (propellant left).
    """
    lay = sys.layout
    R, Qt, v, w, q, qd, s = lay.split(y)
    frac = sys.propellant_fraction(t)
    body = sys.mass.at(frac)
    C = quat_to_matrix(Qt)
    r_cg = cg_position(body, R, C, q)
    z = r_cg[2] + sys.site_altitude
    rho = float(sys.atmosphere.density(z))
    a = float(sys.atmosphere.speed_of_sound(z))
    g = float(sys.atmosphere.gravity(z))
    wind_i = sys.wind.velocity(r_cg[2], s, gust_starts)
    wind_b = C.T @ wind_i
    fv = sys.aero_vehicle(t)
    Fa, Ga, fa = fv.generalized_aero_forces(v, w, q, qd, wind_b, rho, a)
    g_b = C.T @ np.array([0.0, 0.0, -g])
    ct = body.c + body.P @ q
    Fg, Gg, fg = body.mass * g_b, np.cross(ct, g_b), g_b @ body.P
    F, G, f = Fa + Fg, Ga + Gg, fa + fg
    thrust = 0.0
    if sys.thrust is not None:
        th = sys.thrust
        thrust = float(th.motor.thrust(t))
        u = th.shapes @ q
        e = th.line + np.cross(u[3:], th.line)
        p = th.position + u[:3] + th.offset
        Ft = thrust * e
        F = F + Ft
        G = G + np.cross(p, Ft)
        f = f + Ft @ th.shapes[:3]
        mdot = float(th.motor.mass_flow(t))
        if th.motor.jet_damping and mdot > 0:
            d = th.position + u[:3] - ct / body.mass
            Gj = -mdot * np.cross(d, np.cross(w, d))
            G = G + Gj
            f = f + Gj @ th.shapes[3:]
    for sched in sys.loads:
        Fs, Ms = sched(t)
        u = sched.shapes @ q
        p = sched.position + u[:3]
        F = F + Fs
        G = G + np.cross(p, Fs) + Ms
        f = f + Fs @ sched.shapes[:3] + Ms @ sched.shapes[3:]
    info = {"body": body, "C": C, "rho": rho, "a": a, "g": g, "wind_b": wind_b,
            "thrust": thrust, "altitude": z, "fraction": frac}
    return F, G, f, info


def rhs(sys: FlightSystem, t: float, y: np.ndarray, phase: int = FREE,
        gust_starts=()) -> np.ndarray:
    """ẏ at (t, y) in ``phase`` (HOLD, RAIL or FREE) — the module docstring's equations.

    Parameters
    ----------
    sys : FlightSystem
        The run's system.
    t : float
        Flight time [s].
    y : ndarray
        Flight state (`StateLayout`), (size,).
    phase : int
        FREE (free flight), RAIL (sliding along B's x axis, no rotation) or HOLD (on the
        launcher: only the elastic coordinates move).
    gust_starts : sequence of float
        Air path [m] at which each gust began (NaN: not met yet).

    Returns
    -------
    ndarray
        ẏ, (size,): Ṙ [m/s] in I, Q̇ [1/s], v̇ [m/s²] and ω̇ [rad/s²] in B, q̇, q̈, ṡ [m/s].
    """
    lay = sys.layout
    n = lay.n
    R, Qt, v, w, q, qd, s = lay.split(y)
    F, G, f, info = generalized_loads(sys, t, y, gust_starts)
    body: FlexibleBody = info["body"]
    C = info["C"]
    b = np.concatenate([F, G, f]) - body.quadratic_velocity(w, q, qd)
    b[6:] -= body.Kq @ q + body.Dq @ qd
    Mm = body.generalized_mass(q)
    out = np.empty_like(y)
    if phase in (RAIL, HOLD):
        if phase == RAIL:
            idx = np.r_[0, 6:6 + n]
            acc_x = np.linalg.solve(Mm[np.ix_(idx, idx)], b[idx])
        else:
            qdd = np.linalg.solve(Mm[6:, 6:], b[6:]) if n else np.zeros(0)
            acc_x = np.concatenate([[0.0], qdd])
        out[lay.R] = C @ v
        out[lay.Q] = 0.0
        out[lay.v] = (acc_x[0], 0.0, 0.0)
        out[lay.omega] = 0.0
        out[lay.q] = qd
        out[lay.qdot] = acc_x[1:]
    else:
        acc = np.linalg.solve(Mm, b)
        out[lay.R] = C @ v
        out[lay.Q] = quat_rate(Qt, w) + (1.0 - Qt @ Qt) * Qt
        out[lay.v] = acc[:3] - np.cross(w, v)
        out[lay.omega] = acc[3:6]
        out[lay.q] = qd
        out[lay.qdot] = acc[6:]
    out[lay.s] = np.linalg.norm(v - info["wind_b"])
    return out


def rail_acceleration(sys: FlightSystem, t: float, y: np.ndarray, gust_starts=()) -> float:
    """a_x [m/s²] the vehicle would have sliding along the rail at (t, y): lift-off when > 0.

    Parameters
    ----------
    sys : FlightSystem
        The run's system.
    t : float
        Flight time [s].
    y : ndarray
        Flight state (`StateLayout`), (size,).
    gust_starts : sequence of float
        Air path [m] at which each gust began (NaN: not met yet).

    Returns
    -------
    float
        The axial acceleration along B's x axis (up the rail) [m/s²] of the RAIL phase.
    """
    return float(rhs(sys, t, y, RAIL, gust_starts)[sys.layout.v][0])


__all__ = ["ELASTIC_START", "FREE", "HOLD", "OMEGA_START", "PHASES", "POSITION_START",
           "QUATERNION_START", "RAIL", "VELOCITY_START", "FlightSystem", "LoadSchedule", "Rail",
           "StateLayout", "Thrust", "cg_position", "generalized_loads", "rail_acceleration",
           "rhs", "thrust_line"]
