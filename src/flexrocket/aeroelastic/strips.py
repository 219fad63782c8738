"""A lifting surface as chordwise strips carrying the modes' normal displacement.

The flutter analysis sees a fin (or a wing, or a typical section) as ``n_s`` strips along the
span. Strip j has a width Δy_j, a semichord b_j and, at ``n_g`` Gauss points along its chord,
offsets ξ from its midchord (positive aft, in the flow direction) with quadrature weights [m].
Each of the ``n`` structural modes is sampled there as the displacement normal to the surface,
w (positive toward the surface's +normal, "up"), and its chordwise slope ∂w/∂ξ.

The strip theory of `unsteady` uses each strip as a rigid chord: the L2 fit
w ≈ −h − ξ α gives the plunge h (positive down) and the pitch α (nose up) at midchord. Piston
theory uses the sampled w and ∂w/∂ξ directly, so chordwise bending enters it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial.legendre import leggauss

from ..errors import ConfigError


@dataclass(frozen=True)
class LiftingStrips:
    """Strip geometry [m] and modal normal displacement (module docstring).

    Attributes
    ----------
    width
        (n_s,) strip widths Δy [m].
    semichord
        (n_s,) semichords b [m].
    xi, weight
        (n_s, n_g) chordwise offsets from midchord (aft +) and quadrature weights [m].
    w, w_xi
        (n_s, n_g, n) normal displacement [m per unit modal coordinate] and its chordwise
        slope [1 per unit modal coordinate].
    span_station
        (n_s,) span coordinate of each strip's centre [m] (for plots).
    """

    width: np.ndarray
    semichord: np.ndarray
    xi: np.ndarray
    weight: np.ndarray
    w: np.ndarray
    w_xi: np.ndarray
    span_station: np.ndarray

    def __post_init__(self) -> None:
        ns = self.width.shape[0]
        if self.semichord.shape != (ns,) or self.xi.shape[0] != ns:
            raise ConfigError("LiftingStrips: width, semichord and xi disagree in strip count")
        if self.w.shape[:2] != self.xi.shape or self.w_xi.shape != self.w.shape:
            raise ConfigError("LiftingStrips: w and w_xi must be (n_strips, n_gauss, n_modes)")
        if np.any(self.semichord <= 0) or np.any(self.width <= 0):
            raise ConfigError("LiftingStrips: strip widths and chords must be > 0")

    @property
    def n_modes(self) -> int:
        return self.w.shape[2]

    def rigid_chord(self) -> tuple[np.ndarray, np.ndarray]:
        """(h, α), each (n_s, n): the L2 fit of w ≈ −h − ξ α over each chord (module
        docstring); exact for a chordwise-rigid mode.

        Returns
        -------
        h : ndarray
            Plunge at midchord (down +) [m per unit modal coordinate], shape ``(n_s, n)``.
        alpha : ndarray
            Pitch (nose up +) [rad per unit modal coordinate], shape ``(n_s, n)``.
        """
        wq = self.weight[:, :, None]
        xi = self.xi[:, :, None]
        m0 = wq.sum(axis=1)
        xbar = (wq * xi).sum(axis=1) / m0
        d = xi - xbar[:, None, :]
        slope = (wq * d * self.w).sum(axis=1) / (wq * d * d).sum(axis=1)
        mean = (wq * self.w).sum(axis=1) / m0
        w_mid = mean - slope * xbar  # w at ξ = 0
        return -w_mid, -slope


def chord_points(semichord: np.ndarray, n_gauss: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre offsets ξ and weights over each chord [−b, b], each (n_s, n_g).

    Parameters
    ----------
    semichord : ndarray
        Semichords b [m], shape ``(n_s,)``.
    n_gauss : int
        Gauss points per chord.

    Returns
    -------
    xi : ndarray
        Offsets from midchord (aft +) [m], shape ``(n_s, n_gauss)``.
    weight : ndarray
        Quadrature weights [m] (summing to 2b on each chord), shape ``(n_s, n_gauss)``.
    """
    x, wt = leggauss(n_gauss)
    b = np.asarray(semichord, dtype=float)[:, None]
    return b * x[None, :], b * wt[None, :]


def rigid_strips(width, semichord, h, alpha, *, n_gauss: int = 4,
                 span_station=None) -> LiftingStrips:
    """Strips whose modes are chordwise rigid: ``h`` (down +) and ``alpha`` (nose up +) at
    midchord, each (n_s, n). For a typical section, one strip of unit width.

    Parameters
    ----------
    width : array_like
        Strip widths Δy [m], shape ``(n_s,)`` (a scalar for one strip).
    semichord : array_like
        Semichords b [m], shape ``(n_s,)``.
    h : array_like
        Plunge at midchord (down +) [m per unit modal coordinate], shape ``(n_s, n)``.
    alpha : array_like
        Pitch at midchord (nose up +) [rad per unit modal coordinate], shape ``(n_s, n)``.
    n_gauss : int
        Gauss points per chord.
    span_station : array_like, optional
        Span coordinate of each strip's centre [m]; None: the cumulative widths' midpoints.

    Returns
    -------
    LiftingStrips
        w = −h − ξα and ∂w/∂ξ = −α at the Gauss points.
    """
    width = np.atleast_1d(np.asarray(width, dtype=float))
    b = np.atleast_1d(np.asarray(semichord, dtype=float))
    h = np.atleast_2d(np.asarray(h, dtype=float))
    alpha = np.atleast_2d(np.asarray(alpha, dtype=float))
    xi, wq = chord_points(b, n_gauss)
    w = -h[:, None, :] - xi[:, :, None] * alpha[:, None, :]
    w_xi = np.broadcast_to(-alpha[:, None, :], w.shape).copy()
    ys = np.cumsum(width) - 0.5 * width if span_station is None else np.asarray(span_station)
    return LiftingStrips(width, b, xi, wq, w, w_xi, np.asarray(ys, dtype=float))


__all__ = ["LiftingStrips", "chord_points", "rigid_strips"]
