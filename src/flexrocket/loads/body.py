"""Where the body's aerodynamic load acts along it, for the internal loads (issue #29).

The flight applies the body component's force and moment at its key node (`aero.components`);
the loads along the body need them where the air puts them. Both are spread over the body's
node stations, on the axis, as a few fixed patterns (unit shapes over the stations) times
amplitudes that vary in time, chosen so that the spread loads have exactly the key node's force
and moment — the flight's equations, and the free-body check, stay as they are:

* the axial force by the shares of the body table's parts (the estimator's ``ca_friction``,
  ``ca_nose``, ``ca_base`` in its ``ca``): the skin friction over the wetted area (r Δs), the
  nose's pressure drag over the growth of its frontal area (Δ(r²) on the nose), the base drag
  at the aft-most station; the rest (steps, boat tail, protuberances) stays at the key node.
* the normal force, in each plane, on two shapes: slender-body (potential) theory's
  dN/ds ∝ dS/ds (Munk 1924; Barrowman's nose and transition terms are its integrals, so a
  cone's force sits at 2/3 of its length), signed, so that a boat tail carries down-load; and
  the viscous cross-flow's, ∝ the local planform 2 r Δs (Allen & Perkins 1951, Barrowman's body
  lift). Their two amplitudes are those that give the key node's force and its moment about
  the key node (the centre of pressure the table sets, and the damping moment) — for any table
  source, since only the totals are used.

Each station stands for its tributary interval along the axis (`cuts.tributary`): a pattern's
weight at a station is the shape's integral over that interval.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cuts import tributary

#: two normal-force shapes closer than this fraction of the body length (their centroids)
#: cannot separate a force from a moment: the normal force then stays at the key node
MIN_CENTROID_GAP = 0.02


@dataclass(frozen=True)
class BodyStations:
    """The body's node stations [m] (unique, nose to tail), each one's tributary interval
    (``lo``, ``hi``) [m] and the outer radius at the station and at the interval's ends [m]."""

    stations: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    radius: np.ndarray
    radius_lo: np.ndarray
    radius_hi: np.ndarray

    @classmethod
    def of(cls, model, vehicle) -> BodyStations:
        """From the FE model's ``body`` group (every node without one) and the geometry.

        Parameters
        ----------
        model : fem.model.FEModel
            The FE model: its nodes' stations s = −x [m] are the grid.
        vehicle : geometry.Vehicle
            The geometry, for the outer radius.

        Returns
        -------
        BodyStations
            The unique node stations of the body, their intervals and radii.
        """
        rows = model.node_rows(model.groups.get("body", model.node_ids))
        return cls.on_grid(-model.coords[rows, 0], vehicle)

    @classmethod
    def on_grid(cls, grid: np.ndarray, vehicle) -> BodyStations:
        """On the node stations ``grid`` [m] (any order, repeats allowed) of ``vehicle``.

        Parameters
        ----------
        grid : array_like
            Node stations [m aft of the nose tip].
        vehicle : geometry.Vehicle
            The geometry: the outer radius, taken at stations clipped to [0, length].

        Returns
        -------
        BodyStations
            The unique stations, their tributary intervals (`cuts.tributary`) and radii.
        """
        s, lo, hi = tributary(grid)
        length = float(vehicle.length)

        def radius(x):
            return np.asarray(vehicle.outer_radius(np.clip(x, 0.0, length)), dtype=float)

        return cls(s, lo, hi, radius(s), radius(lo), radius(hi))

    @property
    def positions(self) -> np.ndarray:
        """(p, 3): the stations' points on the axis in B, (−s, 0, 0) [m]."""
        zero = np.zeros(self.stations.size)
        return np.column_stack([-self.stations, zero, zero])

    def drag_shapes(self, vehicle) -> np.ndarray:
        """(3, p): the friction, nose-pressure and base shapes, each summing to 1 (module
        docstring).

        Parameters
        ----------
        vehicle : geometry.Vehicle
            The geometry: its nose segment bounds the nose-pressure shape.

        Returns
        -------
        ndarray
            (3, p): the friction (r Δs), nose-pressure (Δ(r²) on the nose) and base (the
            aft-most station) weights; a shape whose sum nearly cancels is all zeros.
        """
        nose = next(seg for seg in vehicle.segments() if seg.kind == "nose")
        wet = self.radius * (self.hi - self.lo)
        r_lo = np.asarray(vehicle.outer_radius(np.clip(self.lo, 0.0, nose.s1)), dtype=float)
        r_hi = np.asarray(vehicle.outer_radius(np.clip(self.hi, 0.0, nose.s1)), dtype=float)
        frontal = np.where(self.stations <= nose.s1 + 1e-9,
                           np.maximum(r_hi**2 - r_lo**2, 0.0), 0.0)
        base = np.zeros(self.stations.size)
        base[-1] = 1.0
        return np.stack([_unit(wet), _unit(frontal), base])

    def normal_shapes(self) -> np.ndarray:
        """(2, p): the potential (Δ(r²) over each interval, signed) and cross-flow (r Δs)
        shapes, each summing to 1 (module docstring).

        Returns
        -------
        ndarray
            (2, p): the potential and cross-flow weights at the stations; a shape whose sum
            nearly cancels (a body ending at the radius it began with) is all zeros.
        """
        potential = self.radius_hi**2 - self.radius_lo**2
        crossflow = self.radius * (self.hi - self.lo)
        return np.stack([_unit(potential), _unit(crossflow)])


