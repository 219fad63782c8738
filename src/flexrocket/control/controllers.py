"""Discrete-time controllers: readings in, commands out, at a fixed sample rate.

A controller is any object with ``rate`` [Hz], ``reset()`` and ``update(t, readings) ->
commands``: ``readings`` maps the sensors' signal names (``nose_gyro_y``) to their values at
the sample, the returned mapping the actuators' command names (``gimbal_pitch``) to new
commands, held until the next sample (a name left out keeps its last command). The
controller keeps its own state between calls. Built in:

* `PIDController` — loops of `PIDLoop`: u = k_p e + k_i Σ e Δt + k_d ė_f on e = r − y_f,
  the measurement through optional notch and low-pass filters (biquads by the bilinear
  transform, prewarped at their frequencies: Franklin, Powell & Workman, *Digital Control of
  Dynamic Systems*, §6.3), the derivative through a first-order filter, the integral clamped
  against wind-up when the output saturates;
* `StateFeedback` — u = −K (x − x₀) on a plant's state (a discrete LQR gain: `lqr_gain`,
  `lqr_controller`);
* `LinearController` — any discrete linear law z⁺ = A z + B m, u = C z + D m, such as a
  python-control design (`from_statespace`);
* `ApogeeController` — air brakes that aim at an apogee: the coast's apogee predicted from
  the GNSS height and vertical speed, a vertical coast with quadratic drag in the
  atmosphere's density (`ApogeeController.predicted_apogee`), and the deployment level whose
  predicted apogee is the target commanded at each sample;
* `CallableController` — a plain function ``f(t, readings) -> commands`` at a rate.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError


class Biquad:
    """A second-order section y = (b₀ + b₁z⁻¹ + b₂z⁻²)/(1 + a₁z⁻¹ + a₂z⁻²) u, direct form
    II transposed.

    Parameters
    ----------
    b : sequence of float
        (b₀, b₁, b₂).
    a : sequence of float
        (1, a₁, a₂).
    """

    def __init__(self, b, a) -> None:
        self.b = np.asarray(b, dtype=float)
        self.a = np.asarray(a, dtype=float)
        self.s1 = self.s2 = 0.0

    def __call__(self, u: float) -> float:
        """One sample through the section.

        Parameters
        ----------
        u : float
            The input sample.

        Returns
        -------
        float
            The output sample.
        """
        b0, b1, b2 = self.b
        _, a1, a2 = self.a
        y = b0 * u + self.s1
        self.s1 = b1 * u - a1 * y + self.s2
        self.s2 = b2 * u - a2 * y
        return y

    def reset(self) -> None:
        """Zero the section's state."""
        self.s1 = self.s2 = 0.0


def bilinear_biquad(num, den, rate: float, prewarp_hz: float) -> Biquad:
    """The bilinear transform of H(s) = (n₂s² + n₁s + n₀)/(d₂s² + d₁s + d₀), prewarped so
    that it matches the analogue filter at ``prewarp_hz``: s = c (z − 1)/(z + 1), c =
    ω/tan(ω T/2).

    Parameters
    ----------
    num, den : sequence of float
        (n₂, n₁, n₀) and (d₂, d₁, d₀).
    rate : float
        The sample rate [Hz].
    prewarp_hz : float
        The frequency [Hz] kept exact (below the Nyquist frequency).

    Returns
    -------
    Biquad
        The discrete section.
    """
    T = 1.0 / rate
    w = 2.0 * np.pi * prewarp_hz
    if not 0 < w * T < np.pi:
        raise ConfigError(f"filter at {prewarp_hz:g} Hz: must lie below the Nyquist "
                          f"frequency {rate / 2:g} Hz of the {rate:g} Hz controller")
    c = w / np.tan(w * T / 2.0)
    n2, n1, n0 = num
    d2, d1, d0 = den
    b = np.array([n2 * c * c + n1 * c + n0, 2 * (n0 - n2 * c * c), n2 * c * c - n1 * c + n0])
    a = np.array([d2 * c * c + d1 * c + d0, 2 * (d0 - d2 * c * c), d2 * c * c - d1 * c + d0])
    return Biquad(b / a[0], a / a[0])


