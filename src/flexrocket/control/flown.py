"""A case's controlled flight: its controller found by name, its sensors and actuators, the
loop attached to the flight's simulator.

A controller is named by ``--controller`` or ``[control] controller``:

* ``pid`` — `control.controllers.PIDController` of the case's ``[[control.loop]]``;
* ``apogee`` — `control.controllers.ApogeeController` of ``[control.apogee]``, its drag
  C_D A/m that of the burnt-out vehicle over Mach (the components' axial force at zero α,
  power off) and the density and speed of sound the case's atmosphere;
* ``module:function`` or ``path/to/file.py:function`` (a relative path from the case's
  folder) — the function is called with the `case.Case` and returns a controller (``rate``,
  ``reset``, ``update``) or a control law ``f(t, readings) -> commands``, run at ``[control]
  rate``;
* or, in the API, a controller object itself.
"""

from __future__ import annotations

import importlib
import importlib.util
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .controllers import ApogeeController, CallableController, PIDController
from .plants import nozzle_node

BUILT_IN = ("pid", "apogee")
DEFAULT_RATE = 100.0  # [Hz] without a [control] table


def make_controller(case, controller):
    """The controller named ``controller`` for ``case`` (module docstring).

    Parameters
    ----------
    case : case.Case
        The case (its ``[control]`` table, vehicle and folder).
    controller : str or object
        A name, or a controller object (returned as is).

    Returns
    -------
    object
        A controller: ``rate`` [Hz], ``reset()``, ``update(t, readings) -> commands``.

    Raises
    ------
    ConfigError
        An unknown name, a built-in without its table, or a function that cannot be found
        or returns no controller.
    """
    if not isinstance(controller, str):
        _check_controller(controller, "the controller")
        return controller
    spec = case.spec.control
    rate = spec.rate if spec is not None else DEFAULT_RATE
    if controller == "pid":
        if spec is None or not spec.loops:
            raise ConfigError(f"{case.path}: the pid controller needs [[control.loop]] tables")
        return PIDController(spec.loops, rate, until=spec.until)
    if controller == "apogee":
        if spec is None or spec.apogee is None:
            raise ConfigError(f"{case.path}: the apogee controller needs a [control.apogee] "
                              "table")
        return _apogee(case, spec.apogee, rate)
    if ":" not in controller:
        raise ConfigError(f"--controller: expected {', '.join(BUILT_IN)} or module:function, "
                          f"got {controller!r}")
    fn = _function(controller, case.path.parent)
    made = fn(case)
    if hasattr(made, "update"):
        _check_controller(made, controller)
        return made
    if callable(made):
        return CallableController(made, rate)
    raise ConfigError(f"{controller}: returned {type(made).__name__}, expected a controller "
                      "(rate, reset, update) or a control law f(t, readings) -> commands")


def _check_controller(obj, where: str) -> None:
    for attr in ("rate", "reset", "update"):
        if not hasattr(obj, attr):
            raise ConfigError(f"{where}: a controller needs {attr!r} (rate [Hz], reset(), "
                              f"update(t, readings) -> commands)")


def _function(text: str, base: Path):
    """The function ``module:function`` or ``file.py:function`` (relative to ``base``)."""
    mod_name, _, fn_name = text.rpartition(":")
    if mod_name.endswith(".py"):
        path = Path(mod_name)
        path = path if path.is_absolute() else base / path
        if not path.is_file():
            raise ConfigError(f"--controller: no file {path}")
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    else:
        try:
            module = importlib.import_module(mod_name)
        except ImportError as exc:
            raise ConfigError(f"--controller: cannot import {mod_name!r}: {exc}") from None
    fn = getattr(module, fn_name, None)
    if not callable(fn):
        raise ConfigError(f"--controller: {mod_name} has no function {fn_name!r}")
    return fn


