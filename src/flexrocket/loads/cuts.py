"""Cuts through the structure: how much of each node lies ahead of a station, and the operator
that sums the DOF forces of the part ahead into the six loads about the cut's centre.

A cut at station s (metres aft of the nose tip; the B x axis points forward, x = −s) is the
plane normal to the body axis there. Each node stands for the structure over its tributary
interval along the axis — from midway to the next node station ahead to midway to the next
one behind, among the model's node stations — and counts ahead by the fraction of that
interval ahead of the cut (1 well ahead, 0 well behind, ½ for a cut through the node). The mass
ahead of a cut through a uniform mesh is then exact wherever the cut falls, and the moments
converge as h² (`tests/test_loads.py`).

`summation_operator` gives S (6k × n_dof): row block c maps a DOF force vector f (forces on
translational DOF, moments on rotational DOF, B axes) to the resultant on the part ahead of
cut c, [F; M] about the cut's centre (−s_c, 0, 0): F = Σ w_i f_i, M = Σ w_i ((r_i − p_c) ×
f_i + m_i). It needs the FE model's node coordinates and DOF table only (any imported model).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..vecmath import cross


def tributary(grid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The unique node stations of ``grid`` [m] and each one's tributary interval (lo, hi):
    midway to its neighbours (the ends' own station outward).

    Parameters
    ----------
    grid : array_like
        Node stations [m aft of the nose tip], any order, repeats allowed.

    Returns
    -------
    stations : ndarray
        (u,) the unique stations, sorted nose to tail [m].
    lo, hi : ndarray
        (u,) each station's tributary interval [m]; the first ``lo`` and the last ``hi`` are
        the end stations themselves.
    """
    u = np.unique(np.asarray(grid, dtype=float))
    mid = 0.5 * (u[1:] + u[:-1])
    lo = np.concatenate([[u[0]], mid])
    hi = np.concatenate([mid, [u[-1]]])
    return u, lo, hi


def node_weights(stations_of_points: np.ndarray, cut, grid: np.ndarray) -> np.ndarray:
    """Each point's share of the part ahead of the cut at station ``cut`` [m]: the fraction
    ahead of the cut of the tributary interval of its station among the node stations
    ``grid`` (module docstring; a point between node stations takes the nearest one's).
    ``cut`` may be an array (k,): the shares are then (k, p).

    Parameters
    ----------
    stations_of_points : array_like
        (p,) the points' stations [m aft of the nose tip].
    cut : float or array_like
        The cut station(s) [m]: a scalar or (k,).
    grid : array_like
        The node stations [m] the tributary intervals are taken on (`tributary`).

    Returns
    -------
    ndarray
        The shares in [0, 1]: (p,) for a scalar ``cut``, (k, p) for (k,) cuts.
    """
    u, lo, hi = tributary(grid)
    s = np.asarray(stations_of_points, dtype=float)
    k = np.clip(np.searchsorted(u, s), 0, u.size - 1)
    k = np.where((k > 0) & (np.abs(u[k - 1] - s) < np.abs(u[k] - s)), k - 1, k)
    a, b, at = lo[k], hi[k], u[k]
    cut = np.asarray(cut, dtype=float)[..., None]  # (…, 1) against the points (p,)
    width = b - a
    frac = np.where(width > 0, np.clip((cut - a) / np.where(width > 0, width, 1.0), 0.0, 1.0),
                    np.where(at < cut, 1.0, np.where(at > cut, 0.0, 0.5)))
    return frac


def station_weights(positions: np.ndarray, stations: np.ndarray, grid: np.ndarray
                    ) -> np.ndarray:
    """(k, p): the share of each point (``positions`` (p, 3) in B [m]) in the part ahead of
    each cut at ``stations``, on the node stations ``grid`` (`node_weights`).

    Parameters
    ----------
    positions : array_like
        (p, 3) the points in B [m] (station s = −x).
    stations : array_like
        (k,) the cut stations [m aft of the nose tip]; a scalar is one cut.
    grid : array_like
        The node stations [m] of the tributary intervals.

    Returns
    -------
    ndarray
        (k, p) each point's share in [0, 1] of the part ahead of each cut.
    """
    positions = np.asarray(positions, dtype=float).reshape(-1, 3)
    stations = np.atleast_1d(np.asarray(stations, dtype=float))
    return node_weights(-positions[:, 0], stations, grid)