def _unit(w: np.ndarray) -> np.ndarray:
    """``w`` scaled to sum to 1; zeros when its sum nearly cancels (a body whose area ends
    where it began has no net potential lift to spread)."""
    total = float(w.sum())
    return w / total if abs(total) > 1e-6 * float(np.abs(w).sum()) > 0.0 else np.zeros_like(w)


def drag_shares(body_table, mach: np.ndarray) -> np.ndarray | None:
    """(t, 3): the shares of friction, nose pressure and base in the body's axial force at
    each ``mach`` (their sum at most 1), or None for a table without those parts.

    Parameters
    ----------
    body_table : aero.table.AeroTable
        The body component's table; its ``ca``, ``ca_friction``, ``ca_nose`` and ``ca_base``
        are used (at the first α column of a 2-D table).
    mach : array_like
        (t,) Mach numbers; outside the table's range the end values are held.

    Returns
    -------
    ndarray or None
        (t, 3) the shares (each ≥ 0, scaled down to sum to 1 where they exceed it), or None.
    """
    c = body_table.coefficients
    keys = ("ca_friction", "ca_nose", "ca_base")
    if not all(k in c for k in ("ca", *keys)):
        return None
    m = np.asarray(body_table.mach, dtype=float)

    def first(key):
        return np.asarray(c[key], dtype=float).reshape(m.size, -1)[:, 0]

    with np.errstate(all="ignore"):
        ratios = np.stack([np.nan_to_num(first(k) / first("ca")) for k in keys], axis=1)
    ratios = np.clip(ratios, 0.0, None)
    total = ratios.sum(axis=1, keepdims=True)
    ratios = np.where(total > 1.0, ratios / np.maximum(total, 1e-300), ratios)
    return np.stack([np.interp(mach, m, ratios[:, j]) for j in range(3)], axis=1)


