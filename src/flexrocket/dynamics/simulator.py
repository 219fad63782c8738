"""Running a flight: segments of one phase each, events, the compiled or the numpy path.

A flight is a sequence of segments (`Segment`): on the launcher (HOLD) until lift-off, on the
rail (RAIL) until the forward guide leaves it, then free flight (FREE) until apogee, the ground
or the end time. Each segment is integrated by the exponential integrator (`integrate`) with
the right-hand side of the compiled kernel (`kernel`, when numba is installed and
``FLEXROCKET_NO_JIT`` unset) or of the numpy reference (`equations`), or — for reference runs
only — by one of SciPy's `solve_ivp` methods on the same right-hand side.

Known corners of the right-hand side are breakpoints: the thrust curve's points (burnout among
them) and the start of each gust, at which the gust's air path origin is set. Events recorded
by name (DESIGN §10): ``liftoff``, ``rail_exit``, ``burnout``, ``apogee``, ``ground``,
``gust``, ``diverged``; ``max_q`` comes from the samples.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..jit import HAVE_NUMBA
from ..vecmath import quat_to_matrix
from . import warmup
from .equations import FREE, RAIL, FlightSystem, rhs
from .etd import LinearPart
from .integrate import (
    Event,
    IntegrationError,
    NumpyStepper,
    SegmentResult,
    Settings,
    Stats,
    difference_linearizer,
    first_step,
    integrate_segment,
)
from .jacobian import structural_loads_jacobian

# Typical magnitudes of the rigid-body states: atol = rtol × these (R, Q, v, ω, s).
SCALE_POSITION = 1000.0  # m
SCALE_SPEED = 10.0  # m/s (lateral velocity: the weathercock oscillation drives the fins)
SCALE_RATE = 0.1  # rad/s
DEFLECTION = 1e-3  # m: the elastic difference steps are √ε of the q that deflects this much
# The last step's eigenvectors are kept while V⁻¹AV's off-diagonal rate × h stays below this.
REUSE_LIMIT = 1.0
# L is kept while the flight changes the elastic stiffness by less than this fraction (a
# relative stiffness error δ puts a coupling of rate δω/2 into N: 0.5 % of the example's
# 343 Hz torsion is 5 s⁻¹, harmless at the flight's steps), and for at most STALE_AGE seconds.
STALE_LIMIT = 0.005
STALE_AGE = 2.0


@dataclass(frozen=True)
class SolverOptions:
    """How to integrate.

    rtol
        relative tolerance of the rigid-body states; their absolute tolerances are rtol ×
        `SCALE_POSITION` (1000 m) for the position, × 1 for the quaternion, × `SCALE_SPEED`
        (10 m/s) for the velocity, × `SCALE_RATE` (0.1 rad/s) for the rates and ×
        `SCALE_POSITION` (1000 m) for the air path s.
    max_step
        [s]; None: unlimited.
    output_rate
        samples per second of the output [Hz] (the dense output, not the steps).
    compiled
        True/False: the compiled kernel or the numpy reference; None: compiled when available.
    method
        ``"etd4"`` (default) or a `scipy.integrate.solve_ivp` method name (``"DOP853"``,
        ``"Radau"``, …) for reference runs.
    max_time
        stop after this much flight time [s].
    limits
        divergence guard: max |α| [rad], max |ω| [rad/s], max elastic displacement of any node
        [m]; a run past one stops with the ``diverged`` event.
    reuse_limit
        the compiled path keeps the last step's eigenvectors of A while the off-diagonal rate
        of V⁻¹AV times the step stays below this (0: a fresh eigen-decomposition every step).
    compiled_loop
        True: the compiled path steps each segment inside compiled code (`segment_kernel`),
        the same steps as from Python (bit for bit, tested), 1.4–1.9 × faster; its first
        compilation costs ~50 s more once per installation (numba re-optimizes the linked
        step and right-hand side inside it), which is why it is not the default yet. False:
        the steps from Python (`integrate.integrate_segment` with `KernelStepper`).
    """

    rtol: float = 1e-6
    max_step: float | None = 1.0
    output_rate: float = 200.0
    compiled: bool | None = None
    method: str = "etd4"
    max_time: float = 1200.0
    limits: tuple[float, float, float] = (np.radians(60.0), 50.0, 0.5)
    reuse_limit: float = REUSE_LIMIT
    compiled_loop: bool = False


@dataclass(frozen=True)
class Segment:
    """One phase of a flight, ended by the first of ``events`` (names) or at ``t_end``."""

    phase: int
    events: tuple[str, ...]
    t_end: float = np.inf


@dataclass
class FlightRun:
    """A flight's raw results: samples of the state, the phase of each sample, the events
    (name → time), the work counters, and why it ended. ``rates`` (like ``states``): ẏ at
    each sample from the exponential integrator's dense output (`etd.dense_rates`; within
    its interpolation error of f(t, y)), NaN rows where there is none (the first sample,
    events' end samples, the `solve_ivp` reference runs)."""

    system: FlightSystem
    times: np.ndarray
    states: np.ndarray
    phases: np.ndarray
    events: dict[str, float]
    stats: Stats
    reason: str
    message: str = ""
    wall_s: float = 0.0
    gust_starts: np.ndarray = field(default_factory=lambda: np.zeros(0))
    step_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    options: SolverOptions = field(default_factory=SolverOptions)
    compiled: bool = False
    rates: np.ndarray | None = None

    @property
    def t_end(self) -> float:
        return float(self.times[-1])


class Sampler(Protocol):
    """What a `Simulator` calls at discrete sample times (a controller's sensors and
    actuators, `control.closedloop`): ``times`` (sorted, [s]) become breakpoints of the steps,
    and ``sampler(t, y, phase) -> bool`` is called at every step end and segment start; it
    acts when a sample is due at t and says whether it changed the right-hand side (the
    Simulator's ``sys`` or the kernel's packed inputs). The interface only; `control` builds
    them."""

    times: np.ndarray

    def __call__(self, t: float, y: np.ndarray, phase: int) -> bool:
        """Act if a sample is due at ``t``.

        Parameters
        ----------
        t : float
            Time [s].
        y : ndarray
            The state there, (size,).
        phase : int
            The segment's phase (FREE, RAIL, HOLD).

        Returns
        -------
        bool
            Whether the right-hand side changed from ``t`` on.
        """
        ...


class Simulator:
    """Integrates `FlightSystem` ``sys`` (see the module docstring)."""

    def __init__(self, sys: FlightSystem, options: SolverOptions = SolverOptions()):
        from . import kernel

        self.sys = sys
        self.options = options
        self.layout = sys.layout
        n = self.layout.n
        use = kernel.ENABLED if options.compiled is None else options.compiled
        if use and not HAVE_NUMBA:
            raise RuntimeError("the compiled flight kernel needs numba (pip install '.[fast]')")
        self.compiled = bool(use)
        self.gusts = np.array([[g.amplitude, g.length, np.nan, *g.direction, 0.0]
                               for g in sys.wind.gusts]).reshape(-1, 7)
        if self.compiled:
            self._kernel = kernel
            self.P = kernel.pack(sys, self.gusts)
        # a discrete-time sampler (`Sampler`: a controller's sensors and actuators), or None
        self.sampler: Sampler | None = None
        # the last compiled read-out of each kind, by (t, the state array itself): the events,
        # the guard and the stepper ask for the same point one after another, and each call
        # into the kernel costs its arguments' unboxing (a few µs)
        self._last: dict = {}
        body = sys.mass.full
        if n:
            peak = np.abs(body.node_shapes).max(axis=(0, 1))
            q_typ = DEFLECTION / np.where(peak > 0, peak, 1.0)
            wn = np.sqrt(np.maximum(np.diag(body.Kq) / np.diag(body.Mq), 1.0))
            self.elastic_scale = np.concatenate([q_typ, q_typ * wn])
        else:
            self.elastic_scale = np.zeros(0)
        rt = options.rtol
        atol = np.zeros(self.layout.size)
        atol[self.layout.R] = rt * SCALE_POSITION
        atol[self.layout.Q] = rt
        atol[self.layout.v] = rt * SCALE_SPEED
        atol[self.layout.omega] = rt * SCALE_RATE
        atol[self.layout.s] = rt * SCALE_POSITION
        atol[self.layout.elastic] = rt * self.elastic_scale  # not in the error norm (etd)
        self.atol = atol
        self._struct_jb = structural_loads_jacobian(body.Kq, body.Dq)
        self._node_translations = np.ascontiguousarray(
            body.node_shapes[:, :3].reshape(-1, n)) if n else np.zeros((0, 0))
        self._shape_peaks = np.abs(self._node_translations).max(axis=0) if n else np.zeros(0)
        if self.compiled:  # a cold cache: part of the first compilation on another core
            warmup.start(self, self._linearize_once)

    def _linearize_once(self, y: np.ndarray) -> None:
        """One linearization by the compiled stepper in free flight (`warmup`'s child)."""
        KernelStepper(self, FREE, Stats(), wait_for_warmup=False).linearize(0.0, y, force=True)

    # ------------------------------------------------------------------ model
    def f(self, phase: int) -> Callable[[float, np.ndarray], np.ndarray]:
        """ẏ = f(t, y) of ``phase``.

        Parameters
        ----------
        phase : int
            FREE, RAIL or HOLD (`equations`).

        Returns
        -------
        callable
            ``f(t, y) -> ẏ`` (size,): the compiled kernel's (aerodynamic out-of-range flags
            raised or warned by the vehicle) or `equations.rhs` with the run's gust starts.
        """
        sys = self.sys
        if self.compiled:
            k_rhs, P = self._kernel.rhs, self.P

            def f(t, y):
                out = np.empty_like(y)
                flag, bad = k_rhs(float(t), y, phase, P, out)
                if flag != 0.0:
                    sys.aero_vehicle(t).kernel_status(flag, bad)
                return out

            return f
        gs = self.gusts[:, 2]

        def f_ref(t, y):  # self.sys at the call: a sampler may change it (held inputs)
            return rhs(self.sys, t, y, phase, gs)

        return f_ref

    def stepper(self, phase: int, stats: Stats):
        """The exponential integrator's stepper for ``phase``: compiled, or the reference.

        Parameters
        ----------
        phase : int
            FREE, RAIL or HOLD.
        stats : integrate.Stats
            The work counters it adds to.

        Returns
        -------
        KernelStepper or integrate.NumpyStepper
            For `integrate.integrate_segment`.
        """
        f = self.f(phase)
        if self.compiled:
            return KernelStepper(self, phase, stats)
        return NumpyStepper(f, difference_linearizer(f, self.layout.elastic, self.elastic_scale,
                                                     stats), stats)

    # ------------------------------------------------------------------ helpers
    def cg_state(self, t: float, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """CG position and velocity in I [m, m/s].

        Parameters
        ----------
        t : float
            Time [s] (sets the propellant fraction).
        y : ndarray
            State, (size,).

        Returns
        -------
        position : ndarray
            The deformed body's CG in I [m], (3,), z above the site.
        velocity : ndarray
            Its velocity in I [m/s], (3,): v + ω × r_cg + P q̇/m (the CG's drift with the
            burning propellant left out).
        """
        if self.compiled:
            out = self._read_out("cg", self._kernel.cg_state, t, y)
            return out[:3], out[3:]
        lay = self.layout
        R, Qt, v, w, q, qd, _ = lay.split(y)
        fr = self.sys.propellant_fraction(t)
        mb = self.sys.mass
        C = quat_to_matrix(Qt)
        r = mb.cg(fr, q)
        vel = v + np.cross(w, r) + mb.first_moment_rate(fr, qd) / mb.mass(fr)
        return R + C @ r, C @ vel

    def remember(self, kind: str, t: float, y: np.ndarray, value) -> None:
        """Keep a read-out of (t, y) computed elsewhere (the compiled step's).

        Parameters
        ----------
        kind : str
            ``"cg"`` or ``"conditions"``.
        t : float
            Time [s] of the point.
        y : ndarray
            The state array itself (matched by identity, not by value).
        value : object
            The read-out, as the kernel's function of that kind returns it.
        """
        self._last[kind] = (t, y, value)

    def _read_out(self, kind: str, fn, t: float, y: np.ndarray):
        last = self._last.get(kind)
        if last is not None and last[0] == t and last[1] is y:
            return last[2]
        out = fn(float(t), y, self.P)
        self._last[kind] = (t, y, out)
        return out

    def conditions(self, t: float, y: np.ndarray) -> tuple:
        """(q̄ [Pa], Mach, burnt fraction, |ω| [rad/s]) at (t, y), compiled
        (`kernel.conditions`).

        The compiled path only (the numpy path has no kernel to ask).

        Parameters
        ----------
        t : float
            Time [s].
        y : ndarray
            State, (size,).

        Returns
        -------
        tuple of float
            Dynamic pressure of the B origin's air-relative velocity [Pa], its Mach number,
            the share of the propellant burnt, |ω| [rad/s].
        """
        return self._read_out("conditions", self._kernel.conditions, t, y)

    def dynamic_pressure(self, t: float, y: np.ndarray) -> float:
        """½ρV² [Pa] of the B origin's air-relative velocity.

        Parameters
        ----------
        t : float
            Time [s].
        y : ndarray
            State, (size,).

        Returns
        -------
        float
            q̄ [Pa], ρ and the wind taken at the CG's altitude.
        """
        if self.compiled:
            return float(self.conditions(t, y)[0])
        r, _ = self.cg_state(t, y)
        rho = float(self.sys.atmosphere.density(r[2] + self.sys.site_altitude))
        C = quat_to_matrix(y[self.layout.Q])
        wind = C.T @ self.sys.wind.velocity(r[2], y[self.layout.s], self.gusts[:, 2])
        return 0.5 * rho * float(np.sum((y[self.layout.v] - wind) ** 2))

    def events(self) -> dict[str, Event]:
        """The events a segment may end on.

        Returns
        -------
        dict of str to integrate.Event
            ``apogee`` (the CG's vertical velocity falling through 0), ``ground`` (its height
            above the site falling through 0) and, with a rail, ``rail_exit`` (the travel
            along the rail reaching `equations.Rail.travel`) and ``liftoff`` (the rail
            acceleration rising through 0).
        """
        sys, lay = self.sys, self.layout
        out = {
            "apogee": Event("apogee", lambda t, y: self.cg_state(t, y)[1][2], -1),
            "ground": Event("ground", lambda t, y: self.cg_state(t, y)[0][2], -1),
        }
        if sys.rail is not None:
            rail = sys.rail

            def travel(t, y):
                return float((y[lay.R] - rail.start) @ rail.direction) - rail.travel

            out["rail_exit"] = Event("rail_exit", travel, +1)
            f_rail = self.f(RAIL)
            out["liftoff"] = Event("liftoff", lambda t, y: float(f_rail(t, y)[lay.v][0]), +1)
        return out

    def guard(self, t: float, y: np.ndarray) -> str | None:
        """Why the run must stop at (t, y) — a state no longer finite, |ω|, an elastic
        displacement or the angle of attack beyond `SolverOptions.limits` — or None. Called
        after every step: scalar arithmetic, the dearer checks behind cheap bounds.

        Parameters
        ----------
        t : float
            Time [s].
        y : ndarray
            State, (size,).

        Returns
        -------
        str or None
            The reason, or None to go on. The angle of attack is that of v_B (not air-
            relative), checked only above 5 m/s and where q̄ > 100 Pa.
        """
        lay = self.layout
        a_max, w_max, u_max = self.options.limits
        if not math.isfinite(float(y.sum())):
            return "the state is no longer finite"
        o = lay.omega.start
        w_norm = math.sqrt(y[o] * y[o] + y[o + 1] * y[o + 1] + y[o + 2] * y[o + 2])
        if w_norm > w_max:
            return f"|ω| = {w_norm:.3g} rad/s exceeds the limit {w_max:g} rad/s"
        if lay.n:
            q = y[lay.q]
            if self._shape_peaks @ np.abs(q) > u_max:  # a bound first: the exact max is dearer
                u = np.abs(self._node_translations @ q).max()
                if u > u_max:
                    return f"an elastic displacement of {u:.3g} m exceeds the limit {u_max:g} m"
        k = lay.v.start
        u0, u1, u2 = float(y[k]), float(y[k + 1]), float(y[k + 2])
        speed = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
        if speed > 5.0 and math.acos(max(-1.0, min(1.0, u0 / speed))) > a_max and \
                self.dynamic_pressure(t, y) > 100.0:  # α matters where there is air
            alpha = math.acos(max(-1.0, min(1.0, u0 / speed)))
            return (f"the angle of attack {math.degrees(alpha):.3g}° exceeds the limit "
                    f"{math.degrees(a_max):g}°")
        return None

    # ------------------------------------------------------------------ run
    def run(self, y0: np.ndarray, t0: float, plan: Sequence[Segment],
            progress: Callable[[float], None] | None = None) -> FlightRun:
        """Integrate the segments of ``plan`` in turn from (t0, y0).

        Parameters
        ----------
        y0 : ndarray
            Initial state, (size,).
        t0 : float
            Initial time [s].
        plan : sequence of Segment
            The segments in flight order (`scenarios`); a terminal event other than
            ``liftoff`` and ``rail_exit`` ends the run.
        progress : callable, optional
            ``progress(t)`` after every accepted step (etd4 only).

        Returns
        -------
        FlightRun
            Samples every 1/``output_rate`` s, at segment ends and events, the phase of
            each, the events' times, the work counters and why it ended (``end time``,
            ``max_time``, ``diverged`` or the terminal event's name).
        """
        opts = self.options
        sys = self.sys
        stats = Stats()
        wall0 = time.perf_counter()
        evs = self.events()
        t_max = t0 + opts.max_time
        out_t = t0 + np.arange(0.0, opts.max_time + 1e-9, 1.0 / opts.output_rate)
        motor = sys.motor
        knots = [] if motor is None else list(motor.curve.time)
        for sched in sys.loads:
            knots += list(sched.times)
        sampler = self.sampler
        if sampler is not None:
            knots += list(sampler.times[sampler.times <= t_max])
        gust_t = [g.start_time for g in sys.wind.gusts]
        times, states, phases = [np.array([t0])], [y0[None, :].copy()], [np.array([plan[0].phase])]
        rates = [np.full((1, y0.size), np.nan)]
        events: dict[str, float] = {}
        t, y = float(t0), np.array(y0, dtype=float)
        for i, tg in enumerate(gust_t):  # a gust met at (or before) the start begins with it
            if tg <= t + 1e-9 * max(1.0, abs(t)) and np.isnan(self.gusts[i, 2]):
                self.gusts[i, 2] = y[self.layout.s]
                events.setdefault("gust", t)
        reason, message = "end time", ""
        settings = Settings(rtol=opts.rtol, atol=self.atol,
                            max_step=np.inf if opts.max_step is None else opts.max_step)
        for seg in plan:
            t_end = min(seg.t_end, t_max)
            if t >= t_end:
                continue
            f = self.f(seg.phase)
            seg_events = [evs[name] for name in seg.events if name in evs]
            while True:  # sub-segments between gust starts (each sets a gust's path origin)
                pending = [tg for tg in gust_t if t + 1e-12 < tg < t_end]
                t_stop = min(pending) if pending else t_end
                if sampler is not None:
                    sampler(t, y, seg.phase)
                res = self._segment(f, seg.phase, t, y, t_stop, settings, seg_events,
                                    knots, out_t, stats, progress)
                times.append(res.times)
                states.append(res.states)
                rates.append(res.rates if res.rates is not None else
                             np.full(res.states.shape, np.nan))
                phases.append(np.full(res.times.size, seg.phase))
                for name, te, msg in res.events:
                    events.setdefault(name, te)
                    if name == "diverged":
                        message = msg
                t, y = res.t, res.y
                if res.event is not None or not pending:
                    break
                for i, tg in enumerate(gust_t):
                    if abs(tg - t) <= 1e-9 * max(1.0, t) and np.isnan(self.gusts[i, 2]):
                        self.gusts[i, 2] = y[self.layout.s]
                        events.setdefault("gust", t)
            if res.event == "diverged":
                reason = "diverged"
                break
            if res.event is not None and res.event not in ("liftoff", "rail_exit"):
                reason = res.event
                break
            if res.event is None and t >= t_max - 1e-9:
                reason = "max_time"
                break
        if motor is not None and motor.burn_time <= t:
            events.setdefault("burnout", float(motor.burn_time))
        T = np.concatenate(times)
        Y = np.concatenate(states)
        Ph = np.concatenate(phases)
        Yd = np.concatenate(rates)
        keep = np.concatenate([[True], np.diff(T) > 1e-12])  # event samples may repeat a time
        if T[-1] < t - 1e-12:
            T, Y, Ph = np.append(T, t), np.vstack([Y, y]), np.append(Ph, Ph[-1])
            Yd = np.vstack([Yd, np.full(y.size, np.nan)])
            keep = np.append(keep, True)
        return FlightRun(system=sys, times=T[keep], states=Y[keep], phases=Ph[keep],
                         events=dict(sorted(events.items(), key=lambda kv: kv[1])), stats=stats,
                         reason=reason, message=message, wall_s=time.perf_counter() - wall0,
                         gust_starts=self.gusts[:, 2].copy(), options=opts,
                         compiled=self.compiled, rates=Yd[keep])

    def _segment(self, f, phase, t, y, t_stop, settings, seg_events, knots, out_t, stats,
                 progress):
        opts = self.options
        times = np.concatenate([out_t[(out_t > t) & (out_t < t_stop)], [t_stop]]) \
            if np.isfinite(t_stop) else out_t[out_t > t]
        sampler = self.sampler
        if opts.method == "etd4" and self.compiled and opts.compiled_loop and sampler is None \
                and all(ev.name in EVENT_CODES and ev.terminal for ev in seg_events):
            return self._compiled_segment(phase, t, y, t_stop, settings, seg_events, knots,
                                          times, stats, progress)
        if opts.method == "etd4":
            return integrate_segment(
                self.stepper(phase, stats), t, y, t_stop, settings, elastic=self.layout.elastic,
                events=seg_events,
                breakpoints=knots, output_times=times, progress=progress, stats=stats,
                guard=self.guard,
                sampler=None if sampler is None else lambda tt, yy: sampler(tt, yy, phase))
        if sampler is not None:
            raise ValueError(f"a sampler (a controller) needs the etd4 method, not "
                             f"{opts.method!r}")
        return _solve_ivp_segment(f, t, y, t_stop, opts, self.atol, seg_events, knots, times,
                                  stats)


    def _loop_arrays(self, t0, y0, t_end, settings, events, breakpoints,
                     output_times) -> dict:
        """The arrays `segment_kernel.run` works on for one segment (`_compiled_segment`)."""
        from . import segment_kernel as sk

        lay, opts, sys = self.layout, self.options, self.sys
        size = lay.size
        out_t = np.asarray(output_times, dtype=float)
        a = {"bps": np.array(sorted(b for b in breakpoints if t0 + 1e-12 < b < t_end - 1e-12)
                             + [t_end], dtype=float),
             "out_t": np.ascontiguousarray(out_t[(out_t > t0) & (out_t <= t_end)]),
             "codes": np.array([EVENT_CODES[ev.name] for ev in events], dtype=np.int64),
             "dirs": np.array([ev.direction for ev in events], dtype=np.int64),
             "rail": np.zeros(7), "W": np.zeros(sk.N_CARRY),
             "stale": np.array([STALE_LIMIT, STALE_AGE,
                                sys.mass.propellant_mass / sys.mass.full.mass]),
             "step_times": np.empty(1024), "counters": np.zeros(7, dtype=np.int64),
             "y": np.array(y0, dtype=float), "f0": np.zeros(size),
             "guard": np.array(opts.limits, dtype=float)}
        if sys.rail is not None:
            r = sys.rail
            a["rail"][:3], a["rail"][3:6], a["rail"][6] = r.start, r.direction, r.travel
        W = a["W"]
        W[sk.W_T], W[sk.W_FIRST], W[sk.W_HIT] = t0, 1.0, -1
        W[sk.W_SAMPLE_T0] = bool(np.any(np.isclose(out_t, t0, atol=1e-12)))
        n_max = a["out_t"].size + 2
        a["samples"] = (np.empty(n_max), np.empty((n_max, size)), np.empty((n_max, size)))
        m = 2 * lay.n
        a["lin"] = (np.zeros(0, dtype=complex), np.zeros((0, 0), dtype=complex),
                    np.zeros((0, 0), dtype=complex), np.zeros((size - m, m), dtype=complex),
                    np.zeros((0, 0)), np.zeros((size - m, m)))
        a["g_prev"] = np.zeros(a["codes"].size)
        return a

    def _loop_args(self, a: dict, t_end: float, phase: int, settings, max_steps: int) -> tuple:
        """`segment_kernel.run`'s arguments from `_loop_arrays`' ``a``."""
        return (a["W"], a["y"], a["f0"], a["lin"], float(t_end), phase, self.P,
                float(settings.rtol), settings.atol, float(settings.min_step),
                float(settings.max_step), -1.0, a["bps"], a["out_t"], a["codes"], a["dirs"],
                a["rail"], a["g_prev"], self.elastic_scale, self._struct_jb,
                float(self.options.reuse_limit), a["stale"], a["guard"], self._shape_peaks,
                self._node_translations, int(max_steps), a["counters"], *a["samples"],
                a["step_times"])

    def _compiled_segment(self, phase, t0, y0, t_end, settings, events, breakpoints,
                          output_times, stats, progress) -> SegmentResult:
        """`integrate.integrate_segment` with `KernelStepper`, stepped in compiled code
        (`segment_kernel.run`); the same result. Python calls back in between chunks of
        steps for ``progress`` and the aerodynamic statuses (raised or warned as the stepper
        does)."""
        from . import segment_kernel as sk

        warmup.before_stepping(self)
        lay, opts = self.layout, self.options
        a = self._loop_arrays(t0, y0, t_end, settings, events, breakpoints, output_times)
        W, bps = a["W"], a["bps"]
        chunk = 50 if progress is not None else 1 << 30
        while True:
            room = a["step_times"].size - int(W[sk.W_N_STEPS])
            if room < 2:
                a["step_times"] = np.concatenate([a["step_times"],
                                                  np.empty(a["step_times"].size)])
                room = a["step_times"].size - int(W[sk.W_N_STEPS])
            status, a["y"], a["f0"], a["lin"] = sk.run(
                *self._loop_args(a, t_end, phase, settings, min(chunk, room - 1)))
            y, f0 = a["y"], a["f0"]
            if W[sk.W_AERO] != 0.0:
                self.sys.aero_vehicle(W[sk.W_T]).kernel_status(W[sk.W_AERO],
                                                               W[sk.W_AERO_VALUE])
                W[sk.W_AERO] = 0.0
            if status == sk.START:  # the first step, guessed as integrate_segment does
                W[sk.W_H] = min(first_step(y, f0, settings, lay.elastic), settings.max_step,
                                bps[0] - t0)
                continue
            if status == sk.MIN_STEP:
                raise IntegrationError(
                    f"step size {W[sk.W_BAD_H]:.3g} s below the minimum "
                    f"{settings.min_step:g} s at t = {W[sk.W_T]:.6g} s")
            if progress is not None and int(W[sk.W_N_STEPS]):
                progress(float(W[sk.W_T]))
            if status not in (sk.CHUNK, sk.AERO):
                break
        counters, step_times = a["counters"], a["step_times"]
        samples_t, samples_y, samples_r = a["samples"]
        for name, k in (("n_rhs", sk.S_RHS), ("n_loads", sk.S_LOADS), ("n_steps", sk.S_STEPS),
                        ("n_rejected", sk.S_REJECTED), ("n_jacobian", sk.S_JACOBIAN),
                        ("n_eig", sk.S_EIG), ("n_fallback", sk.S_FALLBACK)):
            setattr(stats, name, getattr(stats, name) + int(counters[k]))
        t = float(W[sk.W_T])
        ns = int(W[sk.W_N_SAMPLES])
        record: list = []
        event = None
        if status == sk.GUARD:
            event = "diverged"
            record.append(("diverged", t, _guard_message(int(W[sk.W_GUARD]),
                                                         float(W[sk.W_GUARD_VALUE]), opts)))
        elif status == sk.EVENT:
            event = events[int(W[sk.W_HIT])].name
            record.append((event, t, None))
        return SegmentResult(t=t, y=y, f=None, event=event, times=samples_t[:ns].copy(),
                             states=samples_y[:ns].copy(), events=record,
                             step_times=[float(t0), *step_times[:int(W[sk.W_N_STEPS])]],
                             rates=samples_r[:ns].copy())


EVENT_CODES = {"apogee": 0, "ground": 1, "rail_exit": 2, "liftoff": 3}  # `segment_kernel.EV_*`


def _guard_message(code: int, value: float, opts: SolverOptions) -> str:
    """`Simulator.guard`'s message for the compiled guard's (code, value)."""
    a_max, w_max, u_max = opts.limits
    if code == 1:
        return "the state is no longer finite"
    if code == 2:
        return f"|ω| = {value:.3g} rad/s exceeds the limit {w_max:g} rad/s"
    if code == 3:
        return f"an elastic displacement of {value:.3g} m exceeds the limit {u_max:g} m"
    return (f"the angle of attack {math.degrees(value):.3g}° exceeds the limit "
            f"{math.degrees(a_max):g}°")


class KernelStepper:
    """The compiled stepper (`etd_kernel`): one call per step, per linearization, per dense
    output; aerodynamic out-of-range flags raised or warned as the numpy path does."""

    def __init__(self, sim: Simulator, phase: int, stats: Stats,
                 wait_for_warmup: bool = True):
        from . import etd_kernel

        if wait_for_warmup:
            warmup.before_stepping(sim)
        self.k = etd_kernel
        self.sim, self.phase, self.stats = sim, phase, stats
        self.P = sim.P
        self.size = sim.layout.size
        self.n = sim.layout.n
        self.jb_struct = sim._struct_jb
        self._f = sim.f(phase)
        self._prev = None
        self._none = np.zeros((0, 0), dtype=complex)
        self._h_prev = 0.0

    def _status(self, t, flags) -> None:
        if flags[0] != 0.0:
            self.sim.sys.aero_vehicle(t).kernel_status(flags[0], flags[1])

    def _fresh(self, t, y) -> bool:
        """Whether the last L still serves at (t, y): the aerodynamic share of the elastic
        stiffness moved by less than STALE_LIMIT (from the changes of dynamic pressure and
        Mach), the propellant's share of the mass likewise, ω by less than 0.1 rad/s, and it is
        less than STALE_AGE old (`dynamics.jacobian`)."""
        if self._prev is None:
            return False
        qbar, mach, burnt, w = self.sim.conditions(t, y)
        q0, m0, b0, w0, t0, ratio = self._cond
        sys = self.sim.sys
        prop_share = sys.mass.propellant_mass / sys.mass.full.mass
        d = (ratio * (abs(qbar - q0) / max(q0, 1.0) + 2.0 * abs(mach - m0))
             + abs(burnt - b0) * prop_share)
        return d < STALE_LIMIT and abs(w - w0) < 0.1 and t - t0 < STALE_AGE

    def linearize(self, t, y, force: bool = False):
        st = self.stats
        st.n_rhs += 1
        if not force and self._fresh(t, y):
            return self._prev, self._f(t, y)
        if self.n == 0:
            return LinearPart.none(self.size, self.sim.layout.elastic), self._f(t, y)
        prev = self._prev
        lam, V, Vi, CV, A, C, f0, kind, flags, ratio = self.k.linearize(
            float(t), y, self.phase, self.P, self.sim.elastic_scale, self.jb_struct,
            prev.V if prev is not None else self._none, prev.Vi if prev is not None else
            self._none, self._h_prev, self.sim.options.reuse_limit)
        self._status(t, flags)
        st.n_jacobian += 1
        st.n_loads += 1 + 2 * self.n
        st.n_fallback += int(kind == 2)
        st.n_eig += int(kind != 1)
        c = np.ascontiguousarray  # one array layout for the compiled step (one compilation)
        # The kernel does its own conditioning check (kind 2: the structural fallback).
        lin = LinearPart(c(lam), c(V), c(Vi), c(CV), c(A), c(C), self.sim.layout.elastic,
                         float("nan"), "kernel")
        self._prev = lin if kind != 2 else None
        qbar, mach, burnt, w = self.sim.conditions(t, y)
        self._cond = (qbar, mach, burnt, w, float(t), float(ratio))
        return lin, f0

    def step(self, t, y, h, f0, lin):
        self._h_prev = float(h)
        y1, err, dz, dr, flags, after = self.k.step(float(t), y, float(h), f0, lin.lam, lin.V,
                                                    lin.Vi, lin.CV, lin.A, lin.C, self.phase,
                                                    self.P)
        self.stats.n_rhs += 5
        self._status(t, flags)
        t1 = float(t) + float(h)  # as integrate_segment's t + h: the read-outs' key
        self.sim.remember("cg", t1, y1, after[:6])
        self.sim.remember("conditions", t1, y1, (float(after[6]), float(after[7]),
                                                 float(after[8]), float(after[9])))
        return y1, err, (float(t), float(h), dz, dr)

    def dense(self, lin, dense, times):
        t0, h, dz, dr = dense
        return self.k.dense(t0, h, dz, dr, np.asarray(times, dtype=float), lin.lam, lin.V,
                            lin.CV, self.size)

    def dense_rates(self, lin, dense, times):
        t0, h, dz, dr = dense
        return self.k.dense_rates(t0, h, dz, dr, np.asarray(times, dtype=float), lin.lam,
                                  lin.V, lin.CV, self.size)


def _solve_ivp_segment(f, t0, y0, t_stop, opts, atol, events, knots, times, stats):
    """A segment by `scipy.integrate.solve_ivp` (reference runs), split at the breakpoints."""
    from scipy.integrate import solve_ivp

    from .integrate import SegmentResult

    def fc(t, y):
        stats.n_rhs += 1
        return f(t, y)

    stops = [k for k in knots if t0 + 1e-12 < k < t_stop] + [t_stop]
    t, y = t0, y0
    ts, ys, rec = [], [], []
    for stop in stops:
        if not np.isfinite(stop):
            stop = t0 + opts.max_time
        evf = []
        for ev in events:
            def g(tt, yy, ev=ev):
                return ev.g(tt, yy)
            g.terminal, g.direction = ev.terminal, ev.direction
            evf.append(g)
        sel = times[(times > t) & (times <= stop)]
        sol = solve_ivp(fc, (t, stop), y, method=opts.method, rtol=opts.rtol,
                        atol=atol * 1e-2, t_eval=sel, events=evf or None, dense_output=False,
                        max_step=np.inf if opts.max_step is None else opts.max_step)
        if sol.status < 0:
            raise IntegrationError(f"{opts.method}: {sol.message} at t = {sol.t[-1]:.6g} s")
        stats.n_steps += sol.t.size
        ts.extend(sol.t.tolist())
        ys.extend(sol.y.T)
        t, y = float(sol.t[-1]) if sol.t.size else stop, sol.y[:, -1] if sol.t.size else y
        if sol.status == 1:
            for ev, te, ye in zip(events, sol.t_events, sol.y_events, strict=True):
                if te.size:
                    rec.append((ev.name, float(te[0]), None))
                    t, y = float(te[0]), ye[0]
                    ts.append(t)
                    ys.append(y)
                    st = np.array(ts)
                    return SegmentResult(t=t, y=y, f=f(t, y), event=ev.name, times=st,
                                         states=np.array(ys), events=rec)
        t = stop
    return SegmentResult(t=t, y=y, f=f(t, y), event=None, times=np.array(ts),
                         states=np.array(ys).reshape(-1, y0.size), events=rec)


__all__ = ["FlightRun", "Sampler", "Segment", "Simulator", "SolverOptions"]
