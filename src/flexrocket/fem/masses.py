"""Mass added to an FE model: a rigid point mass with inertia, attached to nodes.

A point mass at position p [m, B axes] with mass m [kg] and principal inertia (Ixx, Iyy, Izz)
[kg·m²] about its own CG moves rigidly with the nodes it is attached to: its motion
(u_p, θ_p) is the least-squares rigid fit of those nodes' DOF (Nastran RBE3's idea, equal
weights), u_p, θ_p = T·d, with R the rigid field of the attachment (R ξ: translations
u + θ × (x_i − p), rotations θ) and T = R⁺. Its mass matrix on the model is Tᵀ diag(m, m, m,
Ixx, Iyy, Izz) T, so that every rigid motion of the model carries the point mass exactly: the
model's mass, CG and inertia change by exactly the point mass's.

Attachment: a 6-DOF node at p (a beam node at the mass's station, as the mesher places them)
takes the mass alone, as a diagonal block; otherwise the nearest nodes are used, as many as
make the fit determinate (at least four for translation-only solid nodes).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import ConfigError
from .model import FEModel, rigid_body_fields


def point_mass_matrix(model: FEModel, position, mass: float, inertia=(0.0, 0.0, 0.0), *,
                      nodes=None, name: str = "point mass") -> sp.csr_matrix:
    """Sparse (n_dof × n_dof) mass matrix of a rigid point mass attached to ``nodes`` (ids;
    default all) of ``model`` (module docstring).

    Parameters
    ----------
    model : FEModel
        The model the mass is added to.
    position : array_like
        Point mass CG p, 3 components in B axes [m].
    mass : float
        Mass [kg], > 0.
    inertia : array_like
        Principal moments (Ixx, Iyy, Izz) about the mass's own CG, B axes [kg·m²].
    nodes : array_like of int, optional
        Node ids it may attach to (the nearest of them are used); None for all nodes.
    name : str
        Name of the mass in error messages.

    Returns
    -------
    scipy.sparse.csr_matrix
        (n_dof, n_dof) mass matrix Tᵀ diag(m, m, m, Ixx, Iyy, Izz) T to add to ``model.M``
        [kg, kg·m, kg·m²].

    Raises
    ------
    ConfigError
        When the mass is not > 0 or the nodes cannot carry a rigid point mass.
    """
    p = np.asarray(position, dtype=float).reshape(3)
    if not mass > 0:
        raise ConfigError(f"{name}: mass must be > 0 kg, got {mass!r}")
    ids = model.node_ids if nodes is None else np.asarray(nodes, dtype=np.int64)
    rows = model.node_rows(ids)
    dist = np.linalg.norm(model.coords[rows] - p, axis=1)
    order = np.argsort(dist, kind="stable")
    node_index = model.dof_node_index
    size = float(np.ptp(model.coords, axis=0).max()) or 1.0
    diag = np.array([mass, mass, mass, *inertia], dtype=float)
    first = rows[order[0]]
    dofs_first = np.nonzero(node_index == first)[0]
    if dist[order[0]] <= 1e-9 * size and dofs_first.size == 6:
        comp = model.dofs[dofs_first, 1] - 1
        return sp.csr_matrix((diag[comp], (dofs_first, dofs_first)),
                             shape=(model.n_dof, model.n_dof))
    for count in range(1, order.size + 1):
        sel_nodes = rows[order[:count]]
        sel = np.nonzero(np.isin(node_index, sel_nodes))[0]
        translation_only = np.all(model.dofs[sel, 1] <= 3)
        if translation_only and count < min(4, order.size):
            continue
        # Rigid field of the attachment about p.
        R = rigid_body_fields(model.coords - p, node_index[sel], model.dofs[sel, 1])
        if np.linalg.matrix_rank(R, tol=1e-9 * max(1.0, np.abs(R).max())) == 6:
            break
    else:
        raise ConfigError(f"{name}: the nodes near {p.tolist()} cannot carry a rigid point mass "
                          "(their DOF do not fix a rigid motion)")
    T = np.linalg.pinv(R)  # (6, n_sel): point motion from the nodes' DOF
    block = T.T @ (diag[:, None] * T)
    r, c = np.meshgrid(sel, sel, indexing="ij")
    return sp.csr_matrix((block.ravel(), (r.ravel(), c.ravel())), shape=(model.n_dof, model.n_dof))


def with_added_mass(model: FEModel, M_add: sp.spmatrix, note: str) -> FEModel:
    """A copy of ``model`` with ``M_add`` added to its mass matrix (the thickness split, if
    any, keeps it in its thickness-independent part).

    Parameters
    ----------
    model : FEModel
        The model.
    M_add : scipy.sparse.spmatrix
        (n_dof, n_dof) mass matrix to add, e.g. from `point_mass_matrix`.
    note : str
        Appended to ``metadata["notes"]`` of the copy.

    Returns
    -------
    FEModel
        The copy with M + M_add (K and the rest unchanged).
    """
    import dataclasses

    M = (model.M + M_add).tocsr()
    split = model.thickness_split
    if split is not None:
        split = dataclasses.replace(split, M0=(split.M0 + M_add).tocsr())
    meta = dict(model.metadata)
    meta["notes"] = [*meta.get("notes", []), note]
    return dataclasses.replace(model, M=M, thickness_split=split, metadata=meta)


__all__ = ["point_mass_matrix", "with_added_mass"]