def notch(frequency_hz: float, rate: float, *, width: float = 0.5,
          depth: float = 0.0) -> Biquad:
    """A notch at ``frequency_hz``: H(s) = (s² + 2 d ζ ω s + ω²)/(s² + 2 ζ ω s + ω²), ζ =
    ``width``/2 (the −3 dB width over the frequency), d = ``depth`` (0: infinite depth).

    Parameters
    ----------
    frequency_hz : float
        The notch frequency [Hz].
    rate : float
        The sample rate [Hz].
    width : float
        Its relative width [1].
    depth : float
        The gain at the notch [1].

    Returns
    -------
    Biquad
        The discrete notch, exact at its frequency.
    """
    w = 2.0 * np.pi * frequency_hz
    z = width / 2.0
    return bilinear_biquad((1.0, 2 * depth * z * w, w * w), (1.0, 2 * z * w, w * w), rate,
                           frequency_hz)


def lowpass(frequency_hz: float, rate: float, *, damping: float = 2 ** -0.5) -> Biquad:
    """A second-order low-pass ω²/(s² + 2ζωs + ω²) (Butterworth at ζ = 1/√2).

    Parameters
    ----------
    frequency_hz : float
        Its corner frequency [Hz].
    rate : float
        The sample rate [Hz].
    damping : float
        ζ [1].

    Returns
    -------
    Biquad
        The discrete filter, exact at its corner.
    """
    w = 2.0 * np.pi * frequency_hz
    return bilinear_biquad((0.0, 0.0, w * w), (1.0, 2 * damping * w, w * w), rate,
                           frequency_hz)


@dataclass(frozen=True)
class PIDLoop:
    """One PID loop: the measurement's name, the command's, the gains and the filters.

    measurement, command
        A reading's name and an actuator command's name.
    kp, ki, kd
        Gains: the command's unit per the measurement's, per its integral [·s], per its rate
        [/s].
    setpoint
        r, the measurement's target.
    notch_hz, notch_width, notch_depth
        An optional notch filter on the measurement (`notch`).
    lowpass_hz
        An optional second-order Butterworth low-pass on the measurement [Hz].
    derivative_hz
        The derivative's first-order filter corner [Hz] (None: none: a pure difference).
    limit
        ±limit on the command (also the integral's anti-wind-up bound).
    offset
        Added to the command (the trim value).
    """

    measurement: str
    command: str
    kp: float = 0.0
    ki: float = 0.0
    kd: float = 0.0
    setpoint: float = 0.0
    notch_hz: float | None = None
    notch_width: float = 0.5
    notch_depth: float = 0.0
    lowpass_hz: float | None = None
    derivative_hz: float | None = None
    limit: float = np.inf
    offset: float = 0.0


class PIDLoopState:
    """A `PIDLoop` running at ``rate`` [Hz]: its filters, integral and derivative state.

    Parameters
    ----------
    loop : PIDLoop
        The loop.
    rate : float
        The sample rate [Hz].
    """

    def __init__(self, loop: PIDLoop, rate: float) -> None:
        self.loop = loop
        self.T = 1.0 / rate
        self.filters = []
        if loop.notch_hz is not None:
            self.filters.append(notch(loop.notch_hz, rate, width=loop.notch_width,
                                      depth=loop.notch_depth))
        if loop.lowpass_hz is not None:
            self.filters.append(lowpass(loop.lowpass_hz, rate))
        # the derivative: Tustin of s/(τs + 1), τ = 1/(2π f); without a filter the backward
        # difference (e_k − e_{k−1})/T (Tustin's pure s would ring at the Nyquist frequency)
        if loop.derivative_hz is None:
            self.d_a, self.d_b = 0.0, 1.0 / self.T
        else:
            tau = 1.0 / (2.0 * np.pi * loop.derivative_hz)
            self.d_a = (2.0 * tau - self.T) / (2.0 * tau + self.T)
            self.d_b = 2.0 / (2.0 * tau + self.T)
        self.reset()

    def reset(self) -> None:
        """Zero the filters, the integral and the derivative."""
        for f in self.filters:
            f.reset()
        self.integral = 0.0
        self.e_prev: float | None = None
        self.d = 0.0

    def update(self, y: float) -> float:
        """One sample of the measurement through the loop.

        Parameters
        ----------
        y : float
            The measurement.

        Returns
        -------
        float
            The loop's command, within ±limit.
        """
        lp = self.loop
        for f in self.filters:
            y = f(y)
        e = lp.setpoint - y
        if self.e_prev is None:  # the first sample: no difference yet
            self.e_prev = e
        # ė by the filtered difference: d_k = a d_{k−1} + b (e_k − e_{k−1})
        self.d = self.d_a * self.d + self.d_b * (e - self.e_prev)
        self.e_prev = e
        integral = self.integral + e * self.T
        u = lp.offset + lp.kp * e + lp.ki * integral + lp.kd * self.d
        if abs(u) <= lp.limit or (u > 0) != (e * lp.ki > 0):  # anti-wind-up: clamp
            self.integral = integral
        return min(max(u, -lp.limit), lp.limit)


