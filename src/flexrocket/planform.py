"""Fin planforms: trapezoidal, elliptical and free-form, as leading edge and chord over the span.

A planform is described in its own coordinates: x aft of the root leading edge [m], y from the
root along the span [m], η = y / s. Each kind gives the leading edge x_LE(η) and the chord
c(η) at every span station, its outline polygon, and the span integrals the aerodynamics and
the structure need, exactly:

- trapezoid: x_LE = x_t η, c = c_r + (c_t − c_r) η (TD eqs. 3.30–3.34, 3.70);
- elliptical (OpenRocket's: the half ellipse on the root chord): x_LE = (c_r/2)(1 − √(1−η²)),
  c = c_r √(1−η²); area π c_r s/4, MAC 8c_r/(3π), MAC leading edge c_r/2 − 4c_r/(3π), MAC
  span 4s/(3π), roll integral ∫c (r+y)² dy = c_r s (π r²/4 + 2 r s/3 + π s²/16);
- free-form: any simple polygon of (x, y) points with its root on y = 0, convex or not. A
  span line may cross it more than twice (a notched or forked fin): the station then holds
  several chord pieces, c(η) is their summed length (what the area integrals need) and
  x_LE(η) the foremost leading edge. Between its vertices' span stations the crossings are
  linear in y, so 3-point Gauss on each interval is exact for every integral below.
  `Planform.single_chord` says whether every station is one piece (the structured fin mesh
  and the flutter strips need it; the mesher meshes any other outline unstructured).

Every kind also has an equivalent trapezoid — the same root chord, span and area, swept to
put its centroid where the planform's is — for the parts of flexrocket that model fins as
trapezoids (the supersonic carry-over, the planar stability model, the TN 4197 estimate).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .errors import ConfigError

PLANFORMS = ("trapezoid", "elliptical", "free-form")
_G3X = np.array([-math.sqrt(0.6), 0.0, math.sqrt(0.6)])
_G3W = np.array([5.0, 8.0, 5.0]) / 9.0


@dataclass(frozen=True)
class SpanIntegrals:
    """Area S [m²], MAC length, its leading edge (aft of the root LE) and span station [m], the
    roll integral ∫c (r + y)² dy [m⁴] at root radius r, and the centroid x [m]."""

    area: float
    mac: float
    mac_lead: float
    mac_span: float
    roll: float
    centroid_x: float


def _check_points(points: np.ndarray, where: str) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 3 or not np.all(np.isfinite(p)):
        raise ConfigError(f"{where}: expected at least 3 finite (x, y) points, got {points!r}")
    if np.any(p[:, 1] < -1e-12):
        raise ConfigError(f"{where}: span coordinates y must be >= 0 (the root at y = 0)")
    if not np.any(np.abs(p[:, 1]) <= 1e-12):
        raise ConfigError(f"{where}: no point on the root (y = 0)")
    return p


def _intersections(p: np.ndarray, y: float) -> np.ndarray:
    """x of the outline's crossings of the span line y, sorted (vertices counted once), so
    that pairs (x₀, x₁), (x₂, x₃), … are the chord pieces inside the outline."""
    a, b = p, np.roll(p, -1, axis=0)
    lo, hi = np.minimum(a[:, 1], b[:, 1]), np.maximum(a[:, 1], b[:, 1])
    sel = (lo <= y) & (y < hi) & (hi > lo)
    t = (y - a[sel, 1]) / (b[sel, 1] - a[sel, 1])
    return np.sort(a[sel, 0] + t * (b[sel, 0] - a[sel, 0]))


def _segments_cross(p: np.ndarray) -> tuple[int, int] | None:
    """The first pair of non-adjacent outline edges that touch or cross, else None (repeated
    points, e.g. a closing copy of the first, are passed over)."""
    keep = np.any(p != np.roll(p, -1, axis=0), axis=1)
    p = p[keep]
    a, b = p, np.roll(p, -1, axis=0)
    n = len(p)
    d = b - a
    for i in range(n):
        j = np.arange(i + 2, n if i > 0 else n - 1)  # edges not sharing a vertex with i
        if not j.size:
            continue
        # solve a_i + t d_i = a_j + u d_j for t, u in [0, 1]
        den = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
        w = a[j] - a[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[:, 0] * d[j, 1] - w[:, 1] * d[j, 0]) / den
            u = (w[:, 0] * d[i, 1] - w[:, 1] * d[i, 0]) / den
        hit = (np.abs(den) > 1e-300) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
        if hit.any():
            return i, int(j[np.argmax(hit)])
    return None


@lru_cache(maxsize=64)
def _outline_facts(points: tuple) -> tuple[tuple[int, int] | None, bool]:
    """(the first pair of edges that cross, or None; whether every span station is one chord
    piece) of a free-form outline. Both are O(n²) in its points and a planform is rebuilt
    wherever a fin set is (a thickness study, every ``FinSet.shape()``): worked out once per
    outline."""
    p = np.asarray(points, dtype=float)
    ys = np.unique(p[:, 1])
    single = all(_intersections(p, y).size == 2 for y in 0.5 * (ys[1:] + ys[:-1]))
    return _segments_cross(p), single


@dataclass(frozen=True)
class Planform:
    """One fin's planform (module docstring). ``points`` only for free-form fins."""

    kind: str
    root_chord: float
    span: float
    tip_chord: float = 0.0
    sweep: float = 0.0
    points: tuple = ()

    def __post_init__(self) -> None:
        if self.kind not in PLANFORMS:
            raise ConfigError(f"fin planform: expected one of {PLANFORMS}, got {self.kind!r}")
        if self.kind == "free-form":
            _check_points(self.points, "fin points")
            hit = _outline_facts(tuple(map(tuple, self.points)))[0]
            if hit is not None:
                i, j = hit
                raise ConfigError(
                    f"fin points: the outline crosses itself (edge {i + 1}, from point "
                    f"{i + 1}, meets edge {j + 1}); expected a simple polygon")

    @property
    def single_chord(self) -> bool:
        """True when every span station is one chord piece (always, but for free-form
        outlines that a span line crosses more than twice)."""
        return self.kind != "free-form" or _outline_facts(tuple(map(tuple, self.points)))[1]

    # -- shape -------------------------------------------------------------------------------
    def _pts(self) -> np.ndarray:
        return np.asarray(self.points, dtype=float)

    def leading_edge(self, eta) -> np.ndarray:
        """x_LE(η) aft of the root leading edge [m].

        For a free-form outline with several chord pieces at a station, the foremost one's.

        Parameters
        ----------
        eta : float or array_like
            Span stations η = y / s, clipped to [0, 1].

        Returns
        -------
        ndarray
            x_LE [m], shaped as ``eta``.
        """
        e = np.clip(np.asarray(eta, dtype=float), 0.0, 1.0)
        if self.kind == "trapezoid":
            return self.sweep * e
        if self.kind == "elliptical":
            return 0.5 * self.root_chord * (1.0 - np.sqrt(1.0 - e * e))
        return self._edges(e)[0]

    def chord(self, eta) -> np.ndarray:
        """c(η) [m]: the summed length of the station's chord pieces.

        Parameters
        ----------
        eta : float or array_like
            Span stations η = y / s, clipped to [0, 1].

        Returns
        -------
        ndarray
            c [m], shaped as ``eta`` (0 where a free-form span line misses the outline).
        """
        e = np.clip(np.asarray(eta, dtype=float), 0.0, 1.0)
        if self.kind == "trapezoid":
            return self.root_chord + (self.tip_chord - self.root_chord) * e
        if self.kind == "elliptical":
            return self.root_chord * np.sqrt(np.maximum(1.0 - e * e, 0.0))
        return self._edges(e)[1]

    def _edges(self, e: np.ndarray):
        """(foremost leading edge, summed chord, first moment Σ(x₁² − x₀²)/2) of the chord
        pieces at stations η, x from the root leading edge."""
        p = self._pts()
        x0 = p[np.abs(p[:, 1]) <= 1e-12, 0].min()  # the root leading edge
        flat = np.atleast_1d(e)
        lead, chord, moment = np.zeros(flat.size), np.zeros(flat.size), np.zeros(flat.size)
        top = p[:, 1].max()
        for i, ei in enumerate(flat):
            y = min(ei * self.span, top * (1 - 1e-12))
            xs = _intersections(p, y) - x0
            if xs.size >= 2:
                a, b = xs[0:-1:2], xs[1::2]
                lead[i], chord[i] = xs[0], float(np.sum(b - a))
                moment[i] = 0.5 * float(np.sum(b * b - a * a))
        shape = np.shape(e)
        return lead.reshape(shape), chord.reshape(shape), moment.reshape(shape)

    def outline(self, n: int = 2000) -> np.ndarray:
        """The outline (k, 2) of (x aft of the root LE, y): leading edge root to tip, then the
        trailing edge tip to root.

        A free-form outline is its own points, in their given order, shifted to the root LE.

        Parameters
        ----------
        n : int
            Points along the elliptical outline (unused by the other kinds: a trapezoid gives its 4
            corners).

        Returns
        -------
        ndarray
            (k, 2) outline points (x, y) [m].
        """
        if self.kind == "free-form":
            p = self._pts().copy()
            p[:, 0] -= p[np.abs(p[:, 1]) <= 1e-12, 0].min()
            return p
        if self.kind == "trapezoid":
            c, s, xt, ct = self.root_chord, self.span, self.sweep, self.tip_chord
            return np.array([[0.0, 0.0], [xt, s], [xt + ct, s], [c, 0.0]])
        th = np.linspace(0.0, math.pi, n)
        c, s = self.root_chord, self.span
        return np.column_stack([0.5 * c * (1 - np.cos(th)), s * np.sin(th)])

    # -- integrals ---------------------------------------------------------------------------
    def integrals(self, root_radius: float) -> SpanIntegrals:
        """The span integrals (module docstring) at root radius ``root_radius`` [m].

        Parameters
        ----------
        root_radius : float
            Radius r of the fin root from the body axis [m] (only the roll integral uses it).

        Returns
        -------
        SpanIntegrals
            Area [m²], MAC, its leading edge and span station [m], roll integral ∫c (r + y)² dy
            [m⁴], centroid x [m], all in the planform's coordinates.
        """
        r, s, cr = float(root_radius), self.span, self.root_chord
        if self.kind == "elliptical":
            area = math.pi * cr * s / 4
            return SpanIntegrals(area, 8 * cr / (3 * math.pi), cr / 2 - 4 * cr / (3 * math.pi),
                                 4 * s / (3 * math.pi),
                                 cr * s * (math.pi * r * r / 4 + 2 * r * s / 3
                                           + math.pi * s * s / 16), cr / 2)
        if self.kind == "trapezoid":
            ct, xt = self.tip_chord, self.sweep
            area = 0.5 * (cr + ct) * s
            mac = 2.0 / 3.0 * (cr * cr + cr * ct + ct * ct) / (cr + ct)
            lead = xt / 3.0 * (cr + 2.0 * ct) / (cr + ct)
            span = s / 3.0 * (cr + 2.0 * ct) / (cr + ct)
            roll = ((cr + ct) / 2.0 * r * r * s + (cr + 2.0 * ct) / 3.0 * r * s * s
                    + (cr + 3.0 * ct) / 12.0 * s**3)
            xc = (xt * (cr + 2 * ct) + cr * cr + cr * ct + ct * ct) / (3 * (cr + ct))
            return SpanIntegrals(area, mac, lead, span, roll, xc)
        # free-form: exact Gauss on each interval between the vertices' span stations
        ys = np.unique(self._pts()[:, 1])
        a, b = ys[:-1], ys[1:]
        y = (0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * _G3X[None, :]).ravel()
        w = (0.5 * (b - a)[:, None] * _G3W[None, :]).ravel()
        lo, c, moment = self._edges(y / s)
        area = float(w @ c)
        mac = float(w @ (c * c)) / area
        return SpanIntegrals(area, mac, float(w @ (lo * c)) / area, float(w @ (y * c)) / area,
                             float(w @ (c * (r + y) ** 2)), float(w @ moment) / area)

    def equivalent_trapezoid(self) -> tuple[float, float]:
        """(tip chord, sweep) of the trapezoid with this root chord, span, area and centroid.

        The tip chord is clipped at 0 (then the area is not matched) for an outline of less area
        than the triangle on its root chord.

        Returns
        -------
        tip_chord : float
            Tip chord c_t [m].
        sweep : float
            Tip leading edge x_t aft of the root leading edge [m] (a length, not an angle).
        """
        if self.kind == "trapezoid":
            return self.tip_chord, self.sweep
        g = self.integrals(0.0)
        cr, s = self.root_chord, self.span
        ct = max(2 * g.area / s - cr, 0.0)
        sweep = (3 * (cr + ct) * g.centroid_x - (cr * cr + cr * ct + ct * ct)) / (cr + 2 * ct)
        return ct, sweep


def free_form(points) -> Planform:
    """A free-form planform from its (x, y) points: root chord and span from the outline.

    Parameters
    ----------
    points : array_like
        (n, 2) outline vertices (x aft, y along the span) [m], n ≥ 3, y ≥ 0, at least two of
        them on the root y = 0; a simple polygon.

    Returns
    -------
    Planform
        Kind ``free-form``, root chord the extent of the root points [m], span the largest y
        [m], the points as given.

    Raises
    ------
    ConfigError
        If the points are too few, not finite, below the root, without a root chord, or the
        outline crosses itself.
    """
    p = _check_points(points, "fin points")
    root = p[np.abs(p[:, 1]) <= 1e-12, 0]
    cr = float(root.max() - root.min())
    if not cr > 0:
        raise ConfigError("fin points: the root (y = 0) needs two points a chord apart")
    span = float(p[:, 1].max())
    if not span > 0:
        raise ConfigError("fin points: no point off the root (y > 0)")
    shape = Planform("free-form", cr, span, points=tuple(map(tuple, p.tolist())))
    return shape


__all__ = ["PLANFORMS", "Planform", "SpanIntegrals", "free_form"]