def _apogee(case, settings: dict, rate: float) -> ApogeeController:
    """The apogee controller with the burnt-out vehicle's drag and the brakes' (module
    docstring: the actuator its command names)."""
    fv = case.flight_vehicle(rigid=True)
    sys = case.flight_system(rigid=True)
    m_dry = float(sys.mass.mass(0.0))
    # C_D A over Mach: the components' axial force at α = 0, power off (the coast's)
    comps = [c for c in fv.components.components
             if c.table.has("ca") and np.ndim(c.table.coefficients["ca"]) == 1]
    mach = np.unique(np.concatenate([c.table.mach for c in comps]))
    cda = sum(np.interp(mach, c.table.mach, np.asarray(c.table.coefficients["ca"]))
              * c.table.reference_area for c in comps)
    atm = sys.atmosphere
    site = case.spec.launch.site_altitude
    after = settings["after"]
    if after is None:
        after = float(case.spec.motor.curve.burn_time) if case.spec.motor is not None else 0.0
    brakes = [a for a in case.spec.actuator_specs if a.name == settings["command"]
              or settings["command"].startswith(f"{a.name}_")]
    if not brakes or not brakes[0].signal.strip().startswith("airbrake"):
        raise ConfigError(f"{case.path}: control.apogee.command {settings['command']!r} is not "
                          "an air-brake actuator of [actuators]")
    brake = brakes[0].model.drag_coefficient * fv.components.reference_area / m_dry
    return ApogeeController(target=settings["target"], command=settings["command"],
                            drag_area_per_mass=lambda m: np.interp(m, mach, cda) / m_dry,
                            brake_area_per_mass=brake,
                            density=lambda h: atm.density(np.asarray(h) + site),
                            speed_of_sound=lambda h: atm.speed_of_sound(np.asarray(h) + site),
                            rate=rate,
                            height=settings["height"],
                            vertical_speed=settings["vertical_speed"], after=after)



def controlled_simulator(case, sys, options, controller, *, sensors=None, actuators=None,
                         seed: int | None = None, t0: float = 0.0, reference=None):
    """The simulator of ``sys`` flown under ``controller``, with its `ControlLoop` attached.

    Parameters
    ----------
    case : case.Case
        The case (its ``[sensors]``, ``[actuators]``, ``[control]`` and motor).
    sys : dynamics.equations.FlightSystem
        The flight system.
    options : dynamics.simulator.SolverOptions
        How to integrate (``max_time`` bounds the sample grid).
    controller : str or object
        As `make_controller`.
    sensors, actuators : sequence, optional
        `control.sensors.SensorSpec` and `control.actuators.ActuatorSpec` (default the
        case's).
    seed : int, optional
        The noise seed (default ``[control] seed``, else 0).
    t0 : float
        The flight's start [s].
    reference : stability.trim.Trim, optional
        The trim the ``state:LABEL`` sensors measure from (`control.closedloop.ControlLoop`).

    Returns
    -------
    sim : dynamics.simulator.Simulator
        With ``sampler`` the loop.
    loop : control.closedloop.ControlLoop
        Its record fills as the flight runs.
    """
    from ..dynamics.simulator import Simulator
    from .closedloop import ControlLoop, controlled_system

    ctrl = make_controller(case, controller)
    sensors = case.spec.sensor_specs if sensors is None else tuple(sensors)
    actuators = case.spec.actuator_specs if actuators is None else tuple(actuators)
    if not actuators:
        raise ConfigError(f"{case.path}: a controlled flight needs [actuators] to drive")
    body = sys.mass.full
    nozzle = None if case.spec.motor is None else nozzle_node(case, body)
    cg_station = float(-body.c[0] / body.mass)
    sys = controlled_system(sys, actuators, nozzle=nozzle, cg_station=cg_station)
    sim = Simulator(sys, options)
    spec = case.spec.control
    seed = (spec.seed if spec is not None else 0) if seed is None else int(seed)
    loop = ControlLoop(sim, sensors, actuators, ctrl, nozzle=nozzle, cg_station=cg_station,
                       t0=t0, t_end=t0 + options.max_time, seed=seed, reference=reference)
    sim.sampler = loop
    return sim, loop


__all__ = ["BUILT_IN", "controlled_simulator", "make_controller"]
