"""Vectorized assembly of element matrices into global sparse matrices."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def assemble(n_dof: int, element_dofs: np.ndarray, element_matrices: np.ndarray) -> sp.csr_matrix:
    """Scatter-add element matrices into an ``n_dof × n_dof`` CSR matrix.

    Parameters
    ----------
    n_dof : int
        Size of the global matrix.
    element_dofs : ndarray
        ``(n_el, n_edof)`` integer global DOF index of each element DOF (row order of the
        element matrix).
    element_matrices : ndarray
        ``(n_el, n_edof, n_edof)`` element matrices in global axes.

    Returns
    -------
    scipy.sparse.csr_matrix
        The ``(n_dof, n_dof)`` sum, duplicates summed, in the units of the element matrices.

    Raises
    ------
    ValueError
        When the element matrices' shape does not match ``element_dofs``.
    """
    element_dofs = np.asarray(element_dofs, dtype=np.int64)
    ke = np.asarray(element_matrices, dtype=float)
    n_el, n_edof = element_dofs.shape
    if ke.shape != (n_el, n_edof, n_edof):
        raise ValueError(
            f"element matrices have shape {ke.shape}, expected {(n_el, n_edof, n_edof)}"
        )
    rows = np.repeat(element_dofs, n_edof, axis=1).ravel()
    cols = np.tile(element_dofs, (1, n_edof)).ravel()
    mat = sp.coo_matrix((ke.ravel(), (rows, cols)), shape=(n_dof, n_dof)).tocsr()
    mat.sum_duplicates()
    return mat


def rotate_element_matrices(ke_local: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Rotate element matrices from element axes to global axes, ``Tᵀ K T``.

    The rotation is applied to every 3-vector block of the element DOF vector (translations
    and rotations alike), so ``n_edof`` must be a multiple of 3.

    Parameters
    ----------
    ke_local : ndarray
        ``(n_el, n_edof, n_edof)`` element matrices in element axes.
    rotation : ndarray
        ``(n_el, 3, 3)`` (or ``(3, 3)`` for all) whose rows are the element axes in global
        components (u_local = R · u_global).

    Returns
    -------
    ndarray
        ``(n_el, n_edof, n_edof)`` element matrices in global axes, Tᵀ K T with
        T = diag(R, …, R).

    Raises
    ------
    ValueError
        When ``n_edof`` is not a multiple of 3.
    """
    ke_local = np.asarray(ke_local, dtype=float)
    n_el, n_edof, _ = ke_local.shape
    rot = np.broadcast_to(np.asarray(rotation, dtype=float), (n_el, 3, 3))
    nb = n_edof // 3
    if nb * 3 != n_edof:
        raise ValueError(f"element DOF count {n_edof} is not a multiple of 3")
    # Block-diagonal T applied without forming it: K_g = Tᵀ K_l T with T = diag(R, ..., R).
    k4 = ke_local.reshape(n_el, nb, 3, nb, 3)
    kg = np.einsum("eji,eajbk,ekl->eaibl", rot, k4, rot, optimize=True)
    return kg.reshape(n_el, n_edof, n_edof)


__all__ = ["assemble", "rotate_element_matrices"]
