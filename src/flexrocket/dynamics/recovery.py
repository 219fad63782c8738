"""Recovery: the vehicle's descent on its parachutes and streamers, from the end of the ascent
to the ground.

The descent is the field's usual model (RocketPy's ``u_dot_parachute``, OpenRocket's recovery
phase): a **point mass** — the burnt-out vehicle, rigid, its attitude no longer followed —
under gravity (inverse-square, the flight's), its devices' drag and, only until the first
device opens (as OpenRocket's landing phase and RocketPy's parachute phase, which count the
devices alone), its own zero-α axial drag,

    m r̈ = −m g(z) ẑ − ½ ρ(z) |v − w| (v − w) (C_D S)(t),   (C_D S)(t) = Σ devices + body,

with v − w the velocity relative to the mean wind w(z) of the case (its gusts and turbulence
are not flown here). A device opens ``lag`` seconds after its trigger — apogee, an altitude
above the site on the way down, or a time after an event (lift-off, burnout, apogee, or
another device's opening) — and its C_D S grows linearly over ``inflation`` seconds; its
opening shock is the largest drag force it carries while it inflates (the canopy's, not
the riser's dynamic load factor, which depends on the canopy's elasticity and is not
modelled). Deployed devices stay open to the ground.

Positions are in the flight's inertial frame (x east, y north, z up, origin at the rail's
foot, z above the site); times continue the ascent's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from .. import schema
from ..errors import ConfigError

TRIGGERS = ("apogee", "altitude", "time", "predicate")
SAMPLING_RATE = 100.0  # Hz: how often a sampled trigger (a predicate, a noisy barometer) is read
EVENTS = ("liftoff", "burnout", "apogee")  # what a "time" trigger may follow, or a device name


_DEFAULT = schema.defaults("recovery")


@dataclass(frozen=True)
class RecoveryDevice:
    """A parachute or streamer: its drag area ``cd_s`` = C_D·S [m²], its ``trigger``
    (``apogee``, ``altitude`` — ``altitude`` [m above the site] crossed on the way down —,
    ``time`` — ``delay`` [s] after the event ``after`` —, or ``predicate``, a callable
    ``predicate(t, position, velocity) -> bool`` of the API), the ``lag`` [s] from trigger
    to opening, and its ``inflation`` time [s]. An altitude trigger with ``noise`` [Pa] reads
    a barometer of that standard deviation (white, seeded by ``seed``: σ_h = σ_p/(ρ g)); it
    and a predicate are sampled at `SAMPLING_RATE`, as a flight computer reads them."""

    # the defaults are the case file's [[recovery]] table's (`schema`, their one home)
    name: str
    cd_s: float
    trigger: str = _DEFAULT["trigger"]
    altitude: float = _DEFAULT["altitude"]
    after: str = _DEFAULT["after"]
    delay: float = _DEFAULT["delay"]
    lag: float = _DEFAULT["lag"]
    inflation: float = _DEFAULT["inflation"]
    kind: str = _DEFAULT["kind"]
    noise: float = _DEFAULT["noise"]  # Pa: the barometer's standard deviation (altitude trigger)
    seed: int = _DEFAULT["seed"]
    predicate: Callable | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        where = f"recovery {self.name!r}"
        if not (np.isfinite(self.cd_s) and self.cd_s > 0):
            raise ConfigError(f"{where}.cd_s: expected a drag area > 0 m², got {self.cd_s!r}")
        if self.trigger not in TRIGGERS:
            raise ConfigError(f"{where}.trigger: expected one of {', '.join(TRIGGERS)}, got "
                              f"{self.trigger!r}")
        for key in ("altitude", "delay", "lag", "inflation"):
            v = getattr(self, key)
            if not (np.isfinite(v) and v >= 0):
                raise ConfigError(f"{where}.{key}: expected a value >= 0, got {v!r}")
        if self.trigger == "altitude" and not self.altitude > 0:
            raise ConfigError(f"{where}.altitude: an altitude trigger needs an altitude > 0 m "
                              "above the site")
        if not (np.isfinite(self.noise) and self.noise >= 0):
            raise ConfigError(f"{where}.noise: expected a pressure noise >= 0 Pa, got "
                              f"{self.noise!r}")
        if self.trigger == "predicate" and not callable(self.predicate):
            raise ConfigError(f"{where}.predicate: a predicate trigger needs a callable "
                              "predicate(t, position, velocity) (the API's)")

    @property
    def sampled(self) -> bool:
        """Whether the trigger is read at `SAMPLING_RATE` (a predicate, a noisy barometer)
        rather than located exactly."""
        return self.trigger == "predicate" or (self.trigger == "altitude" and self.noise > 0)

    def drag_area(self, t: float, opened: float) -> float:
        """C_D·S [m²] at time ``t`` of a device that opened at ``opened`` (NaN: not yet).

        Parameters
        ----------
        t : float
            Time [s] (the flight's clock).
        opened : float
            Opening time [s]; NaN: not opened.

        Returns
        -------
        float
            0 before the opening, ``cd_s`` × (t − opened)/``inflation`` while it inflates,
            then ``cd_s`` [m²].
        """
        if not np.isfinite(opened) or t < opened:
            return 0.0
        if self.inflation <= 0 or t >= opened + self.inflation:
            return self.cd_s
        return self.cd_s * (t - opened) / self.inflation


@dataclass(frozen=True)
class Descent:
    """The descent: ``time`` (k,) [s], ``position`` and ``velocity`` (k, 3) in I [m, m/s],
    ``drag_area`` (k,) [m²], each device's ``opened`` time [s] (NaN: never) and
    ``opening_shock`` [N], and the landing (``landing`` point (x, y) [m], ``landing_speed``
    relative to the ground [m/s], ``landing_time`` [s]; NaN when it did not reach the ground
    within the time limit)."""

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    drag_area: np.ndarray
    devices: tuple[RecoveryDevice, ...]
    opened: dict = field(default_factory=dict)
    opening_shock: dict = field(default_factory=dict)
    landing: tuple[float, float] = (np.nan, np.nan)
    landing_speed: float = np.nan
    landing_time: float = np.nan

    def summary(self) -> dict:
        """The JSON-ready figures: landing point, range, speed and time, and per device its
        opening time and shock.

        Returns
        -------
        dict
            ``landing_xy_m`` [x east, y north], ``landing_range_m``, ``landing_speed_mps``,
            ``descent_rate_mps`` (−v_z at landing, NaN if it did not land),
            ``landing_time_s`` and ``recovery``: per device ``name``, ``opened_s`` and
            ``opening_shock_n`` (None where not finite).
        """
        x, y = self.landing
        return {
            "landing_xy_m": [float(x), float(y)],
            "landing_range_m": float(np.hypot(x, y)),
            "landing_speed_mps": float(self.landing_speed),
            "descent_rate_mps": float(-self.velocity[-1, 2]) if np.isfinite(self.landing_time)
            else float("nan"),
            "landing_time_s": float(self.landing_time),
            "recovery": [{"name": d.name, "opened_s": _num(self.opened[d.name]),
                          "opening_shock_n": _num(self.opening_shock[d.name])}
                         for d in self.devices],
        }


def _num(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def _first_sample(sampled, sol, t_start: float, t_stop: float, density, gravity,
                  site_altitude: float, rng) -> tuple[float, set] | None:
    """The first sampling instant in (t_start, t_stop] at which a sampled trigger fires, and
    which fire then; None if none does."""
    k0 = int(np.floor(t_start * SAMPLING_RATE)) + 1
    k1 = int(np.floor(t_stop * SAMPLING_RATE))
    if k1 < k0:
        return None
    times = np.arange(k0, k1 + 1) / SAMPLING_RATE
    states = sol.sol(times)  # (6, k): the segment's dense output at every sample, at once
    for tk, yk in zip(times, states.T, strict=True):
        tk = float(tk)
        fired = set()
        for d in sampled:
            if d.trigger == "predicate":
                if d.predicate(tk, yk[:3].copy(), yk[3:].copy()):
                    fired.add(d.name)
            else:  # a barometer: the altitude it reads, on the way down
                z = float(yk[2])
                sigma_h = d.noise / (density(z + site_altitude) * gravity(z + site_altitude))
                if yk[5] < 0 and z + sigma_h * rng.standard_normal() <= d.altitude:
                    fired.add(d.name)
        if fired:
            return tk, fired
    return None


def descend(t0: float, position: np.ndarray, velocity: np.ndarray, mass: float,
            devices: tuple[RecoveryDevice, ...], *, density: Callable, gravity: Callable,
            wind: Callable, body_cd_a: Callable | None = None, events: dict | None = None,
            site_altitude: float = 0.0, max_time: float = 3600.0,
            max_step: float = 10.0) -> Descent:
    """The descent from (``t0``, ``position``, ``velocity``) of a point of ``mass`` [kg] on
    ``devices`` (module docstring). ``density(z_asl)`` [kg/m³], ``gravity(z_asl)`` [m/s²],
    ``wind(height)`` (3,) [m/s] in I, ``body_cd_a(speed, z_asl)`` the vehicle's own C_D·A
    [m²] (default none); ``events`` the ascent's event times [s] (lift-off, burnout,
    apogee) for time triggers; ``max_time`` [s] after ``t0``.

    Parameters
    ----------
    t0 : float
        Start time [s] (the ascent's clock).
    position : ndarray
        Start position in I [m], (3,), z above the site.
    velocity : ndarray
        Start velocity in I [m/s], (3,).
    mass : float
        The vehicle's mass [kg], > 0.
    devices : tuple of RecoveryDevice
        The devices, names distinct.
    density : callable
        ``density(z_asl)`` [kg/m³] at altitude [m above sea level].
    gravity : callable
        ``gravity(z_asl)`` [m/s²].
    wind : callable
        ``wind(height)`` (3,) [m/s] in I at height above the site [m] (clipped at 0).
    body_cd_a : callable, optional
        ``body_cd_a(speed, z_asl)``: the vehicle's own C_D·A [m²] at the airspeed [m/s],
        until the first device opens; None: no body drag.
    events : dict, optional
        Event name → time [s] (``liftoff``, ``burnout``, ``apogee``) for apogee and time
        triggers.
    site_altitude : float
        The site's altitude [m above sea level].
    max_time : float
        Longest descent [s] after ``t0``.
    max_step : float
        Largest integrator step [s].

    Returns
    -------
    Descent
        The samples, the devices' opening times and shocks, and the landing (NaN when the
        ground was not reached within ``max_time``).

    Raises
    ------
    ConfigError
        For a mass ≤ 0, repeated device names, an unknown ``after`` event, or a failed
        integration.
    """
    # Read whole (over 120 lines): the descent's phases in flight order.
    if not mass > 0:
        raise ConfigError(f"recovery: the vehicle's mass must be > 0 kg, got {mass!r}")
    names = [d.name for d in devices]
    if len(set(names)) != len(names):
        raise ConfigError(f"recovery: device names must differ, got {names}")
    known = dict(events or {})
    opened = {d.name: np.nan for d in devices}
    triggered = {d.name: np.nan for d in devices}
    shock = {d.name: 0.0 for d in devices}

    def fire_time_triggers(now: float) -> None:
        for d in devices:
            if np.isfinite(triggered[d.name]):
                continue
            if d.trigger == "apogee" and "apogee" in known:
                triggered[d.name] = known["apogee"]
            elif d.trigger == "time":
                ref = opened.get(d.after, known.get(d.after, np.nan))
                if np.isfinite(ref):
                    triggered[d.name] = ref + d.delay
            if np.isfinite(triggered[d.name]):
                opened[d.name] = triggered[d.name] + d.lag

    for d in devices:
        if d.trigger == "time" and d.after not in EVENTS and d.after not in names:
            raise ConfigError(f"recovery {d.name!r}.after: expected one of "
                              f"{', '.join((*EVENTS, *names))}, got {d.after!r}")
    fire_time_triggers(t0)
    rng = np.random.default_rng([d.seed for d in devices] or [0])

    def area(t: float) -> float:
        return sum(d.drag_area(t, opened[d.name]) for d in devices)

    def rhs(t, y):
        z = y[2]
        rel = y[3:] - wind(max(z, 0.0))
        speed = float(np.sqrt(rel @ rel))
        cds = area(t)
        if body_cd_a is not None and not any(t >= o for o in opened.values()):
            cds += body_cd_a(speed, z + site_altitude)  # until the first device opens
        drag = -0.5 * density(z + site_altitude) * speed * cds * rel
        acc = drag / mass
        acc[2] -= gravity(z + site_altitude)
        return np.concatenate([y[3:], acc])

    t, y = float(t0), np.concatenate([np.asarray(position, float), np.asarray(velocity, float)])
    ts, ys = [t], [y.copy()]
    t_end = t0 + max_time
    landed = False
    while t < t_end and not landed:
        # the next change the integrator must not step over: an opening or inflation's end
        marks = [v for d in devices for v in (opened[d.name], opened[d.name] + d.inflation)
                 if np.isfinite(v) and v > t + 1e-12]
        stop = min([t_end, *marks])
        pending = [d for d in devices if d.trigger == "altitude" and not d.sampled
                   and not np.isfinite(triggered[d.name])]
        sampled = [d for d in devices if d.sampled and not np.isfinite(triggered[d.name])]
        if sampled:
            stop = min(stop, t + 1.0)  # a sampled trigger restarts the segment where it fired

        def ground(_t, yy):
            return yy[2]
        ground.terminal, ground.direction = True, -1
        crossings = []
        for d in pending:
            def cross(_t, yy, h=d.altitude):
                return yy[2] - h
            cross.terminal, cross.direction = True, -1
            crossings.append(cross)
        # LSODA: the drag of an open canopy makes the fall stiff (its time constant v_t/g is
        # under a second, against a descent of minutes), and LSODA switches to BDF there
        sol = solve_ivp(rhs, (t, stop), y, method="LSODA", rtol=1e-6, atol=1e-4,
                        max_step=max_step, events=[ground, *crossings],
                        dense_output=bool(sampled))
        if not sol.success:
            raise ConfigError(f"recovery: the descent integration failed ({sol.message})")
        if sampled:
            fired = _first_sample(sampled, sol, t, float(sol.t[-1]), density, gravity,
                                  site_altitude, rng)
            if fired is not None:
                t_fire, names_fired = fired
                keep = sol.t <= t_fire
                ts.extend(sol.t[1:][keep[1:]])
                ys.extend(sol.y.T[1:][keep[1:]])
                t, y = t_fire, sol.sol(t_fire).copy()
                ts.append(t)
                ys.append(y.copy())
                for d in sampled:
                    if d.name in names_fired:
                        triggered[d.name] = t_fire
                        opened[d.name] = t_fire + d.lag
                fire_time_triggers(t)
                continue
        ts.extend(sol.t[1:])
        ys.extend(sol.y.T[1:])
        t, y = float(sol.t[-1]), sol.y[:, -1].copy()
        if sol.status == 1:  # an event ended it
            if sol.t_events[0].size:
                landed = True
                t, y = float(sol.t_events[0][0]), sol.y_events[0][0].copy()
                ts[-1], ys[-1] = t, y
            for d, te in zip(pending, sol.t_events[1:], strict=True):
                if te.size and not np.isfinite(triggered[d.name]):
                    triggered[d.name] = float(te[0])
                    opened[d.name] = float(te[0]) + d.lag
        fire_time_triggers(t)
    time = np.asarray(ts)
    pos, vel = np.asarray(ys)[:, :3], np.asarray(ys)[:, 3:]
    cds = np.array([area(tt) for tt in time])
    for d in devices:  # the largest drag force while it inflates (and at full opening)
        o = opened[d.name]
        if not np.isfinite(o):
            shock[d.name] = np.nan
            continue
        sel = (time >= o) & (time <= o + d.inflation + 1e-9)
        if not sel.any():
            sel = np.abs(time - o) == np.abs(time - o).min()
        rel = vel[sel] - np.array([wind(max(z, 0.0)) for z in pos[sel, 2]])
        q = 0.5 * np.array([density(z + site_altitude) for z in pos[sel, 2]]) * \
            np.einsum("ij,ij->i", rel, rel)
        shock[d.name] = float(np.max(q * np.array([d.drag_area(tt, o)
                                                    for tt in time[sel]])))
    land = (float(pos[-1, 0]), float(pos[-1, 1])) if landed else (np.nan, np.nan)
    return Descent(time, pos, vel, cds, tuple(devices), opened, shock, land,
                   float(np.linalg.norm(vel[-1])) if landed else np.nan,
                   t if landed else np.nan)


__all__ = ["Descent", "RecoveryDevice", "descend"]