@dataclass
class PIDController:
    """Loops of `PIDLoop` sampled together at ``rate`` [Hz] (module docstring); a command
    driven by two loops gets their sum. From ``until`` [s] on (e.g. burnout, after which a
    gimbal has no authority) every command is zero and the loops rest."""

    loops: tuple[PIDLoop, ...]
    rate: float
    until: float = np.inf
    _state: list = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.loops:
            raise ConfigError("a PID controller needs at least one loop")
        _check_rate(self.rate)
        self._state = [PIDLoopState(lp, self.rate) for lp in self.loops]

    @property
    def measurements(self) -> tuple[str, ...]:
        """The readings the controller needs."""
        return tuple(dict.fromkeys(lp.measurement for lp in self.loops))

    @property
    def commands(self) -> tuple[str, ...]:
        """The commands it gives."""
        return tuple(dict.fromkeys(lp.command for lp in self.loops))

    def reset(self) -> None:
        """Zero the loops' filters and integrals."""
        for s in self._state:
            s.reset()

    def update(self, t: float, readings: Mapping[str, float]) -> dict[str, float]:
        """One sample (module docstring).

        Parameters
        ----------
        t : float
            The sample's time [s].
        readings : mapping of str to float
            The sensors' readings by name.

        Returns
        -------
        dict of str to float
            The commands by name.
        """
        out: dict[str, float] = {}
        if t >= self.until:
            return dict.fromkeys(self.commands, 0.0)
        for s in self._state:
            lp = s.loop
            u = s.update(float(_reading(readings, lp.measurement)))
            out[lp.command] = out.get(lp.command, 0.0) + u
        return out


@dataclass
class StateFeedback:
    """u = u₀ − K (x − x₀) on named readings x (module docstring), at ``rate`` [Hz].

    gain
        K, (n_commands, n_states).
    states, commands
        The readings' names (the state's order) and the commands' names.
    reference
        x₀ (n_states,); default zero.
    offset
        u₀ (n_commands,); default zero.
    limit
        ±limit on every command.
    """

    gain: np.ndarray
    states: tuple[str, ...]
    commands: tuple[str, ...]
    rate: float
    reference: np.ndarray | None = None
    offset: np.ndarray | None = None
    limit: float = np.inf

    def __post_init__(self) -> None:
        _check_rate(self.rate)
        self.gain = np.atleast_2d(np.asarray(self.gain, dtype=float))
        if self.gain.shape != (len(self.commands), len(self.states)):
            raise ConfigError(f"state feedback: the gain is {self.gain.shape}, expected "
                              f"({len(self.commands)}, {len(self.states)}) for the commands "
                              f"and states named")

    def reset(self) -> None:
        """Nothing to reset: the law has no state."""

    def update(self, t: float, readings: Mapping[str, float]) -> dict[str, float]:
        """One sample.

        Parameters
        ----------
        t : float
            The sample's time [s].
        readings : mapping of str to float
            The readings by name (every name in ``states``).

        Returns
        -------
        dict of str to float
            The commands by name.
        """
        x = np.array([_reading(readings, s) for s in self.states])
        if self.reference is not None:
            x = x - self.reference
        u = -self.gain @ x
        if self.offset is not None:
            u = u + self.offset
        u = np.clip(u, -self.limit, self.limit)
        return dict(zip(self.commands, u.tolist(), strict=True))


