"""Shell meshes of fin planforms in the planform's own coordinates (x aft of the root leading
edge, y along the span, the root on y = 0), before they are placed on the vehicle.

Two meshers:

- `structured_planform_mesh`: the (n_span + 1) × (n_chord + 1) grid of chord fractions at
  span stations, for planforms whose every span station is one chord piece;
- `unstructured_planform_mesh`: any simple outline, convex or not (a notched or forked fin,
  which a span line crosses more than twice). A boundary-conforming Delaunay triangulation of
  the outline sampled at the element size plus a triangular lattice inside it, each triangle
  then cut into three quadrilaterals (vertex, edge midpoints, centroid), so the MITC4 shells
  cover a polygonal outline exactly (a curve drawn with many points, like an ellipse, is
  sampled at the element size between its corners); every quadrilateral so made is convex.

Both return a `PlanformMesh`: node positions, counter-clockwise quadrilaterals and the nodes
on the root.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError

ROOT_TOL = 1e-9  # a node is on the root when |y| ≤ ROOT_TOL · span


@dataclass(frozen=True)
class PlanformMesh:
    """Nodes ``xy`` (n, 2) [m] in planform coordinates, quadrilaterals ``quads`` (m, 4) as
    indices into ``xy``, counter-clockwise in (x, y), and ``grid`` (n_span + 1, n_chord + 1)
    of node indices for a structured mesh (root row first), None otherwise."""

    xy: np.ndarray
    quads: np.ndarray
    grid: np.ndarray | None = None

    @property
    def root(self) -> np.ndarray:
        """Indices of the nodes on the root (y = 0), in order of x."""
        span = float(np.ptp(self.xy[:, 1])) or 1.0
        on = np.flatnonzero(np.abs(self.xy[:, 1]) <= ROOT_TOL * span)
        return on[np.argsort(self.xy[on, 0], kind="stable")]

    @property
    def area(self) -> float:
        """Total area of the quadrilaterals [m²] (shoelace)."""
        q = self.xy[self.quads]
        x, y = q[..., 0], q[..., 1]
        return 0.5 * float(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y))


def structured_planform_mesh(leading_edge: np.ndarray, chord: np.ndarray, eta: np.ndarray,
                             span: float, n_chord: int) -> PlanformMesh:
    """The grid of ``n_chord`` chord fractions at the span stations ``eta`` (root first), with
    the leading edge and chord [m] given at those stations.

    Parameters
    ----------
    leading_edge : ndarray
        (n_stations,) leading-edge x [m] at each station (planform coordinates, aft of the
        root leading edge).
    chord : ndarray
        (n_stations,) chord [m] at each station.
    eta : ndarray
        (n_stations,) span fractions 0..1 of the stations, root first (y = eta · span).
    span : float
        Fin span [m].
    n_chord : int
        Elements along the chord.

    Returns
    -------
    PlanformMesh
        (n_stations · (n_chord + 1)) nodes, (n_stations − 1) · n_chord quadrilaterals and the
        node ``grid`` (n_stations, n_chord + 1).
    """
    chi = np.linspace(0.0, 1.0, n_chord + 1)[None, :]
    x = np.asarray(leading_edge, float)[:, None] + np.asarray(chord, float)[:, None] * chi
    y = np.broadcast_to((np.asarray(eta, float) * span)[:, None], x.shape)
    grid = np.arange(x.size).reshape(x.shape)
    quads = np.stack([grid[:-1, :-1], grid[:-1, 1:], grid[1:, 1:], grid[1:, :-1]], axis=-1)
    return PlanformMesh(np.column_stack([x.ravel(), y.ravel()]), quads.reshape(-1, 4), grid)


def element_size(area: float, n_quads: int) -> float:
    """The lattice spacing h [m] whose triangles, three quadrilaterals each, give about
    ``n_quads`` quadrilaterals over ``area``: 3 · area / (√3 h²/4) = n_quads.

    Parameters
    ----------
    area : float
        Planform area [m²].
    n_quads : int
        Quadrilaterals wanted (taken as at least 1).

    Returns
    -------
    float
        Lattice spacing h [m], to pass as ``size`` to `unstructured_planform_mesh`.
    """
    return math.sqrt(4.0 * math.sqrt(3.0) * area / max(int(n_quads), 1))


def unstructured_planform_mesh(outline: np.ndarray, size: float, *,
                               max_rounds: int = 12) -> PlanformMesh:
    """Quadrilaterals over the simple polygon ``outline`` (k, 2) at element size ``size`` [m].

    The outline is sampled at its corners and at equal arc lengths no longer than ``size``
    between them (`_sample_outline`); lattice points
    (spacing ``size``) at least 0.6 ``size`` inside it are added; the Delaunay triangulation
    of all of them (inside a far bounding triangle, so that collinear outline points stay
    vertices) is kept where the triangles' centroids are inside. A Delaunay triangulation need
    not contain every outline piece as an edge (near sharp corners): a missing piece is split
    at its midpoint and the triangulation redone, ``max_rounds`` times at most.

    Parameters
    ----------
    outline : ndarray
        (k, 2) vertices of the simple polygon [m] in planform coordinates, either orientation.
    size : float
        Element size (lattice spacing) [m], > 0; see `element_size`.
    max_rounds : int
        Refinements of missing outline pieces tried before giving up.

    Returns
    -------
    PlanformMesh
        Nodes and counter-clockwise quadrilaterals (three per triangle); ``grid`` is None.

    Raises
    ------
    ModelError
        When the outline has no area, the refinements do not recover the outline, or the
        triangles do not cover its area (a self-crossing outline).
    """
    from matplotlib.path import Path as MplPath
    from scipy.spatial import Delaunay

    poly = np.asarray(outline, dtype=float)
    poly = poly[np.any(poly != np.roll(poly, -1, axis=0), axis=1)]  # repeated points
    if _signed_area(poly) < 0:
        poly = poly[::-1]
    area = _signed_area(poly)
    if not (area > 0 and size > 0):
        raise ModelError(f"fin outline: nothing to mesh (area {area:.3g} m², size {size:.3g} m)")
    path = MplPath(np.vstack([poly, poly[:1]]), closed=True)
    boundary = _sample_outline(poly, size)
    inner = _lattice_inside(poly, path, size)
    for _ in range(max_rounds):
        pts = np.vstack([boundary, inner])
        tri = _triangles_inside(pts, path, Delaunay)
        missing = _missing_pieces(tri, len(boundary))
        if not missing.size:
            break
        # split each missing outline piece at its midpoint (the pieces are consecutive points)
        nxt = (missing + 1) % len(boundary)
        mids = 0.5 * (boundary[missing] + boundary[nxt])
        boundary = np.insert(boundary, missing + 1, mids, axis=0)
    else:
        raise ModelError(
            f"fin outline: the triangulation misses {missing.size} outline piece(s) after "
            f"{max_rounds} refinements (a corner too sharp for the element size {size:.3g} m?)")
    covered = 0.5 * float(np.sum(np.abs(_cross2(pts[tri[:, 1]] - pts[tri[:, 0]],
                                                 pts[tri[:, 2]] - pts[tri[:, 0]]))))
    area = _signed_area(boundary)  # the polygon meshed: curves drawn finer are sampled
    if abs(covered - area) > 1e-9 * area:
        raise ModelError(f"fin outline: the triangles cover {covered:.6g} m² of its "
                         f"{area:.6g} m² (an outline that crosses itself?)")
    xy, quads = _split_into_quads(pts, tri)
    return PlanformMesh(xy, quads)


def _signed_area(p: np.ndarray) -> float:
    return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))


def _cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


CORNER_DEG = 5.0  # an outline vertex turning more than this is kept as a mesh node


def _sample_outline(poly: np.ndarray, size: float) -> np.ndarray:
    """Points along the outline, in order: its corners (vertices turning by more than
    CORNER_DEG, and the ends of the root edges) and, between them, equal arc lengths no
    longer than ``size`` along the outline. A finely drawn curve (an ellipse given as 2000
    points) is so sampled at the element size, not at its drawing's points."""
    a, b = poly, np.roll(poly, -1, axis=0)
    prev = poly - np.roll(poly, 1, axis=0)
    turn = np.degrees(np.abs(np.arctan2(_cross2(prev, b - a), np.sum(prev * (b - a), axis=1))))
    span = float(np.ptp(poly[:, 1])) or 1.0
    on_root = np.abs(poly[:, 1]) <= ROOT_TOL * span
    root_end = on_root & ~(np.roll(on_root, 1) & np.roll(on_root, -1))
    corners = np.flatnonzero((turn > CORNER_DEG) | root_end)
    if not corners.size:
        corners = np.array([0])
    seg = np.linalg.norm(b - a, axis=1)
    out = []
    for k, i in enumerate(corners.tolist()):
        j = corners[(k + 1) % corners.size]
        idx = (np.arange(i, j if j > i else j + len(poly)) % len(poly))  # edges of this run
        cum = np.concatenate([[0.0], np.cumsum(seg[idx])])
        n = max(1, int(np.ceil(cum[-1] / size - 1e-9)))
        at = cum[-1] * np.arange(n) / n
        e = np.clip(np.searchsorted(cum, at, side="right") - 1, 0, idx.size - 1)
        t = ((at - cum[e]) / np.maximum(seg[idx][e], 1e-300))[:, None]
        out.append(a[idx][e] + t * (b[idx][e] - a[idx][e]))
    return np.vstack(out)


