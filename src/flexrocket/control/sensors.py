"""Sensor models: an ideal reading (`control.readout`) corrupted as real sensors are.

Each scalar channel of a sensor, sampled every Δt = 1/rate, reads

    ỹ_k = sat(quant((1 + s) y_k + b₀ + b_k + w_k)),

with y_k the ideal reading at the sample, s the scale-factor error, b₀ the constant bias,
b_k the bias random walk (b_{k+1} = b_k + K √Δt ξ_k, K the ``bias_instability`` density
[unit/√s]), w_k white noise of standard deviation N √rate (N the ``noise_density``
[unit/√Hz]: a sample averages the white rate over Δt), ``quant`` rounding to the
``quantization`` step and ``sat`` clipping at ±``range``. ξ and w are independent standard
normal draws from one seeded generator per sensor, so a run repeats.

The Allan deviation of such a channel at rest (IEEE Std 952-1997, annex C) is
σ(τ)² = N²/τ + K² τ/3: the angle (velocity) random walk falls as τ^-1/2, the rate random
walk rises as τ^1/2 (`allan_deviation` computes it from a record; `allan_model` the line).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError


@dataclass(frozen=True)
class SensorModel:
    """How a sensor corrupts its ideal reading (module docstring), per channel, in the
    reading's SI unit (gyro rad/s, accelerometer m/s², barometer Pa, GNSS m and m/s).

    rate
        samples per second [Hz]; None: the controller's rate.
    noise_density
        N, the white noise's density [unit/√Hz] (a gyro's angle random walk in rad/s/√Hz).
    bias
        b₀, a constant offset [unit].
    bias_instability
        K, the density of the bias random walk [unit/√s] (rate random walk).
    scale_factor
        s, the relative scale-factor error [1] (1e-3: 1000 ppm).
    quantization
        the reading's step [unit] (0: none).
    range
        the reading's saturation ±range [unit] (inf: none).
    """

    rate: float | None = None
    noise_density: float = 0.0
    bias: float = 0.0
    bias_instability: float = 0.0
    scale_factor: float = 0.0
    quantization: float = 0.0
    range: float = np.inf

    def __post_init__(self) -> None:
        for name in ("noise_density", "bias_instability", "quantization"):
            if not getattr(self, name) >= 0.0:
                raise ConfigError(f"sensor {name}: expected a number ≥ 0, got "
                                  f"{getattr(self, name)!r}")
        if not self.range > 0.0:
            raise ConfigError(f"sensor range: expected a number > 0, got {self.range!r}")
        if self.rate is not None and not (np.isfinite(self.rate) and self.rate > 0.0):
            raise ConfigError(f"sensor rate: expected a frequency > 0, got {self.rate!r}")

    @property
    def ideal(self) -> bool:
        """Whether the model leaves the reading untouched."""
        return (self.noise_density == 0.0 and self.bias == 0.0 and self.bias_instability == 0.0
                and self.scale_factor == 0.0 and self.quantization == 0.0
                and not np.isfinite(self.range))


@dataclass(frozen=True)
class SensorSpec:
    """A sensor: its name, its signal (`control.signals` output spec, e.g.
    ``gyro@station:1.2m``) and its `SensorModel`."""

    name: str
    signal: str
    model: SensorModel = SensorModel()


def state_sensors(labels, prefix: str = "") -> list[SensorSpec]:
    """Ideal sensors of a plant's states (``state:LABEL``, the truth: for state feedback).

    Parameters
    ----------
    labels : sequence of str
        The state labels (`control.plant.Plant.states`).
    prefix : str
        Prefix of the sensors' names (the readings are named ``prefix + label``).

    Returns
    -------
    list of SensorSpec
        One per label.
    """
    return [SensorSpec(prefix + lab, f"state:{lab}") for lab in labels]


class SensorChannels:
    """The running state of a sensor's channels: the bias walk and the generator.

    Parameters
    ----------
    model : SensorModel
        The corruption.
    size : int
        The number of channels (3 for a gyro).
    period : float
        Δt [s] between samples.
    seed : int or numpy.random.SeedSequence
        The generator's seed (one per sensor: `closedloop` spawns them from the run's seed).
    """

    def __init__(self, model: SensorModel, size: int, period: float, seed) -> None:
        self.model = model
        self.period = float(period)
        self.rng = np.random.default_rng(seed)
        self.walk = np.zeros(size)
        self.sigma_white = model.noise_density / np.sqrt(self.period)
        self.sigma_walk = model.bias_instability * np.sqrt(self.period)

    def read(self, ideal: np.ndarray) -> np.ndarray:
        """One sample of the channels from their ideal values (module docstring), and the
        bias walk advanced to the next sample.

        Parameters
        ----------
        ideal : ndarray
            The ideal readings (size,), SI.

        Returns
        -------
        ndarray
            The corrupted readings (size,).
        """
        m = self.model
        if m.ideal:
            return np.array(ideal, dtype=float)
        size = self.walk.size
        out = (1.0 + m.scale_factor) * np.asarray(ideal, dtype=float) + m.bias + self.walk
        if self.sigma_white:
            out = out + self.sigma_white * self.rng.standard_normal(size)
        if self.sigma_walk:
            self.walk = self.walk + self.sigma_walk * self.rng.standard_normal(size)
        if m.quantization:
            out = np.round(out / m.quantization) * m.quantization
        if np.isfinite(m.range):
            out = np.clip(out, -m.range, m.range)
        return out


def allan_deviation(samples: np.ndarray, rate: float, taus=None) -> tuple[np.ndarray,
                                                                          np.ndarray]:
    """The overlapping Allan deviation of a rate record (IEEE Std 952-1997, eq. (C.6)):
    σ²(τ) = ½⟨(Ω̄_{k+m} − Ω̄_k)²⟩ over every start k, Ω̄ the averages over τ = m/rate,
    computed from the record's running sum.

    Parameters
    ----------
    samples : array_like
        The record (n,), one value per sample (a gyro channel's rate [rad/s]).
    rate : float
        The sample rate [Hz].
    taus : array_like, optional
        Averaging times [s] (rounded to whole samples; at most a third of the record);
        default: 40 logarithmically spaced from one sample to a ninth of the record.

    Returns
    -------
    taus : ndarray
        The averaging times used [s].
    adev : ndarray
        σ(τ) [the samples' unit].
    """
    x = np.asarray(samples, dtype=float).ravel()
    n = x.size
    if n < 9:
        raise ConfigError(f"Allan deviation: need at least 9 samples, got {n}")
    if taus is None:
        m = np.unique(np.logspace(0, np.log10(n // 9), 40).astype(int))
    else:
        m = np.unique(np.maximum(np.round(np.asarray(taus, dtype=float) * rate), 1).astype(int))
        if m.max() > n // 3:
            raise ConfigError(f"Allan deviation: τ up to {m.max() / rate:g} s needs at least "
                              f"{3 * m.max()} samples, the record has {n}")
    theta = np.concatenate([[0.0], np.cumsum(x)]) / rate  # the integrated rate (angle)
    tau = m / rate
    adev = np.empty(m.size)
    for i, mi in enumerate(m):
        # θ_{k+2m} − 2θ_{k+m} + θ_k = τ (Ω̄_{k+m} − Ω̄_k)
        d = theta[2 * mi:] - 2.0 * theta[mi:-mi] + theta[:-2 * mi]
        adev[i] = np.sqrt(0.5 * np.mean(d * d)) / tau[i]
    return tau, adev


def allan_model(taus, noise_density: float, bias_instability: float) -> np.ndarray:
    """The Allan deviation of white noise N and a bias random walk K (module docstring):
    σ(τ) = √(N²/τ + K² τ/3).

    Parameters
    ----------
    taus : array_like
        Averaging times [s].
    noise_density : float
        N [unit/√Hz].
    bias_instability : float
        K [unit/√s].

    Returns
    -------
    ndarray
        σ(τ) [unit], the shape of ``taus``.
    """
    t = np.asarray(taus, dtype=float)
    return np.sqrt(noise_density**2 / t + bias_instability**2 * t / 3.0)


__all__ = ["SensorChannels", "SensorModel", "SensorSpec", "allan_deviation", "allan_model",
           "state_sensors"]
