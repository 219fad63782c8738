"""Which motor an OpenRocket design flies and which stored simulation goes with it.

A design holds several motor configurations (``<motorconfiguration configid=… default=…>``);
each motor mount names its motor per configuration, and each stored simulation says which
configuration it flew (``<conditions><configid>``). `select_flight` takes the configuration
asked for (by id or name), else the design's default, and finds the motor mounted in it and the
stored simulation of that configuration — so the thrust, the motor's masses and the drag
all come from one consistent flight.
"""

from __future__ import annotations

from dataclasses import dataclass

from .reader import MotorChoice, MotorConfiguration, OrkDesign, OrkError, StoredSimulation


@dataclass(frozen=True)
class FlightSelection:
    """The configuration (None for a design without any), its motor and its stored simulation
    (None when the design stores none for it)."""

    configuration: MotorConfiguration | None
    motor: MotorChoice
    simulation: StoredSimulation | None

    @property
    def label(self) -> str:
        c = self.configuration
        if c is None:
            return "the design's only motor"
        return f"configuration {c.name!r}" if c.name else f"configuration {c.config_id}"


def _configuration(design: OrkDesign, config: str | None) -> MotorConfiguration | None:
    confs = design.configurations
    if config is not None:
        hit = [c for c in confs if config in (c.config_id, c.name)]
        if not hit:
            listed = ", ".join(f"{c.name or '(unnamed)'} [{c.config_id}]" for c in confs)
            raise OrkError(f"{design.path}: no motor configuration {config!r} (the design has: "
                           f"{listed or 'none'})")
        return hit[0]
    default = [c for c in confs if c.default]
    if default:
        return default[0]
    with_motor = {m.config_id for m in design.motors}
    return next((c for c in confs if c.config_id in with_motor), confs[0] if confs else None)


def select_flight(design: OrkDesign, *, config: str | None = None,
                  simulation: int | None = None) -> FlightSelection:
    """The motor and stored simulation of ``config`` (an id or a name; default: the design's
    default configuration). ``simulation`` (an index into the stored simulations) overrides
    the choice of simulation, and then its configuration is the one flown.

    Parameters
    ----------
    design : reader.OrkDesign
        The design.
    config : str, optional
        A motor configuration's id or name; None: the simulation's (with ``simulation``),
        else the default one, else the first with a motor.
    simulation : int, optional
        An index into ``design.simulations``; None picks a stored simulation with flight
        data of the configuration (or naming none), an up-to-date one first.

    Returns
    -------
    FlightSelection
        The configuration (or None), its one motor and its stored simulation (or None).

    Raises
    ------
    OrkError
        No motor, an unknown configuration or simulation index, a configuration without a
        motor or with several (or a cluster), or a chosen simulation never run.
    """
    if not design.motors:
        raise OrkError(f"{design.path}: no motor in the design's motor mount")
    sims = design.simulations
    if simulation is not None:
        if not 0 <= simulation < len(sims):
            raise OrkError(f"{design.path}: no stored simulation {simulation} (it holds "
                           f"{len(sims)})")
        if config is None and sims[simulation].config_id:
            config = sims[simulation].config_id
    conf = _configuration(design, config)
    ids = {m.config_id for m in design.motors}
    if conf is None or ids == {""}:
        motors = list(design.motors)
    else:
        motors = [m for m in design.motors if m.config_id == conf.config_id]
    if not motors:
        raise OrkError(f"{design.path}: {conf.name or conf.config_id} has no motor in any "
                       "mount; choose another with --config")
    if len(motors) > 1:
        mounts = "; ".join(f"{m.designation} in {m.mount}" for m in motors)
        raise OrkError(f"{design.path}: {len(motors)} motors fire together ({mounts}); "
                       "flexrocket flies one motor on the axis")
    motor = motors[0]
    if motor.cluster not in ("single", ""):
        raise OrkError(f"{design.path}: the motor mount {motor.mount} is a {motor.cluster!r} "
                       "cluster; flexrocket flies one motor on the axis")
    if simulation is not None:
        sim = sims[simulation]
        if not sim.has_data:
            raise OrkError(f"{design.path}: stored simulation {simulation} ({sim.name!r}) was "
                           "never run: it holds no flight data")
    else:
        same = [s for s in sims if s.has_data
                and (conf is None or not s.config_id or s.config_id == conf.config_id)]
        # an up-to-date one first (OpenRocket marks "outdated" a run the design changed since)
        same.sort(key=lambda s: s.status != "uptodate")
        sim = same[0] if same else None
    return FlightSelection(conf, motor, sim)


__all__ = ["FlightSelection", "select_flight"]
