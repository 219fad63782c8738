"""Wind along the flight: a steady profile over altitude, discrete 1-cosine gusts and Dryden
turbulence, summed into one air velocity in the inertial frame I (x east, y north, z up) [m/s].

* **Profile** — constant, power law v(z) = v_ref (z/z_ref)^α above the site (z the height
  above the site, the usual engineering form, α = 1/7 for open terrain), or a table of speed
  and direction over altitude. Directions are meteorological: where the wind blows FROM,
  clockwise from north (a wind "from 270°" blows toward the east).
* **1-cosine gust** (MIL-F-8785C §3.7.4, Hoblit *Gust Loads on Aircraft* §3) — a frozen
  discrete gust of peak ``amplitude`` and length L along the flight path, met at
  ``start_time``: v = (A/2)(1 − cos 2πx/L) for 0 ≤ x ≤ L, x the air path flown since
  ``start_time`` (the gradient distance is L/2). ``direction`` is a unit vector in I.
* **Dryden turbulence** (MIL-F-8785C §3.7.2, MIL-HDBK-1797 §B.4.6.2) — a frozen random field
  flown through at the airspeed (Taylor's hypothesis), sampled along the air path s with the
  spatial Dryden spectra
      Φ_u(Ω) = σ_u² (2L_u/π) / (1 + (L_uΩ)²),
      Φ_v(Ω) = σ_v² (L_v/π) (1 + 3(L_vΩ)²) / (1 + (L_vΩ)²)²   (and w alike),
  generated exactly on a grid of ``step`` metres (the u component is an Ornstein–Uhlenbeck
  process, v and w the two-state linear filter of the transverse form, discretized with their
  exact covariances) and read back with a C¹ interpolant. u lies along ``axis`` (the launch or
  drop direction), v and w across it. The same ``seed`` gives the same field.

The path s — the distance flown through the air, ṡ = |v_air| — is part of the flight state, so
gusts and turbulence are frozen in space whatever the speed (a vehicle at rest meets none).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from .. import schema
from ..errors import ConfigError
from .tables import UniformTable

PROFILE_KINDS = ("none", "constant", "power-law", "table")


def from_direction(speed, direction_from) -> np.ndarray:
    """Velocity (…, 3) in I of a wind of ``speed`` [m/s] blowing from ``direction_from`` [rad,
    clockwise from north].

    Parameters
    ----------
    speed : float or array_like
        Wind speed [m/s], shape (…).
    direction_from : float or array_like
        Where it blows from [rad, clockwise from north], broadcast with ``speed``.

    Returns
    -------
    ndarray
        (−V sin d, −V cos d, 0) [m/s] in I (x east, y north, z up), (…, 3).
    """
    speed = np.asarray(speed, dtype=float)
    d = np.asarray(direction_from, dtype=float)
    return np.stack([-speed * np.sin(d), -speed * np.cos(d), 0.0 * speed], axis=-1)


@dataclass(frozen=True)
class WindProfile:
    """Steady horizontal wind over height above the site [m].

    kind ``none``; ``constant`` (speed, direction); ``power-law`` (speed at
    ``reference_height``, ``exponent``); ``table`` (``heights`` (k,), ``speeds`` (k,),
    ``directions`` (k,) [rad], linear between rows, held beyond the ends).
    """

    kind: str = "none"
    speed: float = 0.0
    # the defaults are the case file's [wind] table's (`schema`, their one home)
    direction: float = schema.default_value("wind", "direction")
    reference_height: float = schema.default_value("wind", "reference_height")
    exponent: float = schema.default_value("wind", "exponent")
    heights: np.ndarray | None = None
    speeds: np.ndarray | None = None
    directions: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.kind not in PROFILE_KINDS:
            raise ConfigError(f"wind.profile: unknown kind {self.kind!r}; expected "
                              + ", ".join(PROFILE_KINDS))
        if self.kind == "power-law" and not (self.reference_height > 0 and self.exponent > 0):
            raise ConfigError("wind: power law needs reference_height > 0 and exponent > 0")
        if self.kind == "table":
            h = np.asarray(self.heights, dtype=float)
            if h.ndim != 1 or h.size < 1 or np.any(np.diff(h) <= 0):
                raise ConfigError("wind.table: heights must increase strictly")
            for name in ("speeds", "directions"):
                if np.asarray(getattr(self, name)).shape != h.shape:
                    raise ConfigError(f"wind.table: {name} must have one value per height")

    def velocity(self, height) -> np.ndarray:
        """Wind velocity (…, 3) in I at ``height`` above the site [m].

        Parameters
        ----------
        height : float or array_like
            Height above the site [m], shape (…); the power law is zero below the site.

        Returns
        -------
        ndarray
            Horizontal wind [m/s] in I, (…, 3).
        """
        z = np.asarray(height, dtype=float)
        if self.kind == "none":
            return np.zeros(z.shape + (3,))
        if self.kind == "constant":
            return from_direction(np.full(z.shape, self.speed), self.direction)
        if self.kind == "power-law":
            ratio = np.maximum(z, 0.0) / self.reference_height
            return from_direction(self.speed * ratio ** self.exponent, self.direction)
        h = np.asarray(self.heights, dtype=float)
        vel = from_direction(np.asarray(self.speeds, float), np.asarray(self.directions, float))
        return np.stack([np.interp(z, h, vel[:, i]) for i in range(3)], axis=-1)

    def table(self, z_max: float, step: float = 5.0) -> UniformTable:
        """The profile sampled for the kernel from the site up to ``z_max`` [m].

        Parameters
        ----------
        z_max : float
            Highest height above the site [m] (at least two steps are sampled).
        step : float
            Sampling step [m].

        Returns
        -------
        tables.UniformTable
            Wind velocity in I [m/s] (3 columns) over height above the site, held beyond
            the ends.
        """
        return UniformTable.from_function(self.velocity, 0.0, max(z_max, 2 * step), step)


@dataclass(frozen=True)
class Gust:
    """A 1-cosine discrete gust (module docstring): peak ``amplitude`` [m/s], ``length`` L [m]
    of air path, met at ``start_time`` [s], blowing along the unit vector ``direction`` (I)."""

    amplitude: float
    length: float
    start_time: float
    direction: tuple[float, float, float] = (1.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not self.length > 0:
            raise ConfigError(f"gust: length must be > 0 m, got {self.length}")
        if not self.start_time >= 0:
            raise ConfigError(f"gust: start time must be ≥ 0 s, got {self.start_time}")
        d = np.asarray(self.direction, dtype=float)
        if d.shape != (3,) or not np.linalg.norm(d) > 0:
            raise ConfigError("gust: direction must be a non-zero 3-vector")
        object.__setattr__(self, "direction", tuple(float(v) for v in d / np.linalg.norm(d)))

    def velocity(self, x) -> np.ndarray:
        """Gust velocity (…, 3) in I at air path ``x`` [m] since the gust began.

        Parameters
        ----------
        x : float or array_like
            Air path since the gust began [m], shape (…).

        Returns
        -------
        ndarray
            (A/2)(1 − cos 2πx/L) along ``direction`` [m/s] for 0 ≤ x ≤ L, else zero,
            (…, 3).
        """
        x = np.asarray(x, dtype=float)
        inside = (x >= 0) & (x <= self.length)
        mag = np.where(inside, 0.5 * self.amplitude * (1 - np.cos(2 * np.pi * x / self.length)),
                       0.0)
        return mag[..., None] * np.asarray(self.direction)


@dataclass(frozen=True)
class DrydenTurbulence:
    """Dryden turbulence (module docstring): intensities σ (u, v, w) [m/s], scales L (u, v, w)
    [m], ``axis`` of the u component (unit vector in I), random ``seed``, generated every
    ``step`` metres up to ``max_path`` metres of air path. MIL-F-8785C's medium/high-altitude
    scale is 533.4 m (1750 ft)."""

    intensity: tuple[float, float, float]
    # the defaults are the case file's [wind.turbulence] table's (`schema`, their one home)
    scale: tuple[float, float, float] = (schema.default_value("wind.turbulence", "scale"),) * 3
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    seed: int = schema.default_value("wind.turbulence", "seed")
    step: float | None = schema.default_value("wind.turbulence", "step")
    max_path: float = schema.default_value("wind.turbulence", "max_path")
    _table: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        sig = np.asarray(self.intensity, dtype=float)
        sc = np.asarray(self.scale, dtype=float)
        if sig.shape != (3,) or np.any(sig < 0):
            raise ConfigError("turbulence: intensity must be three values ≥ 0 m/s (u, v, w)")
        if sc.shape != (3,) or np.any(sc <= 0):
            raise ConfigError("turbulence: scale must be three lengths > 0 m (u, v, w)")
        ax = np.asarray(self.axis, dtype=float)
        if ax.shape != (3,) or not np.linalg.norm(ax) > 0:
            raise ConfigError("turbulence: axis must be a non-zero 3-vector")
        object.__setattr__(self, "axis", tuple(float(v) for v in ax / np.linalg.norm(ax)))

    @property
    def grid_step(self) -> float:
        """Sampling step along the path [m]: ``step``, or a tenth of the smallest scale."""
        return float(self.step) if self.step else 0.1 * float(min(self.scale))

    def frame(self) -> np.ndarray:
        """(3, 3) columns: the u, v, w directions in I (u = axis; v horizontal where it can).

        Returns
        -------
        ndarray
            (3, 3), orthonormal and right-handed: columns u = axis, v, w = u × v.
        """
        u = np.asarray(self.axis)
        helper = np.array([0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        v = np.cross(helper, u)
        v /= np.linalg.norm(v)
        return np.column_stack([u, v, np.cross(u, v)])

    def samples(self) -> np.ndarray:
        """(N, 3) u, v, w [m/s] on the path grid s_k = k·step (generated once).

        Returns
        -------
        ndarray
            (N, 3) [m/s] in the turbulence axes (`frame`), N = ⌈max_path/step⌉ + 1, step
            the `grid_step`; the same array on every call.
        """
        if "uvw" not in self._table:
            ds = self.grid_step
            n = int(np.ceil(self.max_path / ds)) + 1
            rng = np.random.default_rng(self.seed)
            sig, sc = np.asarray(self.intensity), np.asarray(self.scale)
            out = np.empty((n, 3))
            out[:, 0] = _ou(n, ds, sig[0], sc[0], rng)
            out[:, 1] = _transverse(n, ds, sig[1], sc[1], rng)
            out[:, 2] = _transverse(n, ds, sig[2], sc[2], rng)
            self._table["uvw"] = out
        return self._table["uvw"]

    def table(self) -> UniformTable:
        """The field in I components along the path, for the kernel.

        Returns
        -------
        tables.UniformTable
            Turbulence velocity in I [m/s] (3 columns) over air path [m] from 0 every
            `grid_step`.
        """
        return UniformTable.from_samples(0.0, self.grid_step, self.samples() @ self.frame().T)

    def velocity(self, s) -> np.ndarray:
        """Turbulence velocity (…, 3) in I at air path ``s`` [m].

        Parameters
        ----------
        s : float or array_like
            Air path [m], shape (…), at most ``max_path``.

        Returns
        -------
        ndarray
            [m/s] in I, (…, 3).

        Raises
        ------
        ConfigError
            When ``s`` exceeds ``max_path``.
        """
        s = np.asarray(s, dtype=float)
        if np.any(s > self.max_path):
            raise ConfigError(f"turbulence: air path {float(np.max(s)):.6g} m is beyond the "
                              f"generated {self.max_path:g} m (raise turbulence.max_path)")
        return self.table()(s)


def _ou(n: int, ds: float, sigma: float, scale: float, rng) -> np.ndarray:
    """Exact samples of the stationary process with Dryden's longitudinal spectrum
    (autocorrelation σ² e^{−ξ/L})."""
    a = np.exp(-ds / scale)
    out = np.empty(n)
    out[0] = sigma * rng.standard_normal()
    kick = sigma * np.sqrt(1 - a * a) * rng.standard_normal(n - 1)
    for k in range(1, n):
        out[k] = a * out[k - 1] + kick[k - 1]
    return out


def _transverse(n: int, ds: float, sigma: float, scale: float, rng) -> np.ndarray:
    """Exact samples of the stationary process with Dryden's transverse spectrum, the output
    of H(p) = σ √L (1 + √3 L p)/(1 + L p)² driven by white noise of unit intensity
    (E ξ(s)ξ(s') = δ(s − s'), p the spatial Laplace variable; its one-sided spectrum is then
    Dryden's Φ_v, variance σ²): state x' = A x + b ξ, y = c x, discretized with its exact transition
    e^{A ds} and covariance (Van Loan)."""
    if sigma == 0:
        return np.zeros(n)
    L = scale
    # 1/(1 + Lp)² = (1/L²)/(p + 1/L)²: controllable canonical form of (1 + √3 L p)/(L²(p+1/L)²).
    A = np.array([[0.0, 1.0], [-1.0 / L**2, -2.0 / L]])
    b = np.array([0.0, 1.0])
    c = sigma * np.sqrt(L) * np.array([1.0 / L**2, np.sqrt(3.0) / L])
    # Van Loan: expm([[−A, bbᵀ], [0, Aᵀ]] ds) gives the transition and the step covariance.
    vl = sla.expm(np.block([[-A, np.outer(b, b)], [np.zeros((2, 2)), A.T]]) * ds)
    Phi = vl[2:, 2:].T
    Q = Phi @ vl[:2, 2:]
    P = sla.solve_continuous_lyapunov(A, -np.outer(b, b))  # stationary covariance
    chol_q = np.linalg.cholesky(0.5 * (Q + Q.T) + 1e-30 * np.eye(2))
    x = np.linalg.cholesky(P) @ rng.standard_normal(2)
    kicks = rng.standard_normal((n, 2)) @ chol_q.T
    out = np.empty(n)
    for k in range(n):
        out[k] = c @ x
        x = Phi @ x + kicks[k]
    return out


@dataclass(frozen=True)
class WindModel:
    """Profile + gusts + turbulence: the air velocity in I at (t, height above site, path)."""

    profile: WindProfile = field(default_factory=WindProfile)
    gusts: tuple[Gust, ...] = ()
    turbulence: DrydenTurbulence | None = None

    def velocity(self, height, path, gust_starts=()) -> np.ndarray:
        """Wind (…, 3) in I [m/s] at ``height`` above the site and air ``path`` [m];
        ``gust_starts``: the air path at which each gust began (NaN: not yet met).

        Parameters
        ----------
        height : float or array_like
            Height above the site [m], shape (…).
        path : float or array_like
            Air path flown [m], broadcast with ``height``.
        gust_starts : sequence of float
            Air path [m] at which each of ``gusts`` began (NaN: not met); gusts without an
            entry are left out.

        Returns
        -------
        ndarray
            Profile + gusts + turbulence [m/s] in I, (…, 3).
        """
        out = self.profile.velocity(height)
        path = np.asarray(path, dtype=float)
        for gust, s0 in zip(self.gusts, gust_starts, strict=False):
            if np.isfinite(s0):
                out = out + gust.velocity(path - s0)
        if self.turbulence is not None:
            out = out + self.turbulence.velocity(path)
        return out

    @property
    def is_calm(self) -> bool:
        return self.profile.kind == "none" and not self.gusts and self.turbulence is None


__all__ = ["DrydenTurbulence", "Gust", "WindModel", "WindProfile", "from_direction"]
