"""The classic control–structure interaction check: a TVC rate loop designed on the rigid
vehicle, flown on the flexible one.

A PI law on the pitch and yaw rate gyros (δ = k_p ω + k_i ∫ω: an attitude-hold PD) through a
servo-driven gimbal, at a powered vertical-climb trim. Rigid, the gyro reads ω wherever it
sits; flexible, it also reads the bending mode's slope rate there, and the gimbal's lateral
thrust drives that mode — a loop that can feed the bending back into itself. The study
compares, for the same gains:

* ``rigid`` — the rigid plant;
* ``flexible`` — the flexible plant with the gyro at ``station`` (where the first bending
  mode's slope is large: near an end of the body);
* ``notch`` — the same with a notch filter at the first bending frequency;
* ``moved`` — the gyro moved to ``moved_station`` (default the mode's slope node, where the
  gyro does not see it: `control.plants.bending_antinode_station`).

For each, the sampled-data closed loop's poles (`control.loop`), the least damped elastic one,
the loop gain over frequency (Bode, Nyquist), and — when asked — the nonlinear flight's
response to a small pitch-rate kick with the same controller (`control.closedloop`), its
elastic pole fitted by the matrix pencil (`stability.timedomain.matrix_pencil`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError
from .actuators import ActuatorModel, ActuatorSpec
from .controllers import PIDController, PIDLoop
from .loop import actuator_system, closed_loop_poles, loop_gain
from .sensors import SensorSpec

CONFIGS = ("rigid", "flexible", "notch", "moved")
ELASTIC_HZ = 5.0  # poles above this frequency count as elastic


@dataclass(frozen=True)
class CSIConfig:
    """One configuration's result: its ``name``, the gyro ``station`` [m], ``notch_hz``
    (None: none), the closed loop's ``poles`` [1/s], its least damped elastic pole
    ``elastic_pole`` (None for the rigid plant), the loop gain ``loop`` over the study's
    frequencies, and — when flown — the flight's samples (``time`` [s], ``gyro`` [rad/s]: the
    pitch-rate reading, ``elastic`` [rad/s]: its elastic part) and the fitted pole."""

    name: str
    station: float
    notch_hz: float | None
    poles: np.ndarray
    elastic_pole: complex | None
    loop: np.ndarray
    time: np.ndarray | None = None
    gyro: np.ndarray | None = None
    elastic: np.ndarray | None = None
    fitted_pole: complex | None = None

    @property
    def stable(self) -> bool:
        """Whether every closed-loop pole (beyond the free heading and roll) decays."""
        p = self.poles[np.abs(self.poles) > 1e-3]
        return bool(np.all(p.real < 0))


@dataclass(frozen=True)
class CSIStudy:
    """The study (module docstring): the trim's ``mach``, ``altitude`` [m] and held thrust
    ``thrust`` [N] (drag + weight: the loop gain scales with it), the law's gains, ``rate``
    [Hz], ``servo_hz``, the first bending frequency ``bending_hz`` of the flexible plant, the
    ``frequency_hz`` grid of the loop gains, the rigid loop's crossover and phase margin
    [deg], and the ``configs``."""

    mach: float
    altitude: float
    thrust: float
    kp: float
    ki: float
    rate: float
    servo_hz: float
    bending_hz: float
    frequency_hz: np.ndarray
    crossover_hz: float
    phase_margin_deg: float
    configs: dict = field(default_factory=dict)
    # the rigid (True) and flexible (False) plants and the servos' discrete system, for
    # further loops (`rate_loop`, `control.loop`)
    plants: dict = field(default_factory=dict, repr=False)
    actuators: object = field(default=None, repr=False)

    def summary(self) -> dict:
        """The study in numbers (JSON-ready).

        Returns
        -------
        dict
            The settings, ``bending_hz``, the rigid loop's ``crossover_hz`` and
            ``phase_margin_deg``, the trim's ``thrust_n``, and per configuration its
            ``station_m``, ``notch_hz``, ``stable``, the least damped elastic pole
            (``elastic_pole``: [real, imag] 1/s) and, when flown, the ``fitted_pole``.
        """
        def pair(p):
            return None if p is None else [float(p.real), float(p.imag)]

        return {"mach": self.mach, "altitude_m": self.altitude, "thrust_n": self.thrust,
                "kp": self.kp, "ki": self.ki,
                "rate_hz": self.rate, "servo_hz": self.servo_hz,
                "bending_hz": self.bending_hz, "crossover_hz": self.crossover_hz,
                "phase_margin_deg": self.phase_margin_deg,
                "configs": {k: {"station_m": c.station, "notch_hz": c.notch_hz,
                                "stable": c.stable, "elastic_pole": pair(c.elastic_pole),
                                "fitted_pole": pair(c.fitted_pole)}
                            for k, c in self.configs.items()}}


def rate_loop(sensor: str, kp: float, ki: float, rate: float,
              notch: float | None = None) -> PIDController:
    """The study's law: PI loops on ``sensor``'s y and z rates driving ``gimbal_pitch`` and
    ``gimbal_yaw``, with an optional notch [Hz].

    Parameters
    ----------
    sensor : str
        The gyro's name (its readings ``sensor_y``, ``sensor_z``).
    kp, ki : float
        The gains (`csi_study`).
    rate : float
        The controller's rate [Hz].
    notch : float, optional
        A notch's frequency [Hz] on both measurements.

    Returns
    -------
    control.controllers.PIDController
        The two loops.
    """
    return PIDController(tuple(PIDLoop(f"{sensor}_{ax}", f"gimbal_{cmd}", kp=kp, ki=ki,
                                       notch_hz=notch)
                               for ax, cmd in (("y", "pitch"), ("z", "yaw"))), rate)


def csi_study(case, *, mach: float = 0.4, altitude: float = 1000.0, kp: float = -2.0,
              ki: float = -10.0, rate: float = 400.0, servo_hz: float = 25.0,
              station: float | None = None, moved_station: float | None = None,
              fly: bool = True, duration: float = 1.0) -> CSIStudy:
    """The study of ``case`` (module docstring).

    Parameters
    ----------
    case : case.Case
        The case (with a motor: a powered trim).
    mach, altitude : float
        The vertical-climb trim's Mach number and altitude [m above sea level].
    kp, ki : float
        The rate loop's gains [rad per rad/s], [rad per rad] (δ = −(k_p e + k_i ∫e), e = −ω:
        negative gains oppose the rate with this package's gimbal signs).
    rate : float
        The controller's rate [Hz] (above twice the bending frequency, or the mode aliases).
    servo_hz : float
        The gimbal servo's natural frequency [Hz] (damping 0.7).
    station : float, optional
        The gyro's station [m] (default 87 % of the body, near the tail, where the bending
        slope is large).
    moved_station : float, optional
        The moved gyro's station (default the first bending mode's slope node).
    fly : bool
        Fly each configuration in the time domain too.
    duration : float
        The flights' length [s].

    Returns
    -------
    CSIStudy
        The four configurations.
    """
    from .plants import bending_antinode_station, plant_at

    body = case.body()
    length = float(case.vehicle.length)
    station = 0.87 * length if station is None else float(station)
    moved = bending_antinode_station(body) if moved_station is None else float(moved_station)
    outputs = {"gyro": f"gyro@station:{station:.4f}m", "moved": f"gyro@station:{moved:.4f}m"}
    kw = dict(mach=mach, altitude=altitude, gamma=np.pi / 2, powered=True,
              inputs={"gimbal": "tvc"}, outputs=outputs)
    plants = {True: plant_at(case, rigid=True, **kw), False: plant_at(case, rigid=False, **kw)}
    bend = [i for i, lab in enumerate(body.shape_labels) if "bending" in lab]
    if not bend:
        raise ConfigError(f"{case.path}: the reduced model has no bending shape")
    wn = np.sqrt(np.diag(body.Kq)[bend] / np.diag(body.Mq)[bend])
    bending_hz = float(wn.min() / (2 * np.pi))
    if not bending_hz < rate / 2:
        raise ConfigError(f"csi: the first bending frequency {bending_hz:.1f} Hz is above the "
                          f"controller's Nyquist frequency {rate / 2:g} Hz; raise the rate")
    servo = ActuatorModel(frequency=servo_hz, damping=0.7)
    act = actuator_system([servo, servo], ["tvc", "tvc"], 1.0 / rate)
    freq = np.linspace(0.1, 0.98 * rate / 2, 2000)
    study_configs = {"rigid": (True, "gyro", station, None),
                     "flexible": (False, "gyro", station, None),
                     "notch": (False, "gyro", station, bending_hz),
                     "moved": (False, "moved", moved, None)}
    out = {}
    for name, (rigid, sensor, st, notch) in study_configs.items():
        ctrl = rate_loop(sensor, kp, ki, rate, notch)
        poles = closed_loop_poles(plants[rigid], ctrl, act)
        el = poles[np.abs(poles.imag) > 2 * np.pi * ELASTIC_HZ]
        pole = None if rigid or not el.size else complex(el[np.argmax(el.real)])
        L = loop_gain(plants[rigid], ctrl, act, freq)[:, 0, 0]
        cfg = CSIConfig(name, st, notch, poles, pole, L)
        if fly:
            cfg = _flown(case, cfg, rigid, sensor, outputs[sensor], ctrl, servo, mach,
                         altitude, duration, rate)
        out[name] = cfg
    L = out["rigid"].loop
    k = int(np.argmin(np.abs(np.abs(L) - 1.0)))
    pt = plants[False].point
    return CSIStudy(mach=mach, altitude=altitude, thrust=float(pt.drag + pt.weight), kp=kp,
                    ki=ki, rate=rate, servo_hz=servo_hz,
                    bending_hz=bending_hz, frequency_hz=freq, crossover_hz=float(freq[k]),
                    phase_margin_deg=float(180.0 + np.degrees(np.angle(L[k]))),
                    configs=out, plants=plants, actuators=act)


def _flown(case, cfg: CSIConfig, rigid: bool, sensor: str, signal: str, ctrl, servo,
           mach: float, altitude: float, duration: float, rate: float) -> CSIConfig:
    """``cfg`` with the nonlinear flight's response (module docstring)."""
    from dataclasses import replace

    from ..dynamics.equations import FREE
    from ..dynamics.simulator import Segment, SolverOptions
    from ..stability.timedomain import frozen_atmosphere, matrix_pencil
    from .flown import controlled_simulator
    from .plant import powered_trim

    sys = case.flight_system(rigid=rigid, rail=False)
    sys, trim = powered_trim(sys, mach=mach, altitude=altitude, gamma=np.pi / 2)
    sys = frozen_atmosphere(sys, trim)
    opts = SolverOptions(rtol=1e-8, output_rate=rate, max_time=duration)
    sim, loop = controlled_simulator(case, sys, opts, ctrl,
                                     sensors=[SensorSpec(sensor, signal)],
                                     actuators=[ActuatorSpec("gimbal", "tvc", servo)])
    y0 = trim.y.copy()
    y0[sim.layout.omega.start + 1] += 0.01  # a pitch-rate kick [rad/s]
    sim.run(y0, 0.0, [Segment(FREE, (), t_end=duration)])
    a = loop.record.arrays()
    t, g, el = a["time"], a[f"reading_{sensor}_y"], a[f"elastic_{sensor}_y"]
    fitted = None
    if not rigid:
        keep = t > 0.1
        poles = matrix_pencil(t[keep], el[keep], order=6)
        poles = poles[np.abs(poles.imag) > 2 * np.pi * ELASTIC_HZ]
        if poles.size:
            target = cfg.elastic_pole
            fitted = complex(poles[np.argmin(np.abs(poles - target))] if target is not None
                             else poles[np.argmax(poles.real)])
    return replace(cfg, time=t, gyro=g, elastic=el, fitted_pole=fitted)


__all__ = ["CONFIGS", "CSIConfig", "CSIStudy", "csi_study", "rate_loop"]
