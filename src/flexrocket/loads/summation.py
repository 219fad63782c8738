"""Internal loads by force summation (DESIGN §14): at each cut, what the part behind exerts on
the part ahead, from the loads on the part ahead — external (aerodynamic, thrust), gravity and
inertial (the FE mass matrix times the nodal accelerations) — so that only the model's
matrices and nodes are needed.

The nodal accelerations (B components, inertial, to first order in the elastic motion, as
the flight's equations): on the translational DOF of a node at r

    ä = a_O + α × r + ω × (ω × r) + Φ_t q̈ + 2 ω × Φ_t q̇,

on its rotational DOF α + Φ_r q̈ + ω × Φ_r q̇ (a_O = v̇ + ω × v the B origin's acceleration,
α = ω̇, Φ the shapes on the DOF). Gravity g_B on the translational DOF. With the propellant's
mass matrix M_p burnt away by the fraction b, M(t) = M − b M_p. Every term is linear in a few
motion quantities, so each cut's share is precomputed once (`CutLoads`): S M R (6 × 6),
S M T (6 × 9, the centripetal fields), S M Φ (6 × n), S M U (6 × 3n, the Coriolis fields), and
the same with M_p; a flight's loads are then small matrix products per sample.

Sign: the loads are those the part behind exerts on the part ahead, about the cut's centre,
in B axes: force F (3) and moment M (3). `loads_table` names them: axial N = −F_x (tension
positive), shears V_y = F_y, V_z = F_z, torque T = M_x, bending M_y, M_z.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cuts import axis_centres, point_load_resultants, summation_operator

LOAD_NAMES = ("axial_n", "shear_y_n", "shear_z_n", "torque_nm", "bending_y_nm",
              "bending_z_nm")


def _fields(coords, dof_node, dof_comp, Phi):
    """R (n_dof, 6) rigid fields about the origin; T (n_dof, 9) the centripetal fields
    E_a r_b; U (n_dof, 3n) the Coriolis fields (2 e_a × Φ_t,k on translations, e_a × Φ_r,k
    on rotations)."""
    n_dof = dof_node.size
    comp = dof_comp - 1
    r = coords[dof_node]  # (n_dof, 3)
    trans = comp < 3
    R = np.zeros((n_dof, 6))
    for a in range(3):
        R[:, a] = np.where(comp == a, 1.0, 0.0)
        # rotation about axis a: translations e_a × r, rotations e_a
        e = np.zeros(3)
        e[a] = 1.0
        cr = np.cross(e, r)  # (n_dof, 3)
        R[:, 3 + a] = np.where(trans, cr[np.arange(n_dof), np.minimum(comp, 2)], 0.0) + \
            np.where(comp == 3 + a, 1.0, 0.0)
    T = np.zeros((n_dof, 9))
    for a in range(3):
        for b in range(3):
            T[:, 3 * a + b] = np.where(comp == a, r[:, b], 0.0)
    n = Phi.shape[1]
    U = np.zeros((n_dof, 3 * n))
    if n:
        # Φ_t and Φ_r of each DOF's node, as (n_dof, 3, n) by component
        node_t = np.zeros((int(dof_node.max()) + 1, 3, n))
        node_r = np.zeros_like(node_t)
        for a in range(3):
            sel = comp == a
            node_t[dof_node[sel], a] = Phi[sel]
            sel = comp == 3 + a
            node_r[dof_node[sel], a] = Phi[sel]
        for a in range(3):
            e = np.zeros(3)
            e[a] = 1.0
            ct = np.cross(e[None, :, None], node_t[dof_node], axis=1)  # (n_dof, 3, n)
            crr = np.cross(e[None, :, None], node_r[dof_node], axis=1)
            rows = np.arange(n_dof)
            part = np.where(trans[:, None], 2.0 * ct[rows, np.minimum(comp, 2)],
                            crr[rows, np.clip(comp - 3, 0, 2)])
            U[:, a * n:(a + 1) * n] = part
    return R, T, U


def mass_fields(M, coords, dof_node, dof_comp, Phi, *, M_prop=None):
    """(M X, M_p X) with X = [R, T, Φ, U] (n_dof, 15 + 4n) the fields of `_fields`: what
    every cut set's shares are summed from (`CutLoads.build`); M_p X is None without a
    propellant.

    Parameters
    ----------
    M : scipy.sparse matrix or ndarray
        (n_dof, n_dof) the FE mass matrix [kg, kg·m, kg·m²], B axes.
    coords : array_like
        (N, 3) the node positions in B [m].
    dof_node : array_like
        (n_dof,) each DOF's node row into ``coords``.
    dof_comp : array_like
        (n_dof,) each DOF's component 1–6 (ux, uy, uz, rx, ry, rz).
    Phi : array_like
        (n_dof, n) the elastic shapes on the DOF (n may be 0).
    M_prop : scipy.sparse matrix or ndarray, optional
        (n_dof, n_dof) the propellant's mass matrix; None without a propellant.

    Returns
    -------
    MX : ndarray
        (n_dof, 15 + 4n) M X.
    MpX : ndarray or None
        (n_dof, 15 + 4n) M_p X, or None without ``M_prop``.
    """
    coords = np.asarray(coords, dtype=float)
    dof_node = np.asarray(dof_node, dtype=np.int64)
    dof_comp = np.asarray(dof_comp, dtype=np.int64)
    Phi = np.asarray(Phi, dtype=float).reshape(dof_node.size, -1)
    R, T, U = _fields(coords, dof_node, dof_comp, Phi)
    X = np.hstack([R, T, Phi, U])
    return M @ X, None if M_prop is None else M_prop @ X


@dataclass(frozen=True)
class CutLoads:
    """Each cut's precomputed share of the inertial and gravity loads (module docstring):
    ``stations`` (k,) [m] and ``centres`` (k, 3) [m, B], the moment centres; ``A``, ``C``,
    ``B``, ``D`` the loaded structure's S M R (k, 6, 6), S M T (k, 6, 9), S M Φ (k, 6, n),
    S M U (k, 6, 3n), and ``Ap`` … ``Dp`` the propellant's (zeros without one)."""

    stations: np.ndarray
    centres: np.ndarray
    A: np.ndarray
    C: np.ndarray
    B: np.ndarray
    D: np.ndarray
    Ap: np.ndarray
    Cp: np.ndarray
    Bp: np.ndarray
    Dp: np.ndarray

    @classmethod
    def build(cls, M, coords, dof_node, dof_comp, Phi, stations, *, M_prop=None,
              weights=None, centres=None, mass=None) -> CutLoads:
        """From the FE mass matrix ``M`` (n_dof²; sparse or dense), the node ``coords``
        (N, 3), the DOF table (``dof_node`` rows into coords, ``dof_comp`` 1–6), the shapes
        ``Phi`` (n_dof, n) and the cut ``stations`` [m]; ``M_prop`` the propellant's mass
        matrix; ``weights``/``centres`` as `cuts.summation_operator` (the fin roots');
        ``mass`` the same arguments' `mass_fields`, computed once for several cut sets.

        Parameters
        ----------
        M : scipy.sparse matrix or ndarray
            (n_dof, n_dof) the FE mass matrix, B axes (unused with ``mass``).
        coords : array_like
            (N, 3) the node positions in B [m].
        dof_node : array_like
            (n_dof,) each DOF's node row into ``coords``.
        dof_comp : array_like
            (n_dof,) each DOF's component 1–6.
        Phi : array_like
            (n_dof, n) the elastic shapes on the DOF (unused with ``mass``).
        stations : array_like
            (k,) the cut stations [m aft of the nose tip].
        M_prop : scipy.sparse matrix or ndarray, optional
            (n_dof, n_dof) the propellant's mass matrix; None: no propellant (zero shares).
        weights : ndarray, optional
            (k, N) each node's share of each cut's part ahead; None: `cuts.station_weights`.
        centres : ndarray, optional
            (k, 3) the moment centres in B [m]; None: the cuts' points on the axis.
        mass : tuple of ndarray, optional
            `mass_fields` of ``M``, ``coords``, the DOF table, ``Phi`` and ``M_prop``;
            None computes it.

        Returns
        -------
        CutLoads
            The shares of the structure and of the propellant at the k cuts.
        """
        coords = np.asarray(coords, dtype=float)
        dof_node = np.asarray(dof_node, dtype=np.int64)
        dof_comp = np.asarray(dof_comp, dtype=np.int64)
        stations = np.atleast_1d(np.asarray(stations, dtype=float))
        if mass is None:
            mass = mass_fields(M, coords, dof_node, dof_comp, Phi, M_prop=M_prop)
        MX, MpX = mass
        S = summation_operator(coords, dof_node, dof_comp, stations, weights=weights,
                               centres=centres)
        k, n = stations.size, (MX.shape[1] - 15) // 4

        def share(Y):
            if Y is None:
                return [np.zeros((k, 6, w)) for w in (6, 9, n, 3 * n)]
            Y = np.asarray(S @ Y).reshape(k, 6, -1)
            return [Y[:, :, :6], Y[:, :, 6:15], Y[:, :, 15:15 + n], Y[:, :, 15 + n:]]

        A, C, B, D = share(MX)
        Ap, Cp, Bp, Dp = share(MpX)
        return cls(stations, axis_centres(stations) if centres is None else
                   np.asarray(centres, dtype=float), A, C, B, D, Ap, Cp, Bp, Dp)

    @staticmethod
    def motion_vector(a_origin, alpha, omega, q_dd, q_d, g_b) -> np.ndarray:
        """x (t, 15 + 4n): the motion the shares multiply — [a_O − g_B, α, [ω×]² (9), q̈,
        ω ⊗ q̇ (3n)] — for time series (t, …) of a_O, α, ω (t, 3) [m/s², rad/s², rad/s],
        q̈, q̇ (t, n) and gravity g_B (t, 3) [m/s²] in B.

        Parameters
        ----------
        a_origin : array_like
            (t, 3) the B origin's inertial acceleration a_O = v̇ + ω × v, B axes [m/s²].
        alpha : array_like
            (t, 3) the angular acceleration ω̇, B axes [rad/s²].
        omega : array_like
            (t, 3) the angular velocity ω, B axes [rad/s].
        q_dd : array_like
            (t, n) the modal accelerations q̈.
        q_d : array_like
            (t, n) the modal velocities q̇.
        g_b : array_like
            (t, 3) the gravity acceleration in B axes [m/s²].

        Returns
        -------
        ndarray
            (t, 15 + 4n) the motion vector x, in the column order of `operators`.
        """
        a = np.concatenate([np.asarray(a_origin) - np.asarray(g_b), np.asarray(alpha)], axis=1)
        w = np.asarray(omega, dtype=float)
        W = np.einsum("ta,tb->tab", w, w) - np.einsum("ta,ta->t", w, w)[:, None, None] * \
            np.eye(3)[None]  # [ω×]²: ω×(ω×r) = W r
        cor = np.einsum("ta,tk->tak", w, np.asarray(q_d, dtype=float)).reshape(w.shape[0], -1)
        return np.concatenate([a, W.reshape(-1, 9), np.asarray(q_dd, dtype=float), cor], axis=1)

    def operators(self) -> tuple[np.ndarray, np.ndarray]:
        """(G, G_p) (15 + 4n, 6k): the structure's and the propellant's shares, so that
        Σ over the part ahead of M(t)(ä − g) = x G − b x G_p (x `motion_vector`, b the burnt
        fraction), reshaped (t, k, 6).

        Returns
        -------
        G : ndarray
            (15 + 4n, 6k) the loaded structure's shares, cut by cut [F; M].
        G_p : ndarray
            (15 + 4n, 6k) the propellant's (zeros without one).
        """
        k = self.stations.size

        def op(*blocks):
            return np.ascontiguousarray(np.concatenate(blocks, axis=2).reshape(6 * k, -1).T)

        return op(self.A, self.C, self.B, self.D), op(self.Ap, self.Cp, self.Bp, self.Dp)

    def inertial(self, burnt, a_origin, alpha, omega, q_dd, q_d, g_b) -> np.ndarray:
        """Σ over the part ahead of M(t)(ä − g) (t, k, 6) [N, N·m] for time series (t, …) of
        the burnt fraction and the motion of `motion_vector`.

        Parameters
        ----------
        burnt : array_like
            (t,) the burnt fraction b of the propellant (0 at ignition, 1 at burnout).
        a_origin, alpha, omega, q_dd, q_d, g_b : array_like
            The motion as in `motion_vector`: (t, 3) [m/s², rad/s², rad/s] in B, (t, n),
            (t, n), (t, 3) [m/s²].

        Returns
        -------
        ndarray
            (t, k, 6) [F [N]; M [N·m]] about each cut's centre, B axes.
        """
        burnt = np.asarray(burnt, dtype=float).reshape(-1)
        x = self.motion_vector(a_origin, alpha, omega, q_dd, q_d, g_b)
        G, Gp = self.operators()
        out = x @ G
        if np.any(burnt != 0.0):
            out -= burnt[:, None] * (x @ Gp)
        return out.reshape(x.shape[0], self.stations.size, 6)