@dataclass
class LinearController:
    """A discrete linear controller z_{k+1} = A z_k + B m_k, u_k = C z_k + D m_k at ``rate``
    [Hz], from the named readings m to the named commands u — what a design in
    python-control gives (`from_statespace`).

    A, B, C, D
        Its matrices (n, n), (n, p), (m, n), (m, p).
    readings, commands
        The names of m's and u's entries.
    limit
        ±limit on every command.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    readings: tuple[str, ...]
    commands: tuple[str, ...]
    rate: float
    limit: float = np.inf

    def __post_init__(self) -> None:
        _check_rate(self.rate)
        self.A, self.B, self.C, self.D = (np.atleast_2d(np.asarray(m, dtype=float))
                                          for m in (self.A, self.B, self.C, self.D))
        n, p, m = self.A.shape[0], len(self.readings), len(self.commands)
        want = {"A": (n, n), "B": (n, p), "C": (m, n), "D": (m, p)}
        for name, shape in want.items():
            got = getattr(self, name).shape
            if n == 0 and name in "BC" and 0 in got:
                setattr(self, name, np.zeros(shape))
                continue
            if got != shape:
                raise ConfigError(f"linear controller: {name} is {got}, expected {shape} for "
                                  f"{p} readings and {m} commands")
        self.reset()

    def reset(self) -> None:
        """Zero the controller's state."""
        self.z = np.zeros(self.A.shape[0])

    def update(self, t: float, readings: Mapping[str, float]) -> dict[str, float]:
        """One sample.

        Parameters
        ----------
        t : float
            The sample's time [s].
        readings : mapping of str to float
            The readings by name (every name in ``readings``).

        Returns
        -------
        dict of str to float
            The commands by name.
        """
        m = np.array([_reading(readings, r) for r in self.readings])
        u = self.C @ self.z + self.D @ m
        self.z = self.A @ self.z + self.B @ m
        u = np.clip(u, -self.limit, self.limit)
        return dict(zip(self.commands, u.tolist(), strict=True))


def from_statespace(sys, readings, commands, *, limit: float = np.inf) -> LinearController:
    """A `LinearController` of a discrete state space — a python-control ``StateSpace``
    with its ``dt`` (or anything with ``A``, ``B``, ``C``, ``D`` and ``dt``).

    Parameters
    ----------
    sys : control.StateSpace
        The discrete controller, from the readings to the commands.
    readings, commands : sequence of str
        Its inputs' and outputs' names.
    limit : float
        ±limit on every command.

    Returns
    -------
    LinearController
        At the rate 1/dt.
    """
    dt = getattr(sys, "dt", None)
    if dt is None or dt is True or not dt or dt <= 0:
        raise ConfigError(f"a flown controller is discrete: its state space needs a sample "
                          f"time dt > 0 (got dt = {dt!r}); discretize it first (control.c2d)")
    return LinearController(sys.A, sys.B, sys.C, sys.D, tuple(readings), tuple(commands),
                            1.0 / float(dt), limit=limit)


def lqr_gain(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
             rate: float) -> np.ndarray:
    """The discrete LQR gain of the continuous plant (A, B) sampled with a zero-order hold
    at ``rate``: K = (R + Γᵀ S Γ)⁻¹ Γᵀ S Φ, S the discrete Riccati equation's solution.

    Parameters
    ----------
    A, B : ndarray
        The continuous plant (n, n), (n, m).
    Q, R : ndarray
        The state and input weights (n, n), (m, m).
    rate : float
        The sample rate [Hz].

    Returns
    -------
    ndarray
        K (m, n) for u_k = −K x_k.
    """
    from scipy.linalg import solve_discrete_are
    from scipy.signal import cont2discrete

    n, m = B.shape
    Phi, Gam, *_ = cont2discrete((A, B, np.eye(n), np.zeros((n, m))), 1.0 / rate, "zoh")
    S = solve_discrete_are(Phi, Gam, Q, R)
    return np.linalg.solve(R + Gam.T @ S @ Gam, Gam.T @ S @ Phi)


