"""Actuator models: the commanded inputs turned into what the vehicle feels.

An actuator drives one input group of `control.signals` (``tvc``: the gimbal's pitch and
yaw; ``fin:K``/``fins``: fin deflections; ``airbrake``: the air brakes' deployment;
``force@LOC``/``moment@LOC``: a load at a node). Each channel is a second-order servo

    ẍ = ω_n² (c − x) − 2 ζ ω_n ẋ,

driven by the command c held over each update interval Δt (a zero-order hold), or ideal
(x = c) without a natural frequency. The servo is advanced exactly over Δt (the matrix
exponential of its linear system), then its travel over the interval is bounded by the rate
limit (|x_{k+1} − x_k| ≤ ṙ_max Δt) and its position by the position limit (the rate zeroed
there). What the vehicle feels over the interval is the servo's *mean* position over it,
held (exact for the impulse it delivers while unsaturated); `ActuatorChannel.discrete` gives
the same as a linear discrete system for the closed-loop poles.

Air brakes take a deployment level in [0, 1]; the vehicle feels ΔC_D = C_D,max · level on
the reference area (``drag_coefficient``), along the body axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from ..errors import ConfigError


@dataclass(frozen=True)
class ActuatorModel:
    """An actuator's dynamics and limits (module docstring), in its input's unit (rad for
    the gimbal and the fins, the level [1] for air brakes, N or N·m for loads).

    frequency
        the servo's natural frequency ω_n/2π [Hz]; None: ideal (the position follows the
        command at once).
    damping
        ζ [1].
    limit
        the position limit ±limit (air brakes: always within [0, 1] as well).
    rate_limit
        the largest rate [unit/s].
    rate
        updates per second [Hz]; None: the controller's rate.
    drag_coefficient
        air brakes: ΔC_D at full deployment on the reference area [1].
    """

    frequency: float | None = None
    damping: float = 0.7
    limit: float = np.inf
    rate_limit: float = np.inf
    rate: float | None = None
    drag_coefficient: float = 0.0

    def __post_init__(self) -> None:
        if self.frequency is not None and not (np.isfinite(self.frequency)
                                               and self.frequency > 0):
            raise ConfigError(f"actuator frequency: expected a frequency > 0, got "
                              f"{self.frequency!r}")
        if not self.damping > 0:
            raise ConfigError(f"actuator damping: expected a number > 0, got {self.damping!r}")
        for name in ("limit", "rate_limit"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"actuator {name}: expected a number > 0, got "
                                  f"{getattr(self, name)!r}")
        if self.rate is not None and not (np.isfinite(self.rate) and self.rate > 0):
            raise ConfigError(f"actuator rate: expected a frequency > 0, got {self.rate!r}")


@dataclass(frozen=True)
class ActuatorSpec:
    """An actuator: its name, its signal (`control.signals` input spec, e.g. ``tvc``) and
    its `ActuatorModel`."""

    name: str
    signal: str
    model: ActuatorModel = ActuatorModel()


class ActuatorChannel:
    """One channel's running state (position and rate) and its exact one-interval update.

    Parameters
    ----------
    model : ActuatorModel
        Its dynamics and limits.
    period : float
        Δt [s] between updates.
    bounds : tuple of float
        The position's range (lo, hi): ±``model.limit``, or [0, 1] ∩ that for air brakes.
    """

    def __init__(self, model: ActuatorModel, period: float,
                 bounds: tuple[float, float]) -> None:
        self.model = model
        self.period = float(period)
        self.lo, self.hi = bounds
        self.x = min(max(0.0, self.lo), self.hi)
        self.v = 0.0
        self.mean = self.x
        self.limited = False  # whether the last update met a rate or position limit
        self.Phi, self.Gamma, self.H, self.J = self.discrete()
        if self.Phi.size:  # the same numbers as Python floats: the update is scalar work
            self._phi = self.Phi.tolist()
            self._gamma = self.Gamma[:, 0].tolist()
            self._mean_row = [*self.H[0].tolist(), float(self.J[0, 0])]

    def discrete(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The unsaturated channel as a linear discrete system over Δt: z_{k+1} = Φ z_k + Γ
        c_k, mean position x̄_k = H z_k + J c_k, z = (x, ẋ) (ideal: no state, x̄ = c).

        Returns
        -------
        Phi : ndarray
            (2, 2), or (0, 0) for an ideal channel.
        Gamma : ndarray
            (2, 1), or (0, 1).
        H : ndarray
            (1, 2), or (1, 0).
        J : ndarray
            (1, 1).
        """
        if self.model.frequency is None:
            return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1))
        wn = 2.0 * np.pi * self.model.frequency
        z = self.model.damping
        # augmented [x, ẋ, c] (c constant), and its running integral: one exponential of
        # [[Aa, I], [0, 0]] gives e^{Aa Δt} and ∫₀^Δt e^{Aa s} ds (Van Loan, 1978)
        Aa = np.array([[0.0, 1.0, 0.0], [-wn * wn, -2.0 * z * wn, wn * wn], [0.0, 0.0, 0.0]])
        big = np.zeros((6, 6))
        big[:3, :3] = Aa
        big[:3, 3:] = np.eye(3)
        E = expm(big * self.period)
        Ea, Ia = E[:3, :3], E[:3, 3:]
        mean_row = Ia[0] / self.period
        return Ea[:2, :2], Ea[:2, 2:3], mean_row[None, :2], mean_row[None, 2:3]

    def update(self, command: float) -> float:
        """Latch ``command`` for the coming interval: the mean position over it, and the
        state advanced to its end (module docstring's limits).

        Parameters
        ----------
        command : float
            The command [unit], held over the interval.

        Returns
        -------
        float
            The mean position over the interval [unit]: what the vehicle feels.
        """
        m = self.model
        c = float(command)
        if m.frequency is None:
            x1 = min(max(c, self.lo), self.hi)
            step = m.rate_limit * self.period
            x1 = min(max(x1, self.x - step), self.x + step)
            self.limited = x1 != c
            self.x = x1
            self.mean = x1
            return x1
        (p11, p12), (p21, p22) = self._phi
        g1, g2 = self._gamma
        h1, h2, j = self._mean_row
        x, v = self.x, self.v
        mean = h1 * x + h2 * v + j * c
        x1, v1 = p11 * x + p12 * v + g1 * c, p21 * x + p22 * v + g2 * c
        step = m.rate_limit * self.period
        limited = False
        if abs(x1 - self.x) > step:  # rate limited: the travel bounded, the mean with it
            x1 = self.x + np.copysign(step, x1 - self.x)
            mean = 0.5 * (self.x + x1)
            limited = True
        v1 = min(max(v1, -m.rate_limit), m.rate_limit)
        if x1 > self.hi or x1 < self.lo:
            x1, v1 = min(max(x1, self.lo), self.hi), 0.0
            limited = True
        mean = min(max(mean, self.lo), self.hi)
        self.limited = limited
        self.x, self.v, self.mean = float(x1), float(v1), mean
        return mean


def channel_bounds(kind: str, model: ActuatorModel) -> tuple[float, float]:
    """The position range of an input kind's channel: [0, 1] ∩ ±limit for air brakes, ±limit
    otherwise.

    Parameters
    ----------
    kind : str
        The input kind (`control.signals.INPUT_KINDS`).
    model : ActuatorModel
        Its limits.

    Returns
    -------
    tuple of float
        (lo, hi).
    """
    if kind == "airbrake":
        return 0.0, min(1.0, model.limit)
    return -model.limit, model.limit


__all__ = ["ActuatorChannel", "ActuatorModel", "ActuatorSpec", "channel_bounds"]
