"""Rigid and linear displacement fields of a DOF set, from node geometry alone.

For a DOF table of (node, component) labels with node positions x_i in B:

* T (n_dof × 3): rigid translations — 1 on the matching translation component.
* Rθ (n_dof × 3): small rigid rotations about the B origin — translation DOF get θ × x_i,
  rotation DOF get θ (6-DOF beam/shell nodes; solid nodes have no rotation DOF).
* the nine linear fields u = e_k x_l (k, l = x, y, z) — rotation DOF get the rotation of the
  field's antisymmetric part, ½ curl u = ½ (e_l × e_k).
* the cross operators A(φ) (n_dof × 3) of a shape φ: A(φ) ω = ω × φ applied to each nodal
  3-vector (translation and rotation triplets alike). They turn the rigid-rotation velocity
  ω × (x + u) of the deformed body into nodal DOF velocities: Rθ ω + Σ_k q_k A(φ_k) ω.
"""

from __future__ import annotations

import numpy as np

from ..fem.model import FEModel
from ..vecmath import skew


def translation_field(model: FEModel) -> np.ndarray:
    """T (n_dof × 3).

    Parameters
    ----------
    model : fem.model.FEModel
        The model.

    Returns
    -------
    ndarray
        (n_dof, 3) unit rigid translations along B x, y, z (1 on the matching translation
        DOF, 0 elsewhere).
    """
    return model.rigid_body_fields()[:, :3]


def rotation_field(model: FEModel) -> np.ndarray:
    """Rθ (n_dof × 3), rotations about the B origin.

    Parameters
    ----------
    model : fem.model.FEModel
        The model.

    Returns
    -------
    ndarray
        (n_dof, 3) fields of a unit small rotation about B x, y, z: θ × x_i [m/rad] on
        translation DOF, θ on rotation DOF.
    """
    return model.rigid_body_fields()[:, 3:]


def linear_fields(model: FEModel) -> np.ndarray:
    """The nine linear fields u = e_k x_l, as (n_dof × 9), column 3k + l.

    Parameters
    ----------
    model : fem.model.FEModel
        The model.

    Returns
    -------
    ndarray
        (n_dof, 9): translation DOF of component k get x_l [m] (node position in B), rotation
        DOF get ½ e_l × e_k (the field's rigid rotation).
    """
    x = model.coords[model.dof_node_index]
    comp = model.dofs[:, 1] - 1
    out = np.zeros((model.n_dof, 9))
    trans = comp < 3
    for k in range(3):
        for l in range(3):
            col = 3 * k + l
            out[trans & (comp == k), col] = x[trans & (comp == k), l]
            # ½ curl(e_k x_l) = ½ e_l × e_k on rotation DOF.
            w = 0.5 * np.cross(np.eye(3)[l], np.eye(3)[k])
            rot = ~trans
            out[rot, col] = w[comp[rot] - 3]
    return out


def triplet_index(model: FEModel) -> np.ndarray:
    """(n_trip, 3) DOF indices of each complete nodal triplet (translations, rotations),
    −1 where a component is absent.

    Parameters
    ----------
    model : fem.model.FEModel
        The model.

    Returns
    -------
    ndarray
        (n_trip, 3) integer DOF indices: per node, its translation triplet (ux, uy, uz) and
        rotation triplet (rx, ry, rz), each kept when any of its components is present.
    """
    node_rows = model.dof_node_index
    comp = model.dofs[:, 1] - 1
    table = -np.ones((model.n_nodes, 2, 3), dtype=np.int64)
    table[node_rows, comp // 3, comp % 3] = np.arange(model.n_dof)
    table = table.reshape(-1, 3)
    return table[np.any(table >= 0, axis=1)]


def cross_operators(model: FEModel, shapes: np.ndarray) -> np.ndarray:
    """A_k (n_shapes, n_dof, 3) with A_k ω = ω × φ_k per nodal triplet (= −[φ_k]ˣ ω).

    A component absent from a node's triplet is taken as zero in φ and dropped from the
    result (a held DOF cannot move).

    Parameters
    ----------
    model : fem.model.FEModel
        The model.
    shapes : ndarray
        (n_dof, n_shapes) shapes φ_k, or one (n_dof,) shape.

    Returns
    -------
    ndarray
        (n_shapes, n_dof, 3): A_k, whose column a is e_a × φ_k per nodal triplet.
    """
    shapes = np.atleast_2d(np.asarray(shapes, dtype=float).T).T
    n_dof, n_q = shapes.shape
    trip = triplet_index(model)
    valid = trip >= 0
    vec = np.where(valid[None, :, :], shapes.T[:, np.where(valid, trip, 0)], 0.0)  # (n_q,n_t,3)
    out = np.zeros((n_q, n_dof, 3))
    # (ω × φ)_c = ε_cab ω_a φ_b → A[c, a] = ε_cab φ_b = −[φ]ˣ[c, a].
    minus = -skew(vec)
    for c in range(3):
        rows = trip[:, c]
        ok = rows >= 0
        out[:, rows[ok], :] = minus[:, ok, c, :]
    return out


__all__ = [
    "cross_operators",
    "linear_fields",
    "rotation_field",
    "translation_field",
    "triplet_index",
]