def lqr_controller(plant, Q, R, rate: float, *, states=None, limit: float = np.inf,
                   sensor_prefix: str = "") -> StateFeedback:
    """A discrete LQR state feedback designed on a `control.plant.Plant` (`lqr_gain` of its
    (A, B) on the chosen ``states``), about the plant's flight point: u = −K (x − x₀), its
    readings the plant's state labels (fly them with `state_sensors`).

    Parameters
    ----------
    plant : control.plant.Plant
        The plant; its inputs the commands.
    Q, R : array_like
        The weights on the chosen states (k, k) and the inputs (m, m).
    rate : float
        The sample rate [Hz].
    states : sequence of str, optional
        The state labels fed back (default all; leave out the states the inputs cannot
        reach, such as the roll of a TVC plant, or the Riccati equation has no solution).
    limit : float
        ±limit on every command.
    sensor_prefix : str
        Prefix of the readings' names (as `state_sensors` gives them).

    Returns
    -------
    StateFeedback
        The law, its reference x₀ the plant's flight point.
    """
    from ..dynamics.equations import ELASTIC_START, OMEGA_START, VELOCITY_START

    labels = list(plant.states)
    states = labels if states is None else list(states)
    try:
        idx = [labels.index(s) for s in states]
    except ValueError as exc:
        raise ConfigError(f"lqr: {exc}; the plant's states are: {', '.join(labels)}") from None
    A, B = plant.A[np.ix_(idx, idx)], plant.B[idx]
    K = lqr_gain(A, B, np.atleast_2d(Q), np.atleast_2d(R), rate)
    y = plant.point.y
    n = (len(labels) - 9) // 2
    x0 = np.concatenate([np.zeros(3), y[VELOCITY_START:VELOCITY_START + 3],
                         y[OMEGA_START:OMEGA_START + 3],
                         y[ELASTIC_START:ELASTIC_START + 2 * n]])[idx]
    return StateFeedback(K, tuple(sensor_prefix + s for s in states),
                         tuple(plant.input_names), rate, reference=x0, limit=limit)


@dataclass
class ApogeeController:
    """Air brakes aimed at ``target`` [m above the site] (module docstring). From ``after``
    [s] on (burnout), each sample commands the deployment level whose predicted apogee — the
    brakes held at that level for the rest of the coast (`predicted_apogee`) — is the target:
    1 while even full brakes leave it above, 0 once the stowed vehicle falls short of it,
    between them the root (regula falsi, to 0.5 m). A model-predictive law: no gain to tune;
    the actuator's rate limit bounds how fast it follows.

    height, vertical_speed
        The readings' names (GNSS: ``gnss_z``, ``gnss_vz``).
    command
        The air brakes' command name.
    drag_area_per_mass
        C_D A/m of the vehicle with the brakes stowed [m²/kg]: a number, or a callable of
        the Mach number (then ``speed_of_sound`` is needed).
    brake_area_per_mass
        ΔC_D,max S_ref/m of the brakes at full deployment [m²/kg].
    density
        ρ(h) [kg/m³], a callable of the height above the site (vectorized).
    speed_of_sound
        a(h) [m/s], a callable of the height above the site (vectorized), for a
        Mach-dependent drag.
    gravity
        g [m/s²].
    """

    target: float
    command: str
    drag_area_per_mass: float | Callable
    brake_area_per_mass: float
    density: Callable
    rate: float
    speed_of_sound: Callable | None = None
    height: str = "gnss_z"
    vertical_speed: str = "gnss_vz"
    after: float = 0.0
    gravity: float = 9.80665

    def __post_init__(self) -> None:
        _check_rate(self.rate)
        if not self.target > 0:
            raise ConfigError(f"apogee controller: target {self.target!r} m must be > 0")
        if not self.brake_area_per_mass > 0:
            raise ConfigError("apogee controller: the brakes' drag area per mass must be > 0")

    def reset(self) -> None:
        """Nothing to reset: the law has no state."""

    def predicted_apogee(self, h: float, vz: float, level: float = 0.0) -> float:
        """The apogee of a vertical coast from height h with speed v_z and the brakes at
        ``level``, quadratic drag in the atmosphere's density: w = v² obeys dw/dh = −2g −
        2k(h) w, k = ρ(h) (C_D A/m + level ΔC_D S/m)/2, solved with its integrating factor,
        w(h) = e^{−2K}(w₀ − 2g ∫ e^{2K} dh), K = ∫ k dh (trapezoids on 300 heights up to the
        drag-free apogee h + v²/2g; a Mach-dependent C_D at the speeds of a first pass); the
        apogee is where w reaches 0.

        Parameters
        ----------
        h : float
            Height [m].
        vz : float
            Vertical speed [m/s].
        level : float
            The brakes' deployment level [0, 1], held.

        Returns
        -------
        float
            The predicted apogee [m]; h when descending.
        """
        if vz <= 0:
            return h
        g = self.gravity
        top = h + vz * vz / (2 * g)
        z = np.linspace(h, top, 300)
        dz = z[1] - z[0]
        rho = np.asarray(self.density(z), dtype=float)
        w = vz * vz - 2 * g * (z - h)  # the drag-free coast: the first pass's speeds
        for _ in range(2 if callable(self.drag_area_per_mass) else 1):
            cda = self.drag_area_per_mass
            if callable(cda):  # C_D A/m at the Mach of the previous pass's speed
                mach = np.sqrt(np.maximum(w, 0.0)) / np.asarray(self.speed_of_sound(z))
                cda = np.asarray(cda(mach), dtype=float)
            k = 0.5 * rho * (cda + level * self.brake_area_per_mass)
            K = np.concatenate([[0.0], np.cumsum(0.5 * (k[1:] + k[:-1]) * dz)])
            e2K = np.exp(2 * K)
            inner = np.concatenate([[0.0], np.cumsum(0.5 * (e2K[1:] + e2K[:-1]) * dz)])
            w = (vz * vz - 2 * g * inner) / e2K
        below = np.nonzero(w <= 0)[0]
        if not below.size:
            return float(top)
        j = int(below[0])
        if j == 0:
            return h
        return float(z[j - 1] + w[j - 1] / (w[j - 1] - w[j]) * dz)

    def level_for_target(self, h: float, vz: float) -> float:
        """The deployment level whose predicted apogee is the target (class docstring).

        Parameters
        ----------
        h : float
            Height [m].
        vz : float
            Vertical speed [m/s].

        Returns
        -------
        float
            The level in [0, 1].
        """
        lo, hi = 0.0, 1.0
        f_lo = self.predicted_apogee(h, vz, lo) - self.target
        if f_lo <= 0:
            return 0.0
        f_hi = self.predicted_apogee(h, vz, hi) - self.target
        if f_hi >= 0:
            return 1.0
        side = 0
        for _ in range(30):  # Illinois regula falsi
            x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
            fx = self.predicted_apogee(h, vz, x) - self.target
            if abs(fx) < 0.5:
                return x
            if fx > 0:
                lo, f_lo = x, fx
                if side == 1:
                    f_hi *= 0.5
                side = 1
            else:
                hi, f_hi = x, fx
                if side == -1:
                    f_lo *= 0.5
                side = -1
        return x

    def update(self, t: float, readings: Mapping[str, float]) -> dict[str, float]:
        """One sample.

        Parameters
        ----------
        t : float
            The sample's time [s].
        readings : mapping of str to float
            The readings by name (``height``, ``vertical_speed``).

        Returns
        -------
        dict of str to float
            The deployment level by the command's name.
        """
        if t < self.after:
            return {self.command: 0.0}
        h = float(_reading(readings, self.height))
        vz = float(_reading(readings, self.vertical_speed))
        return {self.command: self.level_for_target(h, vz)}


