"""Trim points of the linear stability analysis (DESIGN §9, paper §4.1).

* **Terminal-velocity fall** (the paper's case) — nose down, at rest relative to a frame
  falling at the terminal speed, drag = weight: at the requested Mach M the altitude h solves

      D(h) = ½ ρ(h) (M a(h))² S C_A(M) = m g(h),

  with D the axial force of the vehicle's own component aerodynamics at α = 0 (the drag table
  when the case gives one). D/(M² S C_A) = ½ρa² = γp/2 falls monotonically with altitude, so
  the root is unique when it exists; a Mach outside the reachable range — the terminal Mach at
  the lowest and at the highest altitude of the atmosphere table — is an error that gives the
  range. Alternatively, at a given altitude, the terminal speed there.
* **Steady flight** at a given Mach, altitude and flight-path angle γ: the axis along the
  velocity (α = 0). This is not an equilibrium (drag and gravity decelerate it): the
  linearization holds that deceleration frozen (the quasi-steady assumption, said so).

Both include the elastic trim deflection: the elastic coordinates with q̈ = 0 under the trim's
loads (inertia-relieved: the rigid accelerations are whatever the loads give), by the fixed
point of `dynamics.scenarios.quasi_static_q`. The atmosphere is frozen at the trim altitude.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..dynamics.equations import FREE, FlightSystem
from ..dynamics.scenarios import attitude_from_axes, quasi_static_q
from ..errors import ConfigError
from ..vecmath import quat_to_matrix


@dataclass(frozen=True)
class Trim:
    """A trim point: ``kind`` (``terminal`` or ``steady``), Mach, altitude [m above sea level],
    speed [m/s], flight-path angle γ [rad] (−90° for the fall), the state ``y`` (the flight
    layout: R, Q, v_B, ω_B, q, q̇, s), ρ [kg/m³] and a [m/s] there, the drag [N] and weight [N]
    and the notes."""

    kind: str
    mach: float
    altitude: float
    speed: float
    gamma: float
    y: np.ndarray
    density: float
    speed_of_sound: float
    drag: float
    weight: float
    notes: tuple[str, ...] = ()

    def as_dict(self) -> dict:
        """The trim as plain data (the CLI's JSON, DESIGN §10 keys).

        Returns
        -------
        dict
            ``kind``, ``mach``, ``altitude_m``, ``speed_mps``, ``gamma_deg``,
            ``dynamic_pressure_pa`` (½ρV²), ``drag_n``, ``weight_n``.
        """
        return {"kind": self.kind, "mach": self.mach, "altitude_m": self.altitude,
                "speed_mps": self.speed, "gamma_deg": float(np.degrees(self.gamma)),
                "dynamic_pressure_pa": 0.5 * self.density * self.speed**2,
                "drag_n": self.drag, "weight_n": self.weight}


def _state(sys: FlightSystem, x_axis: np.ndarray, speed: float, altitude: float,
           q: np.ndarray | None = None) -> np.ndarray:
    """The flight state with the CG at ``altitude`` (above sea level), the body axis along
    ``x_axis`` (I) and moving along it at ``speed``."""
    lay = sys.layout
    helper = np.array([0.0, 1.0, 0.0]) if abs(x_axis[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    Q = attitude_from_axes(x_axis, helper)
    qv = np.zeros(lay.n) if q is None else q
    cg = sys.mass.cg(sys.propellant_fraction(0.0), qv)
    R = np.array([0.0, 0.0, altitude - sys.site_altitude]) - quat_to_matrix(Q) @ cg
    return lay.assemble(R=R, Q=Q, v=[speed, 0.0, 0.0], q=qv)


def axial_force(sys: FlightSystem, y: np.ndarray, t: float = 0.0) -> float:
    """The aerodynamic force along −x_B [N] (drag at α = 0) at state ``y``.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The unpowered flight system (`case.Case.drop_system`).
    y : ndarray
        Flight state (`dynamics.equations.StateLayout`).
    t : float
        Time [s] (which aerodynamic tables: power-on while burning).

    Returns
    -------
    float
        −F_x [N] of the component aerodynamics, with the air and wind at ``y``.
    """
    from ..dynamics.equations import generalized_loads

    lay = sys.layout
    fv = sys.aero_vehicle(t)
    _, _, _, info = generalized_loads(sys, t, y)
    F, _, _ = fv.generalized_aero_forces(y[lay.v], y[lay.omega], y[lay.q], y[lay.qdot],
                                         info["wind_b"], info["rho"], info["a"])
    return float(-F[0])


def axial_area(sys: FlightSystem, mach: float) -> float:
    """C_A·S [m²] of the vehicle at α = 0 and ``mach``: the component loads are linear in the
    dynamic pressure at a given Mach, so one evaluation at unit ½ρV² gives it.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The unpowered flight system (`case.Case.drop_system`).
    mach : float
        Mach number.

    Returns
    -------
    float
        C_A·S [m²] (the power-off tables at t = 0).
    """
    fv = sys.aero_vehicle(0.0)
    n = sys.layout.n
    a = 340.0
    V = mach * a
    F, _, _ = fv.generalized_aero_forces(np.array([V, 0.0, 0.0]), np.zeros(3), np.zeros(n),
                                         np.zeros(n), np.zeros(3), 2.0 / V**2, a)
    return float(-F[0])


def _weight(sys: FlightSystem, h: float) -> float:
    return float(sys.mass.mass(sys.propellant_fraction(0.0)) * sys.atmosphere.gravity(h))


def terminal_speed(sys: FlightSystem, altitude: float) -> float:
    """The terminal speed [m/s] at ``altitude`` [m above sea level] (drag = weight, nose
    down): ½ρV²·C_A(V/a)S = mg.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The unpowered flight system (`case.Case.drop_system`).
    altitude : float
        Altitude [m above sea level].

    Returns
    -------
    float
        The terminal speed [m/s].

    Raises
    ------
    ConfigError
        The terminal speed there is above the aerodynamic tables' last Mach.
    """
    atm = sys.atmosphere
    rho, a = float(atm.density(altitude)), float(atm.speed_of_sound(altitude))
    w = _weight(sys, altitude)

    def res(m):
        return 0.5 * rho * (m * a) ** 2 * axial_area(sys, m) - w

    top = mach_range(sys)[1]
    if res(top) < 0:
        raise ConfigError(f"trim: the terminal speed at {altitude:g} m is above Mach {top:g}, "
                          "the end of the aerodynamic tables")
    return a * brentq(res, 1e-4, top, xtol=1e-12, rtol=1e-12)


def mach_range(sys: FlightSystem) -> tuple[float, float]:
    """The Mach range of the vehicle's aerodynamic tables.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The unpowered flight system (`case.Case.drop_system`).

    Returns
    -------
    lo, hi : float
        The first and last Mach of the resampled tables.
    """
    return sys.aero_vehicle(0.0).components.resampled["range"]


def terminal_mach(sys: FlightSystem, altitude: float) -> float:
    """The terminal Mach number at ``altitude`` (`terminal_speed` over the speed of sound).

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The unpowered flight system (`case.Case.drop_system`).
    altitude : float
        Altitude [m above sea level].

    Returns
    -------
    float
        The terminal speed's Mach number.
    """
    return terminal_speed(sys, altitude) / float(sys.atmosphere.speed_of_sound(altitude))


def terminal_altitude(sys: FlightSystem, mach: float) -> float:
    """The altitude [m above sea level] at which ``mach`` is the terminal speed (module
    docstring: the reachable range is an error's message).

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The unpowered flight system (`case.Case.drop_system`).
    mach : float
        The terminal Mach number wanted.

    Returns
    -------
    float
        The altitude [m above sea level] (to 1e-6 m).

    Raises
    ------
    ConfigError
        ``mach`` is not the terminal speed at any altitude of the atmosphere table (within
        −5 km to 90 km); the message gives the reachable range.
    """
    atm = sys.atmosphere
    lo, hi = atm.range
    lo, hi = max(lo, -5000.0) + 1.0, min(hi, 90_000.0) - 1.0
    ca_s = axial_area(sys, mach)
    mass = float(sys.mass.mass(sys.propellant_fraction(0.0)))

    def residual(h):
        """½ρ(Ma)²·C_A S − m g at altitudes ``h`` (vectorized)."""
        return (0.5 * atm.density(h) * (mach * atm.speed_of_sound(h)) ** 2 * ca_s
                - mass * atm.gravity(h))

    def res(h):
        return float(residual(h))

    if not res(lo) > 0 > res(hi):
        def at(h):
            try:
                return f"{terminal_mach(sys, h):.3f}"
            except ConfigError:
                return f"above {mach_range(sys)[1]:g}"

        raise ConfigError(
            f"trim: Mach {mach:g} is not a terminal speed at any altitude from "
            f"{lo / 1e3:.1f} to {hi / 1e3:.1f} km: the vehicle falls at Mach {at(lo)} (at "
            f"{lo / 1e3:.1f} km) to {at(hi)} (at {hi / 1e3:.1f} km)")
    # The residual falls monotonically (module docstring): its sign change on a grid,
    # vectorized, then Brent inside that one interval.
    grid = np.linspace(lo, hi, 513)
    k = int(np.argmax(residual(grid) <= 0.0))
    return brentq(res, grid[max(k - 1, 0)], grid[k], xtol=1e-6, rtol=1e-14)


def terminal_trim(sys: FlightSystem, *, mach: float | None = None,
                  altitude: float | None = None, f_free=None, elastic: bool = True) -> Trim:
    """The terminal-velocity fall at ``mach`` (its altitude found) or at ``altitude`` (above
    sea level; its speed found) — the module docstring. ``f_free``: the FREE-phase right-hand
    side for the elastic trim deflection (default: the numpy reference); ``elastic=False``
    leaves the structure undeformed (the rigid planar model's trim).

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The unpowered flight system (`case.Case.drop_system`).
    mach : float, optional
        Mach number of the fall; exactly one of ``mach`` and ``altitude``.
    altitude : float, optional
        Altitude [m above sea level].
    f_free : callable, optional
        ``f(t, y) -> ẏ`` in the FREE phase, for the elastic trim deflection (default: the
        numpy reference).
    elastic : bool
        Solve the elastic trim deflection (else q = 0).

    Returns
    -------
    Trim
        ``kind="terminal"``, γ = −π/2, nose down (x_B along −z of I), CG at the altitude.

    Raises
    ------
    ConfigError
        Neither or both of ``mach`` and ``altitude``, Mach ≤ 0, an altitude outside the
        atmosphere table, or no terminal fall there.
    """
    if (mach is None) == (altitude is None):
        raise ConfigError("trim: give the Mach number or the altitude of the terminal fall")
    from ..dynamics.equations import rhs

    f = f_free or (lambda t, y: rhs(sys, t, y, FREE))
    atm = sys.atmosphere
    if mach is not None:
        if not mach > 0:
            raise ConfigError(f"trim: Mach must be > 0, got {mach}")
        h = terminal_altitude(sys, mach)
        speed = mach * float(atm.speed_of_sound(h))
    else:
        h = float(altitude)
        lo, hi = atm.range
        if not lo <= h <= hi:
            raise ConfigError(f"trim: altitude {h:g} m outside [{lo:g}, {hi:g}] m")
        speed = terminal_speed(sys, h)
    lay = sys.layout
    y = _state(sys, np.array([0.0, 0.0, -1.0]), speed, h)
    if lay.n and elastic:
        q = quasi_static_q(sys, f, 0.0, y)[lay.q]
        y = _state(sys, np.array([0.0, 0.0, -1.0]), speed, h, q)
    a = float(atm.speed_of_sound(h))
    return Trim(kind="terminal", mach=speed / a, altitude=h, speed=speed,
                gamma=-np.pi / 2, y=y, density=float(atm.density(h)), speed_of_sound=a,
                drag=axial_force(sys, y), weight=_weight(sys, h),
                notes=("atmosphere frozen at the trim altitude",))


def steady_trim(sys: FlightSystem, *, mach: float, altitude: float, gamma: float,
                heading: float = 0.0, f_free=None, elastic: bool = True) -> Trim:
    """Steady flight at ``mach``, ``altitude`` [m above sea level] and flight-path angle
    ``gamma`` [rad from the horizontal, positive climbing] toward ``heading`` [rad from north],
    α = 0 (module docstring); ``elastic=False`` leaves the structure undeformed.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The unpowered flight system (`case.Case.drop_system`).
    mach : float
        Mach number.
    altitude : float
        Altitude [m above sea level] of the CG.
    gamma : float
        Flight-path angle [rad], in [−π/2, π/2].
    heading : float
        Heading [rad from north, toward east].
    f_free : callable, optional
        ``f(t, y) -> ẏ`` in the FREE phase, for the elastic trim deflection (default: the
        numpy reference).
    elastic : bool
        Solve the elastic trim deflection (else q = 0).

    Returns
    -------
    Trim
        ``kind="steady"``: the body axis along the velocity (α = 0), not an equilibrium.

    Raises
    ------
    ConfigError
        ``gamma`` outside ±90°.
    """
    from ..dynamics.equations import rhs

    if not -np.pi / 2 <= gamma <= np.pi / 2:
        raise ConfigError(f"trim: flight-path angle {np.degrees(gamma):g}° outside ±90°")
    f = f_free or (lambda t, y: rhs(sys, t, y, FREE))
    atm = sys.atmosphere
    a = float(atm.speed_of_sound(altitude))
    speed = mach * a
    x_axis = np.array([np.cos(gamma) * np.sin(heading), np.cos(gamma) * np.cos(heading),
                       np.sin(gamma)])
    y = _state(sys, x_axis, speed, altitude)
    lay = sys.layout
    q = quasi_static_q(sys, f, 0.0, y)[lay.q] if lay.n and elastic else np.zeros(lay.n)
    y = _state(sys, x_axis, speed, altitude, q)
    return Trim(kind="steady", mach=mach, altitude=altitude, speed=speed, gamma=gamma, y=y,
                density=float(atm.density(altitude)), speed_of_sound=a,
                drag=axial_force(sys, y), weight=_weight(sys, altitude),
                notes=("atmosphere frozen at the trim altitude",
                       "not an equilibrium: the deceleration by drag and gravity is held "
                       "frozen (quasi-steady)"))


__all__ = ["Trim", "axial_area", "axial_force", "mach_range", "steady_trim", "terminal_altitude",
           "terminal_mach", "terminal_speed", "terminal_trim"]
