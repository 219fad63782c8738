"""A controller flying the flexible vehicle: sensors sampled, commands computed, actuators
driven, at discrete times inside the nonlinear flight.

`ControlLoop` is the flight's `dynamics.simulator.Sampler`: its sample times are breakpoints
of the integrator's steps, and at each one, in this order,

1. each sensor due samples its ideal reading at the state there (`control.readout`: the
   structure's elastic motion at its node included) and corrupts it (`control.sensors`);
2. the controller, when due, turns the latest readings into commands (`control.controllers`);
3. each actuator due latches its command and gives the mean position of its servo over the
   coming interval (`control.actuators`), which is applied to the vehicle and held until the
   next sample (a zero-order hold): the thrust line turned by the gimbal angles, the fins'
   panels turned about their span, the air brakes' ΔC_D added to the body's axial force, a
   load at a node. On the compiled path the packed kernel arrays are changed in place (this
   run's own copies); on the numpy path the system is rebuilt (`control.plant.with_inputs`,
   the reference the plants use).

Computation takes no time: commands act from the sample that produced them. The record
(`ControlRecord`) keeps every sample's readings, commands and actuator positions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..dynamics.equations import LoadSchedule
from ..dynamics.simulator import Sampler, Simulator
from ..errors import ConfigError
from ..vecmath import quat_log, quat_multiply, quat_to_matrix
from .actuators import ActuatorChannel, channel_bounds
from .plant import brake_component, with_inputs
from .readout import READING_SIZE, structure_reading
from .sensors import SensorChannels
from .signals import Signal, parse_inputs, parse_outputs

TIME_TOL = 1e-9  # [s] a sample is due within this of its time
CA_COLUMN = 1  # C_A's column in the aerodynamic kernel's packed table (`aero.kernels.pack`)
# the output kinds a sensor flown in time may read
FLOWN_OUTPUTS = ("gyro", "accel", "baro", "gnss", "alpha", "beta", "state")
# the input kinds an actuator may drive
FLOWN_INPUTS = ("tvc", "fin", "fins", "airbrake", "force", "moment")


@dataclass
class ControlRecord:
    """Every sample of a controlled flight: ``times`` [s] and, by name, the ``readings``,
    ``commands`` and actuator ``positions`` (NaN before a signal's first sample), with their
    ``units``."""

    times: list = field(default_factory=list)
    readings: dict = field(default_factory=dict)
    commands: dict = field(default_factory=dict)
    positions: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)
    saturated: dict = field(default_factory=dict)

    rate: float = 0.0
    elastic: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """The record in a few numbers (the flight summary's ``control``).

        Returns
        -------
        dict
            ``rate_hz``, ``samples``; per actuator channel its largest |command| and
            |position| (``max_command``, ``max_position``) and the share of samples at a limit
            (``saturated_fraction``); per gyro channel the RMS of its elastic part
            (``elastic_rms``, rad/s).
        """
        def peak(values):
            v = np.asarray(values, dtype=float)
            return float(np.nanmax(np.abs(v))) if v.size and np.any(np.isfinite(v)) else 0.0

        return {"rate_hz": float(self.rate), "samples": len(self.times),
                "max_command": {k: peak(v) for k, v in self.commands.items()},
                "max_position": {k: peak(v) for k, v in self.positions.items()},
                "saturated_fraction": {k: float(np.mean(v)) if v else 0.0
                                       for k, v in self.saturated.items()},
                "elastic_rms": {k: float(np.sqrt(np.nanmean(np.square(v)))) if v else 0.0
                                for k, v in self.elastic.items()}}

    def arrays(self) -> dict[str, np.ndarray]:
        """The record as arrays over ``times``.

        Returns
        -------
        dict of str to ndarray
            ``time`` and one array per ``reading_NAME``, ``command_NAME``,
            ``actuator_NAME`` (the applied position), ``saturated_NAME`` (1 where the
            actuator met a limit) and, for gyros, ``elastic_NAME``: the elastic part of the
            ideal reading (the reading less the rigid body's ω).
        """
        out = {"time": np.asarray(self.times, dtype=float)}
        for prefix, table in (("reading", self.readings), ("command", self.commands),
                              ("actuator", self.positions), ("saturated", self.saturated),
                              ("elastic", self.elastic)):
            for name, values in table.items():
                out[f"{prefix}_{name}"] = np.asarray(values, dtype=float)
        return out


class _Clock:
    """The sample grid t0 + k/rate of one component: `due` at its next time (none after the
    loop's end, `stop`)."""

    def __init__(self, rate: float, t0: float) -> None:
        self.period = 1.0 / rate
        self.t0 = t0
        self.k = 0
        self.stop = np.inf

    @property
    def next(self) -> float:
        return self.t0 + self.k * self.period

    def due(self, t: float) -> bool:
        if self.next <= min(t, self.stop) + TIME_TOL:
            self.k = max(self.k + 1, int(math.floor((t + TIME_TOL - self.t0) / self.period)) + 1)
            return True
        return False

    def times(self, t_end: float) -> np.ndarray:
        n = int(math.floor((t_end - self.t0) / self.period + 1e-9)) + 1
        return self.t0 + np.arange(n) * self.period


class ControlLoop(Sampler):
    """The sampler of a controlled flight (module docstring).

    Parameters
    ----------
    sim : dynamics.simulator.Simulator
        The flight's simulator, built on `controlled_system`'s system (its packed data are
        replaced by this run's own copies of what the actuators change).
    sensors : sequence of SensorSpec
        The sensors.
    actuators : sequence of ActuatorSpec
        The actuators.
    controller : object
        ``rate`` [Hz], ``reset()``, ``update(t, readings) -> commands``
        (`control.controllers`).
    nozzle : int or None
        The nozzle key node's id (for ``tvc`` and ``@nozzle``).
    cg_station : float
        The CG's station [m aft of the nose tip] (for ``@cg``).
    t0, t_end : float
        The run's start and last possible time [s] (the samples end there, or one sample
        after the controller's ``until``).
    seed : int
        The sensors' noise seed: each sensor draws from its own stream of it.
    reference : stability.trim.Trim, optional
        The trim whose attitude the ``state:LABEL`` sensors' θ is measured from (the plant's
        minimal state, `stability.linear.state_map`: θ = log(Q₀* ⊗ Q), v_B, ω_B, q, q̇);
        needed only for those sensors.
    """

    def __init__(self, sim: Simulator, sensors, actuators, controller, *, nozzle,
                 cg_station: float, t0: float, t_end: float, seed: int = 0,
                 reference=None) -> None:
        # Read whole (over 120 lines): the setup of every sensor, actuator and patch.
        self.sim = sim
        self.base_sys = sim.sys
        self.controller = controller
        sys = sim.sys
        body = sys.mass.full
        n_fins = sum(1 for c in sys.vehicle.components.components if c.kind == "fin")
        self.record = ControlRecord(rate=float(controller.rate))
        self.clock = _Clock(controller.rate, t0)
        # a controller that ends (`until`: a gimbal after burnout) ends the sampling one
        # sample later, when its zero commands have been applied: the rest flies freely
        t_end = min(t_end, float(getattr(controller, "until", np.inf)) + self.clock.period)
        grids = [self.clock.times(t_end)]
        # Sensors: their signals, channels and clocks.
        self.sensors = []
        self._rows: dict[int, int] = {}  # a located sensor's node → its row in the body
        self.reference = reference
        labels: tuple[str, ...] = ()
        if reference is not None:
            from ..stability.linear import state_map

            labels = state_map(sys, reference)[2]
            q0 = reference.y[sys.layout.Q]
            self._q0_conj = np.array([q0[0], -q0[1], -q0[2], -q0[3]])
        seeds = np.random.SeedSequence(seed).spawn(max(len(sensors), 1))
        names: set[str] = set()
        for spec, ss in zip(sensors, seeds, strict=False):
            if spec.name in names:
                raise ConfigError(f"sensors: {spec.name!r} is given twice")
            names.add(spec.name)
            sig = parse_outputs({spec.name: spec.signal}, body, n_fins=n_fins, nozzle=nozzle,
                                cg_station=cg_station, state_labels=labels,
                                where=f"sensors.{spec.name}")
            if sig[0].kind == "state" and reference is None:
                raise ConfigError(f"sensors.{spec.name}: a state:LABEL sensor needs the "
                                  "reference trim its state is measured from")
            if sig[0].kind not in FLOWN_OUTPUTS:
                raise ConfigError(f"sensors.{spec.name}: a {sig[0].kind!r} output cannot be "
                                  f"flown as a sensor; the flown kinds are "
                                  f"{', '.join(FLOWN_OUTPUTS)}")
            rate = spec.model.rate or controller.rate
            clock = _Clock(rate, t0)
            grids.append(clock.times(t_end))
            ch = SensorChannels(spec.model, len(sig), 1.0 / rate, ss)
            if sig[0].node >= 0:
                self._rows[sig[0].node] = int(body.node_index([sig[0].node])[0])
            self.sensors.append((spec, sig, ch, clock))
            for s in sig:
                self.record.readings[s.name] = []
                self.record.units[f"reading_{s.name}"] = s.unit
                if s.kind == "gyro":
                    self.record.elastic[s.name] = []
                    self.record.units[f"elastic_{s.name}"] = s.unit
        self.latest: dict[str, float] = {}
        self._elastic: dict[str, float] = {}
        self._f: dict = {}  # the simulator's right-hand side per phase (the accelerometers')
        # Actuators: their signals, channels, clocks; the commands they take.
        self.actuators = []
        self.commands: dict[str, float] = {}
        names = set()
        for spec in actuators:
            if spec.name in names:
                raise ConfigError(f"actuators: {spec.name!r} is given twice")
            names.add(spec.name)
            sig = parse_inputs({spec.name: spec.signal}, body, n_fins=n_fins, nozzle=nozzle,
                               cg_station=cg_station, where=f"actuators.{spec.name}")
            if sig[0].kind not in FLOWN_INPUTS:
                raise ConfigError(f"actuators.{spec.name}: a {sig[0].kind!r} input is not an "
                                  f"actuator; the actuator kinds are {', '.join(FLOWN_INPUTS)}")
            if sig[0].kind == "airbrake" and not spec.model.drag_coefficient > 0:
                raise ConfigError(f"actuators.{spec.name}: air brakes need their "
                                  f"drag_coefficient (ΔC_D at full deployment) > 0")
            rate = spec.model.rate or controller.rate
            clock = _Clock(rate, t0)
            grids.append(clock.times(t_end))
            chans = [ActuatorChannel(spec.model, 1.0 / rate, channel_bounds(s.kind, spec.model))
                     for s in sig]
            self.actuators.append((spec, sig, chans, clock))
            for s in sig:
                self.commands[s.name] = 0.0
                self.record.commands[s.name] = []
                self.record.positions[s.name] = []
                self.record.saturated[s.name] = []
                unit = "1" if s.kind == "airbrake" else s.unit
                self.record.units[f"command_{s.name}"] = unit
                self.record.units[f"actuator_{s.name}"] = unit
        self.inputs: tuple[Signal, ...] = tuple(s for _, sig, _, _ in self.actuators
                                                for s in sig)
        self.values = np.zeros(len(self.inputs))
        # the applied value per unit position: ΔC_D,max for air brakes (position: the level)
        self._gain = np.array([spec.model.drag_coefficient if s.kind == "airbrake" else 1.0
                               for spec, sig, _, _ in self.actuators for s in sig])
        self.times = np.unique(np.round(np.concatenate(grids), 12))
        self.times = self.times[self.times <= t_end]
        for clock in [self.clock] + [c for *_, c in self.sensors] + [c for *_, c in
                                                                      self.actuators]:
            clock.stop = t_end
        self._patch = _KernelPatch(sim, self.inputs) if sim.compiled else None
        controller.reset()

    # ------------------------------------------------------------------ the sample
    def __call__(self, t: float, y: np.ndarray, phase: int) -> bool:
        """Sample at ``t`` if due (module docstring).

        Parameters
        ----------
        t : float
            Time [s].
        y : ndarray
            The state there.
        phase : int
            The segment's phase.

        Returns
        -------
        bool
            Whether the applied inputs changed.
        """
        k = int(np.searchsorted(self.times, t - TIME_TOL))
        if k < self.times.size and abs(self.times[k] - t) <= TIME_TOL:
            t = float(self.times[k])  # the sample's own time, not the step's rounding of it
        sensor_due = [c.due(t) for *_, c in self.sensors]
        control_due = self.clock.due(t)
        act_due = [c.due(t) for *_, c in self.actuators]
        if not (any(sensor_due) or control_due or any(act_due)):
            return False
        rates = None
        for (_, sig, ch, _), due in zip(self.sensors, sensor_due, strict=True):
            if not due:
                continue
            if sig[0].kind == "accel" and rates is None:
                f = self._f.get(phase)
                if f is None:
                    f = self._f[phase] = self.sim.f(phase)
                rates = f(t, y)
            ideal = self._ideal(sig[0], t, y, rates, len(sig))
            values = ch.read(ideal)
            for s, v in zip(sig, values, strict=True):
                self.latest[s.name] = float(v)
            if sig[0].kind == "gyro":  # the elastic part: the ideal reading less ω (B)
                w = y[self.sim.layout.omega]
                for s, v in zip(sig, ideal - w, strict=True):
                    self._elastic[s.name] = float(v)
        if control_due:
            cmds = self.controller.update(t, dict(self.latest))
            for name, value in cmds.items():
                if name not in self.commands:
                    raise ConfigError(f"the controller commands {name!r}, which no actuator "
                                      f"takes; the commands are: {', '.join(self.commands)}")
                self.commands[name] = float(value)
        changed = False
        i = 0
        for (_, sig, chans, _), due in zip(self.actuators, act_due, strict=True):
            for s, ch in zip(sig, chans, strict=True):
                if due:
                    value = ch.update(self.commands[s.name])
                    if value != self.values[i]:
                        changed = True
                        self.values[i] = value
                i += 1
        self._record(t)
        if changed:
            self._apply()
        return changed

    def _ideal(self, s: Signal, t: float, y: np.ndarray, rates, size: int) -> np.ndarray:
        sys = self.sim.sys
        if s.kind == "gnss":
            r, v = self.sim.cg_state(t, y)
            return np.concatenate([r, v])
        if s.kind in READING_SIZE:
            return structure_reading(sys, sys.mass.full, s.kind, s.node, y, rates,
                                     row=self._rows.get(s.node))
        if s.kind == "state":  # the plant's minimal state (`stability.linear.state_map`)
            lay = sys.layout
            theta = quat_log(quat_multiply(self._q0_conj, y[lay.Q]))
            x = np.concatenate([theta, y[lay.v], y[lay.omega], y[lay.q], y[lay.qdot]])
            return x[s.index:s.index + 1]
        # α, β of the CG's air-relative velocity (`control.plant.read_outputs`)
        lay = sys.layout
        r, vel = self.sim.cg_state(t, y)
        C = quat_to_matrix(y[lay.Q])
        rel = C.T @ (vel - sys.wind.velocity(r[2], y[lay.s], self.sim.gusts[:, 2]))
        if s.kind == "alpha":
            return np.array([math.atan2(rel[2], rel[0])])
        return np.array([math.asin(rel[1] / max(float(np.linalg.norm(rel)), 1e-12))])

    def _record(self, t: float) -> None:
        rec = self.record
        rec.times.append(float(t))
        for name, values in rec.readings.items():
            values.append(self.latest.get(name, np.nan))
        for name, values in rec.elastic.items():
            values.append(self._elastic.get(name, np.nan))
        i = 0
        for _, sig, chans, _ in self.actuators:
            for s, ch in zip(sig, chans, strict=True):
                rec.commands[s.name].append(self.commands[s.name])
                rec.positions[s.name].append(self.values[i])
                rec.saturated[s.name].append(float(ch.limited))
                i += 1

    def _apply(self) -> None:
        u = self.values * self._gain
        if self._patch is not None:
            self._patch.apply(u)
            self.sim._last.clear()
        else:
            self.sim.sys = with_inputs(self.base_sys, self.inputs, u, np.eye(3))


def controlled_system(sys, actuators, *, nozzle, cg_station: float):
    """``sys`` ready to be flown under control: a zero load schedule at each node a
    ``force@`` or ``moment@`` actuator drives (the compiled kernel's packed loads are then
    changed in place).

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The flight system.
    actuators : sequence of ActuatorSpec
        The actuators.
    nozzle : int or None
        The nozzle key node's id.
    cg_station : float
        The CG's station [m aft of the nose tip].

    Returns
    -------
    dynamics.equations.FlightSystem
        ``sys`` with the zero schedules appended (``sys`` itself when there are none).
    """
    body = sys.mass.full
    n_fins = sum(1 for c in sys.vehicle.components.components if c.kind == "fin")
    nodes: list[int] = []
    for spec in actuators:
        for s in parse_inputs({spec.name: spec.signal}, body, n_fins=n_fins, nozzle=nozzle,
                              cg_station=cg_station, where=f"actuators.{spec.name}"):
            if s.kind in ("force", "moment") and s.node not in nodes:
                nodes.append(s.node)
    if not nodes:
        return sys
    zero = np.zeros((2, 3))
    extra = tuple(LoadSchedule.at_node(body, node, [-1e12, 1e12], zero, zero)
                  for node in nodes)
    return replace(sys, loads=tuple(sys.loads) + extra)


class _KernelPatch:
    """The compiled kernel's packed arrays that the inputs change, copied for this run and
    written in place at each sample (module docstring)."""

    def __init__(self, sim: Simulator, inputs: tuple[Signal, ...]) -> None:
        from ..aero.kernels import G_AXIS, G_NORMAL
        from ..dynamics import kernel as k

        self.inputs = inputs
        P = list(sim.P)
        thrust = list(P[k.P_THRUST])
        thrust[k.T_LINE] = thrust[k.T_LINE].copy()
        self.line, self.line0 = thrust[k.T_LINE], thrust[k.T_LINE].copy()
        aero = list(P[k.P_AERO])
        aero[1] = aero[1].copy()
        aero[2] = aero[2].copy()
        aero[3] = aero[3].copy()
        self.geom, self.geom0 = aero[1], aero[1].copy()
        self.tables = (aero[2], aero[3])
        self.tables0 = (aero[2].copy(), aero[3].copy())
        loads = list(P[k.P_LOADS])
        loads[0] = loads[0].copy()
        self.sched, self.offs = loads[0], loads[1]
        P[k.P_THRUST], P[k.P_AERO], P[k.P_LOADS] = tuple(thrust), tuple(aero), tuple(loads)
        sim.P = tuple(P)
        comps = sim.sys.vehicle.components.components
        self.fin_rows = [i for i, c in enumerate(comps) if c.kind == "fin"]
        self.brake_row = brake_component(sim.sys.vehicle) \
            if any(s.kind == "airbrake" for s in inputs) else -1
        self.g_axis, self.g_normal = G_AXIS, G_NORMAL
        # each load input's schedule: the base schedules come first, the zero ones after
        loads_nodes = [ld.node for ld in sim.sys.loads]
        self.sched_of = {}
        for s in inputs:
            if s.kind in ("force", "moment"):
                j = len(loads_nodes) - 1 - loads_nodes[::-1].index(s.node)
                self.sched_of[s.name] = j

    def apply(self, u: np.ndarray) -> None:
        pitch = yaw = 0.0
        fins: dict[int, float] = {}
        brake = 0.0
        node_loads: dict[int, np.ndarray] = {}
        for s, val in zip(self.inputs, u, strict=True):
            if s.kind == "tvc":
                if s.index == 0:
                    pitch += val
                else:
                    yaw += val
            elif s.kind == "fin":
                fins[s.index] = fins.get(s.index, 0.0) + val
            elif s.kind == "airbrake":
                brake += val
            else:
                fm = node_loads.setdefault(self.sched_of[s.name], np.zeros(6))
                fm[s.index + (0 if s.kind == "force" else 3)] += val
        cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
        Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
        Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        self.line[:] = Rz @ Ry @ self.line0
        ga, gn = self.g_axis, self.g_normal
        for k, d in fins.items():
            r = self.fin_rows[k]
            n0, a0 = self.geom0[r, gn:gn + 3], self.geom0[r, ga:ga + 3]
            self.geom[r, gn:gn + 3] = n0 * math.cos(d) + a0 * math.sin(d)
            self.geom[r, ga:ga + 3] = a0 * math.cos(d) - n0 * math.sin(d)
        if self.brake_row >= 0:
            c = CA_COLUMN
            for tab, tab0 in zip(self.tables, self.tables0, strict=True):
                tab[self.brake_row, :, c] = tab0[self.brake_row, :, c] + brake
        for j, fm in node_loads.items():
            r0, r1 = int(self.offs[j]), int(self.offs[j + 1])
            self.sched[r0:r1, 1:7] = fm


__all__ = ["ControlLoop", "ControlRecord", "controlled_system"]