@dataclass
class CallableController:
    """``function(t, readings) -> commands`` called at ``rate`` [Hz]; ``reset`` calls
    ``on_reset`` if given."""

    function: Callable[[float, Mapping[str, float]], Mapping[str, float]]
    rate: float
    on_reset: Callable[[], None] | None = None

    def __post_init__(self) -> None:
        _check_rate(self.rate)

    def reset(self) -> None:
        """Call ``on_reset``, if any."""
        if self.on_reset is not None:
            self.on_reset()

    def update(self, t: float, readings: Mapping[str, float]) -> Mapping[str, float]:
        """One sample: the function's commands.

        Parameters
        ----------
        t : float
            The sample's time [s].
        readings : mapping of str to float
            The readings by name.

        Returns
        -------
        mapping of str to float
            The commands by name (None: none changed).
        """
        out = self.function(t, readings)
        return {} if out is None else out


def _reading(readings: Mapping[str, float], name: str) -> float:
    try:
        return readings[name]
    except KeyError:
        raise ConfigError(f"the controller reads {name!r}, which no sensor gives; the "
                          f"readings are: {', '.join(readings) or 'none'}") from None


def _check_rate(rate) -> None:
    if not (isinstance(rate, (int, float)) and np.isfinite(rate) and rate > 0):
        raise ConfigError(f"controller rate: expected a frequency > 0 [Hz], got {rate!r}")


__all__ = ["ApogeeController", "Biquad", "CallableController", "LinearController",
           "PIDController", "PIDLoop", "from_statespace",
           "PIDLoopState",
           "StateFeedback", "bilinear_biquad", "lowpass", "lqr_controller", "lqr_gain",
           "notch"]
