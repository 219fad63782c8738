"""The case file's control tables: ``[sensors]``, ``[actuators]`` and ``[control]``.

``[sensors]`` and ``[actuators]`` map names to signal specs (`control.signals`'s grammar):
``nose_gyro = "gyro@station:0.3m"``, or a table ``[sensors.nose_gyro]`` with ``signal`` and a
noise model (`control.sensors.SensorModel`); ``[actuators.gimbal]`` with ``signal`` and a
servo (`control.actuators.ActuatorModel`). They are `flexrocket linearize`'s default outputs
and inputs, and what a controlled flight reads and drives. ``[control]`` names the
controller flown with the ascent and its rate; ``[[control.loop]]`` are the built-in PID's
loops and ``[control.apogee]`` the air-brake apogee controller's settings. The keys, kinds
and defaults are the schema's (`schema`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import schema
from ..configtable import ConfigTable, show
from ..control.actuators import ActuatorModel, ActuatorSpec
from ..control.controllers import PIDLoop
from ..control.sensors import SensorModel, SensorSpec
from ..control.signals import INPUT_KINDS, OUTPUT_KINDS, check_spec
from ..errors import ConfigError

SENSOR_KEYS = schema.keys("sensors.NAME")
ACTUATOR_KEYS = schema.keys("actuators.NAME")
CONTROL_KEYS = schema.keys("control")
LOOP_KEYS = schema.keys("control.loop")
APOGEE_KEYS = schema.keys("control.apogee")
CONTROL_TABLES = ("loop", "apogee")


@dataclass(frozen=True)
class ControlSpec:
    """The ``[control]`` table: the ``controller`` (``pid``, ``apogee``, a
    ``module:function`` or ``file.py:function``; None: none), its ``rate`` [Hz], the noise
    ``seed``, the PID ``loops`` and their end ``until`` [s], and the ``apogee`` settings (a
    dict of `control.controllers.ApogeeController` arguments without the vehicle's drag and
    density, or None)."""

    controller: str | None
    rate: float
    seed: int
    loops: tuple[PIDLoop, ...] = ()
    apogee: dict | None = None
    until: float = np.inf


def _entries(value, table: str):
    if not isinstance(value, dict):
        raise ConfigError(f"{table}: expected a table of name = \"spec\" (or [{table}.NAME] "
                          f"tables), got {show(value)}")
    for name, entry in value.items():
        where = f"{table}.{name}"
        if isinstance(entry, dict):
            t = ConfigTable(entry, where, schema.keys(f"{table}.NAME"))
            yield str(name), t, t.string("signal"), f"{where}.signal"
        else:  # name = "spec": the spec alone (check_spec names a non-string)
            yield str(name), ConfigTable({}, where, ()), entry, where


def parse_sensors(value) -> tuple[SensorSpec, ...]:
    """The ``[sensors]`` table (module docstring), each spec checked.

    Parameters
    ----------
    value : object
        The parsed ``[sensors]`` table.

    Returns
    -------
    tuple of control.sensors.SensorSpec
        One per sensor, in the file's order (an ideal model where none is given).

    Raises
    ------
    ConfigError
        Not a table, a spec of an unknown kind or badly formed, or a bad model key.
    """
    out = []
    for name, t, spec, where in _entries(value, "sensors"):
        d = schema.defaults("sensors.NAME")
        signal = check_spec(spec, where, OUTPUT_KINDS)
        where = f"sensors.{name}"
        rng = t.number("range", default=None, minimum=0.0, exclusive=True)
        model = SensorModel(
            rate=t.quantity("rate", "frequency", default=d.get("rate")),
            noise_density=t.number("noise_density", default=d["noise_density"], minimum=0.0),
            bias=t.number("bias", default=d["bias"]),
            bias_instability=t.number("bias_instability", default=d["bias_instability"],
                                      minimum=0.0),
            scale_factor=t.number("scale_factor", default=d["scale_factor"]),
            quantization=t.number("quantization", default=d["quantization"], minimum=0.0),
            range=np.inf if rng is None else rng)
        _positive_rate(model.rate, f"{where}.rate")
        out.append(SensorSpec(name, signal, model))
    return tuple(out)


def parse_actuators(value) -> tuple[ActuatorSpec, ...]:
    """The ``[actuators]`` table (module docstring), each spec checked.

    Parameters
    ----------
    value : object
        The parsed ``[actuators]`` table.

    Returns
    -------
    tuple of control.actuators.ActuatorSpec
        One per actuator, in the file's order (an ideal servo where none is given).

    Raises
    ------
    ConfigError
        Not a table, a spec of an unknown kind or badly formed, or a bad servo key.
    """
    out = []
    for name, t, spec, where in _entries(value, "actuators"):
        d = schema.defaults("actuators.NAME")
        signal = check_spec(spec, where, INPUT_KINDS)
        where = f"actuators.{name}"
        angular = signal.strip().split("@")[0].split(":")[0] in ("tvc", "fin", "fins")
        limit = t.quantity("limit", "angle", default=None) if angular else \
            t.number("limit", default=None)
        rate_limit = t.quantity("rate_limit", "angular_rate", default=None) if angular else \
            t.number("rate_limit", default=None)
        for key, v in (("limit", limit), ("rate_limit", rate_limit)):
            if v is not None and not v > 0:
                raise ConfigError(f"{where}.{key}: must be > 0, got {v!r}")
        frequency = t.quantity("frequency", "frequency", default=None)
        rate = t.quantity("rate", "frequency", default=None)
        _positive_rate(frequency, f"{where}.frequency")
        _positive_rate(rate, f"{where}.rate")
        model = ActuatorModel(
            frequency=frequency, damping=t.number("damping", default=d["damping"], minimum=0.0,
                                                  exclusive=True),
            limit=np.inf if limit is None else limit,
            rate_limit=np.inf if rate_limit is None else rate_limit, rate=rate,
            drag_coefficient=t.number("drag_coefficient", default=d["drag_coefficient"],
                                      minimum=0.0))
        out.append(ActuatorSpec(name, signal, model))
    return tuple(out)


def parse_control(value) -> ControlSpec:
    """The ``[control]`` table with its ``[[control.loop]]`` and ``[control.apogee]``.

    Parameters
    ----------
    value : object
        The parsed ``[control]`` table.

    Returns
    -------
    ControlSpec
        The controller's name, rate [Hz], seed, loops and apogee settings.

    Raises
    ------
    ConfigError
        A bad key or value; ``pid`` without loops, ``apogee`` without ``[control.apogee]``.
    """
    t = ConfigTable(value, "control", CONTROL_KEYS + CONTROL_TABLES)
    d = schema.defaults("control")
    rate = t.quantity("rate", "frequency", default=d["rate"])
    _positive_rate(rate, "control.rate")
    controller = t.string("controller", default=None)
    loops = tuple(_loop(lt) for lt in t.tables("loop", LOOP_KEYS))
    apogee = None
    if t.has("apogee"):
        at = ConfigTable(t.table("apogee"), "control.apogee", APOGEE_KEYS)
        da = schema.defaults("control.apogee")
        apogee = {"target": at.quantity("target", "length"),
                  "command": at.string("command"),
                  "after": at.quantity("after", "time", default=None),
                  "height": at.string("height", default=da["height"]),
                  "vertical_speed": at.string("vertical_speed", default=da["vertical_speed"])}
        if not apogee["target"] > 0:
            raise ConfigError(f"control.apogee.target: must be > 0 m, got {apogee['target']}")
    if controller == "pid" and not loops:
        raise ConfigError("control: controller = \"pid\" needs [[control.loop]] tables")
    if controller == "apogee" and apogee is None:
        raise ConfigError("control: controller = \"apogee\" needs a [control.apogee] table")
    if controller is not None and controller not in ("pid", "apogee", "none") \
            and ":" not in controller:
        raise ConfigError(f"control.controller: expected pid, apogee, none or "
                          f"module:function, got {controller!r}")
    until = t.quantity("until", "time", default=None)
    return ControlSpec(controller=None if controller == "none" else controller, rate=rate,
                       seed=t.integer("seed", 0, default=d["seed"]), loops=loops,
                       apogee=apogee, until=np.inf if until is None else until)


def _loop(t: ConfigTable) -> PIDLoop:
    d = schema.defaults("control.loop")
    limit = t.quantity("limit", "angle", default=None)
    if limit is not None and not limit > 0:
        raise ConfigError(f"{t.path}.limit: must be > 0, got {limit!r}")
    freqs = {}
    for key in ("notch", "lowpass", "derivative_filter"):
        freqs[key] = t.quantity(key, "frequency", default=None)
        _positive_rate(freqs[key], f"{t.path}.{key}")
    return PIDLoop(measurement=t.string("measurement"), command=t.string("command"),
                   kp=t.number("kp", default=d["kp"]), ki=t.number("ki", default=d["ki"]),
                   kd=t.number("kd", default=d["kd"]),
                   setpoint=t.number("setpoint", default=d["setpoint"]),
                   notch_hz=freqs["notch"],
                   notch_width=t.number("notch_width", default=d["notch_width"], minimum=0.0,
                                        exclusive=True),
                   notch_depth=t.number("notch_depth", default=d["notch_depth"], minimum=0.0),
                   lowpass_hz=freqs["lowpass"], derivative_hz=freqs["derivative_filter"],
                   limit=np.inf if limit is None else limit,
                   offset=t.quantity("offset", "angle", default=d["offset"]))


def _positive_rate(value, where: str) -> None:
    if value is not None and not (np.isfinite(value) and value > 0):
        raise ConfigError(f"{where}: must be a frequency > 0, got {value!r}")


__all__ = ["ACTUATOR_KEYS", "APOGEE_KEYS", "CONTROL_KEYS", "ControlSpec", "LOOP_KEYS",
           "SENSOR_KEYS", "parse_actuators", "parse_control", "parse_sensors"]