def internal_loads(cuts: CutLoads, motion: dict, point_loads: list[tuple]) -> np.ndarray:
    """The loads (t, k, 6) the part behind each cut exerts on the part ahead (module
    docstring): ``motion`` the keyword arguments of `CutLoads.inertial`; ``point_loads``
    (positions (p, 3), forces (t, p, 3), moments (t, p, 3), weights (k, p)) of the external
    loads [B], each point's share of each cut's part as in `cuts.station_weights`.

    Parameters
    ----------
    cuts : CutLoads
        The cuts' precomputed shares.
    motion : dict
        Keyword arguments of `CutLoads.inertial`: ``burnt``, ``a_origin``, ``alpha``,
        ``omega``, ``q_dd``, ``q_d``, ``g_b``.
    point_loads : list of tuple
        External point loads, each (positions (p, 3) [m], forces (t, p, 3) [N], moments
        (t, p, 3) [N·m], weights (k, p)), B axes.

    Returns
    -------
    ndarray
        (t, k, 6) [F [N]; M [N·m]] about each cut's centre, B axes (raw: `loads_table`
        names them).
    """
    out = cuts.inertial(**motion)
    for positions, forces, moments, weights in point_loads:
        out = out - point_load_resultants(positions, forces, moments, weights, cuts.centres)
    return out


