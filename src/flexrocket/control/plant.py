"""Linear plants for control design: (A, B, C, D) of the flexible vehicle at a flight point.

The state is the stability analysis' minimal state (`stability.linear`): x = [θ (3), v_B (3),
ω_B (3), q (n), q̇ (n)], and A is its Jacobian — the plant's poles are the stability
analysis' eigenvalues. The inputs u and outputs y (`control.signals`) enter by central
differences of the same nonlinear right-hand side (the numpy reference, `dynamics.equations`):

    B = ∂ẋ/∂u,  C = ∂h/∂x,  D = ∂h/∂u,

with h the sensors' read-out of the state and its derivative (an accelerometer reads the
acceleration, so D is not zero for it), each column on the signal's scale (the Jacobian's
rule: a step ε^{1/3}·s). An input is applied as the nonlinear model would see it:

* TVC — the thrust line e₀ turned by the gimbal angles, e = R_z(δ_yaw) R_y(δ_pitch) e₀, at the
  nozzle key node; it still follows the nozzle node's elastic rotation. The nozzle's own inertia
  ("tail-wags-dog") is not modelled.
* wind — a uniform wind added to the case's, given in the trim's body axes.
* force, moment — a constant load at a node (a `dynamics.equations.LoadSchedule`).
* fin deflection — the fin's aerodynamic panel (normal and chord axis) turned about its span
  direction through the key node; the structure is not moved (the actuator holds the fin at
  its hinge; the fin's elasticity stays in the shapes).

**Flight points.** A trim of the stability analysis (`stability.trim`), a *powered* steady
trim — thrust balancing drag and the weight's component along the path (an equilibrium in a
vertical climb) — or the state of an ascent at a time T (`flight_point`): the frozen-time plant
of launch-vehicle control design, with the thrust, the mass flow and the propellant left held at
their values at T (`held_system`) and the atmosphere at the point's altitude.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..aero.components import ComponentSet
from ..dynamics.equations import FREE, FlightSystem, LoadSchedule, cg_position, rhs
from ..dynamics.massmodel import VariableMassBody
from ..errors import ConfigError
from ..propulsion import ThrustCurve
from ..stability.linear import Linearization, analyse, state_map
from ..stability.trim import Trim, axial_force, steady_trim
from ..vecmath import quat_to_matrix
from .readout import READING_SIZE, structure_reading
from .signals import Signal

HOLD_HORIZON = 1.0e6  # [s] the held motor's "burn time": longer than any run


# ------------------------------------------------------------------------------------------
# Flight points.


def held_system(sys: FlightSystem, t: float) -> FlightSystem:
    """``sys`` made time-invariant at time ``t`` [s]: the thrust and mass flow held at their
    values at ``t`` (a constant-thrust motor), the propellant left frozen into a body of
    constant mass, the aerodynamics of that moment (power on or off), no rail.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The flight system of the ascent.
    t : float
        The time [s] whose thrust, mass flow and propellant are held.

    Returns
    -------
    dynamics.equations.FlightSystem
        The held system: no thrust when the motor gives none at ``t``, no rail, no extra loads.
    """
    frac = sys.propellant_fraction(t)
    mass = VariableMassBody(sys.mass.at(frac))
    fv = sys.aero_vehicle(t)
    thrust = sys.thrust
    if thrust is not None:
        T = float(thrust.motor.thrust(t))
        thrust = None if T <= 0 else _held_thrust(thrust, T, float(thrust.motor.mass_flow(t)))
    return replace(sys, mass=mass, thrust=thrust, vehicle=fv, vehicle_on=None, rail=None,
                   loads=())


def _held_thrust(thrust, T: float, mdot: float):
    """The `Thrust` with its motor replaced by one of constant thrust ``T`` [N] and mass flow
    ``mdot`` [kg/s] (the mass flow only feeds the jet damping: the body's mass is frozen)."""
    curve = ThrustCurve(time=np.array([0.0, HOLD_HORIZON]), thrust=np.array([T, T]),
                        source=f"thrust held at {T:.6g} N")
    motor = replace(thrust.motor, curve=curve,
                    propellant_mass=max(mdot, 1e-12) * HOLD_HORIZON)
    return replace(thrust, motor=motor)


def flight_point(sys: FlightSystem, y: np.ndarray, *, time: float | None = None,
                 notes: tuple[str, ...] = ()) -> Trim:
    """The flight point of a state ``y`` of the (held) system ``sys``: a `Trim` of kind
    ``flight`` with the CG's air speed, Mach, altitude [m above sea level] and flight-path
    angle (of the air-relative velocity).

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The (held, time-invariant) system.
    y : ndarray
        Its full state (``sys.layout``: R, Q, v_B, ω_B, q, q̇, s).
    time : float, optional
        The ascent's time [s] of the state, for the notes (None: not a frozen-time point).
    notes : tuple of str
        Further notes appended to the point's.

    Returns
    -------
    stability.trim.Trim
        Kind ``flight``: Mach, altitude [m above sea level], air speed [m/s], γ [rad], a copy
        of ``y``, ρ [kg/m³] and a [m/s] there, the axial drag [N] and the weight [N].
    """
    lay = sys.layout
    R, Qt, v, w, q, qd, s = lay.split(y)
    body = sys.mass.at(sys.propellant_fraction(0.0))
    C = quat_to_matrix(Qt)
    r_cg = cg_position(body, R, C, q)
    z = float(r_cg[2] + sys.site_altitude)
    atm = sys.atmosphere
    cg_b = (body.c + body.P @ q) / body.mass
    air = C @ (v + np.cross(w, cg_b)) - sys.wind.velocity(r_cg[2], s)
    speed = float(np.linalg.norm(air))
    a = float(atm.speed_of_sound(z))
    gamma = float(np.arcsin(np.clip(air[2] / max(speed, 1e-12), -1.0, 1.0)))
    when = () if time is None else (f"the ascent's state at t = {time:g} s; thrust, mass flow "
                                    "and propellant held at their values then (frozen time)",)
    return Trim(kind="flight", mach=speed / a, altitude=z, speed=speed, gamma=gamma, y=y.copy(),
                density=float(atm.density(z)), speed_of_sound=a, drag=axial_force(sys, y),
                weight=float(body.mass * atm.gravity(z)),
                notes=when + ("atmosphere frozen at the point's altitude",) + tuple(notes))


def powered_trim(sys: FlightSystem, *, mach: float, altitude: float, gamma: float,
                 heading: float = 0.0, time: float = 0.0, f_free=None) -> tuple[FlightSystem,
                                                                                  Trim]:
    """Steady flight at ``mach``, ``altitude`` [m above sea level] and flight-path angle
    ``gamma`` [rad] with the thrust set to drag + W sin γ (α = 0): the held system (at the
    propellant left at ``time`` [s]) and its trim. A true equilibrium only in a vertical
    climb; otherwise gravity's turning of the path is held frozen (quasi-steady).

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The flight system of the ascent (it needs thrust).
    mach : float
        Mach number of the steady flight.
    altitude : float
        Altitude [m above sea level].
    gamma : float
        Flight-path angle [rad].
    heading : float
        Heading of the path [rad from north].
    time : float
        Time [s] of the burn whose propellant, mass flow and aerodynamics are held.
    f_free : callable, optional
        The free-flight right-hand side ẏ = f(t, y) for the trim's quasi-static deflection
        (`stability.trim.steady_trim`; None: the numpy reference of each iterate).

    Returns
    -------
    held : dynamics.equations.FlightSystem
        The held system with the thrust [N] that holds the speed.
    trim : stability.trim.Trim
        Its trim, kind ``powered``, the thrust in the notes.
    """
    if sys.thrust is None:
        raise ConfigError("a powered trim needs thrust: the case has no [motor]")
    held = held_system(sys, time)
    thrust = sys.thrust if held.thrust is None else held.thrust
    mdot = float(sys.thrust.motor.mass_flow(time))
    T = 0.0
    for _ in range(20):  # T ← D(T) + W sin γ: D hardly depends on T (the trim deflection)
        cur = replace(held, thrust=_held_thrust(thrust, max(T, 1e-9), mdot))
        trim = steady_trim(cur, mach=mach, altitude=altitude, gamma=gamma, heading=heading,
                           f_free=f_free)
        T_new = trim.drag + trim.weight * np.sin(gamma)
        if T_new <= 0:
            raise ConfigError(f"powered trim: at γ = {np.degrees(gamma):g}° the drag "
                              f"({trim.drag:.4g} N) does not exceed the weight's pull along "
                              "the path: no thrust holds the speed")
        if abs(T_new - T) <= 1e-10 * T_new:
            break
        T = T_new
    cur = replace(held, thrust=_held_thrust(thrust, T_new, mdot))
    trim = steady_trim(cur, mach=mach, altitude=altitude, gamma=gamma, heading=heading,
                       f_free=f_free)
    notes = tuple(n for n in trim.notes if not n.startswith("not an equilibrium"))
    notes += (f"powered: thrust {T_new:.6g} N = drag + W sin γ",)
    if abs(abs(gamma) - np.pi / 2) > 1e-9:
        notes += ("not an equilibrium off the vertical: gravity's turning of the path is held "
                  "frozen (quasi-steady)",)
    return cur, replace(trim, kind="powered", notes=notes)


# ------------------------------------------------------------------------------------------
# Inputs applied to the nonlinear model.


@dataclass(frozen=True)
class _AddedWind:
    """The case's wind plus a uniform one ``extra`` (3,) [m/s, I]."""

    base: object
    extra: np.ndarray

    def velocity(self, height, path, gust_starts=()):
        return self.base.velocity(height, path, gust_starts) + self.extra

    @property
    def is_calm(self) -> bool:
        return False


def _rotate_yz(line: np.ndarray, pitch: float, yaw: float) -> np.ndarray:
    cp, sp, cy, sy = np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return Rz @ Ry @ line


def deflect_fins(fv, deflections: dict[int, float]):
    """The `FlightVehicle` with fin k's panel (k from 0, in fin order) turned by
    ``deflections[k]`` [rad] about its span direction s = n × axis through its key node:
    n' = n cos δ + axis sin δ, axis' = axis cos δ − n sin δ.

    Parameters
    ----------
    fv : vehicle.FlightVehicle
        The flight vehicle.
    deflections : dict of int to float
        Fin index (from 0) → deflection [rad].

    Returns
    -------
    vehicle.FlightVehicle
        A copy with those fin components turned; the structure is unchanged.
    """
    comps = list(fv.components.components)
    fins = [i for i, c in enumerate(comps) if c.kind == "fin"]
    for k, d in deflections.items():
        c = comps[fins[k]]
        n, ax = np.asarray(c.normal, dtype=float), np.asarray(c.axis, dtype=float)
        comps[fins[k]] = replace(c, normal=n * np.cos(d) + ax * np.sin(d),
                                 axis=ax * np.cos(d) - n * np.sin(d))
    cs = fv.components
    new = ComponentSet(tuple(comps), cs.reference_area, cs.reference_length,
                       mach_window=cs.mach_window)
    return replace(fv, components=new)


def brake_vehicle(fv, delta_cd: float):
    """The `FlightVehicle` with ``delta_cd`` added to its first body component's axial-force
    coefficient at every Mach (air brakes: a drag increment on the reference area, along the
    body axis, so its point of action on the axis does not matter).

    Parameters
    ----------
    fv : vehicle.FlightVehicle
        The flight vehicle.
    delta_cd : float
        ΔC_D = ΔC_A [1] on the components' reference area.

    Returns
    -------
    vehicle.FlightVehicle
        A copy with that component's table shifted; the structure is unchanged.
    """
    comps = list(fv.components.components)
    k = brake_component(fv)
    c = comps[k]
    coef = dict(c.table.coefficients)
    # the component's coefficients are on its own table's area: ΔC_A scaled onto it
    scale = fv.components.reference_area / c.table.reference_area
    ca = coef.get("ca")
    coef["ca"] = (np.zeros(c.table.mach.size) if ca is None else np.asarray(ca, dtype=float)) \
        + delta_cd * scale
    comps[k] = replace(c, table=replace(c.table, coefficients=coef))
    cs = fv.components
    new = ComponentSet(tuple(comps), cs.reference_area, cs.reference_length,
                       mach_window=cs.mach_window)
    return replace(fv, components=new)


def brake_component(fv) -> int:
    """The index of the component that carries the air brakes' drag: the first body one.

    Parameters
    ----------
    fv : vehicle.FlightVehicle
        The flight vehicle.

    Returns
    -------
    int
        Its index in ``fv.components.components``.
    """
    for k, c in enumerate(fv.components.components):
        if c.kind == "body":
            return k
    raise ConfigError("air brakes need a body component to carry their drag; the vehicle "
                      "has fins only")


def with_inputs(sys: FlightSystem, inputs: tuple[Signal, ...], u: np.ndarray,
                C0: np.ndarray) -> FlightSystem:
    """``sys`` with the inputs ``u`` applied (module docstring); ``C0``: the trim attitude
    (B → I), whose axes the wind inputs are given in.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The time-invariant system.
    inputs : tuple of Signal
        The input signals (`control.signals.parse_inputs`).
    u : ndarray
        Their values (n_inputs,), in the signals' units ([rad], [m/s], [N], [N·m]).
    C0 : ndarray
        The trim attitude's rotation matrix (3, 3), B → I.

    Returns
    -------
    dynamics.equations.FlightSystem
        ``sys`` itself when ``u`` is zero, else a copy with the thrust line, wind, node loads
        and fin panels changed.
    """
    u = np.asarray(u, dtype=float)
    if not np.any(u):
        return sys
    tvc = np.zeros(2)
    wind = np.zeros(3)
    loads: dict[int, np.ndarray] = {}
    fins: dict[int, float] = {}
    brake = 0.0
    for s, val in zip(inputs, u, strict=True):
        if val == 0.0:
            continue
        if s.kind == "tvc":
            tvc[s.index] += val
        elif s.kind == "wind":
            wind[s.index] += val
        elif s.kind in ("force", "moment"):
            fm = loads.setdefault(s.node, np.zeros(6))
            fm[s.index + (0 if s.kind == "force" else 3)] += val
        elif s.kind == "fin":
            fins[s.index] = fins.get(s.index, 0.0) + val
        elif s.kind == "airbrake":
            brake += val
    out = sys
    if np.any(tvc):
        th = sys.thrust
        out = replace(out, thrust=replace(th, line=_rotate_yz(th.line, tvc[0], tvc[1])))
    if np.any(wind):
        out = replace(out, wind=_AddedWind(sys.wind, C0 @ wind))
    if loads:
        body = sys.mass.full
        extra = tuple(LoadSchedule.at_node(body, node, [-1e12, 1e12], [fm[:3], fm[:3]],
                                           [fm[3:], fm[3:]]) for node, fm in loads.items())
        out = replace(out, loads=tuple(sys.loads) + extra)
    if fins:
        out = replace(out, vehicle=deflect_fins(sys.vehicle, fins),
                      vehicle_on=None if sys.vehicle_on is None
                      else deflect_fins(sys.vehicle_on, fins))
    if brake:
        out = replace(out, vehicle=brake_vehicle(out.vehicle, brake),
                      vehicle_on=None if out.vehicle_on is None
                      else brake_vehicle(out.vehicle_on, brake))
    return out


def input_scales(inputs: tuple[Signal, ...], sys: FlightSystem, trim: Trim) -> np.ndarray:
    """The scale of each input for its difference step: 1 rad, the trim speed, the weight,
    the weight times the vehicle's length."""
    body = sys.mass.full
    length = float(np.ptp(body.coords[:, 0])) or 1.0
    w = max(trim.weight, 1e-9)
    table = {"tvc": 1.0, "fin": 1.0, "wind": max(trim.speed, 1.0), "force": w,
             "moment": w * length, "airbrake": 1.0}
    return np.array([table[s.kind] for s in inputs])


# ------------------------------------------------------------------------------------------
# The sensors' read-out.


def read_outputs(sys: FlightSystem, outputs: tuple[Signal, ...], x: np.ndarray, y: np.ndarray,
                 fin_tips: np.ndarray | None) -> np.ndarray:
    """h: the outputs at the minimal state ``x`` (full state ``y``) of ``sys`` (module
    docstring of `control.signals` for what each measures).

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The time-invariant system (with any inputs applied).
    outputs : tuple of Signal
        The output signals (`control.signals.parse_outputs`).
    x : ndarray
        The minimal state (9 + 2n,) (`stability.linear.state_map`).
    y : ndarray
        The same state in the full flight layout (R, Q, v_B, ω_B, q, q̇, s).
    fin_tips : ndarray or None
        The fin-tip deflection rows (n_fin, n), needed only for ``fin_tip`` outputs.

    Returns
    -------
    ndarray
        The outputs (n_outputs,), each in its signal's unit.
    """
    lay = sys.layout
    R, Qt, v, w, q, qd, s = lay.split(y)
    body = sys.mass.at(sys.propellant_fraction(0.0))
    need_rates = any(o.kind == "accel" for o in outputs)
    ydot = rhs(sys, 0.0, y, FREE) if need_rates else None
    C = quat_to_matrix(Qt)
    out = np.empty(len(outputs))
    cache: dict[tuple[str, int], np.ndarray] = {}
    for i, o in enumerate(outputs):
        key = (o.kind, o.node)
        if key not in cache:
            cache[key] = _measure(sys, body, o, C, R, v, w, q, qd, s, x, y, ydot, fin_tips)
        out[i] = cache[key][o.index]
    return out


def _measure(sys, body, o, C, R, v, w, q, qd, s, x, y, ydot, fin_tips):
    if o.kind in READING_SIZE:
        return structure_reading(sys, body, o.kind, o.node, y, ydot)
    if o.kind in ("alpha", "beta"):
        cg = (body.c + body.P @ q) / body.mass
        z = cg_position(body, R, C, q)[2]
        rel = v + np.cross(w, cg) + body.P @ qd / body.mass - C.T @ sys.wind.velocity(z, s)
        alpha = np.arctan2(rel[2], rel[0])
        beta = np.arcsin(rel[1] / np.linalg.norm(rel))
        return np.array([alpha if o.kind == "alpha" else beta])
    if o.kind == "attitude":
        return x[0:3]
    if o.kind == "fin_tip":
        return fin_tips @ q
    if o.kind == "state":
        return x
    raise ConfigError(f"unknown output kind {o.kind!r}")


# ------------------------------------------------------------------------------------------
# The plant.


@dataclass(frozen=True)
class Plant:
    """A continuous linear plant ẋ = A x + B u, y = C x + D u about a flight point (SI units,
    angles in rad; x the minimal state's deviation from the point).

    ``states`` the state labels; ``inputs``/``outputs`` the `Signal`s; ``linearization`` the
    stability analysis' result of A (poles, their kinds); ``time`` the ascent's time [s] of a
    frozen-time plant (None at a trim); ``shapes`` the reduced model's shape labels, and
    ``frequencies_hz``/``damping_ratios`` its in-vacuo elastic modes (the unrestrained
    structure, the rigid modes left out)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[Signal, ...]
    outputs: tuple[Signal, ...]
    linearization: Linearization
    time: float | None = None
    shapes: tuple[str, ...] = ()
    frequencies_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    damping_ratios: np.ndarray = field(default_factory=lambda: np.zeros(0))
    notes: tuple[str, ...] = ()

    @property
    def point(self) -> Trim:
        return self.linearization.trim

    @property
    def input_names(self) -> list[str]:
        return [s.name for s in self.inputs]

    @property
    def output_names(self) -> list[str]:
        return [s.name for s in self.outputs]

    @property
    def poles(self) -> np.ndarray:
        return self.linearization.eigenvalues

    def pole_table(self) -> list[dict]:
        """Every pole (each of a conjugate pair): ``real``, ``imag`` [1/s], ``frequency_hz``,
        ``damping_ratio``, ``kind``; slowest-decaying first.

        Returns
        -------
        list of dict
            One per eigenvalue of A: ``real``, ``imag`` [1/s], ``frequency_hz`` (|Im λ|/2π
            [Hz]), ``damping_ratio`` (−Re λ/|λ|, 0 for λ = 0), ``kind``; sorted by decreasing
            real part.
        """
        lin = self.linearization
        out = []
        for lam, kind in zip(lin.eigenvalues, lin.kinds, strict=True):
            wn = abs(lam)
            out.append({"real": float(lam.real), "imag": float(lam.imag),
                        "frequency_hz": float(abs(lam.imag) / (2 * np.pi)),
                        "damping_ratio": float(-lam.real / wn) if wn > 0 else 0.0,
                        "kind": kind})
        return sorted(out, key=lambda d: (-d["real"], -d["imag"]))

    def index(self, name: str, which: str) -> int:
        """The position of a signal among the plant's inputs or outputs.

        Parameters
        ----------
        name : str
            The signal's name.
        which : str
            ``output`` for the outputs; anything else means the inputs.

        Returns
        -------
        int
            Its row of C and D (an output) or column of B and D (an input).
        """
        names = self.output_names if which == "output" else self.input_names
        if name not in names:
            from ..configtable import did_you_mean

            raise ConfigError(f"no {which} {name!r}{did_you_mean(name, names)}; the "
                              f"{which}s are: {', '.join(names)}")
        return names.index(name)

    def frequency_response(self, output: str, input: str, frequency_hz) -> np.ndarray:
        """G(jω) = C (jωI − A)⁻¹ B + D of ``output`` over ``input`` at ``frequency_hz``.

        Parameters
        ----------
        output : str
            The output's name.
        input : str
            The input's name.
        frequency_hz : float or array_like
            Frequencies f [Hz] (ω = 2πf).

        Returns
        -------
        ndarray
            The complex response (n_freq,), in the output's unit per the input's.
        """
        i, j = self.index(output, "output"), self.index(input, "input")
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        m = self.A.shape[0]
        s = 2j * np.pi * f
        # One batched solve: (s_k I − A) X_k = B[:, j].
        M = s[:, None, None] * np.eye(m)[None] - self.A[None]
        X = np.linalg.solve(M, np.broadcast_to(self.B[:, j], (f.size, m))[..., None])[..., 0]
        return X @ self.C[i] + self.D[i, j]

    def text(self) -> str:
        """The `flexrocket linearize` report of this plant: its flight point, its states,
        inputs and outputs, and its poles (Re λ [1/s], f [Hz], ζ, kind; one of each pair).

        Returns
        -------
        str
            The report's lines.
        """
        pt = self.point
        when = f"t = {self.time:g} s of the ascent" if self.time is not None else pt.kind
        lines = [f"plant at {when}: Mach {pt.mach:.4f}, {pt.altitude / 1e3:.3f} km, "
                 f"{pt.speed:.2f} m/s, γ = {np.degrees(pt.gamma):.2f}°",
                 f"  {len(self.states)} states, inputs {', '.join(self.input_names)}",
                 f"  outputs {', '.join(self.output_names)}",
                 f"  {'Re λ [1/s]':>12} {'f [Hz]':>10} {'ζ':>8}  kind"]
        lines += [f"  {e['real']:12.5g} {e['frequency_hz']:10.4g} {e['damping_ratio']:8.4f}  "
                  f"{e['kind']}" for e in self.pole_table() if e["imag"] >= 0]
        return "\n".join(lines)

    def as_dict(self) -> dict:
        """The CLI's JSON keys: ``states``, ``inputs``, ``outputs``, ``poles`` and the point.

        Returns
        -------
        dict
            Also ``input_units``, ``output_units``, ``time_s``, ``shapes``,
            ``shape_frequencies_hz``, ``shape_damping_ratios`` and ``notes``; plain Python values
            (no matrices).
        """
        return {"states": list(self.states), "inputs": self.input_names,
                "outputs": self.output_names,
                "input_units": [s.unit for s in self.inputs],
                "output_units": [s.unit for s in self.outputs],
                "poles": self.pole_table(),
                "point": self.point.as_dict(), "time_s": self.time,
                "shapes": list(self.shapes),
                "shape_frequencies_hz": [float(x) for x in self.frequencies_hz],
                "shape_damping_ratios": [float(x) for x in self.damping_ratios],
                "notes": list(self.notes)}


def in_vacuo_modes(body) -> tuple[np.ndarray, np.ndarray]:
    """(frequencies [Hz], damping ratios) of the reduced body's elastic modes, unrestrained:
    the generalized eigenproblem of blockdiag(0, K_q) and the whole mass matrix 𝕄 at q = 0,
    its six rigid modes left out; ζ = φᵀDφ / (2ω φᵀ𝕄φ).

    Parameters
    ----------
    body : flexbody.body.FlexibleBody
        The reduced body.

    Returns
    -------
    frequencies : ndarray
        The elastic modes' frequencies (n_q,) [Hz], ascending.
    damping_ratios : ndarray
        Their modal damping ratios ζ (n_q,). Both are empty for a rigid body.
    """
    n = body.n_q
    if n == 0:
        return np.zeros(0), np.zeros(0)
    from scipy.linalg import eigh

    Mm = body.generalized_mass(np.zeros(n))
    # Static condensation of the rigid coordinates (their stiffness is zero): the elastic
    # modes of the free body are those of M_ee − M_er M_rr⁻¹ M_re with K_q.
    Mrr, Mre, Mee = Mm[:6, :6], Mm[:6, 6:], Mm[6:, 6:]
    Mred = Mee - Mre.T @ np.linalg.solve(Mrr, Mre)
    w2, phi = eigh(body.Kq, Mred)
    w = np.sqrt(np.maximum(w2, 0.0))
    zeta = np.einsum("ik,ij,jk->k", phi, body.Dq, phi) / np.maximum(2.0 * w, 1e-300)
    return w / (2 * np.pi), zeta


def build_plant(sys: FlightSystem, point: Trim, inputs: tuple[Signal, ...],
                outputs: tuple[Signal, ...], *, kernel=None, fin_tips: np.ndarray | None = None,
                time: float | None = None, rel_step: float | None = None) -> Plant:
    """The `Plant` of the time-invariant ``sys`` (a trim's, or `held_system`'s) at ``point``
    (module docstring). ``kernel``: a `dynamics.simulator.Simulator` of ``sys`` whose compiled
    kernel computes A (as the stability analysis does); ``fin_tips`` (n_fin, n): the fin-tip
    deflection rows (`vehicle.structural_probes`) for the ``fin_tip`` outputs.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The time-invariant system.
    point : stability.trim.Trim
        The flight point (a trim, `powered_trim`'s or `flight_point`'s).
    inputs, outputs : tuple of Signal
        The plant's inputs and outputs (at least one of each).
    kernel : dynamics.simulator.Simulator, optional
        A simulator of ``sys`` whose compiled kernel computes A (None: the numpy reference).
    fin_tips : ndarray, optional
        The fin-tip deflection rows (n_fin, n), needed for ``fin_tip`` outputs.
    time : float, optional
        The ascent's time [s] of a frozen-time plant (None at a trim).
    rel_step : float, optional
        Relative difference step for A (`stability.linear.analyse`), B, C and D (default
        ε^{1/3}, ε the float64 epsilon), of each signal's or state's scale.

    Returns
    -------
    Plant
        A (m × m, m = 9 + 2n), B, C, D, the signals, the linearization (poles and their
        kinds) and the in-vacuo modes.
    """
    if not inputs:
        raise ConfigError("a plant needs at least one input")
    if not outputs:
        raise ConfigError("a plant needs at least one output")
    if any(s.kind == "tvc" for s in inputs) and sys.thrust is None:
        raise ConfigError("the tvc input needs thrust: this flight point is unpowered (a "
                          "terminal fall or a coast); use a powered trim or a time of the burn")
    if any(o.kind == "fin_tip" for o in outputs) and fin_tips is None:
        raise ConfigError("the fin_tip output needs the vehicle's fin geometry")
    lin = analyse(sys, point, None if kernel is None else kernel.f(FREE), rel_step=rel_step,
                  kernel=kernel)
    to_full, from_full, labels, scales, x0 = state_map(sys, point)
    y0 = to_full(x0)
    h_rel = rel_step if rel_step is not None else np.finfo(float).eps ** (1 / 3)
    C0 = quat_to_matrix(point.y[sys.layout.Q])
    m, nu, ny = x0.size, len(inputs), len(outputs)
    B = np.empty((m, nu))
    D = np.empty((ny, nu))
    C = np.empty((ny, m))
    us = input_scales(inputs, sys, point)
    for k in range(nu):
        h = h_rel * us[k]
        e = np.zeros(nu)
        e[k] = h
        sp, sm = with_inputs(sys, inputs, e, C0), with_inputs(sys, inputs, -e, C0)
        B[:, k] = (from_full(y0, rhs(sp, 0.0, y0, FREE))
                   - from_full(y0, rhs(sm, 0.0, y0, FREE))) / (2 * h)
        D[:, k] = (read_outputs(sp, outputs, x0, y0, fin_tips)
                   - read_outputs(sm, outputs, x0, y0, fin_tips)) / (2 * h)
    for j in range(m):
        h = h_rel * scales[j]
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        C[:, j] = (read_outputs(sys, outputs, xp, to_full(xp), fin_tips)
                   - read_outputs(sys, outputs, xm, to_full(xm), fin_tips)) / (2 * h)
    body = sys.mass.full
    freq, zeta = in_vacuo_modes(body)
    notes = tuple(lin.notes) + (
        "state: deviations from the point (θ the rotation vector from its attitude)",
        "inputs and outputs by central differences of the nonlinear model")
    return Plant(A=lin.A, B=B, C=C, D=D, states=labels, inputs=tuple(inputs),
                 outputs=tuple(outputs), linearization=lin, time=time,
                 shapes=tuple(body.shape_labels), frequencies_hz=freq, damping_ratios=zeta,
                 notes=notes)


__all__ = ["Plant", "build_plant", "deflect_fins", "flight_point", "held_system",
           "in_vacuo_modes", "powered_trim", "read_outputs", "with_inputs"]
