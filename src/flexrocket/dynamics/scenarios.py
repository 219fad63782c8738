"""Flight scenarios: the initial state and the segment plan of an ascent, a drop test, or a
flight from a given state (DESIGN §8).

* **Ascent** — the nozzle exit at the rail's foot, the body axis along the rail (elevation from
  the horizontal, azimuth clockwise from north; B's y axis horizontal, fin 1 along it), the
  structure in its quasi-static equilibrium under gravity on the launcher. On the launcher
  until the thrust lifts it (if it does not at once), on the rail until the forward guide
  passes the rail's end (RocketPy's definition: a travel of rail length − (nozzle station −
  forward guide station)), then free flight to apogee, or on to the ground.
* **Drop test** (paper §4.2) — released at rest at altitude h₀, nose down (or pitched by a
  given angle from the vertical), falling toward terminal velocity for ``duration`` seconds or
  to the ground; the case's gusts disturb it (a side gust at a given time).
* **Custom** — any initial state and end time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..vecmath import matrix_to_quat
from .equations import FREE, HOLD, RAIL, FlightSystem, Rail
from .simulator import Segment


@dataclass(frozen=True)
class Launch:
    """A launch rail: ``rail_length`` [m], rail-guide stations (forward, aft) [m from the nose
    tip], ``elevation`` and ``azimuth`` [rad], ``site_altitude`` [m above sea level] (the
    defaults a case file leaves out: `schema`'s ``[launch]``)."""

    rail_length: float
    guides: tuple[float, float] | None  # None: the nozzle's station, both
    elevation: float
    azimuth: float
    site_altitude: float
    latitude: float | None  # deg: where the site is (maps, KML); the flight is flat
    longitude: float | None

    def __post_init__(self) -> None:
        if not self.rail_length > 0:
            raise ConfigError(f"launch.rail_length: must be > 0 m, got {self.rail_length}")
        if not 0 < self.elevation <= np.pi / 2:
            raise ConfigError("launch.elevation: must be in (0°, 90°], got "
                              f"{float(self.elevation) * 180.0 / np.pi:g}°")

    def direction(self) -> np.ndarray:
        """Unit vector up the rail in I (x east, y north, z up).

        Returns
        -------
        ndarray
            (cos el sin az, cos el cos az, sin el), (3,).
        """
        el, az = self.elevation, self.azimuth
        return np.array([np.cos(el) * np.sin(az), np.cos(el) * np.cos(az), np.sin(el)])

    def attitude(self) -> np.ndarray:
        """Quaternion (scalar first) of B on the rail: x along the rail, y horizontal.

        Returns
        -------
        ndarray
            Unit quaternion B → I, (4,), B's y axis (−cos az, sin az, 0) in I.
        """
        return attitude_from_axes(self.direction(), np.array([-np.cos(self.azimuth),
                                                              np.sin(self.azimuth), 0.0]))


def attitude_from_axes(x_axis: np.ndarray, y_hint: np.ndarray) -> np.ndarray:
    """Quaternion whose B x axis is ``x_axis`` (I) and whose y axis is ``y_hint`` made
    orthogonal to it.

    Parameters
    ----------
    x_axis : ndarray
        B's x axis (toward the nose) in I, (3,), any length > 0.
    y_hint : ndarray
        The wanted y axis in I, (3,); when (nearly) parallel to ``x_axis`` a y axis normal
        to it is chosen.

    Returns
    -------
    ndarray
        Unit quaternion B → I, scalar first, (4,).
    """
    x = np.asarray(x_axis, dtype=float)
    x = x / np.linalg.norm(x)
    y = np.asarray(y_hint, dtype=float) - x * (x @ y_hint)
    if np.linalg.norm(y) < 1e-9:
        y = np.cross(x, [1.0, 0.0, 0.0]) if abs(x[0]) < 0.9 else np.cross(x, [0.0, 1.0, 0.0])
    y = y / np.linalg.norm(y)
    C = np.column_stack([x, y, np.cross(x, y)])
    return matrix_to_quat(C)


def rail_for(launch: Launch, nozzle_station: float, forward_guide: float | None) -> Rail:
    """The `Rail` of ``launch`` for a vehicle whose nozzle exit starts at the rail's foot.

    Parameters
    ----------
    launch : Launch
        The launcher.
    nozzle_station : float
        Station of the nozzle exit [m from the nose tip].
    forward_guide : float, optional
        Station of the forward rail guide [m from the nose tip]; None: the nozzle's.

    Returns
    -------
    equations.Rail
        Direction and attitude of `Launch`, the travel rail length − (nozzle station −
        forward guide station) [m], and the B origin's start (the nose tip at
        direction × nozzle station [m] in I).

    Raises
    ------
    ConfigError
        When the travel is not > 0.
    """
    d = launch.direction()
    fwd = nozzle_station if forward_guide is None else forward_guide
    travel = launch.rail_length - (nozzle_station - fwd)
    if not travel > 0:
        raise ConfigError(
            f"launch: the rail ({launch.rail_length:g} m) is shorter than the distance from the "
            f"nozzle to the forward guide ({nozzle_station - fwd:g} m)")
    return Rail(direction=d, Q0=launch.attitude(), travel=float(travel),
                start=d * nozzle_station)


def quasi_static_q(sys: FlightSystem, f_phase, t: float, y: np.ndarray,
                   iterations: int = 4) -> np.ndarray:
    """Elastic coordinates with q̈ = 0 at q̇ = 0 (the structure's static equilibrium under the
    loads of that moment), by the fixed point q ← q + K_q⁻¹ M_q q̈(q).

    Parameters
    ----------
    sys : equations.FlightSystem
        The run's system.
    f_phase : callable
        ``f(t, y) -> ẏ`` of the phase (e.g. `Simulator.f` (HOLD)).
    t : float
        Time [s].
    y : ndarray
        The state (size,); its q is the start of the iteration.
    iterations : int
        Fixed-point iterations.

    Returns
    -------
    ndarray
        A copy of ``y`` with q replaced (``y`` itself without elastic coordinates).
    """
    lay = sys.layout
    body = sys.mass.full
    if lay.n == 0:
        return y
    y = y.copy()
    Kinv_M = np.linalg.solve(body.Kq, body.Mq)
    for _ in range(iterations):
        qdd = f_phase(t, y)[lay.qdot]
        y[lay.q] = y[lay.q] + Kinv_M @ qdd
    return y


def ascent(sys: FlightSystem, simulator, *, to_ground: bool = False) -> tuple[np.ndarray, list]:
    """(y0, plan) of an ascent from the rail (module docstring).

    Parameters
    ----------
    sys : equations.FlightSystem
        The run's system, with a ``rail``.
    simulator : simulator.Simulator
        Its simulator (for the right-hand sides of HOLD and RAIL).
    to_ground : bool
        Free flight to the ground instead of to apogee.

    Returns
    -------
    y0 : ndarray
        At rest on the rail, the structure in its quasi-static equilibrium on the launcher.
    plan : list of simulator.Segment
        HOLD to ``liftoff`` (only if the thrust does not lift it at once), RAIL to
        ``rail_exit``, FREE to ``apogee`` or ``ground``.

    Raises
    ------
    ConfigError
        Without a rail.
    """
    if sys.rail is None:
        raise ConfigError("an ascent needs a launch rail ([launch] in the case file)")
    lay = sys.layout
    y0 = lay.assemble(R=sys.rail.start, Q=sys.rail.Q0)
    y0 = quasi_static_q(sys, simulator.f(HOLD), 0.0, y0)
    a0 = float(simulator.f(RAIL)(0.0, y0)[lay.v][0])
    plan = [] if a0 > 0 else [Segment(HOLD, ("liftoff",))]
    plan += [Segment(RAIL, ("rail_exit",)), Segment(FREE, ("ground",) if to_ground else
                                                    ("apogee",))]
    return y0, plan


def drop(sys: FlightSystem, *, altitude: float, pitch: float = 0.0, heading: float = 0.0,
         duration: float = 60.0) -> tuple[np.ndarray, list]:
    """(y0, plan) of a drop test: at rest at ``altitude`` [m above the site], nose down, the
    axis pitched by ``pitch`` [rad] from the vertical toward ``heading`` [rad from north].

    Parameters
    ----------
    sys : equations.FlightSystem
        The run's system.
    altitude : float
        Height of the CG at release [m above the site], > 0.
    pitch : float
        Angle of the body axis from straight down [rad].
    heading : float
        Direction the nose is pitched toward [rad, clockwise from north].
    duration : float
        End time [s].

    Returns
    -------
    y0 : ndarray
        The release state, at rest, undeformed.
    plan : list of simulator.Segment
        One FREE segment to ``ground`` or ``duration``.

    Raises
    ------
    ConfigError
        For an altitude ≤ 0.
    """
    if not altitude > 0:
        raise ConfigError(f"drop.altitude: must be > 0 m above the site, got {altitude}")
    lay = sys.layout
    horiz = np.array([np.sin(heading), np.cos(heading), 0.0])
    x_axis = np.cos(pitch) * np.array([0.0, 0.0, -1.0]) + np.sin(pitch) * horiz
    Q0 = attitude_from_axes(x_axis, np.cross([0.0, 0.0, 1.0], horiz))
    cg = sys.mass.cg(1.0, np.zeros(lay.n))
    from ..vecmath import quat_to_matrix

    R0 = np.array([0.0, 0.0, altitude]) - quat_to_matrix(Q0) @ cg  # the CG at the altitude
    y0 = lay.assemble(R=R0, Q=Q0)
    return y0, [Segment(FREE, ("ground",), t_end=duration)]


def custom(sys: FlightSystem, y0: np.ndarray, *, duration: float,
           ground: bool = True) -> tuple[np.ndarray, list]:
    """(y0, plan) of a flight from a given state for ``duration`` seconds (free flight; ended
    at the ground when ``ground``); the force schedule is the system's ``loads``.

    Parameters
    ----------
    sys : equations.FlightSystem
        The run's system.
    y0 : ndarray
        The initial state (`equations.StateLayout`), (size,).
    duration : float
        End time [s], > 0.
    ground : bool
        End at the ground (the CG's height above the site falling through 0).

    Returns
    -------
    y0 : ndarray
        ``y0`` as float.
    plan : list of simulator.Segment
        One FREE segment.

    Raises
    ------
    ConfigError
        For a duration ≤ 0 or a state of the wrong size.
    """
    if not duration > 0:
        raise ConfigError(f"custom flight: duration must be > 0 s, got {duration}")
    y0 = np.asarray(y0, dtype=float)
    if y0.shape != (sys.layout.size,):
        raise ConfigError(f"custom flight: the state has {y0.size} entries, the layout "
                          f"{sys.layout.size} (R, Q, v, ω, q, q̇, s)")
    return y0, [Segment(FREE, ("ground",) if ground else (), t_end=duration)]


PEAK_MARGIN_S = 1.0
"""The airspeed's peak must lie this long before the end of the run [s] (`DropSettling`)."""
GUST_DECAY = 0.1
"""A gust's response has decayed when |α| at the end is below this share of its peak (-)."""
ALPHA_FLOOR_DEG = 0.01
"""… or below this angle [deg], whichever is larger (a tiny gust)."""


@dataclass(frozen=True)
class DropSettling:
    """How far a drop had come at its end.

    A fall is quasi-steady once its airspeed has peaked — there dV/dt = 0, drag equals the
    weight: the terminal velocity — at least `PEAK_MARGIN_S` before the end. After the peak
    the speed tracks the terminal speed of the thickening air with a lag of about the
    relaxation time τ = V_peak / (2 g) (the linearized quadratic-drag fall), so "quasi-
    steady" is judged by the peak, not by dV/dt = 0: falling at V through an atmosphere of
    scale height H the tracked fall decelerates at about V²/(2H), 0.5 g at 300 m/s.

    ``t_peak_s``, ``speed_peak_mps``: the airspeed's peak; ``relaxation_s`` τ;
    ``acceleration_g`` dV/dt / g over the run's last part (the last tenth, at least 1 s;
    positive: still speeding up); ``gust_end_s`` the time the gust's air path ended (None
    without a gust), ``alpha_peak_deg`` the largest |α| from the gust's start on,
    ``alpha_end_deg`` the largest over the last part."""

    t_end: float
    t_peak_s: float
    speed_peak_mps: float
    relaxation_s: float
    acceleration_g: float
    gust_end_s: float | None = None
    alpha_peak_deg: float | None = None
    alpha_end_deg: float | None = None

    @property
    def quasi_steady(self) -> bool:
        return self.t_peak_s + PEAK_MARGIN_S <= self.t_end

    @property
    def gust_decayed(self) -> bool | None:
        if self.gust_end_s is None:
            return None
        if self.t_end <= self.gust_end_s:
            return False
        return self.alpha_end_deg <= max(GUST_DECAY * self.alpha_peak_deg, ALPHA_FLOOR_DEG)

    @property
    def settled(self) -> bool:
        return self.quasi_steady and self.gust_decayed is not False

    def message(self) -> str:
        """What was not reached, or ``""``.

        Returns
        -------
        str
            The terminal speed not reached (or reached too late) and/or the gust's response
            not decayed, joined by ``"; "``; empty when `settled`.
        """
        out = []
        if not self.quasi_steady:
            out.append(f"the fall had not reached its terminal speed (still accelerating at "
                       f"{self.acceleration_g:.3g} g, {self.speed_peak_mps:.4g} m/s at the "
                       "end)" if self.acceleration_g > 0 else
                       f"the fall reached its terminal speed at {self.t_peak_s:.3g} s, less "
                       f"than {PEAK_MARGIN_S:g} s before the end")
        if self.gust_decayed is False:
            if self.t_end <= self.gust_end_s:
                out.append(f"the gust ends at {self.gust_end_s:.3g} s, after the run")
            else:
                out.append(f"the gust's response had not decayed (|α| {self.alpha_end_deg:.3g}° "
                           f"at the end, peak {self.alpha_peak_deg:.3g}°)")
        return "; ".join(out)

    def as_dict(self) -> dict:
        """The figures, JSON-ready.

        Returns
        -------
        dict
            ``settled``, ``quasi_steady``, ``gust_decayed`` and the fields (``t_peak_s``,
            ``speed_peak_mps``, ``relaxation_s``, ``acceleration_g``, ``gust_end_s``,
            ``alpha_peak_deg``, ``alpha_end_deg``), and the `message`.
        """
        return {"settled": self.settled, "quasi_steady": self.quasi_steady,
                "t_peak_s": self.t_peak_s, "speed_peak_mps": self.speed_peak_mps,
                "relaxation_s": self.relaxation_s, "acceleration_g": self.acceleration_g,
                "gust_decayed": self.gust_decayed, "gust_end_s": self.gust_end_s,
                "alpha_peak_deg": self.alpha_peak_deg, "alpha_end_deg": self.alpha_end_deg,
                "message": self.message()}


def drop_settling(time: np.ndarray, speed: np.ndarray, alpha_deg: np.ndarray, *,
                  gust_start: float | None = None, gust_length: float | None = None,
                  g: float = 9.80665) -> DropSettling:
    """`DropSettling` of a drop's time histories (time [s], airspeed [m/s], total angle of
    attack [deg]) with its gust met at ``gust_start`` [s] over ``gust_length`` [m] of air
    path (it ends after gust_length / airspeed).

    Parameters
    ----------
    time : ndarray
        Sample times [s], (k,), increasing.
    speed : ndarray
        Airspeed [m/s], (k,).
    alpha_deg : ndarray
        Total angle of attack [deg], (k,) (its magnitude is used).
    gust_start : float, optional
        Time the gust was met [s]; None: no gust.
    gust_length : float, optional
        The gust's length of air path [m]; None: no gust.
    g : float
        Gravitational acceleration [m/s²] for τ and ``acceleration_g``.

    Returns
    -------
    DropSettling
        The peak, τ = V_peak/(2g), dV/dt/g over the last tenth (at least 1 s), and with a
        gust its end time and |α| peaks.
    """
    t = np.asarray(time, dtype=float)
    v = np.asarray(speed, dtype=float)
    a = np.abs(np.asarray(alpha_deg, dtype=float))
    window = max(1.0, 0.1 * (t[-1] - t[0]))
    last = t >= t[-1] - window
    i0 = int(np.argmax(last))
    dt = t[-1] - t[i0]
    accel = (v[-1] - v[i0]) / dt / g if dt > 0 else np.inf
    k = int(np.argmax(v))  # at the last sample: not peaked yet (quasi_steady is False)
    peak = (float(t[k]), float(v[k]), float(v[k] / (2.0 * g)))
    if gust_start is None or gust_length is None:
        return DropSettling(float(t[-1]), *peak, float(accel))
    j = int(np.clip(np.searchsorted(t, gust_start), 0, t.size - 1))
    gust_end = float(gust_start + gust_length / max(v[j], 1e-9))
    after = t >= gust_start
    alpha_peak = float(a[after].max()) if after.any() else 0.0
    return DropSettling(float(t[-1]), *peak, float(accel), gust_end, alpha_peak,
                        float(a[last].max()))


__all__ = ["DropSettling", "Launch", "ascent", "custom", "attitude_from_axes", "drop",
           "drop_settling", "quasi_static_q", "rail_for"]