def mode_displacement(K, coords, dof_node, dof_comp, Phi, stations, q) -> np.ndarray:
    """The loads (t, k, 6) at the cuts by the mode-displacement method — the cross-check of
    force summation on a meshed model: what the part behind exerts on the part ahead
    through the structure's elastic forces, −S K Φ q, with S the cut operator on whole
    nodes (a node ahead of the cut, station < s, or behind). The elements inside the part
    ahead are in equilibrium on their own (K has the rigid motions in its null space), so
    only those across the cut remain. It sees only the deformation the shapes Φ can take
    (none of the axial inertia relief of bending and torsion shapes), so it converges with
    the number of shapes; force summation does not need the shapes to.

    Parameters
    ----------
    K : scipy.sparse matrix or ndarray
        (n_dof, n_dof) the FE stiffness matrix, B axes.
    coords : array_like
        (N, 3) the node positions in B [m].
    dof_node : array_like
        (n_dof,) each DOF's node row into ``coords``.
    dof_comp : array_like
        (n_dof,) each DOF's component 1–6.
    Phi : array_like
        (n_dof, n) the elastic shapes on the DOF.
    stations : array_like
        (k,) the cut stations [m aft of the nose tip].
    q : array_like
        (t, n) the modal coordinates.

    Returns
    -------
    ndarray
        (t, k, 6) [F [N]; M [N·m]] about each cut's centre on the axis, B axes.
    """
    coords = np.asarray(coords, dtype=float)
    stations = np.atleast_1d(np.asarray(stations, dtype=float))
    hard = np.stack([(-coords[:, 0] < st).astype(float) for st in stations])
    S = summation_operator(coords, np.asarray(dof_node), np.asarray(dof_comp), stations,
                           weights=hard)
    G = np.asarray(S @ (K @ np.asarray(Phi, dtype=float)))  # (6k, n)
    return -(np.asarray(q, dtype=float) @ G.T).reshape(-1, stations.size, 6)


def loads_table(raw: np.ndarray) -> np.ndarray:
    """(…, 6) [F; M] → the named loads of `LOAD_NAMES` (axial tension positive).

    Parameters
    ----------
    raw : array_like
        (…, 6) [F [N]; M [N·m]] at the cuts, B axes.

    Returns
    -------
    ndarray
        (…, 6) a copy with the axial force negated: N = −F_x, V_y, V_z, T, M_y, M_z.
    """
    out = np.array(raw, dtype=float, copy=True)
    out[..., 0] = -out[..., 0]
    return out


__all__ = ["LOAD_NAMES", "CutLoads", "internal_loads", "loads_table", "mass_fields",
           "mode_displacement"]
