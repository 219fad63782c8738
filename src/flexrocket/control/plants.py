"""The plants of a case (the CLI's ``linearize`` and `case.Case.plant`/`plants`): at a trim of
the stability analysis, at a powered steady trim, or frozen in time along the ascent."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..dynamics.equations import FREE
from ..errors import ConfigError
from .plant import Plant, build_plant, flight_point, held_system, powered_trim
from .signals import parse_inputs, parse_outputs

DEFAULT_OUTPUTS = ("gyro@cg", "accel@cg", "alpha", "beta")


def default_inputs(case, powered: bool) -> list[str] | dict:
    if case.spec.actuators:
        return case.spec.actuators
    return ["tvc"] if powered and case.spec.motor is not None else ["wind"]


def _signals(case, sys, inputs, outputs, powered: bool, labels):
    body = sys.mass.full
    n_fins = sum(1 for c in sys.vehicle.components.components if c.kind == "fin")
    nozzle = None if case.spec.motor is None else nozzle_node(case, body)
    cg_station = float(-body.c[0] / body.mass)
    ins = parse_inputs(default_inputs(case, powered) if inputs is None else inputs, body,
                       n_fins=n_fins, nozzle=nozzle, cg_station=cg_station,
                       where="inputs" if inputs is not None or not case.spec.actuators
                       else f"{case.path}: actuators")
    outs = parse_outputs((case.spec.sensors or list(DEFAULT_OUTPUTS)) if outputs is None
                         else outputs, body, n_fins=n_fins, nozzle=nozzle,
                         cg_station=cg_station, state_labels=labels,
                         where="outputs" if outputs is not None or not case.spec.sensors
                         else f"{case.path}: sensors")
    return ins, outs


def nozzle_node(case, body) -> int:
    """The body node nearest the motor's nozzle station: the TVC's node.

    Parameters
    ----------
    case : case.Case
        The case (its ``[motor]`` position).
    body : flexbody.body.FlexibleBody
        The reduced body.

    Returns
    -------
    int
        The node id.
    """
    rows = body.node_index(body.groups.get("body", body.node_ids))
    target = np.array([-case.spec.motor.position, 0.0, 0.0])
    return int(body.node_ids[rows[int(np.argmin(np.linalg.norm(body.coords[rows] - target,
                                                                axis=1)))]])


def _fin_tips(case, body, outputs):
    """The fin-tip rows (n_fin, n) when an output needs them (a rigid body: n = 0)."""
    if not case.vehicle.fins or not any(o.kind == "fin_tip" for o in outputs):
        return None
    n_fin = sum(fs.count for fs in case.vehicle.fins)
    if body.n_q == 0:
        return np.zeros((n_fin, 0))
    from ..vehicle import structural_probes

    return structural_probes(body, case.vehicle).fin_tip_deflection


def _labels(sys, point) -> tuple[str, ...]:
    from ..stability.linear import state_map

    return state_map(sys, point)[2]


def _plant(case, sys, point, inputs, outputs, powered, time=None) -> Plant:
    from ..dynamics.simulator import Simulator, SolverOptions

    ins, outs = _signals(case, sys, inputs, outputs, powered, _labels(sys, point))
    sim = Simulator(sys, SolverOptions())
    return build_plant(sys, point, ins, outs, kernel=sim if sim.compiled else None,
                       fin_tips=_fin_tips(case, sys.mass.full, outs), time=time)


def plant_at(case, *, mach: float, altitude: float | None = None, gamma: float | None = None,
             powered: bool = False, inputs=None, outputs=None, rigid: bool = False) -> Plant:
    """The plant at a trim: the terminal fall at ``mach`` (the stability analysis' trim), or
    steady flight at ``mach``, ``altitude`` and ``gamma`` [rad] — with ``powered``, the thrust
    balancing drag and weight along the path (at the loaded mass).

    Parameters
    ----------
    case : case.Case
        The case.
    mach : float
        Mach number of the trim.
    altitude : float, optional
        Altitude [m above sea level] of a steady flight (None: the terminal fall; required
        with ``powered``).
    gamma : float, optional
        Flight-path angle [rad] of the steady flight (default −π/2, the vertical fall; +π/2,
        the vertical climb, with ``powered``); needs ``altitude``.
    powered : bool
        A powered steady trim (`control.plant.powered_trim`) instead of the unpowered drop
        system's.
    inputs, outputs : sequence of str or dict, optional
        Signal specs (`control.signals`); default the case's ``[actuators]`` (else ``tvc``
        when powered, ``wind`` otherwise) and ``[sensors]`` (else `DEFAULT_OUTPUTS`).
    rigid : bool
        The rigid body (no elastic shapes).

    Returns
    -------
    control.plant.Plant
        The linear plant at the trim.
    """
    from ..dynamics.simulator import Simulator, SolverOptions
    from ..stability.trim import steady_trim, terminal_trim

    if powered:
        if altitude is None:
            raise ConfigError("linearize: --powered needs --altitude (steady powered flight)")
        sys = case.flight_system(rigid=rigid, rail=False)
        g = np.pi / 2 if gamma is None else gamma
        sys, point = powered_trim(sys, mach=mach, altitude=altitude, gamma=g)
        return _plant(case, sys, point, inputs, outputs, True)
    sys = case.drop_system(rigid=rigid)
    f = Simulator(sys, SolverOptions()).f(FREE)
    if altitude is not None:
        point = steady_trim(sys, mach=mach, altitude=altitude,
                            gamma=-np.pi / 2 if gamma is None else gamma, f_free=f)
    elif gamma is not None:
        raise ConfigError("linearize: --gamma needs --altitude (steady flight)")
    else:
        point = terminal_trim(sys, mach=mach, f_free=f)
    return _plant(case, sys, point, inputs, outputs, False)


def ascent_state(run, time: float) -> np.ndarray:
    """The state of an ascent ``run`` at ``time`` [s] (in free flight), integrated from the
    last sample before it.

    Parameters
    ----------
    run : dynamics.simulator.FlightRun
        The ascent's run.
    time : float
        The time [s] after lift-off (after the run's first sample, at most its last), in free
        flight.

    Returns
    -------
    ndarray
        A copy of the full flight state y (R, Q, v_B, ω_B, q, q̇, s) at ``time``.
    """
    from ..dynamics.simulator import Segment, Simulator

    T = run.times
    if not T[0] < time <= T[-1]:
        raise ConfigError(f"linearize: --time {time:g} s is outside the ascent (0 to "
                          f"{T[-1]:.3f} s)")
    k = int(np.searchsorted(T, time, side="right") - 1)
    if run.phases[k] != FREE or (k + 1 < T.size and run.phases[k + 1] != FREE):
        raise ConfigError(f"linearize: at t = {time:g} s the vehicle is not yet in free flight "
                          "(on the launcher or the rail): a plant needs free flight")
    if T[k] == time:
        return run.states[k].copy()
    sim = Simulator(run.system, run.options)
    seg = sim.run(run.states[k], float(T[k]), [Segment(FREE, (), t_end=float(time))])
    return seg.states[-1].copy()


def plants_along_ascent(case, times, *, inputs=None, outputs=None, rigid: bool = False,
                        flight=None) -> list[Plant]:
    """Frozen-time plants at ``times`` [s] of the case's ascent (flown once, or ``flight``).

    Parameters
    ----------
    case : case.Case
        The case.
    times : sequence of float
        Times [s] of the ascent, at least one, each in free flight.
    inputs, outputs : sequence of str or dict, optional
        Signal specs, as in `plant_at` (without the case's ``[actuators]``: ``tvc`` while
        the motor burns, else ``wind``).
    rigid : bool
        Fly the rigid body (only when no ``flight`` is given: a given flight keeps its own
        body).
    flight : results.flight.Flight, optional
        The ascent to freeze (default: the case's, flown here).

    Returns
    -------
    list of control.plant.Plant
        One per time, about the state there with the thrust, mass flow and propellant held
        (`control.plant.held_system`).
    """
    times = [float(t) for t in times]
    if not times:
        raise ConfigError("linearize: --time needs at least one time")
    flight = flight or case.fly(rigid=rigid)
    run = flight.run
    out = []
    for t in times:
        y = ascent_state(run, t)
        held = held_system(run.system, t)
        point = flight_point(held, y, time=t)
        plant = _plant(case, held, point, inputs, outputs, held.thrust is not None, time=t)
        out.append(replace(plant, notes=plant.notes + (
            "the wind's gusts are not linearized (the case's steady profile only)",)))
    return out


__all__ = ["DEFAULT_OUTPUTS", "ascent_state", "nozzle_node", "plant_at", "plants_along_ascent"]


def bending_antinode_station(body) -> float:
    """The station [m] of the first free-free bending shape's displacement antinode on the
    body (where its slope is zero): a gyro ahead of it and one behind see that mode with
    opposite phase."""
    rows = body.node_index(body.groups.get("body", body.node_ids))
    rows = rows[np.argsort(body.coords[rows, 0])]
    k = [i for i, lab in enumerate(body.shape_labels) if "bending" in lab]
    if not k:
        raise ConfigError("the reduced model has no bending shape: no antinode to place "
                          "sensors around")
    S = body.node_shapes[rows][:, :, k]
    j = int(np.argmax(np.abs(S[:, 2]).max(axis=0)))  # the one bending in the x–z plane
    slope = S[:, 4, j]
    x = body.coords[rows, 0]
    flips = np.nonzero(np.diff(np.sign(slope)))[0]
    if not flips.size:
        raise ConfigError("the first bending shape's slope does not change sign on the body")
    i = int(flips[np.argmin(np.abs(x[flips] - x.mean()))])
    xz = x[i] + slope[i] / (slope[i] - slope[i + 1]) * (x[i + 1] - x[i])
    return float(-xz)


def bode_study(case, *, mach: float, altitude: float, gamma: float = np.pi / 2,
               offset: float | None = None) -> dict:
    """The control engineer's first figure: TVC → pitch gyro and → normal accelerometer at
    two stations, ahead of and behind the first bending antinode (± ``offset`` [m], default
    a sixth of the body), for the flexible and the rigid vehicle at a powered steady trim.
    Returns {"flexible": Plant, "rigid": Plant, "stations": (fwd, aft), "antinode": station}."""
    body = case.body()
    x_anti = bending_antinode_station(body)
    length = float(np.ptp(body.coords[:, 0]))
    d = length / 6 if offset is None else float(offset)
    fwd, aft = max(x_anti - d, 0.0), min(x_anti + d, length)
    outs = {"gyro_fwd": f"gyro@station:{fwd:.4f}m", "gyro_aft": f"gyro@station:{aft:.4f}m",
            "accel_fwd": f"accel@station:{fwd:.4f}m", "accel_aft": f"accel@station:{aft:.4f}m"}
    plants = {label: plant_at(case, mach=mach, altitude=altitude, gamma=gamma, powered=True,
                              inputs=["tvc"], outputs=outs, rigid=rigid)
              for label, rigid in (("flexible", False), ("rigid", True))}
    return {**plants, "stations": (fwd, aft), "antinode": x_anti}