@dataclass(frozen=True)
class BodyLoadPatterns:
    """The unit force patterns (module docstring) on the body's stations, in a fixed order:
    friction, nose pressure, base (along x), then potential and cross-flow normal force
    along z and along y — ``patterns`` (7, p, 3) [B] at ``positions`` (p, 3) [m, B], with
    the normal shapes' centroids ``centroids`` (2,) [m, B x]; ``normal`` False where they
    cannot carry a moment apart from a force (`MIN_CENTROID_GAP`)."""

    positions: np.ndarray
    patterns: np.ndarray
    centroids: np.ndarray
    normal: bool

    @classmethod
    def of(cls, stations: BodyStations, vehicle) -> BodyLoadPatterns:
        """The patterns on ``stations`` of ``vehicle`` (class docstring).

        Parameters
        ----------
        stations : BodyStations
            The body's node stations.
        vehicle : geometry.Vehicle
            The geometry: the nose for the drag shapes, the length for `MIN_CENTROID_GAP`.

        Returns
        -------
        BodyLoadPatterns
            The seven unit patterns, the normal shapes' centroids and whether they can
            carry the normal force.
        """
        p = stations.stations.size
        shapes = np.concatenate([stations.drag_shapes(vehicle), stations.normal_shapes()])
        patterns = np.zeros((7, p, 3))
        for j, (row, axis) in enumerate(((0, 0), (1, 0), (2, 0), (3, 2), (4, 2), (3, 1),
                                         (4, 1))):
            patterns[j, :, axis] = shapes[row]
        centroids = shapes[3:] @ -stations.stations
        normal = bool(shapes[3:].any(axis=1).all() and abs(centroids[0] - centroids[1])
                      > MIN_CENTROID_GAP * float(vehicle.length))
        return cls(stations.positions, patterns, centroids, normal)

    def amplitudes(self, force: np.ndarray, moment: np.ndarray, key_position: np.ndarray,
                   shares: np.ndarray | None):
        """The patterns' amplitudes (t, 7) [N] for the body's ``force`` and ``moment`` (t, 3)
        [N, N·m, B] at its key node (``key_position`` (3,) [m, B]), and what stays there
        (force, moment (t, 3)); ``shares`` (t, 3) the axial force's parts (`drag_shares`;
        None: the axial force stays).

        Parameters
        ----------
        force : array_like
            (t, 3) the body component's force at its key node, B axes [N] (NaN taken as 0).
        moment : array_like
            (t, 3) its moment about the key node, B axes [N·m] (NaN taken as 0).
        key_position : array_like
            (3,) the key node's position in B [m].
        shares : ndarray, optional
            (t, 3) the friction, nose-pressure and base shares of the axial force; None
            leaves the axial force at the key node.

        Returns
        -------
        amplitudes : ndarray
            (t, 7) the patterns' amplitudes [N], in the order of ``patterns``.
        force : ndarray
            (t, 3) the force that stays at the key node [N, B].
        moment : ndarray
            (t, 3) the moment that stays at the key node [N·m, B] (only the roll moment
            when the normal force is spread).
        """
        force = np.nan_to_num(np.asarray(force, dtype=float))
        moment = np.nan_to_num(np.asarray(moment, dtype=float))
        F_rest, M_rest = force.copy(), moment.copy()
        amps = np.zeros((force.shape[0], 7))
        if shares is not None:
            amps[:, :3] = force[:, :1] * shares
            F_rest[:, 0] -= amps[:, :3].sum(axis=1)
        if self.normal:
            d0, d1 = self.centroids - float(key_position[0])  # the shapes' arms ahead
            # per plane, a + b = F and a d₀ + b d₁ = m, with m the moment's arm-force
            # product: (d e_x) × (F e_z) = −d F e_y, (d e_x) × (F e_y) = d F e_z
            for j, axis, m in ((3, 2, -moment[:, 1]), (5, 1, moment[:, 2])):
                F = force[:, axis]
                a = (m - F * d1) / (d0 - d1)
                amps[:, j], amps[:, j + 1] = a, F - a
                F_rest[:, axis] = 0.0
            M_rest[:, 1:] = 0.0
        return amps, F_rest, M_rest


@dataclass(frozen=True)
class SpreadBodyLoad:
    """The body's load spread (module docstring): ``positions`` (p, 3) [m, B] the stations on
    the axis; ``patterns`` (j, p, 3) unit force patterns [B]; ``amplitudes`` (t, j) [N];
    ``force`` and ``moment`` (t, 3) [N, N·m] what stays at the key node."""

    positions: np.ndarray
    patterns: np.ndarray
    amplitudes: np.ndarray
    force: np.ndarray
    moment: np.ndarray

    def forces(self) -> np.ndarray:
        """(t, p, 3) [N]: the spread forces at the stations.

        Returns
        -------
        ndarray
            (t, p, 3) the forces at ``positions``, B axes [N]: amplitudes × patterns.
        """
        return np.einsum("tj,jpa->tpa", self.amplitudes, self.patterns)


def spread_body_load(stations: BodyStations, vehicle, force: np.ndarray, moment: np.ndarray,
                     key_position: np.ndarray, shares: np.ndarray | None) -> SpreadBodyLoad:
    """Spread the body component's ``force`` and ``moment`` (t, 3) [N, N·m, B] at its key
    node (``key_position`` (3,) [m, B]) over ``stations`` (module docstring); ``shares``
    (t, 3) the axial force's parts (`drag_shares`; None leaves it at the key node).

    Parameters
    ----------
    stations : BodyStations
        The body's node stations.
    vehicle : geometry.Vehicle
        The geometry.
    force : array_like
        (t, 3) the body component's force at its key node, B axes [N].
    moment : array_like
        (t, 3) its moment about the key node, B axes [N·m].
    key_position : array_like
        (3,) the key node's position in B [m].
    shares : ndarray, optional
        (t, 3) the axial force's parts (`drag_shares`); None leaves it at the key node.

    Returns
    -------
    SpreadBodyLoad
        The patterns at the stations, their amplitudes and what stays at the key node.
    """
    pat = BodyLoadPatterns.of(stations, vehicle)
    amps, F_rest, M_rest = pat.amplitudes(force, moment, key_position, shares)
    return SpreadBodyLoad(pat.positions, pat.patterns, amps, F_rest, M_rest)


__all__ = ["MIN_CENTROID_GAP", "BodyLoadPatterns", "BodyStations", "SpreadBodyLoad",
           "drag_shares", "spread_body_load"]