def _lattice_inside(poly: np.ndarray, path, size: float) -> np.ndarray:
    """Points of the triangular lattice of spacing ``size`` inside the outline and at least
    0.6 ``size`` from it."""
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    dy = size * math.sqrt(3.0) / 2.0
    rows = np.arange(lo[1] + 0.5 * dy, hi[1], dy)
    pts = []
    for k, y in enumerate(rows):
        x = np.arange(lo[0] + (0.25 + 0.5 * (k % 2)) * size, hi[0], size)
        pts.append(np.column_stack([x, np.full(x.size, y)]))
    if not pts:
        return np.zeros((0, 2))
    cand = np.vstack(pts)
    cand = cand[path.contains_points(cand)]
    if not cand.size:
        return cand.reshape(0, 2)
    a, b = poly, np.roll(poly, -1, axis=0)
    d = b - a
    rel = cand[:, None, :] - a[None, :, :]
    t = np.clip(np.sum(rel * d[None], axis=2) / np.maximum(np.sum(d * d, axis=1), 1e-300),
                0.0, 1.0)
    dist = np.linalg.norm(rel - t[..., None] * d[None], axis=2).min(axis=1)
    return cand[dist >= 0.6 * size]


def _triangles_inside(pts: np.ndarray, path, delaunay) -> np.ndarray:
    """Delaunay triangles (CCW, indices into ``pts``) whose centroids lie inside ``path``."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c, r = 0.5 * (lo + hi), float(np.max(hi - lo)) + 1.0
    far = c + 20.0 * r * np.array([[0.0, 2.0], [-math.sqrt(3.0), -1.0], [math.sqrt(3.0), -1.0]])
    tri = delaunay(np.vstack([pts, far])).simplices
    tri = tri[np.all(tri < len(pts), axis=1)]
    p = pts[tri]
    cross = _cross2(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    tri = np.where((cross < 0)[:, None], tri[:, [0, 2, 1]], tri)
    scale = float(np.max(hi - lo)) ** 2
    keep = (np.abs(cross) > 1e-12 * scale) & path.contains_points(p.mean(axis=1))
    return tri[keep]


def _missing_pieces(tri: np.ndarray, n_boundary: int) -> np.ndarray:
    """Indices i of the outline pieces (point i → point i+1) that are no triangle's edge."""
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    e = np.sort(e, axis=1)
    have = set((e[:, 0] * (n_boundary + 1 + e.max()) + e[:, 1]).tolist())
    i = np.arange(n_boundary)
    j = (i + 1) % n_boundary
    a, b = np.minimum(i, j), np.maximum(i, j)
    key = a * (n_boundary + 1 + e.max()) + b
    return i[[k not in have for k in key.tolist()]]