def axis_centres(stations: np.ndarray) -> np.ndarray:
    """(k, 3): the cuts' centres on the body axis, (−s, 0, 0).

    Parameters
    ----------
    stations : array_like
        (k,) the cut stations s [m aft of the nose tip]; a scalar is one cut.

    Returns
    -------
    ndarray
        (k, 3) the centres in B [m].
    """
    s = np.atleast_1d(np.asarray(stations, dtype=float))
    return np.column_stack([-s, np.zeros(s.size), np.zeros(s.size)])


_LEVI_CIVITA = np.zeros((3, 3, 3))
for _i, _j, _k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    _LEVI_CIVITA[_i, _j, _k], _LEVI_CIVITA[_i, _k, _j] = 1.0, -1.0


def point_load_operator(weights: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """O (6p, 6k): [F_p; r_p × F_p + m_p] (p points, stacked point by point, then the
    moments) ↦ [F; M] about each cut's centre (cut by cut): F_c = Σ_p w_cp F_p and
    M_c = Σ_p w_cp (r_p × F_p + m_p) − c_c × F_c (``weights`` (k, p), ``centres`` (k, 3)).

    Parameters
    ----------
    weights : array_like
        (k, p) each point's share of the part ahead of each cut.
    centres : array_like
        (k, 3) the cuts' moment centres in B [m].

    Returns
    -------
    ndarray
        O (6p, 6k): a row vector laid out as `point_load_rows` times O gives, cut by cut, the
        resultant [F (3) [N]; M (3) [N·m]] about each centre, B axes.
    """
    w = np.asarray(weights, dtype=float)
    c = np.asarray(centres, dtype=float).reshape(-1, 3)
    k, p = w.shape
    eye = np.eye(3)
    O = np.zeros((2, p, 3, k, 6))
    O[0, :, :, :, :3] = np.einsum("kp,ab->pakb", w, eye)
    # −(c × F)_b = −ε_bja c_j F_a
    O[0, :, :, :, 3:] = -np.einsum("kp,bja,kj->pakb", w, _LEVI_CIVITA, c)
    O[1, :, :, :, 3:] = np.einsum("kp,ab->pakb", w, eye)
    return O.reshape(6 * p, 6 * k)


def point_load_rows(positions: np.ndarray, forces: np.ndarray, moments: np.ndarray
                    ) -> np.ndarray:
    """(t, 6p): point loads as `point_load_operator`'s rows, [F_p; r_p × F_p + m_p] for
    ``positions`` (p, 3) [m, B] and ``forces``, ``moments`` (t, p, 3) [N, N·m, B].

    Parameters
    ----------
    positions : array_like
        (p, 3) the points of application in B [m].
    forces : array_like
        (t, p, 3) the forces at the points over t samples, B axes [N].
    moments : array_like
        (t, p, 3) the pure moments at the points, B axes [N·m].

    Returns
    -------
    ndarray
        (t, 6p): the p forces (3p), then the p moments about the B origin r × F + m (3p).
    """
    positions = np.asarray(positions, dtype=float).reshape(-1, 3)
    forces = np.asarray(forces, dtype=float)
    t = forces.shape[0]
    own = cross(positions[None, :, :], forces) + np.asarray(moments, dtype=float)
    return np.concatenate([forces.reshape(t, -1), own.reshape(t, -1)], axis=1)


def point_load_resultants(positions: np.ndarray, forces: np.ndarray, moments: np.ndarray,
                          weights: np.ndarray, centres: np.ndarray,
                          operator: np.ndarray | None = None) -> np.ndarray:
    """The resultant on the part ahead of each cut of point loads: ``positions`` (p, 3) [m,
    B], ``forces`` and ``moments`` (t, p, 3) [N, N·m, B], ``weights`` (k, p) each point's
    share, ``centres`` (k, 3) the moment centres → (t, k, 6) [F; M]: one (t, 6p) × (6p, 6k)
    product (`point_load_operator`, or ``operator`` precomputed).

    Parameters
    ----------
    positions : array_like
        (p, 3) the points of application in B [m].
    forces : array_like
        (t, p, 3) the forces, B axes [N].
    moments : array_like
        (t, p, 3) the pure moments, B axes [N·m].
    weights : array_like
        (k, p) each point's share of the part ahead of each cut (ignored with ``operator``).
    centres : array_like
        (k, 3) the moment centres in B [m] (ignored with ``operator``).
    operator : ndarray, optional
        (6p, 6k) a precomputed `point_load_operator` of ``weights`` and ``centres``; None
        computes it.

    Returns
    -------
    ndarray
        (t, k, 6) the resultant [F [N]; M [N·m]] on the part ahead of each cut, about its
        centre, B axes.
    """
    X = point_load_rows(positions, forces, moments)
    O = point_load_operator(weights, centres) if operator is None else operator
    return (X @ O).reshape(X.shape[0], -1, 6)


def summation_operator(coords: np.ndarray, dof_node: np.ndarray, dof_comp: np.ndarray,
                       stations: np.ndarray, *, weights: np.ndarray | None = None,
                       centres: np.ndarray | None = None) -> sp.csr_matrix:
    """S (6k × n_dof), k = len(stations) (module docstring). ``coords`` (N, 3) node positions
    in B [m]; ``dof_node`` (n_dof,) node row of each DOF; ``dof_comp`` (n_dof,) its component
    1–6. ``weights`` (k, N): the nodes' shares (default: `node_weights` of each cut);
    ``centres`` (k, 3): the moment centres (default: the cuts' points on the axis).

    Parameters
    ----------
    coords : array_like
        (N, 3) node positions in B [m].
    dof_node : array_like
        (n_dof,) each DOF's node row into ``coords``.
    dof_comp : array_like
        (n_dof,) each DOF's component 1–6 (ux, uy, uz, rx, ry, rz).
    stations : array_like
        (k,) the cut stations [m aft of the nose tip].
    weights : ndarray, optional
        (k, N) each node's share of each cut's part ahead; None: `station_weights` of the
        nodes on their own stations.
    centres : ndarray, optional
        (k, 3) the moment centres in B [m]; None: `axis_centres` of ``stations``.

    Returns
    -------
    scipy.sparse.csr_matrix
        S (6k, n_dof): S f is, cut by cut, [F [N]; M [N·m]] on the part ahead about its
        centre, B axes, for a DOF force vector f (forces [N], moments [N·m]).
    """
    coords = np.asarray(coords, dtype=float)
    stations = np.atleast_1d(np.asarray(stations, dtype=float))
    k = stations.size
    if weights is None:
        weights = station_weights(coords, stations, -coords[:, 0])
    if centres is None:
        centres = axis_centres(stations)
    comp = np.asarray(dof_comp, dtype=np.int64) - 1
    node = np.asarray(dof_node, dtype=np.int64)
    rows, cols, vals = [], [], []
    n_dof = comp.size
    dof = np.arange(n_dof)
    for c in range(k):
        w = weights[c][node]
        on = w != 0.0
        d, a, wd = dof[on], comp[on], w[on]
        r = coords[node[on]] - centres[c]  # (m, 3) arms
        trans = a < 3
        # forces: F_a += w f
        rows.append(6 * c + a[trans])
        cols.append(d[trans])
        vals.append(wd[trans])
        # moments of the forces: M += w (r × e_a) f_a; (r × e_a)_b = ε_b j a r_j
        for b in range(3):
            coef = np.zeros(trans.sum())
            at = a[trans]
            rt = r[trans]
            # (r × e_a)_b: b=0: r_y δ_a2 − r_z δ_a1; b=1: r_z δ_a0 − r_x δ_a2;
            # b=2: r_x δ_a1 − r_y δ_a0
            j1, j2 = (b + 1) % 3, (b + 2) % 3
            coef += np.where(at == j2, rt[:, j1], 0.0) - np.where(at == j1, rt[:, j2], 0.0)
            nz = coef != 0.0
            rows.append(np.full(nz.sum(), 6 * c + 3 + b))
            cols.append(d[trans][nz])
            vals.append((wd[trans] * coef)[nz])
        # moments on rotational DOF: M_a += w m_a
        rot = ~trans
        rows.append(6 * c + 3 + (a[rot] - 3))
        cols.append(d[rot])
        vals.append(wd[rot])
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(6 * k, n_dof))



__all__ = ["axis_centres", "node_weights", "point_load_operator", "point_load_resultants",
           "point_load_rows",
           "station_weights", "summation_operator", "tributary"]
