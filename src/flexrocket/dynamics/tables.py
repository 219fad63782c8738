"""Uniformly sampled functions of one variable with a C¹ cubic Hermite interpolant.

The flight's right-hand side looks up the atmosphere at the current altitude, the wind profile
and the turbulence along the path. Tables on a uniform grid cost one index computation and a
cubic per lookup, the same in numpy and in the compiled kernel; a C¹ interpolant keeps the
right-hand side smooth between samples, which an adaptive integrator needs (a piecewise-linear
table would put a kink in it at every sample).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError


@dataclass(frozen=True)
class UniformTable:
    """Values y(x) (N, m) and slopes dy/dx (N, m) at x = x0 + k·dx, k = 0 … N−1.

    Outside [x0, x0 + (N−1)dx] the end value is held (slope zero): the callers state their
    ranges and check them where leaving them matters.
    """

    x0: float
    dx: float
    values: np.ndarray
    slopes: np.ndarray

    def __post_init__(self) -> None:
        v = np.ascontiguousarray(np.asarray(self.values, dtype=float).reshape(len(self.values), -1))
        d = np.ascontiguousarray(np.asarray(self.slopes, dtype=float).reshape(v.shape))
        if v.shape[0] < 2 or not self.dx > 0:
            raise ConfigError("a uniform table needs at least two samples and dx > 0")
        object.__setattr__(self, "values", v)
        object.__setattr__(self, "slopes", d)

    @property
    def x_end(self) -> float:
        return self.x0 + (self.values.shape[0] - 1) * self.dx

    @classmethod
    def from_samples(cls, x0: float, dx: float, values: np.ndarray) -> UniformTable:
        """Slopes by central differences (one-sided at the ends): exact for quadratics.

        Parameters
        ----------
        x0 : float
            Abscissa of the first sample.
        dx : float
            Sample spacing (> 0), in the units of ``x0``.
        values : ndarray
            Samples y(x0 + k·dx), shape ``(N,)`` or ``(N, m)`` (further axes flattened into m);
            N ≥ 2.

        Returns
        -------
        UniformTable
            The table with the values as ``(N, m)`` and second-order ``np.gradient`` slopes.
        """
        v = np.asarray(values, dtype=float)
        v = v.reshape(v.shape[0], -1)
        d = np.gradient(v, dx, axis=0, edge_order=2)
        return cls(x0, dx, v, d)

    @classmethod
    def from_function(cls, fn, x0: float, x1: float, dx: float) -> UniformTable:
        """Sample ``fn`` on x0, x0 + dx, … up to the first sample at or past ``x1``.

        Parameters
        ----------
        fn : callable
            ``fn(x) -> array``, vectorized over the sample abscissae ``x`` (N,), returning N
            values or ``(N, m)``.
        x0, x1 : float
            The range to cover; the last sample is at x0 + (N−1)·dx ≥ x1 (within 1e-9·dx).
        dx : float
            Sample spacing (> 0).

        Returns
        -------
        UniformTable
            `from_samples` of the sampled values.
        """
        n = int(np.ceil((x1 - x0) / dx - 1e-9)) + 1
        x = x0 + dx * np.arange(n)
        return cls.from_samples(x0, dx, np.asarray(fn(x), dtype=float).reshape(n, -1))

    def __call__(self, x) -> np.ndarray:
        """Interpolated values, shape x.shape + (m,)."""
        if isinstance(x, float | int):  # one point: the same arithmetic on Python floats
            n = self.values.shape[0]
            u = min(max((x - self.x0) / self.dx, 0.0), n - 1.0)
            k = min(int(u), n - 2)
            s = u - k
            s2, s3 = s * s, s * s * s
            return ((2 * s3 - 3 * s2 + 1) * self.values[k]
                    + (s3 - 2 * s2 + s) * self.dx * self.slopes[k]
                    + (-2 * s3 + 3 * s2) * self.values[k + 1]
                    + (s3 - s2) * self.dx * self.slopes[k + 1])
        return hermite(np.asarray(x, dtype=float), self.x0, self.dx, self.values, self.slopes)

    def pack(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(par = [x0, dx, N], values, slopes) for the compiled kernel.

        Returns
        -------
        par : ndarray
            ``(3,)``: x0, dx and the sample count N (as a float).
        values, slopes : ndarray
            The table's own ``(N, m)`` arrays (not copies).
        """
        return (np.array([self.x0, self.dx, float(self.values.shape[0])]), self.values,
                self.slopes)


def hermite(x: np.ndarray, x0: float, dx: float, values: np.ndarray,
            slopes: np.ndarray) -> np.ndarray:
    """Cubic Hermite interpolation on the uniform grid, vectorized over ``x``.

    Parameters
    ----------
    x : ndarray
        Abscissae, any shape; clamped to the grid [x0, x0 + (N−1)·dx] (the end value held).
    x0 : float
        Abscissa of the first sample.
    dx : float
        Sample spacing.
    values, slopes : ndarray
        Samples y and dy/dx at the grid points, ``(N, m)``.

    Returns
    -------
    ndarray
        Interpolated values, shape ``x.shape + (m,)``.
    """
    n = values.shape[0]
    u = np.clip((x - x0) / dx, 0.0, n - 1.0)
    k = np.minimum(np.floor(u).astype(np.int64), n - 2)
    s = (u - k)[..., None]
    s2, s3 = s * s, s * s * s
    h00 = 2 * s3 - 3 * s2 + 1
    h10 = s3 - 2 * s2 + s
    h01 = -2 * s3 + 3 * s2
    h11 = s3 - s2
    return (h00 * values[k] + h10 * dx * slopes[k] + h01 * values[k + 1]
            + h11 * dx * slopes[k + 1])


__all__ = ["UniformTable", "hermite"]
