"""Reduced geometric stiffening for steady loads (not in the paper; spinning rockets need it).

For a steady spin ω the centrifugal inertia load of the undeformed body is linear in the six
products ω_aω_b; for a steady frame acceleration a, the load is a force m·a at the thrust (or
drag) node balanced by the body's inertia. Each unit case is solved statically (inertia relief
for a free body, the clamp for a held one), its element stresses give K_G (`fem.stress_stiffness`),
and the reduced Φᵀ K_G Φ are stored so that K_G(ω, a) = Σ ω_aω_b K_G^{ab} + Σ a_i K_G^{i}
costs a few multiply-adds in flight.
"""

from __future__ import annotations

import numpy as np

from ..fem.model import FEModel
from ..fem.stress_stiffness import geometric_stiffness
from .body import SPIN_PAIRS
from .fields import translation_field
from .static import static_deflection


def centrifugal_field(model: FEModel, W: np.ndarray) -> np.ndarray:
    """Nodal centrifugal acceleration (tr W·I − W) x for W = ωωᵀ (zero on rotation DOF).

    Parameters
    ----------
    model : fem.model.FEModel
        The model (node positions x in B [m], about the B origin).
    W : ndarray
        (3, 3) symmetric ω ωᵀ [(rad/s)²], or one of its unit parts.

    Returns
    -------
    ndarray
        (n_dof,) acceleration −ω × (ω × x) [m/s²] on translation DOF, 0 on rotations.
    """
    x = model.coords[model.dof_node_index]
    acc = (np.trace(W) * x - x @ W.T)
    comp = model.dofs[:, 1] - 1
    out = np.zeros(model.n_dof)
    trans = comp < 3
    out[trans] = acc[trans, comp[trans]]
    return out


def default_thrust_node(model: FEModel) -> int:
    """The aft-most node of the body (the motor's end), where thrust is taken to act.

    Parameters
    ----------
    model : fem.model.FEModel
        The model; its ``body`` group is searched (all nodes if it has none).

    Returns
    -------
    int
        Id of the node with the least B x (x = −station).
    """
    nodes = model.groups.get("body", model.node_ids)
    rows = model.node_rows(nodes)
    return int(model.node_ids[rows[np.argmin(model.coords[rows, 0])]])


def reduced_geometric_stiffness(
    model: FEModel, Phi: np.ndarray, *, thrust_node: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(Kg_spin (6,n,n) per ω_aω_b for the pairs of `SPIN_PAIRS`, Kg_accel (3,n,n) per unit
    frame acceleration produced by a force at ``thrust_node``).

    Parameters
    ----------
    model : fem.model.FEModel
        A meshed model (with element data, see `fem.stress_stiffness.geometric_stiffness`).
    Phi : ndarray
        (n_dof, n) shapes Φ.
    thrust_node : int, optional
        Node id where the accelerating force acts; None for `default_thrust_node`.

    Returns
    -------
    Kg_spin : ndarray
        (6, n, n) symmetric Φᵀ K_G Φ per ω_aω_b [per (rad/s)²], pairs in `SPIN_PAIRS` order.
    Kg_accel : ndarray
        (3, n, n) symmetric Φᵀ K_G Φ per unit frame acceleration along B x, y, z [per m/s²].
    """
    n = Phi.shape[1]
    kg_spin = np.zeros((6, n, n))
    for k, (a, b) in enumerate(SPIN_PAIRS):
        W = np.zeros((3, 3))
        W[a, b] = W[b, a] = 1.0  # ω_aω_b multiplies e_a e_bᵀ + e_b e_aᵀ (a ≠ b) or e_a e_aᵀ
        load = model.M @ centrifugal_field(model, W)
        kg = geometric_stiffness(model, static_deflection(model, load))
        kg_spin[k] = Phi.T @ (kg @ Phi)
    kg_acc = np.zeros((3, n, n))
    node = default_thrust_node(model) if thrust_node is None else int(thrust_node)
    T = translation_field(model)
    mass = float(np.trace(T.T @ (model.M @ T)) / 3.0)
    for axis in range(3):
        load = np.zeros(model.n_dof)
        sel = model.dof_mask([node], [axis + 1])
        load[sel] = mass  # the force that gives the free body a unit acceleration
        kg = geometric_stiffness(model, static_deflection(model, load))
        kg_acc[axis] = Phi.T @ (kg @ Phi)
    return 0.5 * (kg_spin + kg_spin.transpose(0, 2, 1)), 0.5 * (kg_acc + kg_acc.transpose(0, 2, 1))


__all__ = ["centrifugal_field", "default_thrust_node", "reduced_geometric_stiffness"]