def _split_into_quads(pts: np.ndarray, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each CCW triangle (a, b, c) → (a, m_ab, g, m_ca), (b, m_bc, g, m_ab), (c, m_ca, g,
    m_bc), with the edge midpoints shared between neighbours and g the centroid."""
    n, m = len(pts), len(tri)
    edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])  # ab, bc, ca
    uniq, inv = np.unique(np.sort(edges, axis=1), axis=0, return_inverse=True)
    mid = n + inv.reshape(3, m).T  # (m, 3): midpoint node of ab, bc, ca
    cen = n + len(uniq) + np.arange(m)
    xy = np.vstack([pts, 0.5 * (pts[uniq[:, 0]] + pts[uniq[:, 1]]), pts[tri].mean(axis=1)])
    a, b, c = tri.T
    m_ab, m_bc, m_ca = mid.T
    quads = np.concatenate([np.column_stack([a, m_ab, cen, m_ca]),
                            np.column_stack([b, m_bc, cen, m_ab]),
                            np.column_stack([c, m_ca, cen, m_bc])])
    used = np.unique(quads)  # outline points no triangle kept (none, normally)
    renum = -np.ones(len(xy), dtype=np.int64)
    renum[used] = np.arange(used.size)
    return xy[used], renum[quads]


__all__ = ["CORNER_DEG", "PlanformMesh", "ROOT_TOL", "element_size", "structured_planform_mesh",
           "unstructured_planform_mesh"]
